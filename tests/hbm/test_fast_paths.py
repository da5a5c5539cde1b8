"""The cheaper evaluations of the harmonic-balance residual equal the straightforward ones.

* ``HarmonicProblem.residual`` (the line search's trials) equals ``evaluate(...)[0]``;
* Newton with residual-only trials has the iterates of Newton evaluating the Jacobian at
  every trial;
* the modal sums of the condensed blocks (proportional damping) equal the solve of the
  linear DOFs, and are refused where they do not apply;
* the block-diagonal assembly of the refined exact-friction Jacobian matches finite
  differences;
* the play operator marched for one period from the input's maximum equals the two-period
  march (the prefix scan).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sbcore import hbm
from sbcore.hbm import aft
from sbcore.hbm.linear import modal_condensation
from sbcore.hbm.residual import HarmonicProblem
from sbcore.hbm.solve import newton, refined_newton

from .systems import nlvib_beam


def _chain(n=6, *, kinds=True, callable_d=True):
    K = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    M = np.diag(np.linspace(1.0, 2.0, n))
    F = np.zeros(n, complex)
    F[-1], F[2] = 0.3, 0.1j
    D = (lambda w: 0.02 / max(w, 1e-9) * K) if callable_d else 0.02 * K
    s = hbm.System(M, K, C=0.01 * K, D=D, force=F)
    if kinds:
        s.add(hbm.CubicSpring(0.5, dof=0))
        s.add(hbm.Jenkins(0.8, 0.05, dof=1, dof2=0))
        s.add(hbm.CoulombFriction(0.03, dof=1, velocity_scale=0.05))
    s.add(hbm.CoulombFriction(0.04, dof=2, gains=(-1.0, 1.0)))
    return s


def _beam_exact(fex):
    s, _, _, tip = nlvib_beam(fex)
    return hbm.System(s.M, s.K, C=s.C, force=s.force,
                      elements=[replace(s.elements[0], velocity_scale=None)]), tip


@pytest.mark.parametrize(("harmonics", "contact", "condensation"),
                         [(1, 0, True), (1, 0, False), (3, 0, True), (3, 0, False), (2, 51, True)])
def test_residual_alone_equals_the_full_evaluation(harmonics, contact, condensation):
    p = HarmonicProblem(_chain(), harmonics, 128, condensation=condensation,
                        contact_harmonics=contact)
    rng = np.random.default_rng(3)
    for _ in range(3):
        x = p.linear_guess(0.8) + 0.05 * rng.normal(size=p.size)
        R = p.residual(x, 0.8)
        R_full, J, dw = p.evaluate(x, 0.8)  # reuses the friction state kept by residual()
        assert np.array_equal(R, R_full)
        fresh = HarmonicProblem(_chain(), harmonics, 128, condensation=condensation,
                                contact_harmonics=contact)
        R2, J2, dw2 = fresh.evaluate(x, 0.8)  # the state computed afresh
        assert np.array_equal(R, R2) and np.array_equal(J, J2) and np.array_equal(dw, dw2)
    # a kept state is not reused for another point, frequency or load
    x2 = x + 1e-3
    assert np.array_equal(p.residual(x2, 0.8), fresh.evaluate(x2, 0.8)[0])
    assert np.array_equal(p.residual(x2, 0.9), fresh.evaluate(x2, 0.9)[0])
    p.load_factor = fresh.load_factor = 0.5
    assert np.array_equal(p.residual(x2, 0.9), fresh.evaluate(x2, 0.9)[0])


def test_newton_with_residual_only_trials_has_the_same_iterates():
    """The reference evaluates R and J at every trial (the former loop)."""
    sx, _ = _beam_exact(0.2)
    p15 = HarmonicProblem(sx, 7, contact_harmonics=15)
    p = HarmonicProblem(sx, 7, contact_harmonics=31)
    w = 190.0
    start = refined_newton(p15, w, p15.linear_guess(w))
    assert start.converged
    x0 = p.embed(p15, start.x)
    got = newton(p, w, x0)
    scale = np.linalg.norm(p.fex)
    x = x0.copy()
    R, J, _ = p.evaluate(x, w)
    r = np.linalg.norm(R) / scale
    its = 0
    while r > 1e-9:
        dx = np.linalg.solve(J, -R)
        step = 1.0
        for _ in range(8):
            xn = x + step * dx
            Rn, Jn, _ = p.evaluate(xn, w)
            rn = np.linalg.norm(Rn) / scale
            if rn < r or step < 0.02:
                break
            step *= 0.5
        x, R, J, r = xn, Rn, Jn, rn
        its += 1
    assert got.converged and got.iterations == its > 2
    assert np.array_equal(got.x, x)


@pytest.mark.parametrize("hysteretic", [False, True])
def test_modal_blocks_equal_the_solve_of_the_linear_dofs(hysteretic):
    s = _chain(kinds=False, callable_d=False)
    if not hysteretic:
        s = hbm.System(s.M, s.K, C=s.C, force=s.force, elements=list(s.elements))
    p = HarmonicProblem(s, 3, contact_harmonics=41)
    lin = p.linear
    assert modal_condensation(s, lin.dofs) is not None
    for w in (0.3, 1.1, 2.9):
        modal = lin.operator_on_orders(w)
        lin._orders_cache, kept, lin._modal = None, lin._modal, None
        direct = lin.operator_on_orders(w)
        lin._orders_cache, lin._modal = None, kept
        for a, b in zip(modal, direct, strict=True):
            assert np.allclose(a, b, rtol=0.0, atol=1e-10 * np.abs(b).max())


def test_modal_blocks_are_refused_without_proportional_damping():
    s = _chain(kinds=False)  # D callable
    assert modal_condensation(s, np.array([1, 2])) is None
    C = np.diag(np.linspace(0.01, 0.05, 6))  # not diagonal in the modes
    s2 = hbm.System(s.M, s.K, C=C, force=s.force, elements=list(s.elements))
    assert modal_condensation(s2, np.array([1, 2])) is None


@pytest.mark.parametrize("hysteretic", [False, True])
def test_refined_friction_jacobian_matches_finite_differences(hysteretic):
    """Exact friction alone (block-diagonal product with the linear operator) and the modal
    blocks (proportional damping), contact harmonics odd above H."""
    s = _chain(kinds=False, callable_d=not hysteretic)
    p = HarmonicProblem(s, 2, 256, contact_harmonics=51)
    assert p.solver_harmonics == 51 and not p.groups and p.coulomb is not None
    rng = np.random.default_rng(7)
    x = p.linear_guess(0.8) + 0.05 * rng.normal(size=p.size)
    R, J, dw = p.evaluate(x, 0.8)
    h = 1e-7
    Jfd = np.array([(p.residual(x + h * e, 0.8) - p.residual(x - h * e, 0.8)) / (2 * h)
                    for e in np.eye(p.size)]).T
    dfd = (p.residual(x, 0.8 + h) - p.residual(x, 0.8 - h)) / (2 * h)
    assert np.allclose(J, Jfd, atol=1e-5 * np.abs(J).max())
    assert np.allclose(dw, dfd, atol=1e-5 * np.abs(dw).max())


def test_one_period_play_march_equals_the_prefix_scan():
    rng = np.random.default_rng(11)
    for trial in range(300):
        N = int(rng.choice([8, 64, 512]))
        x = rng.standard_normal((N, 2)).cumsum(axis=0) * rng.uniform(0.1, 3.0)
        if trial % 3 == 0:
            x = np.round(x, 1)  # ties at the extremes and on the bounds
        start = x.mean(axis=0) + 0.1 * rng.standard_normal(2)
        Xs = rng.uniform(0.01, 3.0, 2)
        z, i = aft._play_sequential(x, start, Xs)
        zs, is_ = aft._play_scan(x, start, Xs)
        assert np.array_equal(z, zs) and np.array_equal(i, is_)


@pytest.mark.parametrize(("harmonics", "contact", "samples"), [(7, 127, 512), (30, 30, 128),
                                                               (5, 61, 256)])
def test_stick_jacobian_by_blocks_equals_the_product(harmonics, contact, samples):
    """The Jenkins/Coulomb Jacobian from the stick mask's DFT (2 x 2 blocks per pair of
    harmonics) and the stick intervals' running sums equals P [k (E_j - E_r(j))]."""
    from sbcore.hbm.coulomb import solver_rows

    full = aft.FourierBasis.create(contact, samples)
    rows = solver_rows(harmonics, contact, odd_only=True)
    basis = full.restricted(rows) if len(rows) != 2 * contact + 1 else full
    nc = basis.E.shape[1]
    assert nc >= aft._GRAM_COLUMNS
    rng = np.random.default_rng(2)
    k = np.array([2.0, 0.5])
    Eext = np.vstack([basis.E, np.eye(nc)[:1]])
    for slip in (0.05, 0.3, 1.0, 50.0):  # slipping most of the time ... stuck throughout
        a = rng.standard_normal((nc, 2)) / (1.0 + np.arange(nc))[:, None]
        _, idx = aft.jenkins_play(basis, a, k, np.array([slip, slip]))
        got = aft.jenkins_jacobian(basis, idx, k)
        gs = k[None, :, None] * (basis.E[:, None, :] - Eext[idx])
        ref = np.tensordot(basis.P, gs, axes=(1, 0)).transpose(1, 0, 2)
        assert np.max(np.abs(got - ref)) < 1e-13 * max(1.0, np.abs(ref).max())


def test_result_of_a_refined_problem_recovers_only_its_harmonics():
    """expand() recovers the linear DOFs of the result's H harmonics alone; they equal the
    first rows of the recovery at every contact harmonic."""
    p = HarmonicProblem(_chain(kinds=False), 3, contact_harmonics=41)
    rng = np.random.default_rng(4)
    x = p.linear_guess(0.8) + 0.05 * rng.normal(size=p.size)
    got = p.expand(x, 0.8)
    assert got.shape == (7, 6)
    assert np.allclose(got, p.coefficients(x, 0.8)[:7], rtol=0.0, atol=1e-14 * np.abs(got).max())
