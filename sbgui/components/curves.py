"""Bundles of curves that the plot views draw; every number comes from sbcore.

:func:`model_curves` evaluates :func:`sbcore.frequency_response` and the derived
impedance and power of :mod:`sbcore.response`; :func:`measured_curves` reads the same
quantities off a :class:`sbcore.SteppedSine`.  The views only pick curves by quantity.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum

import numpy as np

from sbcore.compare import ChannelResidual, residuals
from sbcore.model import Damper
from sbcore.prediction import predict
from sbcore.response import dissipated_power, frequency_response, impedance, natural_frequencies

__all__ = [
    "Quantity",
    "Curves",
    "model_curves",
    "measured_curves",
    "frequency_grid",
    "REFERENCE_CLAMP_VELOCITY_M_S",
    "RecordingPrediction",
    "predict_recording",
]

#: clamp velocity amplitude of damper characteristic tests (IEEE Std 664), used for the
#: model's power curve when no recording gives the base motion
REFERENCE_CLAMP_VELOCITY_M_S = 0.1
#: upper end of the model-only frequency axis [Hz]: the band of damper tests
MODEL_BAND_HZ = 100.0


class Quantity(Enum):
    """What a plot shows; the value is the axis title."""

    TRANSMISSIBILITY = "|T| = sensor / reference acceleration"
    FORCE = "clamp force / base acceleration [N s²/m]"
    IMPEDANCE = "impedance |Z| [N s/m]"
    POWER = "dissipated power [W]"


@dataclass(frozen=True, eq=False)
class Curves:
    """One set of curves over frequency.

    Attributes
    ----------
    frequency_hz : ndarray (n,)
    transmissibility : mapping sensor -> complex (n,)
        Absolute sensor acceleration / base acceleration.
    force_per_base_acc : complex (n,) or None
        Clamp force / base acceleration [N s^2/m].
    impedance_N_s_m : complex (n,) or None
        Mechanical impedance at the clamp [N s/m].
    power_W : float (n,) or None
        Mean power dissipated [W] at the base motion of the recording (model alone: at
        :data:`REFERENCE_CLAMP_VELOCITY_M_S`).
    """

    frequency_hz: np.ndarray
    transmissibility: Mapping[str, np.ndarray]
    force_per_base_acc: np.ndarray | None
    impedance_N_s_m: np.ndarray | None
    power_W: np.ndarray | None


def frequency_grid(damper: Damper, ranges_hz: Sequence[tuple[float, float]] = (),
                   points: int = 600) -> np.ndarray:
    """Log-spaced frequencies [Hz] covering the recordings, else the first modes."""
    if ranges_hz:
        lo = min(r[0] for r in ranges_hz)
        hi = max(r[1] for r in ranges_hz)
    else:
        f = natural_frequencies(damper)
        f = f[f > 0]
        lo = 0.5 * float(f[0]) if f.size else 1.0
        low_modes = f[f < MODEL_BAND_HZ]
        hi = min(1.3 * float(low_modes[-1]), MODEL_BAND_HZ) if low_modes.size else 3.0 * lo
    return np.geomspace(lo, hi, points)


def model_curves(damper: Damper, frequency_hz: np.ndarray,
                 base_acc_amp_m_s2: np.ndarray | None = None) -> Curves:
    """Model curves per unit base acceleration at ``frequency_hz``.

    ``base_acc_amp_m_s2`` sets the base motion of the power curve; ``None`` uses a clamp
    velocity amplitude of :data:`REFERENCE_CLAMP_VELOCITY_M_S`.
    """
    r = frequency_response(damper, frequency_hz)
    if base_acc_amp_m_s2 is None:
        base_acc_amp_m_s2 = r.omega_rad_s * REFERENCE_CLAMP_VELOCITY_M_S
    return Curves(
        np.asarray(r.frequency_hz),
        dict(r.acceleration),
        np.asarray(r.force),
        impedance(r),
        dissipated_power(r, base_acc_amp_m_s2),
    )


def measured_curves(recording: object) -> Curves:
    """The same quantities read off a :class:`sbcore.SteppedSine`."""
    rec = recording
    has_force = rec.force is not None  # type: ignore[attr-defined]
    return Curves(
        np.asarray(rec.frequency_hz),  # type: ignore[attr-defined]
        {n: rec.transmissibility(n) for n in rec.channel_names},  # type: ignore[attr-defined]
        rec.force_per_base_acceleration() if has_force else None,  # type: ignore[attr-defined]
        rec.impedance_N_s_m() if has_force else None,  # type: ignore[attr-defined]
        rec.dissipated_power_W() if has_force else None,  # type: ignore[attr-defined]
    )


def model_at_recording(damper: Damper, recording: object) -> Curves:
    """Model curves at the steps of ``recording``, power at its base motion."""
    return model_curves(damper, np.asarray(recording.frequency_hz),  # type: ignore[attr-defined]
                        np.asarray(recording.base_acc_amp_m_s2))  # type: ignore[attr-defined]


@dataclass(frozen=True, eq=False)
class RecordingPrediction:
    """The model at one recording's steps (:func:`sbcore.prediction.predict`).

    For a nonlinear model the response depends on the recording's excitation level and
    sweep order, so it is one curve per recording.  Steps whose harmonic balance did not
    converge are NaN in ``curves`` (drawn as gaps) and in ``residuals``.

    Attributes
    ----------
    index : int
        Position of the recording in the project.
    curves : Curves
        Transmissibility, force, impedance and power at the recording's base motion.
    residuals : tuple of sbcore.compare.ChannelResidual
        The recording against this prediction (:func:`sbcore.compare.residuals`).
    converged : bool ndarray (n,)
        All True for a linear model.
    """

    index: int
    curves: Curves
    residuals: tuple[ChannelResidual, ...]
    converged: np.ndarray

    @property
    def failed_steps(self) -> int:
        return int(np.count_nonzero(~self.converged))


def _gaps(values: np.ndarray, bad: np.ndarray) -> np.ndarray:
    out = np.array(values, dtype=complex if np.iscomplexobj(values) else float)
    out[bad] = np.nan
    return out


def predict_recording(damper: Damper, recording: object, index: int = 0
                      ) -> RecordingPrediction:
    """:func:`sbcore.prediction.predict` of ``damper`` at ``recording``, as curves.

    Costs a harmonic-balance sweep (0.05--0.5 s) for a nonlinear model: call it on a
    worker thread.
    """
    r = predict(damper, recording)  # type: ignore[arg-type]
    converged = np.asarray(getattr(r, "converged", np.ones(len(r.frequency_hz), bool)),
                           dtype=bool)
    bad = ~converged
    base = np.asarray(recording.base_acc_amp_m_s2, dtype=float)  # type: ignore[attr-defined]
    curves = Curves(
        np.asarray(r.frequency_hz, dtype=float),
        {name: _gaps(t, bad) for name, t in r.acceleration.items()},
        _gaps(np.asarray(r.force), bad),
        _gaps(impedance(r), bad),  # type: ignore[arg-type]
        _gaps(dissipated_power(r, base), bad),  # type: ignore[arg-type]
    )
    res = tuple(ChannelResidual(c.channel, c.frequency_hz, _gaps(c.magnitude_db, bad),
                                _gaps(c.phase_deg, bad))
                for c in residuals(recording, r))
    return RecordingPrediction(index, curves, res, converged)
