"""Which model parameters a fit varies, within which bounds, and how they map to dampers.

A fit is described by a set of :class:`FitParameter`; names are those of
``docs/formats.md`` (resolved through :mod:`sbcore.parameters`).  A parameter
is *free* (searched within ``[lower, upper]``), *fixed* (held at ``value`` or the model's
value) or *tied* (always equal to ``ratio`` times another parameter).  A free parameter
with ``per_recording=True`` gets one value per recording (e.g. the paper's bending
stiffness per cam eccentricity); the others are shared by all recordings.

:class:`ParameterLayout` turns this into the search vector of the genetic algorithm:
coordinates are ``log(value)`` for parameters whose lower bound is positive and the
value itself otherwise, so that relative changes of stiffness or damping are searched
evenly.

Nonlinear parameters of the harmonic-balance model (:mod:`sbcore.fitting.nonlinear`) are
addressed the same way, per arm: ``<arm>.cubic_k3_N_per_m3``, ``<arm>.friction_slip_force_N``,
``<arm>.strand_slip_fraction``, ``<arm>.strand_slip_curvature_per_m`` and
``<arm>.strand_slip_spread`` (:data:`NONLINEAR_KEYS`).  They are not fields of a :class:`~sbcore.model.Damper`: the
layout keeps them apart (:meth:`ParameterLayout.nonlinear_values`) and their model value
is 0 (no nonlinearity) unless fixed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .. import parameters as _params
from ..errors import InputError
from ..model import Damper

__all__ = [
    "NONLINEAR_KEYS",
    "FitParameter",
    "ParameterError",
    "ParameterLayout",
    "default_bounds",
    "is_nonlinear_name",
    "nonlinear_parameter_names",
    "parse_free_option",
    "resolve_parameters",
]

#: default bounds of the damping coefficients, by name suffix
DAMPING_BOUNDS = {"eta": (1e-3, 1.0), "eta_i_rad_s": (0.05, 60.0)}
#: default bounds of other positive parameters: value / FACTOR .. value * FACTOR
BOUND_FACTOR = 4.0
#: per-arm nonlinear parameters of the harmonic-balance model (key -> meaning)
NONLINEAR_KEYS = (
    "cubic_k3_N_per_m3",  # paper's beta (eqs. 15/19): cubic spring on the weight node deflection
    "friction_slip_force_N",  # paper's gamma (eq. 21): Coulomb slip force, weight node
    "strand_slip_fraction",  # strand friction: fraction of EI carried by the sliders (0..1)
    "strand_slip_curvature_per_m",  # strand friction: slip curvature threshold [1/m]
    # strand friction: ratio s >= 1 of the outer sliders' thresholds to the middle one's
    # (three sliders at kappa/s, kappa, kappa*s); 0 / unset: the harmonic balance's setting
    "strand_slip_spread",
)
#: default bounds of the nonlinear parameters (the cubic coefficient has none: its sign
#: and scale depend on the damper)
NONLINEAR_BOUNDS = {
    "friction_slip_force_N": (0.0, 1.0),
    "strand_slip_fraction": (0.0, 0.95),
    "strand_slip_curvature_per_m": (0.01, 10.0),
    "strand_slip_spread": (1.0, 10.0),
}


def is_nonlinear_name(damper: Damper, name: str) -> bool:
    """Whether ``name`` is a nonlinear parameter (:data:`NONLINEAR_KEYS`) of an arm."""
    owner, sep, key = name.rpartition(".")
    return bool(sep) and key in NONLINEAR_KEYS and any(a.name == owner for a in damper.arms)


def nonlinear_parameter_names(damper: Damper) -> tuple[str, ...]:
    """Every nonlinear parameter name of ``damper`` (5 per arm)."""
    return tuple(f"{a.name}.{k}" for a in damper.arms for k in NONLINEAR_KEYS)


def _known_names(damper: Damper) -> tuple[str, ...]:
    return tuple(_params.parameter_names(damper)) + nonlinear_parameter_names(damper)


class ParameterError(InputError):
    """A fit parameter specification is invalid (name, bounds, tie)."""


@dataclass(frozen=True)
class FitParameter:
    """One model parameter in a fit.

    Parameters
    ----------
    name : str
        A name of ``docs/formats.md``, e.g. ``"large.bending_stiffness_Nm2"``.
    lower, upper : float or None
        Search bounds in the parameter's unit; ``None`` takes :func:`default_bounds`.
    free : bool
        Searched (True) or held fixed (False).
    tied_to : str or None
        Name of another parameter; this one is then always ``ratio * that``.
    per_recording : bool
        One value per recording instead of one shared value.
    value : float or None
        Start value (free) or held value (fixed); ``None`` takes the model's value.
    ratio : float
        Factor of a tie.
    scale : float
        Unit of the search coordinate of a parameter searched in linear space (lower
        bound <= 0): the search sees ``value / scale``.  Positive parameters are
        searched in log space and ignore it.
    """

    name: str
    lower: float | None = None
    upper: float | None = None
    free: bool = True
    tied_to: str | None = None
    per_recording: bool = False
    value: float | None = None
    ratio: float = 1.0
    scale: float = 1.0


def default_bounds(damper: Damper, name: str) -> tuple[float, float]:
    """Default search bounds of parameter ``name`` of ``damper``.

    Damping coefficients get the wide ranges of :data:`DAMPING_BOUNDS`, nonlinear ones
    those of :data:`NONLINEAR_BOUNDS` (none for ``cubic_k3_N_per_m3``); other positive
    parameters ``value / 4 .. value * 4``.  A zero, negative or infinite model value has
    no default: give explicit bounds.
    """
    key = name.rpartition(".")[2]
    if is_nonlinear_name(damper, name):
        if key in NONLINEAR_BOUNDS:
            return NONLINEAR_BOUNDS[key]
        raise ParameterError(
            f"parameter {name!r} has no default bounds (its sign and scale depend on the "
            "damper); give explicit bounds NAME=LO:HI"
        )
    value = _params.get_parameter(damper, name)
    if key in DAMPING_BOUNDS:
        return DAMPING_BOUNDS[key]
    if not np.isfinite(value) or value <= 0:
        raise ParameterError(
            f"parameter {name!r} has model value {value!r}; give explicit bounds NAME=LO:HI"
        )
    return value / BOUND_FACTOR, value * BOUND_FACTOR


def parse_free_option(text: str) -> FitParameter:
    """Parse a command-line ``NAME=LO:HI`` (or bare ``NAME``) into a free parameter."""
    name, sep, rng = text.partition("=")
    name = name.strip()
    if not name:
        raise ParameterError(f"--free {text!r}: expected NAME=LO:HI")
    if not sep:
        return FitParameter(name)
    lo, colon, hi = rng.partition(":")
    if not colon:
        raise ParameterError(f"--free {text!r}: bounds must be LO:HI")
    try:
        lower, upper = float(lo), float(hi)
    except ValueError:
        raise ParameterError(f"--free {text!r}: bounds LO:HI must be numbers") from None
    return FitParameter(name, lower, upper)


FreeSpec = Sequence["FitParameter | str"] | Mapping[str, "tuple[float, float]"] | None


def _as_parameters(damper: Damper, free: FreeSpec) -> list[FitParameter]:
    if free is None:
        return [FitParameter(n) for n in _params.default_free_parameters(damper)]
    if isinstance(free, Mapping):
        return [FitParameter(n, float(b[0]), float(b[1])) for n, b in free.items()]
    out = []
    for p in free:
        if isinstance(p, FitParameter):
            out.append(p)
        elif isinstance(p, str):
            out.append(FitParameter(p))
        else:
            raise ParameterError(f"free parameters must be names or FitParameter, got {p!r}")
    return out


@dataclass(frozen=True)
class _Coordinate:
    """One search coordinate: a free parameter (for one recording or all)."""

    name: str  # model parameter name
    label: str  # result key: name, or name[recording]
    recording: int | None  # None: shared
    log: bool
    lower: float
    upper: float
    start: float
    scale: float = 1.0


@dataclass(frozen=True)
class ParameterLayout:
    """The search vector of a fit and its mapping to per-recording dampers.

    Attributes
    ----------
    damper : Damper
        The base model (fixed values already applied).
    recording_labels : tuple of str
        One label per recording (used in per-recording result keys ``name[label]``).
    coordinates : tuple
        Free coordinates, in search-vector order.
    ties : tuple of (str, str, float)
        ``(name, tied_to, ratio)``.
    nonlinear_fixed : tuple of (str, float)
        Fixed nonlinear parameters (not fields of ``damper``); unlisted ones are 0.
    """

    damper: Damper
    recording_labels: tuple[str, ...]
    coordinates: tuple[_Coordinate, ...]
    ties: tuple[tuple[str, str, float], ...]
    nonlinear_fixed: tuple[tuple[str, float], ...] = ()

    @classmethod
    def fixed(cls, damper: Damper, recording_labels: Sequence[str]) -> ParameterLayout:
        """A layout with nothing searched: the model as it is (evaluation only)."""
        return cls(damper, tuple(recording_labels), (), ())

    # -- nonlinear parameters -----------------------------------------------------
    def base_value(self, name: str) -> float:
        """Value of ``name`` when not searched: the model's (or the fixed nonlinear one)."""
        if is_nonlinear_name(self.damper, name):
            return float(dict(self.nonlinear_fixed).get(name, 0.0))
        return _params.get_parameter(self.damper, name)

    @property
    def has_nonlinear(self) -> bool:
        """Whether any searched, tied or fixed parameter is a nonlinear one."""
        names = [c.name for c in self.coordinates] + [t[0] for t in self.ties]
        return bool(self.nonlinear_fixed) or any(is_nonlinear_name(self.damper, n) for n in names)

    def nonlinear_values(self, x: np.ndarray, recording: int) -> dict[str, float]:
        """Nonlinear parameter name -> value (fixed ones included) for one recording."""
        out = dict(self.nonlinear_fixed)
        out.update({n: v for n, v in self.values(x, recording).items()
                    if is_nonlinear_name(self.damper, n)})
        return out

    def linear_values(self, x: np.ndarray, recording: int) -> dict[str, float]:
        """The damper parameters of :meth:`values` (nonlinear ones left out)."""
        return {n: v for n, v in self.values(x, recording).items()
                if not is_nonlinear_name(self.damper, n)}

    def value_matrix(self, X: np.ndarray, recording: int) -> tuple[tuple[str, ...], np.ndarray]:
        """Names and (P, m) values of every searched or tied parameter for one recording.

        The vectorised form of :meth:`values` for a population ``X`` (P, k) of physical
        vectors (same numbers, same order of names).
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        names: list[str] = []
        cols: list[np.ndarray] = []
        for j, c in enumerate(self.coordinates):
            if c.recording is None or c.recording == recording:
                if c.name in names:
                    cols[names.index(c.name)] = X[:, j]
                else:
                    names.append(c.name)
                    cols.append(X[:, j])
        for name, target, ratio in self.ties:
            base = cols[names.index(target)] if target in names else \
                np.full(X.shape[0], self.base_value(target))
            names.append(name)
            cols.append(ratio * base)
        V = np.stack(cols, axis=1) if cols else np.zeros((X.shape[0], 0))
        return tuple(names), V

    # -- shape and bounds ---------------------------------------------------------
    @property
    def size(self) -> int:
        return len(self.coordinates)

    @property
    def labels(self) -> tuple[str, ...]:
        """Result keys of the free coordinates."""
        return tuple(c.label for c in self.coordinates)

    @property
    def has_per_recording(self) -> bool:
        return any(c.recording is not None for c in self.coordinates)

    @property
    def log_mask(self) -> np.ndarray:
        return np.array([c.log for c in self.coordinates], dtype=bool)

    @property
    def scales(self) -> np.ndarray:
        """(k,) units of the linear search coordinates (1 for log ones)."""
        return np.array([1.0 if c.log else c.scale for c in self.coordinates], dtype=float)

    def physical_errors(self, x: np.ndarray, se_search: np.ndarray) -> np.ndarray:
        """Standard errors in search coordinates -> in the parameters' units (delta
        method: ``x * se`` for log coordinates, ``scale * se`` for linear ones)."""
        return np.where(self.log_mask, np.asarray(x) * se_search, self.scales * se_search)

    def search_bounds(self) -> np.ndarray:
        """(k, 2) bounds in search coordinates."""
        return np.array([self.to_search_1(c, (c.lower, c.upper)) for c in self.coordinates])

    def start(self) -> np.ndarray:
        """(k,) start point in search coordinates (model values clipped into the bounds)."""
        return np.array(
            [self.to_search_1(c, np.clip(c.start, c.lower, c.upper)) for c in self.coordinates]
        )

    @staticmethod
    def to_search_1(c: _Coordinate, v: object) -> np.ndarray:
        v = np.asarray(v, dtype=float)
        return np.log(v) if c.log else v / c.scale

    def to_physical(self, z: np.ndarray) -> np.ndarray:
        """Search coordinates (..., k) -> parameter values (..., k)."""
        z = np.asarray(z, dtype=float)
        return np.where(self.log_mask, np.exp(np.where(self.log_mask, z, 0.0)),
                        z * self.scales)

    def to_search(self, x: np.ndarray) -> np.ndarray:
        """Parameter values (..., k) -> search coordinates (..., k)."""
        x = np.asarray(x, dtype=float)
        return np.where(self.log_mask, np.log(np.where(self.log_mask, x, 1.0)),
                        x / self.scales)

    def start_points(self, starts: Sequence[Mapping[str, float]] = ()) -> np.ndarray:
        """(1 + len(starts), k) search coordinates: :meth:`start`, then each start point
        (parameter name -> value; unnamed coordinates keep the start value), clipped into
        the bounds."""
        z0 = self.start()
        out = [z0]
        for s in starts:
            x = self.to_physical(z0).copy()
            for i, c in enumerate(self.coordinates):
                if c.name in s:
                    x[i] = float(np.clip(s[c.name], c.lower, c.upper))
            out.append(self.to_search(x))
        return np.array(out).reshape(len(out), self.size)

    # -- values and dampers -------------------------------------------------------
    def values(self, x: np.ndarray, recording: int) -> dict[str, float]:
        """Parameter name -> value for one recording, from physical vector ``x`` (k,)."""
        out: dict[str, float] = {}
        for c, v in zip(self.coordinates, x, strict=True):
            if c.recording is None or c.recording == recording:
                out[c.name] = float(v)
        for name, target, ratio in self.ties:
            base = out.get(target, self.base_value(target))
            out[name] = ratio * base
        return out

    def labelled(self, x: np.ndarray) -> dict[str, float]:
        """Result key -> value of the free coordinates and the ties (shared)."""
        out = {c.label: float(v) for c, v in zip(self.coordinates, x, strict=True)}
        shared = self.values(x, 0) if not self.has_per_recording else {}
        for name, _target, _ratio in self.ties:
            if name in shared:
                out[name] = shared[name]
            else:
                for r, lab in enumerate(self.recording_labels):
                    out[f"{name}[{lab}]"] = self.values(x, r)[name]
        return out

    def damper_for(self, x: np.ndarray, recording: int) -> Damper:
        """The model for ``recording`` at physical parameters ``x``."""
        return _params.with_parameters(self.damper, self.linear_values(x, recording))

    def population_dampers(self, X: np.ndarray) -> list[list[Damper]]:
        """Per recording, the P dampers of population ``X`` (P, k) of physical values.

        Without per-recording parameters every recording gets the *same* list object,
        which lets a caller compute it once.
        """
        X = np.atleast_2d(X)
        if not self.has_per_recording:
            shared = [self.damper_for(x, 0) for x in X]
            return [shared for _ in self.recording_labels]
        return [[self.damper_for(x, r) for x in X] for r in range(len(self.recording_labels))]


def _check_bounds(p: FitParameter, lower: float, upper: float) -> None:
    if not (np.isfinite(lower) and np.isfinite(upper)):
        raise ParameterError(f"parameter {p.name!r}: bounds must be finite, got {lower}:{upper}")
    if lower >= upper:
        raise ParameterError(
            f"parameter {p.name!r}: lower bound {lower} must be below upper bound {upper}"
        )


def resolve_parameters(
    damper: Damper,
    free: FreeSpec = None,
    recording_labels: Sequence[str] = ("data",),
    *,
    per_recording: Sequence[str] = (),
    fixed: Mapping[str, float] | None = None,
    tied: Mapping[str, str] | None = None,
) -> ParameterLayout:
    """Check a parameter specification against ``damper`` and lay out the search vector.

    Parameters
    ----------
    damper : Damper
        The model whose parameters are addressed.
    free : sequence of FitParameter or str, mapping name -> (lower, upper), or None
        The parameters; ``None`` is every cable's bending stiffness and damping
        coefficient with default bounds.  Entries with ``free=False`` or ``tied_to`` set
        are fixed or tied.
    recording_labels : sequence of str
        One label per recording.
    per_recording : sequence of str
        Names (among the free ones) that get one value per recording.
    fixed : mapping name -> value, optional
        Extra fixed parameters (set in the model before fitting).
    tied : mapping name -> other name, optional
        Extra ties (``name`` always equals ``other``).

    Raises
    ------
    ParameterError
        Unknown name, duplicate name, bad bounds, a tie to an unknown parameter or a
        cycle of ties.
    """
    params = _as_parameters(damper, free)
    params += [FitParameter(n, free=False, value=float(v)) for n, v in (fixed or {}).items()]
    params += [FitParameter(n, tied_to=t) for n, t in (tied or {}).items()]
    per = set(per_recording)
    known = set(_known_names(damper))
    seen: set[str] = set()
    for p in params:
        if p.name not in known:
            raise ParameterError(
                f"unknown parameter {p.name!r}; this model has: {', '.join(sorted(known))}"
            )
        if p.name in seen:
            raise ParameterError(f"parameter {p.name!r} given more than once")
        seen.add(p.name)
    unknown_per = per - {p.name for p in params if p.free and p.tied_to is None}
    if unknown_per:
        raise ParameterError(
            f"per-recording parameter(s) {', '.join(sorted(unknown_per))} must also be free"
        )
    labels = tuple(str(s) for s in recording_labels)
    if len(set(labels)) != len(labels) or not labels:
        raise ParameterError(f"recording labels must be unique and non-empty, got {labels}")

    base = damper
    fixed_values = {p.name: float(p.value) for p in params
                    if not p.free and p.tied_to is None and p.value is not None}
    nl_fixed = tuple((n, float(v)) for n, v in fixed_values.items()
                     if is_nonlinear_name(damper, n))
    fixed_values = {n: v for n, v in fixed_values.items() if not is_nonlinear_name(damper, n)}
    if fixed_values:
        base = _params.with_parameters(base, fixed_values)
    nl_value = dict(nl_fixed)

    def model_value(name: str) -> float:
        if is_nonlinear_name(damper, name):
            return float(nl_value.get(name, 0.0))
        return _params.get_parameter(base, name)

    coords: list[_Coordinate] = []
    ties: list[tuple[str, str, float]] = []
    for p in params:
        if p.tied_to is not None:
            if p.tied_to not in known:
                raise ParameterError(f"parameter {p.name!r} is tied to unknown {p.tied_to!r}")
            if p.tied_to == p.name:
                raise ParameterError(f"parameter {p.name!r} cannot be tied to itself")
            ties.append((p.name, p.tied_to, float(p.ratio)))
            continue
        if not p.free:
            continue
        if p.lower is None or p.upper is None:
            dlo, dhi = default_bounds(base, p.name)
            lower = dlo if p.lower is None else float(p.lower)
            upper = dhi if p.upper is None else float(p.upper)
        else:
            lower, upper = float(p.lower), float(p.upper)
        _check_bounds(p, lower, upper)
        start = p.value if p.value is not None else model_value(p.name)
        if not np.isfinite(start):
            start = np.sqrt(lower * upper) if lower > 0 else 0.5 * (lower + upper)
        log = lower > 0
        if not (np.isfinite(p.scale) and p.scale > 0):
            raise ParameterError(f"parameter {p.name!r}: scale must be positive, got {p.scale}")
        if p.per_recording or p.name in per:
            for r, lab in enumerate(labels):
                coords.append(_Coordinate(p.name, f"{p.name}[{lab}]", r, log, lower, upper,
                                          start, float(p.scale)))
        else:
            coords.append(_Coordinate(p.name, p.name, None, log, lower, upper, start,
                                      float(p.scale)))
    tied_names = {t[0] for t in ties}
    for name, target, _ in ties:
        if name in {c.name for c in coords}:
            raise ParameterError(f"parameter {name!r} cannot be both free and tied")
        if target in tied_names:
            raise ParameterError(f"tie {name!r} -> {target!r}: ties cannot be chained")
    if not coords:
        raise ParameterError("no free parameter to fit")
    varied = {c.name for c in coords} | {t[0] for t in ties} | set(nl_value)
    for a in damper.arms:
        frac, curv = f"{a.name}.strand_slip_fraction", f"{a.name}.strand_slip_curvature_per_m"
        if frac in varied and curv not in varied:
            raise ParameterError(f"{frac!r} needs {curv!r} too (free, fixed or tied)")
        if f"{a.name}.strand_slip_spread" in varied and frac not in varied:
            raise ParameterError(f"'{a.name}.strand_slip_spread' needs {frac!r} too "
                                 "(free, fixed or tied)")
    return ParameterLayout(base, labels, tuple(coords), tuple(ties), nl_fixed)
