"""Reference systems shared by the harmonic-balance tests (NLvib examples and oscillators)."""

from __future__ import annotations

import numpy as np

from sbcore import hbm
from sbcore.hbm import examples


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


#: NLvib ChainOfOscillators: masses, dampers and springs from ground to ground -> (M, C, K).
chain = examples.chain_matrices

#: NLvib example 02_twoDOFoscillator_cubicSpring (H = 7, Omega 0.8 -> 1.4).
nlvib_two_dof_cubic = examples.nlvib_two_dof_cubic


def nlvib_beam(fex: float):
    """NLvib example 08_beam_tanhDryFriction (:func:`sbcore.hbm.examples.nlvib_beam`) with
    NLvib's own tanh regularisation eps = om_free_1 |q_free(omega_start)| at the contact.

    Returns (system, omega_start, omega_end, tip_dof): sweep 1.5 om_fixed_1 -> 0.9 om_free_1.
    """
    b = examples.nlvib_beam(fex)
    return b.tanh(b.free_eps), b.omega_start, b.omega_end, b.tip
