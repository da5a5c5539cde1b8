"""Exact dry friction by event-driven shooting (sbcore.hbm.shooting), against independent
methods: exact-Coulomb time integration (converging onto it), finite differences of its
map, the decay of perturbations, a densely sampled orbit, and the harmonic balance."""

from __future__ import annotations

import sys
from dataclasses import replace

import numpy as np
import pytest

from sbcore import hbm
from sbcore.hbm import shooting
from sbcore.hbm.timeint import periodic_steady_state, stuck_linear_response

from .systems import nlvib_beam


def _sdof() -> hbm.System:
    return hbm.System([[1.0]], [[1.0]], C=[[0.1]], force=[0.1]).add(hbm.CoulombFriction(0.03, dof=0))


def _beam(fex: float) -> tuple[hbm.System, int]:
    s, _, _, tip = nlvib_beam(fex)
    exact = hbm.System(s.M, s.K, C=s.C, force=s.force,
                       elements=[replace(s.elements[0], velocity_scale=None)])
    return exact, tip


@pytest.mark.parametrize("omega", [0.5, 1.3])
def test_time_integration_converges_onto_the_shooting_orbit(omega):
    """Newmark with exact stick/slip has an O(dt) event error: refining 512 -> 4096 steps per
    period brings it onto the shooting orbit (no discretisation of its own)."""
    s = _sdof()
    sol = hbm.solve(s, omega, harmonics=5)
    assert sol.converged
    errs = []
    for steps in (512, 4096):
        ref = periodic_steady_state(s, omega, steps=steps, rtol_steady=1e-10, harmonics=5)
        assert ref.settled
        errs.append(abs(sol.harmonic(1)[0] - ref.harmonic(1)[0]) / abs(sol.harmonic(1)[0]))
    assert errs[1] < errs[0] / 10
    assert errs[1] < 1e-4


def test_beam_stick_slip_matches_fine_time_integration():
    """NLvib's beam at 0.2 N near its peak (stick and slip every half period): the tip
    fundamental within 0.02 % of exact-Coulomb time integration at 2048 steps per period."""
    s, tip = _beam(0.2)
    cm = shooting.contact_model(s)
    orbit = shooting.solve_orbit(cm, 196.0)
    assert orbit.converged
    assert {p.mode for p in orbit.phases} == {0, 1}  # it sticks and slips
    Q = shooting.orbit_harmonics(cm, orbit, 3)
    ref = periodic_steady_state(s, 196.0, steps=2048, harmonics=3, rtol_steady=1e-9,
                                initial=stuck_linear_response(s, 196.0), max_periods=6000)
    assert ref.settled
    a, b = abs(Q[1, tip] - 1j * Q[2, tip]), abs(ref.harmonic(1)[tip])
    assert a == pytest.approx(b, rel=2e-4)


def test_map_jacobian_equals_finite_differences():
    s, _ = _beam(0.2)
    cm = shooting.contact_model(s)
    for omega in (300.0, 196.0):  # section in a slip phase and in a stick phase
        orbit = shooting.solve_orbit(cm, omega)
        mode, sign, t0, xi0 = orbit.section
        hm = cm.map(omega)
        _, J, _, _, _ = hm.run(mode, sign, t0, xi0)
        w = shooting._state_weights(cm, omega, mode)
        Jfd = np.empty_like(J)
        for i in range(len(xi0)):
            h = 1e-6 * np.linalg.norm(xi0 * w) / w[i]
            e = np.zeros(len(xi0))
            e[i] = h
            Jfd[:, i] = (hm.run(mode, sign, t0, xi0 + e, jacobian=False)[0]
                         - hm.run(mode, sign, t0, xi0 - e, jacobian=False)[0]) / (2 * h)
        D = np.diag(w)
        A, B = D @ J @ np.linalg.inv(D), D @ Jfd @ np.linalg.inv(D)
        assert np.linalg.norm(A - B) < 1e-6 * np.linalg.norm(B)


def test_spectral_radius_is_the_decay_of_perturbations():
    """The stability measure (spectral radius of the half-period map's Jacobian) against the
    decay rate of a perturbation marched by the nonlinear map itself."""
    s, _ = _beam(0.2)
    cm = shooting.contact_model(s)
    orbit = shooting.solve_orbit(cm, 196.0)
    mode, sign, t0, xi0 = orbit.section
    hm = cm.map(196.0)
    w = shooting._state_weights(cm, 196.0, mode)
    rng = np.random.default_rng(1)
    d = rng.standard_normal(len(xi0)) / w
    d *= 1e-4 * np.linalg.norm(xi0 * w) / np.linalg.norm(d * w)
    x = xi0 + d
    norms = []
    for _ in range(60):
        xe, _, _, m, sg = hm.run(mode, sign, t0, x, jacobian=False)
        assert m == mode and sg == -sign
        x = -xe
        norms.append(np.linalg.norm((x - xi0) * w))
    rate = (norms[-1] / norms[-21]) ** (1 / 20)
    assert rate == pytest.approx(orbit.spectral_radius, rel=0.02)
    assert orbit.stable


def test_closed_form_harmonics_equal_the_sampled_orbit():
    s, tip = _beam(0.2)
    cm = shooting.contact_model(s)
    orbit = shooting.solve_orbit(cm, 210.0)
    Q = shooting.orbit_harmonics(cm, orbit, 9)
    N = 4096
    T = 2 * np.pi / orbit.omega
    ts = orbit.phases[0].t0 + T * np.arange(N) / N
    q = np.empty((N, s.n))
    for j, t in enumerate(ts):
        mode, _, xi = shooting.state_at(cm, orbit, t)
        q[j] = xi[: s.n] if mode == 1 else cm.to_slip[: s.n] @ xi
    X = np.fft.rfft(q, axis=0) * 2 / N * np.exp(-1j * np.arange(N // 2 + 1) * orbit.omega * ts[0])[:, None]
    for k in (1, 3, 5, 9):
        assert np.allclose(Q[2 * k - 1] - 1j * Q[2 * k], X[k], atol=1e-5 * np.abs(X[1]).max())
    assert np.abs(Q[3:5]).max() == 0.0  # even harmonics of an odd orbit


def test_continuation_by_shooting_agrees_with_the_converged_harmonic_balance():
    """The default method (shooting) against the harmonic balance at 255 contact harmonics
    (0.16 % of the response range from time integration), on the 0.2 N beam's peak."""
    s, tip = _beam(0.2)
    b = hbm.continuation(s, 215.0, 180.0, harmonics=7, stability=False)
    assert b.converged.all()
    w = b.omega[np.argmax(b.amplitude(tip))]
    hb = hbm.solve(s, w, harmonics=7, contact_harmonics=255)
    assert hb.converged
    assert b.amplitude(tip).max() == pytest.approx(hb.amplitude(tip), rel=2e-3)


def test_auto_method_chooses_and_falls_back(monkeypatch):
    s, tip = _beam(1.0)
    cont = sys.modules["sbcore.hbm.continuation"]

    def failing(*args, **kwargs):
        yield from list(shooting.iter_shooting_continuation(*args, **kwargs))[:3]
        raise RuntimeError("no orbit")

    monkeypatch.setattr(cont, "iter_shooting_continuation", failing)
    b = hbm.continuation(s, 140.0, 130.0, harmonics=3, stability=False)
    assert b.converged.all()
    assert b.omega[-1] == pytest.approx(130.0)
    assert np.all(np.diff(b.omega[:3]) < 0)
    with pytest.raises(RuntimeError):
        hbm.continuation(s, 140.0, 120.0, harmonics=3, stability=False, method="shooting")
    with pytest.raises(ValueError, match="method"):
        hbm.continuation(s, 140.0, 120.0, harmonics=3, method="exact")
    with pytest.raises(ValueError, match="method"):
        hbm.solve(s, 130.0, harmonics=3, method="exact")


def test_applicable_only_to_one_exact_contact_in_a_linear_structure():
    s, _ = _beam(0.2)
    assert shooting.applicable(s)
    two = hbm.System(s.M, s.K, C=s.C, force=s.force, elements=list(s.elements))
    two.add(hbm.CubicSpring(1e9, dof=2))
    assert not shooting.applicable(two)
    with pytest.raises(ValueError, match="method='shooting'"):
        hbm.solve(two, 196.0, harmonics=3, method="shooting")
    tanh = hbm.System(s.M, s.K, C=s.C, force=s.force,
                      elements=[replace(s.elements[0], velocity_scale=1e-6)])
    assert not shooting.applicable(tanh)
    hyst = hbm.System(s.M, s.K, C=s.C, D=0.01 * s.K, force=s.force, elements=list(s.elements))
    assert not shooting.applicable(hyst)
    free = hbm.System(s.M, np.zeros_like(s.K), C=s.C, force=s.force, elements=list(s.elements))
    assert not shooting.applicable(free)  # no static equilibrium under the friction force


def test_relative_contact_with_gains_and_phased_load_matches_time_integration():
    """A contact between two DOFs with unequal gains (x = q1 - 0.7 q2), a load with two
    phases, non-proportional damping: every DOF's fundamental within 1e-5 of exact-Coulomb
    time integration (4096 steps), and the upward sweep converged and stable."""
    M = np.diag([1.0, 0.5, 0.8])
    K = np.array([[3.0, -1, 0], [-1, 2, -1], [0, -1, 1.5]])
    s = hbm.System(M, K, C=0.04 * K + 0.03 * M, force=[0.2, 0, 0.1j])
    s.add(hbm.CoulombFriction(0.05, dof=1, dof2=2, gains=(1.0, 0.7)))
    assert shooting.applicable(s)
    orbit = shooting.solve_orbit(shooting.contact_model(s), 1.2)
    assert {p.mode for p in orbit.phases} == {0, 1}  # it sticks and slips
    sol = hbm.solve(s, 1.2, harmonics=3)
    ref = periodic_steady_state(s, 1.2, steps=4096, harmonics=3, rtol_steady=1e-10,
                                initial=stuck_linear_response(s, 1.2))
    assert ref.settled
    err = np.abs(sol.harmonic(1) - ref.harmonic(1)).max() / np.abs(ref.harmonic(1)).max()
    assert err < 1e-5
    b = hbm.continuation(s, 0.5, 2.5, harmonics=3)
    assert b.converged.all() and b.stable.all()
    assert b.omega[0] == 0.5 and b.omega[-1] == pytest.approx(2.5)


def test_curve_resolves_the_sharp_1N_resonance_between_its_points():
    """The continuation's points, linearly interpolated, against orbits solved on a 0.25
    rad/s grid across the sharp 1.0 N resonance and its foot: within 1 % of the response
    range (a step control on the curve's turn alone left 4.7 % at the foot, 126 rad/s)."""
    s, tip = _beam(1.0)
    b = hbm.continuation(s, 370.0, 110.0, harmonics=7, stability=False)  # NLvib's sweep
    assert b.converged.all()
    cm = shooting.contact_model(s)
    grid = np.arange(130.0, 116.0, -0.25)
    ref, orbit = [], None
    for w in grid:
        orbit = shooting.solve_orbit(cm, w, orbit)
        assert orbit.converged
        Q = shooting.orbit_harmonics(cm, orbit, 1)
        ref.append(abs(Q[1, tip] - 1j * Q[2, tip]))
    ref = np.array(ref)
    order = np.argsort(b.omega)
    curve = np.interp(grid, b.omega[order], b.amplitude(tip)[order])
    assert np.max(np.abs(curve - ref)) < 0.01 * (ref.max() - ref.min())
