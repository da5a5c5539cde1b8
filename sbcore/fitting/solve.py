"""The one fitting engine: genetic search, least-squares polish, covariance.

``solve(problem, starts, options)`` returns an iterable job: iterating it runs the
search and yields a :class:`~sbcore.fitting.result.FitProgress` per GA generation and
per polish stage; its :attr:`Solve.result` is then the
:class:`~sbcore.fitting.result.FitResult`.  :meth:`Solve.stop` (thread-safe: it only
sets a flag) ends the job at the next model evaluation and keeps the best parameters
found so far (``cancelled=True``).  Every fit of the project — ``sbcore fit``, the GUI
fit, each step of the diagnosis — runs here.

Stages
------
1. **Genetic search** (:class:`~sbcore.fitting.ga.GeneticSolver`) over the layout's
   search box, the whole population evaluated in one residual call per generation, the
   start points placed into the initial population (``generations=0`` skips it: the best
   start point is polished).
2. **Polish**: :func:`~sbcore.fitting.polish.polish` (trust-region least squares) of the
   residuals.  With ``reweight`` (``"log"`` objective) the weights are then set to each
   channel's residual RMS at the optimum and the polish repeated.
3. **Covariance** from the Jacobian of the (re)weighted log residuals
   (:func:`~sbcore.fitting.polish.covariance`), mapped to the parameters' units.

Identification honesty
----------------------
A free coordinate that ends within :data:`AT_BOUND_REL` of its search box's width from a
bound is *at bound*: it is listed in :attr:`FitResult.at_bound` and its standard error is
NaN (the curvature there does not measure its uncertainty).  With no residual degree of
freedom (as many real residuals as free coordinates, or fewer) no standard error is
given.  The result counts data points per free coordinate and warns below
:data:`MIN_POINTS_PER_PARAMETER`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .ga import GeneticSolver
from .nonlinear import EvaluationCancelled
from .polish import covariance, jacobian, polish
from .problem import Problem
from .result import FitProgress, FitResult

__all__ = [
    "AT_BOUND_REL",
    "MIN_POINTS_PER_PARAMETER",
    "FitOptions",
    "Solve",
    "check_seed",
    "solve",
]

#: a coordinate this close to a bound (fraction of its search width) is "at bound"
AT_BOUND_REL = 1e-6
#: fewer data points (complex steps of all channels) per free coordinate than this make
#: the standard errors unreliable: the result says so in its warnings
MIN_POINTS_PER_PARAMETER = 5.0


@dataclass(frozen=True)
class FitOptions:
    """Settings of the search.

    Parameters
    ----------
    population : int or None
        GA population; default ``clip(12 k, 30, 120)`` for k free coordinates (at least
        two more than the start points).
    generations : int
        Maximum GA generations; 0 skips the GA (the best start point is polished).
    patience : int
        GA generations without improvement before it stops early.
    elitism : int
        GA individuals carried over unchanged.
    tol : float
        GA convergence: population cost spread ``std <= tol * |mean|`` or relative
        improvement below ``tol`` over ``patience`` generations (the polish refines).
    polish : bool
        Run the least-squares polish after the GA.
    reweight : bool
        ``"log"`` objective: after a first polish, set each channel's weights to its
        residual RMS (an estimate of its noise) and polish again.
    max_polish_evaluations : int
        Residual evaluations allowed per polish.
    polish_tol : float
        ``xtol`` and ``ftol`` of the polish.
    standard_errors : bool
        Compute the covariance (2 k extra evaluations).
    paper_error : bool
        Compute the paper's error at the result (one extra evaluation).
    """

    population: int | None = None
    generations: int = 60
    patience: int = 12
    elitism: int = 2
    tol: float = 1e-3
    polish: bool = True
    reweight: bool = True
    max_polish_evaluations: int = 400
    polish_tol: float = 1e-10
    standard_errors: bool = True
    paper_error: bool = True


class _Cancelled(Exception):
    pass


def check_seed(seed: int | None) -> int:
    """``seed`` as a non-negative int; ``None`` draws one."""
    if seed is None:
        entropy = np.random.SeedSequence().entropy
        assert isinstance(entropy, int)
        return entropy % (2**32)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


Starts = Sequence[Mapping[str, float]] | np.ndarray


class Solve:
    """A fit of ``problem`` as an iterable job (see :func:`solve`)."""

    def __init__(self, problem: Problem, starts: Starts = (),
                 options: FitOptions = FitOptions(), *, seed: int | None = 0,
                 cancel: threading.Event | None = None) -> None:
        self.problem = problem
        self.options = options
        self.seed = check_seed(seed)
        layout = problem.layout
        if isinstance(starts, np.ndarray):
            self._z0 = np.atleast_2d(np.asarray(starts, dtype=float))
        else:
            self._z0 = layout.start_points(starts)
        self._bounds = layout.search_bounds()
        self._stop = cancel if cancel is not None else threading.Event()
        self._result: FitResult | None = None
        self._evaluations = 0
        self._best_z = self._z0[0].copy()
        self._best_cost = np.inf
        self._generation = 0
        self._history: list[float] = []
        self._t0 = 0.0

    # -- control -------------------------------------------------------------------
    def stop(self) -> None:
        """Cancel: the job ends soon and keeps the best parameters so far."""
        self._stop.set()

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    @property
    def result(self) -> FitResult:
        if self._result is None:
            raise RuntimeError("the fit has not finished; iterate it first")
        return self._result

    def run(self) -> FitResult:
        """Iterate to the end; the result."""
        for _ in self:
            pass
        return self.result

    # -- evaluations (counted, cancellable) --------------------------------------------
    def _x(self, Z: np.ndarray) -> np.ndarray:
        return self.problem.layout.to_physical(Z)

    def _cost(self, Z: np.ndarray) -> np.ndarray:
        if self.stopped:
            raise _Cancelled
        self._evaluations += Z.shape[0]
        return self.problem.cost(self._x(Z), self._stop.is_set)

    def _residual_fn(self, problem: Problem, track: bool):
        def res(Z: np.ndarray) -> np.ndarray:
            if self.stopped:
                raise _Cancelled
            Z = np.atleast_2d(Z)
            self._evaluations += Z.shape[0]
            r = problem.residuals(self._x(Z), self._stop.is_set).values
            if track:
                c = np.mean(r * r, axis=1)
                j = int(np.argmin(c))
                if c[j] < self._best_cost:
                    self._best_cost, self._best_z = float(c[j]), Z[j].copy()
            return r

        return res

    def _progress(self, stage: str) -> FitProgress:
        return FitProgress(stage, self._generation, float(self._best_cost),
                           self.problem.layout.labelled(self._x(self._best_z)),
                           self._evaluations, time.perf_counter() - self._t0)

    # -- the job ---------------------------------------------------------------------
    def __iter__(self) -> Iterator[FitProgress]:
        self._t0 = time.perf_counter()
        o = self.options
        problem = self.problem
        k = problem.layout.size
        if o.generations > 0:
            pop = o.population if o.population is not None else int(np.clip(12 * k, 30, 120))
            solver = GeneticSolver(
                self._cost, self._bounds, population=max(pop, len(self._z0) + 2),
                generations=o.generations, elitism=o.elitism, patience=o.patience, tol=o.tol,
                x0=self._z0, rng=self.seed)
            try:
                for g in solver:
                    self._generation = g.generation
                    self._best_z, self._best_cost = g.best_x, g.best_cost
                    self._history.append(g.best_cost)
                    yield self._progress("ga")
                    if self.stopped:
                        solver.stop()
            except (_Cancelled, EvaluationCancelled):
                try:
                    self._best_z, self._best_cost = solver.result.x, solver.result.cost
                except RuntimeError:
                    pass  # cancelled before the initial population: keep the start
        elif not self.stopped:
            try:
                c0 = self._cost(self._z0)
                j = int(np.argmin(c0))
                self._best_z, self._best_cost = self._z0[j].copy(), float(c0[j])
            except (_Cancelled, EvaluationCancelled):
                pass  # cancelled while the starts were evaluated: keep the first start
        z = self._best_z
        weighted = problem
        if o.polish and not self.stopped:
            track = problem.objective == "log"
            try:
                z = polish(self._residual_fn(problem, track), z, self._bounds,
                           max_evaluations=o.max_polish_evaluations, xtol=o.polish_tol,
                           ftol=o.polish_tol).z
                self._best_z = z
                yield self._progress("polish")
                if problem.objective == "log" and o.reweight and not self.stopped:
                    weighted = problem.reweighted(self._x(z))
                    self._evaluations += 1
                    z = polish(self._residual_fn(weighted, False), z, self._bounds,
                               max_evaluations=o.max_polish_evaluations, xtol=o.polish_tol,
                               ftol=o.polish_tol).z
                    self._best_z = z
                    yield self._progress("polish")
            except (_Cancelled, EvaluationCancelled):
                z = self._best_z
                weighted = problem
        self._result = self._finish(z, weighted)
        self._best_cost = self._result.cost
        yield self._progress("done")

    def _finish(self, z: np.ndarray, weighted: Problem) -> FitResult:
        problem, layout, o = self.problem, self.problem.layout, self.options
        x = self._x(z)
        if self.stopped and problem.harmonic_balance is not None:
            return self._cancelled(z)
        se_problem = weighted if weighted.objective == "log" else \
            Problem(layout, problem.recordings, problem.channels, "log",
                    problem.harmonic_balance, problem.calibration).reweighted(x)
        r = se_problem.residuals(x[None])
        self._evaluations += 1
        r0 = r.values[0]
        rss_se = float(r0 @ r0)
        n = int(r0.size)
        own = r if se_problem is problem else problem.residuals(x[None])
        if own is not r:
            self._evaluations += 1
        v = own.values[0]
        cost = float(np.mean(v * v)) if problem.objective == "log" else \
            float(np.mean(v * v - 1e-12))
        rss = float(v @ v) if problem.objective == "log" else rss_se
        nonfinite, nonconverged = int(own.nonfinite[0]), int(own.nonconverged[0])
        lo, hi = self._bounds[:, 0], self._bounds[:, 1]
        near = AT_BOUND_REL * (hi - lo)
        at_bound = tuple(lab for lab, zi, a, b, d in zip(layout.labels, z, lo, hi, near,
                                                         strict=True)
                         if zi - a <= d or b - zi <= d)
        k = layout.size
        se = np.full(k, np.nan)
        corr = np.eye(k)
        s2 = float("nan")
        if o.standard_errors and n > k:
            def res(Z: np.ndarray) -> np.ndarray:
                return se_problem.residuals(self._x(np.atleast_2d(Z))).values

            try:
                J = jacobian(res, z, self._bounds)
                self._evaluations += 2 * k
                cov = covariance(J, rss_se)
                se = layout.physical_errors(x, cov.standard_errors)
                corr, s2 = cov.correlations, cov.residual_variance
            except (np.linalg.LinAlgError, ValueError):
                se = np.full(k, np.inf)
        se = np.where([lab in at_bound for lab in layout.labels], np.nan, se)
        points = problem.n_residuals / 2
        per = points / max(k, 1)
        warnings: list[str] = []
        if per < MIN_POINTS_PER_PARAMETER:
            warnings.append(
                f"too little data: {points:.0f} data point(s) for {k} free parameter(s) "
                f"({per:.1f} per parameter, fewer than {MIN_POINTS_PER_PARAMETER:g}); the "
                "parameters are not reliably identified")
        for lab in at_bound:
            warnings.append(f"{lab} is at a bound of its search range: not identified")
        if nonconverged:
            warnings.append(f"{nonconverged} step(s) of the harmonic balance did not converge "
                            "at the result (penalised in the fit)")
        paper = float("nan")
        if o.paper_error:
            paper = cost if problem.objective == "paper" else problem.paper_cost(x)
            self._evaluations += 1
        n_rec = len(layout.recording_labels)
        rec_dampers = tuple(problem.model_for(x, i) for i in range(n_rec))
        return FitResult(
            parameters=layout.labelled(x),
            standard_errors=dict(zip(layout.labels, map(float, se), strict=True)),
            correlation_names=layout.labels,
            correlations=corr,
            cost=cost,
            objective=problem.objective,
            model=problem.model_name,
            paper_error=paper,
            evaluations=self._evaluations,
            generations=self._generation,
            time_s=time.perf_counter() - self._t0,
            seed=self.seed,
            cancelled=self.stopped,
            damper=rec_dampers[0],
            recording_labels=layout.recording_labels,
            recording_dampers=rec_dampers,
            n_residuals=n,
            residual_variance=s2,
            history=tuple(self._history),
            nonconverged_points=nonconverged,
            nonfinite_residuals=nonfinite,
            rss=rss,
            at_bound=at_bound,
            points_per_parameter=float(per),
            warnings=tuple(warnings),
            layout=layout,
            z=np.asarray(z, dtype=float).copy(),
        )


    def _cancelled(self, z: np.ndarray) -> FitResult:
        """A cancelled harmonic-balance fit ends now: its best parameters and cost, no
        standard errors (2k + 1 more sweeps per recording, seconds, at a point that is not
        an optimum) and no paper error."""
        layout, problem = self.problem.layout, self.problem
        x = self._x(z)
        k = layout.size
        nan = float("nan")
        rec = tuple(problem.model_for(x, i) for i in range(len(layout.recording_labels)))
        return FitResult(
            parameters=layout.labelled(x), standard_errors=dict.fromkeys(layout.labels, nan),
            correlation_names=layout.labels, correlations=np.full((k, k), nan),
            cost=float(self._best_cost), objective=problem.objective,
            model=problem.model_name, paper_error=nan, evaluations=self._evaluations,
            generations=self._generation, time_s=time.perf_counter() - self._t0,
            seed=self.seed, cancelled=True, damper=rec[0],
            recording_labels=layout.recording_labels, recording_dampers=rec,
            history=tuple(self._history), layout=layout,
            z=np.asarray(z, dtype=float).copy(),
            warnings=("cancelled: the best parameters so far, not an optimum",))


def solve(problem: Problem, starts: Starts = (), options: FitOptions = FitOptions(), *,
          seed: int | None = 0, cancel: threading.Event | None = None) -> Solve:
    """The fit of ``problem``: an iterable job yielding progress, then ``.result``.

    Parameters
    ----------
    problem : Problem
    starts : sequence of mapping name -> value, or ndarray
        Start points placed into the GA's initial population besides the layout's own
        start (names not given keep their start value); an array (m, k) of search
        coordinates is used as the start points themselves.
    options : FitOptions
    seed : int or None
        Seed of the GA; ``None`` draws one (recorded in the result).
    cancel : threading.Event, optional
        A cancel flag shared with the caller (several fits of one job); set, the fit
        ends at its next model evaluation.  Default: the job's own (:meth:`Solve.stop`).

    Returns
    -------
    Solve
        ``for progress in job: ...`` then ``job.result``; or ``job.run()``.
    """
    return Solve(problem, starts, options, seed=seed, cancel=cancel)
