"""The linear part of the harmonic-balance equations: full, or condensed onto the nonlinear DOFs.

Harmonic k of the linear system acts through the complex dynamic stiffness

    S_k(Omega) = K - (k Omega)^2 M + i (k Omega C + sign(k Omega) D(|k Omega|)),  S_0 = K,

and on the real coefficient pair (c_k, s_k) of :mod:`sbcore.hbm.aft` as
``[[Re S_k, Im S_k], [-Im S_k, Re S_k]]``.

* :class:`FullLinear` keeps all ``n`` DOFs: ``n (2H+1)`` unknowns.
* :class:`CondensedLinear` keeps only the ``n_nl`` DOFs that nonlinear elements touch (set N;
  the others L are linear).  Per harmonic, the linear DOFs are eliminated exactly:

      Z_k = S_NN - S_NL S_LL^-1 S_LN = [(S_k^-1)_NN]^-1,   b_k = F_N - S_NL S_LL^-1 F_L,

  Z_k is the inverse of the receptance at the nonlinear DOFs (the seed paper's eqs. 27--30
  for many harmonics).  It is one batched solve of all harmonics' S_LL with the right-hand
  sides [S_LN, F_L] per frequency; the Newton system then has ``n_nl (2H+1)`` unknowns and its
  residual equals the full residual at the nonlinear DOFs (the linear DOFs' rows are met
  exactly), so tolerances mean the same in both forms.  The linear DOFs are recovered as
  q_L = S_LL^-1 (F_L - S_LN q_N).

:func:`choose_condensation` picks the form from the DOF counts.
"""

from __future__ import annotations

import numpy as np

from .system import System

__all__ = ["FullLinear", "CondensedLinear", "nonlinear_dofs", "choose_condensation",
           "dynamic_stiffnesses", "modal_condensation"]


def nonlinear_dofs(system: System) -> np.ndarray:
    """Sorted indices of the DOFs that any nonlinear element acts on."""
    dofs = set()
    for e in system.elements:
        dofs.add(int(e.dof))
        if e.dof2 is not None:
            dofs.add(int(e.dof2))
    return np.array(sorted(dofs), dtype=int)


def choose_condensation(n: int, n_nonlinear: int) -> bool:
    """Whether to condense: at least one nonlinear DOF and at most half of all DOFs.

    The full Newton step costs ~ (n (2H+1))^3, the condensed one (n_nl (2H+1))^3 plus a
    batched solve of H+1 matrices of size n - n_nl per frequency; with more than half the
    DOFs nonlinear (distributed strand friction) condensing saves little and the full form
    is kept.
    """
    return 0 < n_nonlinear <= n // 2


def dynamic_stiffnesses(system: System, harmonics: int, omega: float, derivative: bool = False,
                        *, orders: np.ndarray | None = None) -> np.ndarray:
    """S_k(Omega) for k = 0..H as a complex array (H+1, n, n) (or dS_k/dOmega).

    With ``orders`` (sorted harmonic numbers) only those k are computed and returned,
    (len(orders), n, n).
    """
    H = harmonics
    k = np.arange(H + 1, dtype=float) if orders is None else np.asarray(orders, float)
    w = k * omega
    M, C = system.M, system.C
    if derivative:
        out = (-2.0 * omega) * (k * k)[:, None, None] * M + 1j * (k[:, None, None] * C)
        if callable(system.D):
            for i, kk in enumerate(k):
                if kk > 0:
                    out[i] += 1j * kk * np.sign(w[i]) * _dD(system, abs(w[i]))
        return out
    out = system.K - (w * w)[:, None, None] * M + 1j * (w[:, None, None] * C)
    if system.D is not None:
        if callable(system.D):
            for i, kk in enumerate(k):
                if kk > 0:
                    out[i] += 1j * np.sign(w[i]) * system.hysteretic(abs(w[i]))
        else:
            pos = k > 0
            out[pos] += 1j * np.sign(w[pos])[:, None, None] * system.D
    return out


def _dD(system: System, w: float) -> np.ndarray:
    """dD/domega of a callable D by central difference."""
    h = 1e-6 * max(abs(w), 1e-3)
    lo = max(w - h, 0.0)
    return (np.asarray(system.D(w + h)) - np.asarray(system.D(lo))) / (w + h - lo)


def _real_blocks(Z: np.ndarray) -> np.ndarray:
    """Real (nc m, nc m) operator of complex per-harmonic blocks Z (H+1, m, m)."""
    H = Z.shape[0] - 1
    m = Z.shape[1]
    nc = 2 * H + 1
    S = np.zeros((nc, m, nc, m))
    S[0, :, 0, :] = Z[0].real
    if H:
        c = np.arange(1, 2 * H, 2)
        A, B = Z[1:].real, Z[1:].imag
        S[c, :, c, :] = A
        S[c + 1, :, c + 1, :] = A
        S[c, :, c + 1, :] = B
        S[c + 1, :, c, :] = -B
    return S.reshape(nc * m, nc * m)


def _load_vector(b1: np.ndarray, nc: int) -> np.ndarray:
    """Real coefficient vector (nc * m,) of a first-harmonic complex load b1 (m,)."""
    out = np.zeros((nc, b1.shape[0]))
    out[1] = b1.real
    out[2] = -b1.imag
    return out.reshape(-1)


class _Modal:
    """Mass-normalised modes of a proportionally damped system (see :func:`modal_condensation`)."""

    def __init__(self, lam: np.ndarray, c: np.ndarray, d: np.ndarray, phi: np.ndarray,
                 dofs: np.ndarray) -> None:
        self.lam, self.c, self.d = lam, c, d
        self.phiN = phi[dofs]  # (n_nl, n)
        self.phi = phi

    def blocks(self, orders: np.ndarray, omega: float, force: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Z_k, dZ_k/dOmega (K, n_nl, n_nl) at ``orders`` and b_1, db_1/dOmega (n_nl,)."""
        k = np.asarray(orders, float)
        w = k * omega
        d = self.lam[None, :] - (w * w)[:, None] + 1j * (w[:, None] * self.c[None, :]
                                                        + np.sign(w)[:, None] * self.d[None, :])
        dd = -2.0 * omega * (k * k)[:, None] + 1j * (k[:, None] * self.c[None, :])
        inv = 1.0 / d
        dinv = -dd * inv * inv
        pN = self.phiN
        if pN.shape[0] == 1:  # one nonlinear DOF: scalar receptances
            p2 = pN[0] * pN[0]
            rec = (inv @ p2)[:, None, None]
            drec = (dinv @ p2)[:, None, None]
            Z = 1.0 / rec
            dZ = -drec * Z * Z
        else:
            rec = (pN[None, :, :] * inv[:, None, :]) @ pN.T  # receptance at the nonlinear DOFs
            drec = (pN[None, :, :] * dinv[:, None, :]) @ pN.T
            Z = np.linalg.inv(rec)
            dZ = -Z @ drec @ Z
        dZ[k == 0] = 0.0
        pf = self.phi.T @ np.asarray(force, complex)  # modal load
        one = int(np.nonzero(k == 1)[0][0])
        u = pN @ (inv[one] * pf)  # linear response at the nonlinear DOFs
        du = pN @ (dinv[one] * pf)
        return Z, dZ, Z[one] @ u, dZ[one] @ u + Z[one] @ du


def modal_condensation(system: System, dofs: np.ndarray) -> _Modal | None:
    """Modal form of the condensed blocks, or None where it does not apply.

    With M, K symmetric, M positive definite and C and a constant D diagonal in the
    mass-normalised modes Phi of (K, M) (proportional damping, e.g. Rayleigh), the receptance
    at the nonlinear DOFs is the modal sum R_k = Phi_N diag(1 / (lambda_j - (k Omega)^2 +
    i (k Omega c_j + sign(k Omega) d_j))) Phi_N^T, Z_k = R_k^-1 and b_1 = Z_1 Phi_N diag(...)
    Phi^T F -- the same blocks as the solve of the linear DOFs (tests: to 1e-10), at
    O(n n_nl^2) per harmonic.  A callable D, non-symmetric matrices or modal coupling
    (off-diagonal modal damping above 1e-12 of its largest diagonal term, i.e. beyond
    round-off) give None.
    """
    import scipy.linalg as sla

    M, K, C, D = system.M, system.K, system.C, system.D
    if callable(D):
        return None
    mats = [M, K, C] + ([] if D is None else [np.asarray(D, float)])
    if not all(np.allclose(A, A.T, rtol=1e-13, atol=0.0) for A in mats):
        return None
    try:
        lam, phi = sla.eigh(K, M)
    except (np.linalg.LinAlgError, ValueError):
        return None

    def diagonal(A: np.ndarray) -> np.ndarray | None:
        m = phi.T @ A @ phi
        dg = np.diag(m).copy()
        off = np.abs(m - np.diag(dg))
        return dg if np.all(off <= 1e-12 * np.max(np.abs(dg), initial=0.0)) else None

    c = diagonal(C)
    d = np.zeros_like(lam) if D is None else diagonal(np.asarray(D, float))
    if c is None or d is None:
        return None
    return _Modal(lam, c, d, phi, np.asarray(dofs, int))


class FullLinear:
    """The linear part on all DOFs (unknowns: every DOF's coefficients)."""

    condensed = False

    def __init__(self, system: System, harmonics: int) -> None:
        self.system, self.H = system, int(harmonics)
        self.nc = 2 * self.H + 1
        self.dofs = np.arange(system.n)
        self.nv = system.n
        self._load = _load_vector(system.force, self.nc)
        self._cache: tuple[float, tuple] | None = None

    def operator(self, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(L, dL/dOmega, b, db/dOmega) of the residual L x - b in the unknowns.

        Cached for the last frequency: Newton evaluates many times at one Omega (callers
        copy L before changing it).
        """
        key = float(omega)
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        S = _real_blocks(dynamic_stiffnesses(self.system, self.H, omega))
        dS = _real_blocks(dynamic_stiffnesses(self.system, self.H, omega, derivative=True))
        out = (S, dS, self._load, np.zeros_like(self._load))
        self._cache = (key, out)
        return out

    def expand(self, x: np.ndarray, omega: float, load_factor: float = 1.0) -> np.ndarray:
        """Coefficients (nc, n) of all DOFs from the unknowns."""
        return np.asarray(x).reshape(self.nc, self.nv)

    def restrict(self, Q: np.ndarray) -> np.ndarray:
        """Unknowns (size,) from the coefficients (nc, n) of all DOFs."""
        return np.asarray(Q, float).reshape(-1)


class CondensedLinear:
    """The linear part condensed onto the nonlinear DOFs (see the module notes)."""

    condensed = True

    def __init__(self, system: System, harmonics: int, dofs: np.ndarray,
                 orders: np.ndarray | None = None) -> None:
        self.system, self.H = system, int(harmonics)
        # harmonics whose blocks are needed (the unknowns'); the others are left zero
        self.orders = np.arange(self.H + 1) if orders is None else np.asarray(orders, int)
        self.nc = 2 * self.H + 1
        n = system.n
        self.dofs = np.asarray(dofs, int)
        self.nv = len(self.dofs)
        mask = np.ones(n, bool)
        mask[self.dofs] = False
        self.lin = np.nonzero(mask)[0]
        self.symmetric = all(
            np.allclose(A, A.T, rtol=1e-13, atol=0.0) for A in (system.M, system.K, system.C)
        ) and (system.D is None or callable(system.D) or np.allclose(system.D, system.D.T))
        self._cache: tuple[float, tuple] | None = None
        self._orders_cache: tuple[float, tuple] | None = None
        self._modal: _Modal | None | bool = False  # False: not looked at yet

    def _parts(self, omega: float) -> tuple:
        key = float(omega)
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        N, L = self.dofs, self.lin
        ks, H1 = self.orders, self.H + 1
        S = dynamic_stiffnesses(self.system, self.H, omega, orders=ks)
        dS = dynamic_stiffnesses(self.system, self.H, omega, derivative=True, orders=ks)
        F = np.zeros((len(ks), self.system.n), dtype=complex)
        F[ks == 1] = self.system.force
        Nr, Nc, Lr_, Lc = N[:, None], N[None, :], L[:, None], L[None, :]
        SNN, SNL, SLN, SLL = S[:, Nr, Nc], S[:, Nr, Lc], S[:, Lr_, Nc], S[:, Lr_, Lc]
        nv = len(N)
        Z = np.zeros((H1, nv, nv), dtype=complex)
        dZ = np.zeros((H1, nv, nv), dtype=complex)
        b = np.zeros((H1, nv), dtype=complex)
        db = np.zeros((H1, nv), dtype=complex)
        if len(L):
            rhs = np.concatenate([SLN, F[:, L, None]], axis=2)  # (K, nL, nv+1)
            sol = np.linalg.solve(SLL, rhs)
            Tk, gk = sol[:, :, :-1], sol[:, :, -1]
            if self.symmetric:
                U = np.transpose(Tk, (0, 2, 1))  # S_NL S_LL^-1 = (S_LL^-1 S_LN)^T
            else:
                U = np.transpose(np.linalg.solve(np.transpose(SLL, (0, 2, 1)),
                                                 np.transpose(SNL, (0, 2, 1))), (0, 2, 1))
            Z[ks] = SNN - SNL @ Tk
            b[ks] = F[:, N] - np.einsum("kij,kj->ki", SNL, gk)
            dSNN, dSNL, dSLN, dSLL = dS[:, Nr, Nc], dS[:, Nr, Lc], dS[:, Lr_, Nc], dS[:, Lr_, Lc]
            dZ[ks] = dSNN - dSNL @ Tk - U @ dSLN + U @ dSLL @ Tk
            db[ks] = -np.einsum("kij,kj->ki", dSNL, gk) + np.einsum("kij,kj->ki", U @ dSLL, gk)
            T = np.zeros((H1, len(L), nv), dtype=complex)
            g = np.zeros((H1, len(L)), dtype=complex)
            T[ks], g[ks] = Tk, gk
        else:
            T = g = None
            Z[ks], b[ks] = SNN, F[:, N]
            dZ[ks] = dS[:, N][:, :, N]
        dZ[0] = 0.0
        Lr = _real_blocks(Z)
        dLr = _real_blocks(dZ)
        parts = (Lr, dLr, _load_vector(b[1], self.nc), _load_vector(db[1], self.nc), T, g)
        self._cache = (key, parts)
        return parts

    def operator(self, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(L, dL/dOmega, b, db/dOmega) of the condensed residual L x - b."""
        Lr, dLr, b, db, _, _ = self._parts(omega)
        return Lr, dLr, b, db

    def operator_on_orders(self, omega: float
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(L, dL/dOmega, b, db/dOmega) on the coefficient rows of ``orders`` only (the mean,
        then the cos/sin pair of every order after 0; ``orders`` must start 0, 1), the rows
        and columns of :meth:`operator` that belong to them.

        With proportional damping (see :func:`modal_condensation`) the blocks are modal sums,
        O(n n_nl^2) per harmonic instead of a solve of the linear DOFs; otherwise they are
        those of :meth:`operator`.  Cached for the last frequency.
        """
        key = float(omega)
        if self._orders_cache is not None and self._orders_cache[0] == key:
            return self._orders_cache[1]
        if self._modal is False:
            self._modal = modal_condensation(self.system, self.dofs)
        ks = self.orders
        if ks[0] != 0 or len(ks) < 2 or ks[1] != 1:
            raise ValueError("operator_on_orders needs orders 0, 1, ...")
        if isinstance(self._modal, _Modal):
            Z, dZ, b1, db1 = self._modal.blocks(ks, omega, self.system.force)
        else:
            Lr, dLr, b, db, _, _ = self._parts(omega)
            rows = np.r_[0, np.stack([2 * ks[1:] - 1, 2 * ks[1:]], axis=1).reshape(-1)]
            u = (rows[:, None] * self.nv + np.arange(self.nv)).reshape(-1)
            out = (Lr[np.ix_(u, u)], dLr[np.ix_(u, u)], b[u], db[u])
            self._orders_cache = (key, out)
            return out
        nc = 2 * len(ks) - 1
        out = (_real_blocks(Z), _real_blocks(dZ), _load_vector(b1, nc), _load_vector(db1, nc))
        self._orders_cache = (key, out)
        return out

    def static_stiffness(self) -> np.ndarray:
        """The condensed static stiffness Z_0 (n_nl, n_nl) [N/m]."""
        return self._parts_static()

    def _parts_static(self) -> np.ndarray:
        N, L = self.dofs, self.lin
        K = self.system.K
        if not len(L):
            return K[np.ix_(N, N)]
        return K[np.ix_(N, N)] - K[np.ix_(N, L)] @ np.linalg.solve(K[np.ix_(L, L)], K[np.ix_(L, N)])

    def expand(self, x: np.ndarray, omega: float, load_factor: float = 1.0) -> np.ndarray:
        """Coefficients (nc, n) of all DOFs: q_L = S_LL^-1 (F_L - S_LN q_N) per harmonic
        (F times ``load_factor``)."""
        Xn = np.asarray(x, float).reshape(self.nc, self.nv)
        out = np.zeros((self.nc, self.system.n))
        out[:, self.dofs] = Xn
        if not len(self.lin):
            return out
        _, _, _, _, T, g = self._parts(omega)
        qn = np.empty((self.H + 1, self.nv), dtype=complex)
        qn[0] = Xn[0]
        qn[1:] = Xn[1::2] - 1j * Xn[2::2]
        ql = load_factor * g - np.einsum("kij,kj->ki", T, qn)
        out[0, self.lin] = ql[0].real
        out[1::2, self.lin] = ql[1:].real
        out[2::2, self.lin] = -ql[1:].imag
        return out

    def restrict(self, Q: np.ndarray) -> np.ndarray:
        """Unknowns (size,) from the coefficients (nc, n) of all DOFs."""
        return np.asarray(Q, float)[:, self.dofs].reshape(-1)
