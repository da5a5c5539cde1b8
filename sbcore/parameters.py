"""Model parameters addressed by name, as in ``docs/formats.md``.

Names: ``<arm>.bending_stiffness_Nm2``, ``<arm>.eta`` (constant law) or
``<arm>.eta_i_rad_s`` (inverse-frequency law), ``<arm>.mass_kg``, ``<arm>.cg_offset_m``,
``<arm>.inertia_cg_kg_m2``, ``<arm>.length_m``, ``<arm>.mass_per_length_kg_m``,
``clamp.rotational_stiffness_Nm_per_rad``, ``clamp.rotational_inertia_kg_m2``,
``clamp.mass_kg``, ``<sensor>.mass_kg``, ``<sensor>.position_m``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from .errors import ModelError
from .model import Damper

__all__ = [
    "parameter_names",
    "default_free_parameters",
    "get_parameter",
    "with_parameters",
    "split_name",
]

_CABLE_KEYS = ("bending_stiffness_Nm2", "length_m", "mass_per_length_kg_m")
_WEIGHT_KEYS = ("mass_kg", "cg_offset_m", "inertia_cg_kg_m2")
_CLAMP_KEYS = ("rotational_stiffness_Nm_per_rad", "rotational_inertia_kg_m2", "mass_kg")
_SENSOR_KEYS = ("mass_kg", "position_m")


def split_name(name: str) -> tuple[str, str]:
    """``"large.bending_stiffness_Nm2"`` -> ``("large", "bending_stiffness_Nm2")``."""
    owner, sep, key = name.rpartition(".")
    if not sep or not owner:
        raise ModelError(f"parameter name {name!r} is not of the form <owner>.<field>")
    return owner, key


def parameter_names(damper: Damper) -> tuple[str, ...]:
    """Every parameter name that addresses ``damper``."""
    names: list[str] = []
    for a in damper.arms:
        names += [f"{a.name}.{k}" for k in _CABLE_KEYS]
        names.append(f"{a.name}.{a.cable.damping.coefficient_name}")
        names += [f"{a.name}.{k}" for k in _WEIGHT_KEYS]
    names += [f"clamp.{k}" for k in _CLAMP_KEYS]
    for s in damper.sensors:
        names += [f"{s.name}.{k}" for k in _SENSOR_KEYS]
    return tuple(names)


def default_free_parameters(damper: Damper) -> tuple[str, ...]:
    """Every cable's bending stiffness and damping coefficient (the fit's default)."""
    names: list[str] = []
    for a in damper.arms:
        names += [f"{a.name}.bending_stiffness_Nm2", f"{a.name}.{a.cable.damping.coefficient_name}"]
    return tuple(names)


def _unknown(damper: Damper, name: str) -> ModelError:
    known = ", ".join(parameter_names(damper))
    return ModelError(f"unknown parameter {name!r}; this model has: {known}")


def get_parameter(damper: Damper, name: str) -> float:
    """Value of parameter ``name`` (SI units as in its name).

    A rigid clamp reports ``clamp.rotational_stiffness_Nm_per_rad`` as ``inf``.
    """
    owner, key = split_name(name)
    if owner == "clamp":
        if key not in _CLAMP_KEYS:
            raise _unknown(damper, name)
        value = getattr(damper.clamp, key)
        return float("inf") if value is None else float(value)
    for a in damper.arms:
        if a.name != owner:
            continue
        if key in _CABLE_KEYS:
            return float(getattr(a.cable, key))
        if key in _WEIGHT_KEYS:
            return float(getattr(a.weight, key))
        if key == a.cable.damping.coefficient_name:
            return float(a.cable.damping.coefficient)
        raise _unknown(damper, name)
    for s in damper.sensors:
        if s.name == owner and key in _SENSOR_KEYS:
            return float(getattr(s, key))
    raise _unknown(damper, name)


def with_parameters(damper: Damper, values: Mapping[str, float]) -> Damper:
    """A copy of ``damper`` with the named parameters set.

    Setting ``<arm>.eta`` on an inverse-frequency cable (or ``eta_i_rad_s`` on a constant
    one) is refused: the law is physics, changed explicitly with :func:`dataclasses.replace`.
    Setting ``clamp.rotational_stiffness_Nm_per_rad`` on a rigid clamp makes it pitch;
    ``inf`` makes it rigid.
    """
    out = damper
    for name, value in values.items():
        value = float(value)
        owner, key = split_name(name)
        if owner == "clamp" and key in _CLAMP_KEYS:
            if key == "rotational_stiffness_Nm_per_rad" and value == float("inf"):
                out = replace(out, clamp=replace(out.clamp, rotational_stiffness_Nm_per_rad=None))
            else:
                out = replace(out, clamp=replace(out.clamp, **{key: value}))
            continue
        arm = next((a for a in out.arms if a.name == owner), None)
        if arm is not None:
            if key in _CABLE_KEYS:
                out = out.replace_arm(owner, cable=replace(arm.cable, **{key: value}))
            elif key in _WEIGHT_KEYS:
                out = out.replace_arm(owner, weight=replace(arm.weight, **{key: value}))
            elif key == arm.cable.damping.coefficient_name:
                law = replace(arm.cable.damping, **{key: value})
                out = out.replace_arm(owner, cable=replace(arm.cable, damping=law))
            else:
                raise _unknown(out, name)
            continue
        if any(s.name == owner for s in out.sensors) and key in _SENSOR_KEYS:
            out = out.replace_sensor(owner, **{key: value})
            continue
        raise _unknown(out, name)
    return out
