"""The energy balance of a span at each frequency, solved for the antinode amplitude Y.

    P_w(Y, f) L  =  P_c(Y, f) L  +  sum_dampers P_d(Y, f)

The net power N(Y) = (P_w - P_c) L - sum P_d is positive at small amplitudes (the wind
starts the vibration) and the balance is the first amplitude at which it turns negative,
found by a scan on a logarithmic grid of Y/D up to the wind model's domain and a bisection in
that bracket (vectorised over frequencies and damper positions).  Where N never turns
negative inside the wind model's domain, or is not positive to start with, there is *no
balance*: the result is NaN and ``balanced`` is False.

At a fixed impedance the dampers' power is exactly q Y^2 (the field near a damper scales
with Y), which the solver uses; :func:`net_power` evaluates the full expression, and the
tests check the solution against it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .conductor import SpanCase
from .self_damping import self_damping_power
from .string import damper_on_string
from .wind import wind_domain_max, wind_power_per_m

__all__ = ["Balance", "net_power", "solve_balance", "SCAN_POINTS", "Y_OVER_D_MIN"]

#: points of the logarithmic scan of Y/D that brackets the root
SCAN_POINTS = 240
#: smallest Y/D scanned
Y_OVER_D_MIN = 1e-5
_BISECTIONS = 48


@dataclass(frozen=True, eq=False)
class Balance:
    """Solution of the balance at each frequency (arrays (n,) or (n_dampers, n)).

    Attributes
    ----------
    frequency_hz : ndarray (n,)
    amplitude_m : ndarray (n,)
        Antinode amplitude Y, zero-to-peak [m]; NaN where there is no balance.
    balanced : bool ndarray (n,)
    damper_power_W : ndarray (n_dampers, n)
        Power of each damper at the balance [W].
    clamp_amplitude_m : ndarray (n_dampers, n)
        Displacement amplitude of each damper's clamp [m].
    """

    frequency_hz: np.ndarray
    amplitude_m: np.ndarray
    balanced: np.ndarray
    damper_power_W: np.ndarray
    clamp_amplitude_m: np.ndarray


def net_power(case: SpanCase, amplitude_m: np.ndarray, frequency_hz: np.ndarray,
              impedance_N_s_m: np.ndarray, position_m: np.ndarray) -> np.ndarray:
    """(P_w - P_c) L - sum P_d [W] at antinode amplitude Y.

    ``impedance_N_s_m`` and ``position_m`` have a leading axis of dampers (length 0 for a
    bare span); the other axes broadcast with ``amplitude_m`` and ``frequency_hz``.
    """
    c = case.conductor
    gain = (wind_power_per_m(amplitude_m, frequency_hz, c.diameter_m, model=case.wind.model,
                             turbulence_intensity=case.wind.turbulence_intensity)
            - self_damping_power(case, amplitude_m, frequency_hz)) * case.span_m
    for Z, x in zip(impedance_N_s_m, position_m, strict=True):
        gain = gain - damper_on_string(amplitude_m, frequency_hz, Z, x, tension_N=case.tension_N,
                                       mass_per_length_kg_m=c.mass_per_length_kg_m).power_W
    return gain


def solve_balance(case: SpanCase, frequency_hz: np.ndarray, impedance_N_s_m: np.ndarray | None = None,
                  position_m: np.ndarray | None = None) -> Balance:
    """Solve the balance for Y at every frequency (and damper configuration).

    Parameters
    ----------
    case : SpanCase
    frequency_hz : ndarray (...)
        Frequencies [Hz]; any shape (e.g. (n_positions, n_f) for a position sweep).
    impedance_N_s_m : complex ndarray (n_dampers, ...) or None
        Each damper's impedance at each frequency [N s/m]; None or empty = bare span.
    position_m : ndarray (n_dampers, ...) or None
        Each damper's distance from its span end [m], broadcast with ``frequency_hz``.

    Returns
    -------
    Balance
    """
    f = np.asarray(frequency_hz, dtype=float)
    if impedance_N_s_m is None or len(impedance_N_s_m) == 0:
        Z = np.zeros((0, *f.shape), dtype=complex)
        x = np.zeros((0, *f.shape))
    else:
        Z = np.broadcast_to(np.asarray(impedance_N_s_m, dtype=complex), (len(impedance_N_s_m), *f.shape))
        x = np.broadcast_to(np.asarray(position_m, dtype=float), Z.shape)
    D = case.conductor.diameter_m
    c = case.conductor
    # at a fixed impedance the damper field scales with Y (B is proportional to Y), so the
    # dampers take q Y^2 with q their power at Y = 1 m
    q = np.zeros(f.shape)
    for Zj, xj in zip(Z, x, strict=True):
        q = q + damper_on_string(1.0, f, Zj, xj, tension_N=case.tension_N,
                                 mass_per_length_kg_m=c.mass_per_length_kg_m).power_W

    def gain(Y: np.ndarray, freq: np.ndarray) -> np.ndarray:
        """(P_w - P_c) L [W]."""
        return (wind_power_per_m(Y, freq, D, model=case.wind.model,
                                 turbulence_intensity=case.wind.turbulence_intensity)
                - self_damping_power(case, Y, freq)) * case.span_m

    y_max = wind_domain_max(case.wind.model)
    grid = np.geomspace(Y_OVER_D_MIN, y_max, SCAN_POINTS) * D
    # the wind and self-damping part depends on f only: evaluate it once per distinct f
    f_unique, inverse = np.unique(f, return_inverse=True)
    g_grid = gain(grid[:, None], f_unique[None, :])[:, inverse.ravel()].reshape((SCAN_POINTS, *f.shape))
    shape = (SCAN_POINTS,) + (1,) * f.ndim
    net = g_grid - grid.reshape(shape) ** 2 * q[None]
    positive = net > 0
    # first index i >= 1 with net[i-1] > 0 and net[i] <= 0
    crossing = positive[:-1] & ~positive[1:]
    found = crossing.any(axis=0) & positive[0]
    i = np.argmax(crossing, axis=0)
    lo = np.log(grid[i])
    hi = np.log(grid[np.minimum(i + 1, SCAN_POINTS - 1)])
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        Ym = np.exp(mid)
        up = gain(Ym, f) - Ym**2 * q > 0
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    Y = np.where(found, np.exp(0.5 * (lo + hi)), np.nan)
    powers = np.zeros(Z.shape)
    clamp = np.zeros(Z.shape)
    for j in range(len(Z)):
        field = damper_on_string(Y, f, Z[j], x[j], tension_N=case.tension_N,
                                 mass_per_length_kg_m=case.conductor.mass_per_length_kg_m)
        powers[j], clamp[j] = field.power_W, field.clamp_amplitude_m
    return Balance(f, Y, found, powers, clamp)
