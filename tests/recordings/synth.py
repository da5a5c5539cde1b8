"""Synthetic time histories with known amplitude, phase, harmonics, noise and drift."""

from __future__ import annotations

import numpy as np

from sbcore.recordings.timehistory import StepRecord


def signal(t: np.ndarray, f: float, amp: float, phase_rad: float, *, harmonics=(0.1, 0.05, 0.02),
           snr_db: float = 40.0, drift: float = 0.05, rng: np.random.Generator) -> np.ndarray:
    """``amp cos(w t + phase)`` + harmonics (fractions of amp) + white noise at ``snr_db``
    (fundamental RMS / noise RMS) + offset and quadratic drift."""
    w = 2 * np.pi * f
    y = amp * np.cos(w * t + phase_rad)
    for k, h in enumerate(harmonics, start=2):
        y = y + h * amp * np.cos(k * w * t + k * phase_rad + 0.3 * k)
    y = y + rng.normal(0.0, amp / np.sqrt(2) / 10 ** (snr_db / 20), t.size)
    tt = t - t[0]
    return y + drift * amp * (1 + 0.4 * tt + 0.02 * tt ** 2)


def step(f: float, amps: dict[str, float], phases_deg: dict[str, float], *, ref_amp=2.0,
         fs=1000.0, cycles=20.0, seed=0, given=True, force=None, **kwargs) -> StepRecord:
    rng = np.random.default_rng(seed)
    t = 3.7 + np.arange(int(round(cycles * fs / f))) / fs
    ref_phase = rng.uniform(-np.pi, np.pi)
    channels = {n: signal(t, f, a, ref_phase + np.deg2rad(phases_deg[n]), rng=rng, **kwargs)
                for n, a in amps.items()}
    force_signal = None
    if force is not None:
        force_signal = signal(t, f, force[0], ref_phase + np.deg2rad(force[1]), rng=rng,
                              **kwargs)
    return StepRecord(t, signal(t, f, ref_amp, ref_phase, rng=rng, **kwargs), channels,
                      force_signal, f if given else None, label=f"synthetic {f} Hz")
