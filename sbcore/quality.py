"""Noise level of a stepped-sine recording, estimated from the data itself.

A measured frequency response is a smooth curve plus reading noise.  With steps fine
enough that the curve is nearly linear over three neighbouring steps, the second
difference ``d2[k] = x[k+1] - 2 x[k] + x[k-1]`` removes the curve and leaves
``e[k+1] - 2 e[k] + e[k-1]``; for white noise of standard deviation ``sigma`` its variance
is ``(1 + 4 + 1) sigma^2 = 6 sigma^2``.  Resonances and anti-resonances, where the curve is
not locally linear, give a few large second differences; a median-based scale (the MAD)
ignores them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["NoiseEstimate", "second_difference_sigma", "noise_level"]

#: MAD -> standard deviation for normally distributed values
_MAD_TO_SIGMA = 1.4826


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


def second_difference_sigma(values: np.ndarray) -> float:
    """Robust standard deviation of the white noise on a smooth sequence.

    Parameters
    ----------
    values : array_like, shape (n,)
        Samples of a smooth curve plus independent noise, in sweep order.

    Returns
    -------
    float
        ``1.4826 * median(|d2 - median(d2)|) / sqrt(6)`` of the second differences ``d2``;
        ``nan`` for fewer than 3 finite values.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> x = np.linspace(0, 1, 2000) ** 2 + 0.1 * rng.standard_normal(2000)
    >>> round(second_difference_sigma(x), 2)
    0.1
    """
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size < 3:
        return math.nan
    d2 = np.diff(x, 2)
    mad = float(np.median(np.abs(d2 - np.median(d2))))
    return _MAD_TO_SIGMA * mad / math.sqrt(6.0)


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
        magnitude = np.abs(values)
        with np.errstate(divide="ignore"):
            log_mag = np.where(magnitude > 0, np.log(np.where(magnitude > 0, magnitude, 1.0)),
                               np.nan)
        phase = np.degrees(np.unwrap(np.angle(values)))
        out.append(NoiseEstimate(name, second_difference_sigma(log_mag),
                                 second_difference_sigma(phase), int(values.size)))
    return tuple(out)
