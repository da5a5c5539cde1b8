"""Qt-free views of engine results that the project keeps and the panels show.

:class:`FitRecord` mirrors ``sbcore-fit/1``; :class:`DiagnosisView` mirrors
``sbcore-diagnosis/2`` (and reads ``/1``).  Both are frozen dataclasses built either from the engine's
result objects or from their JSON, so a saved project shows the same tables again.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from sbcore.model import Damper
from sbcore.modelfile import damper_from_dict, damper_to_dict

__all__ = ["FitRecord", "CandidateView", "MismatchBand", "DiagnosisView", "StepView",
           "UnexplainedBand"]

#: the report formats :meth:`DiagnosisView.from_report` reads
DIAGNOSIS_FORMATS = ("sbcore-diagnosis/1", "sbcore-diagnosis/2")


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
    step: int = 1


@dataclass(frozen=True)
class StepView:
    """One step of the model building (``effects[]`` of sbcore-diagnosis/2).

    Attributes
    ----------
    effect : str
    parameters : mapping
        The effect's own parameters (catalogue keys).
    standard_errors : mapping
    delta_bic : float
        Against the model before the step (negative = better).
    error_before, error_after : float
        Fit error of the model before and after the step.
    """

    effect: str
    parameters: Mapping[str, Any]
    standard_errors: Mapping[str, float]
    delta_bic: float
    error_before: float
    error_after: float


@dataclass(frozen=True)
class UnexplainedBand:
    """A region the final model still misses beyond the noise (``unexplained[]``)."""

    dataset: str
    channel: str
    f_low_hz: float
    f_high_hz: float
    description: str = ""
    excess: float = math.nan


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
        Effect id of the catalogue (the first adopted), ``"none"`` or ``"unexplained"``.
    candidates : tuple of CandidateView
        Ranked, best first (each with the step it was tried at).
    steps : tuple of StepView
        The effects adopted, in order (empty for ``none`` / ``unexplained``).
    unexplained : tuple of UnexplainedBand
        Where the final model still misses the data.
    headline : str
        The finding in a test engineer's words.
    step_models : tuple of Damper
        The model after each step, when the engine provides them (ticking steps).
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
    steps: tuple[StepView, ...] = ()
    unexplained: tuple[UnexplainedBand, ...] = ()
    headline: str = ""
    step_models: tuple[Damper, ...] = ()
    best_error: float = math.nan

    def model_after(self, steps: int) -> Damper | None:
        """The model with the first ``steps`` adopted effects (``None`` if not known)."""
        if steps >= len(self.steps):
            return self.best_model
        if 1 <= steps <= len(self.step_models):
            return self.step_models[steps - 1]
        return None

    @property
    def best(self) -> CandidateView | None:
        if self.verdict in ("none", "unexplained"):
            return None
        for c in self.candidates:
            if c.effect == self.verdict:
                return c
        return self.candidates[0] if self.candidates else None

    @classmethod
    def from_report(cls, d: Mapping[str, Any], source: str | None = None) -> DiagnosisView:
        """From a ``sbcore-diagnosis/1`` or ``/2`` report (plus an optional ``best_model``)."""
        baseline = d.get("baseline") or {}
        best_model = d.get("best_model")
        berror = float(baseline.get("error", math.nan) if baseline.get("error") is not None
                       else math.nan)
        steps = []
        before = berror
        for e in d.get("effects", ()):
            after = math.nan if e.get("error_after") is None else float(e["error_after"])
            steps.append(StepView(str(e["effect"]), dict(e.get("parameters") or {}),
                                  {k: (math.nan if v is None else float(v))
                                   for k, v in (e.get("standard_errors") or {}).items()},
                                  float(e.get("delta_bic", math.nan)), before, after))
            before = after
        best = d.get("best") or {}
        if "effects" not in d and best.get("effect"):  # format /1: one effect at most
            dbic = next((float(c.get("delta_bic", math.nan)) for c in d.get("candidates", ())
                         if c.get("effect") == best["effect"]), math.nan)
            steps.append(StepView(str(best["effect"]), dict(best.get("parameters") or {}), {},
                                  dbic, berror, float(best.get("error", math.nan))))
        return cls(
            verdict=str(d.get("verdict", "none")),
            candidates=tuple(
                CandidateView(str(c["effect"]), dict(c.get("parameters") or {}),
                              float(c.get("error", math.nan)), float(c.get("bic", math.nan)),
                              float(c.get("delta_bic", math.nan)), int(c.get("step", 1)))
                for c in d.get("candidates", ())
            ),
            mismatch=tuple(
                MismatchBand(str(m["dataset"]), str(m["channel"]), float(m["f_low_hz"]),
                             float(m["f_high_hz"]), str(m.get("description", "")))
                for m in d.get("mismatch", ())
            ),
            explanation=str(d.get("explanation", "")),
            baseline_parameters=_floats(baseline.get("parameters")),
            baseline_error=berror,
            best_model=None if best_model is None else damper_from_dict(best_model, source),
            steps=tuple(steps),
            unexplained=tuple(
                UnexplainedBand(str(u["dataset"]), str(u["channel"]), float(u["f_low_hz"]),
                                float(u["f_high_hz"]), str(u.get("description", "")),
                                math.nan if u.get("excess") is None else float(u["excess"]))
                for u in d.get("unexplained", ())
            ),
            headline=str(d.get("headline", "")),
            best_error=math.nan if best.get("error") is None else float(best["error"]),
        )

    def to_report(self) -> dict[str, Any]:
        """The view as a ``sbcore-diagnosis/2`` report (with ``best_model``)."""
        return {
            "format": "sbcore-diagnosis/2",
            "verdict": self.verdict,
            "headline": self.headline,
            "baseline": {"parameters": dict(self.baseline_parameters),
                         "error": _json_float(self.baseline_error)},
            "effects": [
                {"effect": e.effect, "parameters": dict(e.parameters),
                 "standard_errors": {k: _json_float(v) for k, v in e.standard_errors.items()},
                 "delta_bic": _json_float(e.delta_bic), "error_after": _json_float(e.error_after)}
                for e in self.steps
            ],
            "unexplained": [
                {"dataset": u.dataset, "channel": u.channel, "f_low_hz": u.f_low_hz,
                 "f_high_hz": u.f_high_hz, "description": u.description,
                 "excess": _json_float(u.excess)}
                for u in self.unexplained
            ],
            "best": None if not self.steps else {
                "effects": [e.effect for e in self.steps],
                "parameters": {k: v for e in self.steps for k, v in e.parameters.items()},
                "error": _json_float(self.best_error)},
            "candidates": [
                {"effect": c.effect, "parameters": dict(c.parameters), "error": c.error,
                 "bic": c.bic, "delta_bic": c.delta_bic, "step": c.step}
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
