"""Condensation onto the nonlinear DOFs, exact (dynamic-Lagrangian) Coulomb friction, exact
Coulomb time integration and curvature step control."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sbcore import hbm
from sbcore.hbm.linear import choose_condensation
from sbcore.hbm.residual import HarmonicProblem
from sbcore.hbm.timeint import periodic_steady_state, stuck_linear_response

from .systems import nlvib_beam, nlvib_two_dof_cubic


def _chain(n=6):
    """A spring-mass chain, every element kind on its first DOFs, hysteretic D callable."""
    K = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    M = np.diag(np.linspace(1.0, 2.0, n))
    F = np.zeros(n, complex)
    F[-1], F[2] = 0.3, 0.1j
    s = hbm.System(M, K, C=0.01 * K, D=lambda w: 0.02 / max(w, 1e-9) * K, force=F)
    s.add(hbm.CubicSpring(0.5, dof=0))
    s.add(hbm.Jenkins(0.8, 0.05, dof=1, dof2=0))
    s.add(hbm.CoulombFriction(0.03, dof=1, velocity_scale=0.05))
    s.add(hbm.CoulombFriction(0.04, dof=2, gains=(-1.0, 1.0)))
    return s


def test_condensation_is_chosen_for_few_nonlinear_dofs():
    assert HarmonicProblem(_chain(), 3).linear.condensed
    assert HarmonicProblem(_chain(), 3).size == 7 * 3
    assert not HarmonicProblem(_chain(), 3, condensation=False).linear.condensed
    assert choose_condensation(16, 8) and not choose_condensation(16, 9)
    assert not choose_condensation(5, 0)


@pytest.mark.parametrize("omega", [0.4, 0.9])
def test_condensed_and_full_forms_give_the_same_solution(omega):
    s = _chain()
    full = hbm.solve(s, omega, harmonics=3, condensation=False)
    cond = hbm.solve(s, omega, harmonics=3, condensation=True)
    assert full.converged and cond.converged
    assert np.allclose(cond.coefficients, full.coefficients, rtol=1e-7,
                       atol=1e-9 * np.abs(full.coefficients).max())
    # the expanded condensed solution solves the full equations
    p = HarmonicProblem(s, 3, condensation=False)
    R = p.evaluate(p.restrict(cond.coefficients), omega)[0]
    assert np.linalg.norm(R) < 1e-8 * np.linalg.norm(p.fex)


def test_condensed_jacobian_with_exact_friction_matches_finite_differences():
    s = _chain()
    p = HarmonicProblem(s, 2, 64)
    assert p.linear.condensed and p.coulomb is not None
    rng = np.random.default_rng(5)
    x = p.linear_guess(0.8) + 0.05 * rng.normal(size=p.size)
    R, J, dw = p.evaluate(x, 0.8)
    h = 1e-7
    Jfd = np.array([(p.evaluate(x + h * e, 0.8)[0] - p.evaluate(x - h * e, 0.8)[0]) / (2 * h)
                    for e in np.eye(p.size)]).T
    dfd = (p.evaluate(x, 0.8 + h)[0] - p.evaluate(x, 0.8 - h)[0]) / (2 * h)
    assert np.allclose(J, Jfd, atol=1e-5 * np.abs(J).max())
    assert np.allclose(dw, dfd, atol=1e-5 * np.abs(dw).max())


def test_exact_friction_sticks_completely_below_the_slip_force():
    """Small load: the contact sticks, its coordinate does not move at all, and the response
    is that of the structure with the contact held."""
    s = hbm.System([[1.0, 0], [0, 1.0]], [[2.0, -1], [-1, 1.0]], C=0.01 * np.eye(2),
                   force=[0.0, 0.01]).add(hbm.CoulombFriction(1.0, dof=0))
    sol = hbm.solve(s, 0.7, harmonics=5)
    assert sol.converged
    assert np.abs(sol.coefficients[:, 0]).max() < 1e-12
    held = 0.01 / (1.0 - 0.49 + 0.007j)
    assert sol.harmonic(1)[1] == pytest.approx(held, rel=1e-9)


def test_exact_coulomb_time_integration_is_the_stiff_jenkins_limit():
    """Newmark with exact Coulomb stick/slip against a Jenkins element whose spring is stiffer
    and stiffer (2048 steps per period, so that the stiff spring is resolved): the
    difference falls steadily towards the exact law."""
    kw = dict(M=[[1.0]], K=[[1.0]], C=[[0.02]], force=[0.1])
    exact = periodic_steady_state(hbm.System(**kw, elements=[hbm.CoulombFriction(0.03, dof=0)]),
                                  0.9, steps=2048, rtol_steady=1e-10)
    assert exact.settled and exact.unresolved_steps == 0
    diffs = []
    for k in (1e2, 1e3, 1e4):
        r = periodic_steady_state(hbm.System(**kw, elements=[hbm.Jenkins(k, 0.03, dof=0)]), 0.9,
                                  steps=2048, rtol_steady=1e-10)
        diffs.append(abs(r.harmonic(1)[0] - exact.harmonic(1)[0]) / abs(exact.harmonic(1)[0]))
    assert diffs[1] < 0.4 * diffs[0] and diffs[2] < 0.5 * diffs[1]
    assert diffs[2] < 2.5e-3


def test_beam_exact_friction_at_1N_matches_exact_time_integration():
    """NLvib's beam, default (exact) CoulombFriction(1.5, dof=4), 1.0 N: the resonance peak
    within 0.5 % of exact-Coulomb time integration, condensed onto the contact DOF."""
    s, w0, w1, tip = nlvib_beam(1.0)
    sx = hbm.System(s.M, s.K, C=s.C, force=s.force,
                    elements=[replace(s.elements[0], velocity_scale=None)])
    b = hbm.continuation(sx, 130.0, 118.0, harmonics=7, stability=False)
    assert b.converged.all()
    a = b.amplitude(tip)
    j = int(np.argmax(a))
    ref = periodic_steady_state(sx, b.omega[j], steps=512, harmonics=3, rtol_steady=1e-8,
                                initial=stuck_linear_response(sx, b.omega[j]))
    assert ref.settled
    assert abs(abs(ref.harmonic(1)[tip]) - a[j]) < 5e-3 * a[j]


def test_curvature_step_control_resolves_peak_and_folds():
    """The adaptive curve against a dense one (max_step 0.005): same peak and turning points,
    in far fewer points."""
    s = nlvib_two_dof_cubic()
    b = hbm.continuation(s, 0.8, 1.4, harmonics=3, stability=False)
    dense = hbm.continuation(s, 0.8, 1.4, harmonics=3, stability=False, step=0.002, max_step=0.005)
    assert b.converged.all() and dense.converged.all()
    assert len(b) < len(dense) / 3
    a, ad = b.amplitude(1), dense.amplitude(1)
    assert a.max() == pytest.approx(ad.max(), rel=2e-3)
    assert b.omega[np.argmax(a)] == pytest.approx(dense.omega[np.argmax(ad)], rel=2e-3)
    tp, tpd = b.omega[b.turning_points()], dense.omega[dense.turning_points()]
    assert len(tp) == len(tpd) == 2
    assert np.allclose(np.sort(tp), np.sort(tpd), rtol=1e-3)


def test_beam_exact_friction_at_02N_converges_in_harmonics_to_time_integration():
    """Mostly sticking contact (0.2 N): the dynamic Lagrangian converges to exact-Coulomb
    time integration as H grows (the stick plateaus need many harmonics)."""
    s, _, _, tip = nlvib_beam(0.2)
    sx = hbm.System(s.M, s.K, C=s.C, force=s.force,
                    elements=[replace(s.elements[0], velocity_scale=None)])
    w = 190.0
    ref = periodic_steady_state(sx, w, steps=512, harmonics=3, rtol_steady=1e-8,
                                initial=stuck_linear_response(sx, w))
    assert ref.settled
    a_ref = abs(ref.harmonic(1)[tip])
    errs = []
    for H in (13, 51):
        sol = hbm.solve(sx, w, harmonics=H, max_iter=80)
        assert sol.converged
        errs.append(abs(sol.amplitude(tip) - a_ref) / a_ref)
    assert errs[1] < 0.5 * errs[0]
    assert errs[1] < 5e-3
