"""Bending of the conductor at the suspension clamp: shape, outer-wire strain, Y_b.

Tensioned-beam wavenumbers from EI k^4 + T k^2 - m omega^2 = 0 (EI = EI_min at the clamp):
propagating b^2 = (-T + sqrt(T^2 + 4 EI m omega^2)) / (2 EI), evanescent
a^2 = (T + sqrt(T^2 + 4 EI m omega^2)) / (2 EI).  Near a clamp that holds the conductor
horizontal, y(x) = Y / sqrt(1 + b^2/a^2) [sin bx - (b/a)(cos bx - e^{-ax})] for a standing
wave of antinode amplitude Y.  The outer-wire strain (zero-to-peak) is
eps = (d/2) y''(0) = (d/2) Y b sqrt(a^2 + b^2) ~ pi d f Y sqrt(m / EI).

The bending amplitude Y_b is the peak-to-peak displacement at x_b = 89 mm from the clamp;
Poffenberger--Swart convert it to the outer-wire stress (zero-to-peak)
sigma = E d p^2 Y_b / (4 (e^{-p x_b} - 1 + p x_b)), p = sqrt(T / EI).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "YB_DISTANCE_M",
    "wavenumbers",
    "clamp_shape",
    "clamp_strain",
    "bending_amplitude_pkpk",
    "poffenberger_swart_stress",
    "poffenberger_swart_strain",
]

#: IEEE / CIGRE distance from the last point of contact at which Y_b is measured [m]
YB_DISTANCE_M = 0.089


def wavenumbers(frequency_hz: np.ndarray | float, *, tension_N: float, mass_per_length_kg_m: float,
                bending_stiffness_Nm2: float) -> tuple[np.ndarray, np.ndarray]:
    """Propagating b and evanescent a wavenumbers of the tensioned beam [1/m]."""
    w = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    T, m, EI = tension_N, mass_per_length_kg_m, bending_stiffness_Nm2
    root = np.sqrt(T * T + 4 * EI * m * w * w)
    # b^2 = (root - T) / (2 EI) loses digits when EI m w^2 << T^2: use its conjugate form
    b2 = 2 * m * w * w / (root + T)
    a2 = (T + root) / (2 * EI)
    return np.sqrt(b2), np.sqrt(a2)


def clamp_shape(x_m: np.ndarray | float, antinode_amplitude_m: np.ndarray | float,
                frequency_hz: np.ndarray | float, *, tension_N: float, mass_per_length_kg_m: float,
                bending_stiffness_Nm2: float) -> np.ndarray:
    """Deflection amplitude y(x) near the clamp for antinode amplitude Y [m]."""
    b, a = wavenumbers(frequency_hz, tension_N=tension_N, mass_per_length_kg_m=mass_per_length_kg_m,
                       bending_stiffness_Nm2=bending_stiffness_Nm2)
    x = np.asarray(x_m, dtype=float)
    Y = np.asarray(antinode_amplitude_m, dtype=float)
    return Y / np.sqrt(1 + (b / a) ** 2) * (np.sin(b * x) - (b / a) * (np.cos(b * x) - np.exp(-a * x)))


def clamp_strain(antinode_amplitude_m: np.ndarray | float, frequency_hz: np.ndarray | float, *,
                 tension_N: float, mass_per_length_kg_m: float, bending_stiffness_Nm2: float,
                 outer_wire_diameter_m: float) -> np.ndarray:
    """Outer-wire bending strain at the clamp, zero-to-peak, (d/2) Y b sqrt(a^2 + b^2) [-]."""
    b, a = wavenumbers(frequency_hz, tension_N=tension_N, mass_per_length_kg_m=mass_per_length_kg_m,
                       bending_stiffness_Nm2=bending_stiffness_Nm2)
    Y = np.asarray(antinode_amplitude_m, dtype=float)
    return 0.5 * outer_wire_diameter_m * Y * b * np.sqrt(a * a + b * b)


def bending_amplitude_pkpk(antinode_amplitude_m: np.ndarray | float, frequency_hz: np.ndarray | float,
                           *, tension_N: float, mass_per_length_kg_m: float,
                           bending_stiffness_Nm2: float, distance_m: float = YB_DISTANCE_M
                           ) -> np.ndarray:
    """Y_b: peak-to-peak deflection at ``distance_m`` (89 mm) from the clamp [m]."""
    return 2 * np.abs(clamp_shape(distance_m, antinode_amplitude_m, frequency_hz, tension_N=tension_N,
                                  mass_per_length_kg_m=mass_per_length_kg_m,
                                  bending_stiffness_Nm2=bending_stiffness_Nm2))


def poffenberger_swart_stress(yb_pkpk_m: np.ndarray | float, *, tension_N: float,
                              bending_stiffness_Nm2: float, outer_wire_diameter_m: float,
                              wire_modulus_Pa: float, distance_m: float = YB_DISTANCE_M
                              ) -> np.ndarray:
    """Poffenberger--Swart outer-wire stress, zero-to-peak, from Y_b peak-to-peak [Pa]."""
    p = np.sqrt(tension_N / bending_stiffness_Nm2)
    px = p * distance_m
    return (wire_modulus_Pa * outer_wire_diameter_m * p * p * np.asarray(yb_pkpk_m, dtype=float)
            / (4 * (np.exp(-px) - 1 + px)))


def poffenberger_swart_strain(yb_pkpk_m: np.ndarray | float, *, tension_N: float,
                              bending_stiffness_Nm2: float, outer_wire_diameter_m: float,
                              distance_m: float = YB_DISTANCE_M) -> np.ndarray:
    """Poffenberger--Swart outer-wire strain, zero-to-peak, from Y_b peak-to-peak [-]."""
    return poffenberger_swart_stress(yb_pkpk_m, tension_N=tension_N,
                                     bending_stiffness_Nm2=bending_stiffness_Nm2,
                                     outer_wire_diameter_m=outer_wire_diameter_m,
                                     wire_modulus_Pa=1.0, distance_m=distance_m)
