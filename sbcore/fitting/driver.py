"""Running a fit: genetic search, least-squares polish, covariance, result.

:class:`Fitter` is the iterable job (for the GUI's worker thread); :func:`fit` runs it
to the end; :func:`fit_iter` yields its progress and finally the :class:`FitResult`.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..model import Damper
from .ga import GeneticSolver
from .objective import (
    DEFAULT_NOISE,
    LinearEvaluator,
    ModelEvaluator,
    NoiseModel,
    Objective,
    ObjectiveKind,
    build_channels,
    recording_labels,
)
from .polish import covariance, jacobian, polish
from .result import FitProgress, FitResult
from .spec import FreeSpec, ParameterLayout, resolve_parameters

if TYPE_CHECKING:
    from ..recordings import SteppedSine

__all__ = ["FitOptions", "Fitter", "fit", "fit_iter", "make_evaluator"]


@dataclass(frozen=True)
class FitOptions:
    """Settings of the search.

    Parameters
    ----------
    population : int or None
        GA population; default ``clip(12 k, 30, 120)`` for k free coordinates.
    generations : int
        Maximum GA generations.
    patience : int
        GA generations without improvement before it stops early.
    elitism : int
        GA individuals carried over unchanged.
    polish : bool
        Run the least-squares polish after the GA.
    reweight : bool
        ``"log"`` objective: after a first polish, set each channel's weights to its
        residual RMS (an estimate of its noise) and polish again.
    max_polish_evaluations : int
        Residual evaluations allowed per polish.
    tol : float
        GA convergence: population cost spread ``std <= tol * |mean|`` or relative
        improvement below ``tol`` over ``patience`` generations (the polish refines).
    """

    population: int | None = None
    generations: int = 60
    patience: int = 12
    elitism: int = 2
    polish: bool = True
    reweight: bool = True
    max_polish_evaluations: int = 400
    tol: float = 1e-3


class _Cancelled(Exception):
    pass


def make_evaluator(model: str | ModelEvaluator) -> ModelEvaluator:
    """``"linear"`` (default), ``"harmonic_balance"`` or an evaluator instance."""
    if not isinstance(model, str):
        return model
    if model == "linear":
        return LinearEvaluator()
    if model in ("harmonic_balance", "nonlinear", "hbm"):
        try:
            from .nonlinear import HarmonicBalanceEvaluator
        except ImportError as exc:
            raise InputError(f"the harmonic-balance model is not available: {exc}") from None
        return HarmonicBalanceEvaluator()
    raise InputError(f"unknown model {model!r}; use 'linear' or 'harmonic_balance'")


def _seed(seed: int | None) -> int:
    if seed is None:
        return int(np.random.SeedSequence().entropy % (2**32))
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


class Fitter:
    """A fit as an iterable job: ``for progress in job: ...``; then ``job.result``.

    Parameters are those of :func:`fit`.  :meth:`stop` (thread-safe: it only sets a
    flag) ends the job at the next evaluation; :attr:`result` then holds the best
    parameters found so far, with ``cancelled=True``.
    """

    def __init__(
        self,
        damper: Damper,
        recordings: Sequence[SteppedSine],
        free: FreeSpec = None,
        *,
        per_recording: Sequence[str] = (),
        fixed: Mapping[str, float] | None = None,
        tied: Mapping[str, str] | None = None,
        objective: ObjectiveKind = "log",
        model: str | ModelEvaluator = "linear",
        channels: Sequence[str] | None = None,
        use_force: bool = True,
        frequency_range_hz: tuple[float, float] | None = None,
        noise: NoiseModel = DEFAULT_NOISE,
        seed: int | None = None,
        options: FitOptions = FitOptions(),
        callback: Callable[[FitProgress], object] | None = None,
    ) -> None:
        recordings = tuple(recordings)
        labels = recording_labels(recordings)
        self.layout: ParameterLayout = resolve_parameters(
            damper, free, labels, per_recording=per_recording, fixed=fixed, tied=tied
        )
        chans = build_channels(
            self.layout.damper, recordings, channels=channels, use_force=use_force,
            frequency_range_hz=frequency_range_hz, noise=noise,
        )
        if model == "linear" and damper.nonlinear:
            model = "harmonic_balance"  # the model carries nonlinear elements: solve them
        evaluator = make_evaluator(model)
        from .nonlinear import HarmonicBalanceEvaluator

        if isinstance(evaluator, HarmonicBalanceEvaluator) and evaluator.cancel is None:
            # cancel within one harmonic-balance sweep, not after a whole generation
            evaluator = dataclasses.replace(evaluator, cancel=lambda: self._stop)
        if self.layout.has_nonlinear and isinstance(evaluator, LinearEvaluator):
            raise InputError("nonlinear parameters need the harmonic-balance model "
                             "(model='harmonic_balance', sbcore fit --nonlinear)")
        self.objective = Objective(self.layout, recordings, chans, objective, evaluator)
        self.options = options
        self.seed = _seed(seed)
        self._callback = callback
        self._stop = False
        self._result: FitResult | None = None
        self._evaluations = 0
        self._best_z: np.ndarray = self.layout.start()
        self._best_cost = np.inf
        self._generation = 0
        self._history: list[float] = []
        self._t0 = 0.0

    # -- control -------------------------------------------------------------------
    def stop(self) -> None:
        """Cancel: the job ends soon and keeps the best parameters so far."""
        self._stop = True

    @property
    def result(self) -> FitResult:
        if self._result is None:
            raise RuntimeError("the fit has not finished; iterate it first")
        return self._result

    # -- evaluation wrappers (count, cancel) ----------------------------------------
    def _x(self, Z: np.ndarray) -> np.ndarray:
        return self.layout.to_physical(Z)

    def _cost(self, Z: np.ndarray) -> np.ndarray:
        self._evaluations += Z.shape[0]
        return self.objective.cost(self._x(Z))

    def _residual_fn(self, obj: Objective) -> Callable[[np.ndarray], np.ndarray]:
        def res(Z: np.ndarray) -> np.ndarray:
            if self._stop:
                raise _Cancelled
            Z = np.atleast_2d(Z)
            self._evaluations += Z.shape[0]
            r = obj.residuals(self._x(Z))
            c = np.mean(r * r, axis=1)
            j = int(np.argmin(c))
            if obj is self.objective and self.objective.kind == "log" and c[j] < self._best_cost:
                self._best_cost, self._best_z = float(c[j]), Z[j].copy()
            return r

        return res

    def _progress(self, stage: str) -> FitProgress:
        p = FitProgress(stage, self._generation, float(self._best_cost),
                        self.layout.labelled(self._x(self._best_z)), self._evaluations,
                        time.perf_counter() - self._t0)
        if self._callback is not None and self._callback(p):
            self._stop = True
        return p

    # -- the job ---------------------------------------------------------------------
    def __iter__(self) -> Iterator[FitProgress]:
        from .nonlinear import EvaluationCancelled

        self._t0 = time.perf_counter()
        k = self.layout.size
        o = self.options
        pop = o.population if o.population is not None else int(np.clip(12 * k, 30, 120))
        bounds = self.layout.search_bounds()
        solver = GeneticSolver(
            self._cost, bounds, population=pop, generations=o.generations,
            elitism=o.elitism, patience=o.patience, tol=o.tol, x0=self.layout.start(),
            rng=self.seed,
        )
        try:
            for g in solver:
                self._generation = g.generation
                self._best_z, self._best_cost = g.best_x, g.best_cost
                self._history.append(g.best_cost)
                yield self._progress("ga")
                if self._stop:
                    solver.stop()
        except EvaluationCancelled:
            pass  # cancelled inside a generation: the best of the last one is kept
        z = self._best_z
        obj = self.objective
        if o.polish and not self._stop:
            try:
                z = polish(self._residual_fn(obj), z, bounds,
                           max_evaluations=o.max_polish_evaluations).z
                self._best_z = z
                self._best_cost = float(obj.cost(self._x(z[None]))[0])
                self._evaluations += 1
                yield self._progress("polish")
                if obj.kind == "log" and o.reweight and not self._stop:
                    obj = obj.reweighted(self._x(z))
                    z = polish(self._residual_fn(obj), z, bounds,
                               max_evaluations=o.max_polish_evaluations).z
                    self._best_z = z
                    self._best_cost = float(self.objective.cost(self._x(z[None]))[0])
                    self._evaluations += 1
                    yield self._progress("polish")
            except (_Cancelled, EvaluationCancelled):
                z = self._best_z
        self._result = self._finish(z, obj)
        yield self._progress("done")

    def _finish(self, z: np.ndarray, obj: Objective) -> FitResult:
        layout = self.layout
        x = self._x(z)
        if self._stop and getattr(obj.evaluator, "cancel", None) is not None:
            return self._cancelled_result(x)
        # standard errors always from the weighted log residuals (reweighted at x)
        log_obj = obj if obj.kind == "log" else Objective(
            layout, obj.recordings, obj.channels, "log", obj.evaluator).reweighted(x)

        def res(Z: np.ndarray) -> np.ndarray:
            return log_obj.weighted_log_residuals(self._x(np.atleast_2d(Z)))

        r0 = res(z[None])[0]
        J = jacobian(res, z, layout.search_bounds())
        self._evaluations += 1 + 2 * z.size
        cov = covariance(J, float(r0 @ r0))
        se_phys = np.where(layout.log_mask, x * cov.standard_errors, cov.standard_errors)
        cost = float(self.objective.cost(x[None])[0])
        bad = getattr(self.objective.evaluator, "last_nonconverged", None)
        nonconverged = int(np.sum(bad)) if bad is not None and np.size(bad) else 0
        try:
            paper = float(Objective(layout, obj.recordings, obj.channels, "paper",
                                    obj.evaluator).cost(x[None])[0])
        except InputError:
            paper = float("nan")
        self._evaluations += 2
        rec_dampers = tuple(layout.damper_for(x, r) for r in range(len(layout.recording_labels)))
        return FitResult(
            parameters=layout.labelled(x),
            standard_errors=dict(zip(layout.labels, map(float, se_phys), strict=True)),
            correlation_names=layout.labels,
            correlations=cov.correlations,
            cost=cost,
            objective=self.objective.kind,
            model=self.objective.evaluator.name,
            paper_error=paper,
            evaluations=self._evaluations,
            generations=self._generation,
            time_s=time.perf_counter() - self._t0,
            seed=self.seed,
            cancelled=self._stop,
            damper=rec_dampers[0],
            recording_labels=layout.recording_labels,
            recording_dampers=rec_dampers,
            n_residuals=int(r0.size),
            residual_variance=cov.residual_variance,
            history=tuple(self._history),
            nonconverged_points=nonconverged,
        )

    def _cancelled_result(self, x: np.ndarray) -> FitResult:
        """A cancelled harmonic-balance fit ends now: its best parameters and cost, no
        standard errors (they would cost 2k + 1 more sweeps per recording, seconds, and
        the point is not an optimum) and no paper error."""
        layout = self.layout
        k = len(layout.labels)
        nan = float("nan")
        rec_dampers = tuple(layout.damper_for(x, r) for r in range(len(layout.recording_labels)))
        return FitResult(
            parameters=layout.labelled(x),
            standard_errors=dict.fromkeys(layout.labels, nan),
            correlation_names=layout.labels,
            correlations=np.full((k, k), nan),
            cost=float(self._best_cost),
            objective=self.objective.kind,
            model=self.objective.evaluator.name,
            paper_error=nan,
            evaluations=self._evaluations,
            generations=self._generation,
            time_s=time.perf_counter() - self._t0,
            seed=self.seed,
            cancelled=True,
            damper=rec_dampers[0],
            recording_labels=layout.recording_labels,
            recording_dampers=rec_dampers,
            n_residuals=0,
            residual_variance=nan,
            history=tuple(self._history),
            nonconverged_points=0,
        )


def fit_iter(
    damper: Damper, recordings: Sequence[SteppedSine], free: FreeSpec = None, **kwargs: object
) -> Iterator[FitProgress | FitResult]:
    """Yield :class:`FitProgress` items, then the :class:`FitResult` as the last item.

    Keyword arguments are those of :func:`fit`; a ``callback`` returning true cancels
    (the result then holds the best parameters so far).
    """
    job = Fitter(damper, recordings, free, **kwargs)  # type: ignore[arg-type]
    yield from job
    yield job.result


def fit(
    damper: Damper,
    recordings: Sequence[SteppedSine],
    free: FreeSpec = None,
    *,
    per_recording: Sequence[str] = (),
    fixed: Mapping[str, float] | None = None,
    tied: Mapping[str, str] | None = None,
    objective: ObjectiveKind = "log",
    model: str | ModelEvaluator = "linear",
    channels: Sequence[str] | None = None,
    use_force: bool = True,
    frequency_range_hz: tuple[float, float] | None = None,
    noise: NoiseModel = DEFAULT_NOISE,
    seed: int | None = None,
    population: int | None = None,
    generations: int | None = None,
    polish: bool = True,
    options: FitOptions | None = None,
    callback: Callable[[FitProgress], object] | None = None,
) -> FitResult:
    """Identify model parameters from stepped-sine recordings.

    Genetic search over the free parameters (whole population in one vectorised model
    evaluation per generation), then a least-squares polish and standard errors from
    the Jacobian.

    Parameters
    ----------
    damper : Damper
        The model; its values are the start point and define the default bounds.
    recordings : sequence of SteppedSine
        Fitted together.
    free : sequence of FitParameter or str, or mapping name -> (lower, upper), optional
        Default: every cable's bending stiffness (bounds value / 4 .. value * 4) and
        damping coefficient (``eta`` 1e-3..1, ``eta_i_rad_s`` 0.05..60 rad/s).
    per_recording : sequence of str
        Free parameters fitted once per recording.
    fixed : mapping name -> value, optional
        Parameters set and held.
    tied : mapping name -> other name, optional
        Parameters held equal to another.
    objective : {"log", "paper"}
        Weighted log-magnitude + phase least squares, or the paper's error.
    model : {"linear", "harmonic_balance"} or ModelEvaluator
    channels : sequence of str, optional
        Sensor names (and ``"force"``) to fit; default all recorded.
    use_force : bool
        Fit recorded force (impedance) channels.
    frequency_range_hz : (float, float), optional
        Fit only steps in this band [Hz].
    noise : NoiseModel
        Noise standard deviations (residual weights).
    seed : int, optional
        Random seed; ``None`` draws one (recorded in the result).
    population, generations : int, optional
        GA size and length (override ``options``).
    polish : bool
        Least-squares polish after the GA.
    options : FitOptions, optional
    callback : callable, optional
        ``callback(progress)``; a true return value cancels, keeping the best so far.

    Returns
    -------
    FitResult

    Raises
    ------
    InputError
        Unknown parameter or channel, bad bounds, no data.
    """
    opts = options or FitOptions()
    changes: dict[str, object] = {"polish": polish}
    if population is not None:
        changes["population"] = population
    if generations is not None:
        changes["generations"] = generations
    from dataclasses import replace

    opts = replace(opts, **changes)  # type: ignore[arg-type]
    job = Fitter(
        damper, recordings, free, per_recording=per_recording, fixed=fixed, tied=tied,
        objective=objective, model=model, channels=channels, use_force=use_force,
        frequency_range_hz=frequency_range_hz, noise=noise, seed=seed, options=opts,
        callback=callback,
    )
    for _ in job:
        pass
    return job.result
