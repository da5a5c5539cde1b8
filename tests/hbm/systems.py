"""Reference systems shared by the harmonic-balance tests (NLvib examples and oscillators)."""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from sbcore import hbm
from sbcore.fe import beam_mass, beam_stiffness


def duffing(m=1.0, c=0.02, k=1.0, k3=1.0, F=0.1) -> hbm.System:
    """Single-DOF Duffing oscillator m x'' + c x' + k x + k3 x^3 = F cos(Omega t)."""
    s = hbm.System([[m]], [[k]], C=[[c]], force=[F])
    return s.add(hbm.CubicSpring(k3, dof=0))


def duffing_closed_form_omega(A, m=1.0, c=0.02, k=1.0, k3=1.0, F=0.1):
    """Single-term HB: both frequencies (lower, upper) with response amplitude A (NaN if none).

    ((k + 3/4 k3 A^2 - m W^2)^2 + (c W)^2) A^2 = F^2, a quadratic in W^2.
    """
    A = np.asarray(A, float)
    kap = k + 0.75 * k3 * A**2
    a, b, cc = m * m, c * c - 2 * m * kap, kap**2 - (F / A) ** 2
    disc = b * b - 4 * a * cc
    with np.errstate(invalid="ignore"):
        w2 = np.stack([(-b - np.sqrt(disc)) / (2 * a), (-b + np.sqrt(disc)) / (2 * a)])
        return np.sqrt(np.where(w2 > 0, w2, np.nan))


def chain(mi, di, ki):
    """NLvib ChainOfOscillators: masses, dampers and springs from ground to ground."""
    ki, di = np.asarray(ki, float), np.asarray(di, float)
    K = np.diag(ki[:-1] + ki[1:]) - np.diag(ki[1:-1], -1) - np.diag(ki[1:-1], 1)
    C = np.diag(di[:-1] + di[1:]) - np.diag(di[1:-1], -1) - np.diag(di[1:-1], 1)
    return np.diag(np.asarray(mi, float)), C, K


def nlvib_two_dof_cubic() -> hbm.System:
    """NLvib example 02_twoDOFoscillator_cubicSpring (H = 7, Omega 0.8 -> 1.4)."""
    M, C, K = chain([1.0, 0.05], [0.002, 0.013, 0.0], [1.0, 0.0453, 0.0])
    s = hbm.System(M, K, C=C, force=[0.11, 0.0])
    s.add(hbm.CubicSpring(1.0, dof=0))
    s.add(hbm.CubicSpring(0.0042, dof=0, dof2=1))
    return s


def nlvib_beam(fex: float):
    """NLvib example 08_beam_tanhDryFriction: clamped-free steel beam, 8 Hermite elements,
    tanh-regularised Coulomb contact (mu N = 1.5 N) to ground at node 4, tip force ``fex``.

    Returns (system, omega_start, omega_end, tip_dof), with NLvib's choices: stiffness-
    proportional damping of 1 % at the first stuck mode, regularisation
    eps = om_free_1 |q_free(omega_start)| at the contact, sweep 1.5 om_fixed_1 -> 0.9 om_free_1.
    """
    length, height, thickness, E, rho, nodes = 2.0, 0.1, 0.3, 185e9, 7830.0, 9
    EI, rhoA, le = E * thickness * height**3 / 12, rho * thickness * height, length / (nodes - 1)
    N = 2 * nodes
    K, M = np.zeros((N, N)), np.zeros((N, N))
    for e in range(nodes - 1):
        i = slice(2 * e, 2 * e + 4)
        K[i, i] += EI * beam_stiffness(le)
        M[i, i] += rhoA * beam_mass(le)
    K, M = K[2:, 2:], M[2:, 2:]
    n = N - 2
    contact, tip = 2 * (4 - 1) - 2, n - 2
    om_free = np.sqrt(sla.eigh(K, M, eigvals_only=True))
    keep = [i for i in range(n) if i != contact]
    om_fixed = np.sqrt(sla.eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True))
    F = np.zeros(n)
    F[tip] = fex
    s = hbm.System(M, K, C=2e-2 / om_fixed[0] * K, force=F)
    w0, w1 = 1.5 * om_fixed[0], 0.9 * om_free[0]
    eps = om_free[0] * abs(s.linear_response(w0)[contact])
    s.add(hbm.CoulombFriction(1.5, dof=contact, velocity_scale=eps))
    return s, w0, w1, tip
