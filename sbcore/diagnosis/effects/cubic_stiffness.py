"""``cubic_stiffness``: amplitude-dependent stiffness without extra dissipation.

Modelled by :class:`sbcore.hbm.damper.CubicStiffness` on the deflection of each cable's
end node (the weight's attachment), to the clamp: ``f = k3 x^3``, hardening for
``k3 > 0``, softening for ``k3 < 0`` (``<arm>.cubic_k3_N_per_m3``).  The coefficient is
searched in units of the dimensionless ratio ``3/4 k3 X^2 / k_lin``, the relative
stiffness change at the largest measured deflection X (``k_lin = 3 EI / L^3``), so that
one bound (:data:`MIN_RATIO`..:data:`MAX_RATIO`) serves every damper; each cable whose
deflection is measured has its own ratio.  Solved by harmonic balance with one harmonic
(the describing function ``k + 3/4 k3 X^2``), with early jumps
(:mod:`sbcore.fitting.branches`): where a resonance overhangs, a reading may be in either
of the two stable states.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace

from ...fitting.nonlinear import nonlinear_elements
from ...fitting.problem import HarmonicBalance
from ...fitting.spec import FitParameter
from ...model import Damper
from ..campaign import Campaign
from ._amplitude import reference_deflection_m
from .base import Evidence, Hypothesis, baseline_parameters

__all__ = ["EFFECT", "CubicStiffnessEffect", "extend", "hypotheses", "k3_per_ratio"]

EFFECT = "cubic_stiffness"
#: bounds of the stiffness ratio: softening to -0.6 (the stiffness must stay positive),
#: hardening to +1.5 (a resonance up to ~60 % higher at the largest measured deflection)
MIN_RATIO = -0.6
MAX_RATIO = 1.5
_RATIO_STARTS = (-0.2, -0.05, 0.05, 0.2, 0.6)


def _name(arm: str) -> str:
    return f"{arm}.cubic_k3_N_per_m3"


def k3_per_ratio(damper: Damper, campaign: Campaign) -> dict[str, float]:
    """Arm name -> k3 [N/m^3] per unit stiffness ratio."""
    out = {}
    for a in damper.arms:
        x = reference_deflection_m(damper, campaign, a.name)
        k_lin = 3.0 * a.cable.bending_stiffness_Nm2 / a.cable.length_m**3
        out[a.name] = k_lin / (0.75 * x * x)
    return out


def extend(damper: Damper, k3_N_per_m3: float, arm: str | None = None) -> Damper:
    """``damper`` with a cubic spring of ``k3_N_per_m3`` on an arm's end node."""
    return CubicStiffnessEffect().extend(
        damper, {_name(arm or damper.arms[0].name): float(k3_N_per_m3)})


def hypotheses(damper: Damper, base_free: Sequence[FitParameter], campaign: Campaign
               ) -> tuple[Hypothesis, ...]:
    """One hypothesis: a cubic spring at the end of every cable whose deflection is
    measured (a ratio each); every cable when no arm carries a recorded sensor.

    An arm without a recorded sensor has no measured deflection to scale its ratio by
    (a guessed one can make its spring absurdly stiff and the balance diverge).
    """
    scale = k3_per_ratio(damper, campaign)
    recorded = {ch for rec in campaign.recordings for ch in rec.channels}
    measured = {s.arm for s in damper.sensors if s.name in recorded}
    if measured:
        scale = {arm: v for arm, v in scale.items() if arm in measured}
    # each measured cable its own ratio: the strands of two arms' cables need not stiffen
    # alike (a shared ratio forced the hardening of one arm onto the other, whose sensor
    # showed none, and fitted neither; fourth holdout), started alike
    own = tuple(FitParameter(_name(a), MIN_RATIO * s, MAX_RATIO * s, value=0.0, scale=s)
                for a, s in scale.items())
    return (Hypothesis(
        effect=EFFECT, label="cubic stiffness at the cable end", damper=damper,
        free=tuple(base_free) + own, own=tuple(p.name for p in own),
        starts=tuple({_name(a): r * s for a, s in scale.items()} for r in _RATIO_STARTS),
        # a hardening spring makes resonances overhang: where the model has two stable
        # states at a step, the reading may be in either (the jump may come early)
        harmonic_balance=HarmonicBalance(early_jumps=True),
    ),)


class CubicStiffnessEffect:
    """The effect: ``<arm>.cubic_k3_N_per_m3`` become
    :class:`~sbcore.nonlinear.CubicStiffness` elements."""

    id = EFFECT

    def hypotheses(self, model: Damper, evidence: Evidence) -> tuple[Hypothesis, ...]:
        return hypotheses(model, baseline_parameters(model), evidence.campaign)

    def extend(self, model: Damper, values: Mapping[str, float]) -> Damper:
        nl = {n: v for n, v in values.items() if n.endswith(".cubic_k3_N_per_m3")}
        return replace(model, nonlinear=tuple(model.nonlinear) + nonlinear_elements(model, nl))
