"""The span study as a PDF report, drawn with matplotlib (no Qt, no pyplot state).

matplotlib's object API (``Figure`` + ``backend_pdf.PdfPages``) renders without a display and
without touching a GUI toolkit, so the command line and the GUI's worker write the same report.
It is imported only when a report is written.
"""

from __future__ import annotations

import io
import os

import numpy as np

from ..atomic import write_bytes_atomic
from .solve import PositionSweep, SpanResult

__all__ = ["report_figures", "span_report_pdf", "write_span_report"]


def _summary_lines(result: SpanResult, damper_name: str, sweep: PositionSweep | None) -> list[str]:
    case = result.case
    c = case.conductor
    lim = case.limit
    lines = [
        f"Conductor: {c.name or case.name}   m = {c.mass_per_length_kg_m:g} kg/m,  "
        f"D = {c.diameter_m * 1e3:g} mm,  RTS = {c.rts_N / 1e3:g} kN",
        f"Tension {case.tension_N / 1e3:.4g} kN ({100 * case.tension_N / c.rts_N:.3g} % RTS),  "
        f"span {case.span_m:g} m,  EI {c.bending_stiffness_min_Nm2:g}..{c.bending_stiffness_max_Nm2:g} N m²",
        f"Wind: {case.wind.model}, I_v = {case.wind.turbulence_intensity:g}, St = {case.wind.strouhal:g};  "
        f"self-damping: {type(c.self_damping).__name__}",
        f"Damper: {damper_name}  at "
        + (", ".join(f"{x:g} m" for x in case.damper_positions_m) or "(none)")
        + (f"  ({result.iterations} harmonic-balance iterations)" if result.iterations else ""),
    ]
    if lim.strain_pkpk_microstrain is not None:
        lines.append(f"Limit: {lim.strain_pkpk_microstrain:g} µε peak-to-peak at the clamp")
    elif lim.yb_pkpk_m is not None:
        lines.append(f"Limit: Y_b = {lim.yb_pkpk_m * 1e3:g} mm peak-to-peak")
    bare_worst = np.nanmax(result.strain_pkpk_bare) if result.balanced_bare.any() else np.nan
    worst = np.nanmax(result.strain_pkpk) if result.balanced.any() else np.nan
    lines.append(f"Worst strain: bare {bare_worst:.4g} µε,  with damper {worst:.4g} µε")
    over = result.exceedances()
    if over:
        bands = ", ".join(f"{e.f_low_hz:g}-{e.f_high_hz:g} Hz" for e in over)
        lines.append(f"NOT SAFE: the limit is exceeded with the damper at {bands}")
    elif lim.strain_pkpk_microstrain is not None or lim.yb_pkpk_m is not None:
        lines.append("Safe: the strain stays below the limit at every frequency with a balance")
    missing = int((~result.balanced).sum())
    if missing:
        lines.append(f"No balance at {missing} frequencies (left blank)")
    if not result.converged.all():
        lines.append(f"The nonlinear iteration did not converge at {int((~result.converged).sum())} frequencies")
    if sweep is not None:
        lines.append(f"Position sweep: best distance {sweep.best_position_m:g} m "
                     f"(worst strain {np.nanmin(sweep.worst_strain_pkpk):.4g} µε)")
    return lines


def report_figures(result: SpanResult, *, damper_name: str = "",
                   sweep: PositionSweep | None = None) -> list:
    """The report's pages as matplotlib ``Figure`` objects (no pyplot, no GUI backend)."""
    from matplotlib.figure import Figure

    f = result.frequency_hz
    lim = result.case.limit.strain_pkpk_microstrain
    pages = []
    fig = Figure(figsize=(8.27, 11.69))
    fig.text(0.07, 0.96, "On the line: aeolian vibration of the span (energy balance)",
             fontsize=13, weight="bold")
    for i, line in enumerate(_summary_lines(result, damper_name, sweep)):
        fig.text(0.07, 0.93 - 0.018 * i, line, fontsize=8.5)
    ax1 = fig.add_axes((0.1, 0.47, 0.82, 0.27))
    ax1.semilogy(f, result.y_over_d_bare, "--", color="0.4", label="bare")
    ax1.semilogy(f, result.y_over_d, "-", color="C0", label="with damper")
    ax1.set_ylabel("Y/D (antinode, zero-to-peak)")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend()
    ax2 = fig.add_axes((0.1, 0.1, 0.82, 0.3))
    ax2.plot(f, result.strain_pkpk_bare, "--", color="0.4", label="bare")
    ax2.plot(f, result.strain_pkpk, "-", color="C0", label="with damper")
    if lim is not None:
        ax2.axhline(lim, color="C3", label=f"limit {lim:g} µε")
    ax2.set_xlabel("frequency [Hz]")
    ax2.set_ylabel("clamp strain, peak-to-peak [µε]")
    ax2.grid(True, alpha=0.3)
    ax2.legend()
    pages.append(fig)
    if sweep is not None:
        fig = Figure(figsize=(8.27, 5.8))
        ax = fig.add_axes((0.1, 0.12, 0.82, 0.78))
        ax.plot(sweep.position_m, sweep.worst_strain_pkpk, "o-", ms=3, color="C0",
                label=f"worst over {f[0]:g}-{f[-1]:g} Hz")
        ax.axhline(sweep.bare_worst_strain_pkpk, ls="--", color="0.4", label="bare span")
        if lim is not None:
            ax.axhline(lim, color="C3", label=f"limit {lim:g} µε")
        ax.set_xlabel("damper distance from the clamp [m]")
        ax.set_ylabel("worst clamp strain, peak-to-peak [µε]")
        ax.set_title("Where to put the damper")
        ax.grid(True, alpha=0.3)
        ax.legend()
        pages.append(fig)
    return pages


def span_report_pdf(result: SpanResult, *, damper_name: str = "", sweep: PositionSweep | None = None) -> bytes:
    """The report as PDF bytes: summary, Y/D and strain vs f, strain vs position."""
    from matplotlib.backends.backend_pdf import PdfPages

    buf = io.BytesIO()
    with PdfPages(buf) as pdf:
        for fig in report_figures(result, damper_name=damper_name, sweep=sweep):
            pdf.savefig(fig)
    return buf.getvalue()


def write_span_report(result: SpanResult, path: str | os.PathLike[str], *, damper_name: str = "",
                      sweep: PositionSweep | None = None) -> None:
    """Write the PDF report atomically."""
    write_bytes_atomic(path, span_report_pdf(result, damper_name=damper_name, sweep=sweep))
