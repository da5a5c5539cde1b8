"""``sensor_mass``: an accelerometer's own mass is missing from the model.

A sensor of mass m_s at a point of mass-normalised modal deflection phi lowers that
mode by about ``delta omega / omega = -1/2 m_s phi^2``; modes with large motion at the
sensor drop most.  One hypothesis per sensor of the model.
"""

from __future__ import annotations

from collections.abc import Mapping

from ...fitting.spec import FitParameter
from ...model import Damper
from .base import Evidence, Hypothesis, baseline_parameters

__all__ = ["EFFECT", "MASS_BOUNDS_KG", "SensorMass", "extend", "hypotheses"]

EFFECT = "sensor_mass"
#: search range of a sensor mass [kg]
MASS_BOUNDS_KG = (1e-3, 0.3)
_STARTS_KG = (0.005, 0.02, 0.06, 0.15)


def extend(damper: Damper, sensor: str, mass_kg: float) -> Damper:
    """``damper`` with sensor ``sensor`` given the mass ``mass_kg`` [kg]."""
    return damper.replace_sensor(sensor, mass_kg=float(mass_kg))


def hypotheses(damper: Damper, base_free: tuple[FitParameter, ...]) -> tuple[Hypothesis, ...]:
    """One hypothesis per sensor that has no mass in the model yet."""
    out = []
    for s in damper.sensors:
        if s.mass_kg > 0:
            continue
        name = f"{s.name}.mass_kg"
        out.append(Hypothesis(
            effect=EFFECT, label=f"mass of sensor {s.name}",
            damper=extend(damper, s.name, _STARTS_KG[1]),
            free=base_free + (FitParameter(name, *MASS_BOUNDS_KG),),
            own=(name,), report_keys={"mass_kg": name}, words={"sensor": s.name},
            starts=tuple({name: m} for m in _STARTS_KG),
        ))
    return tuple(out)


class SensorMass:
    """The effect: ``<sensor>.mass_kg`` of a sensor the model holds massless."""

    id = EFFECT

    def hypotheses(self, model: Damper, evidence: Evidence) -> tuple[Hypothesis, ...]:
        return hypotheses(model, baseline_parameters(model))

    def extend(self, model: Damper, values: Mapping[str, float]) -> Damper:
        out = model
        for name, v in values.items():
            sensor, _, key = name.rpartition(".")
            if key == "mass_kg" and sensor in model.sensor_names:
                out = extend(out, sensor, v)
        return out
