"""Noise level of a stepped-sine recording, estimated from the data itself.

A measured frequency response is a smooth curve plus reading noise.  With steps fine
enough that the curve is nearly linear over three neighbouring steps, the second
difference ``d2[k] = x[k+1] - 2 x[k] + x[k-1]`` removes the curve and leaves
``e[k+1] - 2 e[k] + e[k-1]``; for white noise of standard deviation ``sigma`` its variance
is ``(1 + 4 + 1) sigma^2 = 6 sigma^2``.  Resonances and anti-resonances, where the curve is
not locally linear, give a few large second differences, so the spread is taken
robustly: a low quantile of ``|d2 x - median(d2 x)|`` (the 30 % quantile, divided by that
of a standard normal's absolute value, 0.385) is insensitive to up to about half the steps
being near a resonance.

Applied to ``ln|H|`` (relative magnitude noise) and to the unwrapped phase of every
channel.  :func:`noise_level` reports it for an engineer (the recordings list of the
GUI, ``sbcore info``); the diagnosis pools it over recordings of one channel and floors it
(:func:`pooled_noise`) so that noise-free synthetic data do not give zero weights, and
refines it from a fitted model's residuals (:func:`residual_noise`).

**An additive noise floor.**  A transducer's own electrical noise (and the quantisation of
the acquisition) adds to each reading a complex error of roughly constant size ``F``
whatever the reading: relative to a reading of magnitude ``L`` it is ``F / L``, large where
the response is small (anti-resonances, the low-frequency end of a cam run whose base
acceleration grows with the square of the frequency).  The noise of one reading is then

    sigma_mag^2 = rel^2 + (F / L)^2,      sigma_phase^2 = phi^2 + (F / L)^2,

``F`` being the standard deviation of each (real, imaginary) component.
:func:`floor_noise` estimates ``rel``, ``phi`` (shared by the recordings of one channel) and
``F`` (one per recording: the input range is set per run) by maximum likelihood from the
second differences of a smooth model's residuals, whose variance is ``6 rel^2 + F^2 w_k``
with ``w_k = 1/L_{k-1}^2 + 4/L_k^2 + 1/L_{k+1}^2``.  A floor is adopted only when it is
significant (:data:`FLOOR_LR`) and what it explains is white noise
(:data:`FLOOR_WHITENESS`): the second differences of white noise are correlated with
their neighbours by -2/3, those of a model's misfit (smooth over several steps) are not,
so a misfit of the model is never taken for a floor.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "NoiseEstimate", "noise_level", "ChannelNoise", "MAGNITUDE_FLOOR", "PHASE_FLOOR_RAD",
    "estimate_noise", "pooled_noise", "clipped_sigma", "residual_noise", "robust_sigma",
    "second_differences", "floor_noise", "FLOOR_LR", "FLOOR_WHITENESS", "FLOOR_MIN_STEPS",
]

@dataclass(frozen=True)
class NoiseEstimate:
    """Noise level of one channel of a recording.

    Attributes
    ----------
    channel : str
        Sensor name, or ``"force"`` for the clamp force.
    magnitude_rel : float
        Standard deviation of the natural log of the magnitude, i.e. the relative magnitude
        error of one reading (0.02 = 2 %); ``nan`` with fewer than 3 steps.
    phase_deg : float
        Standard deviation of the phase [deg]; ``nan`` with fewer than 3 steps.
    steps : int
        Number of frequency steps used.
    """

    channel: str
    magnitude_rel: float
    phase_deg: float
    steps: int


def noise_level(recording: object) -> tuple[NoiseEstimate, ...]:
    """Noise of every channel of a stepped-sine recording, from the recording alone.

    Parameters
    ----------
    recording : SteppedSine
        Estimated on the transmissibility (sensor / reference) of each sensor and on the
        clamp force per base acceleration when the recording has a force channel.

    Returns
    -------
    tuple of NoiseEstimate
        One per sensor in file order, then ``"force"``.

    Notes
    -----
    The magnitude noise is estimated on ``ln |T|`` (a relative error), the phase noise on
    the unwrapped phase.  The transmissibility carries the noise of both the sensor and
    the reference reading.  The estimate is biased upwards when the steps are coarse
    compared with the resonance widths (then the curve itself is not locally linear).
    """
    rec = recording
    series: list[tuple[str, np.ndarray]] = [
        (name, np.asarray(rec.transmissibility(name)))  # type: ignore[attr-defined]
        for name in rec.channel_names  # type: ignore[attr-defined]
    ]
    if rec.force is not None:  # type: ignore[attr-defined]
        series.append(("force", np.asarray(
            rec.force_per_base_acceleration())))  # type: ignore[attr-defined]
    out = []
    for name, values in series:
        dm, dp = _differences(np.asarray(rec.frequency_hz), values)  # type: ignore[attr-defined]
        out.append(NoiseEstimate(name, robust_sigma(dm, differenced=True),
                                 float(np.degrees(robust_sigma(dp, differenced=True))),
                                 int(values.size)))
    return tuple(out)


#: lowest relative magnitude noise accepted (0.2 %)
MAGNITUDE_FLOOR = 2e-3
#: lowest phase noise accepted [rad] (0.1 deg)
PHASE_FLOOR_RAD = float(np.deg2rad(0.1))
_QUANTILE = 0.3
_QUANTILE_TO_SIGMA = 1.0 / 0.3853


@dataclass(frozen=True)
class ChannelNoise:
    """Noise standard deviations of one channel of one recording.

    Attributes
    ----------
    magnitude_rel : float
        Standard deviation of ``ln|H|`` (relative magnitude noise, e.g. 0.02 = 2 %).
    phase_rad : float
        Standard deviation of the phase [rad].
    points : int
        Steps the estimate is based on.
    floor : float
        Additive noise floor: standard deviation of each (real, imaginary) component of
        an additive complex error of every reading, in the reading's units (m/s^2 for an
        accelerometer, N for the force); 0 when none is found (:func:`floor_noise`).
    floor_rel : float
        The floor relative to the recording's median reading (for reports).
    """

    magnitude_rel: float
    phase_rad: float
    points: int
    floor: float = 0.0
    floor_rel: float = 0.0

    @property
    def phase_deg(self) -> float:
        """Phase noise [deg]."""
        return float(np.rad2deg(self.phase_rad))

    def sigmas(self, level: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Noise standard deviations of ``ln|H|`` and of the phase [rad] of readings of
        magnitude ``level`` (m,) (in the units of :attr:`floor`); with no floor, the
        constants broadcast to (m,)."""
        level = np.asarray(level, dtype=float)
        extra = (self.floor / level) ** 2 if self.floor > 0 else np.zeros(level.shape)
        return (np.sqrt(self.magnitude_rel ** 2 + extra),
                np.sqrt(self.phase_rad ** 2 + extra))


def second_differences(x: np.ndarray) -> np.ndarray:
    """``x[i-1] - 2 x[i] + x[i+1]`` of a sequence in frequency order; (n - 2,)."""
    x = np.asarray(x, dtype=float)
    return x[:-2] - 2.0 * x[1:-1] + x[2:]


def robust_sigma(x: np.ndarray, *, differenced: bool = False) -> float:
    """Noise standard deviation of a smooth sequence ``x`` from its second differences.

    Parameters
    ----------
    x : ndarray (n,)
        Samples in frequency order, ``n >= 4`` (or their second differences when
        ``differenced``, at least 2).
    differenced : bool
        ``x`` already holds second differences (possibly pooled from several channels).

    Returns
    -------
    float
        ``q30(|d2 x - median(d2 x)|) / (0.385 sqrt(6))``; ``nan`` for too few samples.
    """
    x = np.asarray(x, dtype=float)
    d2 = x if differenced else (second_differences(x) if x.size >= 4 else x[:0])
    if d2.size < 2:
        return float("nan")
    spread = float(np.quantile(np.abs(d2 - np.median(d2)), _QUANTILE))
    return _QUANTILE_TO_SIGMA * spread / np.sqrt(6.0)


def _differences(frequency_hz: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    order = np.argsort(np.asarray(frequency_hz, dtype=float))
    v = np.asarray(values, dtype=complex)[order]
    with np.errstate(divide="ignore"):
        logm = np.log(np.abs(v))
    ok = np.isfinite(logm)
    if np.count_nonzero(ok) < 4:
        return np.zeros(0), np.zeros(0)
    return second_differences(logm[ok]), second_differences(np.unwrap(np.angle(v[ok])))


def pooled_noise(series: list[tuple[np.ndarray, np.ndarray]]) -> ChannelNoise:
    """Noise common to several recordings of one channel (same sensor, same rig).

    The second differences of every series are pooled before the robust spread is
    taken, which makes the estimate several times more precise than one recording's.

    Parameters
    ----------
    series : list of (frequency_hz, complex values)
        One entry per recording of the channel.
    """
    parts = [_differences(f, v) for f, v in series]
    dm = np.concatenate([p[0] for p in parts]) if parts else np.zeros(0)
    dp = np.concatenate([p[1] for p in parts]) if parts else np.zeros(0)
    sm = robust_sigma(dm, differenced=True)
    sp = robust_sigma(dp, differenced=True)
    sm = MAGNITUDE_FLOOR if not np.isfinite(sm) else max(sm, MAGNITUDE_FLOOR)
    sp = PHASE_FLOOR_RAD if not np.isfinite(sp) else max(sp, PHASE_FLOOR_RAD)
    return ChannelNoise(float(sm), float(sp), int(dm.size + 2 * len(parts)))


def estimate_noise(frequency_hz: np.ndarray, values: np.ndarray) -> ChannelNoise:
    """Noise of one complex channel (transmissibility or force per base acceleration).

    Parameters
    ----------
    frequency_hz : ndarray (n,)
        Step frequencies [Hz] in either order.
    values : ndarray of complex (n,)
        The channel at those steps (any units; only ratios matter).

    Returns
    -------
    ChannelNoise
        Floored at :data:`MAGNITUDE_FLOOR` and :data:`PHASE_FLOOR_RAD`.
    """
    return pooled_noise([(frequency_hz, values)])


def clipped_sigma(d2: np.ndarray, *, clip: float = 3.0, iterations: int = 6) -> float:
    """Noise standard deviation from second differences by iterative 3-sigma clipping.

    More efficient than the quantile of :func:`robust_sigma` for nearly Gaussian second
    differences (a smooth model's residuals), still robust to a few outliers.

    Parameters
    ----------
    d2 : ndarray
        Second differences (pooled).
    clip : float
        Clipping threshold in standard deviations.
    iterations : int
        Clipping passes.
    """
    d2 = np.asarray(d2, dtype=float)
    if d2.size < 4:
        return float("nan")
    centre = float(np.median(d2))
    s = 1.4826 * float(np.median(np.abs(d2 - centre)))
    if s == 0:
        return 0.0
    # std of a standard normal truncated at +/- clip, to undo the clipping bias
    from scipy.stats import truncnorm

    shrink = float(truncnorm.std(-clip, clip))
    for _ in range(iterations):
        keep = np.abs(d2 - centre) < clip * s
        if np.count_nonzero(keep) < 4:
            break
        centre = float(np.mean(d2[keep]))
        s = float(np.std(d2[keep])) / shrink
    return s / np.sqrt(6.0)


def residual_noise(frequency_hz_list: list[np.ndarray], log_ratios: list[np.ndarray]
                   ) -> ChannelNoise:
    """Noise of a channel from the second differences of a smooth model's residuals.

    The model removes the resonances' curvature, and any remaining misfit of the model
    is smooth over frequency, so its second differences are small: what is left is the
    measurement noise, estimated efficiently by :func:`clipped_sigma`.

    Parameters
    ----------
    frequency_hz_list : list of ndarray
        Frequencies of each recording of the channel [Hz].
    log_ratios : list of complex ndarray
        ``log(model / data)`` at those frequencies (real: log-magnitude, imaginary:
        phase difference [rad]).
    """
    dm, dp = [], []
    for f, z in zip(frequency_hz_list, log_ratios, strict=True):
        order = np.argsort(np.asarray(f, dtype=float))
        z = np.asarray(z, dtype=complex)[order]
        if z.size < 4:
            continue
        dm.append(second_differences(z.real))
        dp.append(second_differences(np.unwrap(z.imag)))
    if not dm:
        return ChannelNoise(MAGNITUDE_FLOOR, PHASE_FLOOR_RAD, 0)
    sm = clipped_sigma(np.concatenate(dm))
    sp = clipped_sigma(np.concatenate(dp))
    return ChannelNoise(max(float(sm), MAGNITUDE_FLOOR), max(float(sp), PHASE_FLOOR_RAD),
                        int(sum(d.size + 2 for d in dm)))


#: a floor is adopted for a recording's channel only when the likelihood-ratio statistic
#: of the floor (twice the log-likelihood gain, divided by :data:`_OVERLAP`) exceeds this:
#: far beyond chance (chi-square with 1 degree of freedom: p ~ 5e-7)
FLOOR_LR = 25.0
#: ... and the second differences where the floor dominates the noise are white: their
#: lag-1 correlation (white noise: -2/3; a smooth misfit: about 0 or positive) at most this
FLOOR_WHITENESS = -0.4
#: ... over at least this many floor-dominated steps
FLOOR_MIN_STEPS = 20
#: neighbouring second differences share readings: the pseudo-likelihood of the
#: overlapping differences counts each reading's information 1 + 2 (rho1^2 + rho2^2)
#: times (rho1 = -4/6, rho2 = 1/6)
_OVERLAP = 1.0 + 2.0 * (16.0 + 1.0) / 36.0
_CLIP = 3.5


@dataclass(frozen=True)
class _Entry:
    re: np.ndarray      # second differences of the log-magnitude residual
    im: np.ndarray      # ... and of the unwrapped phase residual
    w: np.ndarray       # 1/L_{k-1}^2 + 4/L_k^2 + 1/L_{k+1}^2
    median_level: float


def _entry(frequency_hz: np.ndarray, z: np.ndarray, level: np.ndarray) -> _Entry:
    order = np.argsort(np.asarray(frequency_hz, dtype=float))
    z = np.asarray(z, dtype=complex)[order]
    lv = np.asarray(level, dtype=float)[order]
    ok = np.isfinite(z) & np.isfinite(lv) & (lv > 0)
    z, lv = z[ok], lv[ok]
    if z.size < 4:
        e = np.zeros(0)
        return _Entry(e, e, e, float(np.median(lv)) if lv.size else 1.0)
    inv = 1.0 / lv**2
    return _Entry(second_differences(z.real), second_differences(np.unwrap(z.imag)),
                  inv[:-2] + 4.0 * inv[1:-1] + inv[2:], float(np.median(lv)))


def _nll(theta: np.ndarray, entries: list[_Entry], masks: list[tuple[np.ndarray, np.ndarray]],
         free: list[bool]) -> float:
    a, b = np.exp(theta[0]), np.exp(theta[1])
    total = 0.0
    for i, (e, (mr, mi)) in enumerate(zip(entries, masks, strict=True)):
        c = np.exp(theta[2 + i]) if free[i] else 0.0
        vr = 6.0 * a + c * e.w[mr]
        vi = 6.0 * b + c * e.w[mi]
        total += float(np.sum(np.log(vr) + e.re[mr] ** 2 / vr)
                       + np.sum(np.log(vi) + e.im[mi] ** 2 / vi))
    return total


def _ml(entries: list[_Entry], masks: list[tuple[np.ndarray, np.ndarray]], free: list[bool],
        theta: np.ndarray) -> tuple[np.ndarray, float]:
    from scipy.optimize import minimize

    bounds = [(-40.0, 5.0), (-40.0, 5.0)] + [(-80.0, 30.0)] * len(entries)
    r = minimize(_nll, theta, args=(entries, masks, free), method="L-BFGS-B", bounds=bounds)
    return np.asarray(r.x, dtype=float), float(r.fun)


def _masks(entries: list[_Entry], theta: np.ndarray, free: list[bool]
           ) -> list[tuple[np.ndarray, np.ndarray]]:
    a, b = np.exp(theta[0]), np.exp(theta[1])
    out = []
    for i, e in enumerate(entries):
        c = np.exp(theta[2 + i]) if free[i] else 0.0
        out.append((np.abs(e.re) < _CLIP * np.sqrt(6.0 * a + c * e.w),
                    np.abs(e.im) < _CLIP * np.sqrt(6.0 * b + c * e.w)))
    return out


def _whiteness(e: _Entry, a: float, b: float, c: float) -> tuple[float, int]:
    """Lag-1 correlation of the standardised second differences where the floor
    dominates the noise (``c w_k > 6 a``), magnitude and phase pooled; and their count."""
    dominated = c * e.w > 6.0 * a
    pairs = dominated[:-1] & dominated[1:]
    if np.count_nonzero(pairs) < 3:
        return float("nan"), int(np.count_nonzero(dominated))
    xs, ys = [], []
    for d, rel in ((e.re, a), (e.im, b)):
        s = d / np.sqrt(6.0 * rel + c * e.w)
        xs.append(s[:-1][pairs])
        ys.append(s[1:][pairs])
    x, y = np.concatenate(xs), np.concatenate(ys)
    rho = float(np.sum(x * y) / np.sqrt(np.sum(x * x) * np.sum(y * y)))
    return rho, int(np.count_nonzero(dominated))


def floor_noise(frequency_hz_list: list[np.ndarray], log_ratios: list[np.ndarray],
                levels: list[np.ndarray]) -> tuple[ChannelNoise, ...]:
    """Relative noise and an additive noise floor of the recordings of one channel.

    Parameters
    ----------
    frequency_hz_list : list of ndarray
        Frequencies of each recording of the channel [Hz].
    log_ratios : list of complex ndarray
        ``log(model / data)`` of a smooth fitted model at those frequencies.
    levels : list of ndarray
        The magnitude of each reading (sensor: acceleration [m/s^2], force [N]) at those
        frequencies, e.g. the geometric mean of the measured and modelled magnitudes.

    Returns
    -------
    tuple of ChannelNoise
        One per recording: the relative magnitude and phase noise shared by all, the
        floor (:attr:`ChannelNoise.floor`) of each recording, 0 where none is adopted
        (see the module docstring: significance :data:`FLOOR_LR`, whiteness
        :data:`FLOOR_WHITENESS` over :data:`FLOOR_MIN_STEPS` steps).  The relative parts
        are not floored here (the caller bounds them).
    """
    from scipy.stats import truncnorm

    entries = [_entry(f, z, lv) for f, z, lv in zip(frequency_hz_list, log_ratios, levels,
                                                        strict=True)]
    n_points = int(sum(e.re.size + 2 for e in entries))
    sm = clipped_sigma(np.concatenate([e.re for e in entries]))
    sp = clipped_sigma(np.concatenate([e.im for e in entries]))
    if not (np.isfinite(sm) and np.isfinite(sp) and sm > 0 and sp > 0):
        return tuple(ChannelNoise(float(sm), float(sp), n_points) for _ in entries)
    # start: the floor equal to the relative noise at the median reading
    theta = np.array([np.log(sm**2), np.log(sp**2)]
                     + [np.log(6.0 * sm**2 / np.median(e.w)) if e.w.size else 0.0
                        for e in entries])
    free = [e.re.size >= 4 for e in entries]
    masks = [(np.ones(e.re.size, bool), np.ones(e.im.size, bool)) for e in entries]
    for _ in range(4):  # clip what lies beyond 3.5 sigma of the noise model, refit
        theta, _f = _ml(entries, masks, free, theta)
        masks = _masks(entries, theta, free)
    shrink2 = float(truncnorm.var(-_CLIP, _CLIP))  # the clipping's bias on a variance
    for _ in range(len(entries)):  # drop the floors that do not qualify, one at a time
        theta, best = _ml(entries, masks, free, theta)
        a, b = np.exp(theta[0]), np.exp(theta[1])
        worst, worst_lr = None, np.inf
        for i, e in enumerate(entries):
            if not free[i]:
                continue
            rho, n_dom = _whiteness(e, a, b, float(np.exp(theta[2 + i])))
            without = list(free)
            without[i] = False
            _t, f0 = _ml(entries, masks, without, theta)
            lr = 2.0 * (f0 - best) / _OVERLAP
            ok = lr > FLOOR_LR and n_dom >= FLOOR_MIN_STEPS and rho <= FLOOR_WHITENESS
            if not ok and lr < worst_lr:
                worst, worst_lr = i, lr
        if worst is None:
            break
        free[worst] = False
    theta, _f = _ml(entries, masks, free, theta)
    rel = float(np.sqrt(np.exp(theta[0]) / shrink2))
    ph = float(np.sqrt(np.exp(theta[1]) / shrink2))
    out = []
    for i, e in enumerate(entries):
        floor = float(np.sqrt(np.exp(theta[2 + i]) / shrink2)) if free[i] else 0.0
        out.append(ChannelNoise(rel, ph, n_points, floor, floor / e.median_level))
    return tuple(out)
