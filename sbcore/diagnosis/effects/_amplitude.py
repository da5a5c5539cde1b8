"""Reference deflection amplitudes of the arms, measured in the recordings.

Used to scale the parameters of the nonlinear effects: a slip curvature, a cubic
stiffness coefficient mean little without the deflections the cable goes through.
"""

from __future__ import annotations

import numpy as np

from ...model import Damper
from ..campaign import Campaign

__all__ = ["reference_deflection_m"]

_FALLBACK_M = 5e-3


def reference_deflection_m(damper: Damper, campaign: Campaign, arm: str) -> float:
    """Largest relative deflection amplitude measured on ``arm`` [m].

    From the outermost recorded sensor of the arm: ``|T - 1| a0 / omega^2`` (absolute
    minus base acceleration, over omega^2), maximised over steps and recordings; 5 mm when
    the arm carries no recorded sensor.
    """
    sensors = sorted((s for s in damper.sensors if s.arm == arm), key=lambda s: -s.position_m)
    for s in sensors:
        best = 0.0
        for rec in campaign.recordings:
            if s.name not in rec.channels:
                continue
            t = rec.transmissibility(s.name)
            w2 = (2 * np.pi * np.asarray(rec.frequency_hz)) ** 2
            x = np.abs(t - 1.0) * np.asarray(rec.base_acc_amp_m_s2) / w2
            best = max(best, float(np.max(x)))
        if best > 0:
            return best * damper.arm(arm).cable.length_m / max(s.position_m, 1e-6) \
                if s.position_m < damper.arm(arm).cable.length_m else best
    return _FALLBACK_M
