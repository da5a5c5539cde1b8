"""What the final model still misses beyond the noise, where, and what the pattern says.

After the diagnosis has adopted every effect it can justify, the residuals of the final
model are mapped like the baseline's (noise-weighted chi-square per band of each
channel of each recording, bands equal in log-frequency; a band counts when its
chi-square per point exceeds :data:`FLAG_CHI2` and its excess is :data:`FLAG_SIGMA`
standard deviations).  Contiguous flagged bands of one channel form an
:class:`UnexplainedRegion` with its excess chi-square (the chi-square above its
expectation, 2 per step) and a description in words of what the data do there:

* how far the data lie above or below the model in magnitude, and by how much they lag
  or lead it in phase (and whether the lag grows with frequency, as a delay would);
* whether the data have a resonance there that the model lacks (the data/model ratio
  rises and falls within the region while its phase swings);
* the **pattern across channels** of the same recording: a mismatch in one channel
  alone, while the other channels fit in the same band, is something no structural
  change can produce — it points at that channel's measurement chain (the transducer,
  its cable or its mounting); a resonance the model lacks in every channel points at a
  part the model does not have.

The module knows nothing about fitting: it takes the data, the model and the noise of
each channel (:class:`ChannelResidual`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

__all__ = [
    "BANDS",
    "FLAG_CHI2",
    "FLAG_SIGMA",
    "ChannelResidual",
    "Pattern",
    "UnexplainedRegion",
    "channel_words",
    "diffuse_regions",
    "log_ratio",
    "unexplained_regions",
]

#: bands per channel of a recording (equal widths in log-frequency)
BANDS = 8
#: a band is beyond the noise when its chi-square per point exceeds this ...
FLAG_CHI2 = 3.0
#: ... and its excess over the point count is this many standard deviations
FLAG_SIGMA = 4.0
#: a swing of the data/model ratio larger than this (ln |ratio|) inside a region, with a
#: phase swing of :data:`RESONANCE_PHASE_DEG`, is a resonance the model lacks
RESONANCE_LOG_MAG = 0.15
#: another channel's misfit in the same band smaller than this fraction of a region's
#: (per point) is an echo of it, not a misfit of its own
ECHO = 0.05
RESONANCE_PHASE_DEG = 8.0

Pattern = Literal["one_channel", "every_channel", "some_channels", "single_channel_recording",
                  "echo"]


def channel_words(channel: str) -> str:
    """A channel as a test engineer names it: the sensor's name, or "the clamp force"."""
    return "the clamp force" if channel == "force" else channel


def log_ratio(data: np.ndarray, model: np.ndarray) -> np.ndarray:
    """``ln(data / model)`` elementwise, 0 where it is not finite (a zero or missing
    reading)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.log(np.asarray(data, complex) / np.asarray(model, complex))
    return np.where(np.isfinite(z), z, 0.0)


@dataclass(frozen=True)
class ChannelResidual:
    """One channel of one recording confronted with a model.

    Attributes
    ----------
    dataset : str
        Recording label.
    channel : str
        Sensor name or ``"force"``.
    frequency_hz : ndarray (n,)
    data, model : ndarray (n,) complex
        Measured and modelled response (any common normalisation, e.g. per unit base
        acceleration).
    sigma_magnitude : float or ndarray (n,)
        Noise standard deviation of ``ln |data|`` (per step with an additive noise floor).
    sigma_phase_rad : float or ndarray (n,)
        Noise standard deviation of the phase [rad], likewise.
    """

    dataset: str
    channel: str
    frequency_hz: np.ndarray
    data: np.ndarray
    model: np.ndarray
    sigma_magnitude: float | np.ndarray
    sigma_phase_rad: float | np.ndarray

    def log_ratio(self) -> np.ndarray:
        """``ln(data / model)``: real part the relative magnitude excess of the data,
        imaginary part the data's phase lead over the model [rad]."""
        return log_ratio(self.data, self.model)

    def weights(self) -> tuple[np.ndarray, np.ndarray]:
        """Per step, the inverse noise standard deviations of the log-magnitude and of the
        phase."""
        shape = np.shape(self.frequency_hz)
        return (1.0 / np.broadcast_to(np.asarray(self.sigma_magnitude, float), shape),
                1.0 / np.broadcast_to(np.asarray(self.sigma_phase_rad, float), shape))

    def chi2_terms(self) -> np.ndarray:
        """Per step, the squared noise-weighted residual (magnitude plus phase)."""
        z = self.log_ratio()
        return (z.real / self.sigma_magnitude) ** 2 + (z.imag / self.sigma_phase_rad) ** 2


@dataclass(frozen=True)
class UnexplainedRegion:
    """A region where the final model misses the data beyond their noise.

    Attributes
    ----------
    dataset, channel : str
    f_low_hz, f_high_hz : float
        Frequency range [Hz] (first and last step inside).
    excess : float
        Chi-square of the region above its expectation (2 per step).
    points : int
        Real residuals in the region (2 per step).
    pattern : str
        ``"one_channel"`` (the other channels of the recording fit there),
        ``"every_channel"``, ``"some_channels"``, ``"single_channel_recording"``, or
        ``"echo"`` (a small trace, in this channel, of a far larger misfit of another
        channel of the recording: the fit's compromise), or ``"spread"`` (no band stands
        out, the whole band is missed: :func:`diffuse_regions`).
    resonance_hz : float or None
        Frequency of a resonance in the data that the model lacks, if there is one.
    magnitude_rel : float
        Largest relative magnitude excess of the data over the model in the region
        (signed: negative when the data are below the model).
    phase_deg : float
        Largest phase lead of the data over the model [deg] (negative: the data lag).
    delay_ms : float or None
        When the phase difference grows linearly with frequency, the equivalent delay
        of the data [ms] (positive: the data lag).
    description : str
        What the data do there and what the pattern points at, in words.
    """

    dataset: str
    channel: str
    f_low_hz: float
    f_high_hz: float
    excess: float
    points: int
    pattern: str
    resonance_hz: float | None
    magnitude_rel: float
    phase_deg: float
    delay_ms: float | None
    description: str

    def overlaps(self, lo: float, hi: float) -> bool:
        return self.f_low_hz <= hi and self.f_high_hz >= lo


@dataclass(frozen=True)
class _Run:
    entry: int
    mask: np.ndarray
    lo: float
    hi: float
    excess: float


def _band_flags(ch: ChannelResidual) -> list[tuple[np.ndarray, float]]:
    """(mask, chi2) of each flagged band of a channel."""
    f = np.asarray(ch.frequency_hz, float)
    terms = ch.chi2_terms()
    edges = np.geomspace(f.min(), f.max() * (1 + 1e-9), BANDS + 1)
    out = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        m = (f >= lo) & (f < hi)
        n = 2 * int(m.sum())
        if not n:
            continue
        chi2 = float(terms[m].sum())
        if chi2 / n > FLAG_CHI2 and chi2 - n > FLAG_SIGMA * np.sqrt(2.0 * n):
            out.append((m, chi2))
    return out


def _runs(entry: int, ch: ChannelResidual) -> list[_Run]:
    """Contiguous flagged bands of one channel merged."""
    f = np.asarray(ch.frequency_hz, float)
    flagged = _band_flags(ch)
    if not flagged:
        return []
    mask = np.zeros(f.size, bool)
    for m, _ in flagged:
        mask |= m
    order = np.argsort(f)
    inside = mask[order]
    terms = ch.chi2_terms()
    runs = []
    k = 0
    while k < inside.size:
        if not inside[k]:
            k += 1
            continue
        j = k
        while j + 1 < inside.size and inside[j + 1]:
            j += 1
        sel = np.zeros(f.size, bool)
        sel[order[k:j + 1]] = True
        excess = float(terms[sel].sum() - 2 * sel.sum())
        runs.append(_Run(entry, sel, float(f[sel].min()), float(f[sel].max()), excess))
        k = j + 1
    return runs


def _local_maxima(mag: np.ndarray) -> np.ndarray:
    """Indices of the local maxima of a sorted-by-frequency magnitude with a prominence
    of 10 % over the lowest value within five steps on either side."""
    k = np.arange(1, mag.size - 1)
    top = k[(mag[k] > mag[k - 1]) & (mag[k] >= mag[k + 1])]
    keep = [i for i in top
            if mag[i] > 1.1 * max(mag[max(i - 5, 0):i].min(), mag[i + 1:i + 6].min())]
    return np.asarray(keep, dtype=int)


def _resonance(ch: ChannelResidual, mask: np.ndarray
               ) -> tuple[float | None, tuple[float, float, float] | None]:
    """(frequency of a data resonance the model lacks inside ``mask``, or ``None``;
    (data peak, model peak [Hz], data/model peak height) for a resonance both have but
    that differs, or ``None``)."""
    f = np.asarray(ch.frequency_hz, float)
    order = np.argsort(f)
    fs = f[order]
    sel = np.flatnonzero(mask[order])
    if sel.size < 4:
        return None, None
    z = ch.log_ratio()[order][sel]
    k = int(np.argmax(np.abs(z.real)))
    swing = np.abs(z.real[k]) - min(abs(z.real[0]), abs(z.real[-1]))
    if not (0 < k < sel.size - 1 and swing > RESONANCE_LOG_MAG
            and np.ptp(np.rad2deg(np.unwrap(z.imag))) > RESONANCE_PHASE_DEG):
        return None, None
    dmag = np.abs(np.asarray(ch.data, complex)[order])
    mmag = np.abs(np.asarray(ch.model, complex)[order])
    lo, hi = max(sel[0] - 1, 0), min(sel[-1] + 1, fs.size - 1)
    dpk = [i for i in _local_maxima(dmag) if lo <= i <= hi]
    if not dpk:
        return None, None
    mpk = [j for j in _local_maxima(mmag) if fs[lo] * 0.92 <= fs[j] <= fs[hi] * 1.08]

    def distance(i: int) -> float:  # to the nearest model peak, relative
        return min((abs(fs[j] - fs[i]) / fs[j] for j in mpk), default=np.inf)

    if len(dpk) > len(mpk):  # more peaks in the data: the one farthest from the model's
        i = max(dpk, key=distance)
        return float(fs[i]), None
    i = min(dpk, key=lambda j: abs(fs[j] - fs[sel[k]]))
    if distance(i) > 0.08:
        return float(fs[i]), None
    j = min(mpk, key=lambda m: abs(fs[m] - fs[i]))
    return None, (float(fs[i]), float(fs[j]), float(dmag[i] / mmag[j]))


def _delay_ms(ch: ChannelResidual, mask: np.ndarray) -> float | None:
    """The data's lag as a delay [ms] when the phase difference is linear in frequency
    through the origin (as a delay is) and larger than the noise."""
    f = np.asarray(ch.frequency_hz, float)[mask]
    ph = np.unwrap(ch.log_ratio().imag[mask])
    if f.size < 4:
        return None
    w = 2 * np.pi * f
    tau = -float(np.dot(w, ph) / np.dot(w, w))
    resid = ph + tau * w
    noise = float(np.median(np.broadcast_to(ch.sigma_phase_rad, mask.shape)[mask]))
    if abs(tau) * w.max() < 3 * noise:
        return None
    if np.sqrt(np.mean(resid**2)) > 0.3 * abs(tau) * w.max():
        return None
    return 1e3 * tau


def _words(ch: ChannelResidual, run: _Run, pattern: str, resonance: float | None,
           shifted: tuple[float, float, float] | None, delay: float | None,
           magnitude: float, phase: float) -> str:
    what = channel_words(ch.channel)
    parts = []
    if abs(magnitude) >= 0.01:
        side = "above" if magnitude > 0 else "below"
        parts.append(f"up to {100 * abs(magnitude):.0f} % {side} the model")
    if abs(phase) >= 0.5:
        verb = "leads" if phase > 0 else "lags"
        parts.append(f"{verb} it by up to {abs(phase):.0f} degrees")
    if delay is not None:
        parts.append(f"the phase difference grows with frequency as a delay of "
                     f"{abs(delay):.2f} ms would")
    text = (f"{what} in {ch.dataset}, {run.lo:.1f}-{run.hi:.1f} Hz: "
            + ("; ".join(parts) if parts else "differs from the model")
            + f" (chi-square excess {run.excess:.0f})")
    if resonance is not None:
        text += f"; the data have a resonance near {resonance:.1f} Hz that the model lacks"
    elif shifted is not None:
        fd, fm, h = shifted
        shift = 100 * (fd - fm) / fm
        text += (f"; the measured resonance near {fd:.1f} Hz is {abs(100 * (h - 1)):.0f} % "
                 f"{'higher' if h > 1 else 'lower'} than the model's"
                 + (f" and {abs(shift):.1f} % {'higher' if shift > 0 else 'lower'} in "
                    f"frequency" if abs(shift) >= 0.5 else ""))
    if pattern == "echo":
        text += ("; a small trace of a far larger misfit of another channel of this "
                 "recording (the fit's compromise), not a finding of its own")
    elif pattern == "one_channel":
        text += ("; the other channels of this recording fit here and no structural change "
                 f"moves one channel alone: suspect {what}'s measurement chain (the "
                 "transducer, its cable or its mounting), not the damper")
    elif pattern == "every_channel":
        if resonance is not None:
            text += ("; every channel shows it: a resonant part the model does not have "
                     "(an attachment, the fixture), not one of the catalogue effects")
        else:
            text += ("; every channel differs here: the damper behaves in a way none of the "
                     "catalogue effects describes")
    return text


def per_point_of(run: _Run, runs: Sequence[_Run]) -> float:
    """The largest excess per step of the runs of ``run``'s channel."""
    return max((r.excess / max(int(r.mask.sum()), 1) for r in runs if r.entry == run.entry),
               default=0.0)


def unexplained_regions(channels: Sequence[ChannelResidual]) -> tuple[UnexplainedRegion, ...]:
    """The regions where ``channels``' model misses their data beyond the noise.

    Parameters
    ----------
    channels : sequence of ChannelResidual
        Every channel of every recording, against the final model.

    Returns
    -------
    tuple of UnexplainedRegion
        Largest excess first; empty when the model explains every band within the noise.
    """
    runs = [r for i, ch in enumerate(channels) for r in _runs(i, ch)]
    by_dataset: dict[str, list[int]] = {}
    for i, ch in enumerate(channels):
        by_dataset.setdefault(ch.dataset, []).append(i)
    out = []
    for run in runs:
        ch = channels[run.entry]
        others = [j for j in by_dataset[ch.dataset] if j != run.entry
                  and np.any((channels[j].frequency_hz >= run.lo)
                             & (channels[j].frequency_hz <= run.hi))]
        # another channel counts as missing here too unless its misfit is a small echo of
        # this one's (a fit distorted by one bad channel leaves its trace on the others)
        mine = run.excess / max(int(run.mask.sum()), 1)
        overlapping = [r for r in runs if r.entry in others and r.lo <= run.hi
                       and r.hi >= run.lo]
        per_point = {r.entry: max(r.excess / max(int(r.mask.sum()), 1), per_point_of(r, runs))
                     for r in overlapping}
        hit = {e for e, v in per_point.items() if v > ECHO * mine}
        louder = [channels[e].channel for e, v in per_point.items() if mine < ECHO * v]
        if louder:
            pattern = "echo"
        elif not others:
            pattern = "single_channel_recording"
        elif not hit:
            pattern = "one_channel"
        elif len(hit) == len(others):
            pattern = "every_channel"
        else:
            pattern = "some_channels"
        z = ch.log_ratio()[run.mask]
        km = int(np.argmax(np.abs(z.real)))
        kp = int(np.argmax(np.abs(z.imag)))
        magnitude = float(np.expm1(z.real[km]))
        phase = float(np.rad2deg(z.imag[kp]))
        resonance, shifted = _resonance(ch, run.mask)
        delay = None if resonance is not None or shifted else _delay_ms(ch, run.mask)
        out.append(UnexplainedRegion(
            ch.dataset, ch.channel, run.lo, run.hi, run.excess, 2 * int(run.mask.sum()),
            pattern, resonance,
            magnitude, phase, delay, _words(ch, run, pattern, resonance, shifted, delay,
                                            magnitude, phase)))
    out.sort(key=lambda r: -r.excess)
    return tuple(out)


def baseline_explains(reduced_chi2: float) -> bool:
    """The verdict ``none``: the model explains every recording within its noise (its
    reduced chi-square is at most :data:`~.decide.CHI2_EXPLAINED`, the decision's rule).

    Local regions beyond the noise inside such a campaign are not a finding: with the
    noise one number per channel, noise that grows where the response is small (an
    additive floor at an antiresonance) shows exactly so.
    """
    from .decide import CHI2_EXPLAINED

    return reduced_chi2 <= CHI2_EXPLAINED


def residual_channels(campaign: Any, curves: Sequence[Mapping[str, np.ndarray]]
                      ) -> list[ChannelResidual]:
    """Every channel of a diagnosis campaign (:class:`~.campaign.Campaign`) against a
    model's ``curves`` (per recording, channel -> response at every step)."""
    return [ChannelResidual(campaign.labels[c.recording], c.channel, c.frequency_hz, c.data,
                            curves[c.recording][c.channel][c.rows], c.sigma_magnitude,
                            c.sigma_phase_rad)
            for c in campaign.channels]
def diffuse_regions(channels: Sequence[ChannelResidual], chi2_per_point: float
                    ) -> tuple[UnexplainedRegion, ...]:
    """Whole-band regions of the channels missed on average by more than
    ``chi2_per_point`` although no band stands out (a misfit spread over the band)."""
    out = []
    for ch in channels:
        terms = ch.chi2_terms()
        n = 2 * terms.size
        if not n or terms.sum() / n <= chi2_per_point:
            continue
        f = np.asarray(ch.frequency_hz, float)
        z = ch.log_ratio()
        mag = float(np.expm1(z.real[int(np.argmax(np.abs(z.real)))]))
        ph = float(np.rad2deg(z.imag[int(np.argmax(np.abs(z.imag)))]))
        excess = float(terms.sum() - n)
        what = channel_words(ch.channel)
        text = (f"{what} in {ch.dataset}, {f.min():.1f}-{f.max():.1f} Hz: a misfit spread over "
                f"the whole band ({terms.sum() / n:.1f} times the noise variance; up to "
                f"{100 * abs(mag):.0f} % in magnitude, {abs(ph):.0f} degrees in phase) that "
                f"no band and no catalogue effect accounts for")
        out.append(UnexplainedRegion(ch.dataset, ch.channel, float(f.min()), float(f.max()),
                                     excess, n, "spread", None, mag, ph, None, text))
    out.sort(key=lambda r: -r.excess)
    return tuple(out)
