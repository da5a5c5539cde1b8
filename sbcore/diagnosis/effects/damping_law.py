"""``damping_law``: the loss factor's frequency dependence differs from the model's law.

The model's law (constant eta, or the paper's eta = eta_i / omega) is replaced by the
other one, each cable's coefficient converted at its first resonance so that the
start point damps that resonance alike.  With one resonance in band the two laws differ
only off resonance; with several, peak widths are wrong in opposite senses at low and
high modes.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Literal

import numpy as np

from ...fitting.spec import FitParameter
from ...model import ConstantDamping, Damper, InverseFrequencyDamping
from ...parameters import with_parameters
from ...response import natural_frequencies
from .base import Evidence, Hypothesis, baseline_parameters

__all__ = ["EFFECT", "DampingLaw", "extend", "hypotheses", "other_law"]

EFFECT = "damping_law"
Law = Literal["constant", "inverse_frequency"]


def other_law(law: str) -> Law:
    """The law the hypothesis tries instead of ``law``."""
    return "constant" if law == "inverse_frequency" else "inverse_frequency"


def extend(damper: Damper, law: Law, omega_ref_rad_s: float | None = None) -> Damper:
    """``damper`` with every cable's damping changed to ``law``.

    Parameters
    ----------
    damper : Damper
    law : {"constant", "inverse_frequency"}
    omega_ref_rad_s : float, optional
        Frequency at which the old and new laws give the same loss factor [rad/s];
        default the model's first natural frequency.
    """
    if omega_ref_rad_s is None:
        fn = natural_frequencies(damper)
        omega_ref_rad_s = float(2 * np.pi * fn[0]) if fn.size else 2 * np.pi * 10.0
    out = damper
    for a in damper.arms:
        eta = float(a.cable.damping.loss_factor(omega_ref_rad_s))
        new = ConstantDamping(eta) if law == "constant" else \
            InverseFrequencyDamping(eta * omega_ref_rad_s)
        out = out.replace_arm(a.name, cable=replace(a.cable, damping=new))
    return out


def hypotheses(damper: Damper, base_free: tuple[FitParameter, ...]) -> tuple[Hypothesis, ...]:
    """The model with the other law on every cable (when all cables share one law)."""
    laws = {a.cable.damping.law for a in damper.arms}
    if len(laws) != 1:
        return ()
    law = other_law(laws.pop())
    new = extend(damper, law)
    free = tuple(FitParameter(f"{a.name}.bending_stiffness_Nm2") for a in new.arms) + tuple(
        FitParameter(f"{a.name}.{a.cable.damping.coefficient_name}") for a in new.arms)
    own = tuple(f"{a.name}.{a.cable.damping.coefficient_name}" for a in new.arms)
    return (Hypothesis(
        effect=EFFECT, label=f"{law.replace('_', '-')} loss factor", damper=new, free=free,
        own=own, words={"law": law}, extra_p=1,
    ),)


class DampingLaw:
    """The effect: every cable's law replaced; ``<arm>.eta`` values give the constant
    law, ``<arm>.eta_i_rad_s`` values the inverse-frequency law."""

    id = EFFECT

    def hypotheses(self, model: Damper, evidence: Evidence) -> tuple[Hypothesis, ...]:
        return hypotheses(model, baseline_parameters(model))

    def extend(self, model: Damper, values: Mapping[str, float]) -> Damper:
        keys = {n.rpartition(".")[2] for n in values}
        law: Law | None = "constant" if "eta" in keys else \
            "inverse_frequency" if "eta_i_rad_s" in keys else None
        if law is None:
            return model
        out = model if {a.cable.damping.law for a in model.arms} == {law} else extend(model, law)
        return with_parameters(out, {n: v for n, v in values.items()
                                     if n.rpartition(".")[2] in ("eta", "eta_i_rad_s")})
