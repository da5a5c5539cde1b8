"""Qt-free views of engine results that the project keeps and the panels show.

:class:`FitRecord` mirrors ``sbcore-fit/1``; :class:`DiagnosisView` mirrors
``sbcore-diagnosis/1``.  Both are frozen dataclasses built either from the engine's
result objects or from their JSON, so a saved project shows the same tables again.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from sbcore.model import Damper
from sbcore.modelfile import damper_from_dict, damper_to_dict

__all__ = ["FitRecord", "CandidateView", "MismatchBand", "DiagnosisView"]


def _floats(d: Mapping[str, Any] | None) -> dict[str, float]:
    return {str(k): float(v) for k, v in (d or {}).items()}


def _json_float(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


@dataclass(frozen=True)
class FitRecord:
    """A finished (or cancelled) fit.

    Attributes
    ----------
    parameters : mapping
        Fitted parameter name -> value (per-recording ones as ``name[label]``).
    standard_errors : mapping
        Name -> standard error in the parameter's unit (NaN when not estimable).
    cost : float
        The engine's objective at the best point.
    evaluations : int
        Model evaluations used.
    seed : int
        Random seed of the genetic algorithm.
    model : Damper
        The fitted model (shared parameters applied).
    stopped : bool
        Cancelled before the GA finished (the best point so far is kept).
    history : tuple of float
        Best cost after each generation.
    """

    parameters: Mapping[str, float]
    standard_errors: Mapping[str, float]
    cost: float
    evaluations: int
    seed: int
    model: Damper
    stopped: bool = False
    history: tuple[float, ...] = ()
    paper_error: float = math.nan

    @classmethod
    def from_result(cls, result: Any) -> FitRecord:
        """From a :class:`sbcore.fitting.FitResult`."""
        return cls(
            parameters=dict(result.parameters),
            standard_errors=dict(result.standard_errors),
            cost=float(result.cost),
            evaluations=int(result.evaluations),
            seed=int(result.seed),
            model=result.damper,
            stopped=bool(result.cancelled),
            history=tuple(float(h) for h in result.history),
            paper_error=float(result.paper_error),
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "format": "sbcore-fit/1",
            "parameters": dict(self.parameters),
            "standard_errors": {k: _json_float(v) for k, v in self.standard_errors.items()},
            "cost": self.cost,
            "evaluations": self.evaluations,
            "seed": self.seed,
            "stopped": self.stopped,
            "history": list(self.history),
            "paper_error": _json_float(self.paper_error),
            "model": damper_to_dict(self.model),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], source: str | None = None) -> FitRecord:
        errors = {k: (math.nan if v is None else float(v))
                  for k, v in (d.get("standard_errors") or {}).items()}
        return cls(
            parameters=_floats(d.get("parameters")),
            standard_errors=errors,
            cost=float(d.get("cost", math.nan)),
            evaluations=int(d.get("evaluations", 0)),
            seed=int(d.get("seed", 0)),
            model=damper_from_dict(d["model"], source=source),
            stopped=bool(d.get("stopped", False)),
            history=tuple(float(x) for x in d.get("history", ())),
            paper_error=math.nan if d.get("paper_error") is None else float(d["paper_error"]),
        )


@dataclass(frozen=True)
class CandidateView:
    """One candidate effect of a diagnosis (``candidates[]`` of sbcore-diagnosis/1)."""

    effect: str
    parameters: Mapping[str, Any]
    error: float
    bic: float
    delta_bic: float


@dataclass(frozen=True)
class MismatchBand:
    """A frequency band where a recording and the baseline model disagree."""

    dataset: str
    channel: str
    f_low_hz: float
    f_high_hz: float
    description: str = ""


@dataclass(frozen=True)
class DiagnosisView:
    """What the diagnosis panel shows.

    Attributes
    ----------
    verdict : str
        Effect id of the catalogue, or ``"none"``.
    candidates : tuple of CandidateView
        Ranked, best first.
    mismatch : tuple of MismatchBand
    explanation : str
        Plain words for the engineer.
    baseline_parameters : mapping
    baseline_error : float
    best_model : Damper or None
        The model extended with the found physics ("Apply to model"), if the engine
        provides one.
    """

    verdict: str
    candidates: tuple[CandidateView, ...] = ()
    mismatch: tuple[MismatchBand, ...] = ()
    explanation: str = ""
    baseline_parameters: Mapping[str, float] = field(default_factory=dict)
    baseline_error: float = math.nan
    best_model: Damper | None = None

    @property
    def best(self) -> CandidateView | None:
        if self.verdict == "none":
            return None
        for c in self.candidates:
            if c.effect == self.verdict:
                return c
        return self.candidates[0] if self.candidates else None

    @classmethod
    def from_report(cls, d: Mapping[str, Any], source: str | None = None) -> DiagnosisView:
        """From a ``sbcore-diagnosis/1`` report (plus an optional ``best_model``)."""
        baseline = d.get("baseline") or {}
        best_model = d.get("best_model")
        return cls(
            verdict=str(d.get("verdict", "none")),
            candidates=tuple(
                CandidateView(str(c["effect"]), dict(c.get("parameters") or {}),
                              float(c.get("error", math.nan)), float(c.get("bic", math.nan)),
                              float(c.get("delta_bic", math.nan)))
                for c in d.get("candidates", ())
            ),
            mismatch=tuple(
                MismatchBand(str(m["dataset"]), str(m["channel"]), float(m["f_low_hz"]),
                             float(m["f_high_hz"]), str(m.get("description", "")))
                for m in d.get("mismatch", ())
            ),
            explanation=str(d.get("explanation", "")),
            baseline_parameters=_floats(baseline.get("parameters")),
            baseline_error=float(baseline.get("error", math.nan)),
            best_model=None if best_model is None else damper_from_dict(best_model, source),
        )

    def to_report(self) -> dict[str, Any]:
        best = self.best
        return {
            "format": "sbcore-diagnosis/1",
            "verdict": self.verdict,
            "baseline": {"parameters": dict(self.baseline_parameters),
                         "error": _json_float(self.baseline_error)},
            "best": None if best is None else {"effect": best.effect,
                                               "parameters": dict(best.parameters),
                                               "error": best.error, "bic": best.bic},
            "candidates": [
                {"effect": c.effect, "parameters": dict(c.parameters), "error": c.error,
                 "bic": c.bic, "delta_bic": c.delta_bic}
                for c in self.candidates
            ],
            "mismatch": [
                {"dataset": m.dataset, "channel": m.channel, "f_low_hz": m.f_low_hz,
                 "f_high_hz": m.f_high_hz, "description": m.description}
                for m in self.mismatch
            ],
            "explanation": self.explanation,
            "best_model": None if self.best_model is None else damper_to_dict(self.best_model),
        }
