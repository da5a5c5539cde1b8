"""The span study as tables: SPAN.csv (one row per frequency) and the position sweep."""

from __future__ import annotations

import io
import os

import numpy as np

from ..atomic import write_text_atomic
from .solve import PositionSweep, SpanResult

__all__ = ["SPAN_COLUMNS", "SWEEP_COLUMNS", "span_table_text", "sweep_table_text",
           "write_span_table", "write_sweep_table"]

#: the columns of SPAN.csv (shared/spec/formats.md §6), then extra ones
SPAN_COLUMNS = ("frequency_hz", "wind_speed_m_s", "y_over_d_bare", "y_over_d", "damper_power_W",
                "yb_pkpk_m", "strain_pkpk_microstrain_bare", "strain_pkpk_microstrain", "margin",
                "yb_pkpk_bare_m", "converged")
SWEEP_COLUMNS = ("position_m", "worst_strain_pkpk_microstrain", "worst_frequency_hz", "margin")


def _cell(value: float) -> str:
    return "" if not np.isfinite(value) else f"{value:.6g}"


def span_table_text(result: SpanResult) -> str:
    """SPAN.csv as text; empty cells where no balance exists."""
    out = io.StringIO()
    out.write(",".join(SPAN_COLUMNS) + "\n")
    cols = (result.frequency_hz, result.wind_speed_m_s, result.y_over_d_bare, result.y_over_d,
            result.total_damper_power_W if len(result.damper_power_W) else
            np.where(result.balanced, 0.0, np.nan),
            result.yb_pkpk_m, result.strain_pkpk_bare, result.strain_pkpk, result.margin,
            result.yb_pkpk_bare_m)
    for i in range(len(result.frequency_hz)):
        cells = [_cell(float(c[i])) for c in cols]
        cells.append("true" if result.converged[i] else "false")
        out.write(",".join(cells) + "\n")
    return out.getvalue()


def sweep_table_text(sweep: PositionSweep, limit_pkpk_microstrain: float | None) -> str:
    """The position sweep as CSV text, one row per damper distance."""
    out = io.StringIO()
    out.write(",".join(SWEEP_COLUMNS) + "\n")
    for x, s, fw in zip(sweep.position_m, sweep.worst_strain_pkpk, sweep.worst_frequency_hz, strict=True):
        margin = limit_pkpk_microstrain / s if limit_pkpk_microstrain is not None else np.nan
        out.write(",".join((_cell(x), _cell(s), _cell(fw) if np.isfinite(s) else "", _cell(margin))) + "\n")
    return out.getvalue()


def write_span_table(result: SpanResult, path: str | os.PathLike[str]) -> None:
    """Write SPAN.csv atomically."""
    write_text_atomic(path, span_table_text(result))


def write_sweep_table(sweep: PositionSweep, path: str | os.PathLike[str],
                      limit_pkpk_microstrain: float | None) -> None:
    """Write the position sweep CSV atomically."""
    write_text_atomic(path, sweep_table_text(sweep, limit_pkpk_microstrain))
