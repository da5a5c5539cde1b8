"""NLvib's two published examples rebuilt in sbcore: reference systems for tests and benchmarks.

* :func:`nlvib_two_dof_cubic` -- example 02, a two-DOF chain with cubic springs (H = 7,
  Omega 0.8 -> 1.4 rad/s);
* :func:`nlvib_beam` -- example 08, a clamped-free steel beam (8 Hermite elements) with a dry
  friction contact to ground at node 4 and a tip force.

See ``/work/shared/peers/nlvib/README.md`` for the originals.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sla

from ..fe import beam_mass, beam_stiffness
from .system import CoulombFriction, CubicSpring, System

__all__ = ["chain_matrices", "nlvib_two_dof_cubic", "NLvibBeam", "nlvib_beam"]


def chain_matrices(masses, dampers, springs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, C, K) of NLvib's ChainOfOscillators: masses [kg], dampers [N s/m] and springs [N/m]
    from ground to ground (``len(masses) + 1`` dampers and springs; 0 = no connection)."""
    k, d = np.asarray(springs, float), np.asarray(dampers, float)
    K = np.diag(k[:-1] + k[1:]) - np.diag(k[1:-1], -1) - np.diag(k[1:-1], 1)
    C = np.diag(d[:-1] + d[1:]) - np.diag(d[1:-1], -1) - np.diag(d[1:-1], 1)
    return np.diag(np.asarray(masses, float)), C, K


def nlvib_two_dof_cubic() -> System:
    """NLvib example 02_twoDOFoscillator_cubicSpring: M = diag(1, 0.05), springs and dampers
    ground-1-2, cubic springs k3 = 1 to ground and 0.0042 between the masses, F = 0.11 N on
    DOF 0."""
    M, C, K = chain_matrices([1.0, 0.05], [0.002, 0.013, 0.0], [1.0, 0.0453, 0.0])
    s = System(M, K, C=C, force=[0.11, 0.0])
    s.add(CubicSpring(1.0, dof=0))
    s.add(CubicSpring(0.0042, dof=0, dof2=1))
    return s


@dataclass(frozen=True)
class NLvibBeam:
    """NLvib example 08 with the exact friction law (see :func:`nlvib_beam`).

    Attributes
    ----------
    system : System
        The beam with the default (exact) ``CoulombFriction(1.5, dof=contact)``.
    tip, contact : int
        DOF indices of the tip displacement and of the contact.
    omega_start, omega_end : float
        NLvib's sweep: 1.5 x the first stuck natural frequency -> 0.9 x the first free one
        [rad/s].
    free_eps : float
        NLvib's own regularisation scale eps = om_free_1 |q_free(omega_start)| at the
        contact [m/s].
    """

    system: System
    tip: int
    contact: int
    omega_start: float
    omega_end: float
    free_eps: float

    def tanh(self, velocity_scale: float) -> System:
        """The same beam with NLvib's regularised law ``tanh(v / velocity_scale)``."""
        s = self.system
        e = replace(s.elements[0], velocity_scale=float(velocity_scale))
        return System(s.M, s.K, C=s.C, force=s.force, elements=[e])


def nlvib_beam(tip_force: float) -> NLvibBeam:
    """NLvib example 08_beam_tanhDryFriction: clamped-free steel beam (2 m x 0.1 m x 0.3 m,
    E = 185 GPa, rho = 7830 kg/m^3, 8 Hermite elements), friction 1.5 N to ground at node 4,
    tip force ``tip_force`` [N], stiffness-proportional damping of 1 % at the first stuck
    mode."""
    length, height, thickness, E, rho, nodes = 2.0, 0.1, 0.3, 185e9, 7830.0, 9
    EI, rhoA, le = E * thickness * height**3 / 12, rho * thickness * height, length / (nodes - 1)
    N = 2 * nodes
    K, M = np.zeros((N, N)), np.zeros((N, N))
    for e in range(nodes - 1):
        i = slice(2 * e, 2 * e + 4)
        K[i, i] += EI * beam_stiffness(le)
        M[i, i] += rhoA * beam_mass(le)
    K, M = K[2:, 2:], M[2:, 2:]  # clamped at node 1
    n = N - 2
    contact, tip = 2 * (4 - 1) - 2, n - 2
    om_free = np.sqrt(sla.eigh(K, M, eigvals_only=True))
    keep = [i for i in range(n) if i != contact]
    om_fixed = np.sqrt(sla.eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True))
    F = np.zeros(n)
    F[tip] = tip_force
    s = System(M, K, C=2e-2 / om_fixed[0] * K, force=F)
    w0, w1 = 1.5 * om_fixed[0], 0.9 * om_free[0]
    eps = float(om_free[0] * abs(s.linear_response(w0)[contact]))
    s.add(CoulombFriction(1.5, dof=contact))
    return NLvibBeam(s, tip, contact, float(w0), float(w1), eps)
