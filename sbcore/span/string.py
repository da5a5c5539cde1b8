"""A damper on a taut string: the exact power it takes out of the standing wave.

The conductor near a span end (fixed at s = 0) carries y(s) = B sin(k s) up to the damper at
s = x, k = omega / c.  The damper exerts -Z v on the string (Z = F/v at its clamp, complex,
N s/m, clamp mass included), so the slope jumps there.  Beyond the damper the field is an
incident and a reflected travelling wave; with sigma = sin(k x), zeta = Z / Z0:

    A_inc = |B|/2 |1 + i zeta sigma e^{-ikx}|,   A_ref = |B|/2 |1 + i zeta sigma e^{+ikx}|,
    Y = A_inc + A_ref  (the antinode amplitude in the span),
    P_d = 1/2 Re(Z) omega^2 |B sigma|^2 = 1/2 Z0 omega^2 (A_inc^2 - A_ref^2).

For |zeta sigma| << 1 this is the familiar 1/2 Re(Z) omega^2 Y^2 sin^2(kx), which does not
hold for a Stockbridge damper near its resonances (|Z| comparable to Z0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DamperOnString", "damper_on_string", "small_damper_power"]


@dataclass(frozen=True, eq=False)
class DamperOnString:
    """The wave field around one damper, per antinode amplitude Y (arrays broadcast).

    Attributes
    ----------
    power_W : ndarray
        Mean power the damper dissipates [W].
    end_amplitude_m : ndarray
        |B|, amplitude of the sine between the span end and the damper [m].
    clamp_amplitude_m : ndarray
        |B sin kx|, displacement amplitude of the damper's clamp [m].
    incident_m, reflected_m : ndarray
        Travelling-wave amplitudes A_inc, A_ref beyond the damper [m].
    """

    power_W: np.ndarray
    end_amplitude_m: np.ndarray
    clamp_amplitude_m: np.ndarray
    incident_m: np.ndarray
    reflected_m: np.ndarray

    @property
    def reflection(self) -> np.ndarray:
        """|A_ref / A_inc|, the damper's reflection coefficient (1: no damper)."""
        return self.reflected_m / self.incident_m


def damper_on_string(antinode_amplitude_m: np.ndarray | float, frequency_hz: np.ndarray | float,
                     impedance_N_s_m: np.ndarray | complex, position_m: np.ndarray | float, *,
                     tension_N: float, mass_per_length_kg_m: float) -> DamperOnString:
    """Exact power of a damper of impedance Z at distance x from a span end.

    Parameters
    ----------
    antinode_amplitude_m : array
        Y, antinode amplitude of the standing wave in the span, zero-to-peak [m].
    frequency_hz : array
        f [Hz].
    impedance_N_s_m : complex array
        Z = F/v of the damper at its clamp [N s/m] at f (and at the clamp amplitude).
    position_m : array
        x, distance of the damper from the span-end clamp [m].
    tension_N, mass_per_length_kg_m : float
        T [N], m [kg/m].

    Returns
    -------
    DamperOnString
    """
    Y = np.asarray(antinode_amplitude_m, dtype=float)
    f = np.asarray(frequency_hz, dtype=float)
    Z = np.asarray(impedance_N_s_m, dtype=complex)
    x = np.asarray(position_m, dtype=float)
    c = np.sqrt(tension_N / mass_per_length_kg_m)
    z0 = np.sqrt(tension_N * mass_per_length_kg_m)
    w = 2 * np.pi * f
    kx = w / c * x
    s = np.sin(kx)
    zs = 1j * (Z / z0) * s
    g_inc = np.abs(1 + zs * np.exp(-1j * kx))
    g_ref = np.abs(1 + zs * np.exp(1j * kx))
    B = 2 * Y / (g_inc + g_ref)
    clamp = B * np.abs(s)
    power = 0.5 * Z.real * w**2 * clamp**2
    return DamperOnString(power, B, clamp, 0.5 * B * g_inc, 0.5 * B * g_ref)


def small_damper_power(antinode_amplitude_m: np.ndarray | float, frequency_hz: np.ndarray | float,
                       impedance_N_s_m: np.ndarray | complex, position_m: np.ndarray | float, *,
                       tension_N: float, mass_per_length_kg_m: float) -> np.ndarray:
    """The small-damper approximation 1/2 Re(Z) omega^2 Y^2 sin^2(kx) [W] (|Z| << Z0 only)."""
    Y = np.asarray(antinode_amplitude_m, dtype=float)
    w = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    k = w * np.sqrt(mass_per_length_kg_m / tension_N)
    Z = np.asarray(impedance_N_s_m, dtype=complex)
    return 0.5 * Z.real * w**2 * Y**2 * np.sin(k * np.asarray(position_m, dtype=float)) ** 2
