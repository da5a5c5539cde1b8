"""The model's prediction of a recording: linear, or by harmonic balance when the model
carries nonlinear elements.

A linear model's response per unit base acceleration does not depend on the excitation
level; a nonlinear one does, so it is solved at the recording's own measured base
acceleration, in its sweep order (a sweep down and a sweep up differ in a jump region).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Union

from .model import Damper
from .response import FrequencyResponse, frequency_response

if TYPE_CHECKING:
    from .hbm.damper import NonlinearResponse
    from .recordings import SteppedSine

__all__ = ["predict"]

Prediction = Union[FrequencyResponse, "NonlinearResponse"]


def predict(damper: Damper, recording: SteppedSine, *, harmonics: int = 1) -> Prediction:
    """The model's response at the steps of ``recording``, per unit base acceleration.

    Parameters
    ----------
    damper : Damper
        The model; its ``nonlinear`` elements, if any, are solved by harmonic balance.
    recording : SteppedSine
        Supplies the frequencies (in sweep order) and, for a nonlinear model, the base
        acceleration amplitude of every step [m/s^2].
    harmonics : int
        Harmonics of the balance for a nonlinear model (1: describing function).

    Returns
    -------
    FrequencyResponse or NonlinearResponse
        ``frequency_hz``, ``acceleration`` (sensor name -> complex transmissibility) and
        ``force`` (clamp force / base acceleration); a nonlinear response also reports
        ``converged`` per step.
    """
    if not damper.nonlinear:
        return frequency_response(damper, recording.frequency_hz)
    from .hbm.damper import nonlinear_frequency_response

    return nonlinear_frequency_response(
        damper, recording.frequency_hz, recording.base_acc_amp_m_s2, harmonics=harmonics
    )
