"""The diagnosis' fits: a campaign, a model and its free parameters -> :func:`solve`.

Every fit of the diagnosis is a :class:`sbcore.fitting.Problem` over the campaign's
channels, weighted by their estimated noise, with a bounded calibration factor per
channel profiled out, solved by the one fitting engine (:func:`sbcore.fitting.solve`).
Its sum of squared weighted residuals is a chi-square, comparable across models.  This
module only says *which* problem and with which search settings; it has no engine.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..fitting.linearised import EquivalentLinear, freeze
from ..fitting.problem import HarmonicBalance, Problem
from ..fitting.result import FitResult
from ..fitting.solve import FitOptions, solve
from ..fitting.spec import FitParameter, ParameterLayout, is_nonlinear_name, resolve_parameters
from ..model import Damper
from .campaign import Campaign

__all__ = ["Cancelled", "FittedModel", "chi2", "fit", "problem_of", "refit"]

#: the model kinds of a diagnosis fit: linear (None), harmonic balance, or its
#: linearisation at frozen amplitudes (screening)
ModelKind = HarmonicBalance | EquivalentLinear | None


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
class FittedModel:
    """A fit of the diagnosis and the chi-square it is judged by.

    Attributes
    ----------
    result : FitResult
        The engine's result (the fitted model carries any nonlinear elements found).
    problem : Problem
        The problem it was fitted on.
    rss : float
        Sum of squared noise-weighted residuals (a chi-square) over ``n`` residuals.
    n : int
        Real residuals.
    p : int
        Fitted parameters (free coordinates plus any discrete structural choice).
    """

    result: FitResult
    problem: Problem
    rss: float
    n: int
    p: int

    @property
    def damper(self) -> Damper:
        return self.result.damper

    @property
    def values(self) -> Mapping[str, float]:
        return self.result.parameters

    @property
    def standard_errors(self) -> Mapping[str, float]:
        return self.result.standard_errors

    @property
    def time_s(self) -> float:
        return self.result.time_s

    @property
    def evaluations(self) -> int:
        return self.result.evaluations

    @property
    def bic(self) -> float:
        return bic(self.rss, self.n, self.p)

    @property
    def reduced_chi2(self) -> float:
        """``RSS / (N - p)``: about 1 when the model explains the data within the noise."""
        return float(self.rss / max(self.n - self.p, 1))

    def curves(self, campaign: Campaign) -> list[dict[str, np.ndarray]]:
        """Per recording, channel -> (n,) the fitted model's response at every step of
        ``campaign``'s channels."""
        return on_campaign(self.problem, campaign).curves(self._x)

    def blocks(self, campaign: Campaign) -> list[np.ndarray]:
        """Per channel of ``campaign``, the weighted complex residual of this model."""
        return on_campaign(self.problem, campaign).residual_blocks(self._x)

    def curves_and_blocks(self, campaign: Campaign
                          ) -> tuple[list[dict[str, np.ndarray]], list[np.ndarray]]:
        """:meth:`curves` and :meth:`blocks` from one model evaluation (a harmonic-balance
        model costs a set of sweeps per evaluation)."""
        problem = on_campaign(self.problem, campaign)
        model = problem.model_channels(self._x[None])
        blocks = [b[0] for b in problem.blocks_of(model)]
        return [{k: v[0] for k, v in ch.items()} for ch in model], blocks

    @property
    def _x(self) -> np.ndarray:
        assert self.result.z is not None
        return self.problem.layout.to_physical(self.result.z)

    @property
    def screening(self) -> bool:
        """Fitted against an equivalent linearisation (a screening fit, not a decision)."""
        return isinstance(self.problem.harmonic_balance, EquivalentLinear)

    def linearised(self, campaign: Campaign) -> EquivalentLinear:
        """This harmonic-balance model's equivalent linearisation on ``campaign``'s steps
        (one set of sweeps)."""
        return freeze(on_campaign(self.problem, campaign), self._x)

    def as_model(self, model: ModelKind) -> FittedModel:
        """The same parameters evaluated by another model kind (``model``)."""
        return replace(self, problem=replace(self.problem, harmonic_balance=model))

    @property
    def fitted_values(self) -> dict[str, float]:
        """Every fitted value by parameter name, the fixed nonlinear ones included."""
        return {**dict(self.problem.layout.nonlinear_fixed), **dict(self.values)}

    def nonlinear_fixed(self) -> FittedModel:
        """The same fit with its nonlinear parameters fixed at their values (for a fit
        against a linearisation: with them free, it could reshape the frozen describing
        functions in ways the harmonic balance cannot follow)."""
        damper = self.problem.layout.damper
        return self._fixed(lambda name: is_nonlinear_name(damper, name))

    def only_free(self, names: Collection[str]) -> FittedModel:
        """The same fit with every parameter but ``names`` fixed at its value."""
        return self._fixed(lambda name: name not in names)

    def _fixed(self, fixed: Callable[[str], bool]) -> FittedModel:
        """The same fit with the parameters named ``fixed`` held at their values."""
        layout = self.problem.layout
        x = self._x
        params: list[FitParameter] = []
        free_x: list[float] = []
        for c, v in zip(layout.coordinates, x, strict=True):
            if c.recording is not None:
                raise ValueError("per-recording parameters are not frozen here")
            if fixed(c.name):
                params.append(FitParameter(c.name, free=False, value=float(v)))
            else:
                params.append(FitParameter(c.name, c.lower, c.upper, value=float(v),
                                           scale=c.scale))
                free_x.append(float(v))
        params += [FitParameter(n, free=False, value=v) for n, v in layout.nonlinear_fixed]
        params += [FitParameter(n, tied_to=t, ratio=r) for n, t, r in layout.ties]
        new = resolve_parameters(layout.damper, params, layout.recording_labels)
        z = new.to_search(np.asarray(free_x))
        return replace(self, problem=replace(self.problem, layout=new),
                       result=replace(self.result, z=z, layout=new))

    def with_chi2(self, rss: float, n: int) -> FittedModel:
        """The same fit judged on other data (``rss`` over ``n`` residuals)."""
        return replace(self, rss=float(rss), n=int(n))


def chi2(blocks: Sequence[np.ndarray], masks: Sequence[np.ndarray] | None = None) -> float:
    """Sum of squared weighted residuals of per-channel blocks (optionally masked)."""
    if masks is None:
        return float(sum(np.sum(np.abs(b) ** 2) for b in blocks))
    return float(sum(np.sum(np.abs(b[m]) ** 2) for b, m in zip(blocks, masks, strict=True)))


def problem_of(layout: ParameterLayout, campaign: Campaign,
               harmonic_balance: ModelKind, calibration: bool) -> Problem:
    """The diagnosis' problem of ``layout`` on ``campaign``."""
    return Problem(layout, campaign.recordings, campaign.channels, "log", harmonic_balance,
                   calibration, campaign.noise)


def on_campaign(problem: Problem, campaign: Campaign) -> Problem:
    """``problem`` (its layout, model and calibration) on another campaign's channels."""
    layout = problem.layout
    if layout.recording_labels != campaign.labels:
        layout = replace(layout, recording_labels=campaign.labels)
    return Problem(layout, campaign.recordings, campaign.channels, "log",
                   problem.harmonic_balance, problem.calibration, campaign.noise)


def fit(
    damper: Damper,
    free: Sequence[FitParameter],
    campaign: Campaign,
    *,
    harmonic_balance: ModelKind = None,
    calibration: bool = True,
    starts: Sequence[Mapping[str, float]] = (),
    extra_p: int = 0,
    seed: int = 0,
    options: FitOptions,
    cancel: threading.Event,
) -> FittedModel:
    """Fit ``damper`` with parameters ``free`` to ``campaign`` (GA, polish, covariance).

    Raises
    ------
    Cancelled
        ``cancel`` was set during the fit.
    """
    layout = resolve_parameters(damper, list(free), campaign.labels)
    problem = problem_of(layout, campaign, harmonic_balance, calibration)
    result = solve(problem, starts, options, seed=seed, cancel=cancel).run()
    if cancel.is_set():
        raise Cancelled
    return FittedModel(result, problem, result.rss, problem.n_residuals,
                       layout.size + extra_p)


def refit(model: FittedModel, campaign: Campaign, *, polish_evaluations: int = 40,
          standard_errors: bool = False, cancel: threading.Event) -> FittedModel:
    """Polish ``model``'s parameters again on another (reduced) campaign (or, with the
    same campaign and another model kind, a confirmation refit)."""
    problem = on_campaign(model.problem, campaign)
    assert model.result.z is not None
    options = FitOptions(generations=0, reweight=False, max_polish_evaluations=polish_evaluations,
                         polish_tol=1e-8, standard_errors=standard_errors, paper_error=False)
    result = solve(problem, model.result.z[None], options, seed=model.result.seed,
                   cancel=cancel).run()
    if cancel.is_set():
        raise Cancelled
    return FittedModel(result, problem, result.rss, problem.n_residuals,
                       model.p)
