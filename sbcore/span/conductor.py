"""The conductor and its span: frozen dataclasses and the ``sbcore-conductor/1`` file.

One file describes a conductor (mass, diameter, strength, bending stiffness, outer wires,
self-damping) and the span it is strung on (tension, length, damper positions, wind model,
frequency range, endurance limit); format in ``shared/spec/formats.md`` §6, physics in
``docs/span.md``.  All quantities SI.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union

import numpy as np

from ..atomic import write_json_atomic
from ..errors import InputError
from ..jsonfile import MISSING, FieldReader, describe_json_value

__all__ = [
    "CONDUCTOR_FORMAT",
    "ConductorError",
    "FotiMartinelliDamping",
    "PowerLawDamping",
    "SelfDamping",
    "Wind",
    "FrequencyGrid",
    "Limit",
    "Conductor",
    "SpanCase",
    "span_from_dict",
    "span_to_dict",
    "load_span",
    "save_span",
    "conductor_library",
]

CONDUCTOR_FORMAT = "sbcore-conductor/1"
WIND_MODELS = ("cigre", "diana_falco")


class ConductorError(InputError):
    """A conductor / span file or value is invalid."""


@dataclass(frozen=True)
class FotiMartinelliDamping:
    """Foti & Martinelli (2018) self-damping: microslip / gross-slip of the strands.

    Parameters
    ----------
    alpha_per_m : float
        Coefficient of the limit curvature chi0 = alpha T / RTS [1/m].
    """

    alpha_per_m: float


@dataclass(frozen=True)
class PowerLawDamping:
    """Empirical self-damping P_c = k Y^l f^m / (T/1000)^n [W/m] (Y in m, f in Hz, T in N).

    E.g. Noiseux (1991) l, m, n = 2.44, 5.63, 2.76.
    """

    k: float
    l: float  # noqa: E741 -- the literature's name
    m: float
    n: float


SelfDamping = Union[FotiMartinelliDamping, PowerLawDamping]


@dataclass(frozen=True)
class Wind:
    """Wind power input model.

    Parameters
    ----------
    model : str
        ``"cigre"`` (CIGRE / Foti--Martinelli polynomial) or ``"diana_falco"``.
    turbulence_intensity : float
        I_v (0 = laminar); reduces the power by 1 / sqrt(1 + (I_v/0.09)^2).
    strouhal : float
        Strouhal number St: wind speed U = f D / St.
    """

    model: str = "cigre"
    turbulence_intensity: float = 0.0
    strouhal: float = 0.2


@dataclass(frozen=True)
class FrequencyGrid:
    """Frequencies of the study, start..stop inclusive in steps [Hz]."""

    start: float = 5.0
    stop: float = 50.0
    step: float = 0.5

    @property
    def frequency_hz(self) -> np.ndarray:
        n = int(math.floor((self.stop - self.start) / self.step + 1e-9)) + 1
        return self.start + self.step * np.arange(n)


@dataclass(frozen=True)
class Limit:
    """The endurance limit the span is checked against (one of the two, or none).

    Parameters
    ----------
    strain_pkpk_microstrain : float or None
        Peak-to-peak outer-wire strain at the clamp [µε].
    yb_pkpk_m : float or None
        Peak-to-peak bending amplitude Y_b at 89 mm from the clamp [m].
    """

    strain_pkpk_microstrain: float | None = None
    yb_pkpk_m: float | None = None


@dataclass(frozen=True)
class Conductor:
    """The conductor's own properties.

    Parameters
    ----------
    name : str
    mass_per_length_kg_m : float
        m [kg/m].
    diameter_m : float
        D [m].
    rts_N : float
        Rated tensile strength [N].
    bending_stiffness_min_Nm2, bending_stiffness_max_Nm2 : float
        EI_min (wires slipping) and EI_max (wires stuck) [N m^2].
    outer_wire_diameter_m : float
        d [m].
    wire_modulus_Pa : float
        E of the outer wires [Pa].
    self_damping : FotiMartinelliDamping or PowerLawDamping
    notes : str
        Sources of the data (free text).
    """

    name: str
    mass_per_length_kg_m: float
    diameter_m: float
    rts_N: float
    bending_stiffness_min_Nm2: float
    bending_stiffness_max_Nm2: float
    outer_wire_diameter_m: float
    wire_modulus_Pa: float
    self_damping: SelfDamping
    notes: str = ""


@dataclass(frozen=True)
class SpanCase:
    """A conductor strung on a span, with its dampers, wind and limit.

    Parameters
    ----------
    conductor : Conductor
    tension_N : float
        Everyday tension T [N].
    span_m : float
        Span length L [m].
    damper_positions_m : tuple of float
        Distance of each damper from its span-end clamp [m]; two entries = one damper at
        each end.
    wind : Wind
    frequencies : FrequencyGrid
    limit : Limit
    name : str
        The file's name (defaults to the conductor's).
    tension_percent_rts : float or None
        The tension as given in the file, when given as % RTS (kept for saving).
    """

    conductor: Conductor
    tension_N: float
    span_m: float
    damper_positions_m: tuple[float, ...] = ()
    wind: Wind = field(default_factory=Wind)
    frequencies: FrequencyGrid = field(default_factory=FrequencyGrid)
    limit: Limit = field(default_factory=Limit)
    name: str = ""
    tension_percent_rts: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "damper_positions_m", tuple(float(x) for x in self.damper_positions_m))

    @property
    def wave_speed_m_s(self) -> float:
        """c = sqrt(T/m) [m/s]."""
        return math.sqrt(self.tension_N / self.conductor.mass_per_length_kg_m)

    @property
    def wave_impedance_N_s_m(self) -> float:
        """Z0 = sqrt(T m) [N s/m]."""
        return math.sqrt(self.tension_N * self.conductor.mass_per_length_kg_m)

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.frequencies.frequency_hz


# ---------------------------------------------------------------------------------------
# reading


class _Reader(FieldReader):
    """The shared field reader, raising :class:`ConductorError`; a null number is absent."""

    def __init__(self, source: str | None) -> None:
        super().__init__(source, ConductorError)

    def number(self, d: Mapping[str, Any], key: str, path: str = "", *, default: Any = MISSING,
               positive: bool = False, nonnegative: bool = False, nullable: bool = False) -> Any:
        if d.get(key) is None:  # absent, or null (conductor files write null for "not given")
            if default is MISSING:
                raise self.fail(f"{path}.{key}" if path else key, "is missing")
            return default
        return super().number(d, key, path, default=default, positive=positive,
                              nonnegative=nonnegative, nullable=nullable)

    def string(self, d: Mapping[str, Any], key: str, path: str = "", default: Any = MISSING) -> str:
        return super().string(d, key, path, default)


def _self_damping(rd: _Reader, raw: Any) -> SelfDamping:
    d = rd.obj(raw, "self_damping")
    model = rd.string(d, "model", "self_damping")
    if model == "foti_martinelli":
        return FotiMartinelliDamping(rd.number(d, "alpha_per_m", "self_damping", positive=True))
    if model == "power_law":
        return PowerLawDamping(*(rd.number(d, key, "self_damping", positive=True) for key in "klmn"))
    raise rd.fail("self_damping.model", f"unknown self-damping model {model!r} "
                  "(use 'foti_martinelli' or 'power_law')")


def span_from_dict(data: Any, source: str | os.PathLike[str] | None = None) -> SpanCase:
    """Build and validate a :class:`SpanCase` from parsed ``sbcore-conductor/1`` JSON.

    Raises
    ------
    ConductorError
        Naming the file and the field.
    """
    rd = _Reader(None if source is None else str(source))
    d = rd.obj(data, "")
    fmt = d.get("format", MISSING)
    if fmt is MISSING:
        raise rd.fail("format", f"is missing (expected {CONDUCTOR_FORMAT!r})")
    if fmt != CONDUCTOR_FORMAT:
        raise rd.fail("format", f"unknown format {fmt!r} (expected {CONDUCTOR_FORMAT!r})")
    name = rd.string(d, "name", default="")
    ei_min = rd.number(d, "bending_stiffness_min_Nm2", positive=True)
    ei_max = rd.number(d, "bending_stiffness_max_Nm2", positive=True)
    if ei_max < ei_min:
        raise rd.fail("bending_stiffness_max_Nm2", f"must be at least bending_stiffness_min_Nm2 "
                      f"({ei_min:g}), got {ei_max:g}")
    if "self_damping" not in d:
        raise rd.fail("self_damping", "is missing")
    conductor = Conductor(
        name=name,
        mass_per_length_kg_m=rd.number(d, "mass_per_length_kg_m", positive=True),
        diameter_m=rd.number(d, "diameter_m", positive=True),
        rts_N=rd.number(d, "rts_N", positive=True),
        bending_stiffness_min_Nm2=ei_min,
        bending_stiffness_max_Nm2=ei_max,
        outer_wire_diameter_m=rd.number(d, "outer_wire_diameter_m", positive=True),
        wire_modulus_Pa=rd.number(d, "wire_modulus_Pa", positive=True),
        self_damping=_self_damping(rd, d["self_damping"]),
        notes=rd.string(d, "notes", default=""),
    )
    has_n, has_pct = d.get("tension_N") is not None, d.get("tension_percent_rts") is not None
    if has_n and has_pct:
        raise rd.fail("tension_N", "give either tension_N or tension_percent_rts, not both")
    pct = None
    if has_n:
        tension = rd.number(d, "tension_N", positive=True)
    elif has_pct:
        pct = rd.number(d, "tension_percent_rts", positive=True)
        if pct >= 100:
            raise rd.fail("tension_percent_rts", f"must be below 100, got {pct:g}")
        tension = pct / 100.0 * conductor.rts_N
    else:
        raise rd.fail("tension_N", "is missing (give tension_N or tension_percent_rts)")
    if tension >= conductor.rts_N:
        raise rd.fail("tension_N", f"must be below rts_N ({conductor.rts_N:g}), got {tension:g}")
    span = rd.number(d, "span_m", positive=True)
    raw_pos = d.get("damper_positions_m", [])
    if not isinstance(raw_pos, list):
        raise rd.fail("damper_positions_m", f"must be a list of numbers, got {describe_json_value(raw_pos)}")
    positions = []
    for i, x in enumerate(raw_pos):
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise rd.fail(f"damper_positions_m[{i}]", f"must be a number, got {describe_json_value(x)}")
        if not 0 < x < span / 2:
            raise rd.fail(f"damper_positions_m[{i}]", f"must lie between 0 and half the span "
                          f"({span / 2:g} m), got {x:g}")
        positions.append(float(x))
    w = rd.obj(d.get("wind", {}), "wind")
    model = rd.string(w, "model", "wind", default="cigre")
    if model not in WIND_MODELS:
        raise rd.fail("wind.model", f"unknown wind model {model!r} (use 'cigre' or 'diana_falco')")
    wind = Wind(model, rd.number(w, "turbulence_intensity", "wind", default=0.0, nonnegative=True),
                rd.number(w, "strouhal", "wind", default=0.2, positive=True))
    fr = rd.obj(d.get("frequency_hz", {}), "frequency_hz")
    grid = FrequencyGrid(rd.number(fr, "start", "frequency_hz", default=5.0, positive=True),
                         rd.number(fr, "stop", "frequency_hz", default=50.0, positive=True),
                         rd.number(fr, "step", "frequency_hz", default=0.5, positive=True))
    if grid.stop < grid.start:
        raise rd.fail("frequency_hz.stop", f"must be at least start ({grid.start:g}), got {grid.stop:g}")
    if len(grid.frequency_hz) > 100_000:
        raise rd.fail("frequency_hz.step", "gives more than 100000 frequencies")
    lim = rd.obj(d.get("limit", {}), "limit")
    limit = Limit(rd.number(lim, "strain_pkpk_microstrain", "limit", default=None, positive=True),
                  rd.number(lim, "yb_pkpk_m", "limit", default=None, positive=True))
    return SpanCase(conductor, tension, span, tuple(positions), wind, grid, limit, name, pct)


def load_span(path: str | os.PathLike[str]) -> SpanCase:
    """Read a ``sbcore-conductor/1`` JSON file.

    Raises
    ------
    ConductorError
        Unreadable file, bad JSON (with its line) or an invalid field (named).
    """
    from ..jsonfile import read_json_file

    p = Path(path)
    data = read_json_file(p, error=ConductorError)  # regular file, size limit, deep JSON
    try:
        return span_from_dict(data, p)
    except RecursionError:
        raise ConductorError("is not a conductor file: nested too deeply", file=str(p)) from None


def span_to_dict(case: SpanCase) -> dict[str, Any]:
    """The ``sbcore-conductor/1`` JSON object of ``case`` (inverse of :func:`span_from_dict`)."""
    c = case.conductor
    sd: dict[str, Any]
    if isinstance(c.self_damping, FotiMartinelliDamping):
        sd = {"model": "foti_martinelli", "alpha_per_m": c.self_damping.alpha_per_m}
    else:
        s = c.self_damping
        sd = {"model": "power_law", "k": s.k, "l": s.l, "m": s.m, "n": s.n}
    out: dict[str, Any] = {
        "format": CONDUCTOR_FORMAT,
        "name": case.name or c.name,
        "mass_per_length_kg_m": c.mass_per_length_kg_m,
        "diameter_m": c.diameter_m,
        "rts_N": c.rts_N,
        "bending_stiffness_min_Nm2": c.bending_stiffness_min_Nm2,
        "bending_stiffness_max_Nm2": c.bending_stiffness_max_Nm2,
        "outer_wire_diameter_m": c.outer_wire_diameter_m,
        "wire_modulus_Pa": c.wire_modulus_Pa,
        "self_damping": sd,
    }
    if case.tension_percent_rts is not None:
        out["tension_percent_rts"] = case.tension_percent_rts
    else:
        out["tension_N"] = case.tension_N
    out.update({
        "span_m": case.span_m,
        "damper_positions_m": list(case.damper_positions_m),
        "wind": {"model": case.wind.model, "turbulence_intensity": case.wind.turbulence_intensity,
                 "strouhal": case.wind.strouhal},
        "frequency_hz": {"start": case.frequencies.start, "stop": case.frequencies.stop,
                         "step": case.frequencies.step},
        "limit": {k: v for k, v in (("strain_pkpk_microstrain", case.limit.strain_pkpk_microstrain),
                                    ("yb_pkpk_m", case.limit.yb_pkpk_m)) if v is not None},
    })
    if c.notes:
        out["notes"] = c.notes
    return out


def save_span(case: SpanCase, path: str | os.PathLike[str]) -> None:
    """Write ``case`` as ``sbcore-conductor/1`` JSON, atomically."""
    write_json_atomic(path, span_to_dict(case))


@functools.cache  # read once per process: every new or opened project asks for it
def conductor_library() -> tuple[SpanCase, ...]:
    """The bundled conductor library (``resources/conductors/*.json``), sorted by name."""
    from ..resources import resource_path

    folder = resource_path("conductors")
    cases = [load_span(p) for p in sorted(folder.glob("*.json"))]
    return tuple(sorted(cases, key=lambda c: c.name))
