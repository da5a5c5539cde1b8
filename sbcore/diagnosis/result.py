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

__all__ = ["Diagnosis"]


@dataclass(frozen=True, eq=False)
class Diagnosis:
    """The outcome of a diagnosis.

    Attributes
    ----------
    verdict : str
        Effect id of the catalogue, or ``"none"``.
    baseline : FittedModel
        The model fitted with its default free parameters.
    baseline_error : float
        Its fit error (:func:`~.evidence.fit_error`).
    candidates : tuple of CandidateResult
        Every extension tried, in the order tried.
    best : CandidateResult or None
        The accepted extension (``None`` for ``none``).
    decision : Decision
    localisation : Localisation
    campaign : Campaign
    explanation : str
        Plain words for the engineer.
    baseline_curves, best_curves : tuple of mapping
        Per recording, channel -> complex model response per unit base acceleration
        (``best_curves`` is the baseline's when the verdict is ``none``).
    timings_s : mapping str -> float
        Wall time per stage [s].
    seed : int
    cancelled : bool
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

    @property
    def best_model(self) -> Damper:
        """The model to adopt: the accepted extension's fitted model (with the nonlinear
        elements it found, if any), else the fitted baseline."""
        return self.baseline.damper if self.best is None else self.best.fit.damper

    def to_dict(self) -> dict[str, object]:
        """The ``sbcore-diagnosis/1`` report (:func:`.report.report_dict`)."""
        return report.report_dict(self)

    def write(self, report_path: str | os.PathLike[str],
              curves: str | os.PathLike[str] | None = None) -> None:
        """Write REPORT.json (and CURVES.csv) atomically."""
        report.write_report(self, report_path)
        if curves is not None:
            report.write_curves(self, curves)
