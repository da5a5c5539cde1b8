"""Read and write damper models in the ``sbcore-damper/1`` JSON format.

Every problem is reported as one :class:`~sbcore.errors.ModelError` naming the file and
the field (``arms[0].cable.length_m``); nothing is half loaded.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from . import limits
from .atomic import write_json_atomic
from .errors import InputError, ModelError
from .jsonfile import FieldReader, finite_float, read_json_file
from .model import (
    DEFAULT_CLAMP_INERTIA_KG_M2,
    Arm,
    Cable,
    Clamp,
    ConstantDamping,
    Damper,
    DampingLaw,
    InverseFrequencyDamping,
    Sensor,
    Weight,
)
from .nonlinear import CubicStiffness, FrictionDamping, Nonlinearity, StrandFriction

__all__ = [
    "FORMAT",
    "load_damper",
    "save_damper",
    "damper_from_dict",
    "damper_to_dict",
    "embedded_damper",
    "validate_damper",
]

FORMAT = "sbcore-damper/1"


class _Reader(FieldReader):
    """The shared field reader, raising :class:`ModelError`."""

    def __init__(self, source: str | None) -> None:
        super().__init__(source, ModelError)


def _damping(rd: _Reader, value: Any, path: str) -> DampingLaw:
    d = rd.obj(value, path)
    law = rd.string(d, "law", path)
    if law == "constant":
        return ConstantDamping(rd.number(d, "eta", path, nonnegative=True))
    if law == "inverse_frequency":
        return InverseFrequencyDamping(rd.number(d, "eta_i_rad_s", path, nonnegative=True))
    raise rd.fail(f"{path}.law", f"unknown damping law {law!r} (use 'constant' or 'inverse_frequency')")


def embedded_damper(data: Any, field: str, *, source: str | None,
                    error: type[InputError] = InputError) -> Damper:
    """A model stored inside another file (a diagnosis report, a GUI project) at ``field``.

    Its :class:`ModelError` is re-raised as ``error`` at the dotted field inside the outer
    file (``effects[2].model_after.arms[0].cable``), a model nested too deeply for the
    parser likewise.
    """
    try:
        return damper_from_dict(data, source=source)
    except ModelError as err:
        inner = err.field or ""
        raise error(err.message, file=source, line=err.line,
                    field=f"{field}.{inner}" if inner else field) from None
    except RecursionError:
        raise error("is not a damper model: JSON nested too deeply", file=source,
                    field=field or None) from None


def damper_from_dict(data: Any, source: str | os.PathLike[str] | None = None) -> Damper:
    """Build and validate a :class:`Damper` from parsed ``sbcore-damper/1`` JSON.

    Parameters
    ----------
    data : dict
        Parsed JSON.
    source : str or Path, optional
        File name used in error messages.

    Raises
    ------
    ModelError
        On the first invalid field, naming it.
    """
    rd = _Reader(None if source is None else str(source))
    top = rd.obj(data, "")
    fmt = rd.get(top, "format", "")
    if fmt != FORMAT:
        raise rd.fail("format", f"unknown format {fmt!r} (expected {FORMAT!r})")
    name = rd.string(top, "name", "", default="")

    c = rd.obj(rd.get(top, "clamp", ""), "clamp")
    clamp = Clamp(
        mass_kg=rd.number(c, "mass_kg", "clamp", nonnegative=True),
        rotational_stiffness_Nm_per_rad=rd.number(
            c, "rotational_stiffness_Nm_per_rad", "clamp", default=None, positive=True, nullable=True
        ),
        rotational_inertia_kg_m2=rd.number(
            c, "rotational_inertia_kg_m2", "clamp", default=DEFAULT_CLAMP_INERTIA_KG_M2, nonnegative=True
        ),
    )

    arms_raw = rd.get(top, "arms", "")
    if not isinstance(arms_raw, list) or not 1 <= len(arms_raw) <= 2:
        raise rd.fail("arms", "must be a list of one or two arms")
    arms = []
    for i, raw in enumerate(arms_raw):
        p = f"arms[{i}]"
        a = rd.obj(raw, p)
        side = rd.string(a, "side", p)
        if side not in ("right", "left"):
            raise rd.fail(f"{p}.side", f"must be 'right' or 'left', got {side!r}")
        cp = f"{p}.cable"
        cd = rd.obj(rd.get(a, "cable", p), cp)
        cable = Cable(
            length_m=rd.number(cd, "length_m", cp, positive=True),
            bending_stiffness_Nm2=rd.number(cd, "bending_stiffness_Nm2", cp, positive=True),
            mass_per_length_kg_m=rd.number(cd, "mass_per_length_kg_m", cp, positive=True),
            elements=rd.integer(cd, "elements", cp, 8),
            damping=_damping(rd, rd.get(cd, "damping", cp), f"{cp}.damping"),
        )
        wp = f"{p}.weight"
        wd = rd.obj(rd.get(a, "weight", p), wp)
        weight = Weight(
            mass_kg=rd.number(wd, "mass_kg", wp, nonnegative=True),
            cg_offset_m=rd.number(wd, "cg_offset_m", wp),
            inertia_cg_kg_m2=rd.number(wd, "inertia_cg_kg_m2", wp, nonnegative=True),
        )
        arms.append(Arm(name=rd.string(a, "name", p), side=side, cable=cable, weight=weight))

    sensors_raw = rd.get(top, "sensors", "", default=[])
    if not isinstance(sensors_raw, list):
        raise rd.fail("sensors", "must be a list")
    sensors = []
    for i, raw in enumerate(sensors_raw):
        p = f"sensors[{i}]"
        s = rd.obj(raw, p)
        sensors.append(
            Sensor(
                name=rd.string(s, "name", p),
                arm=rd.string(s, "arm", p),
                position_m=rd.number(s, "position_m", p, nonnegative=True),
                mass_kg=rd.number(s, "mass_kg", p, default=0.0, nonnegative=True),
            )
        )
    nonlinear_raw = rd.get(top, "nonlinear", "", default=[])
    if not isinstance(nonlinear_raw, list):
        raise rd.fail("nonlinear", "must be a list")
    nonlinear = tuple(_nonlinear(rd, raw, f"nonlinear[{i}]") for i, raw in enumerate(nonlinear_raw))
    damper = Damper(name=name, clamp=clamp, arms=tuple(arms), sensors=tuple(sensors),
                    nonlinear=nonlinear)
    validate_damper(damper, source=rd.source)
    return damper


# JSON key of each element's coefficient: (deflection, rotation), unit in the name
_CUBIC_KEYS = ("k3_N_per_m3", "k3_Nm_per_rad3")
_SLIP_KEYS = ("slip_force_N", "slip_moment_Nm")


def _node_and_rotation(rd: _Reader, d: Mapping[str, Any], path: str) -> tuple[int | None, bool]:
    node = rd.get(d, "node", path, default=None)
    if node is not None and (isinstance(node, bool) or not isinstance(node, int) or node < 1):
        raise rd.fail(f"{path}.node", "must be a node number 1..elements or null (the weight's node)")
    rotation = rd.get(d, "rotation", path, default=False)
    if not isinstance(rotation, bool):
        raise rd.fail(f"{path}.rotation", "must be true or false")
    return node, rotation


def _coefficient(rd: _Reader, d: Mapping[str, Any], path: str, keys: tuple[str, str],
                 rotation: bool) -> float:
    key, other = (keys[1], keys[0]) if rotation else keys
    if other in d:
        raise rd.fail(f"{path}.{other}", f"does not match rotation={str(rotation).lower()}; use '{key}'")
    return rd.number(d, key, path)


def _nonlinear(rd: _Reader, raw: Any, path: str) -> Nonlinearity:
    d = rd.obj(raw, path)
    kind = rd.string(d, "type", path)
    arm = rd.string(d, "arm", path)
    if kind == "strand_friction":
        alpha = rd.number(d, "slip_fraction", path, nonnegative=True)
        if alpha > 1:
            raise rd.fail(f"{path}.slip_fraction", f"must lie in [0, 1], got {alpha:g}")
        kappa = rd.get(d, "slip_curvature_per_m", path)
        values = kappa if isinstance(kappa, list) else [kappa]
        if not values:
            raise rd.fail(f"{path}.slip_curvature_per_m", "needs at least one threshold")
        thresholds = []
        for j, v in enumerate(values):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or v < 0 \
                    or (finite_float(v) or 0.0) > limits.MAX_MAGNITUDE \
                    or finite_float(v) is None:
                raise rd.fail(f"{path}.slip_curvature_per_m[{j}]" if isinstance(kappa, list)
                              else f"{path}.slip_curvature_per_m", "must be a number >= 0")
            thresholds.append(float(v))
        return StrandFriction(arm, alpha, tuple(thresholds) if isinstance(kappa, list) else thresholds[0])
    if kind == "cubic_stiffness":
        node, rotation = _node_and_rotation(rd, d, path)
        return CubicStiffness(arm, _coefficient(rd, d, path, _CUBIC_KEYS, rotation), node, rotation)
    if kind == "friction_damping":
        node, rotation = _node_and_rotation(rd, d, path)
        force = _coefficient(rd, d, path, _SLIP_KEYS, rotation)
        if force < 0:
            raise rd.fail(f"{path}.{_SLIP_KEYS[rotation]}", "must not be negative")
        return FrictionDamping(arm, force, node, rotation)
    raise rd.fail(f"{path}.type", f"unknown nonlinear element {kind!r} (use 'strand_friction', "
                                  "'cubic_stiffness' or 'friction_damping')")


def _nonlinear_to_dict(e: Nonlinearity) -> dict[str, Any]:
    if isinstance(e, StrandFriction):
        k = e.slip_curvature_per_m
        return {"type": "strand_friction", "arm": e.arm, "slip_fraction": e.slip_fraction,
                "slip_curvature_per_m": list(k) if isinstance(k, tuple) else k}
    if isinstance(e, CubicStiffness):
        return {"type": "cubic_stiffness", "arm": e.arm, "node": e.node, "rotation": e.rotation,
                _CUBIC_KEYS[e.rotation]: e.k3}
    return {"type": "friction_damping", "arm": e.arm, "node": e.node, "rotation": e.rotation,
            _SLIP_KEYS[e.rotation]: e.slip_force}


def validate_damper(damper: Damper, source: str | None = None) -> None:
    """Check the relations between fields that single-field parsing cannot see.

    Raises
    ------
    ModelError
        Naming the field: duplicate names, two arms on one side, a sensor on an unknown
        arm or off its arm, a non-positive length or stiffness.
    """

    def fail(field: str, message: str) -> ModelError:
        return ModelError(message, file=source, field=field)

    if not 1 <= len(damper.arms) <= 2:
        raise fail("arms", "must hold one or two arms")
    seen: dict[str, str] = {}
    for i, a in enumerate(damper.arms):
        if not a.name or "." in a.name:
            raise fail(f"arms[{i}].name", "must be a non-empty name without '.'")
        if a.name in seen or a.name == "clamp":
            raise fail(f"arms[{i}].name", f"name {a.name!r} is already used")
        seen[a.name] = "arm"
        c = a.cable
        for key in ("length_m", "bending_stiffness_Nm2", "mass_per_length_kg_m"):
            if not getattr(c, key) > 0:
                raise fail(f"arms[{i}].cable.{key}", "must be positive")
        if c.elements < 1:
            raise fail(f"arms[{i}].cable.elements", "must be at least 1")
        try:
            limits.check_count(c.elements, "elements", "elements")
        except InputError as exc:
            raise fail(f"arms[{i}].cable.elements", exc.message) from None
        for key in ("mass_kg", "inertia_cg_kg_m2"):
            if getattr(a.weight, key) < 0:
                raise fail(f"arms[{i}].weight.{key}", "must not be negative")
    if len(damper.arms) == 2 and damper.arms[0].side == damper.arms[1].side:
        raise fail("arms[1].side", f"both arms are on the {damper.arms[0].side} side")
    k = damper.clamp.rotational_stiffness_Nm_per_rad
    if k is not None and not k > 0:
        raise fail("clamp.rotational_stiffness_Nm_per_rad", "must be positive or null")
    for i, e in enumerate(damper.nonlinear):
        arm = next((a for a in damper.arms if a.name == e.arm), None)
        if arm is None:
            raise fail(f"nonlinear[{i}].arm", f"unknown arm {e.arm!r}")
        node = getattr(e, "node", None)
        if node is not None and not 1 <= node <= arm.cable.elements:
            raise fail(f"nonlinear[{i}].node", f"arm {arm.name!r} has nodes 1..{arm.cable.elements}")
    for i, s in enumerate(damper.sensors):
        p = f"sensors[{i}]"
        if not s.name or "." in s.name:
            raise fail(f"{p}.name", "must be a non-empty name without '.'")
        if s.name in seen or s.name in ("clamp", "force", "base"):
            raise fail(f"{p}.name", f"name {s.name!r} is already used")
        seen[s.name] = "sensor"
        arm = next((a for a in damper.arms if a.name == s.arm), None)
        if arm is None:
            names = ", ".join(repr(a.name) for a in damper.arms)
            raise fail(f"{p}.arm", f"unknown arm {s.arm!r} (arms: {names})")
        reach = arm.cable.length_m + max(2.0 * arm.weight.cg_offset_m, 0.0)
        if s.position_m < 0 or s.position_m > reach + 1e-12:
            raise fail(
                f"{p}.position_m",
                f"{s.position_m:g} m is off arm {arm.name!r} (cable {arm.cable.length_m:g} m, "
                f"weight to {reach:g} m)",
            )
        if s.mass_kg < 0:
            raise fail(f"{p}.mass_kg", "must not be negative")


def load_damper(path: str | os.PathLike[str]) -> Damper:
    """Read a ``sbcore-damper/1`` JSON file.

    Raises
    ------
    ModelError
        If the file cannot be read, is not JSON, or any field is invalid.
    """
    p = Path(path)
    data = read_json_file(p, error=ModelError)
    try:
        return damper_from_dict(data, source=str(p))
    except RecursionError:
        raise ModelError("is not a damper model: JSON nested too deeply", file=p) from None


def _damping_to_dict(law: DampingLaw) -> dict[str, Any]:
    return {"law": law.law, law.coefficient_name: law.coefficient}


def damper_to_dict(damper: Damper) -> dict[str, Any]:
    """The ``sbcore-damper/1`` JSON object of ``damper`` (exact round trip)."""
    return {
        "format": FORMAT,
        "name": damper.name,
        "clamp": {
            "mass_kg": damper.clamp.mass_kg,
            "rotational_stiffness_Nm_per_rad": damper.clamp.rotational_stiffness_Nm_per_rad,
            "rotational_inertia_kg_m2": damper.clamp.rotational_inertia_kg_m2,
        },
        "arms": [
            {
                "name": a.name,
                "side": a.side,
                "cable": {
                    "length_m": a.cable.length_m,
                    "bending_stiffness_Nm2": a.cable.bending_stiffness_Nm2,
                    "mass_per_length_kg_m": a.cable.mass_per_length_kg_m,
                    "elements": a.cable.elements,
                    "damping": _damping_to_dict(a.cable.damping),
                },
                "weight": {
                    "mass_kg": a.weight.mass_kg,
                    "cg_offset_m": a.weight.cg_offset_m,
                    "inertia_cg_kg_m2": a.weight.inertia_cg_kg_m2,
                },
            }
            for a in damper.arms
        ],
        "sensors": [
            {"name": s.name, "arm": s.arm, "position_m": s.position_m, "mass_kg": s.mass_kg}
            for s in damper.sensors
        ],
        # optional: written only when present, so linear models keep the plain format
        **({"nonlinear": [_nonlinear_to_dict(e) for e in damper.nonlinear]} if damper.nonlinear else {}),
    }


def save_damper(damper: Damper, path: str | os.PathLike[str]) -> None:
    """Write ``damper`` to ``path`` as ``sbcore-damper/1`` JSON, atomically."""
    validate_damper(damper, source=str(path))
    write_json_atomic(path, damper_to_dict(damper))
