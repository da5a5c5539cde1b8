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
from sbcore.modelfile import damper_to_dict, embedded_damper

from .json_reader import JsonReader

__all__ = ["FitRecord", "CandidateView", "MismatchBand", "DiagnosisView", "StepView",
           "UnexplainedBand", "model_from_json"]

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
    start_model: Damper | None = None  # the model the fit started from (three-way Apply)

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
            **({} if self.start_model is None
               else {"start_model": damper_to_dict(self.start_model)}),
        }

    @classmethod
    def from_dict(cls, d: Any, source: str | None = None,
                  reader: JsonReader | None = None, field: str = "fit") -> FitRecord:
        """From ``sbcore-fit/1`` JSON; every wrong type raises ``reader.error`` naming it."""
        rd = reader or JsonReader(source)
        d = rd.obj(d, field)
        history = rd.array(rd.get(d, "history", field, []), f"{field}.history")
        return cls(
            parameters=rd.numbers(d, "parameters", field, {}),
            standard_errors=rd.numbers(d, "standard_errors", field, {}, nullable=True),
            cost=rd.number(d, "cost", field, None, nullable=True),
            evaluations=rd.integer(d, "evaluations", field, 0, minimum=0),
            seed=rd.integer(d, "seed", field, 0),
            model=model_from_json(rd, rd.get(d, "model", field), f"{field}.model"),
            stopped=rd.boolean(d, "stopped", field, False),
            history=tuple(rd.number({"h": h}, "h", f"{field}.history[{i}]", nullable=True)
                          for i, h in enumerate(history)),
            paper_error=rd.number(d, "paper_error", field, None, nullable=True),
            start_model=None if d.get("start_model") is None else model_from_json(
                rd, d["start_model"], f"{field}.start_model"),
        )


def model_from_json(rd: JsonReader, data: Any, field: str) -> Damper:
    """A model inside a project (:func:`sbcore.modelfile.embedded_damper`)."""
    return embedded_damper(rd.obj(data, field), field, source=rd.file, error=rd.error)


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
    start_model: Damper | None = None  # the model the diagnosis started from (Apply merges)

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
    def from_report(cls, d: Any, source: str | None = None,
                    reader: JsonReader | None = None, field: str = "diagnosis"
                    ) -> DiagnosisView:
        """From a ``sbcore-diagnosis/1`` or ``/2`` report, with the models it carries
        (optional ``best_model``, ``start_model`` and ``effects[i].model_after``: what
        Apply adopts, :mod:`sbcore.diagnosis.report`).

        Every wrong type raises ``reader.error`` (default :class:`InputError`) naming the
        field.
        """
        rd = reader or JsonReader(source)
        d = rd.obj(d, field)
        where = f"{field}.baseline"
        baseline = rd.obj(rd.get(d, "baseline", field, None) or {}, where)
        berror = rd.number(baseline, "error", where, None, nullable=True)
        best_model = rd.get(d, "best_model", field, None)
        start_model = rd.get(d, "start_model", field, None)
        steps = []
        step_models = []
        before = berror
        for i, raw in enumerate(rd.array(rd.get(d, "effects", field, None) or [],
                                         f"{field}.effects")):
            where = f"{field}.effects[{i}]"
            e = rd.obj(raw, where)
            after = rd.number(e, "error_after", where, None, nullable=True)
            steps.append(StepView(rd.string(e, "effect", where),
                                  dict(rd.obj(rd.get(e, "parameters", where, None) or {},
                                              f"{where}.parameters")),
                                  rd.numbers(e, "standard_errors", where, None, nullable=True),
                                  rd.number(e, "delta_bic", where, None, nullable=True),
                                  before, after))
            before = after
            if e.get("model_after") is not None:  # the model after this step (Apply)
                step_models.append(model_from_json(rd, e["model_after"],
                                                   f"{where}.model_after"))
        if step_models and len(step_models) != len(steps):
            raise rd.fail(f"{field}.effects", f"{len(step_models)} of {len(steps)} steps "
                                              "carry model_after (all or none)")
        best = rd.obj(rd.get(d, "best", field, None) or {}, f"{field}.best")
        raw_candidates = rd.array(rd.get(d, "candidates", field, None) or [],
                                  f"{field}.candidates")
        candidates = []
        for i, raw in enumerate(raw_candidates):
            where = f"{field}.candidates[{i}]"
            c = rd.obj(raw, where)
            candidates.append(CandidateView(
                rd.string(c, "effect", where),
                dict(rd.obj(rd.get(c, "parameters", where, None) or {}, f"{where}.parameters")),
                rd.number(c, "error", where, None, nullable=True),
                rd.number(c, "bic", where, None, nullable=True),
                rd.number(c, "delta_bic", where, None, nullable=True),
                rd.integer(c, "step", where, 1)))
        if "effects" not in d and best.get("effect"):  # format /1: one effect at most
            effect = rd.string(best, "effect", f"{field}.best")
            dbic = next((c.delta_bic for c in candidates if c.effect == effect), math.nan)
            steps.append(StepView(effect, dict(rd.obj(rd.get(best, "parameters", "", None)
                                                      or {}, f"{field}.best.parameters")), {},
                                  dbic, berror,
                                  rd.number(best, "error", f"{field}.best", None,
                                            nullable=True)))
        mismatch = []
        for i, raw in enumerate(rd.array(rd.get(d, "mismatch", field, None) or [],
                                         f"{field}.mismatch")):
            where = f"{field}.mismatch[{i}]"
            m = rd.obj(raw, where)
            mismatch.append(MismatchBand(
                rd.string(m, "dataset", where), rd.string(m, "channel", where),
                rd.number(m, "f_low_hz", where), rd.number(m, "f_high_hz", where),
                rd.string(m, "description", where, "")))
        unexplained = []
        for i, raw in enumerate(rd.array(rd.get(d, "unexplained", field, None) or [],
                                         f"{field}.unexplained")):
            where = f"{field}.unexplained[{i}]"
            u = rd.obj(raw, where)
            unexplained.append(UnexplainedBand(
                rd.string(u, "dataset", where), rd.string(u, "channel", where),
                rd.number(u, "f_low_hz", where), rd.number(u, "f_high_hz", where),
                rd.string(u, "description", where, ""),
                rd.number(u, "excess", where, None, nullable=True)))
        return cls(
            verdict=rd.string(d, "verdict", field, "none"),
            candidates=tuple(candidates),
            mismatch=tuple(mismatch),
            explanation=rd.string(d, "explanation", field, ""),
            baseline_parameters=rd.numbers(baseline, "parameters", f"{field}.baseline", None,
                                           nullable=True),
            baseline_error=berror,
            best_model=None if best_model is None else model_from_json(
                rd, best_model, f"{field}.best_model"),
            start_model=None if start_model is None else model_from_json(
                rd, start_model, f"{field}.start_model"),
            step_models=tuple(step_models),
            steps=tuple(steps),
            unexplained=tuple(unexplained),
            headline=rd.string(d, "headline", field, ""),
            best_error=rd.number(best, "error", f"{field}.best", None, nullable=True),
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
                 "delta_bic": _json_float(e.delta_bic), "error_after": _json_float(e.error_after),
                 **({"model_after": damper_to_dict(self.step_models[k])}
                    if len(self.step_models) == len(self.steps) else {})}
                for k, e in enumerate(self.steps)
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
            "start_model": None if self.start_model is None
            else damper_to_dict(self.start_model),
        }
