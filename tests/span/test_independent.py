"""solve_span against a second, deliberately plain implementation of the same physics.

Written from the equations alone, scalar, one frequency at a time: the wind and
self-damping formulas typed again, the damper's travelling waves from a 2x2 linear solve of
the continuity and slope-jump conditions (not the closed form), the wavenumbers from the
roots of the dispersion quartic, and scipy's brentq on the first sign change of the net power.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.optimize

from sbcore.span import linear_impedance, solve_span


def _fnc_cigre(y: float) -> float:
    return max(0.0, -99.73 * y**3 + 101.62 * y**2 + 0.1627 * y + 0.2256) if 0 <= y <= 1.0227 else 0.0


def _self_damping(case, Y: float, f: float) -> float:
    c = case.conductor
    m, T, EI = c.mass_per_length_kg_m, case.tension_N, c.bending_stiffness_max_Nm2
    chi0 = c.self_damping.alpha_per_m * T / c.rts_N
    lam = math.sqrt(T / m) / f
    pms = 128 * math.pi**5 * m**3 * EI * Y**3 * f**7 / (chi0 * T**3)
    pgs = 4 * math.pi**3 * m**2 * EI * Y**2 * f**5 / T**2
    r = min(1.0, max(0.0, lam**2 * chi0 / (4 * math.pi**2 * Y)))
    kap = math.asin(r) / (2 * math.pi)
    g1 = 1 / 3 - 3 / 8 * math.cos(2 * math.pi * kap) + math.cos(6 * math.pi * kap) / 24
    g2 = math.pi - 4 * math.pi * kap + math.sin(4 * math.pi * kap)
    return g1 * pms + g2 * pgs


def _damper_power_per_y2(case, f: float, Z: complex, x: float) -> float:
    """Power at Y = 1: y = B sin ks before the damper (B = 1), a e^{iks} + b e^{-iks} after."""
    T, m = case.tension_N, case.conductor.mass_per_length_kg_m
    w = 2 * math.pi * f
    k = w * math.sqrt(m / T)
    e_p, e_m = np.exp(1j * k * x), np.exp(-1j * k * x)
    # continuity: a e+ + b e- = sin kx;  T (ik a e+ - ik b e- - k cos kx) = i w Z sin kx
    A = np.array([[e_p, e_m], [1j * k * T * e_p, -1j * k * T * e_m]])
    rhs = np.array([math.sin(k * x), 1j * w * Z * math.sin(k * x) + T * k * math.cos(k * x)])
    a, b = np.linalg.solve(A, rhs)
    y_antinode = abs(a) + abs(b)
    power_b1 = 0.5 * Z.real * w**2 * math.sin(k * x) ** 2
    return power_b1 / y_antinode**2


def _strain_pkpk(case, Y: float, f: float) -> float:
    c = case.conductor
    EI, T, m = c.bending_stiffness_min_Nm2, case.tension_N, c.mass_per_length_kg_m
    w = 2 * math.pi * f
    roots = np.roots([EI, 0.0, T, 0.0, -m * w * w])
    b = max(r.real for r in roots if abs(r.imag) < 1e-9 * abs(r))
    a = max(abs(r.imag) for r in roots if abs(r.real) < 1e-9 * abs(r))
    return 2e6 * 0.5 * c.outer_wire_diameter_m * Y * b * math.sqrt(a * a + b * b)


def _plain_balance(case, f: float, impedances: list[complex], positions: list[float]) -> float:
    D, L = case.conductor.diameter_m, case.span_m
    q = sum(_damper_power_per_y2(case, f, Z, x) for Z, x in zip(impedances, positions, strict=True))

    def net(Y: float) -> float:
        return (f**3 * D**4 * _fnc_cigre(Y / D) - _self_damping(case, Y, f)) * L - q * Y * Y

    grid = np.geomspace(1e-5 * D, 1.0227 * D, 1500)
    values = [net(Y) for Y in grid]
    for i in range(1, len(grid)):
        if values[i - 1] > 0 >= values[i]:
            return scipy.optimize.brentq(net, grid[i - 1], grid[i], xtol=1e-15, rtol=1e-13)
    return math.nan


@pytest.mark.parametrize("positions", [(1.3,), (0.9, 1.6)])
def test_solve_span_matches_a_plain_implementation(aster, sample_damper, positions):
    r = solve_span(aster, sample_damper, positions_m=positions)
    Z = linear_impedance(sample_damper, r.frequency_hz)
    for j in range(0, len(r.frequency_hz), 5):
        f = float(r.frequency_hz[j])
        bare = _plain_balance(aster, f, [], [])
        damped = _plain_balance(aster, f, [complex(Z[j])] * len(positions), list(positions))
        assert r.amplitude_bare_m[j] == pytest.approx(bare, rel=1e-7)
        assert r.amplitude_m[j] == pytest.approx(damped, rel=1e-7)
        assert r.strain_pkpk_bare[j] == pytest.approx(_strain_pkpk(aster, bare, f), rel=1e-7)
        assert r.strain_pkpk[j] == pytest.approx(_strain_pkpk(aster, damped, f), rel=1e-7)
