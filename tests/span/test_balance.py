"""The energy balance: hand-solved cases, no balance, a damper at a node."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sbcore.span import (
    PowerLawDamping,
    Wind,
    damper_on_string,
    net_power,
    self_damping_power,
    solve_balance,
    solve_span,
    wind_power_per_m,
)


def _with(case, **changes):
    conductor = dataclasses.replace(case.conductor, **changes.pop("conductor", {}))
    return dataclasses.replace(case, conductor=conductor, **changes)


def test_bare_balance_with_cubic_self_damping_is_the_root_of_a_cubic(aster):
    """CIGRE wind and P_c = k Y^3 f^m / T^n: f^3 D^4 fnc(y) = k D^3 y^3 f^m / T^n is a cubic
    in y = Y/D with one positive root (np.roots by hand)."""
    k, m, n = 40.0, 5.63, 2.76
    case = _with(aster, conductor={"self_damping": PowerLawDamping(k, 3.0, m, n)})
    f = np.array([8.0, 15.0, 25.0, 40.0])
    bal = solve_balance(case, f)
    D, Tk = case.conductor.diameter_m, case.tension_N / 1000
    for fi, Y in zip(f, bal.amplitude_m, strict=True):
        q = k * D**3 * fi**m / Tk**n / (fi**3 * D**4)
        roots = np.roots([-99.73 - q, 101.62, 0.1627, 0.2256])
        y = roots[(np.abs(roots.imag) < 1e-12) & (roots.real > 0)].real
        assert len(y) == 1
        assert Y / D == pytest.approx(y[0], rel=1e-9)
    assert bal.balanced.all()


def test_bare_balance_diana_falco_with_quadratic_damping(aster):
    """Diana--Falco wind and P_c = k Y^2 f^m / T^n: y sum c_i y^i = q y^2."""
    from sbcore.span.wind import DIANA_FALCO_COEFFICIENTS

    k, m, n = 2.0, 5.0, 2.0
    case = _with(aster, conductor={"self_damping": PowerLawDamping(k, 2.0, m, n)},
                 wind=Wind("diana_falco"))
    f = np.array([10.0, 20.0, 30.0])
    bal = solve_balance(case, f)
    D, Tk = case.conductor.diameter_m, case.tension_N / 1000
    for fi, Y in zip(f, bal.amplitude_m, strict=True):
        q = k * D**2 * fi**m / Tk**n / (fi**3 * D**4)
        coeffs = np.array(DIANA_FALCO_COEFFICIENTS, dtype=float)
        coeffs[1] -= q
        roots = np.roots(coeffs[::-1])
        y = roots[(np.abs(roots.imag) < 1e-12) & (roots.real > 0) & (roots.real < 0.85)].real
        assert Y / D == pytest.approx(np.min(y), rel=1e-9)


def test_no_balance_is_reported_not_invented(aster):
    # linear self-damping larger than the Diana--Falco input at every amplitude
    case = _with(aster, conductor={"self_damping": PowerLawDamping(1e6, 1.0, 5.0, 2.0)},
                 wind=Wind("diana_falco"))
    bal = solve_balance(case, np.array([10.0, 20.0]))
    assert not bal.balanced.any()
    assert np.isnan(bal.amplitude_m).all()
    # almost no damping: the amplitude would exceed the fit's validity (y > 0.85)
    case = _with(aster, conductor={"self_damping": PowerLawDamping(1e-9, 3.0, 5.0, 2.0)},
                 wind=Wind("diana_falco"))
    assert not solve_balance(case, np.array([10.0])).balanced.any()


def test_balance_is_a_root_of_the_energy_equation_with_dampers(aster, sample_damper):
    from sbcore.span import linear_impedance

    f = aster.frequency_hz
    Z = np.stack([linear_impedance(sample_damper, f)] * 2)
    x = np.array([[1.3], [0.9]]) * np.ones_like(f)
    bal = solve_balance(aster, f, Z, x)
    assert bal.balanced.all()
    Y = bal.amplitude_m
    c = aster.conductor
    p_in = wind_power_per_m(Y, f, c.diameter_m) * aster.span_m
    p_c = self_damping_power(aster, Y, f) * aster.span_m
    p_d = sum(damper_on_string(Y, f, Z[j], x[j], tension_N=aster.tension_N,
                               mass_per_length_kg_m=c.mass_per_length_kg_m).power_W for j in range(2))
    np.testing.assert_allclose(p_in, p_c + p_d, rtol=1e-8)
    np.testing.assert_allclose(bal.damper_power_W.sum(axis=0), p_d, rtol=1e-8)
    # the net power changes sign there (positive below, negative above)
    assert np.all(net_power(aster, Y * 0.99, f, Z, x) > 0)
    assert np.all(net_power(aster, Y * 1.01, f, Z, x) < 0)


def test_a_damper_at_a_node_leaves_the_bare_amplitude(aster):
    f = np.array([10.0, 20.0, 30.0])
    node = aster.wave_speed_m_s / (2 * f)  # half a wavelength from the clamp
    Z = np.full((1, 3), aster.wave_impedance_N_s_m, dtype=complex)
    bare = solve_balance(aster, f)
    at_node = solve_balance(aster, f, Z, node[None])
    np.testing.assert_allclose(at_node.amplitude_m, bare.amplitude_m, rtol=1e-9)
    antinode = node / 2
    matched = solve_balance(aster, f, Z, antinode[None])
    assert np.all(matched.amplitude_m < 0.6 * bare.amplitude_m)
    # a matched damper at an antinode absorbs the whole incident wave: P_d = 1/2 Z0 w^2 Y^2
    w = 2 * np.pi * f
    np.testing.assert_allclose(matched.damper_power_W[0],
                               0.5 * aster.wave_impedance_N_s_m * w**2 * matched.amplitude_m**2, rtol=1e-9)


def test_solve_span_bare_columns_and_margin(aster, sample_damper):
    r = solve_span(aster, sample_damper)
    assert r.balanced_bare.all() and r.balanced.all()
    np.testing.assert_allclose(r.wind_speed_m_s, r.frequency_hz * aster.conductor.diameter_m / 0.2)
    np.testing.assert_allclose(r.margin, 150.0 / r.strain_pkpk)
    assert np.all(r.total_damper_power_W > 0)
    # the damper lowers the amplitude where its power is large
    assert np.all(r.amplitude_m <= r.amplitude_bare_m * (1 + 1e-9))
    over = r.exceedances()
    assert over and all(r.strain_pkpk[(r.frequency_hz >= e.f_low_hz) & (r.frequency_hz <= e.f_high_hz)].min()
                        > 150 for e in over)
    bare_only = solve_span(aster, None)
    np.testing.assert_allclose(bare_only.amplitude_m, r.amplitude_bare_m)
