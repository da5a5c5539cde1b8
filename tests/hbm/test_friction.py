"""Friction-damped oscillators: Coulomb (regularised) and Jenkins against closed forms and
time integration; energy balance."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore import hbm
from sbcore.hbm.reference import steady_state
from sbcore.hbm.timeint import periodic_steady_state


def coulomb_sdof(vs=None, Fs=0.02, F=0.1, c=0.01):
    s = hbm.System([[1.0]], [[1.0]], C=[[c]], force=[F])
    return s.add(hbm.CoulombFriction(Fs, dof=0, velocity_scale=vs))


@pytest.mark.parametrize("w", [0.6, 0.95, 1.0, 1.05, 1.5])
def test_coulomb_h1_matches_closed_form_describing_function(w):
    """|k - m w^2 + i (c w + 4 F_s / (pi X))| X = F for sign() friction; the tanh
    regularisation at 0.1 % of the velocity amplitude is within 0.5 %."""
    Fs, F, c = 0.02, 0.1, 0.01
    X = 0.5
    for _ in range(200):  # fixed point on the closed form
        X = F / abs(1 - w * w + 1j * (c * w + 4 * Fs / (np.pi * X)))
    sol = hbm.solve(coulomb_sdof(vs=1e-3 * w * X, Fs=Fs, F=F, c=c), w, harmonics=1, samples=4096)
    assert sol.converged
    assert sol.amplitude(0) == pytest.approx(X, rel=5e-3)


def test_regularised_coulomb_against_time_integration():
    s = hbm.regularised_system(coulomb_sdof(), 0.5)  # tanh at 1 % of the free-sliding velocity
    assert s.elements[0].velocity_scale > 0
    b = hbm.continuation(s, 0.5, 1.5, harmonics=15, samples=512, stability=False)
    assert b.converged.all()
    a = b.amplitude(0)
    j_peak = int(np.argmax(a))
    for j in (j_peak, len(b) // 4, 3 * len(b) // 4):
        ref = steady_state(s, b.omega[j], harmonics=7, initial=b.coefficients[j],
                           rtol_steady=1e-6, rtol=1e-8, method="LSODA")
        assert ref.settled
        assert abs(ref.harmonic(1)[0] - b.harmonic(1)[j, 0]) < 2e-3 * abs(ref.harmonic(1)[0])


def test_exact_coulomb_oscillator_against_exact_time_integration():
    """Default (exact) Coulomb friction: HB by the dynamic Lagrangian against Newmark with
    exact stick/slip switching, within 1 % of the response range (H = 15)."""
    s = coulomb_sdof()
    b = hbm.continuation(s, 0.5, 1.5, harmonics=15, stability=False)
    assert b.converged.all()
    a = b.amplitude(0)
    span = a.max() - a.min()
    for j in (int(np.argmax(a)), len(b) // 4, 3 * len(b) // 4):
        ref = periodic_steady_state(s, b.omega[j], steps=1024, harmonics=5, rtol_steady=1e-9,
                                    initial=b.coefficients[j])
        assert ref.settled and ref.unresolved_steps == 0
        assert abs(abs(ref.harmonic(1)[0]) - a[j]) < 1e-2 * span


def test_steady_state_refuses_exact_coulomb():
    with pytest.raises(ValueError, match="velocity_scale"):
        steady_state(coulomb_sdof(), 1.0)


def jenkins_sdof():
    s = hbm.System([[1.0]], [[1.0]], C=[[0.02]], force=[0.05])
    return s.add(hbm.Jenkins(0.5, 0.05, dof=0))


def test_jenkins_oscillator_against_time_integration():
    s = jenkins_sdof()
    b = hbm.continuation(s, 0.6, 1.8, harmonics=7, samples=512, stability=False)
    assert b.converged.all()
    a = b.amplitude(0)
    assert a.max() > 0.2  # slips well beyond X_s = 0.1 at resonance
    for j in (int(np.argmax(a)), len(b) // 5, 4 * len(b) // 5):
        ref = steady_state(s, b.omega[j], harmonics=7, initial=b.coefficients[j],
                           rtol_steady=1e-6, rtol=1e-9)
        assert ref.settled
        assert abs(ref.harmonic(1)[0] - b.harmonic(1)[j, 0]) < 3e-3 * abs(ref.harmonic(1)[0])


def test_energy_balance_of_friction_solution():
    """Work of the excitation per cycle = viscous + friction dissipation (harmonic formulas)."""
    s = jenkins_sdof()
    sol = hbm.solve(s, 1.1, harmonics=9, samples=512)
    assert sol.converged
    Om = 1.1
    X1 = sol.harmonic(1)[0]
    w_in = np.pi * np.imag(np.conj(0.05) * X1) * -1  # pi Im(conj(F) X) with force lead
    w_in = np.pi * np.imag(0.05 * np.conj(X1))
    ks = np.arange(1, 10)
    amps = np.abs(np.array([sol.harmonic(k)[0] for k in ks]))
    w_visc = np.pi * 0.02 * Om * np.sum(ks * amps**2)
    # friction work from the AFT force of the solution
    from sbcore.hbm.aft import FourierBasis, jenkins_forces, to_complex

    b = FourierBasis.create(9, 512)
    f = jenkins_forces(b, sol.coefficients, np.array([0.5]), np.array([0.05])).F
    Fh, Xh = to_complex(f)[1:, 0], to_complex(sol.coefficients)[1:, 0]
    w_fric = np.pi * np.sum(np.imag(Fh * np.conj(Xh)))
    assert w_fric > 0
    assert w_in == pytest.approx(w_visc + w_fric, rel=1e-8)


def test_zero_friction_equals_linear():
    s = hbm.System([[1.0, 0], [0, 2.0]], [[3.0, -1], [-1, 1.0]], C=0.01 * np.eye(2),
                   D=0.02 * np.eye(2), force=[1.0, 0.5j])
    s.add(hbm.Jenkins(1.0, 0.0, dof=0, dof2=1))
    s.add(hbm.CubicSpring(0.0, dof=1))
    for w in (0.3, 0.9, 2.0):
        sol = hbm.solve(s, w, harmonics=3)
        lin = np.linalg.solve(s.dynamic_stiffness(w), s.force)
        assert np.allclose(sol.harmonic(1), lin, rtol=1e-12, atol=1e-14)
