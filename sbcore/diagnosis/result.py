"""The outcome of a diagnosis (written by :mod:`.report`)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..model import Damper
from . import report
from .campaign import Campaign
from .decide import CandidateResult, Decision
from .evidence import Localisation
from .fits import FittedModel
from .unexplained import UnexplainedRegion

__all__ = ["Diagnosis", "Step"]


@dataclass(frozen=True, eq=False)
class Step:
    """One step of the model building: the effect adopted on top of the model so far.

    Attributes
    ----------
    candidate : CandidateResult
        The adopted extension (its fit has every earlier effect's parameters free too;
        ``delta_bic`` is against the model before this step).
    number : int
        1 for the first step.
    error_before, error_after : float
        Fit error (:func:`~.evidence.fit_error`) of the model before and after the step.
    reduced_chi2_before : float
    candidates : tuple of CandidateResult
        Everything tried at this step.
    decision : Decision
    localisation : Localisation
        Where the model before this step missed the data.
    model : Damper
        The model after this step (nonlinear elements included).
    curves : tuple of mapping
        Per recording, channel -> its complex response per unit base acceleration.
    """

    candidate: CandidateResult
    number: int
    error_before: float
    error_after: float
    reduced_chi2_before: float
    candidates: tuple[CandidateResult, ...]
    decision: Decision
    localisation: Localisation
    model: Damper
    curves: tuple[Mapping[str, np.ndarray], ...]

    @property
    def effect(self) -> str:
        return self.candidate.effect

    @property
    def delta_bic(self) -> float:
        return self.candidate.delta_bic


@dataclass(frozen=True, eq=False)
class Diagnosis:
    """The outcome of a diagnosis.

    Attributes
    ----------
    verdict : str
        The first adopted effect's id; ``"none"`` when the baseline explains every
        recording within its noise; ``"unexplained"`` when it does not and no catalogue
        effect (alone or with others) removes the difference.
    baseline : FittedModel
        The model fitted with its default free parameters.
    baseline_error : float
        Its fit error (:func:`~.evidence.fit_error`).
    candidates : tuple of CandidateResult
        Every extension tried, in the order tried (all steps).
    best : CandidateResult or None
        The first step's adopted extension (``None`` when nothing was adopted).
    decision : Decision
        The first step's decision.
    localisation : Localisation
        Where the baseline misses the data.
    campaign : Campaign
    explanation : str
        Plain words for the engineer.
    baseline_curves, best_curves : tuple of mapping
        Per recording, channel -> complex model response per unit base acceleration;
        ``best_curves`` of the final model (every adopted effect), the baseline's when
        nothing was adopted.
    timings_s : mapping str -> float
        Wall time per stage [s].
    seed : int
    cancelled : bool
    steps : tuple of Step
        The model building, in the order the effects were adopted.
    unexplained : tuple of UnexplainedRegion
        Where the final model still misses the data beyond their noise.
    headline : str
        The finding in a test engineer's words.
    final : FittedModel or None
        The final model's fit (the baseline's when nothing was adopted).
    final_error : float
    """

    verdict: str
    baseline: FittedModel
    baseline_error: float
    candidates: tuple[CandidateResult, ...]
    best: CandidateResult | None
    decision: Decision
    localisation: Localisation
    campaign: Campaign
    explanation: str
    baseline_curves: tuple[Mapping[str, np.ndarray], ...]
    best_curves: tuple[Mapping[str, np.ndarray], ...]
    timings_s: Mapping[str, float] = field(default_factory=dict)
    seed: int = 0
    cancelled: bool = False

    steps: tuple[Step, ...] = ()
    unexplained: tuple[UnexplainedRegion, ...] = ()
    headline: str = ""
    final: FittedModel | None = None
    final_error: float = float("nan")

    @property
    def effects(self) -> tuple[str, ...]:
        """The adopted effects' ids, in the order adopted."""
        return tuple(s.effect for s in self.steps)

    @property
    def best_model(self) -> Damper:
        """The model to adopt: the baseline with every adopted effect (nonlinear elements
        included), else the fitted baseline."""
        return self.steps[-1].model if self.steps else self.baseline.damper

    @property
    def start_model(self) -> Damper:
        """The engineer's model the diagnosis started from (before the baseline fit)."""
        return self.baseline.problem.layout.damper

    @property
    def step_models(self) -> tuple[Damper, ...]:
        """The model after each step."""
        return tuple(s.model for s in self.steps)

    def to_dict(self) -> dict[str, object]:
        """The ``sbcore-diagnosis/2`` report (:func:`.report.report_dict`)."""
        return report.report_dict(self)

    def write(self, report_path: str | os.PathLike[str],
              curves: str | os.PathLike[str] | None = None) -> None:
        """Write REPORT.json (and CURVES.csv) atomically."""
        report.write_report(self, report_path)
        if curves is not None:
            report.write_curves(self, curves)
