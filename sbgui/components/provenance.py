"""What an export says about itself (Qt-free): units of every parameter, the nonlinear
elements, the software version, the date and the input files with their checksums."""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timezone

from sbcore.checksum import file_sha256
from sbcore.model import Damper
from sbcore.nonlinear import CubicStiffness, FrictionDamping, StrandFriction
from sbcore.parameters import get_parameter, parameter_names

from .results import FitRecord

__all__ = ["unit_of", "InputFile", "Provenance", "TableRow", "table_rows",
           "format_value"]

#: parameter-name endings and their units, longest first
_UNITS = (("_Nm_per_rad", "N m/rad"), ("_kg_m2", "kg m²"), ("_kg_m", "kg/m"),
          ("_Nm2", "N m²"), ("_rad_s", "rad/s"), ("_kg", "kg"), ("_m", "m"), ("_N", "N"),
          ("_N_m3", "N/m³"), ("_per_m", "1/m"), ("_hz", "Hz"), ("_s", "s"))


def unit_of(name: str) -> str:
    """The unit in a parameter name (``large.length_m`` -> ``"m"``; ``large.eta`` -> ``"1"``)."""
    field = name.split("[")[0].rpartition(".")[2]
    for end, unit in sorted(_UNITS, key=lambda u: -len(u[0])):
        if field.endswith(end):
            return unit
    return "1"


@dataclass(frozen=True)
class InputFile:
    path: str
    sha256: str  # "" when the file is missing


@dataclass(frozen=True)
class Provenance:
    """Software, date, project and input files of an export."""

    software: str
    written: str  # ISO 8601, UTC
    model: str
    project_file: str
    inputs: tuple[InputFile, ...]

    @classmethod
    def of(cls, project: object) -> Provenance:
        import sbcore

        inputs = []
        for e in project.recordings:  # type: ignore[attr-defined]
            try:
                digest = file_sha256(e.path)
            except OSError:
                digest = ""
            inputs.append(InputFile(e.path, digest))
        for m in project.missing_recordings:  # type: ignore[attr-defined]
            inputs.append(InputFile(m.path, ""))
        return cls(f"sbgui / sbcore {sbcore.__version__}",
                   datetime.now(timezone.utc).isoformat(timespec="seconds"),
                   project.damper.name,  # type: ignore[attr-defined]
                   project.path or "(untitled)", tuple(inputs))  # type: ignore[attr-defined]

    def lines(self) -> list[tuple[str, str]]:
        out = [("software", self.software), ("written", self.written), ("model", self.model),
               ("project", self.project_file)]
        out += [("input", f"{f.path}  sha256:{f.sha256 or '(missing)'}") for f in self.inputs]
        return out


@dataclass(frozen=True)
class TableRow:
    """One exported parameter.

    Attributes
    ----------
    name, unit : str
    value : float or str
        The model's value (a number, or text such as thresholds "0.08/0.16/0.32").
    fit_value, standard_error : float
        The latest fit's value and standard error (NaN: not fitted / not estimated).
    status : str
        ``"model"``; ``"fitted, applied"``; ``"fitted, not applied"``; ``"cancelled fit,
        not applied"``; ``"nonlinear element"``.
    """

    name: str
    unit: str
    value: float | str
    fit_value: float
    standard_error: float
    status: str


def format_value(v: float | str) -> str:
    """Numbers with full precision (``repr``), ``inf`` spelled out, NaN empty."""
    if isinstance(v, str):
        return v
    if math.isnan(v):
        return ""
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(float(v))


def _fit_status(fit: FitRecord, damper: Damper, name: str, value: float) -> str:
    try:
        current = get_parameter(damper, name)
    except (ValueError, KeyError):
        current = math.nan
    applied = current == value or (math.isfinite(current) and math.isfinite(value)
                                   and abs(current - value) <= 1e-12 * max(abs(value), 1e-300))
    if applied:
        return "fitted, applied"
    return "cancelled fit, not applied" if fit.stopped else "fitted, not applied"


def _element_rows(damper: Damper) -> list[TableRow]:
    rows = []
    nan = math.nan
    for i, e in enumerate(damper.nonlinear):
        base = f"nonlinear[{i}].{type(e).__name__}.{e.arm}"
        if isinstance(e, StrandFriction):
            rows.append(TableRow(f"{base}.slip_fraction", "1", e.slip_fraction, nan, nan,
                                 "nonlinear element"))
            rows.append(TableRow(f"{base}.slip_curvature_per_m", "1/m",
                                 "/".join(repr(float(k)) for k in e.thresholds), nan, nan,
                                 "nonlinear element"))
        elif isinstance(e, (CubicStiffness, FrictionDamping)):
            where = "end node" if e.node is None else f"node {e.node}"
            where += " rotation" if e.rotation else ""
            if isinstance(e, CubicStiffness):
                rows.append(TableRow(f"{base}.k3 ({where})",
                                     "N m/rad³" if e.rotation else "N/m³", e.k3, nan, nan,
                                     "nonlinear element"))
            else:
                rows.append(TableRow(f"{base}.slip_force ({where})",
                                     "N m" if e.rotation else "N", e.slip_force, nan, nan,
                                     "nonlinear element"))
        else:
            rows.append(TableRow(base, "", repr(e), nan, nan, "nonlinear element"))
    return rows


def table_rows(damper: Damper, fit: FitRecord | None) -> list[TableRow]:
    """Every parameter of ``damper`` (and its nonlinear elements), with the latest fit."""
    rows = []
    fitted = dict(fit.parameters) if fit is not None else {}
    errors = dict(fit.standard_errors) if fit is not None else {}
    for name in parameter_names(damper):
        value = get_parameter(damper, name)
        if name in fitted:
            rows.append(TableRow(name, unit_of(name), value, fitted[name],
                                 errors.get(name, math.nan),
                                 _fit_status(fit, damper, name, fitted[name])))
        else:
            rows.append(TableRow(name, unit_of(name), value, math.nan, math.nan, "model"))
    for key, v in fitted.items():  # per-recording results: one row per recording
        if "[" in key:
            rows.append(TableRow(key, unit_of(key), math.nan, v, errors.get(key, math.nan),
                                 "cancelled fit, per recording" if fit.stopped
                                 else "fitted per recording"))
    return rows + _element_rows(damper)
