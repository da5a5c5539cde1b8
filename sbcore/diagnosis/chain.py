"""What small errors of the measurement chain can do to a model that is right.

Every channel's chain (transducer, conditioning amplifier, anti-aliasing filter, the
acquisition's channel skew and channel-to-channel leakage) may carry, besides a
calibration error, a small delay (a phase lag that grows with frequency), a gain that
drifts slowly with frequency and cross-talk of the reference.  A
campaign whose *baseline* misses the data beyond the noise only by such errors is a null:
nothing of the damper is missing.  :func:`chain_allowance` refits, per channel of each
recording, the residual of a model with a bounded complex gain, a bounded delay
(:data:`MAX_DELAY_S`), a bounded gain slope in log-frequency (:data:`MAX_GAIN_SLOPE`) and
a bounded cross-talk of the reference (:data:`MAX_CROSSTALK`: the reference's signal
leaking into the channel, a small real constant added to its transmissibility, which
matters where the response is small) — structural physics changes a response near its
resonances, not as a straight line in frequency or a constant, so it is not absorbed —
and says whether the model then explains every
recording within its noise (the ladder's rule, :func:`~.decide.channels_explained`).
The ladder asks it only where no effect was adopted and the baseline does not explain
the data (:mod:`.ladder`): ``none`` then, with the chain's figures in words, instead of
``unexplained``.  A one-channel artefact beyond these bounds (a 0.5 ms delay, a mounting
resonance, a high-pass filter's phase lead) stays unexplained.

**Noise larger than estimated.**  The noise is estimated robustly from the recordings
(:mod:`sbcore.quality`): heavy-tailed reading errors or a few outliers make the true
noise larger than that estimate, and a right model then misses "beyond the noise" — by
white noise.  A model's misfit is smooth in frequency (it spans a resonance's width,
several steps), noise is not; :func:`smooth_excess` separates the two with a running
mean.  Where what is left after the chain's errors is white (:data:`WHITE_SMOOTH`,
:data:`WHITE_SMOOTH_CHANNEL`) the null is one too.  On the suites, the nulls that needed
this left 0.015-0.031 per point smooth (0.13 at most in a channel); every part the model
lacks, base rocking, air damping and one-channel artefact left 0.66 or more (1.5 or more
in its worst channel).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import lsq_linear, minimize_scalar

from ..fitting.problem import MAX_GAIN_PHASE_DEG, MAX_GAIN_REL
from .sweep import SWEEP_PARAMETERS, RecordingSweep, sweep_fit
from .unexplained import ChannelResidual, log_ratio

__all__ = ["MAX_CROSSTALK", "MAX_DELAY_S", "MAX_GAIN_SLOPE", "SMOOTH_WINDOW", "WHITE_SMOOTH",
           "WHITE_SMOOTH_CHANNEL", "ChainAllowance", "ChannelChain", "chain_allowance",
           "smooth_excess"]

#: a channel's delay at most [s] (an anti-aliasing filter's group delay, channel skew):
#: a second-order Butterworth filter's is sqrt(2) / (2 pi f_c), 0.3 ms for a corner at
#: 750 Hz (0.37 of a 2 kHz acquisition's sample rate)
MAX_DELAY_S = 3e-4
#: a channel's gain drift at most, relative per e-fold of frequency
MAX_GAIN_SLOPE = 0.02
#: steps of the running mean that separates a smooth misfit from noise (smooth_excess)
SMOOTH_WINDOW = 5
#: what is left is noise when its smooth part is at most this per point (the misfit's rms
#: below 0.45 of the noise's) over the campaign ...
WHITE_SMOOTH = 0.2
#: ... and at most this in every channel of every recording (0.7 of the noise's)
WHITE_SMOOTH_CHANNEL = 0.5
#: the reference's cross-talk into a channel at most, relative to the channel's largest
#: reading (-54 dB; with each channel ranged to its largest signal, a leak of this much
#: of the reference's range adds at most this times the largest transmissibility)
MAX_CROSSTALK = 2e-3
#: points of the grid over the cross-talk's bound that brackets its Brent search
CROSSTALK_GRID = 9
#: parameters of a channel's chain (gain, phase, delay, slope, cross-talk)
CHAIN_PARAMETERS = 5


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
    crosstalk : float
        The real constant added to the channel's transmissibility, relative to its
        largest reading (the reference leaking into it).
    chi2, points : float, int
        Chi-square of the residual after the chain errors, and its real residuals.
    smooth_chi2 : float
        The part of ``chi2`` that is smooth in frequency (:func:`smooth_excess`): a
        misfit of the model, not noise.
    """

    dataset: str
    channel: str
    delay_s: float
    gain_slope: float
    crosstalk: float
    chi2: float
    points: int
    smooth_chi2: float


@dataclass(frozen=True)
class ChainAllowance:
    """The model with every channel's chain errors fitted.

    Attributes
    ----------
    channels : tuple of ChannelChain
    reduced_chi2 : float
        Over the campaign, counting ``model_parameters`` and :data:`CHAIN_PARAMETERS` per
        channel of each recording as fitted.
    bounded : bool
        Reduced chi-square at most ``chi2_explained`` and no channel beyond its noise.
    smooth_per_point : float
        The smooth part of the chi-square (:attr:`ChannelChain.smooth_chi2`) per real
        residual over the campaign: the model's misfit in units of the noise variance.
    white : bool
        The residual left is noise, larger than estimated: its smooth part is at most
        :data:`WHITE_SMOOTH` per point over the campaign and :data:`WHITE_SMOOTH_CHANNEL`
        in every channel.
    corrected : tuple of ChannelResidual
        The channels given, each model seen through its channel's fitted chain errors
        (times the factor, plus the cross-talk; a channel too short to fit as it was):
        what a model that is right misses of them is what the chains' errors cannot make.
    """

    channels: tuple[ChannelChain, ...]
    reduced_chi2: float
    bounded: bool
    smooth_per_point: float
    white: bool
    corrected: tuple[ChannelResidual, ...]
    sweeps: tuple[RecordingSweep, ...] = ()

    @property
    def explains(self) -> bool:
        """The chain's errors explain the misfit (``bounded``), or what is left is noise
        (``white``)."""
        return self.bounded or self.white

    def figures(self) -> str:
        """The largest delay, gain slope and cross-talk it took, and the reduced
        chi-square."""
        d = max(self.channels, key=lambda c: abs(c.delay_s))
        s = max(self.channels, key=lambda c: abs(c.gain_slope))
        x = max(self.channels, key=lambda c: abs(c.crosstalk))
        swept = ""
        if self.sweeps:
            r = max(self.sweeps, key=lambda w: abs(w.rate_oct_per_min))
            h = max(self.sweeps, key=lambda w: abs(w.shift))
            swept = (f"; a sweep of up to {abs(r.rate_oct_per_min):.2f} octave/min "
                     f"({'up' if r.rate_oct_per_min >= 0 else 'down'}, {r.dataset}) and "
                     f"frequencies read off by up to {100 * abs(h.shift):.2f} % "
                     f"({h.dataset})")
        return (f"a delay of up to {1e3 * abs(d.delay_s):.2f} ms, on {d.channel} in "
                f"{d.dataset}; a gain drift of up to {100 * abs(s.gain_slope):.1f} % per "
                f"e-fold of frequency, on {s.channel} in {s.dataset}; cross-talk of the "
                f"reference of up to {100 * abs(x.crosstalk):.2f} % of the largest reading, "
                f"on {x.channel} in {x.dataset}{swept}; reduced chi-square "
                f"{self.reduced_chi2:.2f} with them")

    def words(self) -> str:
        """What the chains' errors explain, with :meth:`figures`, in words."""
        text = (f"the recordings differ from the model only as small errors of the "
                f"measurement chains would make them ({self.figures()})")
        if not self.bounded:  # explained only as noise larger than estimated
            text += (f" and as noise somewhat larger than estimated from the recordings "
                     f"(heavier-tailed, or a few outliers): the part of what is left that is "
                     f"smooth in frequency, as a missing effect would make it, is "
                     f"{100 * self.smooth_per_point:.0f} % of the noise variance")
        return text + ": nothing of the damper is missing"


def _channel(ch: ChannelResidual) -> tuple[ChannelChain, np.ndarray]:
    """The bounded chain errors fitted to ``ch``, and its model seen through them.

    The data are ``model x factor + x``, the factor's ``ln`` a gain and a slope in
    log-frequency (real part), a phase and a delay (imaginary part), ``x`` the
    cross-talk: for a given ``x``, ``ln((data - x) / model)`` is linear in the factor's
    four parameters (a bounded linear least-squares solve,
    :func:`scipy.optimize.lsq_linear`, each parameter scaled to its bound); ``x`` itself,
    one number, is found by a grid over its bound and a bounded Brent search beside the
    grid's best point."""
    f = np.asarray(ch.frequency_hz, float)
    data, model = np.asarray(ch.data, complex), np.asarray(ch.model, complex)
    wm, wp = ch.weights()
    lf = np.log(f / np.exp(np.mean(np.log(f))))
    omega = 2 * np.pi * f
    zero, one = np.zeros_like(f), np.ones_like(f)
    bounds = np.array([np.log1p(MAX_GAIN_REL), MAX_GAIN_SLOPE, np.deg2rad(MAX_GAIN_PHASE_DEG),
                       MAX_DELAY_S])
    A = np.vstack([np.column_stack([one, lf, zero, zero]) * wm[:, None],
                   np.column_stack([zero, zero, one, omega]) * wp[:, None]]) * bounds

    def solve(x: float) -> tuple[np.ndarray, np.ndarray]:
        """The factor's scaled parameters for cross-talk ``x`` and the weighted residual
        (magnitude rows, then phase rows)."""
        y = log_ratio(data - x, model)
        b = np.concatenate([y.real * wm, y.imag * wp])
        u = lsq_linear(A, b, bounds=(-1.0, 1.0)).x
        return u, b - A @ u

    def cost(x: float) -> float:
        return float(np.sum(solve(x)[1] ** 2))

    largest = float(np.max(np.abs(data[np.isfinite(data)]), initial=0.0))
    xb = MAX_CROSSTALK * largest
    x = 0.0
    if xb > 0:
        grid = np.linspace(-xb, xb, CROSSTALK_GRID)
        costs = [cost(float(g)) for g in grid]
        k = int(np.argmin(costs))
        lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
        best = minimize_scalar(cost, bounds=(lo, hi), method="bounded",
                               options={"xatol": 1e-4 * xb})
        x = float(best.x) if best.fun <= costs[k] else float(grid[k])
    u, r = solve(x)
    a, slope, c, lead = (u * bounds).tolist()
    factor = (a + slope * lf) + 1j * (c + lead * omega)
    rm, rp = r[:f.size], r[f.size:]
    order = np.argsort(f, kind="stable")
    chain = ChannelChain(ch.dataset, ch.channel, -lead, slope,
                         x / largest if largest > 0 else 0.0, float(np.sum(r**2)), 2 * f.size,
                         smooth_excess(rm[order]) + smooth_excess(rp[order]))
    return chain, model * np.exp(factor) + x


def smooth_excess(r: np.ndarray, window: int = SMOOTH_WINDOW) -> float:
    """The chi-square of the part of the weighted residual ``r`` (in frequency order)
    that is smooth over ``window`` steps.

    A running mean over ``window`` steps keeps ``1 / window`` of white noise's power and
    nearly all of a misfit that changes slowly from step to step (a model's misfit spans
    a resonance's width, several steps).  With ``S`` the running mean's power and ``T``
    the residual's, the misfit's is ``(S - T / window) / (1 - 1 / window)`` (clipped at
    0).  Noise heavier-tailed than the estimate assumed, or outliers, inflate ``T`` but
    not this: a lone spike spreads into ``window`` steps of a ``window``-th of its size.
    """
    n = r.size
    if n < 2 * window:
        return float(np.sum(r**2))  # too short to tell: all of it counts
    kernel = np.ones(window) / window
    s = np.convolve(r, kernel, mode="valid")
    inner = r[window // 2: n - window // 2]  # the steps the running mean covers
    S, T = float(np.sum(s**2)), float(np.sum(inner**2))
    share = max(S - T / window, 0.0) / (1.0 - 1.0 / window)
    return share * n / inner.size


def chain_allowance(channels: Sequence[ChannelResidual], model_parameters: int,
                    chi2_explained: float, flag_sigma: float, *,
                    derivatives: Sequence[tuple[np.ndarray, np.ndarray]] | None = None
                    ) -> ChainAllowance:
    """Every channel's residual refitted with its chain's errors (module docstring);
    ``model_parameters``: the model's own; ``chi2_explained`` and ``flag_sigma``: the
    ladder's rule for "within the noise" (:func:`~.decide.channels_explained`).

    ``derivatives``: per channel, the model's derivatives in log-frequency
    (:func:`~.sweep.model_derivatives`); given, each recording's sweep (its transient and
    a frequency read off, :mod:`.sweep`) is fitted first, and the chains on top of it."""
    sweeps: tuple[RecordingSweep, ...] = ()
    if derivatives is not None:
        sweeps, swept = sweep_fit(channels, derivatives)
        channels = swept
    fits = [_channel(ch) if np.size(ch.frequency_hz) >= 4 else None for ch in channels]
    fitted = tuple(fit[0] for fit in fits if fit is not None)
    corrected = tuple(ch if fit is None else replace(ch, model=fit[1])
                      for ch, fit in zip(channels, fits, strict=True))
    n = sum(c.points for c in fitted)
    p = model_parameters + CHAIN_PARAMETERS * len(fitted) + SWEEP_PARAMETERS * len(sweeps)
    total = sum(c.chi2 for c in fitted)
    reduced = total / (n - p) if n > p else float("inf")
    each = all(not (c.chi2 > chi2_explained * (c.points - CHAIN_PARAMETERS)
                    and c.chi2 - c.points > flag_sigma * np.sqrt(2.0 * c.points))
               for c in fitted)
    smooth = sum(c.smooth_chi2 for c in fitted) / n if n else float("inf")
    white = bool(fitted) and smooth <= WHITE_SMOOTH and all(
        c.smooth_chi2 <= WHITE_SMOOTH_CHANNEL * c.points for c in fitted)
    bounded = bool(fitted) and reduced <= chi2_explained and each
    return ChainAllowance(fitted, reduced, bounded, smooth, white, corrected, sweeps)
