"""REPORT.json (``sbcore-diagnosis/1``) and CURVES.csv (docs/formats.md, "Diagnosis report").

Free functions of a :class:`~.result.Diagnosis`; both files are written by
:mod:`sbcore.atomic` (temporary file in the same folder, then rename; the mode the
user's umask gives).  Non-finite numbers become JSON ``null``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from typing import TYPE_CHECKING, Any

import numpy as np

from ..atomic import write_text_atomic
from ..fitting.problem import FORCE

if TYPE_CHECKING:
    from .decide import CandidateResult
    from .result import Diagnosis

__all__ = ["FORMAT", "CURVE_COLUMNS", "report_dict", "write_curves", "write_report"]

FORMAT = "sbcore-diagnosis/1"
CURVE_COLUMNS = ("dataset", "channel", "frequency_hz", "data_amp", "data_phase_deg",
                 "baseline_amp", "baseline_phase_deg", "best_amp", "best_phase_deg")


def _num(v: float) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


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
        "error": _num(c.error),
        "bic": _num(c.bic),
        "delta_bic": _num(c.delta_bic),
        "reduced_chi2": _num(c.fit.reduced_chi2),
        "time_s": _num(c.fit.time_s),
        "at_bound": list(c.fit.result.at_bound),
    }
    g = c.generalisation
    if g is not None:
        out["generalisation"] = {"scheme": g.scheme, "folds": g.folds,
                                 "baseline_chi2": _num(g.baseline_chi2),
                                 "candidate_chi2": _num(g.candidate_chi2),
                                 "improved_folds": g.improved_folds, "passed": g.passed}
    return out


def report_dict(d: Diagnosis) -> dict[str, Any]:
    """The REPORT.json object of a diagnosis."""
    best = None
    if d.best is not None:
        b = _candidate(d.best)
        best = {k: b[k] for k in ("effect", "parameters", "error", "bic")}
        best.update({k: v for k, v in b.items() if k not in best})
    return {
        "format": FORMAT,
        "verdict": d.verdict,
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
        "candidates": [_candidate(c) for c in d.candidates],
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
             "magnitude_rel": _num(n.magnitude_rel), "phase_deg": _num(n.phase_deg)}
            for c, n in zip(d.campaign.channels, d.campaign.noise, strict=True)
        ],
        "seed": d.seed,
        "timings_s": {k: _num(v) for k, v in d.timings_s.items()},
    }


def write_report(d: Diagnosis, path: str | os.PathLike[str]) -> None:
    """Write REPORT.json atomically."""
    write_text_atomic(path, json.dumps(report_dict(d), indent=2, allow_nan=False) + "\n")


def curve_rows(d: Diagnosis) -> list[tuple[Any, ...]]:
    """CURVES.csv rows: every recorded point of every channel, in sweep order."""
    rows = []
    for c in d.campaign.channels:
        rec = d.campaign.recordings[c.recording]
        base = np.asarray(rec.base_acc_amp_m_s2, dtype=float)[c.rows]
        raw = rec.force if c.channel == FORCE else rec.channels[c.channel]
        data = np.asarray(raw, dtype=complex)[c.rows]
        b = d.baseline_curves[c.recording][c.channel][c.rows] * base
        s = d.best_curves[c.recording][c.channel][c.rows] * base
        for j in range(c.size):
            rows.append((d.campaign.labels[c.recording], c.channel, float(c.frequency_hz[j]),
                         abs(data[j]), float(np.degrees(np.angle(data[j]))),
                         abs(b[j]), float(np.degrees(np.angle(b[j]))),
                         abs(s[j]), float(np.degrees(np.angle(s[j])))))
    return rows


def write_curves(d: Diagnosis, path: str | os.PathLike[str]) -> None:
    """Write CURVES.csv atomically (long format, docs/formats.md)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CURVE_COLUMNS)
    for r in curve_rows(d):
        w.writerow([r[0], r[1]] + [f"{v:.6g}" for v in r[2:]])
    write_text_atomic(path, buf.getvalue())
