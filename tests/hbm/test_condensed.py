"""Condensation onto the nonlinear DOFs, exact (dynamic-Lagrangian) Coulomb friction, exact
Coulomb time integration and curvature step control."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sbcore import hbm
from sbcore.hbm.coulomb import CONVERGED_CONTACT_HARMONICS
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
    assert HarmonicProblem(_chain(), 3, contact_harmonics=0).size == 7 * 3
    # exact friction: the contact harmonics default to CONVERGED_CONTACT_HARMONICS, odd above H
    p = HarmonicProblem(_chain(), 3)
    assert p.solver_harmonics == CONVERGED_CONTACT_HARMONICS
    assert p.output_size == 7 * 3
    assert p.size == (7 + 2 * len(range(5, CONVERGED_CONTACT_HARMONICS + 1, 2))) * 3
    assert HarmonicProblem(_chain(), 3, condensation=False).solver_harmonics == 3
    assert not HarmonicProblem(_chain(), 3, condensation=False).linear.condensed
    assert choose_condensation(16, 8) and not choose_condensation(16, 9)
    assert not choose_condensation(5, 0)


@pytest.mark.parametrize("omega", [0.4, 0.9])
def test_condensed_and_full_forms_give_the_same_solution(omega):
    s = _chain()
    full = hbm.solve(s, omega, harmonics=3, condensation=False)
    cond = hbm.solve(s, omega, harmonics=3, condensation=True, contact_harmonics=0)
    assert full.converged and cond.converged
    assert np.allclose(cond.coefficients, full.coefficients, rtol=1e-7,
                       atol=1e-9 * np.abs(full.coefficients).max())
    # the expanded condensed solution solves the full equations
    p = HarmonicProblem(s, 3, condensation=False)
    R = p.evaluate(p.restrict(cond.coefficients), omega)[0]
    assert np.linalg.norm(R) < 1e-8 * np.linalg.norm(p.fex)


@pytest.mark.parametrize(("contact", "samples"), [(0, 64), (51, 256)])
def test_condensed_jacobian_with_exact_friction_matches_finite_differences(contact, samples):
    """Also with contact harmonics (odd ones above H, enough of them for the stick-mask FFT
    assembly of the friction Jacobian)."""
    s = _chain()
    p = HarmonicProblem(s, 2, samples, contact_harmonics=contact)
    assert p.linear.condensed and p.coulomb is not None
    assert p.solver_harmonics == max(2, contact)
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


def _beam_exact(fex):
    s, _, _, tip = nlvib_beam(fex)
    sx = hbm.System(s.M, s.K, C=s.C, force=s.force,
                    elements=[replace(s.elements[0], velocity_scale=None)])
    return sx, tip


def _exact_ti(sx, tip, w):
    ref = periodic_steady_state(sx, w, steps=512, harmonics=3, rtol_steady=1e-8,
                                initial=stuck_linear_response(sx, w))
    assert ref.settled
    return abs(ref.harmonic(1)[tip])


def test_default_exact_friction_at_02N_matches_exact_time_integration():
    """Mostly sticking contact (0.2 N): the default CoulombFriction (contact harmonics
    refined automatically) within 0.5 % of the response range of exact-Coulomb time
    integration below, at and above the peak (196 rad/s); solving only for the asked
    harmonics is not."""
    sx, tip = _beam_exact(0.2)
    ref = {w: _exact_ti(sx, tip, w) for w in (186.0, 196.0, 230.0, 350.0)}
    span = ref[196.0] - ref[350.0]  # the response range of the 370 -> 110 rad/s sweep
    assert span > 0.55 * ref[196.0]
    for w in (186.0, 196.0, 230.0):
        sol = hbm.solve(sx, w, harmonics=7)
        assert sol.converged and sol.coefficients.shape == (15, sx.n)
        assert abs(sol.amplitude(tip) - ref[w]) < 5e-3 * span
    unrefined = [abs(hbm.solve(sx, w, harmonics=7, contact_harmonics=0).amplitude(tip) - ref[w])
                 for w in (186.0, 196.0)]
    assert max(unrefined) > 1e-2 * span


def test_contact_harmonic_refinement_converges_to_exact_time_integration():
    """At 186 rad/s, 0.2 N, the error falls as the contact harmonics are raised (the result
    keeps H = 7), and odd-only harmonics above H give the all-harmonics solution."""
    sx, tip = _beam_exact(0.2)
    a_ref = _exact_ti(sx, tip, 186.0)
    errs = []
    for hc in (31, 63, 127):
        sol = hbm.solve(sx, 186.0, harmonics=7, contact_harmonics=hc)
        assert sol.converged
        errs.append(abs(sol.amplitude(tip) - a_ref) / a_ref)
    assert errs[2] < 0.5 * errs[1] < 0.5 * errs[0]
    assert errs[2] < 3e-3
    odd = hbm.solve(sx, 196.0, harmonics=7, contact_harmonics=31, samples=512)
    every = hbm.solve(sx, 196.0, harmonics=31, samples=512, initial=odd.coefficients,
                      contact_harmonics=0)
    assert every.converged
    assert np.allclose(every.coefficients[:15], odd.coefficients, rtol=0,
                       atol=1e-10 * np.abs(odd.coefficients).max())
    assert np.abs(every.coefficients[3::4]).max() < 1e-12 * np.abs(odd.coefficients).max()
