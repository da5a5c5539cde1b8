"""Measured against modelled: residuals of a recording per channel.

The residual plot of the application and reports show, for every sensor and the clamp
force, the level difference ``20 log10(|measured| / |model|)`` [dB] and the phase
difference ``measured - model`` [deg], wrapped to (-180, 180].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .model import Damper
    from .prediction import Prediction
    from .recordings import SteppedSine

__all__ = ["ChannelResidual", "residuals", "model_residuals"]


@dataclass(frozen=True, eq=False)
class ChannelResidual:
    """Residual of one channel at the steps of a recording.

    Attributes
    ----------
    channel : str
        Sensor name (transmissibility, sensor / reference) or ``"force"`` (clamp force
        per base acceleration).
    frequency_hz : ndarray, shape (n,)
        The recording's step frequencies [Hz].
    magnitude_db : ndarray, shape (n,)
        ``20 log10(|measured| / |model|)`` [dB]; positive when the data lie above the model.
    phase_deg : ndarray, shape (n,)
        ``angle(measured / model)`` [deg] in (-180, 180].
    """

    channel: str
    frequency_hz: np.ndarray
    magnitude_db: np.ndarray
    phase_deg: np.ndarray

    @property
    def rms_db(self) -> float:
        """Root-mean-square level difference [dB]."""
        return float(np.sqrt(np.mean(self.magnitude_db**2)))


def _residual(channel: str, f: np.ndarray, measured: np.ndarray,
              model: np.ndarray) -> ChannelResidual:
    measured = np.asarray(measured, dtype=complex)
    model = np.asarray(model, dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = measured / model
        db = 20.0 * np.log10(np.abs(ratio))
    phase = np.degrees(np.angle(ratio))
    phase = np.where(phase <= -180.0, phase + 360.0, phase)
    for a in (db, phase):
        a.setflags(write=False)
    return ChannelResidual(channel, f, db, phase)


def residuals(recording: SteppedSine, response: Prediction) -> tuple[ChannelResidual, ...]:
    """Residuals of ``recording`` against a model response at its steps.

    Parameters
    ----------
    recording : SteppedSine
    response : FrequencyResponse or NonlinearResponse
        The model per unit base acceleration at ``recording.frequency_hz`` (e.g.
        :func:`sbcore.prediction.predict`).

    Returns
    -------
    tuple of ChannelResidual
        One per sensor of the recording that the model also has (file order), then
        ``"force"`` when the recording has a force channel.

    Raises
    ------
    ValueError
        When the response is not evaluated at the recording's frequencies.
    """
    rec = recording
    f = np.array(rec.frequency_hz, dtype=float)
    f_model = np.asarray(response.frequency_hz, dtype=float)
    if f_model.shape != f.shape or not np.allclose(f_model, f, rtol=1e-12, atol=0.0):
        raise ValueError("the response must be evaluated at the recording's frequencies")
    f.setflags(write=False)
    out = []
    model_acc = response.acceleration
    for name in rec.channel_names:
        if name in model_acc:
            out.append(_residual(name, f, rec.transmissibility(name), model_acc[name]))
    if rec.force is not None:
        out.append(_residual("force", f, rec.force_per_base_acceleration(), response.force))
    return tuple(out)


def model_residuals(recording: SteppedSine, damper: Damper) -> tuple[ChannelResidual, ...]:
    """:func:`residuals` of ``recording`` against ``damper``'s prediction of it (linear, or
    by harmonic balance when the model carries nonlinear elements)."""
    from .prediction import predict

    return residuals(recording, predict(damper, recording))
