"""The recordings of one diagnosis, their channels and noise.

A *campaign* is the set of stepped-sine recordings the model is confronted with.  Each
channel (sensor transmissibility, or clamp force per base acceleration) of each
recording gets its own noise level estimated from the data
(:func:`sbcore.fitting.problem.estimate_channel_noise`); the residual weights of every
fit in the diagnosis are these noise levels, so that the sum of squared weighted
residuals is a chi-square and models can be compared.  Each fit of the diagnosis is a
:class:`sbcore.fitting.Problem` over the campaign's channels with a bounded calibration
factor per channel profiled out (:mod:`sbcore.fitting.problem`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..fitting.problem import (
    FORCE,
    ChannelData,
    build_channels,
    estimate_channel_noise,
    recording_labels,
    with_noise,
)
from ..model import Damper
from ..quality import ChannelNoise
from ..recordings import SteppedSine

__all__ = ["FORCE", "Campaign", "make_campaign"]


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

    def with_noise(self, noise: Sequence[ChannelNoise],
                   levels: Sequence[np.ndarray] | None = None) -> Campaign:
        """The campaign re-weighted with new noise levels (one per channel entry).

        ``levels``: per entry the magnitude of each reading, which an additive noise
        floor (:attr:`ChannelNoise.floor`) is relative to; the weights of an entry with a
        floor are then per step (:meth:`ChannelNoise.sigmas`)."""
        channels = list(with_noise(self.channels, noise))
        if levels is not None:
            for i, (n, lv) in enumerate(zip(noise, levels, strict=True)):
                if n.floor > 0:
                    sm, sp = n.sigmas(lv)
                    channels[i] = replace(channels[i], sigma_magnitude=sm, sigma_phase_rad=sp)
        return replace(self, channels=tuple(channels), noise=tuple(noise))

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
        return replace(self, channels=tuple(c.restricted(m) for c, m in
                                            zip(self.channels, masks, strict=True)))


def _label(rec: SteppedSine, fallback: str) -> str:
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
    noise = estimate_channel_noise(base, recs)
    raw = recording_labels(recs)
    labels: list[str] = []
    for i, r in enumerate(recs):
        lab = _label(r, raw[i])
        labels.append(lab if lab not in labels else f"{lab}#{i}")
    return Campaign(recs, tuple(labels), with_noise(base, noise), noise)
