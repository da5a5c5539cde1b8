"""REPORT.json (``sbcore-diagnosis/2``) and CURVES.csv of spec/formats.md section 3.

Format /2 adds the model-building ladder (``effects``), what the final model still misses
(``unexplained``), the verdicts ``"none"`` / ``"unexplained"`` and CURVES.csv columns of
the model after each step; every /1 field keeps its meaning.

Free functions of a :class:`~.result.Diagnosis`; both files are written by
:mod:`sbcore.atomic` (temporary file in the same folder, then rename; the mode the
user's umask gives).  Non-finite numbers become JSON ``null``.

Beyond the spec's keys, a report carries the models needed to adopt its findings without
the run that made them (``sbcore-damper/1`` objects, exact round trip): ``start_model``
(the engineer's model the diagnosis started from), ``effects[i].model_after`` (the model
after step i + 1, every earlier effect included) and ``best_model`` (the final model: the
last step's, the fitted baseline when nothing was adopted).  :func:`read_report_models`
reads them back (every wrong entry a typed error naming the file and field).
"""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..atomic import write_json_atomic, write_text_atomic
from ..errors import InputError
from ..fitting.problem import FORCE
from ..jsonfile import FieldReader, read_json_file
from ..jsonfile import finite_float as _num
from ..model import Damper
from ..modelfile import damper_to_dict, embedded_damper

if TYPE_CHECKING:
    from .decide import CandidateResult
    from .result import Diagnosis

__all__ = ["FORMAT", "FORMATS", "CURVE_COLUMNS", "ReportModels", "read_report_models",
           "report_dict", "report_models", "write_curves", "write_report"]

FORMAT = "sbcore-diagnosis/2"
#: the formats a reader of diagnosis reports accepts
FORMATS = ("sbcore-diagnosis/1", FORMAT)
CURVE_COLUMNS = ("dataset", "channel", "frequency_hz", "data_amp", "data_phase_deg",
                 "baseline_amp", "baseline_phase_deg", "best_amp", "best_phase_deg")


def _candidate(c: CandidateResult) -> dict[str, Any]:
    params: dict[str, Any] = {k: _num(v) for k, v in c.fit.values.items()}
    for key, name in c.hypothesis.report_keys.items():
        params[key] = _num(c.fit.values[name])
    params.update(c.hypothesis.words)
    out: dict[str, Any] = {
        "effect": c.effect,
        "label": c.hypothesis.label,
        "parameters": params,
        "standard_errors": {k: _num(v) for k, v in c.fit.standard_errors.items()},
        "at_bound": list(c.fit.result.at_bound),
        "error": _num(c.error),
        "bic": _num(c.bic),
        "delta_bic": _num(c.delta_bic),
        "reduced_chi2": _num(c.fit.reduced_chi2),
        "time_s": _num(c.fit.time_s),
        "model": c.fit.problem.model_name,
        "screening": c.screening,
    }
    g = c.generalisation
    if g is not None:
        out["generalisation"] = {"scheme": g.scheme, "folds": g.folds,
                                 "baseline_chi2": _num(g.baseline_chi2),
                                 "candidate_chi2": _num(g.candidate_chi2),
                                 "improved_folds": g.improved_folds, "passed": g.passed}
    return out


def _own_parameters(c: CandidateResult) -> dict[str, Any]:
    """The effect's own parameters under their catalogue keys (plus the words)."""
    params: dict[str, Any] = {}
    for key, name in c.hypothesis.report_keys.items():
        params[key] = _num(c.fit.values[name])
    for name in c.hypothesis.own:
        if name not in c.hypothesis.report_keys.values():
            params[name] = _num(c.fit.values.get(name, float("nan")))
    params.update(c.hypothesis.words)
    return params


def _own_errors(c: CandidateResult) -> dict[str, Any]:
    names = {name: key for key, name in c.hypothesis.report_keys.items()}
    out = {}
    for name in c.hypothesis.own:
        if name in c.fit.standard_errors:
            out[names.get(name, name)] = _num(c.fit.standard_errors[name])
    return out


def report_dict(d: Diagnosis) -> dict[str, Any]:
    """The REPORT.json object of a diagnosis."""
    best: dict[str, Any] | None = None
    if d.steps:
        final = d.steps[-1].candidate
        params: dict[str, Any] = {k: _num(v) for k, v in final.fit.values.items()}
        # the /1 fields: the first effect and its catalogue keys, for readers of /1
        params.update(_own_parameters(d.steps[0].candidate))
        best = {"effects": list(d.effects), "effect": d.steps[0].effect,
                "parameters": params, "error": _num(d.final_error), "bic": _num(final.bic),
                "reduced_chi2": _num(final.fit.reduced_chi2)}
    step_of = {id(c): s.number for s in d.steps for c in s.candidates}
    cands = []
    for c in d.candidates:
        row = _candidate(c)
        row["step"] = step_of.get(id(c), 1 if not d.steps else len(d.steps) + 1)
        cands.append(row)
    return {
        "format": FORMAT,
        "verdict": d.verdict,
        "headline": d.headline,
        "effects": [
            {"effect": s.effect, "label": s.candidate.hypothesis.label,
             "parameters": _own_parameters(s.candidate),
             "standard_errors": _own_errors(s.candidate),
             "delta_bic": _num(s.delta_bic), "error_before": _num(s.error_before),
             "error_after": _num(s.error_after),
             "reduced_chi2_after": _num(s.candidate.fit.reduced_chi2),
             "model_after": damper_to_dict(s.model)}
            for s in d.steps
        ],
        "unexplained": [
            {"dataset": u.dataset, "channel": u.channel, "f_low_hz": _num(u.f_low_hz),
             "f_high_hz": _num(u.f_high_hz), "description": u.description,
             "excess": _num(u.excess), "pattern": u.pattern}
            for u in d.unexplained
        ],
        "baseline": {
            "parameters": {k: _num(v) for k, v in d.baseline.values.items()},
            "standard_errors": {k: _num(v) for k, v in d.baseline.standard_errors.items()},
            "error": _num(d.baseline_error),
            "bic": _num(d.baseline.bic),
            "reduced_chi2": _num(d.baseline.reduced_chi2),
            "points_per_parameter": _num(d.baseline.result.points_per_parameter),
        },
        "judged": d.decision.judged,
        "best": best,
        "start_model": damper_to_dict(d.start_model),
        "best_model": damper_to_dict(d.best_model),
        "candidates": cands,
        "mismatch": [
            {"dataset": m.dataset, "channel": m.channel, "f_low_hz": _num(m.f_low_hz),
             "f_high_hz": _num(m.f_high_hz), "description": m.description, "kind": m.kind,
             "chi2_per_point": _num(m.chi2_per_point)}
            for m in d.localisation.mismatches
        ],
        "explanation": d.explanation,
        "decision": d.decision.reason,
        "error_measure": "rms over all points and channels of |model - data| / |data|",
        "noise": [
            {"dataset": d.campaign.labels[c.recording], "channel": c.channel,
             "magnitude_rel": _num(n.magnitude_rel), "phase_deg": _num(n.phase_deg),
             "floor_rel": _num(n.floor_rel)}
            for c, n in zip(d.campaign.channels, d.campaign.noise, strict=True)
        ],
        "seed": d.seed,
        "timings_s": {k: _num(v) for k, v in d.timings_s.items()},
    }


@dataclass(frozen=True)
class ReportModels:
    """The models a diagnosis report carries (module docstring).

    Attributes
    ----------
    effects : tuple of str
        The adopted effects' ids, in the order adopted.
    start_model : Damper or None
        The model the diagnosis started from (``None``: not in the report).
    step_models : tuple of Damper
        The model after each step (as many as ``effects``, or none when the report does
        not carry them: a ``/1`` report, or one written before they were added).
    best_model : Damper or None
        The final model (``None``: not in the report).
    """

    effects: tuple[str, ...]
    start_model: Damper | None
    step_models: tuple[Damper, ...]
    best_model: Damper | None

    def model_after(self, steps: int) -> Damper | None:
        """The model with the first ``steps`` adopted effects (``None``: not carried)."""
        if steps >= len(self.effects):
            return self.best_model
        if 1 <= steps <= len(self.step_models):
            return self.step_models[steps - 1]
        return None


def _model(rd: FieldReader, data: Any, field: str) -> Damper:
    """A model inside a report (:func:`~sbcore.modelfile.embedded_damper`)."""
    return embedded_damper(rd.obj(data, field), field, source=rd.source, error=rd.error)


def report_models(data: Any, source: str | os.PathLike[str] | None = None, *,
                  error: type[InputError] = InputError) -> ReportModels:
    """The models of a parsed ``sbcore-diagnosis/1`` or ``/2`` report.

    Raises
    ------
    InputError (or ``error``)
        Another format, or a wrong entry (type, missing key, non-finite number, invalid
        model), naming ``source`` and the dotted field.
    """
    rd = FieldReader(None if source is None else str(source), error)
    d = rd.obj(data, "")
    fmt = rd.get(d, "format", "")
    if fmt not in FORMATS:
        raise rd.fail("format", f"unknown format {fmt!r} (expected one of {', '.join(FORMATS)})")
    raw = rd.get(d, "effects", "", [])
    if not isinstance(raw, list):
        raise rd.fail("effects", "must be a JSON array")
    effects, steps = [], []
    for i, e in enumerate(raw):
        where = f"effects[{i}]"
        e = rd.obj(e, where)
        effects.append(rd.string(e, "effect", where))
        if "model_after" in e:
            steps.append(_model(rd, e["model_after"], f"{where}.model_after"))
    if "effects" not in d:  # format /1: one effect at most, in "best"
        best = d.get("best")
        if best is not None:
            effects.append(rd.string(rd.obj(best, "best"), "effect", "best"))
    if steps and len(steps) != len(effects):
        raise rd.fail("effects", f"{len(steps)} of {len(effects)} steps carry model_after "
                                 "(all or none)")
    start = d.get("start_model")
    best_model = d.get("best_model")
    return ReportModels(tuple(effects),
                        None if start is None else _model(rd, start, "start_model"),
                        tuple(steps),
                        None if best_model is None else _model(rd, best_model, "best_model"))


def read_report_models(path: str | os.PathLike[str]) -> ReportModels:
    """:func:`report_models` of a REPORT.json file (read by :func:`sbcore.jsonfile.read_json_file`).

    Raises
    ------
    InputError
        The file cannot be read, is not JSON, or any entry is wrong (file and field named).
    """
    return report_models(read_json_file(path, error=InputError, model=False), str(path))


def write_report(d: Diagnosis, path: str | os.PathLike[str]) -> None:
    """Write REPORT.json atomically."""
    write_json_atomic(path, report_dict(d))


def curve_columns(d: Diagnosis) -> tuple[str, ...]:
    """CURVES.csv columns: the /1 columns, then one amplitude/phase pair per step when
    the ladder has more than one step."""
    extra: tuple[str, ...] = ()
    if len(d.steps) > 1:
        extra = tuple(c for s in d.steps for c in (f"step{s.number}_amp",
                                                    f"step{s.number}_phase_deg"))
    return CURVE_COLUMNS + extra


def curve_rows(d: Diagnosis) -> list[tuple[Any, ...]]:
    """CURVES.csv rows: every recorded point of every channel, in sweep order."""
    rows = []
    per_step = [s.curves for s in d.steps] if len(d.steps) > 1 else []
    for c in d.campaign.channels:
        rec = d.campaign.recordings[c.recording]
        base = np.asarray(rec.base_acc_amp_m_s2, dtype=float)[c.rows]
        raw = rec.force if c.channel == FORCE else rec.channels[c.channel]
        data = np.asarray(raw, dtype=complex)[c.rows]
        b = d.baseline_curves[c.recording][c.channel][c.rows] * base
        s = d.best_curves[c.recording][c.channel][c.rows] * base
        st = [k[c.recording][c.channel][c.rows] * base for k in per_step]
        for j in range(c.size):
            row: tuple[Any, ...] = (
                d.campaign.labels[c.recording], c.channel, float(c.frequency_hz[j]),
                abs(data[j]), float(np.degrees(np.angle(data[j]))),
                abs(b[j]), float(np.degrees(np.angle(b[j]))),
                abs(s[j]), float(np.degrees(np.angle(s[j]))))
            for k in st:
                row += (abs(k[j]), float(np.degrees(np.angle(k[j]))))
            rows.append(row)
    return rows


def write_curves(d: Diagnosis, path: str | os.PathLike[str]) -> None:
    """Write CURVES.csv atomically (long format, spec/formats.md section 3)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(curve_columns(d))
    for r in curve_rows(d):
        w.writerow([r[0], r[1]] + [f"{v:.6g}" for v in r[2:]])
    write_text_atomic(path, buf.getvalue())
