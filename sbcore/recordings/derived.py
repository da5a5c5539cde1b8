"""Quantities derived from a stepped-sine recording (pure functions on arrays).

Conventions: every complex amplitude is ``A e^{i phi}`` of ``a(t) = A cos(w t + phi)`` with the
phase relative to the base (clamp) acceleration, whose own phase is therefore 0.

- Transmissibility (the seed paper's acceleration ratio P_aa, taken as **sensor / reference**):
  ``T = a_sensor / a_base`` (dimensionless, complex).
- Base velocity ``v0 = a0 / (i w)`` [m/s]; base displacement amplitude ``|a0| / w**2`` [m].
- Mechanical impedance ``Z = F / v0`` [N s/m].
- Dissipated (input) power ``P = 1/2 Re(F conj(v0))`` [W], positive when the exciter feeds
  energy into the damper.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "omega_rad_s",
    "transmissibility",
    "base_velocity_m_s",
    "base_displacement_amp_m",
    "impedance_N_s_m",
    "dissipated_power_W",
]


def omega_rad_s(frequency_hz: np.ndarray) -> np.ndarray:
    """Circular frequency ``2 pi f`` [rad/s] of frequencies [Hz]."""
    return 2.0 * np.pi * np.asarray(frequency_hz, dtype=float)


def transmissibility(channel: np.ndarray, base_acc_amp_m_s2: np.ndarray) -> np.ndarray:
    """Complex transmissibility sensor / base acceleration (dimensionless).

    Parameters
    ----------
    channel : ndarray of complex, shape (n,)
        Sensor acceleration ``A e^{i phi}`` [m/s^2], phase relative to the base.
    base_acc_amp_m_s2 : ndarray, shape (n,)
        Base acceleration amplitude [m/s^2] (phase 0 by definition).
    """
    return np.asarray(channel, dtype=complex) / np.asarray(base_acc_amp_m_s2, dtype=float)


def base_velocity_m_s(frequency_hz: np.ndarray, base_acc_amp_m_s2: np.ndarray) -> np.ndarray:
    """Complex base velocity ``v0 = a0 / (i w)`` [m/s] (lags the acceleration by 90 deg)."""
    return np.asarray(base_acc_amp_m_s2, dtype=float) / (1j * omega_rad_s(frequency_hz))


def base_displacement_amp_m(frequency_hz: np.ndarray, base_acc_amp_m_s2: np.ndarray) -> np.ndarray:
    """Base displacement amplitude ``|a0| / w**2`` [m]; a cam rig keeps it at its eccentricity."""
    return np.abs(np.asarray(base_acc_amp_m_s2, dtype=float)) / omega_rad_s(frequency_hz) ** 2


def impedance_N_s_m(frequency_hz: np.ndarray, base_acc_amp_m_s2: np.ndarray,
                    force_N: np.ndarray) -> np.ndarray:
    """Mechanical impedance ``Z = F / v0`` [N s/m] of the damper seen from the clamp.

    Parameters
    ----------
    frequency_hz : ndarray, shape (n,)
        Excitation frequency [Hz].
    base_acc_amp_m_s2 : ndarray, shape (n,)
        Base acceleration amplitude [m/s^2].
    force_N : ndarray of complex, shape (n,)
        Clamp force ``F e^{i phi}`` [N], phase relative to the base acceleration.
    """
    return np.asarray(force_N, dtype=complex) / base_velocity_m_s(frequency_hz, base_acc_amp_m_s2)


def dissipated_power_W(frequency_hz: np.ndarray, base_acc_amp_m_s2: np.ndarray,
                       force_N: np.ndarray) -> np.ndarray:
    """Mean power ``P = 1/2 Re(F conj(v0))`` [W] that the exciter feeds into the damper."""
    v0 = base_velocity_m_s(frequency_hz, base_acc_amp_m_s2)
    return 0.5 * np.real(np.asarray(force_N, dtype=complex) * np.conj(v0))
