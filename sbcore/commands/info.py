"""``sbcore info FILE [FILE ...] [--model MODEL.json]``: summarise recordings.

Prints the test, channels, frequency range and steps, what the reader assumed, derived
quantities and resonance estimates; with several files, a table of how each resonance
moves with the amplitude level.  Bad files raise :class:`~sbcore.errors.RecordingError`,
which the command line turns into exit 2 with the message.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TextIO

import numpy as np

from ..errors import InputError
from ..recordings import SteppedSine, load_recording_with_quality
from ..recordings.resonance import ResonanceEstimate, estimate_resonances
from ..recordings.timehistory import StepQuality

__all__ = ["amplitude_table", "quality_table", "register", "run", "summary"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``info`` subcommand."""
    parser = subparsers.add_parser(
        "info", help="summarise stepped-sine recordings",
        description="Summarise sbcore-steppedsine/1 recordings: test, channels, frequency "
                    "range, steps, assumptions, resonance estimates.")
    parser.add_argument("files", nargs="+", metavar="FILE",
                        help="stepped-sine CSV file(s); also time histories (CSV with time_s, "
                             "a folder of them, .tdms, UFF 58 .uff/.unv), which are reduced")
    parser.add_argument("--model", metavar="MODEL.json",
                        help="damper model: every sensor column must be one of its sensors")
    parser.set_defaults(run=run)


def _load_model(path: str | None) -> object | None:
    if path is None:
        return None
    try:
        from ..modelfile import load_damper
    except ImportError as exc:  # the model reader is not installed in this build
        raise InputError(f"--model needs sbcore.modelfile ({exc})", file=path) from None
    return load_damper(path)


def run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    """Load every file (all must be valid) and print their summaries."""
    out = out or sys.stdout
    damper = _load_model(args.model)
    loaded = [load_recording_with_quality(Path(f), damper) for f in args.files]
    recordings = [rec for rec, _ in loaded]
    for k, (rec, quality) in enumerate(loaded):
        if k:
            print(file=out)
        print(summary(rec), file=out)
        if quality:
            print(quality_table(quality), file=out)
    if len(recordings) > 1:
        print(file=out)
        print(amplitude_table(recordings), file=out)
    return 0


def quality_table(quality: tuple[StepQuality, ...]) -> str:
    """One line per reduced time-history step: frequency, cycles, SNR, distortion, flags."""
    lines = ["time-history steps (least-squares reduction):",
             f"  {'step':<28} {'f_Hz':>9} {'cycles':>7} {'SNR_dB':>7} {'THD_ref_%':>9} "
             f"{'sigma_phase_deg':>15}  status"]
    for q in quality:
        status = "ok" if q.ok else ("kept: " if q.kept else "LEFT OUT: ") + "; ".join(q.flags)
        est = "*" if q.frequency_estimated else " "
        lines.append(f"  {q.label[-28:]:<28} {q.frequency_hz:>8.4f}{est} {q.cycles:>7.1f} "
                     f"{q.snr_db:>7.1f} {100 * q.thd.get('reference', 0.0):>9.2f} "
                     f"{q.phase_sigma_deg:>15.3f}  {status}")
    if any(q.frequency_estimated for q in quality):
        lines.append("  * frequency estimated from the reference signal")
    return "\n".join(lines)


def _range(values: np.ndarray, fmt: str = ".4g") -> str:
    lo, hi = float(np.min(values)), float(np.max(values))
    return f"{lo:{fmt}}" if lo == hi else f"{lo:{fmt}} – {hi:{fmt}}"


def _opt(value: float | None, fmt: str) -> str:
    return "—" if value is None else f"{value:{fmt}}"


def summary(rec: SteppedSine) -> str:
    """Plain-text summary of one recording."""
    f = rec.frequency_hz
    lines = [f"file: {rec.source}"]
    test = rec.test
    if rec.eccentricity_mm is not None:
        test += f", eccentricity {rec.eccentricity_mm:.6g} mm"
    lines.append(f"test: {test}")
    steps = np.abs(np.diff(f))
    step = "" if steps.size == 0 else (
        f", step {steps[0]:.4g} Hz" if np.allclose(steps, steps[0], rtol=1e-6)
        else f", steps {steps.min():.4g} – {steps.max():.4g} Hz")
    lines.append(f"sweep: {rec.sweep_direction}, {rec.n_steps} steps, "
                 f"{f[0]:.6g} -> {f[-1]:.6g} Hz{step}")
    lines.append(f"base acceleration: {_range(rec.base_acc_amp_m_s2)} m/s^2; base displacement "
                 f"{_range(1e3 * rec.base_displacement_amp_m())} mm")
    channels = ", ".join(rec.channel_names) or "none"
    lines.append(f"channels: {channels}" + ("; force" if rec.force is not None else ""))
    for name in rec.channel_names:
        t = np.abs(rec.transmissibility(name))
        lines.append(f"  {name}: amplitude {_range(rec.amplitude_m_s2(name))} m/s^2, "
                     f"|T| {_range(t)}")
    if rec.force is not None:
        z = np.abs(rec.impedance_N_s_m())
        p = rec.dissipated_power_W()
        lines.append(f"  force: amplitude {_range(np.abs(rec.force))} N, |Z| = |F/v0| "
                     f"{_range(z)} N s/m, dissipated power 1/2 Re(F v0*) {_range(p)} W")
    for key, value in rec.metadata.items():
        lines.append(f"{key}: {value}")
    lines.append("transmissibility T = sensor / base acceleration (the paper's P_aa taken as "
                 "sensor/reference)")
    estimates = estimate_resonances(rec)
    if estimates:
        lines.append("resonances (peak + half-power; SDOF fit):")
        lines.append(f"  {'channel':<10} {'f_peak_Hz':>10} {'|T|_peak':>10} {'zeta_hp':>9} "
                     f"{'f_fit_Hz':>10} {'zeta_fit':>9}")
        for e in estimates:
            lines.append(f"  {e.channel:<10} {e.peak_frequency_hz:>10.4f} "
                         f"{e.peak_magnitude:>10.4g} {_opt(e.half_power_damping_ratio, '.4f'):>9} "
                         f"{_opt(e.fit_frequency_hz, '.4f'):>10} "
                         f"{_opt(e.fit_damping_ratio, '.4f'):>9}")
    else:
        lines.append("resonances: no peak inside the recorded range")
    if rec.notes:
        lines.append("assumed:")
        lines += [f"  - {note}" for note in rec.notes]
    return "\n".join(lines)


def amplitude_table(recordings: list[SteppedSine]) -> str:
    """How each channel's resonances move with the amplitude level, one row per recording."""
    rows: list[tuple[str, int, ResonanceEstimate]] = []
    for rec in recordings:
        count: dict[str, int] = {}
        for e in estimate_resonances(rec):
            mode = count[e.channel] = count.get(e.channel, 0) + 1
            rows.append((Path(rec.source or "?").name, mode, e))
    if not rows:
        return "resonance vs amplitude: no peaks"
    rows.sort(key=lambda r: (r[2].channel, r[1], r[2].base_displacement_amp_m))
    lines = ["resonance vs amplitude (by channel, n-th peak, base displacement):",
             f"  {'channel':<10} {'file':<24} {'base_disp_mm':>12} {'base_acc':>9} "
             f"{'f_Hz':>9} {'zeta':>8} {'|T|_peak':>9}"]
    for name, _, e in rows:
        lines.append(f"  {e.channel:<10} {name:<24} {1e3 * e.base_displacement_amp_m:>12.4g} "
                     f"{e.base_acc_amp_m_s2:>9.4g} {e.frequency_hz:>9.4f} "
                     f"{_opt(e.damping_ratio, '.4f'):>8} {e.peak_magnitude:>9.4g}")
    return "\n".join(lines)
