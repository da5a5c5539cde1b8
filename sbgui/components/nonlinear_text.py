"""Qt-free words for the nonlinear elements of a model (:mod:`sbcore.nonlinear`).

How the Model page names an element ("strand friction on large: 24 % of EI slips,
thresholds 0.08/0.16/0.32 1/m"), reads the numbers typed into its fields, and which
elements "Add" creates.
"""

from __future__ import annotations

import math
import re

from sbcore.errors import InputError
from sbcore.nonlinear import CubicStiffness, FrictionDamping, Nonlinearity, StrandFriction

__all__ = ["describe", "format_number", "parse_number", "parse_thresholds", "new_element",
           "ELEMENT_KINDS"]

#: what "Add" offers: kind -> button text
ELEMENT_KINDS = {"strand_friction": "strand friction", "cubic_stiffness": "cubic stiffness"}


def format_number(x: float, digits: int = 2) -> str:
    """Short engineering form with a real minus sign: -6.5e8 -> "−6.5e8", 0.08 -> "0.08"."""
    if x == 0 or (1e-3 <= abs(x) < 1e4):
        text = f"{x:.{digits + 1}g}"
    else:
        mantissa, _, exponent = f"{x:.{digits - 1}e}".partition("e")
        mantissa = mantissa.rstrip("0").rstrip(".")
        text = f"{mantissa}e{int(exponent)}"
    return text.replace("-", "−")


def _where(node: int | None, rotation: bool) -> str:
    place = "end node" if node is None else f"node {node}"
    return f"{place} rotation" if rotation else place


def describe(element: Nonlinearity) -> str:
    """The element in the field's words, with units."""
    e = element
    if isinstance(e, StrandFriction):
        thresholds = "/".join(f"{k:g}" for k in e.thresholds)
        return (f"strand friction on {e.arm}: {100 * e.slip_fraction:.0f} % of EI slips, "
                f"threshold{'s' if len(e.thresholds) > 1 else ''} {thresholds} 1/m")
    if isinstance(e, CubicStiffness):
        unit = "N m/rad³" if e.rotation else "N/m³"
        return f"cubic spring on {e.arm} {_where(e.node, e.rotation)}: k3 = " \
               f"{format_number(e.k3)} {unit}"
    if isinstance(e, FrictionDamping):
        unit = "N m" if e.rotation else "N"
        return (f"friction damping on {e.arm} {_where(e.node, e.rotation)}: slip "
                f"{'moment' if e.rotation else 'force'} {format_number(e.slip_force)} {unit}")
    return repr(e)


def parse_number(text: str, field: str, minimum: float | None = None) -> float:
    """A finite number typed into ``field`` ("−6.5e8" accepted), else :class:`InputError`."""
    try:
        value = float(text.strip().replace("−", "-"))
    except ValueError:
        raise InputError(f"{text!r} is not a number", field=field) from None
    if not math.isfinite(value):
        raise InputError("must be a finite number", field=field)
    if minimum is not None and value < minimum:
        raise InputError(f"must be at least {minimum:g}", field=field)
    return value


def parse_thresholds(text: str, field: str = "slip curvature thresholds") -> tuple[float, ...]:
    """Slip curvature thresholds [1/m] typed as "0.08/0.16/0.32" (or commas, spaces)."""
    parts = [p for p in re.split(r"[/,;\s]+", text.strip()) if p]
    if not parts:
        raise InputError("give at least one threshold [1/m]", field=field)
    return tuple(parse_number(p, field, minimum=0.0) for p in parts)


def new_element(kind: str, arm: str) -> Nonlinearity:
    """What "Add" puts on ``arm``: a moderate element, to be edited."""
    if kind == "strand_friction":
        return StrandFriction(arm, 0.2, (0.1,))
    if kind == "cubic_stiffness":
        return CubicStiffness(arm, 1.0e8)
    raise InputError(f"unknown nonlinear element {kind!r}", field="nonlinear")
