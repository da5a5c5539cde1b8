"""Newton solution of the harmonic-balance equations at a fixed frequency."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import shooting
from .branch import Solution
from .residual import HarmonicProblem
from .system import System

__all__ = ["solve", "newton", "refined_newton", "NewtonResult", "DEFAULT_TOLERANCE"]

#: Default tolerance on ||R|| / ||F_ex|| (relative residual).
DEFAULT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class NewtonResult:
    x: np.ndarray
    converged: bool
    residual: float
    iterations: int


def newton(problem: HarmonicProblem, omega: float, x0: np.ndarray, *, tol: float = DEFAULT_TOLERANCE,
           max_iter: int = 40) -> NewtonResult:
    """Damped Newton iteration on R(X, omega) = 0 with the analytic Jacobian.

    The Jacobian is evaluated only at the accepted iterates; the line search's trials and the
    convergence test need the residual alone (:meth:`HarmonicProblem.residual`).  The
    iterates are those of evaluating both everywhere.

    Parameters
    ----------
    problem : HarmonicProblem
    omega : float
        Excitation frequency [rad/s].
    x0 : ndarray (size,)
        Initial coefficients.
    tol : float
        Convergence when ||R|| <= tol ||F_ex||.
    max_iter : int
        Iteration limit.
    """
    scale = max(float(np.linalg.norm(problem.fex)), 1e-300)
    x = np.array(x0, dtype=float)
    # exact friction: trials are residuals only (their Jacobian is dear and often thrown away);
    # smooth problems: the full step is nearly always accepted, so its Jacobian is kept
    full_trials = problem.coulomb is None
    J: np.ndarray | None = None
    if full_trials:
        R, J, _ = problem.evaluate(x, omega)
    else:
        R = problem.residual(x, omega)
    r = float(np.linalg.norm(R)) / scale
    for it in range(1, max_iter + 1):
        if r <= tol:
            return NewtonResult(x, True, r, it - 1)
        if J is None:  # residual() kept the friction state for this evaluation
            _, J, _ = problem.evaluate(x, omega)
        try:
            dx = np.linalg.solve(J, -R)
        except np.linalg.LinAlgError:
            dx = np.linalg.lstsq(J, -R, rcond=None)[0]
        step = 1.0
        for _ in range(8):  # backtracking on the residual norm
            xn = x + step * dx
            if full_trials:
                Rn, Jn, _ = problem.evaluate(xn, omega)
            else:
                Rn, Jn = problem.residual(xn, omega), None
            rn = float(np.linalg.norm(Rn)) / scale
            if rn < r or step < 0.02:
                break
            step *= 0.5
        x, R, r, J = xn, Rn, rn, Jn
    return NewtonResult(x, r <= tol, r, max_iter)


def refined_newton(problem: HarmonicProblem, omega: float, x0: np.ndarray, *,
                   tol: float = DEFAULT_TOLERANCE, max_iter: int = 40) -> NewtonResult:
    """:func:`newton`, started through a ladder of contact harmonics when H_c > H.

    The exact friction law's residual is only piecewise smooth, with more pieces the more
    harmonics are sampled, so a cold start at H_c ~ 100 rarely converges.  The ladder solves
    at H, 2H+1, 4H+3, ... < H_c (each started from the one before, the new harmonics zero) and
    then at H_c; every rung is a few iterations.  Without refinement it is :func:`newton`.
    """
    Hs, H = problem.solver_harmonics, problem.H
    if Hs <= H:
        return newton(problem, omega, x0, tol=tol, max_iter=max_iter)
    x, prev = x0, problem
    level = H
    while level < Hs:
        rung = HarmonicProblem(problem.system, H, None,
                               exact_describing_function=True,
                               condensation=problem.linear.condensed, contact_harmonics=level)
        rung.load_factor = problem.load_factor
        res = newton(rung, omega, rung.embed(prev, x), tol=tol, max_iter=max_iter)
        if res.converged:
            x, prev = res.x, rung
        level = 2 * level + 1
    return newton(problem, omega, problem.embed(prev, x), tol=tol, max_iter=max_iter)


def solve(system: System, omega: float, harmonics: int = 1, *, initial: np.ndarray | None = None,
          samples: int | None = None, tol: float = DEFAULT_TOLERANCE, max_iter: int = 40,
          stability: bool = False, exact_describing_function: bool = True,
          condensation: bool | None = None, contact_harmonics: int | None = None,
          method: str = "auto") -> Solution:
    """Periodic forced response at one frequency by harmonic balance.

    Parameters
    ----------
    system : System
    omega : float
        Excitation frequency Omega [rad/s], > 0.
    harmonics : int
        Number of harmonics H; 1 is the describing-function (single-term) method.
    initial : ndarray (2H+1, n) or None
        Initial coefficients; default: the linear response.
    samples : int or None
        AFT time samples per period.
    tol : float
        Relative residual tolerance ||R|| / ||F||.
    max_iter : int
        Newton iteration limit.
    stability : bool
        Also evaluate Hill stability.
    exact_describing_function : bool
        With ``harmonics=1`` use the closed-form describing functions (default) instead of
        the AFT (see :class:`HarmonicProblem`).
    condensation : bool or None
        Solve on the nonlinear DOFs only; ``None`` chooses automatically.
    contact_harmonics : int or None
        Harmonics H_c >= H solved for (on the nonlinear DOFs when condensed; odd ones only
        above H for an odd-symmetric system); ``None`` = H.  The result has H harmonics.
        Exact Coulomb friction in a mostly sticking contact needs many
        (:data:`sbcore.hbm.coulomb.CONVERGED_CONTACT_HARMONICS`, see docs/hbm.md).
    method : {"auto", "harmonic_balance", "shooting"}
        As in :func:`sbcore.hbm.iter_continuation`: ``"auto"`` solves a single exact Coulomb
        contact in a linear structure (default contact harmonics, no ``initial``/``samples``)
        exactly by :mod:`sbcore.hbm.shooting` (falling back to the harmonic balance if no
        orbit is found), everything else by the harmonic balance.

    Returns
    -------
    Solution
        ``converged`` is False (and ``residual`` tells by how much) when Newton failed.
    """
    cm = shooting.chosen_model(system, method, default_options=(
        initial is None and samples is None and condensation is not False
        and contact_harmonics is None))
    if cm is not None:
        try:
            orbit = shooting.solve_orbit(cm, omega, tol=10 * tol)
        except RuntimeError:  # an event sequence it cannot follow: the harmonic balance
            if method == "shooting":
                raise
        else:
            if orbit.converged or method == "shooting":
                Q = shooting.orbit_harmonics(cm, orbit, harmonics)
                st = orbit.stable if stability else None
                return Solution(float(omega), Q, orbit.converged, orbit.residual,
                                orbit.iterations, st)
    problem = HarmonicProblem(system, harmonics, samples,
                              exact_describing_function=exact_describing_function,
                              condensation=condensation, contact_harmonics=contact_harmonics)
    x0 = problem.linear_guess(omega) if initial is None else problem.restrict(initial)
    res = refined_newton(problem, omega, x0, tol=tol, max_iter=max_iter)
    Q = problem.expand(res.x, omega)
    stable = None
    if stability:
        from .stability import hill_stable

        full = problem.full_problem()
        stable = hill_stable(full, full.restrict(Q), omega)
    return Solution(float(omega), Q, res.converged, res.residual, res.iterations, stable)
