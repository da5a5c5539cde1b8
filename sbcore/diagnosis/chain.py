"""What small errors of the measurement chain can do to a model that is right.

Every channel's chain (transducer, conditioning amplifier, anti-aliasing filter, the
acquisition's channel skew) may carry, besides a calibration error, a small delay (a
phase lag that grows with frequency) and a gain that drifts slowly with frequency.  A
campaign whose *baseline* misses the data beyond the noise only by such errors is a null:
nothing of the damper is missing.  :func:`chain_allowance` refits, per channel of each
recording, the residual of a model with a bounded complex gain, a bounded delay
(:data:`MAX_DELAY_S`) and a bounded gain slope in log-frequency (:data:`MAX_GAIN_SLOPE`) —
structural physics changes a response near its resonances, not as a straight line in
frequency, so it is not absorbed — and says whether the model then explains every
recording within its noise (the ladder's rule, :func:`~.decide.channels_explained`).
The ladder asks it only where no effect was adopted and the baseline does not explain
the data (:mod:`.ladder`): ``none`` then, with the chain's figures in words, instead of
``unexplained``.  A one-channel artefact beyond these bounds (a 0.5 ms delay, a mounting
resonance, a high-pass filter's phase lead) stays unexplained.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..fitting.problem import MAX_GAIN_PHASE_DEG, MAX_GAIN_REL
from .unexplained import ChannelResidual

__all__ = ["MAX_DELAY_S", "MAX_GAIN_SLOPE", "ChainAllowance", "ChannelChain",
           "chain_allowance"]

#: a channel's delay at most [s] (an anti-aliasing filter's group delay, channel skew)
MAX_DELAY_S = 2e-4
#: a channel's gain drift at most, relative per e-fold of frequency
MAX_GAIN_SLOPE = 0.02
#: parameters of a channel's chain (gain, phase, delay, slope)
CHAIN_PARAMETERS = 4


@dataclass(frozen=True)
class ChannelChain:
    """The chain errors fitted to one channel of one recording.

    Attributes
    ----------
    dataset, channel : str
    delay_s : float
        Positive: the data lag the model.
    gain_slope : float
        Relative gain change per e-fold of frequency.
    chi2, points : float, int
        Chi-square of the residual after the chain errors, and its real residuals.
    """

    dataset: str
    channel: str
    delay_s: float
    gain_slope: float
    chi2: float
    points: int


@dataclass(frozen=True)
class ChainAllowance:
    """The model with every channel's chain errors fitted.

    Attributes
    ----------
    channels : tuple of ChannelChain
    reduced_chi2 : float
        Over the campaign, counting ``model_parameters`` and :data:`CHAIN_PARAMETERS` per
        channel of each recording as fitted.
    explains : bool
        Reduced chi-square at most ``chi2_explained`` and no channel beyond its noise.
    """

    channels: tuple[ChannelChain, ...]
    reduced_chi2: float
    explains: bool

    def words(self) -> str:
        """The largest delay and gain slope it took, in words."""
        d = max(self.channels, key=lambda c: abs(c.delay_s))
        s = max(self.channels, key=lambda c: abs(c.gain_slope))
        return (f"the recordings differ from the model only as small errors of the "
                f"measurement chains would make them (a delay of up to {1e3 * abs(d.delay_s):.2f} "
                f"ms, on {d.channel} in {d.dataset}; a gain drift of up to "
                f"{100 * abs(s.gain_slope):.1f} % per e-fold of frequency, on {s.channel} in "
                f"{s.dataset}; reduced chi-square {self.reduced_chi2:.2f} with them): "
                f"nothing of the damper is missing")


def _bounded_line(y: np.ndarray, w: np.ndarray, x: np.ndarray, offset_bound: float,
                  slope_bound: float) -> tuple[float, float]:
    """Weighted least-squares ``y ~ a + b x`` with ``|a| <= offset_bound`` and
    ``|b| <= slope_bound`` (a clipped coefficient fixed and the other refitted)."""
    A = np.column_stack([np.ones_like(x), x]) * w[:, None]
    a, b = np.linalg.lstsq(A, y * w, rcond=None)[0]
    if abs(b) > slope_bound:
        b = float(np.clip(b, -slope_bound, slope_bound))
        a = float(np.sum(w**2 * (y - b * x)) / np.sum(w**2))
    if abs(a) > offset_bound:
        a = float(np.clip(a, -offset_bound, offset_bound))
        b = float(np.clip(np.sum(w**2 * x * (y - a)) / np.sum(w**2 * x**2),
                          -slope_bound, slope_bound))
    return float(a), float(b)


def _channel(ch: ChannelResidual) -> ChannelChain:
    f = np.asarray(ch.frequency_hz, float)
    z = ch.log_ratio()
    wm = 1.0 / np.broadcast_to(np.asarray(ch.sigma_magnitude, float), f.shape)
    wp = 1.0 / np.broadcast_to(np.asarray(ch.sigma_phase_rad, float), f.shape)
    lf = np.log(f / np.exp(np.mean(np.log(f))))
    a, slope = _bounded_line(z.real, wm, lf, np.log1p(MAX_GAIN_REL), MAX_GAIN_SLOPE)
    omega = 2 * np.pi * f
    c, lead = _bounded_line(z.imag, wp, omega, np.deg2rad(MAX_GAIN_PHASE_DEG), MAX_DELAY_S)
    rm = (z.real - a - slope * lf) * wm
    rp = (z.imag - c - lead * omega) * wp
    return ChannelChain(ch.dataset, ch.channel, -lead, slope,
                        float(np.sum(rm**2) + np.sum(rp**2)), 2 * f.size)


def chain_allowance(channels: Sequence[ChannelResidual], model_parameters: int,
                    chi2_explained: float, flag_sigma: float) -> ChainAllowance:
    """Every channel's residual refitted with its chain's errors (module docstring);
    ``model_parameters``: the model's own; ``chi2_explained`` and ``flag_sigma``: the
    ladder's rule for "within the noise" (:func:`~.decide.channels_explained`)."""
    fitted = tuple(_channel(ch) for ch in channels if np.size(ch.frequency_hz) >= 4)
    n = sum(c.points for c in fitted)
    p = model_parameters + CHAIN_PARAMETERS * len(fitted)
    total = sum(c.chi2 for c in fitted)
    reduced = total / (n - p) if n > p else float("inf")
    each = all(not (c.chi2 > chi2_explained * (c.points - CHAIN_PARAMETERS)
                    and c.chi2 - c.points > flag_sigma * np.sqrt(2.0 * c.points))
               for c in fitted)
    return ChainAllowance(fitted, reduced, bool(fitted) and reduced <= chi2_explained and each)
