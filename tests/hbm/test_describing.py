"""Closed-form describing functions (harmonics=1) against finite differences, the AFT path with
many samples, and the equivalent-linearisation frequency response; the vectorised Jenkins
march against the sequential one."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from sbcore import hbm
from sbcore.hbm import damper as hd
from sbcore.hbm.aft import FourierBasis, jenkins_forces, jenkins_forces_sequential
from sbcore.hbm.describing import describing_group_forces, tanh_friction_integral
from sbcore.hbm.residual import HarmonicProblem

from .test_aft import _system_all_elements as aft_system
from .test_aft import finite_difference_jacobian
from .test_damper import one_arm


def _system_all_elements():
    # the AFT tests' system, plus a Jenkins with opposite gains and one that stays stuck
    s = aft_system()
    s.add(hbm.Jenkins(0.7, 0.05, dof=1, gains=(-1.0, 1.0)))
    s.add(hbm.Jenkins(0.7, 50.0, dof=1, dof2=2))  # stays stuck
    return s


def _jenkins_nu(X, k, Fs):
    """The physics notes' closed form, written out independently of sbcore."""
    Xs = Fs / k
    if X <= Xs:
        return complex(k)
    beta = np.arccos(1 - 2 * Xs / X)
    return complex(k / np.pi * (beta - 0.5 * np.sin(2 * beta)), 4 * Fs / (np.pi * X) * (1 - Xs / X))


def _state(seed=7, size=18):
    return 0.5 * np.random.default_rng(seed).normal(size=size)


def test_closed_form_is_used_only_for_one_harmonic():
    s = _system_all_elements()
    assert HarmonicProblem(s, 1).closed_form
    assert not HarmonicProblem(s, 1, exact_describing_function=False).closed_form
    assert not HarmonicProblem(s, 3).closed_form


@pytest.mark.parametrize("seed", [7, 8, 9])
def test_closed_form_jacobian_matches_finite_differences(seed):
    s = _system_all_elements()
    p = HarmonicProblem(s, 1)
    X = _state(seed, p.size)
    om = 1.3
    R, J, dRdw = p.evaluate(X, om)
    Jfd, dfd = finite_difference_jacobian(p, X, om)
    assert np.allclose(J, Jfd, rtol=0, atol=1e-7 * np.abs(J).max())
    assert np.allclose(dRdw, dfd, rtol=0, atol=1e-7 * np.abs(dRdw).max())


def test_closed_form_at_zero_amplitude_is_the_stuck_linear_system():
    s = _system_all_elements()
    p = HarmonicProblem(s, 1)
    F, J, _ = p.nonlinear(np.zeros(p.size), 1.3)
    q = HarmonicProblem(s, 1, 64, exact_describing_function=False)
    Fa, Ja, _ = q.nonlinear(np.zeros(p.size), 1.3)
    assert np.allclose(F, 0.0) and np.allclose(Fa, 0.0)
    assert np.allclose(J, Ja, atol=1e-12)


@pytest.mark.parametrize("seed", [7, 8, 9])
def test_closed_form_matches_aft_with_many_samples(seed):
    s = _system_all_elements()
    p = HarmonicProblem(s, 1)
    q = HarmonicProblem(s, 1, 2048, exact_describing_function=False)
    X = _state(seed, p.size)
    om = 1.3
    F, J, dW = p.nonlinear(X, om)
    Fa, Ja, dWa = q.nonlinear(X, om)
    assert np.max(np.abs(F - Fa)) <= 1e-5 * np.max(np.abs(Fa))
    assert np.max(np.abs(dW - dWa)) <= 1e-5 * np.max(np.abs(dWa))
    # The AFT Jacobian resolves each slip onset to one sample: its error is O(1/N).
    assert np.max(np.abs(J - Ja)) <= 5e-3 * np.max(np.abs(Ja))
    Jv, Jva = p.velocity_jacobian(X, om), q.velocity_jacobian(X, om)
    assert np.max(np.abs(Jv - Jva)) <= 1e-8 * np.max(np.abs(Jva))


@pytest.mark.parametrize("X", [0.0, 0.3, 0.5, 0.5000001, 0.8, 1.5, 4.0, 30.0])
def test_jenkins_element_closed_form_and_aft_limit(X):
    k, Fs = 2.0, 1.0  # X_s = 0.5
    phase = 0.7
    a = np.array([[0.2], [X * np.cos(phase)], [-X * np.sin(phase)]])  # x1 = X e^{i phase}
    gf = describing_group_forces("jenkins", a, 1.0, np.array([k]), np.array([Fs]))
    f1 = gf.F[1, 0] - 1j * gf.F[2, 0]
    x1 = a[1, 0] - 1j * a[2, 0]
    assert gf.F[0, 0] == 0.0
    assert f1 == pytest.approx(_jenkins_nu(X, k, Fs) * x1, rel=1e-13, abs=1e-15)
    ref = jenkins_forces(FourierBasis.create(1, 8192), a, np.array([k]), np.array([Fs]))
    assert np.allclose(gf.F, ref.F, rtol=0, atol=1e-6 * max(k * X, 1e-12))


@pytest.mark.parametrize("r", [0.0, 1e-5, 5e-4, 2e-3, 0.3, 2.0, 17.0, 40.0, 1e3, 1e6])
def test_regularised_coulomb_integral(r):
    t = np.linspace(0.0, np.pi, 400001)
    ref = np.trapezoid(np.tanh(r * np.sin(t)) * np.sin(t), t)
    dref = np.trapezoid(np.sin(t) ** 2 * (1.0 - np.tanh(r * np.sin(t)) ** 2), t)
    val, dval = tanh_friction_integral(np.array([r]))
    assert val[0] == pytest.approx(ref, rel=1e-8, abs=1e-14)
    assert dval[0] == pytest.approx(dref, rel=1e-6, abs=1e-12)
    assert val[0] <= 2.0


@pytest.mark.parametrize("w", [0.5, 0.8, 0.95, 1.1, 1.6])
def test_jenkins_oscillator_equals_equivalent_linearisation(w):
    """H = 1: x1 = F / (k - m w^2 + i c w + nu(|x1|)) with nu the Jenkins closed form."""
    m, c, k, kj, Fs, F = 1.0, 0.02, 1.0, 0.5, 0.05, 0.05
    s = hbm.System([[m]], [[k]], C=[[c]], force=[F]).add(hbm.Jenkins(kj, Fs, dof=0))
    sol = hbm.solve(s, w, harmonics=1, tol=1e-12)
    assert sol.converged
    x1 = sol.harmonic(1)[0]
    X = abs(x1)
    assert x1 == pytest.approx(F / (k - m * w * w + 1j * c * w + _jenkins_nu(X, kj, Fs)), rel=1e-10)

    # the amplitude equation has a root there (off the jump region it is the only one)
    def g(A):
        return abs(k - m * w * w + 1j * c * w + _jenkins_nu(A, kj, Fs)) * A - F

    lo, hi = 0.5 * X, 2.0 * X
    if g(lo) * g(hi) < 0:
        assert brentq(g, lo, hi, xtol=1e-14) == pytest.approx(X, rel=1e-9)


def test_opt_out_keeps_the_aft_path():
    m, c, k = 1.0, 0.02, 1.0
    s = hbm.System([[m]], [[k]], C=[[c]], force=[0.05]).add(hbm.Jenkins(0.5, 0.05, dof=0))
    w = 1.05
    exact = hbm.solve(s, w, harmonics=1).harmonic(1)[0]
    assert abs(exact) > 0.2  # slips (X_s = 0.1)
    coarse = hbm.solve(s, w, harmonics=1, samples=32, exact_describing_function=False).harmonic(1)[0]
    fine = hbm.solve(s, w, harmonics=1, samples=4096, exact_describing_function=False).harmonic(1)[0]
    assert 1e-7 < abs(coarse - exact) / abs(exact) < 5e-2
    assert abs(fine - exact) / abs(exact) < 1e-5


def test_damper_strand_friction_closed_form_vs_aft():
    d = one_arm()
    f = np.linspace(6.0, 14.0, 17)
    acc = hd.cam_base_acceleration(f, 1.0e-3)
    nl = hd.StrandFriction("large", 0.5, (0.02, 0.06))
    r = hd.nonlinear_frequency_response(d, f, acc, nl)
    ra = hd.nonlinear_frequency_response(d, f, acc, nl, samples=2048, exact_describing_function=False)
    assert r.converged.all() and ra.converged.all()
    for name in r.acceleration:
        a, b = r.acceleration[name], ra.acceleration[name]
        assert np.max(np.abs(a - b)) <= 1e-5 * np.max(np.abs(b))
    assert np.max(np.abs(r.force - ra.force)) <= 1e-5 * np.max(np.abs(ra.force))


@pytest.mark.parametrize("H, N", [(1, 64), (3, 16), (5, 64), (5, 256)])
def test_vectorised_jenkins_march_equals_sequential(H, N):
    rng = np.random.default_rng(H * N)
    b = FourierBasis.create(H, N)
    m = 9
    a = rng.normal(size=(2 * H + 1, m)) / np.arange(1, 2 * H + 2)[:, None]
    a[:, 1] = 0.0
    a[1, 1] = 1.3  # symmetric cosine input (samples tie)
    k = rng.uniform(0.5, 2.0, m)
    Fs = rng.uniform(0.0, 1.5, m)
    Fs[0], Fs[2] = 0.0, 50.0  # always slipping, always stuck
    A = jenkins_forces_sequential(b, a, k, Fs)
    B = jenkins_forces(b, a, k, Fs)
    assert np.allclose(B.F, A.F, rtol=0, atol=1e-13)
    assert np.allclose(B.dF_da, A.dF_da, rtol=0, atol=1e-13)
