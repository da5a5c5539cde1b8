"""Noise level of a stepped-sine channel, estimated from the recording itself.

A smooth frequency response has small second differences over frequency; white
measurement noise of standard deviation sigma on each step has ``var(d2 x) = 6 sigma^2``
for ``d2 x[i] = x[i-1] - 2 x[i] + x[i+1]``.  Resonances make a few second differences
large, so the spread is taken robustly: a low quantile of ``|d2 x - median(d2 x)|`` (the 30 %
quantile, divided by that of a standard normal's absolute value, 0.385) is insensitive to
up to about half the steps being near a resonance.  It is floored so that noise-free
synthetic data do not give zero weights.

Applied to ``ln|H|`` (relative magnitude noise) and to the unwrapped phase [rad] of
every channel of every recording.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ChannelNoise", "MAGNITUDE_FLOOR", "PHASE_FLOOR_RAD", "estimate_noise", "pooled_noise",
           "clipped_sigma", "residual_noise", "robust_sigma", "second_differences"]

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
