"""Harmonic-balance sweeps of many systems of one structure, solved side by side.

The members of a genetic-algorithm population are systems that differ only in their
matrices, loads and element coefficients: the same number of DOFs, the same nonlinear DOFs,
the same element kinds and counts, the same harmonics.  Solved one after another, every
Newton evaluation of a member is a few dozen numpy calls on arrays of a handful of numbers,
so the interpreter's per-call cost, not arithmetic, sets the time.  Here the P members' Newton
iterations at one frequency run together: one evaluation computes the residuals and
Jacobians of all still-iterating members (their elements' forces by the very same
describing-function / AFT routines, over the members' elements at once; one batched linear
solve), so that cost is paid once per population instead of once per member.

Nothing about the answer changes.  Each member follows exactly the iteration of
:func:`sbcore.hbm.solve.newton` (Newton step, backtracking on the residual norm with the same
halvings and the same acceptance rule, the same tolerance and iteration limit) and the sweep
exactly the rule of :func:`sbcore.hbm.damper.nonlinear_frequency_response` (each frequency from
the previous frequency's solution, a failed point retried from the linear response, the
retry kept when it converged or has the smaller residual).  The linear parts are the members'
own :class:`~sbcore.hbm.residual.HarmonicProblem` operators.  The results equal the
one-by-one sweeps to round-off (the sums run in another order; tested to 1e-9 relative).

:func:`structure_key` tells which problems can be solved together; :func:`solve_sweeps`
solves a list of problems of one structure over one sweep.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .aft import cubic_forces, jenkins_forces, tanh_friction_forces
from .describing import describing_group_forces
from .residual import HarmonicProblem

__all__ = ["structure_key", "solve_sweeps", "SweepSolution", "SweepCancelled"]


class SweepCancelled(Exception):
    """:func:`solve_sweeps` stopped because its ``cancel`` callback returned true."""


def structure_key(problem: HarmonicProblem) -> tuple[object, ...]:
    """Problems with equal keys can be solved together by :func:`solve_sweeps`."""
    return (problem.n, problem.H, problem.solver_harmonics, problem.basis.samples,
            problem.closed_form,
            problem.linear.condensed, tuple(int(d) for d in problem.linear.dofs),
            tuple((g.kind, g.W.shape[0]) for g in problem.groups),
            None if problem.coulomb is None else problem.coulomb.W.shape[0])


@dataclass(frozen=True)
class SweepSolution:
    """Solutions of P problems over one sweep of n frequencies.

    Attributes
    ----------
    x : numpy.ndarray
        (P, n, size) unknowns of each member at each frequency.
    converged : numpy.ndarray
        (P, n) bool: Newton met the tolerance.
    residual : numpy.ndarray
        (P, n) relative residual ||R|| / ||F||.
    fundamental : numpy.ndarray
        (P, n, dofs) complex first-harmonic amplitudes of all DOFs (``expand``ed, at each
        frequency's load factor).
    """

    x: np.ndarray
    converged: np.ndarray
    residual: np.ndarray
    fundamental: np.ndarray


class _Stack:
    """The element data of P problems of one structure, stacked along a leading axis."""

    def __init__(self, problems: Sequence[HarmonicProblem]) -> None:
        p0 = problems[0]
        key = structure_key(p0)
        if any(structure_key(p) != key for p in problems[1:]):
            raise ValueError("problems of different structures cannot be solved together")
        if not p0.has_nonlinear:
            raise ValueError("the problems have no nonlinear element")
        if p0.solver_harmonics != p0.H or p0.size != p0.nc * p0.nv:
            raise ValueError("side-by-side sweeps solve the harmonics asked for only "
                             "(HarmonicProblem(..., contact_harmonics=0))")
        self.problems = tuple(problems)
        self.nc, self.nv, self.size = p0.nc, p0.nv, p0.size
        self.closed_form, self.basis = p0.closed_form, p0.basis
        self.groups = []
        for i, g in enumerate(p0.groups):
            W = np.stack([p.groups[i].W for p in problems])  # (P, m, nv)
            m, nv = W.shape[1], W.shape[2]
            WW = (W[:, :, :, None] * W[:, :, None, :]).reshape(len(problems), m, nv * nv)
            self.groups.append((g.kind, W, WW, np.stack([p.groups[i].p1 for p in problems]),
                                np.stack([p.groups[i].p2 for p in problems])))
        if p0.coulomb is not None:
            self.cW = np.stack([p.coulomb.W for p in problems])  # type: ignore[union-attr]
            self.cF = np.stack([p.coulomb.p1 for p in problems])  # type: ignore[union-attr]
            self.ceps = np.stack([p.coulomb.p2 for p in problems])  # type: ignore[union-attr]
            self.cB = np.stack([p._coulomb_projection for p in problems])
        self.coulomb = p0.coulomb is not None
        self.fex = np.stack([p._fex for p in problems])  # (P, nc n) at load factor 1
        self.H = p0.H
        self._linear_setup()

    def _linear_setup(self) -> None:
        ps = self.problems
        self.K = np.stack([p.system.K for p in ps])
        self.M = np.stack([p.system.M for p in ps])
        self.C = np.stack([p.system.C for p in ps])
        self.force = np.stack([p.system.force for p in ps])  # (P, n) complex
        self.condensed = bool(ps[0].linear.condensed)
        self.dofs = np.asarray(ps[0].linear.dofs, int)
        self.lin = np.asarray(ps[0].linear.lin, int) if self.condensed else np.zeros(0, int)

    def operators(self, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray | None,
                                               np.ndarray | None]:
        """Every member's linear operator L (P, size, size) and load b (P, size) at omega,
        and for the condensed form the first harmonic's T = S_LL^-1 S_LN (P, nL, nv) and
        g = S_LL^-1 F_L (P, nL) that recover the linear DOFs.

        The same operations as the members' own :class:`~sbcore.hbm.linear.FullLinear` /
        :class:`~sbcore.hbm.linear.CondensedLinear` (so the same numbers), on stacks.
        """
        H, ps = self.H, self.problems
        k = np.arange(H + 1, dtype=float)
        w = k * omega
        S = (self.K[:, None] - (w * w)[None, :, None, None] * self.M[:, None]
             + 1j * (w[None, :, None, None] * self.C[:, None]))  # (P, H+1, n, n)
        for i, p in enumerate(ps):
            D = p.system.D
            if D is None:
                continue
            if callable(D):
                for kk in range(1, H + 1):
                    S[i, kk] += 1j * np.sign(w[kk]) * p.system.hysteretic(abs(w[kk]))
            else:
                S[i, 1:] += 1j * np.sign(w[1:])[:, None, None] * D
        P, nc = len(ps), self.nc
        if not self.condensed:
            load = np.zeros((P, nc, self.force.shape[1]))
            load[:, 1] = self.force.real
            load[:, 2] = -self.force.imag
            return _real_blocks_stack(S), load.reshape(P, -1), None, None
        N, L = self.dofs, self.lin
        F = np.zeros((P, H + 1, S.shape[-1]), dtype=complex)
        F[:, 1] = self.force
        Nr, Nc, Lr_, Lc = N[:, None], N[None, :], L[:, None], L[None, :]
        SNN, SNL = S[:, :, Nr, Nc], S[:, :, Nr, Lc]
        if len(L):
            SLN, SLL = S[:, :, Lr_, Nc], S[:, :, Lr_, Lc]
            rhs = np.concatenate([SLN, F[:, :, L, None]], axis=3)
            sol = np.linalg.solve(SLL, rhs)
            T, g = sol[..., :-1], sol[..., -1]
            Z = SNN - SNL @ T
            b = F[:, :, N] - np.einsum("pkij,pkj->pki", SNL, g)
            T1, g1 = T[:, 1], g[:, 1]
        else:
            Z, b = SNN, F[:, :, N]
            T1, g1 = np.zeros((P, 0, self.nv), complex), np.zeros((P, 0), complex)
        load = np.zeros((P, nc, self.nv))
        load[:, 1] = b[:, 1].real
        load[:, 2] = -b[:, 1].imag
        return _real_blocks_stack(Z), load.reshape(P, -1), T1, g1

    def fundamental(self, X: np.ndarray, T1: np.ndarray | None, g1: np.ndarray | None,
                    load_factor: float) -> np.ndarray:
        """First-harmonic complex amplitudes (P, n) of all DOFs from the unknowns (P, size)."""
        P = X.shape[0]
        Xn = X.reshape(P, self.nc, self.nv)
        qn = Xn[:, 1] - 1j * Xn[:, 2]
        if not self.condensed:
            return qn
        out = np.zeros((P, self.force.shape[1]), dtype=complex)
        out[:, self.dofs] = qn
        if len(self.lin):
            out[:, self.lin] = load_factor * g1 - np.einsum("pij,pj->pi", T1, qn)
        return out

    def _forces(self, kind: str, a: np.ndarray, omega: float, p1: np.ndarray,
                p2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.closed_form:
            gf = describing_group_forces(kind, a, omega, p1, p2)
        elif kind == "cubic":
            gf = cubic_forces(self.basis, a, p1)
        elif kind == "friction":
            gf = tanh_friction_forces(self.basis, a, omega, p1, p2)
        else:
            gf = jenkins_forces(self.basis, a, p1, p2)
        return gf.F, gf.dF_da

    def evaluate(self, X: np.ndarray, idx: np.ndarray, L: np.ndarray, b: np.ndarray,
                 load_factor: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
        """Residuals (k, size) and Jacobians (k, size, size) of members ``idx`` at ``X``.

        The same terms, in the same order, as :meth:`HarmonicProblem.evaluate`.
        """
        k, nc, nv, size = len(idx), self.nc, self.nv, self.size
        whole = k == len(self.problems)  # idx is every member, in order
        Lk = L if whole else L[idx]
        R = (Lk @ X[:, :, None])[:, :, 0] - load_factor * b[idx]
        J = Lk.copy()
        Q = X.reshape(k, nc, nv)
        if self.groups:
            F = np.zeros((k, nc, nv))
            Jn = np.zeros((k, size, size))
            for kind, W, WW, p1, p2 in self.groups:
                Wk = W if whole else W[idx]  # (k, m, nv)
                m = Wk.shape[1]
                a = (Q @ Wk.transpose(0, 2, 1)).transpose(1, 0, 2).reshape(nc, k * m)
                Fg, dF = self._forces(kind, a, omega, p1[idx].reshape(-1), p2[idx].reshape(-1))
                F += Fg.reshape(nc, k, m).transpose(1, 0, 2) @ Wk
                Jg = dF.reshape(k, m, nc * nc).transpose(0, 2, 1) @ (WW if whole else WW[idx])
                Jn += Jg.reshape(k, nc, nc, nv, nv).transpose(0, 1, 3, 2, 4).reshape(k, size, size)
            R += F.reshape(k, size)
            J += Jn
        if self.coulomb:
            self._add_coulomb(Q, idx, R, J, omega)
        return R, J

    def _add_coulomb(self, Q: np.ndarray, idx: np.ndarray, R: np.ndarray, J: np.ndarray,
                     omega: float) -> None:
        """The dynamic-Lagrangian friction of :meth:`HarmonicProblem._add_coulomb`, batched."""
        k, nc, nv, size = len(idx), self.nc, self.nv, self.size
        W, B, eps, Fs = self.cW[idx], self.cB[idx], self.ceps[idx], self.cF[idx]
        m = W.shape[1]
        lam_u = -(R.reshape(k, nc, nv) @ B.transpose(0, 2, 1))
        Y = Q @ W.transpose(0, 2, 1) + lam_u / eps[:, None, :]
        a = Y.transpose(1, 0, 2).reshape(nc, k * m)
        F, dF = self._forces("jenkins", a, omega, eps.reshape(-1), Fs.reshape(-1))
        R += (F.reshape(nc, k, m).transpose(1, 0, 2) @ W).reshape(k, size)
        BJ = np.einsum("kmi,khip->kmhp", B, J.reshape(k, nc, nv, size))  # (k, m, nc, size)
        dY = -BJ / eps[:, :, None, None]
        eye = np.eye(nc)
        dY += (eye[None, None, :, :, None] * W[:, :, None, None, :]).reshape(k, m, nc, size)
        G = dF.reshape(k, m, nc, nc) @ dY
        J += np.einsum("kmi,kmhs->khis", W, G).reshape(k, size, size)


def _real_blocks_stack(Z: np.ndarray) -> np.ndarray:
    """:func:`sbcore.hbm.linear._real_blocks` of a stack Z (P, H+1, m, m): (P, nc m, nc m)."""
    P, H, m = Z.shape[0], Z.shape[1] - 1, Z.shape[2]
    nc = 2 * H + 1
    S = np.zeros((P, nc, m, nc, m))
    S[:, 0, :, 0, :] = Z[:, 0].real
    if H:
        c = np.arange(1, 2 * H, 2)
        A, B = Z[:, 1:].real, Z[:, 1:].imag
        S[:, c, :, c, :] = A.transpose(1, 0, 2, 3)
        S[:, c + 1, :, c + 1, :] = A.transpose(1, 0, 2, 3)
        S[:, c, :, c + 1, :] = B.transpose(1, 0, 2, 3)
        S[:, c + 1, :, c, :] = -B.transpose(1, 0, 2, 3)
    return S.reshape(P, nc * m, nc * m)


def _norms(R: np.ndarray) -> np.ndarray:
    """Euclidean norms of the rows of R, each exactly as ``numpy.linalg.norm`` of the row."""
    return np.sqrt((R[:, None, :] @ R[:, :, None])[:, 0, 0])


def _newton_step(J: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Newton steps -J^-1 R of a stack; a singular member by least squares (as newton())."""
    try:
        return np.linalg.solve(J, -R[..., None])[..., 0]
    except np.linalg.LinAlgError:
        out = np.empty_like(R)
        for i in range(R.shape[0]):
            try:
                out[i] = np.linalg.solve(J[i], -R[i])
            except np.linalg.LinAlgError:
                out[i] = np.linalg.lstsq(J[i], -R[i], rcond=None)[0]
        return out


def _newton(stack: _Stack, omega: float, X0: np.ndarray, idx: np.ndarray, L: np.ndarray,
            b: np.ndarray, load_factor: float, tol: float, max_iter: int
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`sbcore.hbm.solve.newton` of members ``idx`` side by side.

    Returns the solutions (k, size), converged flags (k,) and relative residuals (k,).
    """
    fex = stack.fex[idx] * load_factor
    scale = np.maximum(_norms(fex), 1e-300)
    x = np.array(X0, dtype=float)
    R, J = stack.evaluate(x, idx, L, b, load_factor, omega)
    r = _norms(R) / scale
    active = np.ones(len(idx), dtype=bool)
    for _ in range(max_iter):
        active &= ~(r <= tol)
        act = np.nonzero(active)[0]
        if act.size == 0:
            break
        dx = _newton_step(J[act], R[act])
        step = np.ones(act.size)
        xn, Rn, Jn, rn = x[act].copy(), R[act].copy(), J[act].copy(), r[act].copy()
        searching = np.arange(act.size)
        for _ in range(8):  # backtracking on the residual norm
            xs = x[act[searching]] + step[searching, None] * dx[searching]
            Rs, Js = stack.evaluate(xs, idx[act[searching]], L, b, load_factor, omega)
            rs = _norms(Rs) / scale[act[searching]]
            xn[searching], Rn[searching], Jn[searching], rn[searching] = xs, Rs, Js, rs
            stop = (rs < r[act[searching]]) | (step[searching] < 0.02)
            step[searching[~stop]] *= 0.5
            searching = searching[~stop]
            if searching.size == 0:
                break
        x[act], R[act], J[act], r[act] = xn, Rn, Jn, rn
    return x, r <= tol, r


def solve_sweeps(problems: Sequence[HarmonicProblem], omega: np.ndarray,
                 load_factors: np.ndarray, *, tol: float, max_iter: int,
                 cancel: Callable[[], bool] | None = None) -> SweepSolution:
    """Solve P problems of one structure over one sweep, side by side.

    Parameters
    ----------
    problems : sequence of HarmonicProblem
        Of one :func:`structure_key`, each with a nonlinear element.  Their ``load_factor``
        is left at the last frequency's value.
    omega : numpy.ndarray
        (n,) excitation frequencies [rad/s] in sweep order.
    load_factors : numpy.ndarray
        (n,) load factor (base acceleration amplitude) at each frequency.
    tol, max_iter
        Newton tolerance on ||R|| / ||F|| and iteration limit per frequency.
    cancel : callable, optional
        Polled before each frequency; true raises :class:`SweepCancelled`.

    Returns
    -------
    SweepSolution
        Member by member what :func:`sbcore.hbm.damper.nonlinear_frequency_response` solves.
    """
    stack = _Stack(problems)
    P, n = len(problems), len(omega)
    xs = np.zeros((P, n, stack.size))
    conv = np.zeros((P, n), dtype=bool)
    resid = np.zeros((P, n))
    q1 = np.zeros((P, n, problems[0].n), dtype=complex)
    every = np.arange(P)
    x = None
    for j in range(n):
        if cancel is not None and cancel():
            raise SweepCancelled
        w, lf = float(omega[j]), float(load_factors[j])
        for p in problems:
            p.load_factor = lf
        L, b, T1, g1 = stack.operators(w)
        if x is None:
            start = np.stack([p.linear_guess(w) for p in problems])
            xj, cj, rj = _newton(stack, w, start, every, L, b, lf, tol, max_iter)
        else:
            xj, cj, rj = _newton(stack, w, x, every, L, b, lf, tol, max_iter)
            bad = np.nonzero(~cj)[0]
            if bad.size:
                lin = np.stack([problems[i].linear_guess(w) for i in bad])
                xa, ca, ra = _newton(stack, w, lin, bad, L, b, lf, tol, max_iter)
                take = ca | (ra < rj[bad])
                xj[bad[take]], cj[bad[take]], rj[bad[take]] = xa[take], ca[take], ra[take]
        x = xj
        xs[:, j], conv[:, j], resid[:, j] = xj, cj, rj
        q1[:, j] = stack.fundamental(xj, T1, g1, lf)
    return SweepSolution(xs, conv, resid, q1)
