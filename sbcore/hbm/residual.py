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
    default_time_samples,
    jenkins_forces,
    jenkins_jacobian,
    jenkins_play,
    tanh_friction_forces,
)
from .coulomb import default_penalties, odd_symmetric, resolve_contact_harmonics, solver_rows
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


@dataclass(frozen=True)
class _CoulombState:
    """The exact friction force at one point (see :meth:`HarmonicProblem.residual`)."""

    omega: float
    load_factor: float
    X: np.ndarray  # the unknowns it was evaluated at
    force: np.ndarray  # (size,) contact force coefficients on the unknowns
    idx: np.ndarray | None  # (N, m) last-bound samples of the play operator (AFT)
    dF_da: np.ndarray | None  # (m, na, na) closed form (H = 1) Jacobian


class HarmonicProblem:
    """Residual, Jacobian and frequency derivative of the HB equations of one system.

    Parameters
    ----------
    system : System
    harmonics : int
        Number of harmonics H (>= 1) of the result.
    samples : int or None
        Time samples per period of the AFT; default :func:`sbcore.hbm.aft.default_time_samples`.
        With contact harmonics H_c > H at least the power of two >= 4 H_c.  Unused by the
        closed-form describing functions.
    exact_describing_function : bool
        With ``harmonics=1`` (the default ``True``) evaluate every element from its closed-form
        describing function (:mod:`sbcore.hbm.describing`): the exact single-harmonic
        Galerkin forces and Jacobian, without AFT sampling error and much faster.  ``False``
        keeps the AFT at H = 1 too.  Ignored for H > 1 (always AFT).
    condensation : bool or None
        Solve for the nonlinear DOFs only (:class:`sbcore.hbm.linear.CondensedLinear`);
        ``None`` (default) chooses by :func:`sbcore.hbm.linear.choose_condensation`.
    contact_harmonics : int or None
        Harmonics H_c >= H solved for (:func:`sbcore.hbm.coulomb.resolve_contact_harmonics`):
        ``None`` (default) = H; an int = max(H, contact_harmonics).  Above H only the odd
        harmonics are unknowns when the system is odd-symmetric.  With condensation only the
        nonlinear DOFs carry them (the linear DOFs' receptance at every harmonic is one
        batched solve), which is how exact Coulomb friction is converged cheaply
        (:mod:`sbcore.hbm.coulomb`).  The result reports the first H harmonics.

    Attributes
    ----------
    closed_form : bool
        True when the closed-form describing functions are in use.
    linear : FullLinear or CondensedLinear
        The linear part (at H_c harmonics); ``linear.condensed`` tells which form is in use.
    H : int
        Harmonics of the result; ``nc = 2H + 1`` rows of :meth:`expand`'s coefficients.
    solver_harmonics : int
        H_c: the highest harmonic in the unknowns.
    rows : ndarray
        The coefficient rows (of 0..2 H_c) that are unknowns: all of 0..2H, and above H all
        harmonics or, for an odd-symmetric system, the odd ones only.
    size : int
        Number of unknowns, len(rows) n_v; the first (2H+1) n_v are the result's harmonics.
    load_factor : float
        Multiplies the load F (1 by default; the damper sweep scales it per point).
    """

    def __init__(self, system: System, harmonics: int, samples: int | None = None, *,
                 exact_describing_function: bool = True, condensation: bool | None = None,
                 contact_harmonics: int | None = None) -> None:
        self.system = system
        H = int(harmonics)
        if H < 1:
            raise ValueError("harmonics must be >= 1")
        self.H = H
        self.n = system.n
        self.nc = 2 * H + 1
        nl = nonlinear_dofs(system)
        if condensation is None:
            condensation = choose_condensation(self.n, len(nl))
        condensation = bool(condensation) and len(nl) > 0
        Hs = resolve_contact_harmonics(system, H, contact_harmonics, condensed=condensation)
        self.solver_harmonics = Hs
        self._samples = samples
        if Hs > H:  # samples are at least 4 H_c (a power of two); ``samples`` is a minimum
            fine = int(2 ** np.ceil(np.log2(4 * Hs)))
            samples = max(default_time_samples(H) if samples is None else int(samples), fine)
        full_basis = FourierBasis.create(Hs, samples)
        self.rows = solver_rows(H, Hs, odd_only=odd_symmetric(system))
        self.basis = full_basis if len(self.rows) == 2 * Hs + 1 else full_basis.restricted(self.rows)
        self.closed_form = bool(exact_describing_function) and Hs == 1
        orders = np.unique((self.rows + 1) // 2)
        self.linear = (CondensedLinear(system, Hs, nl, orders) if condensation
                       else FullLinear(system, Hs))
        self.nv = self.linear.nv
        self.na = len(self.rows)
        self.size = self.na * self.nv
        self._unknowns = (self.rows[:, None] * self.nv + np.arange(self.nv)).reshape(-1)
        self._subset = self.na != 2 * Hs + 1
        self._operator_cache: tuple[float, tuple] | None = None
        self._blocks_cache: tuple[float, tuple] | None = None
        self._coulomb_last: _CoulombState | None = None
        self._result_linear: CondensedLinear | None = None
        self.groups, self.coulomb = _groups(system, self.linear.dofs)

        if self.coulomb is not None:
            self._coulomb_projection = np.linalg.pinv(self.coulomb.W.T)  # (m, n_v)
        fex = np.zeros((self.nc, self.n))
        fex[1] = system.force.real
        fex[2] = -system.force.imag
        self._fex = fex.reshape(-1)
        self.load_factor = 1.0

    @property
    def output_size(self) -> int:
        """Number of unknowns of the result's harmonics, (2H+1) n_v (they come first)."""
        return self.nc * self.nv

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
        m, nv, nc = W.shape[0], self.nv, self.na
        WW = (W[:, :, None] * W[:, None, :]).reshape(m, nv * nv)
        J = (d.reshape(m, nc * nc).T @ WW).reshape(nc, nc, nv, nv).transpose(0, 2, 1, 3)
        return J.reshape(self.size, self.size)

    def nonlinear(self, X: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """F_nl (size,), dF_nl/dX (size, size) and dF_nl/dOmega (size,) of the smooth/AFT
        elements (exact Coulomb friction is added in :meth:`evaluate`)."""
        Q = X.reshape(self.na, self.nv)
        F = np.zeros((self.na, self.nv))
        J = np.zeros((self.size, self.size))
        dW = np.zeros((self.na, self.nv))
        for g, gf in self.group_forces(Q, omega):
            F += gf.F @ g.W
            J += self._scatter(g.W, gf.dF_da)
            if gf.dF_dOmega is not None:
                dW += gf.dF_dOmega @ g.W
        return F.reshape(-1), J, dW.reshape(-1)

    def velocity_jacobian(self, X: np.ndarray, omega: float) -> np.ndarray:
        """P diag(df/dv) E assembled (size, size): the nonlinear damping seen by Hill's method."""
        Q = X.reshape(self.na, self.nv)
        J = np.zeros((self.size, self.size))
        for g, gf in self.group_forces(Q, omega):
            if gf.dF_dv is not None:
                J += self._scatter(g.W, gf.dF_dv)
        return J

    def evaluate(self, X: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Residual R (size,), dR/dX (size, size) and dR/dOmega (size,)."""
        L, dL, b, db = self.operator(omega)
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

    def residual(self, X: np.ndarray, omega: float) -> np.ndarray:
        """Residual R (size,) alone: ``evaluate(X, omega)[0]`` without the Jacobian and the
        frequency derivative (the trials of a line search, the convergence test).

        The exact friction state (the play operator's stick pattern) is kept, so that an
        :meth:`evaluate` at the same ``X`` and ``omega`` right after it does not repeat the
        time-domain march.
        """
        L, _, b, _ = self.operator(omega)
        X = np.asarray(X, float)
        R = L @ X - self.load_factor * b
        if self.groups:
            # the other elements' forces as evaluate() has them (their derivatives are cheap
            # beside the contact's; the trials that need residuals alone are exact friction's)
            R += self.nonlinear(X, omega)[0]
        if self.coulomb is not None:
            R += self._coulomb_state(X, omega, R).force
        return R

    def _coulomb_state(self, X: np.ndarray, omega: float, R_rest: np.ndarray) -> _CoulombState:
        """The dynamic Lagrangian's contact force at ``X`` (``R_rest``: the residual without
        it), with what its Jacobian needs; the last one is kept (see :meth:`residual`)."""
        st = self._coulomb_last
        if (st is not None and st.omega == omega and st.load_factor == self.load_factor
                and np.array_equal(st.X, X)):
            return st
        g, B = self.coulomb, self._coulomb_projection
        # the force the rest of the equation demands (the linear prediction), per element
        lam_u = -(R_rest.reshape(self.na, self.nv) @ B.T)  # (na, m)
        Y = X.reshape(self.na, self.nv) @ g.W.T + lam_u / g.p2
        if self.closed_form:
            gf = describing_group_forces("jenkins", Y, omega, g.p2, g.p1)
            F, idx, dF = gf.F, None, gf.dF_da
        else:
            F, idx = jenkins_play(self.basis, Y, g.p2, g.p1)
            dF = None
        st = _CoulombState(float(omega), self.load_factor, X.copy(), (F @ g.W).reshape(-1), idx, dF)
        self._coulomb_last = st
        return st

    def _add_coulomb(self, X: np.ndarray, omega: float, R: np.ndarray, J: np.ndarray,
                     dR: np.ndarray) -> None:
        """Dynamic Lagrangian friction forces added in place (see :mod:`sbcore.hbm.coulomb`).

        dY/dX = W (x) I - (B (x) I) J_rest / eps, so dF/dX = G (W (x) I) - G (B (x) I) J_rest / eps
        with G = dF/dY; without other nonlinear elements J_rest is the linear operator, block
        diagonal per harmonic, and the second product is one batched product of the blocks
        (O(size^2) instead of a dense O(size^3) product).  That form is used for problems
        with contact harmonics above H (odd rows only); the others keep the dense products
        that :mod:`sbcore.hbm.population` reproduces bit for bit.
        """
        g, B = self.coulomb, self._coulomb_projection
        nc, nv, size = self.na, self.nv, self.size
        eps = g.p2
        m = len(eps)
        st = self._coulomb_state(X, omega, R)
        R += st.force
        dF = st.dF_da if st.dF_da is not None else jenkins_jacobian(self.basis, st.idx, eps)
        if self.solver_harmonics > self.H:
            GB = (dF[:, :, :, None] * B[:, None, None, :]).reshape(m, nc, size)
            if self.groups:
                GJ = GB @ J  # J is still J_rest: dense (other elements couple the harmonics)
            else:
                GJ = self._times_linear(GB.reshape(m * nc, size), omega).reshape(m, nc, size)
            G = (dF[:, :, :, None] * g.W[:, None, None, :]).reshape(m, nc, size)
            G -= GJ / eps[:, None, None]
            if m == 1 and nv == 1:
                J += g.W[0, 0] * G[0]
            else:
                J += np.einsum("ei,ehp->hip", g.W, G).reshape(size, size)
        else:
            # the dense products, term by term as sbcore.hbm.population mirrors them
            BJ = np.einsum("ei,hip->ehp", B, J.reshape(nc, nv, size))  # (m, nc, size)
            dY = -BJ / eps[:, None, None]
            dY += (np.eye(nc)[None, :, :, None] * g.W[:, None, None, :]).reshape(m, nc, size)
            J += np.einsum("ei,ehp->hip", g.W, dF @ dY).reshape(size, size)
        dYw = -(dR.reshape(nc, nv) @ B.T) / eps  # (nc, m): dY/dOmega = -B dR_rest / eps
        dR += (np.einsum("ehk,ke->he", dF, dYw) @ g.W).reshape(-1)

    def _times_linear(self, A: np.ndarray, omega: float) -> np.ndarray:
        """A @ L (r, size) for A (r, size), using that L is block diagonal per harmonic
        (the mean block n_v x n_v, then one 2 n_v x 2 n_v block per cos/sin pair)."""
        L0, Lb = self._linear_blocks(omega)
        nv = self.nv
        out = np.empty_like(A)
        out[:, :nv] = A[:, :nv] @ L0
        if nv == 1:  # 2 x 2 blocks: four strided products
            Ac, As = A[:, 1::2], A[:, 2::2]
            out[:, 1::2] = Ac * Lb[:, 0, 0] + As * Lb[:, 1, 0]
            out[:, 2::2] = Ac * Lb[:, 0, 1] + As * Lb[:, 1, 1]
            return out
        q = 2 * nv
        A3 = A[:, nv:].reshape(A.shape[0], -1, q).transpose(1, 0, 2)  # (pairs, r, 2 n_v)
        out[:, nv:] = np.matmul(A3, Lb).transpose(1, 0, 2).reshape(A.shape[0], -1)
        return out

    def _linear_blocks(self, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """Diagonal blocks of the linear operator L(omega) (see :meth:`_times_linear`)."""
        key = float(omega)
        if self._blocks_cache is not None and self._blocks_cache[0] == key:
            return self._blocks_cache[1]
        L = self.operator(omega)[0]
        nv, q = self.nv, 2 * self.nv
        pairs = (self.na - 1) // 2
        Lp = L[nv:, nv:].reshape(pairs, q, pairs, q)
        i = np.arange(pairs)
        out = (L[:nv, :nv], Lp[i, :, i, :])
        self._blocks_cache = (key, out)
        return out

    def operator(self, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(L, dL/dOmega, b, db/dOmega) of the linear part on the unknowns (cached per Omega)."""
        if not self._subset:
            return self.linear.operator(omega)
        key = float(omega)
        if self._operator_cache is not None and self._operator_cache[0] == key:
            return self._operator_cache[1]
        if self.linear.condensed:
            out = self.linear.operator_on_orders(omega)  # modal sums where they apply
        else:
            L, dL, b, db = self.linear.operator(omega)
            u = self._unknowns
            out = (L[np.ix_(u, u)], dL[np.ix_(u, u)], b[u], db[u])
        self._operator_cache = (key, out)
        return out

    # -- unknowns and the full coefficients ------------------------------------------------
    def expand(self, X: np.ndarray, omega: float) -> np.ndarray:
        """Coefficients (2H+1, n) of all DOFs from the unknowns ``X`` (size,) (the first H
        harmonics: those of the result).

        Each harmonic's linear DOFs follow from the same harmonic of the unknowns, so with
        contact harmonics above H only the first H are recovered (one solve of the linear
        DOFs per result harmonic, not per contact harmonic).
        """
        if self.solver_harmonics == self.H or not self.linear.condensed:
            return self.coefficients(X, omega)[: self.nc]
        if self._result_linear is None:
            self._result_linear = CondensedLinear(self.system, self.H, self.linear.dofs)
        first = np.asarray(X, float)[: self.output_size]  # rows 0..2H come first
        return self._result_linear.expand(first, omega, self.load_factor)

    def coefficients(self, X: np.ndarray, omega: float) -> np.ndarray:
        """Coefficients (2H_c+1, n) of all DOFs at all solved harmonics (zero rows for the
        even harmonics left out above H)."""
        Hs = self.solver_harmonics
        Xf = np.zeros((2 * Hs + 1, self.nv))
        Xf[self.rows] = np.asarray(X, float).reshape(self.na, self.nv)
        return self.linear.expand(Xf.reshape(-1), omega, self.load_factor)

    def embed(self, other: HarmonicProblem, X: np.ndarray) -> np.ndarray:
        """Unknowns (size,) of this problem from those of ``other``, a problem of the same
        system and unknown DOFs at other contact harmonics (harmonics missing in ``other`` are
        zero, those beyond this problem's are dropped)."""
        top = 2 * max(self.solver_harmonics, other.solver_harmonics) + 1
        table = np.zeros((top, self.nv))
        table[other.rows] = np.asarray(X, float).reshape(other.na, other.nv)
        return table[self.rows].reshape(-1)

    def restrict(self, Q: np.ndarray) -> np.ndarray:
        """Unknowns (size,) from coefficients (2H'+1, n) of all DOFs (any H'; harmonics
        above H_c are dropped, missing ones are zero)."""
        Q = np.asarray(Q, float).reshape(-1, self.n)
        nf = 2 * self.solver_harmonics + 1
        Qf = np.zeros((nf, self.n))
        Qf[: min(nf, len(Q))] = Q[:nf]
        return self.linear.restrict(Qf).reshape(nf, self.nv)[self.rows].reshape(-1)

    def full_problem(self) -> HarmonicProblem:
        """The same problem on all DOFs at the result's H (for Hill's stability method)."""
        if not self.linear.condensed and self.solver_harmonics == self.H:
            return self
        p = HarmonicProblem(self.system, self.H, self._samples,
                            exact_describing_function=self.closed_form or self.H != 1,
                            condensation=False, contact_harmonics=self.H)
        p.load_factor = self.load_factor
        return p

    def linear_guess(self, omega: float) -> np.ndarray:
        """Unknowns (size,) of the linear response (no nonlinear elements) at ``omega``."""
        q = self.system.linear_response(omega) * self.load_factor
        Q = np.zeros((self.nc, self.n))
        Q[1] = q.real
        Q[2] = -q.imag
        return self.restrict(Q)
