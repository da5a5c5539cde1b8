"""``clamp_compliance``: the clamp is not rigid in rotation.

A rotational spring lets the clamp pitch: modes with large root rotation drop, and in
a two-arm damper the arms couple, so the other arm's resonances appear in this arm's
sensors.
"""

from __future__ import annotations

from collections.abc import Mapping

from ...fitting.spec import FitParameter
from ...model import Damper
from ...parameters import with_parameters
from .base import Evidence, Hypothesis, baseline_parameters

__all__ = ["EFFECT", "STIFFNESS_BOUNDS", "ClampCompliance", "extend", "hypotheses"]

EFFECT = "clamp_compliance"
NAME = "clamp.rotational_stiffness_Nm_per_rad"
#: search range of the clamp's rotational stiffness [N m/rad]
STIFFNESS_BOUNDS = (1.0, 1e5)
_STARTS = (5.0, 30.0, 150.0, 800.0, 5000.0)


def extend(damper: Damper, rotational_stiffness_Nm_per_rad: float) -> Damper:
    """``damper`` whose clamp pitches on a spring of this stiffness [N m/rad]."""
    return with_parameters(damper, {NAME: float(rotational_stiffness_Nm_per_rad)})


def hypotheses(damper: Damper, base_free: tuple[FitParameter, ...]) -> tuple[Hypothesis, ...]:
    """One hypothesis when the model's clamp is rigid, none otherwise."""
    if damper.clamp.pitching:
        return ()
    return (Hypothesis(
        effect=EFFECT, label="rotational clamp spring",
        damper=extend(damper, _STARTS[2]),
        free=base_free + (FitParameter(NAME, *STIFFNESS_BOUNDS),),
        own=(NAME,), report_keys={"rotational_stiffness_Nm_per_rad": NAME},
        starts=tuple({NAME: k} for k in _STARTS),
    ),)


class ClampCompliance:
    """The effect: ``clamp.rotational_stiffness_Nm_per_rad`` of a rigid clamp."""

    id = EFFECT

    def hypotheses(self, model: Damper, evidence: Evidence) -> tuple[Hypothesis, ...]:
        return hypotheses(model, baseline_parameters(model))

    def extend(self, model: Damper, values: Mapping[str, float]) -> Damper:
        return extend(model, values[NAME]) if NAME in values else model
