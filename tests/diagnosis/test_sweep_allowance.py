"""The sweep's allowance (:mod:`sbcore.diagnosis.sweep`): a resonance read on a continuous
sweep, simulated exactly in time, is the steady state plus the first-order terms the
allowance fits, and the fit recovers the sweep's rate and a tachometer's shift."""

from __future__ import annotations

import numpy as np

from sbcore.diagnosis.sweep import STEP, log_derivatives, sweep_fit
from sbcore.diagnosis.unexplained import ChannelResidual

from .ladder_holdout8 import Sweep, SweptRig, _schedule, _window

FN, ZETA, FS = 10.0, 0.02, 512.0


def _h(f: np.ndarray) -> np.ndarray:
    """A base-excited resonance's absolute transmissibility (e^{i omega t})."""
    r = f / FN
    return (1 + 2j * ZETA * r) / (1 - r * r + 2j * ZETA * r)


def _swept(rate: float, lag_s: float, f_rep: np.ndarray) -> np.ndarray:
    """Readings of ``_h`` at ``f_rep`` (increasing, evenly spaced) on a logarithmic sweep
    of ``rate`` octave/min (upward if positive), exact in time (FFT of the whole sweep),
    a Hann-weighted demodulation over 8 cycles at the moment a tachometer lagging
    ``lag_s`` reports each frequency (the eighth holdout's schedule and window)."""
    sweep = Sweep(sample_rate_hz=FS, cam_octaves_per_minute=abs(rate), window_cycles=8.0,
                  window_min_s=0.0)
    rig = SweptRig("cam", 1.0, (float(f_rep[0]), float(f_rep[-1]), float(f_rep[1] - f_rep[0])),
                   force=False, direction="up" if rate > 0 else "down")
    t, _, phase, f0, k = _schedule(rig, sweep)
    fade = np.clip(t / 2, 0, 1) * np.clip((t[-1] - t) / 2, 0, 1)
    x = np.concatenate([fade * np.cos(phase), np.zeros(int(20 * FS))])
    fk = np.maximum(np.fft.rfftfreq(x.size, 1 / FS), 1e-3)
    y = np.fft.irfft(np.fft.rfft(x) * _h(fk), x.size)[: t.size]
    t_rep = np.log2(f_rep / f0) / k + lag_s
    out = np.empty(f_rep.size, complex)
    for j, (tc, f) in enumerate(zip(t_rep, f_rep, strict=True)):
        sl, w = _window(t, float(tc), float(f), sweep)
        demod = np.exp(-1j * phase[sl])
        out[j] = np.sum(w * y[sl] * demod) / np.sum(w * fade[sl] * np.cos(phase[sl]) * demod)
    return out


def _channel(f: np.ndarray, data: np.ndarray) -> ChannelResidual:
    return ChannelResidual("sweep.csv", "acc", f, data, _h(f), 1e-3, 1e-3)


def test_the_fit_recovers_a_sweeps_rate_and_a_tachometers_shift() -> None:
    f = np.linspace(6.0, 16.0, 81)
    deriv = log_derivatives(_h(f * (1 - STEP)), _h(f), _h(f * (1 + STEP)))
    for rate, lag in ((0.05, 0.0), (-0.05, 0.0), (0.05, 3.0)):
        data = _swept(rate, lag, f)
        (sweep,), (corrected,) = sweep_fit([_channel(f, data)], [deriv])
        shift = 2.0 ** (rate / 60.0 * lag) - 1.0
        assert abs(sweep.rate_oct_per_min - rate) < 0.1 * abs(rate)
        assert abs(sweep.shift - shift) < 2e-4
        before = np.max(np.abs(data - _h(f)))
        after = np.max(np.abs(data - corrected.model))
        assert before > 0.3  # the sweep's transient: 1 % of the peak (25) or more
        assert after < 0.1 * before


def test_what_is_left_is_second_order_in_the_rate() -> None:
    f = np.linspace(6.0, 16.0, 81)
    deriv = log_derivatives(_h(f * (1 - STEP)), _h(f), _h(f * (1 + STEP)))
    left = []
    for rate in (0.05, 0.1):
        data = _swept(rate, 0.0, f)
        _, (corrected,) = sweep_fit([_channel(f, data)], [deriv])
        left.append(np.max(np.abs(data - corrected.model)))
    assert 3.0 < left[1] / left[0] < 5.0  # twice the rate, four times what is left


def test_a_steady_state_reading_gives_no_sweep() -> None:
    f = np.linspace(6.0, 16.0, 81)
    deriv = log_derivatives(_h(f * (1 - STEP)), _h(f), _h(f * (1 + STEP)))
    rng = np.random.default_rng(7)
    data = _h(f) * (1 + 1e-3 * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size)))
    (sweep,), _ = sweep_fit([_channel(f, data)], [deriv])
    assert abs(sweep.rate_oct_per_min) < 0.01
    assert abs(sweep.shift) < 1e-4
