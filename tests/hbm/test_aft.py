"""Fourier/AFT machinery: exactness, analytic Jacobians, describing functions, loop areas."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore import hbm
from sbcore.hbm.aft import (
    FourierBasis,
    cubic_forces,
    from_complex,
    jenkins_forces,
    tanh_friction_forces,
    to_complex,
)
from sbcore.hbm.residual import HarmonicProblem


def _first_harmonic_df(gf, X):
    """Complex describing function nu = F_1 / X_1 from group forces of x = X cos tau."""
    return to_complex(gf.F)[1, 0] / X


def test_synthesis_analysis_and_derivative_are_exact():
    b = FourierBasis.create(5, 64)
    rng = np.random.default_rng(1)
    a = rng.normal(size=11)
    assert np.allclose(b.P @ (b.E @ a), a, atol=1e-13)
    tau = 2 * np.pi * np.arange(64) / 64
    x = a[0] + sum(a[2 * k - 1] * np.cos(k * tau) + a[2 * k] * np.sin(k * tau) for k in range(1, 6))
    dx = sum(-k * a[2 * k - 1] * np.sin(k * tau) + k * a[2 * k] * np.cos(k * tau) for k in range(1, 6))
    assert np.allclose(b.E @ a, x) and np.allclose(b.Ed @ a, dx)
    Z = rng.normal(size=(6, 3)) + 1j * rng.normal(size=(6, 3))
    Z[0] = Z[0].real
    assert np.allclose(to_complex(from_complex(Z)), Z)


def test_too_few_samples_refused():
    with pytest.raises(ValueError):
        FourierBasis.create(7, 15)


def test_cubic_describing_function_is_three_quarters_x_squared():
    b = FourierBasis.create(1, 16)
    X = 0.7
    gf = cubic_forces(b, np.array([[0.0], [X], [0.0]]), np.array([2.0]))
    nu = _first_harmonic_df(gf, X)
    assert nu == pytest.approx(0.75 * 2.0 * X**2, rel=1e-13)


@pytest.mark.parametrize("X", [0.5, 1.0, 1.5, 3.0, 10.0])
def test_jenkins_describing_function_matches_closed_form(X):
    k, Fs = 2.0, 1.0  # X_s = 0.5
    Xs = Fs / k
    b = FourierBasis.create(1, 2048)
    gf = jenkins_forces(b, np.array([[0.0], [X], [0.0]]), np.array([k]), np.array([Fs]))
    nu = _first_harmonic_df(gf, X)
    if X <= Xs:
        re, im = k, 0.0
    else:
        beta = np.arccos(1 - 2 * Xs / X)
        re = k / np.pi * (beta - 0.5 * np.sin(2 * beta))
        im = 4 * Fs / (np.pi * X) * (1 - Xs / X)
    # The slip onset is resolved to one sample in 2048.
    assert nu.real == pytest.approx(re, rel=2e-3, abs=1e-3 * k)
    assert nu.imag == pytest.approx(im, rel=2e-3, abs=1e-3 * k)


def test_jenkins_stuck_carries_no_mean_force():
    b = FourierBasis.create(3, 64)
    a = np.array([[0.3], [0.1], [0.05], [0.0], [0.02], [0.0], [0.0]])
    gf = jenkins_forces(b, a, np.array([1.0]), np.array([10.0]))
    expected = a.copy()
    expected[0] = 0.0
    assert np.allclose(gf.F, 1.0 * expected, atol=1e-12)


@pytest.mark.parametrize("X", [1.0, 2.0, 5.0])
def test_dissipated_energy_equals_hysteresis_loop_area(X):
    """W = pi Im(F_1 conj(X_1)) from the harmonics equals the area of the f-x loop,
    and both equal the closed form 4 F_s (X - X_s) of a Jenkins element."""
    k, Fs = 3.0, 1.2
    N = 4096
    b = FourierBasis.create(1, N)
    a = np.array([[0.0], [X * np.cos(0.3)], [X * np.sin(0.3)]])
    gf = jenkins_forces(b, a, np.array([k]), np.array([Fs]))
    X1, F1 = to_complex(a)[1, 0], to_complex(gf.F)[1, 0]
    w_harmonic = np.pi * np.imag(F1 * np.conj(X1))
    # full time history of the force (the march itself) for the loop area
    b_full = FourierBasis.create(60, N)
    a_full = np.zeros((121, 1))
    a_full[:3] = a
    f = b_full.E @ jenkins_forces(b_full, a_full, np.array([k]), np.array([Fs])).F
    x = b.E @ a
    area = -0.5 * np.sum((f[:, 0] + np.roll(f[:, 0], -1)) * (np.roll(x[:, 0], -1) - x[:, 0]))
    closed = 4 * Fs * (X - Fs / k)
    assert w_harmonic == pytest.approx(closed, rel=2e-3)
    assert abs(area) == pytest.approx(closed, rel=5e-3)


def test_regularised_coulomb_tends_to_four_over_pi():
    X, Om, Fs = 1.0, 2.0, 0.5
    b = FourierBasis.create(1, 4096)
    gf = tanh_friction_forces(b, np.array([[0.0], [X], [0.0]]), Om, np.array([Fs]),
                              np.array([1e-4 * Om * X]))
    nu = _first_harmonic_df(gf, X)
    assert abs(nu.real) < 1e-9
    assert nu.imag == pytest.approx(4 * Fs / (np.pi * X), rel=1e-3)


def finite_difference_jacobian(p: HarmonicProblem, X: np.ndarray, om: float, h: float = 1e-7
                               ) -> tuple[np.ndarray, np.ndarray]:
    """Central differences of the residual in the coefficients X and the frequency om."""
    Jfd = np.empty((p.size, p.size))
    for j in range(p.size):
        e = np.zeros(p.size)
        e[j] = h
        Jfd[:, j] = (p.evaluate(X + e, om)[0] - p.evaluate(X - e, om)[0]) / (2 * h)
    dfd = (p.evaluate(X, om + h)[0] - p.evaluate(X, om - h)[0]) / (2 * h)
    return Jfd, dfd


def _system_all_elements():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(3, 3))
    M = np.eye(3) + 0.1 * A @ A.T
    K = np.array([[2.0, -1, 0], [-1, 2, -1], [0, -1, 2]])
    s = hbm.System(M, K, C=0.01 * K, D=0.02 * K, force=[1.0, 0.2j, 0.0])
    s.add(hbm.CubicSpring(0.8, dof=0))
    s.add(hbm.CubicSpring(-0.1, dof=2, dof2=1))
    s.add(hbm.CoulombFriction(0.1, dof=1, velocity_scale=0.05))
    s.add(hbm.Jenkins(1.5, 0.2, dof=2, dof2=0))
    return s


def test_analytic_jacobian_matches_finite_differences():
    s = _system_all_elements()
    p = HarmonicProblem(s, 3, 128)
    rng = np.random.default_rng(7)
    X = 0.5 * rng.normal(size=p.size)
    om = 1.3
    R, J, dRdw = p.evaluate(X, om)
    Jfd, dfd = finite_difference_jacobian(p, X, om)
    # The Jenkins march is piecewise linear in X: finite differences agree except where
    # a stick/slip switch moves by a sample, which the random point avoids at this size.
    assert np.allclose(J, Jfd, atol=1e-5 * np.abs(J).max())
    assert np.allclose(dRdw, dfd, atol=1e-5 * np.abs(dRdw).max())


def test_frequency_dependent_hysteretic_matrix():
    """D may be a callable evaluated at each harmonic's own frequency |k Omega|."""
    K = np.array([[2.0, -1], [-1, 1.0]])
    M = np.eye(2)
    eta_i = 0.3
    s_call = hbm.System(M, K, D=lambda w: eta_i / w * K, force=[1.0, 0])
    p = HarmonicProblem(s_call, 3)
    om = 0.9
    S = p.linear_matrix(om).reshape(7, 2, 7, 2)
    for k in (1, 2, 3):
        assert np.allclose(S[2 * k - 1, :, 2 * k, :], eta_i / (k * om) * K)
    h = 1e-6
    dS = (p.linear_matrix(om + h) - p.linear_matrix(om - h)) / (2 * h)
    assert np.allclose(p.linear_matrix(om, derivative=True), dS, atol=1e-6)


def test_play_operator_scan_equals_plain_march():
    """The vectorised prefix scan (many elements) and the plain march (few) agree exactly,
    including which sample's bound each slider last sat on."""
    from sbcore.hbm.aft import _play_scan, _play_sequential

    rng = np.random.default_rng(11)
    b = FourierBasis.create(5, 128)
    a = rng.normal(size=(11, 6))
    a[:, 0] *= 0.01  # one element that sticks throughout
    x = b.E @ a
    Xs = np.array([0.3, 0.05, 1.0, 0.2, 0.5, 0.1])
    z1, i1 = _play_scan(x, a[0], Xs)
    z2, i2 = _play_sequential(x, a[0], Xs)
    assert np.allclose(z1, z2, rtol=0, atol=1e-14)
    assert np.array_equal(i1, i2)
