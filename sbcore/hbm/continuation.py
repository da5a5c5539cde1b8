"""Pseudo-arc-length continuation of the forced response in the excitation frequency.

The path y(s) = (X(s), Omega(s)) is followed with a tangent predictor and a Newton corrector
on the extended system

    R(X, Omega) = 0,   t . (y - y_pred) = 0,

in scaled variables (X / x_scale, Omega / omega_scale), so that turning points (jumps of the
response) are passed in either sweep direction.  The step length adapts to the corrector's
iteration count and to the turn of the tangent.  :func:`iter_continuation` is a generator of
:class:`~sbcore.hbm.branch.Solution` points (stop it whenever you like);
:func:`continuation` collects it into a :class:`~sbcore.hbm.branch.Branch`.

When the corrector fails even at the minimum step, the failed point is yielded with
``converged=False`` and the path is resumed by a fixed-frequency solve a little further on.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from .branch import Branch, Solution
from .residual import HarmonicProblem
from .shooting import chosen_model, iter_shooting_continuation
from .solve import DEFAULT_TOLERANCE, newton, refined_newton
from .stability import hill_stable
from .system import System

__all__ = ["iter_continuation", "continuation", "collect", "TARGET_TURN_DEG", "PATH_CONTACT_HARMONICS"]

#: Step halvings of the corrector's line search.
_BACKTRACK = 4

#: Contact harmonics of the path when more are asked for (each point is then refined at its
#: frequency): the exact friction law's residual is smoother at fewer harmonics, so the
#: arc-length steps are longer and cheaper.
PATH_CONTACT_HARMONICS = 15

#: Default target turn of the tangent per continuation step [deg].
TARGET_TURN_DEG = 8.0


def _x_scale(system: System, problem: HarmonicProblem, w0: float, w1: float) -> float:
    ws = np.linspace(min(w0, w1), max(w0, w1), 201)
    amp = max(float(np.max(np.abs(system.linear_response(w)))) for w in ws)
    return amp if amp > 0 else 1.0


def iter_continuation(system: System, omega_start: float, omega_end: float, harmonics: int = 1, *,
                      samples: int | None = None, step: float = 0.05, max_step: float = 0.25,
                      min_step: float = 1e-5, max_points: int = 2000, tol: float = DEFAULT_TOLERANCE,
                      stability: bool = True, initial: np.ndarray | None = None,
                      x_scale: float | None = None,
                      exact_describing_function: bool = True,
                      condensation: bool | None = None,
                      contact_harmonics: int | None = None,
                      max_turn_deg: float = TARGET_TURN_DEG,
                      method: str = "auto") -> Iterator[Solution]:
    """Yield solution points along the forced-response path from omega_start to omega_end.

    Parameters
    ----------
    system : System
    omega_start, omega_end : float
        Sweep limits [rad/s]; ``omega_end < omega_start`` sweeps downwards.
    harmonics : int
        Number of harmonics H (1 = describing function).
    samples : int or None
        AFT time samples per period.
    step, max_step, min_step : float
        Initial, largest and smallest arc-length step in scaled units: the frequency is scaled
        by |omega_end - omega_start| and the coefficients by ``x_scale``, so a step of 0.05 is
        about 5 % of the sweep on a flat stretch.
    max_points : int
        Safety limit on the number of points.
    tol : float
        Relative residual tolerance ||R|| / ||F||.
    stability : bool
        Evaluate Hill stability at every point.
    initial : ndarray (2H+1, n) or None
        Initial guess at omega_start (default: linear response).
    x_scale : float or None
        Scale of the coefficients; default the peak linear response amplitude over the sweep.
    exact_describing_function : bool
        With ``harmonics=1`` use the closed-form describing functions (default) instead of
        the AFT (see :class:`sbcore.hbm.HarmonicProblem`).
    condensation : bool or None
        Solve on the nonlinear DOFs only; ``None`` chooses automatically.
    contact_harmonics : int or None
        Harmonics H_c >= H solved for (on the nonlinear DOFs when condensed; odd ones only
        above H for an odd-symmetric system); ``None`` = H.  The result has H harmonics.
        Exact Coulomb friction in a mostly sticking contact needs many
        (:data:`sbcore.hbm.coulomb.CONVERGED_CONTACT_HARMONICS`, see docs/hbm.md).
    max_turn_deg : float
        Target turn of the tangent per step [deg]: the step adapts to the path's curvature
        so that every step turns the tangent by about this much (and never by more than
        twice that), which puts the points where the curve bends.
    method : {"auto", "harmonic_balance", "shooting"}
        ``"auto"``: a linear structure with a single exact Coulomb contact and nothing else
        nonlinear (:func:`sbcore.hbm.shooting.applicable`), solved with the default contact
        harmonics, goes to the exact event-driven shooting of :mod:`sbcore.hbm.shooting`
        (no harmonic truncation; the result reports the first H harmonics of the exact
        orbit, and where it cannot find an orbit the harmonic balance takes over from the
        last point); everything else to the harmonic balance.  ``samples``, ``initial``,
        ``x_scale``, an explicit ``contact_harmonics`` or ``condensation=False`` also choose
        the harmonic balance.

    Yields
    ------
    Solution
        In path order; the last point is at ``omega_end`` unless the path turned back for good
        or ``max_points`` was reached.
    """
    cm = chosen_model(system, method, default_options=(
        samples is None and initial is None and x_scale is None and condensation is not False
        and contact_harmonics is None))
    if cm is not None:
        last = None
        try:
            for sol in iter_shooting_continuation(
                    system, omega_start, omega_end, harmonics, step=min(step, max_step),
                    max_step=max_step, min_step=max(min_step, 1e-3), max_points=max_points,
                    max_turn_deg=max_turn_deg, stability=stability, tol=10 * tol, model=cm):
                last = sol
                yield sol
            return
        except RuntimeError:
            if method == "shooting":
                raise
        # the harmonic balance takes over from the last exact point
        if last is not None:
            omega_start, initial = last.omega, last.coefficients
    target = HarmonicProblem(system, harmonics, samples,
                             exact_describing_function=exact_describing_function,
                             condensation=condensation, contact_harmonics=contact_harmonics)
    # many contact harmonics: follow the path at fewer (smoother, cheaper) and refine each point
    path_h = min(target.solver_harmonics, max(target.H, PATH_CONTACT_HARMONICS))
    if path_h < target.solver_harmonics:
        problem = HarmonicProblem(system, harmonics, None,
                                  exact_describing_function=exact_describing_function,
                                  condensation=target.linear.condensed, contact_harmonics=path_h)
    else:
        problem = target
    direction = 1.0 if omega_end >= omega_start else -1.0
    xs = _x_scale(system, problem, omega_start, omega_end) if x_scale is None else float(x_scale)
    ws = abs(omega_end - omega_start) or abs(omega_start) or 1.0
    size = problem.size
    fnorm = max(float(np.linalg.norm(problem.fex)), 1e-300)
    full = target.full_problem() if stability else None
    cos_max = np.cos(np.radians(2.0 * max_turn_deg))
    # step control sees the result's harmonics and the frequency only: the contact harmonics
    # above H (exact friction) ripple along the path without changing the curve
    shown = np.r_[np.arange(problem.output_size), size] if problem.output_size < size else None

    def seen(v: np.ndarray) -> np.ndarray:
        return v if shown is None else v[shown]

    def cos_turn(a: np.ndarray, b: np.ndarray) -> float:
        a, b = seen(a), seen(b)
        return float(np.clip(a @ b / max(np.linalg.norm(a) * np.linalg.norm(b), 1e-300), -1.0, 1.0))

    # refinement of a path point: through one intermediate rung (2 path_h + 1 harmonics),
    # which halves the iterations at H_c against a direct start
    rungs = [target]
    if target is not problem and 2 * path_h + 1 < target.solver_harmonics:
        rung = HarmonicProblem(system, harmonics, None, condensation=target.linear.condensed,
                               contact_harmonics=2 * path_h + 1)
        rungs.insert(0, rung)

    def point(x: np.ndarray, w: float, ok: bool, r: float, it: int) -> Solution:
        if target is not problem and ok:
            prev, xr, count = problem, x, 0
            for p in rungs:
                res = newton(p, w, p.embed(prev, xr), tol=tol)
                count += res.iterations
                if res.converged:
                    prev, xr = p, res.x
            if prev is not target:
                res = refined_newton(target, w, target.embed(problem, x), tol=tol)
            Q, ok, r, it = target.expand(res.x, w), res.converged, res.residual, it + count
        else:
            Q = problem.expand(x, w)
        st = hill_stable(full, full.restrict(Q), w) if (stability and ok) else (False if stability else None)
        return Solution(float(w), Q, ok, r, it, st)

    def bordered(J: np.ndarray, dw: np.ndarray, row: np.ndarray) -> np.ndarray:
        return np.vstack([np.hstack([J * xs, (dw * ws)[:, None]]), row[None, :]])

    def tangent_from(J: np.ndarray, dw: np.ndarray, prev: np.ndarray) -> np.ndarray:
        b = np.zeros(size + 1)
        b[-1] = 1.0
        A = bordered(J, dw, prev)
        try:
            t = np.linalg.solve(A, b)
        except np.linalg.LinAlgError:
            t = np.linalg.lstsq(A, b, rcond=None)[0]
        t /= np.linalg.norm(t)
        return t if t @ prev >= 0 else -t

    def tangent(x: np.ndarray, w: float, prev: np.ndarray) -> np.ndarray:
        _, J, dw = problem.evaluate(x, w)
        return tangent_from(J, dw, prev)

    # exact friction: the corrector's trials are residuals only (their Jacobian is dear and
    # often thrown away); smooth problems: the full step is nearly always accepted, so its
    # Jacobian is kept
    full_trials = problem.coulomb is None

    def corrector(yp: np.ndarray, t: np.ndarray, max_iter: int = 10):
        """Newton on R = 0, t.(y - yp) = 0 with backtracking on the residual norm (the exact
        friction law's residual is only piecewise smooth; the trials are residuals only, the
        Jacobian is evaluated at the accepted iterates); returns
        (y, ok, r, iterations, J, dR/dOmega)."""
        y = yp.copy()
        x, w = y[:-1] * xs, y[-1] * ws
        J: np.ndarray | None = None
        if full_trials:
            R, J, dw = problem.evaluate(x, w)
        else:
            R = problem.residual(x, w)
        r = float(np.linalg.norm(R)) / fnorm
        g = t @ (y - yp)
        for it in range(1, max_iter + 1):
            if J is None:  # the Jacobian of an accepted iterate (residual() kept the friction state)
                _, J, dw = problem.evaluate(y[:-1] * xs, y[-1] * ws)
            if r <= tol and abs(g) < 1e-10:
                return y, True, r, it - 1, J, dw
            try:
                dy = np.linalg.solve(bordered(J, dw, t), -np.concatenate([R, [g]]))
            except np.linalg.LinAlgError:
                return y, False, r, it, J, dw
            merit = np.hypot(r, abs(g))
            lam = 1.0
            for _ in range(_BACKTRACK):
                yn = y + lam * dy
                if not np.all(np.isfinite(yn)):
                    return yp, False, np.inf, it, None, None
                if full_trials:
                    Rn, Jn, dwn = problem.evaluate(yn[:-1] * xs, yn[-1] * ws)
                else:
                    Rn, Jn, dwn = problem.residual(yn[:-1] * xs, yn[-1] * ws), None, None
                rn = float(np.linalg.norm(Rn)) / fnorm
                gn = t @ (yn - yp)
                if np.hypot(rn, abs(gn)) < merit or lam < 0.1:
                    break
                lam *= 0.5
            y, R, r, g, J, dw = yn, Rn, rn, gn, Jn, dwn
        if r <= tol and abs(g) < 1e-10:
            if J is None:
                _, J, dw = problem.evaluate(y[:-1] * xs, y[-1] * ws)
            return y, True, r, max_iter, J, dw
        return y, False, r, max_iter, None, None

    # starting point
    x0 = problem.linear_guess(omega_start) if initial is None else problem.restrict(initial)
    res = refined_newton(problem, omega_start, x0, tol=tol)
    yield point(res.x, omega_start, res.converged, res.residual, res.iterations)
    y = np.concatenate([res.x / xs, [omega_start / ws]])
    prev = np.zeros(size + 1)
    prev[-1] = direction
    t = tangent(res.x, omega_start, prev)
    ds = step
    count = 1
    w_end_s = omega_end / ws
    while count < max_points:
        yp = y + ds * t
        yn, ok, r, it, J, dw = corrector(yp, t)
        if ok and ds > min_step and np.linalg.norm(seen(yn - yp)) > 0.5 * ds:
            ok = False  # the corrector wandered off (possibly to another branch)
        if ok:
            tn = tangent_from(J, dw, t)
            turn = cos_turn(tn, t)
            if turn < cos_max and ds > min_step:
                ds = max(ds * 0.5, min_step)  # tangent turned too fast: retry shorter
                continue
        else:
            if ds > min_step:
                ds = max(ds * 0.5, min_step)
                continue
            # give up on arc length here: report the failure and restart a little further on
            count += 1
            yield point(yn[:-1] * xs, yn[-1] * ws, False, r, it)
            w_next = y[-1] * ws + direction * 0.01 * ws
            if direction * (w_next - omega_end) > 0:
                return
            res = newton(problem, w_next, y[:-1] * xs, tol=tol)
            count += 1
            yield point(res.x, w_next, res.converged, res.residual, res.iterations)
            y = np.concatenate([res.x / xs, [w_next / ws]])
            prev = np.zeros(size + 1)
            prev[-1] = direction
            t = tangent(res.x, w_next, prev)
            ds = step
            continue
        # passed the end frequency? finish exactly at omega_end
        if direction * (yn[-1] - w_end_s) >= 0:
            frac = (w_end_s - y[-1]) / (yn[-1] - y[-1]) if yn[-1] != y[-1] else 1.0
            xg = (y[:-1] + frac * (yn[:-1] - y[:-1])) * xs
            res = newton(problem, omega_end, xg, tol=tol)
            yield point(res.x, omega_end, res.converged, res.residual, res.iterations)
            return
        count += 1
        yield point(yn[:-1] * xs, yn[-1] * ws, True, r, it)
        y, t = yn, tn
        ds = min(max(ds * _step_factor(turn, it, max_turn_deg), min_step), max_step)


def _step_factor(cos_turn: float, iterations: int, target_deg: float) -> float:
    """Next step / this step from the tangent's turn (curvature) and the corrector's effort.

    The turn angle of a step of length ds on a path of curvature kappa is ~ kappa ds, so
    target/turn rescales the step to turn by ``target_deg``; more than 4 corrector iterations
    shortens it, 1 or fewer allows growth.  The factor is kept within [0.5, 2].
    """
    angle = float(np.degrees(np.arccos(np.clip(cos_turn, -1.0, 1.0))))
    f = target_deg / max(angle, 1e-3)
    if iterations > 4:
        f = min(f, 0.7)
    elif iterations > 2:
        f = min(f, 1.2)
    return float(np.clip(f, 0.5, 2.0))


def collect(points: Iterator[Solution] | list[Solution]) -> Branch:
    """Assemble solution points into a :class:`Branch`."""
    pts = list(points)
    if not pts:
        raise ValueError("no points to collect")
    return Branch(
        omega=np.array([p.omega for p in pts]),
        coefficients=np.array([p.coefficients for p in pts]),
        converged=np.array([p.converged for p in pts], dtype=bool),
        stable=np.array([True if p.stable is None else p.stable for p in pts], dtype=bool),
        residual=np.array([p.residual for p in pts]),
    )


def continuation(system: System, omega_start: float, omega_end: float, harmonics: int = 1,
                 **options: object) -> Branch:
    """Forced response along the solution path from omega_start to omega_end [rad/s].

    Follows turning points in either sweep direction; ``harmonics=1`` is the seed paper's
    describing-function method, more harmonics use AFT.  Keyword options are those of
    :func:`iter_continuation`.

    Returns
    -------
    Branch
        Points in path order with per-point ``converged`` and Hill ``stable`` flags.
    """
    return collect(iter_continuation(system, omega_start, omega_end, harmonics, **options))
