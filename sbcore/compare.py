"""Measured against modelled: residuals of a recording per channel.

The residual plot of the application and reports show, for every sensor and the clamp
force, the level difference ``20 log10(|measured| / |model|)`` [dB] and the phase
difference ``measured - model`` [deg], wrapped to (-180, 180].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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


def residuals(recording: object, response: object) -> tuple[ChannelResidual, ...]:
    """Residuals of ``recording`` against a model response at its steps.

    Parameters
    ----------
    recording : SteppedSine
    response : FrequencyResponse
        The model per unit base acceleration at ``recording.frequency_hz`` (e.g.
        ``frequency_response(damper, recording.frequency_hz)``).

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
    f = np.array(rec.frequency_hz, dtype=float)  # type: ignore[attr-defined]
    f_model = np.asarray(response.frequency_hz, dtype=float)  # type: ignore[attr-defined]
    if f_model.shape != f.shape or not np.allclose(f_model, f, rtol=1e-12, atol=0.0):
        raise ValueError("the response must be evaluated at the recording's frequencies")
    f.setflags(write=False)
    out = []
    model_acc = response.acceleration  # type: ignore[attr-defined]
    for name in rec.channel_names:  # type: ignore[attr-defined]
        if name in model_acc:
            out.append(_residual(name, f, rec.transmissibility(name),  # type: ignore[attr-defined]
                                 model_acc[name]))
    if rec.force is not None:  # type: ignore[attr-defined]
        out.append(_residual("force", f, rec.force_per_base_acceleration(),  # type: ignore[attr-defined]
                             response.force))  # type: ignore[attr-defined]
    return tuple(out)


def model_residuals(recording: object, damper: object) -> tuple[ChannelResidual, ...]:
    """:func:`residuals` of ``recording`` against the linear response of ``damper``."""
    from .response import frequency_response

    return residuals(recording, frequency_response(
        damper, np.asarray(recording.frequency_hz)))  # type: ignore[arg-type, attr-defined]
