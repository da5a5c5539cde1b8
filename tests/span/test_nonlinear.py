"""A nonlinear damper on the span: Z at the clamp amplitude the span imposes, iterated."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sbcore.nonlinear import FrictionDamping, StrandFriction
from sbcore.span import (
    FrequencyGrid,
    linear_impedance,
    nonlinear_impedance,
    position_sweep,
    solve_balance,
    solve_span,
)


@pytest.fixture(scope="module")
def short_case(aster):
    return dataclasses.replace(aster, frequencies=FrequencyGrid(6.0, 40.0, 2.0))


@pytest.fixture(scope="module")
def friction_damper(sample_damper):
    return dataclasses.replace(sample_damper, nonlinear=(StrandFriction("large", 0.5, 0.05),
                                                         StrandFriction("small", 0.5, 0.05)))


def test_iteration_converges_and_is_self_consistent(short_case, friction_damper):
    r = solve_span(short_case, friction_damper)
    assert r.converged.all() and r.balanced.all()
    assert 2 <= r.iterations <= 40
    f = r.frequency_hz
    # independently: Z by harmonic balance at the final clamp amplitude, then the balance
    Z, ok = nonlinear_impedance(friction_damper, f, r.clamp_amplitude_m[0])
    assert ok.all()
    again = solve_balance(short_case, f, Z[None], np.full((1, len(f)), 1.3))
    np.testing.assert_allclose(again.amplitude_m, r.amplitude_m, rtol=1e-4)
    np.testing.assert_allclose(again.clamp_amplitude_m, r.clamp_amplitude_m, rtol=1e-4)
    # the friction matters: the result differs from the linear (stuck) damper's
    lin = solve_span(short_case, friction_damper.linear_part)
    assert np.max(np.abs(r.amplitude_m / lin.amplitude_m - 1)) > 0.2


def test_coulomb_friction_damping_converges(short_case, sample_damper):
    damper = dataclasses.replace(sample_damper, nonlinear=(FrictionDamping("large", 2.0),))
    r = solve_span(short_case, damper)
    assert r.converged.all()
    Z, _ = nonlinear_impedance(damper, r.frequency_hz, r.clamp_amplitude_m[0])
    again = solve_balance(short_case, r.frequency_hz, Z[None], np.full((1, len(Z)), 1.3))
    np.testing.assert_allclose(again.amplitude_m, r.amplitude_m, rtol=1e-4)


def test_friction_that_never_slips_is_the_linear_damper(short_case, sample_damper):
    stuck = dataclasses.replace(sample_damper, nonlinear=(StrandFriction("large", 0.5, 1e6),))
    f = short_case.frequency_hz
    Z, _ = nonlinear_impedance(stuck, f, np.full(f.shape, 1e-3))
    np.testing.assert_allclose(Z, linear_impedance(sample_damper, f), rtol=1e-6)
    np.testing.assert_allclose(solve_span(short_case, stuck).amplitude_m,
                               solve_span(short_case, sample_damper).amplitude_m, rtol=1e-5)


def test_sweep_of_a_nonlinear_damper_agrees_with_the_exact_iteration(short_case, friction_damper):
    sweep = position_sweep(short_case, friction_damper, np.array([0.8, 1.3]), table_points=24)
    exact = solve_span(short_case, friction_damper, positions_m=(1.3,))
    np.testing.assert_allclose(sweep.strain_pkpk[1], exact.strain_pkpk, rtol=2e-3)


def test_impedance_table_interpolation_is_exact_for_a_quadratic_in_log_u():
    from sbcore.span import ImpedanceTable

    f = np.array([10.0, 20.0, 30.0])
    ref = np.array([1e-3, 2e-3, 5e-4])
    factors = np.geomspace(1e-3, 2.0, 12)
    L = np.log(factors[:, None] * ref)
    coeff = np.array([1 + 2j, -0.5 + 0.1j, 0.03 - 0.02j])
    table = ImpedanceTable(f, ref, factors, coeff[0] + coeff[1] * L + coeff[2] * L**2,
                           np.ones((12, 3), dtype=bool))
    rng = np.random.default_rng(1)
    u = np.exp(rng.uniform(np.log(factors[1]), np.log(factors[-2]), (50, 1))) * ref
    lu = np.log(u)
    np.testing.assert_allclose(table.at(u), coeff[0] + coeff[1] * lu + coeff[2] * lu**2, rtol=1e-12)
    # at the ladder's own points it returns the tabulated values
    np.testing.assert_allclose(table.at(factors[:, None] * ref), table.impedance_N_s_m, rtol=1e-12)


def test_cubic_stiffness_converges_where_the_state_is_unique(short_case, sample_damper):
    """A softening cubic spring (the fit's cubic stiffness): the iteration settles, and the
    impedance solved again at the final clamp amplitudes re-balances to the same Y."""
    from sbcore.nonlinear import CubicStiffness

    damper = dataclasses.replace(sample_damper, nonlinear=(CubicStiffness("large", -5e8),))
    r = solve_span(short_case, damper)
    assert r.converged.mean() > 0.9
    Z, _ = nonlinear_impedance(damper, r.frequency_hz, r.clamp_amplitude_m[0])
    again = solve_balance(short_case, r.frequency_hz, Z[None], np.full((1, len(Z)), 1.3))
    ok = r.converged
    np.testing.assert_allclose(again.amplitude_m[ok], r.amplitude_m[ok], rtol=1e-4)
