"""The harmonic-balance residual R(x, Omega) with analytic derivatives.

The unknowns ``x`` are the real harmonic coefficients (ordering of :mod:`sbcore.hbm.aft`) of
either all ``n`` DOFs or, condensed, only the DOFs that nonlinear elements act on
(:mod:`sbcore.hbm.linear`), shape (2H+1, n_v) flattened row-major.  The residual is

    R = L(Omega) x + F_nl(x, Omega) - b(Omega),

with the linear operator acting on harmonic k (rows c_k, s_k) as
``[[Re Z_k, Im Z_k], [-Im Z_k, Re Z_k]]`` (Z_k the full or condensed dynamic stiffness).

Exact Coulomb friction (``CoulombFriction`` without ``velocity_scale``) is evaluated by the
dynamic Lagrangian (:mod:`sbcore.hbm.coulomb`): its force is whatever the rest of the equation
demands, corrected by a penalty where that would violate the Coulomb law.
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
from .coulomb import default_penalties
from .describing import describing_group_forces
from .linear import (
    CondensedLinear,
    FullLinear,
    _real_blocks,
    choose_condensation,
    dynamic_stiffnesses,
    nonlinear_dofs,
)
from .system import (
    DEFAULT_FRICTION_REGULARISATION,
    CoulombFriction,
    CubicSpring,
    Jenkins,
    System,
    direction_vector,
)

__all__ = ["HarmonicProblem", "resolve_system", "regularised_system"]


def resolve_system(system: System, omega: float) -> System:
    """``system`` unchanged: exact Coulomb friction needs no velocity scale any more.

    Kept for callers of the former automatic tanh regularisation; see
    :func:`regularised_system` for that law.
    """
    return system


def regularised_system(system: System, omega: float,
                       fraction: float = DEFAULT_FRICTION_REGULARISATION) -> System:
    """A copy with every exact ``CoulombFriction`` replaced by a tanh-regularised one.

    The velocity scale is ``fraction`` times the relative velocity amplitude omega |w @ q_lin|
    of the linear system (all friction free) at ``omega`` [rad/s] -- the former default.
    Systems without exact Coulomb elements are returned unchanged.
    """
    if not any(isinstance(e, CoulombFriction) and e.velocity_scale is None for e in system.elements):
        return system
    q = system.linear_response(omega)
    new = []
    for e in system.elements:
        if isinstance(e, CoulombFriction) and e.velocity_scale is None:
            v = abs(omega * (direction_vector(e, system.n) @ q))
            v = v if v > 0 else 1.0
            e = replace(e, velocity_scale=fraction * v)
        new.append(e)
    return System(system.M, system.K, system.C, system.D, system.force, new)


@dataclass(frozen=True)
class _Group:
    kind: str
    W: np.ndarray  # (m, n_v) directions in the unknowns' DOFs
    p1: np.ndarray  # (m,) first parameter
    p2: np.ndarray  # (m,) second parameter (or zeros)


def _groups(system: System, dofs: np.ndarray
            ) -> tuple[tuple[_Group, ...], _Group | None]:
    """Smooth/AFT element groups and the dynamic-Lagrangian Coulomb group
    (kind 'coulomb': p1 F_s, p2 the penalty eps)."""
    n = system.n
    out = []
    classes = (("cubic", CubicSpring), ("friction", CoulombFriction), ("jenkins", Jenkins))
    for kind, cls in classes:
        els = [e for e in system.elements if isinstance(e, cls)]
        if kind == "friction":
            els = [e for e in els if e.velocity_scale is not None]
        if not els:
            continue
        W = np.array([direction_vector(e, n) for e in els])[:, dofs]
        if kind == "cubic":
            p1, p2 = np.array([e.k3 for e in els]), np.zeros(len(els))
        elif kind == "friction":
            p1 = np.array([e.slip_force for e in els])
            p2 = np.array([e.velocity_scale for e in els])
        else:
            p1 = np.array([e.stiffness for e in els])
            p2 = np.array([e.slip_force for e in els])
        out.append(_Group(kind, W, p1, p2))
    exact = [e for e in system.elements if isinstance(e, CoulombFriction) and e.exact]
    coulomb = None
    if exact:
        Wfull = np.array([direction_vector(e, n) for e in exact])
        eps = default_penalties(system, Wfull)
        eps = np.array([e.penalty_stiffness if e.penalty_stiffness is not None else p
                        for e, p in zip(exact, eps, strict=True)])
        coulomb = _Group("coulomb", Wfull[:, dofs], np.array([e.slip_force for e in exact]), eps)
    return tuple(out), coulomb


class HarmonicProblem:
    """Residual, Jacobian and frequency derivative of the HB equations of one system.

    Parameters
    ----------
    system : System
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
    condensation : bool or None
        Solve for the nonlinear DOFs only (:class:`sbcore.hbm.linear.CondensedLinear`);
        ``None`` (default) chooses by :func:`sbcore.hbm.linear.choose_condensation`.

    Attributes
    ----------
    closed_form : bool
        True when the closed-form describing functions are in use.
    linear : FullLinear or CondensedLinear
        The linear part; ``linear.condensed`` tells which form is in use.
    size : int
        Number of unknowns, (2H+1) n_v.
    load_factor : float
        Multiplies the load F (1 by default; the damper sweep scales it per point).
    """

    def __init__(self, system: System, harmonics: int, samples: int | None = None, *,
                 exact_describing_function: bool = True, condensation: bool | None = None) -> None:
        self.system = system
        self.basis = FourierBasis.create(harmonics, samples)
        self.H = self.basis.harmonics
        self.closed_form = bool(exact_describing_function) and self.H == 1
        self.n = system.n
        self.nc = 2 * self.H + 1
        nl = nonlinear_dofs(system)
        if condensation is None:
            condensation = choose_condensation(self.n, len(nl))
        condensation = bool(condensation) and len(nl) > 0
        self.linear = CondensedLinear(system, self.H, nl) if condensation else FullLinear(system, self.H)
        self.nv = self.linear.nv
        self.size = self.nc * self.nv
        self.groups, self.coulomb = _groups(system, self.linear.dofs)

        if self.coulomb is not None:
            self._coulomb_projection = np.linalg.pinv(self.coulomb.W.T)  # (m, n_v)
        fex = np.zeros((self.nc, self.n))
        fex[1] = system.force.real
        fex[2] = -system.force.imag
        self._fex = fex.reshape(-1)
        self.load_factor = 1.0

    @property
    def fex(self) -> np.ndarray:
        """Load coefficients (nc n,) of all DOFs (times ``load_factor``)."""
        return self._fex * self.load_factor

    @property
    def has_nonlinear(self) -> bool:
        """Whether the system has any nonlinear element."""
        return bool(self.groups) or self.coulomb is not None

    # -- linear part -------------------------------------------------------------------
    def linear_matrix(self, omega: float, derivative: bool = False) -> np.ndarray:
        """Full S(Omega) (or dS/dOmega with ``derivative=True``) on all DOFs, (nc n, nc n)."""
        return _real_blocks(dynamic_stiffnesses(self.system, self.H, omega, derivative))

    # -- nonlinear part ----------------------------------------------------------------
    def group_forces(self, Q: np.ndarray, omega: float) -> list[tuple[_Group, GroupForces]]:
        """Evaluate every smooth/AFT element group at coefficients ``Q`` (nc, n_v)."""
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
        m, nv, nc = W.shape[0], self.nv, self.nc
        WW = (W[:, :, None] * W[:, None, :]).reshape(m, nv * nv)
        J = (d.reshape(m, nc * nc).T @ WW).reshape(nc, nc, nv, nv).transpose(0, 2, 1, 3)
        return J.reshape(self.size, self.size)

    def nonlinear(self, X: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """F_nl (size,), dF_nl/dX (size, size) and dF_nl/dOmega (size,) of the smooth/AFT
        elements (exact Coulomb friction is added in :meth:`evaluate`)."""
        Q = X.reshape(self.nc, self.nv)
        F = np.zeros((self.nc, self.nv))
        J = np.zeros((self.size, self.size))
        dW = np.zeros((self.nc, self.nv))
        for g, gf in self.group_forces(Q, omega):
            F += gf.F @ g.W
            J += self._scatter(g.W, gf.dF_da)
            if gf.dF_dOmega is not None:
                dW += gf.dF_dOmega @ g.W
        return F.reshape(-1), J, dW.reshape(-1)

    def velocity_jacobian(self, X: np.ndarray, omega: float) -> np.ndarray:
        """P diag(df/dv) E assembled (size, size): the nonlinear damping seen by Hill's method."""
        Q = X.reshape(self.nc, self.nv)
        J = np.zeros((self.size, self.size))
        for g, gf in self.group_forces(Q, omega):
            if gf.dF_dv is not None:
                J += self._scatter(g.W, gf.dF_dv)
        return J

    def _coulomb_forces(self, Y: np.ndarray, omega: float) -> GroupForces:
        g = self.coulomb
        if self.closed_form:
            return describing_group_forces("jenkins", Y, omega, g.p2, g.p1)
        return jenkins_forces(self.basis, Y, g.p2, g.p1)

    def evaluate(self, X: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Residual R (size,), dR/dX (size, size) and dR/dOmega (size,)."""
        L, dL, b, db = self.linear.operator(omega)
        X = np.asarray(X, float)
        R = L @ X - self.load_factor * b
        J = L.copy()
        dR = dL @ X - self.load_factor * db
        if self.groups:
            F, Jn, dFw = self.nonlinear(X, omega)
            R += F
            J += Jn
            dR += dFw
        if self.coulomb is not None:
            self._add_coulomb(X, omega, R, J, dR)
        return R, J, dR

    def _add_coulomb(self, X: np.ndarray, omega: float, R: np.ndarray, J: np.ndarray,
                     dR: np.ndarray) -> None:
        """Dynamic Lagrangian friction forces added in place (see :mod:`sbcore.hbm.coulomb`)."""
        g, B = self.coulomb, self._coulomb_projection
        nc, nv, size = self.nc, self.nv, self.size
        eps = g.p2
        Q = X.reshape(nc, nv)
        # the force the rest of the equation demands (the linear prediction), per element
        lam_u = -(R.reshape(nc, nv) @ B.T)  # (nc, m)
        Y = Q @ g.W.T + lam_u / eps
        gf = self._coulomb_forces(Y, omega)
        R += (gf.F @ g.W).reshape(-1)
        m = len(eps)
        # dY/dX = W (x) I - B J_rest / eps;  dY/dOmega = -B dR_rest / eps
        BJ = np.einsum("ei,hip->ehp", B, J.reshape(nc, nv, size))  # (m, nc, size)
        dY = -BJ / eps[:, None, None]
        eye = np.eye(nc)
        dY += (eye[None, :, :, None] * g.W[:, None, None, :]).reshape(m, nc, size)
        dYw = -(dR.reshape(nc, nv) @ B.T) / eps  # (nc, m)
        G = gf.dF_da @ dY  # (m, nc, size)
        J += np.einsum("ei,ehp->hip", g.W, G).reshape(size, size)
        dR += (np.einsum("ehk,ke->he", gf.dF_da, dYw) @ g.W).reshape(-1)

    # -- unknowns and the full coefficients ------------------------------------------------
    def expand(self, X: np.ndarray, omega: float) -> np.ndarray:
        """Coefficients (nc, n) of all DOFs from the unknowns ``X`` (size,)."""
        return self.linear.expand(X, omega, self.load_factor)

    def restrict(self, Q: np.ndarray) -> np.ndarray:
        """Unknowns (size,) from coefficients (nc, n) of all DOFs."""
        return self.linear.restrict(np.asarray(Q, float).reshape(self.nc, self.n))

    def full_problem(self) -> HarmonicProblem:
        """The same problem on all DOFs (for Hill's stability method)."""
        if not self.linear.condensed:
            return self
        p = HarmonicProblem(self.system, self.H, self.basis.samples,
                            exact_describing_function=self.closed_form or self.H != 1,
                            condensation=False)
        p.load_factor = self.load_factor
        return p

    def linear_guess(self, omega: float) -> np.ndarray:
        """Unknowns (size,) of the linear response (no nonlinear elements) at ``omega``."""
        q = self.system.linear_response(omega) * self.load_factor
        Q = np.zeros((self.nc, self.n))
        Q[1] = q.real
        Q[2] = -q.imag
        return self.restrict(Q)
