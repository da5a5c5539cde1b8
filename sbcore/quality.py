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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "NoiseEstimate", "noise_level", "ChannelNoise", "MAGNITUDE_FLOOR", "PHASE_FLOOR_RAD",
    "estimate_noise", "pooled_noise", "clipped_sigma", "residual_noise", "robust_sigma",
    "second_differences",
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
    """

    magnitude_rel: float
    phase_rad: float
    points: int

    @property
    def phase_deg(self) -> float:
        """Phase noise [deg]."""
        return float(np.rad2deg(self.phase_rad))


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
