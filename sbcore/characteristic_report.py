"""The characteristic test's deliverables: the per-step table (CSV), the pass/fail table
(CSV) and the PDF report with plots, tables, units, software version, input files and
their SHA-256 checksums.

The PDF is drawn with matplotlib's own PDF backend (``matplotlib.figure.Figure`` +
``backend_pdf.PdfPages``, never ``pyplot``), so that sbcore loads no GUI toolkit; every file
is written through :mod:`sbcore.atomic`.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .atomic import atomic_path, write_text_atomic
from .characteristic import COVERAGE_FACTOR, CharacteristicResult, PeakEstimate
from .checksum import file_sha256

__all__ = ["InputFile", "format_table", "input_file", "write_checks_csv", "write_report_pdf",
           "write_table_csv"]

TABLE_FORMAT = "sbcore-characteristic/1"
A4 = (8.27, 11.69)


@dataclass(frozen=True)
class InputFile:
    """An input of the evaluation as the report lists it."""

    role: str
    path: str
    sha256: str


def input_file(role: str, path: str | Path) -> InputFile:
    """Describe an input file with the SHA-256 of its bytes."""
    digest = file_sha256(path)
    return InputFile(role, str(path), digest)


def _version() -> str:
    from . import __version__

    return f"sbcore {__version__}"


def _peak_text(p: PeakEstimate) -> str:
    return f"{p.frequency_hz:.4f} ± {p.uncertainty_hz:.4f} Hz ({p.method})"


# --- CSV ---------------------------------------------------------------------------------
def format_table(result: CharacteristicResult, inputs: Sequence[InputFile] = ()) -> str:
    """The per-step table: one row per step, peaks and checks in ``# key: value`` lines."""
    c = result.curves
    lines = [f"# format: {TABLE_FORMAT}", f"# software: {_version()}",
             f"# nominal_velocity_m_s: {c.nominal_velocity_m_s!r}",
             f"# uncertainty: expanded, k = {COVERAGE_FACTOR:g}"]
    for k, f in enumerate(inputs, start=1):
        lines.append(f"# input_{k}: {f.role} {Path(f.path).name} sha256 {f.sha256}")
    for curve, peaks in (("impedance", result.impedance_peaks), ("power", result.power_peaks)):
        for k, p in enumerate(peaks, start=1):
            lines.append(f"# {curve}_peak_{k}_hz: {_peak_text(p)}")
    for k, check in enumerate(result.checks, start=1):
        verdict = "PASS" if check.passed else "FAIL"
        lines.append(f"# check_{k}: {verdict} {check.item}: {check.requirement}; "
                     f"{check.measured}")
    lines.append(f"# verdict: {'PASS' if result.passed else 'FAIL'}")
    columns: dict[str, np.ndarray] = {
        "frequency_hz": c.frequency_hz,
        "velocity_amp_m_s": c.velocity_amp_m_s,
        "velocity_deviation_percent": c.velocity_deviation_percent,
        "force_amp_N": c.force_amp_N,
        "impedance_abs_N_s_m": c.impedance_magnitude_N_s_m,
        "impedance_phase_deg": c.impedance_phase_deg,
        "power_W": c.power_W,
        "power_at_nominal_W": c.power_at_nominal_W,
    }
    if result.minimum_power is not None:
        columns["min_power_W"] = result.minimum_power.at(c.frequency_hz)
    if result.model is not None:
        columns["model_impedance_abs_N_s_m"] = np.abs(result.model.impedance_N_s_m)
        columns["model_impedance_phase_deg"] = np.rad2deg(np.angle(result.model.impedance_N_s_m))
        columns["model_power_at_nominal_W"] = result.model.power_at_nominal_W
    lines.append(",".join(columns))
    for i in range(c.frequency_hz.size):
        lines.append(",".join("" if not np.isfinite(v[i]) else repr(float(v[i]))
                              for v in columns.values()))
    return "\n".join(lines) + "\n"


def write_table_csv(result: CharacteristicResult, path: str | Path,
                    inputs: Sequence[InputFile] = ()) -> None:
    """Write :func:`format_table` atomically."""
    write_text_atomic(path, format_table(result, inputs))


def write_checks_csv(result: CharacteristicResult, path: str | Path) -> None:
    """The pass/fail table as CSV, one check per row."""
    import csv
    import io

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["item", "requirement", "measured", "result", "declared_hz", "measured_hz",
                     "uncertainty_hz", "deviation_percent"])
    for ch in result.checks:
        writer.writerow([ch.item, ch.requirement, ch.measured, "PASS" if ch.passed else "FAIL",
                         *("" if v is None else repr(v) for v in (
                             ch.declared_hz, ch.measured_hz, ch.uncertainty_hz,
                             ch.deviation_percent))])
    write_text_atomic(path, buffer.getvalue())


# --- PDF ---------------------------------------------------------------------------------
def _table(ax, rows: Sequence[Sequence[str]], header: Sequence[str], *, widths=None,
           fontsize: float = 7.5, colours: Sequence[str] | None = None) -> None:
    ax.axis("off")
    table = ax.table(cellText=[list(r) for r in rows] or [["—"] * len(header)],
                     colLabels=list(header), loc="upper center", cellLoc="left",
                     colWidths=widths)
    table.auto_set_font_size(False)
    table.set_fontsize(fontsize)
    table.scale(1.0, 1.25)
    for (r, _), cell in table.get_celld().items():
        if r == 0:
            cell.set_facecolor("#dde3ea")
            cell.set_text_props(weight="bold")
        elif colours is not None and r - 1 < len(colours) and colours[r - 1]:
            cell.set_facecolor(colours[r - 1])


def _summary_page(result: CharacteristicResult, inputs: Sequence[InputFile], title: str):
    from matplotlib.figure import Figure

    fig = Figure(figsize=A4)
    fig.text(0.07, 0.955, "Damper characteristic test", fontsize=17, weight="bold")
    fig.text(0.07, 0.93, "IEC 61897 / IEEE 664: force and phase at the clamp at constant "
             "velocity; impedance, dissipated power, resonance frequencies", fontsize=8.5)
    fig.text(0.07, 0.905, title, fontsize=10)
    verdict = "PASS" if result.passed else "FAIL"
    fig.text(0.80, 0.945, verdict, fontsize=24, weight="bold",
             color="#1b7f3b" if result.passed else "#b3261e")
    c = result.curves
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    facts = [
        f"Software: {_version()}    Report written: {now}",
        f"Nominal clamp velocity: {c.nominal_velocity_m_s:g} m/s (amplitude); "
        f"{c.frequency_hz.size} steps, {c.frequency_hz.min():.2f}–{c.frequency_hz.max():.2f} Hz",
        f"Resonance tolerance: ± {result.tolerance_percent:g} % of the declared frequency; "
        f"velocity tolerance ± {result.velocity_tolerance_percent:g} %",
        f"Uncertainties are expanded (k = {COVERAGE_FACTOR:g}, about 95 %): reading noise "
        "propagated through a single-mode fit, and the fit window's influence",
        "Power compared at the nominal velocity: P_nom = ½ Re(Z) v_nom² "
        "(measured power corrected for the velocity actually held)",
    ]
    for k, text in enumerate(facts):
        fig.text(0.07, 0.875 - 0.018 * k, text, fontsize=8)
    ax = fig.add_axes((0.07, 0.70, 0.86, 0.07))
    ax.set_title("Input files", loc="left", fontsize=10)
    _table(ax, [(f.role, Path(f.path).name, f.sha256) for f in inputs],
           ("role", "file", "SHA-256"), widths=(0.14, 0.26, 0.60), fontsize=6.5)
    ax = fig.add_axes((0.07, 0.36, 0.86, 0.28))
    ax.set_title("Pass / fail", loc="left", fontsize=10)
    rows = [(ch.item, ch.requirement, ch.measured, "PASS" if ch.passed else "FAIL")
            for ch in result.checks]
    _table(ax, rows, ("check", "requirement", "measured", "result"),
           widths=(0.12, 0.30, 0.48, 0.10), fontsize=7,
           colours=["#e3f4e8" if ch.passed else "#fbe3e1" for ch in result.checks])
    if result.notes:
        fig.text(0.07, 0.27, "Notes", fontsize=10, weight="bold")
        for k, note in enumerate(result.notes):
            fig.text(0.07, 0.25 - 0.016 * k, f"• {note}", fontsize=7.5)
    return fig


def _plain_frequency_axis(ax) -> None:
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())


def _mark_peaks(ax, peaks: Sequence[PeakEstimate], colour: str) -> None:
    for p in peaks:
        ax.axvline(p.frequency_hz, color=colour, lw=0.6, ls=":")
        ax.errorbar([p.frequency_hz], [p.value], xerr=[[p.uncertainty_hz], [p.uncertainty_hz]],
                    fmt="v", color=colour, ms=5, capsize=3)


def _impedance_page(result: CharacteristicResult):
    from matplotlib.figure import Figure

    c = result.curves
    fig = Figure(figsize=A4)
    ax1 = fig.add_axes((0.12, 0.55, 0.80, 0.38))
    ax2 = fig.add_axes((0.12, 0.10, 0.80, 0.38), sharex=ax1)
    ax1.loglog(c.frequency_hz, c.impedance_magnitude_N_s_m, "o", ms=3, color="#1f4e79",
               label="measured |Z|")
    ax2.semilogx(c.frequency_hz, c.impedance_phase_deg, "o", ms=3, color="#1f4e79",
                 label="measured")
    if result.model is not None:
        m = result.model
        ax1.loglog(m.frequency_hz, np.abs(m.impedance_N_s_m), "-", color="#c55a11",
                   label=f"model: {m.name}")
        ax2.semilogx(m.frequency_hz, np.rad2deg(np.angle(m.impedance_N_s_m)), "-",
                     color="#c55a11", label="model")
    _mark_peaks(ax1, result.impedance_peaks, "#2e7d32")
    for fd in result.declared_hz:
        lo, hi = fd * (1 - result.tolerance_percent / 100), fd * (1 + result.tolerance_percent
                                                                  / 100)
        for ax in (ax1, ax2):
            ax.axvspan(lo, hi, color="#9e9e9e", alpha=0.15, lw=0)
            ax.axvline(fd, color="#616161", lw=0.8, ls="--")
    ax1.set_ylabel("|Z| = |F / v| [N s/m]")
    ax1.set_title("Mechanical impedance at the clamp (peaks ▼ with ± U; declared "
                  "frequencies dashed, tolerance shaded)", fontsize=9)
    ax2.set_ylabel("phase of Z (force vs velocity) [deg]")
    ax2.set_xlabel("frequency [Hz]")
    for ax in (ax1, ax2):
        _plain_frequency_axis(ax)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    return fig


def _power_page(result: CharacteristicResult):
    from matplotlib.figure import Figure

    c = result.curves
    fig = Figure(figsize=A4)
    ax1 = fig.add_axes((0.12, 0.42, 0.80, 0.51))
    ax2 = fig.add_axes((0.12, 0.08, 0.80, 0.26), sharex=ax1)
    positive = c.power_at_nominal_W > 0
    ax1.loglog(c.frequency_hz[positive], c.power_at_nominal_W[positive], "o", ms=3,
               color="#1f4e79", label=f"measured, at {c.nominal_velocity_m_s:g} m/s")
    if result.minimum_power is not None:
        mp = result.minimum_power
        ax1.loglog(mp.frequency_hz, mp.power_W, "-", color="#b3261e", lw=1.5,
                   label="specified minimum")
    if result.model is not None:
        m = result.model
        ok = m.power_at_nominal_W > 0
        ax1.loglog(m.frequency_hz[ok], m.power_at_nominal_W[ok], "-", color="#c55a11",
                   label=f"model: {m.name}")
    _mark_peaks(ax1, result.power_peaks, "#2e7d32")
    ax1.set_ylabel("dissipated power [W]")
    ax1.set_title("Dissipated power ½ Re(F v*) at the nominal velocity", fontsize=9)
    ax2.semilogx(c.frequency_hz, c.velocity_amp_m_s, "o-", ms=3, color="#1f4e79",
                 label="velocity held")
    v = c.nominal_velocity_m_s
    tol = result.velocity_tolerance_percent / 100
    ax2.axhspan(v * (1 - tol), v * (1 + tol), color="#9e9e9e", alpha=0.15, lw=0,
                label=f"± {result.velocity_tolerance_percent:g} %")
    ax2.axhline(v, color="#616161", ls="--", lw=0.8)
    ax2.set_ylabel("clamp velocity amplitude [m/s]")
    ax2.set_xlabel("frequency [Hz]")
    for ax in (ax1, ax2):
        _plain_frequency_axis(ax)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    return fig


def _peaks_page(result: CharacteristicResult):
    from matplotlib.figure import Figure

    fig = Figure(figsize=A4)
    ax = fig.add_axes((0.07, 0.50, 0.86, 0.44))
    ax.set_title("Resonance frequencies (peaks of |Z| and of the power)", loc="left",
                 fontsize=10)
    model_peaks = result.model.peaks if result.model is not None else ()
    rows = []
    for p in result.impedance_peaks + result.power_peaks:
        unit = "N s/m" if p.curve == "impedance" else "W"
        near = [m for m in model_peaks if m.curve == p.curve]
        model = min(near, key=lambda m: abs(m.frequency_hz - p.frequency_hz)) if near else None
        rows.append((p.curve, f"{p.frequency_hz:.4f}", f"{p.uncertainty_hz:.4f}",
                     f"{p.noise_hz:.4f}", f"{p.window_hz:.4f}", p.method,
                     f"{p.value:.4g} {unit}",
                     "" if model is None else f"{model.frequency_hz:.4f}"))
    _table(ax, rows, ("curve", "f [Hz]", "U [Hz]", "u noise [Hz]", "u window [Hz]",
                      "method", "peak value", "model f [Hz]"), fontsize=7)
    return fig


def _steps_pages(result: CharacteristicResult, per_page: int = 52):
    from matplotlib.figure import Figure

    c = result.curves
    pmin = result.minimum_power.at(c.frequency_hz) if result.minimum_power is not None \
        else np.full(c.frequency_hz.size, np.nan)
    rows = [(f"{c.frequency_hz[i]:.3f}", f"{c.velocity_amp_m_s[i]:.4f}",
             f"{c.velocity_deviation_percent[i]:+.1f}", f"{c.force_amp_N[i]:.4g}",
             f"{c.impedance_magnitude_N_s_m[i]:.4g}", f"{c.impedance_phase_deg[i]:.1f}",
             f"{c.power_W[i]:.4g}", f"{c.power_at_nominal_W[i]:.4g}",
             "" if not np.isfinite(pmin[i]) else f"{pmin[i]:.4g}")
            for i in range(c.frequency_hz.size)]
    header = ("f [Hz]", "v [m/s]", "dv [%]", "|F| [N]", "|Z| [N s/m]", "arg Z [deg]",
              "P [W]", "P_nom [W]", "P_min [W]")
    widths = [max(len(h), *(len(r[k]) for r in rows)) for k, h in enumerate(header)]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.rjust(w) for c, w in zip(cells, widths, strict=True))

    for start in range(0, len(rows), per_page):
        fig = Figure(figsize=A4)
        fig.text(0.06, 0.95, f"Steps {start + 1}–{min(start + per_page, len(rows))} of "
                 f"{len(rows)} (dv: velocity held vs nominal; P_nom: power at the nominal "
                 "velocity)", fontsize=9)
        block = [line(header), "-" * len(line(header))]
        block += [line(r) for r in rows[start:start + per_page]]
        # one monospaced text block per page: fast to draw, aligned, selectable in the PDF
        fig.text(0.06, 0.93, "\n".join(block), family="monospace", fontsize=6.8, va="top")
        yield fig


def write_report_pdf(result: CharacteristicResult, path: str | Path,
                     inputs: Sequence[InputFile] = (), *, title: str = "") -> None:
    """Write the PDF report (summary, impedance, power, resonances, every step), atomically.

    Parameters
    ----------
    result : CharacteristicResult
    path : str or Path
    inputs : sequence of InputFile
        Listed with their SHA-256 checksums.
    title : str
        A line under the heading (e.g. the damper and the test).
    """
    from matplotlib.backends.backend_pdf import PdfPages

    with atomic_path(path) as tmp:
        with PdfPages(tmp, metadata={"Title": "Damper characteristic test",
                                     "Creator": _version(), "Subject": title or "IEC 61897"}
                      ) as pdf:
            for fig in (_summary_page(result, inputs, title),
                        _impedance_page(result), _power_page(result),
                        _peaks_page(result), *_steps_pages(result)):
                pdf.savefig(fig)
