"""Natural frequency and damping estimates from a stepped-sine recording.

For every peak of a channel's transmissibility magnitude ``|T|`` (sensor / base acceleration)
two estimates are made:

- **peak and half-power**: the peak frequency (parabola through the three highest points) and
  the damping ratio ``zeta = (f2 - f1) / (2 f_peak)`` from the two frequencies where ``|T|``
  falls to ``|T|_max / sqrt(2)`` (linear interpolation between steps);
- **SDOF rational fit** around the peak: ``T(s) = (b0 + b1 s + b2 s^2) / (s^2 + a1 s + a0)``
  fitted in least squares (Levy linearisation with Sanathanan–Koerner reweighting) to the
  complex points where ``|T| >= |T|_max / 2``; ``f_n = sqrt(a0) / 2 pi`` and
  ``zeta = a1 / (2 sqrt(a0))``.  It is exact for a single-degree-of-freedom base-excited
  oscillator, uses the phase, and works with few points per resonance (coarse steps).

For hysteretic damping the loss factor is ``eta ~= 2 zeta``.  Comparing the estimates of
recordings made at different amplitudes shows how the resonance moves with amplitude.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks

from .steppedsine import SteppedSine

__all__ = ["FORCE_CHANNEL", "ResonanceEstimate", "SdofFit", "estimate_resonances", "fit_sdof",
           "fit_sdof_model", "fit_window", "half_power", "parabolic_peak"]

FORCE_CHANNEL = "force"


@dataclass(frozen=True)
class ResonanceEstimate:
    """One resonance peak of one channel.

    Attributes
    ----------
    channel : str
        Sensor name, or ``"force"`` for the clamp force per base acceleration.
    peak_frequency_hz : float
        Frequency of the maximum of ``|T|`` [Hz] (parabolic interpolation).
    peak_magnitude : float
        ``|T|`` at the peak (dimensionless; N per m/s^2 for the force).
    phase_at_peak_deg : float
        Phase of the sample nearest the peak, relative to the base acceleration [deg].
    half_power_damping_ratio : float or None
        ``(f2 - f1) / (2 f_peak)``; None when a half-power point is outside the recording.
    half_power_band_hz : tuple[float, float] or None
        ``(f1, f2)`` [Hz].
    fit_frequency_hz : float or None
        Natural frequency of the SDOF fit [Hz]; None when the fit failed.
    fit_damping_ratio : float or None
        Damping ratio of the SDOF fit.
    fit_points : int
        Steps used by the fit.
    base_acc_amp_m_s2 : float
        Base acceleration amplitude at the peak step [m/s^2].
    base_displacement_amp_m : float
        Base displacement amplitude at the peak step [m] (the amplitude level).
    """

    channel: str
    peak_frequency_hz: float
    peak_magnitude: float
    phase_at_peak_deg: float
    half_power_damping_ratio: float | None
    half_power_band_hz: tuple[float, float] | None
    fit_frequency_hz: float | None
    fit_damping_ratio: float | None
    fit_points: int
    base_acc_amp_m_s2: float
    base_displacement_amp_m: float

    @property
    def frequency_hz(self) -> float:
        """Best natural-frequency estimate [Hz]: the fit if available, else the peak."""
        return self.fit_frequency_hz if self.fit_frequency_hz is not None \
            else self.peak_frequency_hz

    @property
    def damping_ratio(self) -> float | None:
        """Best damping-ratio estimate: the fit if available, else half-power."""
        return self.fit_damping_ratio if self.fit_damping_ratio is not None \
            else self.half_power_damping_ratio


def parabolic_peak(f: np.ndarray, m: np.ndarray, i: int) -> tuple[float, float]:
    """Vertex (frequency, value) of the parabola through the 3 points around index ``i``."""
    if i == 0 or i == f.size - 1:
        return float(f[i]), float(m[i])
    c2, c1, c0 = np.polyfit(f[i - 1:i + 2] - f[i], m[i - 1:i + 2], 2)
    if c2 >= 0:
        return float(f[i]), float(m[i])
    x = float(np.clip(-c1 / (2 * c2), f[i - 1] - f[i], f[i + 1] - f[i]))
    return float(f[i] + x), float(c0 + c1 * x + c2 * x * x)


def half_power(f: np.ndarray, m: np.ndarray, i: int, peak: float) -> tuple[float, float] | None:
    """Half-power frequencies around peak index ``i`` of ascending ``f`` / magnitudes ``m``.

    Returns ``(f1, f2)`` [Hz] or None when ``m`` does not fall below ``peak / sqrt(2)`` on
    both sides before rising above the peak again.
    """
    level = peak / np.sqrt(2.0)
    edges = []
    for step in (-1, 1):
        j = i
        while 0 <= j + step < f.size and m[j + step] >= level:
            j += step
            if m[j] > peak:
                return None
        k = j + step
        if not 0 <= k < f.size:
            return None
        edges.append(float(f[j] + (level - m[j]) * (f[k] - f[j]) / (m[k] - m[j])))
    return edges[0], edges[1]


@dataclass(frozen=True)
class SdofFit:
    """A fitted ``H(s) = (b0 + b1 s + b2 s^2) / (s^2 + a1 s + a0)``, ``s = i f / scale``.

    Attributes
    ----------
    numerator : tuple[float, ...]
        ``(b0, b1[, b2])``.
    a1, a0 : float
        Denominator coefficients (scaled frequency).
    scale_hz : float
        Frequency scale [Hz] of ``s``.
    """

    numerator: tuple[float, ...]
    a1: float
    a0: float
    scale_hz: float

    @property
    def frequency_hz(self) -> float:
        """Natural frequency ``scale sqrt(a0)`` [Hz]."""
        return float(self.scale_hz * np.sqrt(self.a0))

    @property
    def damping_ratio(self) -> float:
        """``a1 / (2 sqrt(a0))``."""
        return float(self.a1 / (2 * np.sqrt(self.a0)))

    def evaluate(self, frequency_hz: np.ndarray) -> np.ndarray:
        """The fitted FRF at ``frequency_hz`` [Hz] (complex)."""
        s = 1j * np.asarray(frequency_hz, dtype=float) / self.scale_hz
        num = sum(b * s**k for k, b in enumerate(self.numerator))
        return num / (s * s + self.a1 * s + self.a0)


def fit_sdof_model(frequency_hz: np.ndarray, values: np.ndarray, iterations: int = 5
                   ) -> SdofFit | None:
    """Fit ``(b0 + b1 s + b2 s^2) / (s^2 + a1 s + a0)`` to complex ``values``.

    Levy linearisation with Sanathanan--Koerner reweighting (see the module docstring).

    Parameters
    ----------
    frequency_hz : ndarray, shape (m,), m >= 3
        Frequencies [Hz] around one resonance.
    values : ndarray of complex, shape (m,)
        Transmissibility (or any FRF) at those frequencies.
    iterations : int
        Sanathanan--Koerner reweighting passes.

    Returns
    -------
    SdofFit or None
        None when the fit has no lightly damped pole inside the frequency range.
    """
    f = np.asarray(frequency_hz, dtype=float)
    h = np.asarray(values, dtype=complex)
    if f.size < 3:
        return None
    scale = float(np.mean(f))
    s = 1j * f / scale
    n_unknowns = 5 if f.size >= 4 else 4
    weight = np.ones(f.size)
    coeffs = None
    for _ in range(iterations):
        columns = [np.ones_like(s), s, s * s][: n_unknowns - 2] + [-h * s, -h]
        a = np.column_stack(columns) / weight[:, None]
        b = h * s * s / weight
        a_real = np.vstack([a.real, a.imag])
        b_real = np.concatenate([b.real, b.imag])
        coeffs, *_ = np.linalg.lstsq(a_real, b_real, rcond=None)
        a1, a0 = coeffs[-2], coeffs[-1]
        weight = np.abs(s * s + a1 * s + a0)
        if not np.all(np.isfinite(weight)) or np.min(weight) == 0:
            return None
        weight = weight / np.max(weight)
    a1, a0 = coeffs[-2], coeffs[-1]
    if not (a0 > 0 and a1 > 0):
        return None
    fit = SdofFit(tuple(float(c) for c in coeffs[:-2]), float(a1), float(a0), scale)
    if fit.damping_ratio >= 1 or not (f.min() <= fit.frequency_hz <= f.max()):
        return None
    return fit


def fit_sdof(frequency_hz: np.ndarray, values: np.ndarray, iterations: int = 5
             ) -> tuple[float, float] | None:
    """Natural frequency [Hz] and damping ratio of :func:`fit_sdof_model`, or None."""
    fit = fit_sdof_model(frequency_hz, values, iterations)
    return None if fit is None else (fit.frequency_hz, fit.damping_ratio)


def fit_window(m: np.ndarray, i: int, peak: float) -> slice:
    """Steps around peak index ``i`` where ``m >= peak / 2`` (at least 5 when possible)."""
    lo = hi = i
    while lo > 0 and m[lo - 1] >= peak / 2 and m[lo - 1] <= peak:
        lo -= 1
    while hi < m.size - 1 and m[hi + 1] >= peak / 2 and m[hi + 1] <= peak:
        hi += 1
    while hi - lo + 1 < 5 and (lo > 0 or hi < m.size - 1):
        if lo > 0:
            lo -= 1
        if hi - lo + 1 < 5 and hi < m.size - 1:
            hi += 1
    return slice(lo, hi + 1)


def estimate_resonances(rec: SteppedSine, channel: str | None = None, *,
                        min_prominence: float = 0.1) -> tuple[ResonanceEstimate, ...]:
    """Detect the resonance peaks of a recording and estimate fn and damping.

    Parameters
    ----------
    rec : SteppedSine
        The recording (either sweep direction).
    channel : str, optional
        One sensor name or ``"force"``; default every sensor and the force (if recorded).
    min_prominence : float
        A peak must stand out by this fraction of the channel's largest magnitude.

    Returns
    -------
    tuple of ResonanceEstimate
        Ordered by channel, then by frequency.
    """
    names = list(rec.channel_names) + ([FORCE_CHANNEL] if rec.force is not None else [])
    if channel is not None:
        names = [channel]
    order = np.argsort(rec.frequency_hz)
    f = rec.frequency_hz[order]
    base = rec.base_acc_amp_m_s2[order]
    disp = rec.base_displacement_amp_m()[order]
    out: list[ResonanceEstimate] = []
    for name in names:
        if name == FORCE_CHANNEL and name not in rec.channels:
            t = rec.force_per_base_acceleration()[order]
        else:
            t = rec.transmissibility(name)[order]
        m = np.abs(t)
        if f.size < 3 or not np.any(m > 0):
            continue
        peaks, _ = find_peaks(m, prominence=min_prominence * float(m.max()))
        for i in peaks:
            fp, mp = parabolic_peak(f, m, int(i))
            band = half_power(f, m, int(i), mp)
            window = fit_window(m, int(i), float(m[i]))
            fit = fit_sdof(f[window], t[window])
            out.append(ResonanceEstimate(
                channel=name, peak_frequency_hz=fp, peak_magnitude=mp,
                phase_at_peak_deg=float(np.rad2deg(np.angle(t[i]))),
                half_power_damping_ratio=None if band is None
                else (band[1] - band[0]) / (2 * fp),
                half_power_band_hz=band,
                fit_frequency_hz=None if fit is None else fit[0],
                fit_damping_ratio=None if fit is None else fit[1],
                fit_points=window.stop - window.start,
                base_acc_amp_m_s2=float(base[i]), base_displacement_amp_m=float(disp[i])))
    return tuple(out)
