"""Qt-free fit set-up: the parameter table and the genetic-algorithm settings.

Rows use the parameter names of ``docs/formats.md``.  They translate to
:class:`sbcore.fitting.spec.FitParameter` for the engine; bounds default to the engine's
:func:`sbcore.fitting.spec.default_bounds`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

from sbcore.errors import InputError
from sbcore.model import Damper
from sbcore.parameters import default_free_parameters, get_parameter, parameter_names

from .json_reader import JsonReader

__all__ = ["FitParameterRow", "GASettings", "FitSetup", "default_setup"]

#: bounds offered for parameters whose model value gives none (zero or infinite)
_FALLBACK_BOUNDS = {
    "rotational_stiffness_Nm_per_rad": (10.0, 1.0e5),
    "mass_kg": (0.0, 0.05),
}


@dataclass(frozen=True)
class FitParameterRow:
    """One row of the fit parameter table.

    Attributes
    ----------
    name : str
        ``<owner>.<field>`` parameter name, unit in the name.
    value : float
        The model's current value (start value of a free parameter).
    lower, upper : float
        Search bounds in the parameter's unit.
    free : bool
        Searched by the fit (True) or held at ``value``.
    per_recording : bool
        One value per recording (e.g. bending stiffness per cam eccentricity).
    """

    name: str
    value: float
    lower: float
    upper: float
    free: bool = False
    per_recording: bool = False

    def checked(self) -> FitParameterRow:
        """This row, or an :class:`InputError` naming the field that is wrong."""
        if not (math.isfinite(self.lower) and math.isfinite(self.upper)):
            raise InputError("bounds must be finite numbers", field=self.name)
        if self.lower >= self.upper:
            raise InputError(f"lower bound {self.lower:g} must be below upper bound "
                             f"{self.upper:g}", field=self.name)
        if self.per_recording and not self.free:
            raise InputError("a per-recording parameter must also be free", field=self.name)
        return self


@dataclass(frozen=True)
class GASettings:
    """Genetic-algorithm settings.

    Attributes
    ----------
    population : int
        Individuals per generation.
    generations : int
        Most generations.
    seed : int
        Random seed; the same seed reproduces the fit.
    patience : int
        Generations without improvement before the search stops early.
    """

    population: int = 40
    generations: int = 60
    seed: int = 1
    patience: int = 12


def _bounds(damper: Damper, name: str, value: float) -> tuple[float, float]:
    # imported here: the fitting package is optional for the rest of the GUI
    from sbcore.fitting.spec import ParameterError, default_bounds

    try:
        return default_bounds(damper, name)
    except ParameterError:
        key = name.rpartition(".")[2]
        if key in _FALLBACK_BOUNDS:
            return _FALLBACK_BOUNDS[key]
        return (value - 1.0, value + 1.0) if math.isfinite(value) else (0.0, 1.0)


def default_setup(damper: Damper) -> tuple[FitParameterRow, ...]:
    """Every parameter of ``damper``; the engine's default free set is ticked."""
    free = set(default_free_parameters(damper))
    rows = []
    for name in parameter_names(damper):
        value = get_parameter(damper, name)
        lower, upper = _bounds(damper, name, value)
        rows.append(FitParameterRow(name, value, lower, upper, free=name in free))
    return tuple(rows)


@dataclass(frozen=True)
class FitSetup:
    """The whole set-up of a fit: parameter rows plus GA settings."""

    rows: tuple[FitParameterRow, ...]
    settings: GASettings = field(default_factory=GASettings)

    @classmethod
    def for_model(cls, damper: Damper, settings: GASettings | None = None) -> FitSetup:
        return cls(default_setup(damper), settings or GASettings())

    def synced(self, damper: Damper) -> FitSetup:
        """Rows re-read from ``damper``: new names added, user bounds and ticks kept."""
        old = {r.name: r for r in self.rows}
        rows = []
        for fresh in default_setup(damper):
            mine = old.get(fresh.name)
            if mine is None:
                rows.append(fresh)
            else:
                rows.append(replace(mine, value=fresh.value))
        return replace(self, rows=tuple(rows))

    def with_row(self, row: FitParameterRow) -> FitSetup:
        return replace(self, rows=tuple(row if r.name == row.name else r for r in self.rows))

    def row(self, name: str) -> FitParameterRow:
        for r in self.rows:
            if r.name == name:
                return r
        raise KeyError(name)

    @property
    def free_names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.rows if r.free)

    def fit_parameters(self) -> list[Any]:
        """The free rows as :class:`sbcore.fitting.spec.FitParameter` (checked)."""
        from sbcore.fitting.spec import FitParameter

        out = []
        for r in self.rows:
            if not r.free:
                continue
            r.checked()
            out.append(FitParameter(r.name, lower=r.lower, upper=r.upper, free=True,
                                    per_recording=r.per_recording))
        if not out:
            raise InputError("tick at least one parameter as free", field="free")
        return out

    # --- persistence -------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {
            "settings": {"population": self.settings.population,
                         "generations": self.settings.generations,
                         "seed": self.settings.seed,
                         "patience": self.settings.patience},
            "parameters": [
                {"name": r.name, "lower": r.lower, "upper": r.upper, "free": r.free,
                 "per_recording": r.per_recording}
                for r in self.rows
            ],
        }

    @classmethod
    def from_dict(cls, data: Any, damper: Damper, reader: JsonReader | None = None,
                  field: str = "fit_setup") -> FitSetup:
        """From :meth:`to_dict` JSON; every wrong type raises ``reader.error`` naming it."""
        rd = reader or JsonReader()
        data = rd.obj(data, field)
        where = f"{field}.settings"
        s = rd.obj(rd.get(data, "settings", field, {}), where)
        settings = GASettings(rd.integer(s, "population", where, 40, minimum=4, maximum=100_000),
                              rd.integer(s, "generations", where, 60, minimum=1,
                                         maximum=1_000_000),
                              rd.integer(s, "seed", where, 1, minimum=0, maximum=2**63 - 1),
                              rd.integer(s, "patience", where, 12, minimum=1,
                                         maximum=1_000_000))
        saved: dict[str, tuple[float, float, bool, bool]] = {}
        for i, raw in enumerate(rd.array(rd.get(data, "parameters", field, []),
                                         f"{field}.parameters")):
            where = f"{field}.parameters[{i}]"
            p = rd.obj(raw, where)
            saved[rd.string(p, "name", where)] = (
                rd.number(p, "lower", where), rd.number(p, "upper", where),
                rd.boolean(p, "free", where, False), rd.boolean(p, "per_recording", where, False))
        rows = []
        for r in default_setup(damper):
            p = saved.get(r.name)
            if p is not None:
                r = replace(r, lower=p[0], upper=p[1], free=p[2], per_recording=p[3])
            rows.append(r)
        return cls(tuple(rows), settings)
