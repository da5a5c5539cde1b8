"""Aeolian wind power input per metre of conductor, P_w = f^3 D^4 fnc(Y/D) [W/m].

Two reduced-power functions fnc(y), y = Y/D with Y the antinode amplitude (zero-to-peak):

* :func:`cigre_fnc` -- the CIGRE / Foti--Martinelli (2018) cubic, laminar flow.  It is
  0.2256 at y = 0 (not zero) and turns negative above y = :data:`CIGRE_Y_MAX` (about 1.023):
  the wind model's domain is clipped there (no amplitude above it is ever a solution).
* :func:`diana_falco_fnc` -- Diana & Falco's polynomial fit of the EPRI table, valid for
  0.01 <= y <= 0.85 (:data:`DIANA_FALCO_Y_MAX`).

Turbulence reduces the input by 1 / sqrt(1 + (I_v / 0.09)^2) (:func:`turbulence_factor`).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "CIGRE_COEFFICIENTS",
    "CIGRE_Y_MAX",
    "DIANA_FALCO_COEFFICIENTS",
    "DIANA_FALCO_Y_MAX",
    "cigre_fnc",
    "diana_falco_fnc",
    "turbulence_factor",
    "reduced_power",
    "wind_power_per_m",
    "wind_domain_max",
    "wind_speed_m_s",
]

#: CIGRE / Foti--Martinelli 2018 fnc(y) = c3 y^3 + c2 y^2 + c1 y + c0 (highest power first).
CIGRE_COEFFICIENTS = (-99.73, 101.62, 0.1627, 0.2256)
#: Diana--Falco fnc(y) = y * sum_i c_i y^i, i = 0..7.
DIANA_FALCO_COEFFICIENTS = (3.12858, 208.972, -1048.68829, 3894.56424, -8396.67235,
                            9919.9573, -6137.30905, 1573.9704)
#: upper end of the Diana--Falco fit's validity
DIANA_FALCO_Y_MAX = 0.85


def _cigre_zero() -> float:
    roots = np.roots(CIGRE_COEFFICIENTS)
    real = roots[np.abs(roots.imag) < 1e-12].real
    return float(real[real > 0].min())


#: the positive root of the CIGRE cubic (about 1.0213): above it the wind takes energy out
CIGRE_Y_MAX = _cigre_zero()


def cigre_fnc(y: np.ndarray | float) -> np.ndarray:
    """CIGRE / Foti--Martinelli reduced wind power fnc(y) [W/(m Hz^3 m^4)], laminar flow.

    Clipped to zero above :data:`CIGRE_Y_MAX` and below y = 0.
    """
    y = np.asarray(y, dtype=float)
    value = np.polyval(CIGRE_COEFFICIENTS, y)
    return np.where((y >= 0) & (y <= CIGRE_Y_MAX), value, 0.0)


def diana_falco_fnc(y: np.ndarray | float) -> np.ndarray:
    """Diana--Falco reduced wind power fnc(y) = y sum c_i y^i (fit valid 0.01 <= y <= 0.85).

    Evaluated as the polynomial for 0 <= y <= 0.85 (below 0.01 it tends to 3.13 y, the
    fit's own slope), zero outside.
    """
    y = np.asarray(y, dtype=float)
    value = y * np.polyval(DIANA_FALCO_COEFFICIENTS[::-1], y)
    return np.where((y >= 0) & (y <= DIANA_FALCO_Y_MAX), value, 0.0)


def turbulence_factor(turbulence_intensity: float) -> float:
    """Reduction of the wind input by turbulence, 1 / sqrt(1 + (I_v / 0.09)^2)."""
    return 1.0 / float(np.sqrt(1.0 + (turbulence_intensity / 0.09) ** 2))


def reduced_power(model: str, y: np.ndarray | float) -> np.ndarray:
    """fnc(y) of the named wind model (``"cigre"`` or ``"diana_falco"``)."""
    if model == "cigre":
        return cigre_fnc(y)
    if model == "diana_falco":
        return diana_falco_fnc(y)
    raise ValueError(f"unknown wind model {model!r}")


def wind_domain_max(model: str) -> float:
    """Largest Y/D the named wind model is used at."""
    return CIGRE_Y_MAX if model == "cigre" else DIANA_FALCO_Y_MAX


def wind_power_per_m(amplitude_m: np.ndarray | float, frequency_hz: np.ndarray | float,
                     diameter_m: float, *, model: str = "cigre",
                     turbulence_intensity: float = 0.0) -> np.ndarray:
    """Wind power input per metre, P_w = f^3 D^4 fnc(Y/D) / sqrt(1 + (I_v/0.09)^2) [W/m].

    Parameters
    ----------
    amplitude_m : array
        Antinode amplitude Y, zero-to-peak [m].
    frequency_hz : array
        Vibration frequency f [Hz] (broadcast with ``amplitude_m``).
    diameter_m : float
        Conductor diameter D [m].
    model : str
        ``"cigre"`` or ``"diana_falco"``.
    turbulence_intensity : float
        I_v [-].
    """
    f = np.asarray(frequency_hz, dtype=float)
    y = np.asarray(amplitude_m, dtype=float) / diameter_m
    return f**3 * diameter_m**4 * reduced_power(model, y) * turbulence_factor(turbulence_intensity)


def wind_speed_m_s(frequency_hz: np.ndarray | float, diameter_m: float, strouhal: float) -> np.ndarray:
    """Wind speed that sheds vortices at ``frequency_hz``, U = f D / St [m/s]."""
    return np.asarray(frequency_hz, dtype=float) * diameter_m / strouhal
