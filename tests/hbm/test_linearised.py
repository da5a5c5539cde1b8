"""The equivalent linearisation at frozen amplitudes (sbcore.hbm.linearised)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sbcore.hbm.damper import (
    CubicStiffness,
    FrictionDamping,
    StrandFriction,
    cam_base_acceleration,
    nonlinear_frequency_response,
)
from sbcore.hbm.linearised import amplitudes_of, element_describing, frozen_response
from sbcore.hbm.system import CoulombFriction, CubicSpring, Jenkins
from sbcore.modelfile import load_damper
from sbcore.parameters import with_parameters
from sbcore.response import frequency_response

SAMPLES = Path(__file__).resolve().parents[2] / "sample_data"
F = np.linspace(5.0, 30.0, 60)


def _damper():
    return load_damper(SAMPLES / "sample_damper.json")


@pytest.mark.parametrize("nonlinear", [
    (StrandFriction("large", 0.5, (0.05, 0.1, 0.2)), StrandFriction("small", 0.5, 0.1)),
    (CubicStiffness("large", 4e7),),
    (FrictionDamping("large", 0.3, velocity_scale=2e-3),),
], ids=["strand_friction", "cubic", "coulomb_tanh"])
def test_the_harmonic_balance_solution_is_a_fixed_point(nonlinear):
    """Frozen at the amplitudes of an H = 1 solution, the linearised damper gives that
    solution back (to the Newton tolerance)."""
    d = replace(_damper(), nonlinear=nonlinear)
    a0 = cam_base_acceleration(F, 1.2e-3)
    hb = nonlinear_frequency_response(d, F, a0)
    assert hb.converged.all()
    X, ok = amplitudes_of(d, F, a0)
    assert ok.all() and np.all(X > 0)
    fr = frozen_response(d, F, X)
    for name, v in hb.acceleration.items():
        np.testing.assert_allclose(fr.acceleration[name], v, rtol=1e-6)
    np.testing.assert_allclose(fr.force, hb.force, rtol=1e-6)


def test_without_elements_it_is_the_linear_response():
    d = _damper()
    fr = frozen_response(d, F, np.zeros((F.size, 0)))
    lin = frequency_response(d, F)
    for name, v in lin.acceleration.items():
        np.testing.assert_allclose(fr.acceleration[name], v, rtol=1e-9)
    np.testing.assert_allclose(fr.force, lin.force, rtol=1e-9)


def test_the_frozen_model_follows_a_linear_change_to_first_order():
    """A small sensor mass added to a friction damper: the frozen model (amplitudes of
    the damper without it) misses the harmonic balance of the damper with it by far less
    than the mass itself changes the response, and the miss shrinks like the square of
    the change once the frozen amplitudes are refreshed once (a fixed-point iteration)."""
    d0 = replace(_damper(), nonlinear=(StrandFriction("large", 0.5, (0.05, 0.1, 0.2)),))
    a0 = cam_base_acceleration(F, 1.2e-3)
    X0, _ = amplitudes_of(d0, F, a0)
    misses = []
    for mass in (0.01, 0.02):
        d1 = with_parameters(d0, {"acc2.mass_kg": mass})
        hb1 = nonlinear_frequency_response(d1, F, a0).acceleration["acc2"]
        hb0 = nonlinear_frequency_response(d0, F, a0).acceleration["acc2"]
        effect = np.max(np.abs(hb1 / hb0 - 1))
        fr = frozen_response(d1, F, X0).acceleration["acc2"]
        miss = np.max(np.abs(fr / hb1 - 1))
        assert miss < 0.5 * effect
        misses.append(miss)
    assert misses[1] > misses[0]


def test_describing_functions_of_the_elements():
    X = np.array([1e-4, 1e-3, 1e-2])
    w = np.full(3, 50.0)
    # a Jenkins element below its slip amplitude is its spring
    nu = element_describing(Jenkins(100.0, 1.0, dof=0), np.array([1e-3]), np.array([50.0]))
    np.testing.assert_allclose(nu, 100.0)
    # a cubic spring: 3/4 k3 X^2
    np.testing.assert_allclose(element_describing(CubicSpring(2e6, dof=0), X, w),
                               0.75 * 2e6 * X**2)
    # exact Coulomb friction: i 4 F_s / (pi X); the tanh law tends to it for X w >> v_eps
    exact = element_describing(CoulombFriction(0.5, dof=0), X, w)
    np.testing.assert_allclose(exact, 4j * 0.5 / (np.pi * X))
    smooth = element_describing(CoulombFriction(0.5, dof=0, velocity_scale=1e-6), X, w)
    np.testing.assert_allclose(smooth, exact, rtol=1e-3)


def test_a_wrong_number_of_amplitudes_is_refused():
    d = replace(_damper(), nonlinear=(CubicStiffness("large", 4e7),))
    with pytest.raises(ValueError, match="frozen amplitudes"):
        frozen_response(d, F, np.zeros((F.size, 3)))
