"""The harmonic-balance residual R(Q, Omega) with analytic derivatives.

Unknowns are the real harmonic coefficients ``Q`` of shape (2H+1, n) (ordering of
:mod:`sbcore.hbm.aft`), flattened row-major into a vector of length (2H+1) n.  The residual is

    R = S(Omega) Q + F_nl(Q, Omega) - F_ex,

with the linear dynamic stiffness acting on harmonic k (rows c_k, s_k) as

    [[A_k, B_k], [-B_k, A_k]],  A_k = K - (k Omega)^2 M,  B_k = k Omega C + D(k Omega).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .aft import (
    FourierBasis,
    GroupForces,
    cubic_forces,
    jenkins_forces,
    tanh_friction_forces,
)
from .describing import describing_group_forces
from .system import (
    DEFAULT_FRICTION_REGULARISATION,
    CoulombFriction,
    CubicSpring,
    Jenkins,
    System,
    direction_vector,
)

__all__ = ["HarmonicProblem", "resolve_system"]


def resolve_system(system: System, omega: float) -> System:
    """A copy of ``system`` with every automatic friction regularisation made explicit.

    ``CoulombFriction(velocity_scale=None)`` gets ``DEFAULT_FRICTION_REGULARISATION`` times the
    relative velocity amplitude omega |w @ q_lin| of the linear system (all friction free) at
    ``omega`` [rad/s].  Systems without automatic elements are returned unchanged.
    """
    if not any(isinstance(e, CoulombFriction) and e.velocity_scale is None for e in system.elements):
        return system
    q = system.linear_response(omega)
    new = []
    for e in system.elements:
        if isinstance(e, CoulombFriction) and e.velocity_scale is None:
            v = abs(omega * (direction_vector(e, system.n) @ q))
            v = v if v > 0 else 1.0
            e = replace(e, velocity_scale=DEFAULT_FRICTION_REGULARISATION * v)
        new.append(e)
    return System(system.M, system.K, system.C, system.D, system.force, new)


@dataclass(frozen=True)
class _Group:
    kind: str
    W: np.ndarray  # (m, n)
    p1: np.ndarray  # (m,) first parameter
    p2: np.ndarray  # (m,) second parameter (or zeros)


def _groups(system: System) -> tuple[_Group, ...]:
    n = system.n
    out = []
    for kind, cls in (("cubic", CubicSpring), ("friction", CoulombFriction), ("jenkins", Jenkins)):
        els = [e for e in system.elements if isinstance(e, cls)]
        if not els:
            continue
        W = np.array([direction_vector(e, n) for e in els])
        if kind == "cubic":
            p1, p2 = np.array([e.k3 for e in els]), np.zeros(len(els))
        elif kind == "friction":
            if any(e.velocity_scale is None for e in els):
                raise ValueError("resolve_system() must set the friction velocity scale first")
            p1 = np.array([e.slip_force for e in els])
            p2 = np.array([e.velocity_scale for e in els])
        else:
            p1 = np.array([e.stiffness for e in els])
            p2 = np.array([e.slip_force for e in els])
        out.append(_Group(kind, W, p1, p2))
    return tuple(out)


class HarmonicProblem:
    """Residual, Jacobian and frequency derivative of the HB equations of one system.

    Parameters
    ----------
    system : System
        Must have explicit friction regularisation (see :func:`resolve_system`).
    harmonics : int
        Number of harmonics H (>= 1).
    samples : int or None
        Time samples per period of the AFT; default :func:`sbcore.hbm.aft.default_time_samples`.
        Unused by the closed-form describing functions.
    exact_describing_function : bool
        With ``harmonics=1`` (the default ``True``) evaluate every element from its closed-form
        describing function (:mod:`sbcore.hbm.describing`): the exact single-harmonic
        Galerkin forces and Jacobian, without AFT sampling error and much faster.  ``False``
        keeps the AFT at H = 1 too.  Ignored for H > 1 (always AFT).

    Attributes
    ----------
    closed_form : bool
        True when the closed-form describing functions are in use.
    """

    def __init__(self, system: System, harmonics: int, samples: int | None = None, *,
                 exact_describing_function: bool = True) -> None:
        self.system = system
        self.basis = FourierBasis.create(harmonics, samples)
        self.H = self.basis.harmonics
        self.closed_form = bool(exact_describing_function) and self.H == 1
        self.n = system.n
        self.nc = 2 * self.H + 1
        self.size = self.nc * self.n
        self.groups = _groups(system)
        fex = np.zeros((self.nc, self.n))
        fex[1] = system.force.real
        fex[2] = -system.force.imag
        self.fex = fex.reshape(-1)
        self._lin_cache: tuple[float, np.ndarray, np.ndarray] | None = None

    # -- linear part -------------------------------------------------------------------
    def _D(self, w: float) -> np.ndarray:
        return self.system.hysteretic(w)

    def _dD(self, w: float) -> np.ndarray:
        s = self.system
        if not callable(s.D):
            return np.zeros((self.n, self.n))
        h = 1e-6 * max(abs(w), 1e-3)
        return (np.asarray(s.D(w + h)) - np.asarray(s.D(max(w - h, 0.0)))) / (w + h - max(w - h, 0.0))

    def linear_matrix(self, omega: float, derivative: bool = False) -> np.ndarray:
        """S(Omega) (or dS/dOmega with ``derivative=True``), shape (size, size)."""
        s, n, H = self.system, self.n, self.H
        S = np.zeros((self.nc, n, self.nc, n))
        if not derivative:
            S[0, :, 0, :] = s.K
        for k in range(1, H + 1):
            w = k * omega
            if derivative:
                A = -2.0 * k * k * omega * s.M
                B = k * s.C + k * self._dD(abs(w)) * np.sign(w)
            else:
                A = s.K - w * w * s.M
                B = w * s.C + np.sign(w) * self._D(abs(w))
            c, si = 2 * k - 1, 2 * k
            S[c, :, c, :] = A
            S[si, :, si, :] = A
            S[c, :, si, :] = B
            S[si, :, c, :] = -B
        return S.reshape(self.size, self.size)

    # -- nonlinear part ----------------------------------------------------------------
    def group_forces(self, Q: np.ndarray, omega: float) -> list[tuple[_Group, GroupForces]]:
        """Evaluate every element group at coefficients ``Q`` (nc, n)."""
        out = []
        for g in self.groups:
            a = Q @ g.W.T
            if self.closed_form:
                gf = describing_group_forces(g.kind, a, omega, g.p1, g.p2)
            elif g.kind == "cubic":
                gf = cubic_forces(self.basis, a, g.p1)
            elif g.kind == "friction":
                gf = tanh_friction_forces(self.basis, a, omega, g.p1, g.p2)
            else:
                gf = jenkins_forces(self.basis, a, g.p1, g.p2)
            out.append((g, gf))
        return out

    def _scatter(self, W: np.ndarray, d: np.ndarray) -> np.ndarray:
        # J[j, i, l, p] = sum_e d[e, j, l] W[e, i] W[e, p], as one small matrix product
        m, n, nc = W.shape[0], self.n, self.nc
        WW = (W[:, :, None] * W[:, None, :]).reshape(m, n * n)
        J = (d.reshape(m, nc * nc).T @ WW).reshape(nc, nc, n, n).transpose(0, 2, 1, 3)
        return J.reshape(self.size, self.size)

    def nonlinear(self, X: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """F_nl (size,), dF_nl/dX (size, size) and dF_nl/dOmega (size,)."""
        Q = X.reshape(self.nc, self.n)
        F = np.zeros((self.nc, self.n))
        J = np.zeros((self.size, self.size))
        dW = np.zeros((self.nc, self.n))
        for g, gf in self.group_forces(Q, omega):
            F += gf.F @ g.W
            J += self._scatter(g.W, gf.dF_da)
            if gf.dF_dOmega is not None:
                dW += gf.dF_dOmega @ g.W
        return F.reshape(-1), J, dW.reshape(-1)

    def velocity_jacobian(self, X: np.ndarray, omega: float) -> np.ndarray:
        """P diag(df/dv) E assembled (size, size): the nonlinear damping seen by Hill's method."""
        Q = X.reshape(self.nc, self.n)
        J = np.zeros((self.size, self.size))
        for g, gf in self.group_forces(Q, omega):
            if gf.dF_dv is not None:
                J += self._scatter(g.W, gf.dF_dv)
        return J

    def evaluate(self, X: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Residual R (size,), dR/dX (size, size) and dR/dOmega (size,)."""
        S, dS = self._linear_pair(omega)
        if self.groups:
            F, J, dFw = self.nonlinear(X, omega)
        else:
            F, J, dFw = 0.0, 0.0, 0.0
        R = S @ X + F - self.fex
        return R, S + J, dS @ X + dFw

    def _linear_pair(self, omega: float) -> tuple[np.ndarray, np.ndarray]:
        # S and dS/dOmega of the last frequency (Newton evaluates many times at one Omega)
        key = float(omega)
        if self._lin_cache is None or self._lin_cache[0] != key:
            self._lin_cache = (key, self.linear_matrix(key), self.linear_matrix(key, derivative=True))
        return self._lin_cache[1], self._lin_cache[2]

    def linear_guess(self, omega: float) -> np.ndarray:
        """Coefficients (size,) of the linear response (no nonlinear elements) at ``omega``."""
        q = self.system.linear_response(omega)
        Q = np.zeros((self.nc, self.n))
        Q[1] = q.real
        Q[2] = -q.imag
        return Q.reshape(-1)

    def force_scale(self) -> float:
        """A force magnitude for relative residual tolerances."""
        f = float(np.max(np.abs(self.system.force)))
        return f if f > 0 else 1.0
