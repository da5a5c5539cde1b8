"""Checks of command-line values made before any work: outputs, numbers, parameter values.

Each raises :class:`~sbcore.errors.InputError` with the option in the message, so that a
long fit never starts with an argument that would make it fail (or its result be lost).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from .. import limits
from ..atomic import check_writable
from ..errors import InputError
from ..model import Damper

__all__ = ["check_bounds", "check_counts", "check_output_folder", "check_outputs",
           "check_values", "finite"]


def check_outputs(outputs: Mapping[str, str | None]) -> None:
    """Check every named output file (option -> path; ``None`` skipped) is writable."""
    for option, path in outputs.items():
        if path is not None:
            check_writable(path, option)


def finite(value: float, option: str, *, positive: bool = False) -> float:
    """``value`` if finite (and positive when asked) and within the magnitude limit."""
    if not math.isfinite(value):
        raise InputError(f"{option} must be a finite number, got {value!r}")
    if abs(value) > limits.MAX_MAGNITUDE:
        raise InputError(f"{option} {value:g} is out of range (magnitude at most "
                         f"{limits.MAX_MAGNITUDE:g})")
    if positive and not value > 0:
        raise InputError(f"{option} must be positive, got {value:g}")
    if positive and value < limits.MIN_POSITIVE:
        raise InputError(f"{option} {value:g} is out of range (at least {limits.MIN_POSITIVE:g})")
    return value


def check_counts(*, population: int | None = None, generations: int | None = None,
                 frequency_points: int | None = None, samples: int | None = None,
                 workers: int | None = None) -> None:
    """Refuse counts below 1 or above the resource limits (:mod:`sbcore.limits`)."""
    for value, name, option in ((population, "population", "--population"),
                                (generations, "generations", "--generations"),
                                (frequency_points, "frequency_points", "--points"),
                                (samples, "samples", "--samples"),
                                (workers, "workers", "--workers")):
        if value is None:
            continue
        if value < (0 if name == "generations" else 1):
            raise InputError(f"{option} must be at least {0 if name == 'generations' else 1}, "
                             f"got {value}")
        limits.check_count(value, name, option)


def check_output_folder(path: str, option: str = "--out") -> None:
    """Check that the output folder ``path`` exists as a folder or can be created."""
    import os
    from pathlib import Path

    if not path.strip():
        raise InputError(f"{option} needs a folder name")
    p = Path(path)
    if p.exists():
        if not p.is_dir():
            raise InputError(f"{option} names a file, not a folder", file=path)
        if not os.access(p, os.W_OK | os.X_OK):
            raise InputError(f"{option}: no permission to write in the folder", file=path)
        return
    parent = p.resolve().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(f"{option}: the folder cannot be created in {parent}", file=path)


def _valid_at(damper: Damper, values: Mapping[str, float], what: str) -> None:
    from ..modelfile import validate_damper
    from ..parameters import parameter_names, with_parameters

    known = set(parameter_names(damper))
    values = {k: v for k, v in values.items() if k in known}  # others: checked by the fit
    if not values:
        return
    try:
        validate_damper(with_parameters(damper, values))
    except InputError as exc:
        raise InputError(f"{what}: the model is invalid there ({exc.message})") from None
    except (TypeError, ValueError, ArithmeticError) as exc:
        raise InputError(f"{what}: not a valid value for the model ({exc})") from None


def check_values(damper: Damper, values: Mapping[str, float], option: str) -> None:
    """Check held values (``--fix NAME=VALUE``): finite, in range, a valid model."""
    for name, value in values.items():
        finite(value, f"{option} {name}")
        _valid_at(damper, {name: value}, f"{option} {name}={value:g}")


def check_bounds(damper: Damper, bounds: Sequence[tuple[str, float | None, float | None]],
                 option: str = "--free") -> None:
    """Check search bounds ``(name, lower, upper)``: finite, ``lower < upper``, and the
    model valid at both ends (a bending stiffness bound of -1 is refused here)."""
    for name, lower, upper in bounds:
        if lower is None or upper is None:
            continue
        finite(lower, f"{option} {name} lower bound")
        finite(upper, f"{option} {name} upper bound")
        if not lower < upper:
            raise InputError(f"{option} {name}={lower:g}:{upper:g}: need LO < HI")
        for end in (lower, upper):
            _valid_at(damper, {name: end}, f"{option} {name} bound {end:g}")
