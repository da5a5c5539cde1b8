"""The recordings of one diagnosis, their channels and noise, and the model evaluator.

A *campaign* is the set of stepped-sine recordings the model is confronted with.  Each
channel (sensor transmissibility, or clamp force per base acceleration) of each
recording gets its own noise level estimated from the data (:mod:`.noise`); the
residual weights of every fit in the diagnosis are these fixed noise levels, so that the
sum of squared weighted residuals is a chi-square and models can be compared.

Sensor calibration: each channel of each recording may carry a small unknown gain and
phase error (a calibration error of the accelerometer or force cell).  The evaluator
:class:`CalibratedEvaluator` profiles it out: it scales every model channel by the
complex factor that minimises the log residual of that channel, bounded to
:data:`MAX_GAIN_REL` in magnitude and :data:`MAX_GAIN_PHASE_DEG` in phase, so that a
calibration error cannot be mistaken for missing physics (and missing physics, which is
frequency dependent, cannot be absorbed by it).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..fitting.objective import ChannelData, LinearEvaluator, ModelEvaluator, build_channels
from ..fitting.objective import recording_labels as _recording_labels
from ..model import Damper
from ..quality import ChannelNoise, pooled_noise
from ..recordings import SteppedSine

__all__ = [
    "FORCE",
    "MAX_GAIN_PHASE_DEG",
    "MAX_GAIN_REL",
    "CalibratedEvaluator",
    "Campaign",
    "make_campaign",
]

FORCE = "force"
#: bound of the per-channel calibration gain (relative magnitude)
MAX_GAIN_REL = 0.03
#: bound of the per-channel calibration phase [deg]
MAX_GAIN_PHASE_DEG = 1.5


@dataclass(frozen=True, eq=False)
class Campaign:
    """Recordings with their fitted channels and noise levels.

    Attributes
    ----------
    recordings : tuple of SteppedSine
    labels : tuple of str
        Dataset names (file names where known, else ``rec<i>``).
    channels : tuple of ChannelData
        Every channel of every recording, with the estimated noise as weights.
    noise : tuple of ChannelNoise
        The noise of each entry of ``channels``.
    """

    recordings: tuple[SteppedSine, ...]
    labels: tuple[str, ...]
    channels: tuple[ChannelData, ...]
    noise: tuple[ChannelNoise, ...]

    @property
    def n_residuals(self) -> int:
        """Real residuals (log-magnitude and phase of every point of every channel)."""
        return 2 * sum(c.size for c in self.channels)

    @property
    def amplitude_levels(self) -> int:
        """Distinct excitation levels (cam eccentricities, or one per shaker recording)."""
        levels = {round(r.eccentricity_mm, 6) if r.eccentricity_mm is not None else ("r", i)
                  for i, r in enumerate(self.recordings)}
        return len(levels)

    @property
    def has_force(self) -> bool:
        return any(c.channel == FORCE for c in self.channels)

    def with_noise(self, noise: Sequence[ChannelNoise]) -> Campaign:
        """The campaign re-weighted with new noise levels (one per channel entry)."""
        chans = tuple(ChannelData(c.recording, c.channel, c.rows, c.frequency_hz, c.data,
                                  n.magnitude_rel, n.phase_rad, c.band)
                      for c, n in zip(self.channels, noise, strict=True))
        return replace(self, channels=chans, noise=tuple(noise))

    def groups(self) -> dict[tuple[str, str], list[int]]:
        """Channel entries sharing one noise level: (channel, test kind) -> indices."""
        out: dict[tuple[str, str], list[int]] = {}
        for i, c in enumerate(self.channels):
            out.setdefault((c.channel, self.recordings[c.recording].test), []).append(i)
        return out

    def subset(self, keep: Sequence[int]) -> Campaign:
        """The campaign restricted to channel entries ``keep`` (indices into ``channels``)."""
        return replace(self, channels=tuple(self.channels[i] for i in keep),
                       noise=tuple(self.noise[i] for i in keep))

    def rows_subset(self, masks: Sequence[np.ndarray]) -> Campaign:
        """The campaign with each channel restricted to the rows where ``masks[i]`` holds."""
        chans = []
        for c, m in zip(self.channels, masks, strict=True):
            m = np.asarray(m, dtype=bool)
            chans.append(ChannelData(c.recording, c.channel, c.rows[m], c.frequency_hz[m],
                                     c.data[m], c.sigma_magnitude, c.sigma_phase_rad,
                                     c.band[m]))
        return replace(self, channels=tuple(chans))


def _label(rec: SteppedSine, fallback: str) -> str:
    import os

    return os.path.basename(rec.source) if rec.source else fallback


def make_campaign(damper: Damper, recordings: Sequence[SteppedSine]) -> Campaign:
    """Channels of ``recordings`` against ``damper``, weighted by their own noise.

    The noise of a channel is pooled over the recordings of the same test kind (one
    sensor on one rig has one noise level).

    Raises
    ------
    InputError
        No recordings, a channel that is not a sensor of the model, nothing to fit.
    """
    recs = tuple(recordings)
    base = build_channels(damper, recs, use_force=True)
    groups: dict[tuple[str, str], list[int]] = {}
    for i, c in enumerate(base):
        groups.setdefault((c.channel, recs[c.recording].test), []).append(i)
    pooled: dict[int, ChannelNoise] = {}
    for members in groups.values():
        n = pooled_noise([(base[i].frequency_hz, base[i].data) for i in members])
        pooled.update(dict.fromkeys(members, n))
    chans, noise = [], []
    for i, c in enumerate(base):
        n = pooled[i]
        chans.append(ChannelData(c.recording, c.channel, c.rows, c.frequency_hz, c.data,
                                 n.magnitude_rel, n.phase_rad, c.band))
        noise.append(n)
    raw = _recording_labels(recs)
    labels = []
    for i, r in enumerate(recs):
        lab = _label(r, raw[i])
        labels.append(lab if lab not in labels else f"{lab}#{i}")
    return Campaign(recs, tuple(labels), tuple(chans), tuple(noise))


def _profile_gain(model: np.ndarray, data: np.ndarray) -> np.ndarray:
    """Bounded complex log-gain per population member, (P,) for model (P, n), data (n,)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.log(data[None] / model)
    ok = np.isfinite(z)
    g = np.sum(np.where(ok, z, 0.0), axis=1) / np.maximum(np.sum(ok, axis=1), 1)
    gr = np.clip(g.real, -MAX_GAIN_REL, MAX_GAIN_REL)
    lim = np.deg2rad(MAX_GAIN_PHASE_DEG)
    gi = np.clip(g.imag, -lim, lim)
    return gr + 1j * gi


@dataclass(frozen=True)
class CalibratedEvaluator:
    """A model evaluator that profiles out a bounded calibration factor per channel.

    Parameters
    ----------
    inner : ModelEvaluator
        The model (linear by default, or a harmonic-balance evaluator).
    enabled : bool
        ``False`` passes the inner evaluator's channels unchanged.
    """

    inner: ModelEvaluator = field(default_factory=LinearEvaluator)
    enabled: bool = True

    @property
    def name(self) -> str:
        return getattr(self.inner, "name", "model")

    def __call__(
        self, dampers: Sequence[Sequence[Damper]], recordings: Sequence[SteppedSine]
    ) -> list[dict[str, np.ndarray]]:
        out = self.inner(dampers, recordings)
        if not self.enabled:
            return out
        cal = []
        for rec, chans in zip(recordings, out, strict=True):
            base = np.asarray(rec.base_acc_amp_m_s2, dtype=float)
            new = {}
            for name, m in chans.items():
                raw = rec.force if name == FORCE else rec.channels.get(name)
                if raw is None:
                    new[name] = m
                    continue
                data = np.asarray(raw, dtype=complex) / base
                new[name] = m * np.exp(_profile_gain(m, data))[:, None]
            cal.append(new)
        return cal
