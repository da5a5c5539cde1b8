"""The key figures of a finished job, read back from the files the job wrote.

The summary is made of these, so that it says what the job's own outputs say.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

__all__ = ["job_figures"]

Figures = dict[str, float | int | str | None]


def _json(path: Path) -> Any:
    return json.loads(path.read_text(encoding="utf-8"))


def _diagnose(folder: Path) -> Figures:
    report = _json(folder / "REPORT.json")
    baseline = report.get("baseline") or {}
    best = report.get("best")
    if "effects" in report:
        effects = [e.get("effect", "") for e in report["effects"]]
    else:
        effects = [best["effect"]] if best and best.get("effect") else []
    out: Figures = {
        "verdict": report.get("verdict"),
        "effects": ";".join(effects),
        "error_before": baseline.get("error"),
        "error_after": (best or baseline).get("error"),
        "bic_before": baseline.get("bic"),
        "bic_after": (best or baseline).get("bic"),
    }
    if "unexplained" in report:
        out["unexplained_regions"] = len(report["unexplained"])
    return out


def _fit(folder: Path) -> Figures:
    result = _json(folder / "RESULT.json")
    out: Figures = {"cost": result.get("cost"), "evaluations": result.get("evaluations"),
                    "seed": result.get("seed")}
    se = result.get("standard_errors") or {}
    for name, value in (result.get("parameters") or {}).items():
        out[name] = value
        out[f"{name}_se"] = se.get(name)
    return out


def _response(folder: Path) -> Figures:
    table = pd.read_csv(folder / "RESPONSE.csv")
    f = table["frequency_hz"].to_numpy()
    out: Figures = {}
    for column in table.columns:
        if column.endswith("_transmissibility"):
            sensor = column.removesuffix("_transmissibility")
            t = table[column].to_numpy()
            k = int(np.argmax(t))
            out[f"{sensor}_peak_transmissibility"] = float(t[k])
            out[f"{sensor}_peak_hz"] = float(f[k])
    return out


def _characteristic(folder: Path) -> Figures:
    """From TABLE.csv's ``# key: value`` header (sbcore-characteristic/1) and CHECKS.csv."""
    out: Figures = {}
    for line in (folder / "TABLE.csv").read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        key, sep, value = line[1:].partition(":")
        key, value = key.strip(), value.strip()
        if not sep:
            continue
        if key == "verdict":
            out["verdict"] = value
        elif key == "nominal_velocity_m_s":
            out[key] = float(value)
        elif key.endswith("_peak_" + key.split("_peak_")[-1]) and key.endswith("_hz"):
            number, _, rest = value.partition("±")
            out[key] = float(number)
            out[f"{key}_u"] = float(rest.split()[0]) if rest.strip() else None
    checks = pd.read_csv(folder / "CHECKS.csv")
    out["checks"] = int(len(checks))
    out["checks_failed"] = int((checks["result"] == "FAIL").sum())
    return out


_READERS: dict[str, Callable[[Path], Figures]] = {
    "diagnose": _diagnose, "fit": _fit, "response": _response,
    "characteristic": _characteristic,
}


def job_figures(kind: str, folder: str | Path) -> Figures:
    """Summary columns of a job of ``kind`` whose outputs are in ``folder``.

    diagnose: ``verdict, effects`` (``;``-joined, in adoption order), ``error_before,
    error_after, bic_before, bic_after`` (and ``unexplained_regions`` from
    ``sbcore-diagnosis/2``); fit: ``cost, evaluations, seed`` and each parameter with its
    standard error as ``<name>_se``; response: each sensor's peak transmissibility on the
    written grid and its frequency [Hz]; characteristic: ``verdict`` (PASS/FAIL),
    ``nominal_velocity_m_s``, every ``impedance_peak_<k>_hz`` and ``power_peak_<k>_hz`` with
    its expanded uncertainty ``…_u``, ``checks`` and ``checks_failed``.
    """
    return _READERS[kind](Path(folder))
