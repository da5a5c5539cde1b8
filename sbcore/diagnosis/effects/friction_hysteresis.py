"""``friction_hysteresis``: dry friction between the cable strands.

Modelled by :class:`sbcore.hbm.damper.StrandFriction` on every cable: a fraction
``alpha`` of the bending stiffness acts through Jenkins sliders (an Iwan / Masing
moment--curvature law per element) with three curvature thresholds ``kappa_s x (0.5, 1,
2)``, so that the softening sets in gradually.  Below the thresholds the cable is linear
with its full EI; as the amplitude rises the stiffness falls towards ``(1 - alpha) EI``
and the hysteresis adds damping — the paper's Table 1 drift.  Solved by harmonic
balance with one harmonic.  Parameters: ``<arm>.bending_stiffness_Nm2`` (now the
unslipped stiffness), the damping coefficient, ``slip_fraction`` and
``slip_curvature_per_m`` (shared by the cables).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...fitting.spec import FitParameter
from ...hbm.damper import StrandFriction
from ...model import Damper
from ..campaign import CalibratedEvaluator, Campaign
from ._amplitude import reference_deflection_m
from ._hbm import HarmonicBalanceEvaluator
from .base import ExtraParameter, Hypothesis

__all__ = ["EFFECT", "SPREAD", "elements", "extend", "hypotheses"]

EFFECT = "friction_hysteresis"
#: relative curvature thresholds of the three sliders
SPREAD = (0.5, 1.0, 2.0)
ALPHA = "slip_fraction"
KAPPA = "slip_curvature_per_m"


def elements(damper: Damper, slip_fraction: float, slip_curvature_per_m: float
             ) -> tuple[StrandFriction, ...]:
    """The strand-friction elements of every cable of ``damper``."""
    k = tuple(float(slip_curvature_per_m) * s for s in SPREAD)
    return tuple(StrandFriction(a.name, float(slip_fraction), k) for a in damper.arms)


def extend(damper: Damper, slip_fraction: float, slip_curvature_per_m: float
           ) -> tuple[Damper, tuple[StrandFriction, ...]]:
    """The model and its friction elements (the linear part is unchanged)."""
    return damper, elements(damper, slip_fraction, slip_curvature_per_m)


def _make(damper: Damper, calibration: bool):
    def make(E: np.ndarray, rows: tuple[np.ndarray | None, ...]) -> CalibratedEvaluator:
        nl = tuple(elements(damper, e[0], e[1]) for e in np.atleast_2d(E))
        return CalibratedEvaluator(HarmonicBalanceEvaluator(nl, rows), enabled=calibration)

    return make


def hypotheses(damper: Damper, base_free: Sequence[FitParameter], campaign: Campaign, *,
               calibration: bool = True) -> tuple[Hypothesis, ...]:
    """One hypothesis: strand friction on every cable."""
    a = damper.arms[0]
    x = reference_deflection_m(damper, campaign, a.name)
    kappa_ref = 3.0 * x / a.cable.length_m**2
    # the baseline's EI is an average over levels: the unslipped EI is higher
    stiffer = {f"{arm.name}.bending_stiffness_Nm2": arm.cable.bending_stiffness_Nm2 * 1.15
               for arm in damper.arms}
    starts = tuple({**stiffer, ALPHA: al, KAPPA: kappa_ref * kf}
                   for al in (0.3, 0.6) for kf in (0.05, 0.2))
    return (Hypothesis(
        effect=EFFECT, label="strand friction (Iwan moment-curvature law)", damper=damper,
        free=tuple(base_free), own=(ALPHA, KAPPA),
        starts=starts, nonlinear=True,
        extra=(ExtraParameter(ALPHA, 0.02, 0.95, 0.4),
               ExtraParameter(KAPPA, kappa_ref / 300.0, kappa_ref * 3.0, kappa_ref * 0.1)),
        make_evaluator=_make(damper, calibration),
        elements=lambda e: elements(damper, e[0], e[1]),
    ),)
