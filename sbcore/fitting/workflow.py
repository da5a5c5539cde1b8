"""The seed paper's identification workflow (its Table 1 and Fig. 7).

For each cam eccentricity (constant base displacement amplitude), fit the bending
stiffness and the damping coefficient of the model to that level's recordings alone,
tabulate the values with the paper's error, and describe how they fall with the base
displacement by a power law ``p(e) = A e^b`` (Fig. 7).  A table of the same form is
made from any :class:`~sbcore.fitting.FitResult` (one row per recording).

With ``nonlinear=True`` :func:`paper_table` adds per level a nonlinear row: the
harmonic-balance model (:mod:`sbcore.fitting.nonlinear`) with the bending stiffness,
the damping coefficient and the paper's cubic-stiffness (beta, ``<arm>.cubic_k3_N_per_m3``)
and friction (gamma, ``<arm>.friction_slip_force_N``) coefficients, started from the
level's linear fit.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..atomic import write_text_atomic
from ..errors import InputError
from ..model import Damper
from .driver import fit
from .problem import paper_error, recording_labels
from .result import FitResult
from .spec import FitParameter, FreeSpec, _as_parameters, is_nonlinear_name

if TYPE_CHECKING:
    from ..recordings import SteppedSine

__all__ = [
    "ParameterCurve",
    "ParameterTable",
    "TableRow",
    "curves_csv_text",
    "paper_table",
    "parameter_curves",
    "result_table",
    "write_curves_csv",
    "write_text_atomic",
]


@dataclass(frozen=True)
class TableRow:
    """One row of a parameter table (one amplitude level and model kind).

    Attributes
    ----------
    label : str
        Recording label(s) of the level.
    test : str
        ``"cam"`` or ``"shaker"``.
    eccentricity_mm : float
        Cam eccentricity = base displacement amplitude [mm]; NaN for a shaker test.
    model : str
        ``"linear"`` or ``"nonlinear"``.
    absolute_error : float
        The paper's error (mean absolute transmissibility-magnitude difference within
        +/- 1 Hz of the measured resonances), dimensionless.
    parameters : mapping str -> float
        Fitted values by parameter name.
    standard_errors : mapping str -> float
    cost : float
        The fit's objective value.
    """

    label: str
    test: str
    eccentricity_mm: float
    model: str
    absolute_error: float
    parameters: Mapping[str, float]
    standard_errors: Mapping[str, float]
    cost: float


@dataclass(frozen=True)
class ParameterCurve:
    """A parameter against base displacement with a fitted power law (paper Fig. 7).

    Attributes
    ----------
    name : str
        Parameter name.
    base_displacement_mm : numpy.ndarray
        (n,) eccentricities [mm].
    values, standard_errors : numpy.ndarray
        (n,) fitted values and their standard errors.
    coefficient : float
        ``A`` of ``p(e) = A (e / 1 mm)^b``, in the parameter's unit.
    exponent : float
        ``b`` (negative: the parameter falls with the amplitude).
    """

    name: str
    base_displacement_mm: np.ndarray
    values: np.ndarray
    standard_errors: np.ndarray
    coefficient: float
    exponent: float

    def evaluate(self, base_displacement_mm: np.ndarray | float) -> np.ndarray:
        """The power law at base displacement amplitudes [mm]."""
        e = np.asarray(base_displacement_mm, dtype=float)
        return self.coefficient * e**self.exponent


@dataclass(frozen=True)
class ParameterTable:
    """Fitted parameters per amplitude level, in the form of the paper's Table 1."""

    rows: tuple[TableRow, ...]
    parameter_names: tuple[str, ...]

    def to_csv_text(self) -> str:
        """CSV: ``recording,test,eccentricity_mm,model,absolute_error,cost`` then each
        parameter and its ``<name>_se``; empty cells where a row lacks a parameter."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        head = ["recording", "test", "eccentricity_mm", "model", "absolute_error", "cost"]
        for n in self.parameter_names:
            head += [n, f"{n}_se"]
        w.writerow(head)
        for r in self.rows:
            line = [r.label, r.test, _num(r.eccentricity_mm), r.model, _num(r.absolute_error),
                    _num(r.cost)]
            for n in self.parameter_names:
                line += [_num(r.parameters.get(n)), _num(r.standard_errors.get(n))]
            w.writerow(line)
        return buf.getvalue()

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write :meth:`to_csv_text` atomically."""
        write_text_atomic(path, self.to_csv_text())

    def curves(self, model: str = "linear") -> tuple[ParameterCurve, ...]:
        """Power-law curves of every parameter against eccentricity (cam rows)."""
        return parameter_curves(self, model)


def _num(v: float | None) -> str:
    if v is None or not math.isfinite(v):
        return ""
    return f"{v:.6g}"




def _strip(key: str) -> tuple[str, str | None]:
    if key.endswith("]") and "[" in key:
        name, _, lab = key[:-1].partition("[")
        return name, lab
    return key, None


def result_table(result: FitResult, recordings: Sequence[SteppedSine]) -> ParameterTable:
    """One row per recording of a fit: shared values repeat, per-recording ones differ."""
    labels = result.recording_labels or recording_labels(recordings)
    names: list[str] = []
    for key in result.parameters:
        n = _strip(key)[0]
        if n not in names:
            names.append(n)
    rows = []
    for i, (lab, rec) in enumerate(zip(labels, recordings, strict=True)):
        vals, ses = {}, {}
        for key, v in result.parameters.items():
            n, which = _strip(key)
            if which is None or which == lab:
                vals[n] = v
                if key in result.standard_errors:
                    ses[n] = result.standard_errors[key]
        d = result.fitted_damper(i) if result.recording_dampers else result.damper
        # the fitted model carries the nonlinear elements it found
        rows.append(TableRow(lab, rec.test, _ecc(rec), "linear" if result.model == "linear"
                             else "nonlinear", paper_error(d, rec), vals, ses, result.cost))
    return ParameterTable(tuple(rows), tuple(names))


def _ecc(rec: SteppedSine) -> float:
    return float(rec.eccentricity_mm) if rec.eccentricity_mm is not None else float("nan")


def _levels(recordings: Sequence[SteppedSine]) -> list[tuple[float, list[int]]]:
    groups: dict[float, list[int]] = {}
    for i, rec in enumerate(recordings):
        if rec.eccentricity_mm is None:
            raise InputError("the per-eccentricity workflow needs cam recordings with "
                             "eccentricity_mm", file=rec.source, field="eccentricity_mm")
        groups.setdefault(round(float(rec.eccentricity_mm), 9), []).append(i)
    return sorted(groups.items())


def paper_table(
    damper: Damper,
    recordings: Sequence[SteppedSine],
    free: FreeSpec = None,
    *,
    seed: int = 0,
    nonlinear: bool = False,
    nonlinear_free: Sequence[FitParameter | str] | None = None,
    nonlinear_options: Mapping[str, object] | None = None,
    **fit_options: object,
) -> ParameterTable:
    """Fit ``free`` (default: bending stiffness and damping coefficient of every cable)
    separately for each cam eccentricity: the paper's Table 1.

    Parameters
    ----------
    damper : Damper
        Start model.
    recordings : sequence of SteppedSine
        Cam recordings; those with the same eccentricity are fitted together.
    free : optional
        As for :func:`sbcore.fitting.fit`; nonlinear names in it are used by the
        nonlinear rows only.
    seed : int
        Seed of the first level; level ``i`` uses ``seed + i``.
    nonlinear : bool
        Also fit the harmonic-balance model per level (a ``"nonlinear"`` row after each
        ``"linear"`` one), started from that level's linear values.
    nonlinear_free : sequence of FitParameter or str, optional
        The nonlinear parameters of those rows; default: those in ``free``, else
        :func:`sbcore.fitting.nonlinear.default_nonlinear_free` (the paper's beta and
        gamma of every arm).
    nonlinear_options : mapping, optional
        Extra :func:`~sbcore.fitting.fit` keywords for the nonlinear fits only (e.g.
        ``population``, ``generations``, ``model`` as configured
        :class:`~sbcore.fitting.problem.HarmonicBalance` settings).
    **fit_options
        Passed to :func:`sbcore.fitting.fit`.

    Returns
    -------
    ParameterTable
        Linear rows (and nonlinear rows) by increasing eccentricity.
    """
    if fit_options.pop("model", "linear") not in ("linear", None):
        nonlinear = True
    params = _as_parameters(damper, free)
    lin_free = [p for p in params if not is_nonlinear_name(damper, p.name)]
    nl_given = [p for p in params if is_nonlinear_name(damper, p.name)]
    if nonlinear:
        from .nonlinear import default_nonlinear_free

        if nonlinear_free is not None:
            nl_given = [p if isinstance(p, FitParameter) else FitParameter(p)
                        for p in nonlinear_free]
        elif not nl_given:
            nl_given = default_nonlinear_free(damper)
    nl_opts = {"model": "harmonic_balance", **dict(nonlinear_options or {})}
    rows: list[TableRow] = []
    names: list[str] = []
    labels = recording_labels(recordings)
    for i, (ecc, members) in enumerate(_levels(recordings)):
        recs = [recordings[j] for j in members]
        label = "+".join(labels[j] for j in members)
        r = fit(damper, recs, lin_free, seed=seed + i, **fit_options)  # type: ignore[arg-type]
        fits = [("linear", r, float(np.mean([paper_error(r.damper, rec) for rec in recs])))]
        if nonlinear:
            start = [FitParameter(p.name, p.lower, p.upper, p.free, p.tied_to, p.per_recording,
                                  r.parameters.get(p.name, p.value), p.ratio)
                     for p in lin_free]
            opts = {**fit_options, **nl_opts}
            rn = fit(damper, recs, start + nl_given, seed=seed + i, **opts)  # type: ignore[arg-type]
            fits.append(("nonlinear", rn, float(rn.paper_error)))
        for kind, res, err in fits:
            for n in res.parameters:
                if n not in names:
                    names.append(n)
            rows.append(TableRow(label, "cam", ecc, kind, err, dict(res.parameters),
                                 dict(res.standard_errors), res.cost))
    return ParameterTable(tuple(rows), tuple(names))


def parameter_curves(table: ParameterTable, model: str = "linear") -> tuple[ParameterCurve, ...]:
    """Fit ``p(e) = A e^b`` to each positive parameter of the ``model`` rows (Fig. 7).

    Weighted least squares on ``ln p`` against ``ln e`` with weights ``(p / se)^2``
    (equal weights where the standard errors are missing).
    """
    rows = [r for r in table.rows if r.model == model and math.isfinite(r.eccentricity_mm)]
    if len(rows) < 2:
        raise InputError("curves against base displacement need at least two amplitude levels")
    e = np.array([r.eccentricity_mm for r in rows])
    out = []
    for name in table.parameter_names:
        v = np.array([r.parameters.get(name, np.nan) for r in rows])
        se = np.array([r.standard_errors.get(name, np.nan) for r in rows])
        ok = np.isfinite(v) & (v > 0)
        if ok.sum() < 2:
            continue
        w = np.where(np.isfinite(se[ok]) & (se[ok] > 0), (v[ok] / se[ok]) ** 2, 1.0)
        w = w / w.max()
        A = np.c_[np.ones(ok.sum()), np.log(e[ok])] * np.sqrt(w)[:, None]
        coef, *_ = np.linalg.lstsq(A, np.log(v[ok]) * np.sqrt(w), rcond=None)
        out.append(ParameterCurve(name, e, v, se, float(np.exp(coef[0])), float(coef[1])))
    return tuple(out)


def curves_csv_text(curves: Sequence[ParameterCurve], points: int = 50) -> str:
    """Long-format CSV of the curves: ``parameter,base_displacement_mm,value,se,kind``
    with ``kind`` ``fitted`` (the table's values) or ``curve`` (the power law on a grid)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["parameter", "base_displacement_mm", "value", "standard_error", "kind"])
    for c in curves:
        for e, v, s in zip(c.base_displacement_mm, c.values, c.standard_errors, strict=True):
            w.writerow([c.name, _num(e), _num(v), _num(s), "fitted"])
        grid = np.geomspace(c.base_displacement_mm.min(), c.base_displacement_mm.max(), points)
        for e, v in zip(grid, c.evaluate(grid), strict=True):
            w.writerow([c.name, _num(e), _num(v), "", "curve"])
    return buf.getvalue()


def write_curves_csv(curves: Sequence[ParameterCurve], path: str | os.PathLike[str]) -> None:
    """Write :func:`curves_csv_text` atomically."""
    write_text_atomic(path, curves_csv_text(curves))
