"""Write time histories as ``sbcore-timehistory/1`` CSV (the format :mod:`.timefiles` reads)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..atomic import write_text_atomic
from .timehistory import StepRecord

__all__ = ["write_timehistory_csv"]


def write_timehistory_csv(
    steps: Sequence[StepRecord], path: str, *, test: str, eccentricity_mm: float | None = None
) -> None:
    """Write steps as one ``sbcore-timehistory/1`` CSV (a ``step`` column), atomically."""
    names = list(steps[0].channels)
    header = ["step", "frequency_hz", "time_s", "reference_m_s2", *[f"{n}_m_s2" for n in names]]
    with_force = steps[0].force_N is not None
    if with_force:
        header.append("force_N")
    lines = ["# format: sbcore-timehistory/1", f"# test: {test}"]
    if eccentricity_mm is not None:
        lines.append(f"# eccentricity_mm: {eccentricity_mm:g}")
    lines.append(",".join(header))
    for k, s in enumerate(steps, start=1):
        cols = [s.time_s, s.reference_m_s2, *[s.channels[n] for n in names]]
        if s.force_N is not None and with_force:
            cols.append(s.force_N)
        block = np.column_stack(cols)
        lines += [f"{k},{s.frequency_hz:.6g}," + ",".join(f"{v:.6g}" for v in row) for row in block]
    write_text_atomic(path, "\n".join(lines) + "\n")
