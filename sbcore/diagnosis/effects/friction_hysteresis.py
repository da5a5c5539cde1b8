"""``friction_hysteresis``: dry friction between the cable strands.

Modelled by :class:`sbcore.hbm.damper.StrandFriction` on every cable: a fraction
``alpha`` of the bending stiffness acts through Jenkins sliders (an Iwan / Masing
moment--curvature law per element) with three curvature thresholds ``kappa_s x (1/s, 1,
s)``, so that the softening sets in gradually.  Below the thresholds the cable is linear
with its full EI; as the amplitude rises the stiffness falls towards ``(1 - alpha) EI``
and the hysteresis adds damping — the paper's Table 1 drift.  Solved by harmonic balance
with one harmonic.  Parameters: ``<arm>.bending_stiffness_Nm2`` (now the unslipped
stiffness), the damping coefficient, ``<arm>.strand_slip_fraction``,
``<arm>.strand_slip_curvature_per_m`` and ``<arm>.strand_slip_spread`` ``s`` of the first
arm (the other cables' tied to them: the same strands), and each other cable's own slip
fraction (a cable may slip far less than the other one).

The spread is fitted, not fixed: how gradually a real cable's strands begin to slip
(over a factor of 4 or of 20 in curvature) is a property of the cable, and a law of
the wrong width leaves a misfit of several times the noise over the resonance that the
next steps of the model building would read as a further effect (the bundled demo's
truth, a four-slider law spread over a factor of 20: with the former fixed spread (0.5,
1, 2) its three effects left 8.5 % error, reduced chi-square 4.06, and a fourth step
was tried in vain; with the spread fitted, 2.9, they reach 3.6 %, reduced chi-square
0.95, the noise floor).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ...fitting.nonlinear import nonlinear_elements
from ...fitting.problem import HarmonicBalance
from ...fitting.spec import FitParameter
from ...model import Damper
from ..campaign import Campaign
from ._amplitude import reference_deflection_m
from .base import Evidence, Hypothesis, baseline_parameters

__all__ = ["EFFECT", "SPREAD", "FrictionHysteresis", "extend", "hypotheses"]

EFFECT = "friction_hysteresis"
#: relative curvature thresholds of the three sliders where no spread is fitted
SPREAD = (0.5, 1.0, 2.0)
#: bounds of the slip fraction
FRACTION_BOUNDS = (0.02, 0.95)
#: bounds of another cable's own slip fraction: down to none, since its strands may not
#: slip at all (friction in one of two equal cables: a floor of 0.02 kept the other
#: cable slipping, and a cubic spring was then adopted to stiffen it back)
OTHER_FRACTION_BOUNDS = (0.0, 0.95)
#: bounds of the fitted spread ``s`` (thresholds ``kappa_s (1/s, 1, s)``): from nearly a
#: single slider to a factor of 50 between the first and the last slip
SPREAD_BOUNDS = (1.2, 7.0)
#: the spreads the search starts from
SPREAD_STARTS = (2.0, 3.5)


def _names(arm: str) -> tuple[str, str, str]:
    return (f"{arm}.strand_slip_fraction", f"{arm}.strand_slip_curvature_per_m",
            f"{arm}.strand_slip_spread")


def extend(damper: Damper, slip_fraction: float, slip_curvature_per_m: float,
           slip_spread: float = SPREAD[-1]) -> Damper:
    """``damper`` with strand friction on every cable (the linear part unchanged)."""
    values: dict[str, float] = {}
    for a in damper.arms:
        frac, curv, spread = _names(a.name)
        values[frac], values[curv] = float(slip_fraction), float(slip_curvature_per_m)
        values[spread] = float(slip_spread)
    return FrictionHysteresis().extend(damper, values)


def hypotheses(damper: Damper, base_free: Sequence[FitParameter], campaign: Campaign
               ) -> tuple[Hypothesis, ...]:
    """One hypothesis: strand friction on every cable (one slip fraction and curvature)."""
    a = damper.arms[0]
    x = reference_deflection_m(damper, campaign, a.name)
    kappa_ref = 3.0 * x / a.cable.length_m**2
    frac, curv, spread = _names(a.name)
    own = (FitParameter(frac, *FRACTION_BOUNDS, value=0.4),
           FitParameter(curv, kappa_ref / 300.0, kappa_ref * 3.0, value=kappa_ref * 0.1),
           FitParameter(spread, *SPREAD_BOUNDS, value=SPREAD_STARTS[0]))
    # the other cables: the same strands (slip curvature and spread tied), but their own
    # share of slipping EI — a cable may slip far less (a shorter, stiffer arm)
    others = tuple(FitParameter(_names(other.name)[0], *OTHER_FRACTION_BOUNDS, value=0.4)
                   for other in damper.arms[1:])
    ties = tuple(FitParameter(n, tied_to=t) for other in damper.arms[1:]
                 for n, t in zip(_names(other.name)[1:], (curv, spread), strict=True))
    # the baseline's EI is an average over levels: the unslipped EI is higher
    stiffer = {f"{arm.name}.bending_stiffness_Nm2": arm.cable.bending_stiffness_Nm2 * 1.15
               for arm in damper.arms}
    starts = tuple({**stiffer, frac: al, curv: kappa_ref * kf, spread: sp,
                    **{p.name: al for p in others}}
                   for al, sp in ((0.3, SPREAD_STARTS[0]), (0.6, SPREAD_STARTS[1]))
                   for kf in (0.05, 0.2))
    return (Hypothesis(
        effect=EFFECT, label="strand friction (Iwan moment-curvature law)", damper=damper,
        free=tuple(base_free) + own + others + ties,
        own=(frac, curv, spread) + tuple(p.name for p in others), starts=starts,
        harmonic_balance=HarmonicBalance(strand_spread=SPREAD),
    ),)


class FrictionHysteresis:
    """The effect: ``<arm>.strand_slip_fraction`` and ``<arm>.strand_slip_curvature_per_m``
    become :class:`~sbcore.nonlinear.StrandFriction` elements with :data:`SPREAD`."""

    id = EFFECT

    def hypotheses(self, model: Damper, evidence: Evidence) -> tuple[Hypothesis, ...]:
        return hypotheses(model, baseline_parameters(model), evidence.campaign)

    def extend(self, model: Damper, values: Mapping[str, float]) -> Damper:
        from dataclasses import replace

        nl = {n: v for n, v in values.items() if n.rpartition(".")[2].startswith("strand_")}
        els = nonlinear_elements(model, nl, strand_spread=SPREAD)
        return replace(model, nonlinear=tuple(model.nonlinear) + els)
