"""``missing_arm``: the other arm (cable and weight) is absent from the model.

The paper's own situation: the full asymmetric damper was tested while the model held
only its larger half.  With a rigid clamp the arms do not interact, so the missing arm
is invisible in this arm's accelerations but its resonances (and antiresonances) appear
in the clamp force.  The added arm sits on the other side with a cable like the existing
one (same bending stiffness, mass per length and damping, tied during the fit) of
unknown length, and a weight of unknown mass whose centre-of-mass offset is the existing
weight's and whose radius of gyration is the existing weight's.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from ...fitting.spec import FitParameter
from ...model import Arm, Damper, Weight
from ...parameters import with_parameters
from ...response import natural_frequencies
from .base import Evidence, Hypothesis, baseline_parameters

__all__ = ["EFFECT", "MissingArm", "extend", "hypotheses", "new_arm_name"]

EFFECT = "missing_arm"
_MASS_FACTORS = (0.25, 0.45, 0.7, 1.1, 1.7)
_LENGTH_FACTORS = (0.45, 0.6, 0.8, 1.05, 1.4)


def new_arm_name(damper: Damper) -> str:
    """A name for the added arm that the model does not use yet."""
    name, k = "other", 2
    taken = {a.name for a in damper.arms} | {s.name for s in damper.sensors} | {"clamp"}
    while name in taken:
        name, k = f"other{k}", k + 1
    return name


def extend(damper: Damper, mass_kg: float, length_m: float, *, template: str | None = None,
           name: str | None = None) -> Damper:
    """``damper`` with a second arm on the free side.

    Parameters
    ----------
    damper : Damper
        A one-arm model.
    mass_kg : float
        Mass of the added weight [kg].
    length_m : float
        Free length of the added cable [m].
    template : str, optional
        Arm whose cable (and weight shape) the new arm copies; default the first.
    name : str, optional
        Name of the new arm; default :func:`new_arm_name`.
    """
    t = damper.arm(template) if template else damper.arms[0]
    k2 = t.weight.inertia_cg_kg_m2 / t.weight.mass_kg
    arm = Arm(
        name=name or new_arm_name(damper),
        side="left" if t.side == "right" else "right",
        cable=replace(t.cable, length_m=float(length_m)),
        weight=Weight(float(mass_kg), t.weight.cg_offset_m, float(mass_kg) * k2),
    )
    return replace(damper, arms=damper.arms + (arm,))


def _arm_alone_hz(damper: Damper, mass_kg: float, length_m: float) -> float:
    """First natural frequency of the added arm on a rigid clamp [Hz]."""
    two = extend(damper, mass_kg, length_m)
    alone = replace(two, arms=(two.arms[-1],), sensors=())
    return float(natural_frequencies(alone)[0])


def resonance_starts(damper: Damper, target_hz: float, name: str) -> list[dict[str, float]]:
    """Start points (mass, length) whose added arm resonates at ``target_hz``.

    For each weight mass of the grid the cable length is found by bisection (the first
    frequency falls monotonically with the length); unreachable masses are skipped.
    """
    t = damper.arms[0]
    m0, L0 = t.weight.mass_kg, t.cable.length_m
    k2 = t.weight.inertia_cg_kg_m2 / m0
    out = []
    for a in _MASS_FACTORS:
        m = a * m0
        lo, hi = 0.3 * L0, 2.0 * L0
        if not _arm_alone_hz(damper, m, hi) <= target_hz <= _arm_alone_hz(damper, m, lo):
            continue
        for _ in range(25):
            mid = np.sqrt(lo * hi)
            if _arm_alone_hz(damper, m, mid) > target_hz:
                lo = mid
            else:
                hi = mid
        out.append({f"{name}.mass_kg": m, f"{name}.length_m": float(np.sqrt(lo * hi)),
                    f"{name}.inertia_cg_kg_m2": k2 * m})
    return out


def hypotheses(damper: Damper, base_free: tuple[FitParameter, ...], *, has_force: bool,
               extra_resonances_hz: tuple[float, ...] = ()) -> tuple[Hypothesis, ...]:
    """One hypothesis for a one-arm model (visible only when the force is recorded or
    the clamp pitches)."""
    if len(damper.arms) != 1 or not (has_force or damper.clamp.pitching):
        return ()
    t = damper.arms[0]
    m0, L0 = t.weight.mass_kg, t.cable.length_m
    name = new_arm_name(damper)
    new = extend(damper, m0 * 0.7, L0 * 0.75, name=name)
    coef = t.cable.damping.coefficient_name
    k2 = t.weight.inertia_cg_kg_m2 / m0
    free = base_free + (
        FitParameter(f"{name}.mass_kg", 0.15 * m0, 3.0 * m0),
        FitParameter(f"{name}.length_m", 0.3 * L0, 2.0 * L0),
        FitParameter(f"{name}.cg_offset_m", 0.3 * t.weight.cg_offset_m,
                     2.5 * t.weight.cg_offset_m),
        FitParameter(f"{name}.bending_stiffness_Nm2", tied_to=f"{t.name}.bending_stiffness_Nm2"),
        FitParameter(f"{name}.{coef}", tied_to=f"{t.name}.{coef}"),
        FitParameter(f"{name}.inertia_cg_kg_m2", 0.15 * t.weight.inertia_cg_kg_m2,
                     3.0 * t.weight.inertia_cg_kg_m2),
    )
    starts = [{f"{name}.mass_kg": m0 * a, f"{name}.length_m": L0 * b,
               f"{name}.inertia_cg_kg_m2": k2 * m0 * a}
              for a in _MASS_FACTORS for b in _LENGTH_FACTORS]
    for f in extra_resonances_hz[:2]:  # the force's unexplained peaks: the arm's resonance
        starts += resonance_starts(damper, f, name)
    return (Hypothesis(
        effect=EFFECT, label="the other arm", damper=new, free=free,
        own=(f"{name}.mass_kg", f"{name}.length_m", f"{name}.cg_offset_m"),
        report_keys={"mass_kg": f"{name}.mass_kg", "length_m": f"{name}.length_m"},
        starts=tuple(starts), extra_p=0,
    ),)


class MissingArm:
    """The effect: a second arm; values ``<new>.mass_kg`` and ``<new>.length_m`` (and
    optionally its other parameters) name the arm to add."""

    id = EFFECT

    def hypotheses(self, model: Damper, evidence: Evidence) -> tuple[Hypothesis, ...]:
        loc = evidence.localisation
        extra: tuple[float, ...] = ()
        if loc is not None:
            extra = tuple(sorted({round(r.data.frequency_hz, 1) for r in loc.resonances
                                  if r.channel == "force" and r.model is None
                                  and r.data is not None}))
        return hypotheses(model, baseline_parameters(model), has_force=evidence.has_force,
                          extra_resonances_hz=extra)

    def extend(self, model: Damper, values: Mapping[str, float]) -> Damper:
        known = {a.name for a in model.arms}
        new = {n.partition(".")[0] for n in values} - known - set(model.sensor_names) - {"clamp"}
        out = model
        for name in sorted(new):
            out = extend(out, values[f"{name}.mass_kg"], values[f"{name}.length_m"], name=name)
        return with_parameters(out, dict(values))
