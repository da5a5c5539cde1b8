"""Physics outside the catalogue that imitates an accelerometer's mass.

A part the model lacks that has its own resonance (an attachment, a loose piece of the
fixture) acts, below that resonance, as a mass added where it sits; a base that rocks
adds inertial loading that grows towards low frequency.  Fitted with the catalogue, both
are best described by a sensor mass, which then passes every rule of a step (it lowers
BIC, predicts held-out recordings — they share the imitation — and removes half the
misfit).  Two checks of the final model tell them apart from a real sensor mass:

* **a resonance the model lacks** (:func:`lacked_part`): the data still have a
  resonance of their own in more than one channel after every adopted effect.  No
  catalogue effect but the missing arm adds a resonance, so such a part is missing; a
  sensor mass found beside it may be that part below its resonance and is not claimed;
* **the same mass at every frequency** (:func:`band_consistency`): an accelerometer is
  far stiffer than the damper, so its mass is the same below and above the middle of the
  tested band.  The final model is refitted on each half with the mass alone free (and,
  where the model still misses the data, :data:`MISSES_CHI2`, with every parameter free
  too); masses that differ by more than :data:`BAND_REL` and :data:`BAND_SIGMA` standard
  errors are not a sensor's.  A clamp's
  rotational stiffness likewise (:data:`CONSTANT_PROPERTY`): a part with its own
  resonance on a weight was taken for a clamp spring of 4300 N m/rad, which refitted above
  20 Hz went to its bound, rigid.

The first is applied to the ladder's sensor-mass steps, the second to its sensor-mass and
clamp-spring steps (:mod:`.ladder`): a real mass or spring leaves no resonance of its own
and fits both halves alike (real clamp springs of the suites 0-6 % apart).  The second
only to a linear final model: the halves of a harmonic-balance model differ in amplitude
too, and the form error of the catalogue's nonlinear law differs with it.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .campaign import Campaign
from .fits import FittedModel, refit
from .unexplained import UnexplainedRegion

__all__ = ["BAND_REL", "BAND_SIGMA", "CONSTANT_PROPERTY", "MISSES_CHI2", "BandConsistency",
           "BandEstimate", "band_consistency", "lacked_part", "split_frequency"]

#: masses of the two halves differing by more than this fraction of the larger ...
BAND_REL = 0.5
#: ... and by more than this many standard errors are not one sensor's mass
BAND_SIGMA = 4.0
#: least-squares iterations of a half-band refit
BAND_REFIT = 40
#: a final model whose reduced chi-square exceeds this still misses the data, and its
#: halves are refitted with every parameter free as well: the misfit of an imitation
#: leaves the other parameters room to move with it (base rocking imitating 105 g held
#: the same in both halves and free went to 109 g and 1 g; its model 5.9).  A model at or
#: below it fits, and free halves only trade a real property against the others (a real
#: 30 g mass beside the damping law and a clamp spring: free 29 g and 10 g, held 30 g
#: and 29 g; its model 1.25).  Real properties' models in the suites 0.8-1.5,
#: imitations' 5.9-25.
MISSES_CHI2 = 3.0
#: effects whose own parameter is a property the same at every frequency: id -> (its
#: words, the unit reported, the factor to it)
CONSTANT_PROPERTY: dict[str, tuple[str, str, float]] = {
    "sensor_mass": ("An accelerometer's mass", "g", 1e3),
    "clamp_compliance": ("A clamp's rotational stiffness", "N m/rad", 1.0),
}
#: patterns of a region seen in more than one channel (:mod:`.unexplained`)
STRUCTURAL_PATTERNS = ("every_channel", "some_channels")


@dataclass(frozen=True)
class BandEstimate:
    """A parameter refitted on the steps of one frequency band.

    Attributes
    ----------
    band_hz : (float, float)
    value : float
    standard_error : float
        ``nan`` where the fit did not give one (at a bound).
    reduced_chi2 : float
    """

    band_hz: tuple[float, float]
    value: float
    standard_error: float
    reduced_chi2: float


@dataclass(frozen=True)
class BandConsistency:
    """A sensor's mass fitted below and above :attr:`split_hz`."""

    parameter: str
    split_hz: float
    low: BandEstimate
    high: BandEstimate

    @property
    def relative_difference(self) -> float:
        top = max(abs(self.low.value), abs(self.high.value))
        return abs(self.low.value - self.high.value) / top if top > 0 else 0.0

    @property
    def sigma(self) -> float:
        """The difference in standard errors (``inf`` when neither half gives one)."""
        se = float(np.hypot(np.nan_to_num(self.low.standard_error),
                            np.nan_to_num(self.high.standard_error)))
        diff = abs(self.low.value - self.high.value)
        return diff / se if se > 0 else (np.inf if diff > 0 else 0.0)

    @property
    def consistent(self) -> bool:
        return not (self.relative_difference > BAND_REL and self.sigma > BAND_SIGMA)


def split_frequency(campaign: Campaign) -> float:
    """The middle of the tested band in log-frequency [Hz]."""
    f = np.concatenate([c.frequency_hz for c in campaign.channels])
    return float(np.sqrt(f.min() * f.max()))


def band_consistency(campaign: Campaign, model: FittedModel, parameter: str,
                     cancel: threading.Event, *, alone: bool = False) -> BandConsistency:
    """Linear ``model`` refitted on the steps below and above :func:`split_frequency`;
    ``parameter``'s two values compared.

    Every parameter is free in each half, or with ``alone`` only ``parameter`` (the rest
    held at ``model``'s values: a property the rest of a model that explains the data
    needs the same at every frequency, however the halves alone would trade it against
    the others).

    Raises
    ------
    ValueError
        ``alone`` on a model with per-recording parameters.
    """
    split = split_frequency(campaign)
    start = model.only_free({parameter}) if alone else model
    out = []
    for low in (True, False):
        masks = [(c.frequency_hz < split) if low else (c.frequency_hz >= split)
                 for c in campaign.channels]
        band = campaign.rows_subset(masks)
        f = np.concatenate([c.frequency_hz for c in band.channels])
        r = refit(start, band, polish_evaluations=BAND_REFIT, standard_errors=True,
                  cancel=cancel)
        out.append(BandEstimate((float(f.min()), float(f.max())), float(r.values[parameter]),
                                float(r.standard_errors.get(parameter, np.nan)),
                                r.reduced_chi2))
    return BandConsistency(parameter, split, out[0], out[1])


def lacked_part(regions: Sequence[UnexplainedRegion]) -> UnexplainedRegion | None:
    """The largest region where the data have a resonance the model lacks, seen in more
    than one channel of its recording (a one-channel one is the measurement chain's)."""
    parts = [r for r in regions if r.resonance_hz is not None
             and r.pattern in STRUCTURAL_PATTERNS]
    return max(parts, key=lambda r: r.excess, default=None)
