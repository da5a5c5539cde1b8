"""Fitting a model (baseline or extended) to a campaign with the GA fitting engine.

Every fit of the diagnosis uses the same residuals: log-magnitude and phase of every
point of every channel, divided by that channel's noise estimated from the data, with a
bounded calibration factor per channel profiled out (:mod:`.campaign`).  Their sum of
squares is therefore a chi-square, comparable across models.

The search is the fitting engine's: :class:`sbcore.fitting.GeneticSolver` over the
:class:`sbcore.fitting.ParameterLayout` of the free parameters (log coordinates for
positive parameters), seeded with start points, then the least-squares polish and the
covariance of :mod:`sbcore.fitting.polish`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..fitting.ga import GeneticSolver
from ..fitting.objective import ModelEvaluator, Objective
from ..fitting.polish import covariance, jacobian, polish
from ..fitting.spec import FitParameter, ParameterLayout, resolve_parameters
from ..model import Damper
from ..parameters import default_free_parameters
from .campaign import Campaign
from .effects.base import ExtraParameter

__all__ = [
    "FitOutcome",
    "fit_extended",
    "rows_of",
    "Cancelled",
    "baseline_parameters",
    "bic",
    "channel_blocks",
    "fit_model",
    "model_channels",
    "refit",
]


class Cancelled(Exception):
    """The diagnosis was cancelled by its caller."""


def bic(rss: float, n: int, p: int) -> float:
    """Bayesian information criterion ``N ln(RSS/N) + p ln N``.

    Parameters
    ----------
    rss : float
        Sum of squared noise-weighted residuals.
    n : int
        Number of real residuals.
    p : int
        Number of fitted parameters.
    """
    return float(n * np.log(max(rss, 1e-300) / n) + p * np.log(n))


@dataclass(frozen=True, eq=False)
class FitOutcome:
    """A fitted model and its statistics.

    Attributes
    ----------
    damper : Damper
        The fitted model.
    values : mapping str -> float
        Fitted parameters by name (free and tied).
    standard_errors : mapping str -> float
        One standard error per free parameter (same unit), ``inf`` if unidentified.
    layout : ParameterLayout
    z : ndarray (k,)
        Optimum in search coordinates.
    rss : float
        Sum of squared noise-weighted residuals (a chi-square).
    n : int
        Real residuals.
    p : int
        Fitted parameters (free coordinates plus any discrete structural choice).
    evaluations : int
        Model evaluations.
    time_s : float
        Wall time [s].
    evaluator : ModelEvaluator or None
        The fitted model's own evaluator when it has nonlinear elements (they are not
        part of ``damper``); ``None`` for a linear model.
    """

    damper: Damper
    values: Mapping[str, float]
    standard_errors: Mapping[str, float]
    layout: ParameterLayout
    z: np.ndarray
    rss: float
    n: int
    p: int
    evaluations: int
    time_s: float
    evaluator: ModelEvaluator | None = None

    @property
    def bic(self) -> float:
        return bic(self.rss, self.n, self.p)

    @property
    def reduced_chi2(self) -> float:
        """``RSS / (N - p)``: about 1 when the model explains the data within the noise."""
        return float(self.rss / max(self.n - self.p, 1))


def baseline_parameters(damper: Damper) -> tuple[FitParameter, ...]:
    """The default free set: every cable's bending stiffness and damping coefficient."""
    return tuple(FitParameter(n) for n in default_free_parameters(damper))


def model_channels(damper: Damper, campaign: Campaign, evaluator: ModelEvaluator
                   ) -> list[dict[str, np.ndarray]]:
    """Per recording, channel -> (n,) complex model response of one damper."""
    pop = [damper]
    out = evaluator([pop] * len(campaign.recordings), campaign.recordings)
    return [{k: v[0] for k, v in ch.items()} for ch in out]


def channel_blocks(model: Sequence[Mapping[str, np.ndarray]], campaign: Campaign
                   ) -> list[np.ndarray]:
    """Per channel entry, complex weighted residual (log-mag / sigma_m + i phase / sigma_p)."""
    out = []
    for c in campaign.channels:
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.log(model[c.recording][c.channel][c.rows] / c.data)
        z = np.where(np.isfinite(z), z, 1e3)
        out.append(z.real / c.sigma_magnitude + 1j * z.imag / c.sigma_phase_rad)
    return out


def _objective(layout: ParameterLayout, campaign: Campaign, evaluator: ModelEvaluator
               ) -> Objective:
    return Objective(layout, campaign.recordings, campaign.channels, "log", evaluator)


def _finish(layout: ParameterLayout, obj: Objective, z: np.ndarray, extra_p: int,
            evaluations: int, t0: float) -> FitOutcome:
    bounds = layout.search_bounds()

    def res(Z: np.ndarray) -> np.ndarray:
        return obj.weighted_log_residuals(layout.to_physical(np.atleast_2d(Z)))

    r0 = res(z[None])[0]
    rss = float(r0 @ r0)
    x = layout.to_physical(z)
    try:
        J = jacobian(res, z, bounds)
        cov = covariance(J, rss)
        se_z = cov.standard_errors
    except (np.linalg.LinAlgError, ValueError):
        se_z = np.full(z.size, np.inf)
    se = np.where(layout.log_mask, x * se_z, se_z)
    values = layout.labelled(x)
    return FitOutcome(
        damper=layout.damper_for(x, 0),
        values=values,
        standard_errors=dict(zip(layout.labels, map(float, se), strict=True)),
        layout=layout, z=np.asarray(z, dtype=float), rss=rss, n=int(r0.size),
        p=layout.size + extra_p, evaluations=evaluations + 1 + 2 * z.size,
        time_s=time.perf_counter() - t0,
    )


def fit_model(
    damper: Damper,
    free: Sequence[FitParameter],
    campaign: Campaign,
    evaluator: ModelEvaluator,
    *,
    starts: Sequence[Mapping[str, float]] = (),
    extra_p: int = 0,
    seed: int = 0,
    population: int = 20,
    generations: int = 15,
    polish_evaluations: int = 60,
    should_stop: Callable[[], bool] | None = None,
) -> FitOutcome:
    """Fit ``damper`` with parameters ``free`` to ``campaign``: GA, then polish.

    Parameters
    ----------
    damper : Damper
        Model at its start values (defines default bounds).
    free : sequence of FitParameter
        Free (and tied) parameters.
    campaign : Campaign
    evaluator : ModelEvaluator
        Usually :class:`~.campaign.CalibratedEvaluator`.
    starts : sequence of mapping name -> value
        Extra start points placed in the initial GA population (unspecified names take
        the model value).
    extra_p : int
        Structural parameters counted in BIC besides the free coordinates.
    seed : int
        GA random seed.
    population, generations : int
        GA size; ``generations=0`` skips the GA (polish from the start point only).
    polish_evaluations : int
        Residual evaluations allowed to the polish.
    should_stop : callable, optional
        Polled once per generation; true raises :class:`Cancelled`.

    Returns
    -------
    FitOutcome
    """
    t0 = time.perf_counter()
    layout = resolve_parameters(damper, list(free), campaign.labels)
    obj = _objective(layout, campaign, evaluator)
    bounds = layout.search_bounds()
    z0 = [layout.start()]
    for s in starts:
        x = layout.to_physical(layout.start()).copy()
        for i, c in enumerate(layout.coordinates):
            if c.name in s:
                x[i] = float(np.clip(s[c.name], c.lower, c.upper))
        z0.append(layout.to_search(x))
    z0a = np.array(z0)
    evaluations = 0

    def cost(Z: np.ndarray) -> np.ndarray:
        nonlocal evaluations
        if should_stop is not None and should_stop():
            raise Cancelled
        evaluations += Z.shape[0]
        return obj.cost(layout.to_physical(Z))

    if generations > 0:
        solver = GeneticSolver(cost, bounds, population=max(population, len(z0) + 2),
                               generations=generations, elitism=2, patience=6, tol=1e-4,
                               x0=z0a, rng=seed)
        for _ in solver:
            pass
        z = solver.result.x
    else:
        c0 = cost(z0a)
        z = z0a[int(np.argmin(c0))]

    def res(Z: np.ndarray) -> np.ndarray:
        nonlocal evaluations
        if should_stop is not None and should_stop():
            raise Cancelled
        Z = np.atleast_2d(Z)
        evaluations += Z.shape[0]
        return obj.weighted_log_residuals(layout.to_physical(Z))

    if polish_evaluations > 0:
        z = polish(res, z, bounds, max_evaluations=polish_evaluations, xtol=1e-8,
                   ftol=1e-8).z
    return _finish(layout, obj, z, extra_p, evaluations, t0)


def refit(outcome: FitOutcome, campaign: Campaign, evaluator: ModelEvaluator, *,
          polish_evaluations: int = 40) -> FitOutcome:
    """Polish ``outcome``'s parameters again on another (reduced) campaign."""
    t0 = time.perf_counter()
    layout = outcome.layout
    layout = ParameterLayout(layout.damper, campaign.labels, layout.coordinates, layout.ties)
    obj = _objective(layout, campaign, evaluator)

    def res(Z: np.ndarray) -> np.ndarray:
        return obj.weighted_log_residuals(layout.to_physical(np.atleast_2d(Z)))

    z = polish(res, outcome.z, layout.search_bounds(), max_evaluations=polish_evaluations,
               xtol=1e-8, ftol=1e-8).z
    return _finish(layout, obj, z, outcome.p - layout.size, polish_evaluations, t0)


def rows_of(campaign: Campaign) -> tuple[np.ndarray | None, ...]:
    """Per recording, the sorted union of the steps its channels use (None: unused)."""
    out: list[np.ndarray | None] = []
    for r in range(len(campaign.recordings)):
        rows = [c.rows for c in campaign.channels if c.recording == r and c.size]
        out.append(np.unique(np.concatenate(rows)) if rows else None)
    return tuple(out)


def fit_extended(
    damper: Damper,
    free: Sequence[FitParameter],
    extra: Sequence[ExtraParameter],
    make_evaluator: Callable[[np.ndarray, tuple[np.ndarray | None, ...]], ModelEvaluator],
    campaign: Campaign,
    *,
    starts: Sequence[Mapping[str, float]] = (),
    seed: int = 0,
    population: int = 8,
    generations: int = 2,
    polish_evaluations: int = 12,
    should_stop: Callable[[], bool] | None = None,
) -> FitOutcome:
    """Fit a model with nonlinear elements: damper parameters plus ``extra`` ones.

    The search vector is the damper layout's coordinates followed by the extra
    parameters (log coordinates when positive).  Each population is evaluated by
    ``make_evaluator(E, rows)`` (E the extra values of every member) through the fitting
    engine's :class:`~sbcore.fitting.Objective`, searched by its GA and polished.
    """
    t0 = time.perf_counter()
    layout = resolve_parameters(damper, list(free), campaign.labels)
    k = layout.size
    ex = list(extra)
    elog = np.array([e.log for e in ex], dtype=bool)
    rows = rows_of(campaign)

    def to_e(Ze: np.ndarray) -> np.ndarray:
        return np.where(elog, np.exp(np.where(elog, Ze, 0.0)), Ze)

    def from_e(E: np.ndarray) -> np.ndarray:
        return np.where(elog, np.log(np.where(elog, E, 1.0)), E)

    ebounds = np.array([[e.lower, e.upper] for e in ex], dtype=float)
    bounds = np.vstack([layout.search_bounds(), from_e(ebounds.T).T])
    evaluations = 0

    def objective(Z: np.ndarray) -> tuple[Objective, np.ndarray]:
        nonlocal evaluations
        if should_stop is not None and should_stop():
            raise Cancelled
        Z = np.atleast_2d(Z)
        evaluations += Z.shape[0]
        ev = make_evaluator(to_e(Z[:, k:]), rows)
        return _objective(layout, campaign, ev), layout.to_physical(Z[:, :k])

    def cost(Z: np.ndarray) -> np.ndarray:
        obj, X = objective(Z)
        return obj.cost(X)

    def res(Z: np.ndarray) -> np.ndarray:
        obj, X = objective(Z)
        return obj.weighted_log_residuals(X)

    z_start = np.concatenate([layout.start(), from_e(np.array([e.start for e in ex]))])
    z0 = [z_start]
    for s in starts:
        z = z_start.copy()
        x = layout.to_physical(z[:k])
        for i, c in enumerate(layout.coordinates):
            if c.name in s:
                x[i] = float(np.clip(s[c.name], c.lower, c.upper))
        z[:k] = layout.to_search(x)
        for j, e in enumerate(ex):
            if e.name in s:
                z[k + j] = from_e(np.array([np.clip(s[e.name], e.lower, e.upper)]))[0] \
                    if e.log else np.clip(s[e.name], e.lower, e.upper)
        z0.append(z)
    z0a = np.array(z0)
    if generations > 0:
        solver = GeneticSolver(cost, bounds, population=max(population, len(z0) + 2),
                               generations=generations, elitism=2, patience=3, tol=1e-3,
                               x0=z0a, rng=seed)
        for _ in solver:
            pass
        z = solver.result.x
    else:
        z = z0a[int(np.argmin(cost(z0a)))]
    if polish_evaluations > 0:
        z = polish(res, z, bounds, max_evaluations=polish_evaluations, xtol=1e-6, ftol=1e-6).z
    r0 = res(z[None])[0]
    rss = float(r0 @ r0)
    try:
        J = jacobian(res, z, bounds)
        se_z = covariance(J, rss).standard_errors
    except (np.linalg.LinAlgError, ValueError):
        se_z = np.full(z.size, np.inf)
    x = layout.to_physical(z[:k])
    e = to_e(z[k:])
    se = np.concatenate([np.where(layout.log_mask, x * se_z[:k], se_z[:k]),
                         np.where(elog, e * se_z[k:], se_z[k:])])
    values = dict(layout.labelled(x))
    values.update({p.name: float(v) for p, v in zip(ex, e, strict=True)})
    names = list(layout.labels) + [p.name for p in ex]
    return FitOutcome(
        damper=layout.damper_for(x, 0), values=values,
        standard_errors=dict(zip(names, map(float, se), strict=True)),
        layout=layout, z=z, rss=rss, n=int(r0.size), p=k + len(ex),
        evaluations=evaluations, time_s=time.perf_counter() - t0,
        evaluator=_FixedEvaluator(make_evaluator, e),
    )


class _FixedEvaluator:
    """The evaluator of one fitted nonlinear model, on whichever steps are asked."""

    name = "harmonic_balance"

    def __init__(self, make: Callable[[np.ndarray, tuple[np.ndarray | None, ...]],
                                      ModelEvaluator], e: np.ndarray) -> None:
        self._make, self._e = make, np.asarray(e, dtype=float)

    def __call__(self, dampers: Sequence[Sequence[Damper]], recordings: Sequence) -> list:
        rows = tuple(np.arange(r.frequency_hz.size) for r in recordings)
        E = np.repeat(self._e[None], len(dampers[0]), axis=0)
        return self._make(E, rows)(dampers, recordings)
