"""Newmark time integration to the periodic steady state (sbcore.hbm.timeint): against closed
forms, against the harmonic balance, energy balance and step convergence."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore import hbm
from sbcore.hbm.timeint import (
    equivalent_viscous_system,
    periodic_steady_state,
    stuck_linear_response,
)

from .systems import duffing


def two_dof(D: bool = True) -> hbm.System:
    M = np.diag([1.0, 0.5])
    K = np.array([[3.0, -1.0], [-1.0, 1.0]])
    C = 0.01 * np.eye(2)
    return hbm.System(M, K, C=C, D=0.03 * K if D else None, force=[1.0, 0.3j])


def rel(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b)))


@pytest.mark.parametrize("w", [0.5, 1.0, 1.9])
def test_linear_mdof_with_hysteretic_damping_matches_closed_form(w):
    """The fundamental of M q'' + C q' + (K + i D) q = Re(F e^{iwt}); D as D/w viscous is
    exact for the fundamental of a linear system."""
    s = two_dof()
    r = periodic_steady_state(s, w, steps=512, rtol_steady=1e-9)
    assert r.settled
    exact = s.linear_response(w)  # uses D itself
    assert rel(r.harmonic(1), exact) < 1e-3
    assert np.max(np.abs(r.harmonic(3))) < 1e-6 * np.max(np.abs(exact))  # linear: no harmonics
    # without the equivalent damping the answer is clearly different
    undamped = hbm.System(s.M, s.K, C=s.C, force=s.force)
    assert rel(undamped.linear_response(w), exact) > 1e-2


def test_step_convergence_rate_two_for_linear_system():
    s = hbm.System([[1.0]], [[1.0]], C=[[0.1]], force=[0.1])
    w = 0.9
    exact = s.linear_response(w)[0]
    errs = []
    for N in (32, 64, 128):
        r = periodic_steady_state(s, w, steps=N, rtol_steady=1e-11)
        assert r.settled
        errs.append(abs(r.harmonic(1)[0] - exact) / abs(exact))
    order = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(order - 2.0) < 0.05), order


def jenkins_sdof() -> hbm.System:
    s = hbm.System([[1.0]], [[1.0]], C=[[0.02]], force=[0.05])
    return s.add(hbm.Jenkins(0.5, 0.05, dof=0))


@pytest.mark.parametrize("w", [1.05, 1.15, 1.3])
def test_jenkins_oscillator_matches_harmonic_balance(w):
    s = jenkins_sdof()
    sol = hbm.solve(s, w, harmonics=7, samples=2048)
    assert sol.converged
    assert sol.amplitude(0) > 0.11  # slipping: X_s = 0.1
    r = periodic_steady_state(s, w, steps=512, harmonics=7, initial=stuck_linear_response(s, w))
    assert r.settled and r.unresolved_steps == 0
    assert r.factorisations <= 4  # stick, slip up, slip down (+ the start): cached
    assert abs(r.harmonic(1)[0] - sol.harmonic(1)[0]) < 5e-3 * abs(sol.harmonic(1)[0])
    assert abs(r.harmonic(3)[0] - sol.harmonic(3)[0]) < 5e-2 * abs(sol.harmonic(3)[0])


def test_stuck_jenkins_is_the_linear_stuck_system():
    s = hbm.System([[1.0]], [[1.0]], C=[[0.05]], force=[1e-3])
    s.add(hbm.Jenkins(0.5, 1.0, dof=0))  # slips at x = 2, far beyond the response
    r = periodic_steady_state(s, 1.1, steps=256)
    exact = stuck_linear_response(s, 1.1)
    assert abs(r.harmonic(1)[0] - exact[0]) < 1e-3 * abs(exact[0])
    free = s.linear_response(1.1)[0]  # the spring path left out: clearly different
    assert abs(free - exact[0]) > 0.1 * abs(exact[0])


@pytest.mark.parametrize("w, branch", [(0.8, None), (1.6, "upper"), (1.6, "lower")])
def test_duffing_matches_harmonic_balance(w, branch):
    s = duffing()
    if branch is None:
        sol = hbm.solve(s, w, harmonics=7)
    else:
        b = hbm.continuation(s, 0.5, 2.5, harmonics=7, stability=False)
        tp = sorted(b.turning_points())
        part = np.arange(0, tp[0]) if branch == "upper" else np.arange(tp[1], len(b))
        j = part[np.argmin(np.abs(b.omega[part] - w))]
        sol = hbm.solve(s, w, harmonics=7, initial=b.coefficients[j])
    assert sol.converged
    r = periodic_steady_state(s, w, steps=256, harmonics=7, initial=sol.coefficients,
                              rtol_steady=1e-6)
    assert r.settled
    assert abs(r.harmonic(1)[0] - sol.harmonic(1)[0]) < 5e-3 * abs(sol.harmonic(1)[0])


def test_energy_per_cycle_equals_viscous_plus_hysteresis_loop_area():
    s = jenkins_sdof()
    w = 1.05
    r = periodic_steady_state(s, w, steps=1024, initial=stuck_linear_response(s, w),
                              rtol_steady=1e-10, history=True)
    assert r.settled
    h = r.history
    dq = np.diff(h.q[:, 0])

    def trap(y):
        return float(np.sum(0.5 * (y[1:] + y[:-1]) * dq))

    w_in = trap(h.load[:, 0])
    w_visc = trap(0.02 * h.v[:, 0])
    loop = trap(h.jenkins_force[:, 0])  # x = q here
    assert loop > 0.1 * w_in
    # the trapezoidal rule telescopes kinetic and elastic energy exactly over a closed cycle
    assert w_in == pytest.approx(w_visc + loop, rel=1e-6)
    # Masing/Jenkins loop: 4 F_s (X - X_s), X = half the peak-to-peak displacement
    X = 0.5 * (h.q[:, 0].max() - h.q[:, 0].min())
    assert loop == pytest.approx(4 * 0.05 * (X - 0.05 / 0.5), rel=2e-3)


def test_regularised_coulomb_matches_harmonic_balance():
    s = hbm.System([[1.0]], [[1.0]], C=[[0.01]], force=[0.1])
    s.add(hbm.CoulombFriction(0.02, dof=0, velocity_scale=0.02))
    w = 0.95
    sol = hbm.solve(s, w, harmonics=9, samples=512)
    assert sol.converged
    r = periodic_steady_state(s, w, steps=256, harmonics=7, initial=sol.coefficients,
                              rtol_steady=1e-6)
    assert r.settled
    assert abs(r.harmonic(1)[0] - sol.harmonic(1)[0]) < 5e-3 * abs(sol.harmonic(1)[0])


def test_equivalent_viscous_system_and_argument_checks():
    s = two_dof()
    e = equivalent_viscous_system(s, 2.0)
    assert e.D is None and np.allclose(e.C, s.C + s.D / 2.0)
    assert equivalent_viscous_system(two_dof(D=False), 2.0) is not None
    with pytest.raises(ValueError):
        periodic_steady_state(s, -1.0)
    with pytest.raises(ValueError):
        periodic_steady_state(s, 1.0, steps=8, harmonics=5)
