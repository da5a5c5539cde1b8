"""Resonance table rows: peak frequency, damping and peak value per recording and for the
model (Qt-free; the estimates are :func:`sbcore.recordings.resonance.estimate_resonances`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sbcore.model import Damper

from .curves import frequency_grid, model_curves

__all__ = ["ResonanceRow", "model_rows", "recording_rows", "resonance_rows",
           "RESONANCE_COLUMNS"]

RESONANCE_COLUMNS = ("source", "channel", "f [Hz]", "damping ratio ζ", "peak |T|",
                     "half-power band [Hz]")


@dataclass(frozen=True)
class ResonanceRow:
    source: str  # a recording's label or "model"
    channel: str
    frequency_hz: float
    damping_ratio: float | None
    peak: float
    band_hz: tuple[float, float] | None

    def cells(self) -> tuple[str, ...]:
        zeta = "—" if self.damping_ratio is None else f"{self.damping_ratio:.4f}"
        band = "—" if self.band_hz is None else f"{self.band_hz[0]:.2f} – {self.band_hz[1]:.2f}"
        return (self.source, self.channel, f"{self.frequency_hz:.3f}", zeta,
                f"{self.peak:.4g}", band)


def _rows(source: str, rec: object) -> list[ResonanceRow]:
    from sbcore.recordings.resonance import estimate_resonances

    return [ResonanceRow(source, r.channel, r.frequency_hz, r.damping_ratio, r.peak_magnitude,
                         r.half_power_band_hz) for r in estimate_resonances(rec)]


def resonance_rows(damper: Damper, recordings: list[tuple[str, object]]) -> list[ResonanceRow]:
    """Rows for each ``(label, SteppedSine)`` and for the linear model on a fine grid."""
    return recording_rows(recordings) + model_rows(damper, recordings)


def recording_rows(recordings: list[tuple[str, object]]) -> list[ResonanceRow]:
    """Rows for each ``(label, SteppedSine)`` (they do not depend on the model)."""
    rows: list[ResonanceRow] = []
    for label, rec in recordings:
        rows += _rows(label, rec)
    return rows


def model_rows(damper: Damper, recordings: list[tuple[str, object]]) -> list[ResonanceRow]:
    """Rows of the linear model on a fine grid over the recordings' frequency ranges."""
    from sbcore.recordings import SteppedSine

    grid = frequency_grid(damper, [(float(np.min(r.frequency_hz)), float(np.max(r.frequency_hz)))
                                   for _, r in recordings])
    c = model_curves(damper, grid)
    model = SteppedSine(frequency_hz=c.frequency_hz, base_acc_amp_m_s2=np.ones_like(grid),
                        channels=dict(c.transmissibility), force=c.force_per_base_acc)
    return _rows("model", model)
