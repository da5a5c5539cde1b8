"""Conductor self-damping: the power the strands dissipate per metre, P_c [W/m].

* :func:`foti_martinelli_power` -- Foti & Martinelli (2018): micro-slip below the limit
  curvature chi0 = alpha T / RTS, gross slip above it, weighted by the fraction of the
  wavelength where the curvature exceeds chi0;
* :func:`power_law_power` -- the empirical P_c = k Y^l f^m / (T/1000)^n (Noiseux 1991:
  l, m, n = 2.44, 5.63, 2.76; :func:`lilien_k` gives k from the conductor).
"""

from __future__ import annotations

import math

import numpy as np

from .conductor import FotiMartinelliDamping, PowerLawDamping, SpanCase

__all__ = [
    "NOISEUX_EXPONENTS",
    "foti_martinelli_power",
    "power_law_power",
    "lilien_k",
    "self_damping_power",
]

#: Noiseux (1991) exponents (l, m, n) of Y, f and T [kN]
NOISEUX_EXPONENTS = (2.44, 5.63, 2.76)


def foti_martinelli_power(amplitude_m: np.ndarray | float, frequency_hz: np.ndarray | float, *,
                          mass_per_length_kg_m: float, tension_N: float, rts_N: float,
                          bending_stiffness_max_Nm2: float, alpha_per_m: float) -> np.ndarray:
    """Foti--Martinelli self-damping per metre [W/m].

    chi0 = alpha T / RTS; lambda = c / f with c = sqrt(T/m);
    P_ms = 128 pi^5 m^3 EI_max Y^3 f^7 / (chi0 T^3);  P_gs = 4 pi^3 m^2 EI_max Y^2 f^5 / T^2;
    r = clip(lambda^2 chi0 / (4 pi^2 Y), 0, 1), kappa = asin(r) / (2 pi);
    G1 = 1/3 - 3/8 cos 2 pi kappa + 1/24 cos 6 pi kappa;  G2 = pi - 4 pi kappa + sin 4 pi kappa;
    P_c = G1 P_ms + G2 P_gs.

    Parameters
    ----------
    amplitude_m : array
        Antinode amplitude Y, zero-to-peak [m] (> 0).
    frequency_hz : array
        f [Hz].
    """
    Y = np.asarray(amplitude_m, dtype=float)
    f = np.asarray(frequency_hz, dtype=float)
    m, T, EI = mass_per_length_kg_m, tension_N, bending_stiffness_max_Nm2
    chi0 = alpha_per_m * T / rts_N
    lam = math.sqrt(T / m) / f
    p_ms = 128 * np.pi**5 * m**3 * EI * Y**3 * f**7 / (chi0 * T**3)
    p_gs = 4 * np.pi**3 * m**2 * EI * Y**2 * f**5 / T**2
    with np.errstate(divide="ignore"):
        r = np.clip(lam**2 * chi0 / (4 * np.pi**2 * Y), 0.0, 1.0)
    kappa = np.arcsin(r) / (2 * np.pi)
    g1 = 1 / 3 - 3 / 8 * np.cos(2 * np.pi * kappa) + np.cos(6 * np.pi * kappa) / 24
    g2 = np.pi - 4 * np.pi * kappa + np.sin(4 * np.pi * kappa)
    return g1 * p_ms + g2 * p_gs


def power_law_power(amplitude_m: np.ndarray | float, frequency_hz: np.ndarray | float, *,
                    tension_N: float, k: float, l: float, m: float, n: float) -> np.ndarray:  # noqa: E741
    """Empirical self-damping P_c = k Y^l f^m / (T/1000)^n [W/m] (Y m, f Hz, T N)."""
    Y = np.asarray(amplitude_m, dtype=float)
    f = np.asarray(frequency_hz, dtype=float)
    return k * Y**l * f**m / (tension_N / 1000.0) ** n


def lilien_k(diameter_m: float, mass_per_length_kg_m: float, rts_N: float) -> float:
    """Lilien's constant of the power law, k = D[mm] / sqrt(m RTS[kN])."""
    return diameter_m * 1000.0 / math.sqrt(mass_per_length_kg_m * rts_N / 1000.0)


def self_damping_power(case: SpanCase, amplitude_m: np.ndarray | float,
                       frequency_hz: np.ndarray | float) -> np.ndarray:
    """Self-damping per metre of ``case``'s conductor at its tension [W/m]."""
    c = case.conductor
    sd = c.self_damping
    if isinstance(sd, FotiMartinelliDamping):
        return foti_martinelli_power(amplitude_m, frequency_hz,
                                     mass_per_length_kg_m=c.mass_per_length_kg_m,
                                     tension_N=case.tension_N, rts_N=c.rts_N,
                                     bending_stiffness_max_Nm2=c.bending_stiffness_max_Nm2,
                                     alpha_per_m=sd.alpha_per_m)
    if isinstance(sd, PowerLawDamping):
        return power_law_power(amplitude_m, frequency_hz, tension_N=case.tension_N,
                               k=sd.k, l=sd.l, m=sd.m, n=sd.n)
    raise TypeError(f"unknown self-damping model {sd!r}")
