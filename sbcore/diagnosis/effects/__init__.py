"""The effect catalogue (spec/formats.md section 3): one module per missing physics.

Each module has ``EFFECT`` (its id), ``extend(damper, ...) -> Damper`` (the model
transformation) and ``hypotheses(...)`` (the concrete candidates to fit on top of the
fitted baseline).  :func:`linear_hypotheses` and :func:`nonlinear_hypotheses` gather
them in the order the localisation suggests.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ...fitting.spec import FitParameter
from ...model import Damper
from . import clamp_compliance, damping_law, missing_arm, sensor_mass
from .base import EFFECT_IDS, Hypothesis

if TYPE_CHECKING:
    from ..campaign import Campaign
    from ..localise import Localisation

__all__ = ["EFFECT_IDS", "Hypothesis", "linear_hypotheses", "nonlinear_hypotheses"]


def linear_hypotheses(damper: Damper, base_free: tuple[FitParameter, ...], *, has_force: bool,
                      localisation: Localisation | None = None) -> list[Hypothesis]:
    """Candidates of the linear effects, the most suggested by the localisation first.

    An extra resonance in the force only points at the missing arm; one in the sensors
    at the clamp's compliance (the other arm showing through); otherwise the order is
    sensor masses, clamp, damping law, missing arm.
    """
    extra: tuple[float, ...] = ()
    if localisation is not None:
        extra = tuple(sorted({round(r.data.frequency_hz, 1) for r in localisation.resonances
                              if r.channel == "force" and r.model is None
                              and r.data is not None}))
    arm = list(missing_arm.hypotheses(damper, base_free, has_force=has_force,
                                      extra_resonances_hz=extra))
    clamp = list(clamp_compliance.hypotheses(damper, base_free))
    mass = list(sensor_mass.hypotheses(damper, base_free))
    law = list(damping_law.hypotheses(damper, base_free))
    if localisation is not None and localisation.extra_resonances(force=True) and \
            not localisation.extra_resonances(force=False):
        return arm + clamp + mass + law
    if localisation is not None and localisation.extra_resonances(force=False):
        return clamp + arm + mass + law
    return mass + clamp + law + arm


def nonlinear_hypotheses(damper: Damper, base_free: tuple[FitParameter, ...],
                         campaign: Campaign, localisation: Localisation, *,
                         calibration: bool = True) -> list[Hypothesis]:
    """Candidates of the harmonic-balance effects (friction first when damping drifts)."""
    try:
        from . import cubic_stiffness, friction_hysteresis
    except ImportError:  # the harmonic-balance damper module is not available
        return []
    fr = list(friction_hysteresis.hypotheses(damper, base_free, campaign,
                                             calibration=calibration))
    cu = list(cubic_stiffness.hypotheses(damper, base_free, campaign, calibration=calibration))
    return fr + cu if localisation.damping_amplitude_dependent else cu + fr
