"""The effect catalogue (docs/formats.md, "Diagnosis report"): one module per missing physics.

Each module defines an :class:`~.base.Effect` (its ``id``, ``hypotheses(model,
evidence)`` and ``extend(model, values)``) and the physics' own transformation
``extend(damper, ...)``.  :data:`EFFECTS` lists them by id; :func:`linear_hypotheses`
and :func:`nonlinear_hypotheses` gather the candidates in the order the localisation
suggests.
"""

from __future__ import annotations

from ...model import Damper
from . import (
    clamp_compliance,
    cubic_stiffness,
    damping_law,
    friction_hysteresis,
    missing_arm,
    sensor_mass,
)
from .base import EFFECT_IDS, Effect, Evidence, Hypothesis, baseline_parameters

__all__ = ["EFFECTS", "EFFECT_IDS", "Effect", "Evidence", "Hypothesis", "baseline_parameters",
           "linear_hypotheses", "nonlinear_hypotheses"]

#: every catalogue effect by id
EFFECTS: dict[str, Effect] = {
    friction_hysteresis.EFFECT: friction_hysteresis.FrictionHysteresis(),
    cubic_stiffness.EFFECT: cubic_stiffness.CubicStiffnessEffect(),
    damping_law.EFFECT: damping_law.DampingLaw(),
    sensor_mass.EFFECT: sensor_mass.SensorMass(),
    clamp_compliance.EFFECT: clamp_compliance.ClampCompliance(),
    missing_arm.EFFECT: missing_arm.MissingArm(),
}


def linear_hypotheses(damper: Damper, evidence: Evidence) -> list[Hypothesis]:
    """Candidates of the linear effects, the most suggested by the localisation first.

    An extra resonance in the force only points at the missing arm; one in the sensors
    at the clamp's compliance (the other arm showing through); otherwise the order is
    sensor masses, clamp, damping law, missing arm.
    """
    def of(effect: str) -> list[Hypothesis]:
        return list(EFFECTS[effect].hypotheses(damper, evidence))

    arm, clamp = of(missing_arm.EFFECT), of(clamp_compliance.EFFECT)
    mass, law = of(sensor_mass.EFFECT), of(damping_law.EFFECT)
    loc = evidence.localisation
    if loc is not None and loc.extra_resonances(force=True) and \
            not loc.extra_resonances(force=False):
        return arm + clamp + mass + law
    if loc is not None and loc.extra_resonances(force=False):
        return clamp + arm + mass + law
    return mass + clamp + law + arm


def nonlinear_hypotheses(damper: Damper, evidence: Evidence) -> list[Hypothesis]:
    """Candidates of the harmonic-balance effects (friction first when damping drifts)."""
    fr = list(EFFECTS[friction_hysteresis.EFFECT].hypotheses(damper, evidence))
    cu = list(EFFECTS[cubic_stiffness.EFFECT].hypotheses(damper, evidence))
    loc = evidence.localisation
    return fr + cu if loc is not None and loc.damping_amplitude_dependent else cu + fr
