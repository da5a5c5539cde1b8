"""``cubic_stiffness``: amplitude-dependent stiffness without extra dissipation.

Modelled by :class:`sbcore.hbm.damper.CubicStiffness` on the deflection of each cable's
end node (the weight's attachment), to the clamp: ``f = k3 x^3``, hardening for
``k3 > 0``, softening for ``k3 < 0``.  The coefficient is searched as the dimensionless
``cubic_ratio = 3/4 k3 X^2 / k_lin``, the relative stiffness change at the largest
measured deflection X (``k_lin = 3 EI / L^3``), so that one bound serves every damper;
the report also gives ``<arm>.k3_N_per_m3``.  Solved by harmonic balance with one
harmonic (the describing function ``k + 3/4 k3 X^2``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...fitting.spec import FitParameter
from ...hbm.damper import CubicStiffness
from ...model import Damper
from ..campaign import CalibratedEvaluator, Campaign
from ._amplitude import reference_deflection_m
from ._hbm import HarmonicBalanceEvaluator
from .base import ExtraParameter, Hypothesis

__all__ = ["EFFECT", "elements", "extend", "hypotheses", "k3_per_ratio"]

EFFECT = "cubic_stiffness"
RATIO = "cubic_ratio"
#: bounds of cubic_ratio: softening to -0.6 (the stiffness must stay positive), hardening
#: to +1.5 (a resonance up to ~60 % higher at the largest measured deflection)
MIN_RATIO = -0.6
MAX_RATIO = 1.5


def k3_per_ratio(damper: Damper, campaign: Campaign) -> dict[str, float]:
    """Arm name -> k3 [N/m^3] per unit ``cubic_ratio``."""
    out = {}
    for a in damper.arms:
        x = reference_deflection_m(damper, campaign, a.name)
        k_lin = 3.0 * a.cable.bending_stiffness_Nm2 / a.cable.length_m**3
        out[a.name] = k_lin / (0.75 * x * x)
    return out


def elements(scale: dict[str, float], ratio: float) -> tuple[CubicStiffness, ...]:
    """Cubic springs on every cable's end node for a ``cubic_ratio``."""
    return tuple(CubicStiffness(arm, float(ratio) * s) for arm, s in scale.items())


def extend(damper: Damper, k3_N_per_m3: float, arm: str | None = None
           ) -> tuple[Damper, tuple[CubicStiffness, ...]]:
    """The model and a cubic spring of ``k3_N_per_m3`` on an arm's end node."""
    return damper, (CubicStiffness(arm or damper.arms[0].name, float(k3_N_per_m3)),)


def hypotheses(damper: Damper, base_free: Sequence[FitParameter], campaign: Campaign, *,
               calibration: bool = True) -> tuple[Hypothesis, ...]:
    """One hypothesis: a cubic spring at the end of every cable whose deflection is
    measured (one shared ratio); every cable when no arm carries a recorded sensor.

    An arm without a recorded sensor has no measured deflection to scale its ratio by
    (a guessed one can make its spring absurdly stiff and the balance diverge).
    """
    scale = k3_per_ratio(damper, campaign)
    recorded = {ch for rec in campaign.recordings for ch in rec.channels}
    measured = {s.arm for s in damper.sensors if s.name in recorded}
    if measured:
        scale = {arm: v for arm, v in scale.items() if arm in measured}

    def make(E: np.ndarray, rows: tuple[np.ndarray | None, ...]) -> CalibratedEvaluator:
        nl = tuple(elements(scale, e[0]) for e in np.atleast_2d(E))
        return CalibratedEvaluator(HarmonicBalanceEvaluator(nl, rows), enabled=calibration)

    return (Hypothesis(
        effect=EFFECT, label="cubic stiffness at the cable end", damper=damper,
        free=tuple(base_free), own=(RATIO,),
        starts=tuple({RATIO: r} for r in (-0.2, -0.05, 0.05, 0.2, 0.6)), nonlinear=True,
        extra=(ExtraParameter(RATIO, MIN_RATIO, MAX_RATIO, 0.0),),
        make_evaluator=make,
        elements=lambda e: elements(scale, e[0]),
    ),)
