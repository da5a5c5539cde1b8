"""The files of a tolerance study, written atomically into its folder.

``samples.csv``   one row per sample: the varied values and every figure
``STUDY.json``    ``sbcore-study/1``: model, seed, variations, settings, and per figure its
                  nominal value, mean, standard deviation, min, max and quantiles
``bands.csv``     per frequency: nominal and quantile bands of |T| per sensor and of P(f)
``histograms.png``, ``bands.png``  the same as pictures (matplotlib, Agg canvas: no GUI)
"""

from __future__ import annotations

import io
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..atomic import atomic_path, write_json_atomic, write_text_atomic
from ..jsonfile import finite_float as _num
from ..modelfile import damper_to_dict
from .study import StudyResult

__all__ = ["QUANTILES", "bands_table", "statistics", "write_study"]

QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
BAND_QUANTILES = (0.05, 0.5, 0.95)


def statistics(result: StudyResult) -> dict[str, dict[str, Any]]:
    """Per figure (samples.csv column): nominal, mean, sd, min, max, q05 … q95."""
    nominal = _nominal_columns(result)
    out: dict[str, dict[str, Any]] = {}
    for name, col in result.quantities().items():
        col = np.asarray(col, dtype=float)
        q = np.nanquantile(col, QUANTILES)
        out[name] = {"nominal": _num(nominal[name]), "mean": _num(np.nanmean(col)),
                     "sd": _num(np.nanstd(col, ddof=1)) if col.size > 1 else None,
                     "min": _num(np.nanmin(col)), "max": _num(np.nanmax(col)),
                     **{f"q{int(round(100 * p)):02d}": _num(v) for p, v in zip(QUANTILES, q,
                                                                               strict=True)}}
    return out


def _nominal_columns(result: StudyResult) -> dict[str, float]:
    from dataclasses import replace

    from ..parameters import get_parameter

    one = replace(result, values=np.array([[get_parameter(result.model, n)
                                            for n in result.names]]), figures=result.nominal)
    return {k: float(v[0]) for k, v in one.quantities().items()}


def bands_table(result: StudyResult) -> pd.DataFrame:
    """Frequency, then per sensor ``<s>_nominal, <s>_q05, <s>_q50, <s>_q95`` of |T| and per
    velocity ``power_W_at_<v>_m_s_nominal, …_q05 …`` of the dissipated power [W]."""
    fig, nom = result.figures, result.nominal
    cols: dict[str, np.ndarray] = {"frequency_hz": result.settings.frequency_hz}
    for s, t in fig.transmissibility.items():
        cols[f"{s}_transmissibility_nominal"] = nom.transmissibility[s][0].astype(float)
        for p, q in zip(BAND_QUANTILES, np.quantile(t, BAND_QUANTILES, axis=0), strict=True):
            cols[f"{s}_transmissibility_q{int(round(100 * p)):02d}"] = q.astype(float)
    for i, v in enumerate(result.settings.velocities_m_s):
        key = f"power_W_at_{v:g}_m_s"
        cols[f"{key}_nominal"] = nom.power_W[0, i].astype(float)
        for p, q in zip(BAND_QUANTILES, np.quantile(fig.power_W[:, i], BAND_QUANTILES, axis=0),
                        strict=True):
            cols[f"{key}_q{int(round(100 * p)):02d}"] = q.astype(float)
    return pd.DataFrame(cols)


def _png(figure: Any, path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure)
    with atomic_path(path) as tmp:
        figure.savefig(tmp, format="png", dpi=110)


def _histograms(result: StudyResult, path: Path) -> None:
    from matplotlib.figure import Figure

    cols = result.quantities()
    nominal = _nominal_columns(result)
    shown = [k for k in cols if re.fullmatch(r"f\d+_hz", k)
             or k.endswith("_peak_transmissibility") or k.startswith("power_peak_W_at_")]
    n = len(shown)
    ncol = min(3, n)
    nrow = math.ceil(n / ncol)
    fig = Figure(figsize=(4.2 * ncol, 3.0 * nrow), layout="constrained")
    for i, key in enumerate(shown):
        ax = fig.add_subplot(nrow, ncol, i + 1)
        col = np.asarray(cols[key], dtype=float)
        col = col[np.isfinite(col)]
        ax.hist(col, bins=min(60, max(10, int(np.sqrt(col.size)))), color="#4a78b0")
        ax.axvline(nominal[key], color="k", ls="--", lw=1, label="nominal")
        lo, hi = np.quantile(col, [0.05, 0.95]) if col.size else (np.nan, np.nan)
        ax.axvspan(lo, hi, color="#f0a030", alpha=0.15, label="5–95 %")
        ax.set_title(key, fontsize=9)
        ax.tick_params(labelsize=8)
        if i == 0:
            ax.legend(fontsize=7)
    fig.suptitle(f"{result.settings.samples} samples, seed {result.seed}: "
                 + "; ".join(str(v) for v in result.variations), fontsize=9)
    _png(fig, path)


def _bands(result: StudyResult, path: Path) -> None:
    from matplotlib.figure import Figure

    f = result.settings.frequency_hz
    table = bands_table(result)
    sensors = list(result.figures.transmissibility)
    keys = [(f"{s}_transmissibility", f"|T| {s}", True) for s in sensors]
    keys += [(f"power_W_at_{v:g}_m_s", f"dissipated power at {v:g} m/s [W]", True)
             for v in result.settings.velocities_m_s]
    fig = Figure(figsize=(7.5, 2.6 * len(keys)), layout="constrained")
    for i, (key, label, logy) in enumerate(keys):
        ax = fig.add_subplot(len(keys), 1, i + 1)
        ax.fill_between(f, table[f"{key}_q05"], table[f"{key}_q95"], color="#4a78b0",
                        alpha=0.3, lw=0, label="5–95 %")
        ax.plot(f, table[f"{key}_q50"], color="#4a78b0", lw=1.2, label="median")
        ax.plot(f, table[f"{key}_nominal"], color="k", lw=0.8, ls="--", label="nominal")
        if logy:
            ax.set_yscale("log")
        ax.set_ylabel(label, fontsize=8)
        ax.tick_params(labelsize=8)
        if i == 0:
            ax.legend(fontsize=7)
    ax.set_xlabel("frequency [Hz]", fontsize=8)
    _png(fig, path)


def write_study(result: StudyResult, out_dir: str | Path, *, pictures: bool = True) -> list[Path]:
    """Write the study's files into ``out_dir`` (created); return their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    buf = io.StringIO()
    pd.DataFrame({"sample": np.arange(result.settings.samples), **result.quantities()}
                 ).to_csv(buf, index=False)
    write_text_atomic(out / "samples.csv", buf.getvalue())
    buf = io.StringIO()
    bands_table(result).to_csv(buf, index=False)
    write_text_atomic(out / "bands.csv", buf.getvalue())
    s = result.settings
    write_json_atomic(out / "STUDY.json", {
        "format": "sbcore-study/1",
        "samples": s.samples,
        "seed": result.seed,
        "variations": [{"name": v.name, "distribution": str(v.distribution)}
                       for v in result.variations],
        "frequency_hz": {"start": float(s.frequency_hz[0]), "stop": float(s.frequency_hz[-1]),
                         "points": int(s.frequency_hz.size)},
        "velocities_m_s": list(s.velocities_m_s),
        "statistics": statistics(result),
        "elapsed_s": result.elapsed_s,
        "model": damper_to_dict(result.model),
    })
    paths = [out / "samples.csv", out / "bands.csv", out / "STUDY.json"]
    if pictures:
        _histograms(result, out / "histograms.png")
        _bands(result, out / "bands.png")
        paths += [out / "histograms.png", out / "bands.png"]
    return paths
