"""The evidence: where the baseline model and the recordings disagree, in numbers and words.

Also the noise refined from the baseline's residuals (:func:`refined_noise`) and the
report's error measure (:func:`fit_error`).  The thresholds are those of :mod:`.decide`.

- **Residual map**: the noise-weighted residuals of the fitted baseline, summed by
  frequency band x channel x recording into a chi-square per point (about 1 where the
  model explains the data within its noise).  Bands are equal in log-frequency.
- **Resonances**: peaks of every channel in the data and in the model
  (:func:`sbcore.recordings.resonance.estimate_resonances`), matched within 8 %; a peak in
  the data without a model peak (and the reverse) is reported.
- **Homogeneity**: for campaigns at several amplitude levels, the natural frequency and
  damping ratio of each channel's main resonance per level; a drift that follows the
  amplitude points at a nonlinearity (a linear system's transmissibility does not depend
  on amplitude).

Each flagged region is a :class:`Mismatch` with a description in words and numbers.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..quality import (
    MAGNITUDE_FLOOR,
    PHASE_FLOOR_RAD,
    ChannelNoise,
    floor_noise,
    residual_noise,
)
from ..recordings import SteppedSine
from ..recordings.resonance import ResonanceEstimate, estimate_resonances
from .campaign import FORCE, Campaign
from .decide import (
    BANDS,
    DAMPING_TREND_REL,
    FLAG_CHI2,
    FLAG_SIGMA,
    FREQUENCY_TREND_REL,
    MATCH_REL,
    PEAK_PROMINENCE,
    SAME_RESONANCE_SPREAD,
    TREND_CORRELATION,
)

__all__ = [
    "BandResidual",
    "Homogeneity",
    "Localisation",
    "Mismatch",
    "ResonanceMatch",
    "fit_error",
    "localise",
    "log_ratios",
    "reading_levels",
    "refined_noise",
]

@dataclass(frozen=True)
class Mismatch:
    """One region where the baseline model disagrees with a recording.

    Attributes
    ----------
    dataset : str
        Recording label.
    channel : str
        Sensor name or ``"force"``.
    f_low_hz, f_high_hz : float
        Frequency range [Hz].
    kind : str
        ``"residual"``, ``"extra_resonance"``, ``"missing_resonance"`` or
        ``"amplitude_dependence"``.
    chi2_per_point : float
        Noise-weighted chi-square per real residual in the region (1 = noise).
    magnitude_error_rel : float
        RMS relative magnitude error of the model in the region.
    phase_error_deg : float
        RMS phase error [deg].
    description : str
        The finding in words with its numbers.
    """

    dataset: str
    channel: str
    f_low_hz: float
    f_high_hz: float
    kind: str
    chi2_per_point: float
    magnitude_error_rel: float
    phase_error_deg: float
    description: str


@dataclass(frozen=True)
class BandResidual:
    """Chi-square of one band of one channel of one recording.

    Attributes
    ----------
    entry : int
        Index of the channel entry in the campaign.
    f_low_hz, f_high_hz : float
    points : int
        Steps in the band.
    chi2 : float
        Sum of squared weighted residuals (2 per step).
    magnitude_error_rel, phase_error_deg : float
        RMS errors in the band.
    """

    entry: int
    f_low_hz: float
    f_high_hz: float
    points: int
    chi2: float
    magnitude_error_rel: float
    phase_error_deg: float

    @property
    def chi2_per_point(self) -> float:
        return self.chi2 / max(2 * self.points, 1)

    @property
    def flagged(self) -> bool:
        n = 2 * self.points
        return (self.chi2_per_point > FLAG_CHI2
                and self.chi2 - n > FLAG_SIGMA * np.sqrt(2.0 * n))


@dataclass(frozen=True)
class ResonanceMatch:
    """A resonance of one channel of one recording, in the data and/or the model.

    Attributes
    ----------
    dataset, channel : str
    data : ResonanceEstimate or None
    model : ResonanceEstimate or None
    """

    dataset: str
    channel: str
    data: ResonanceEstimate | None
    model: ResonanceEstimate | None

    @property
    def shift_rel(self) -> float | None:
        """(data - model) / model natural frequency, when both exist."""
        if self.data is None or self.model is None:
            return None
        return (self.data.frequency_hz - self.model.frequency_hz) / self.model.frequency_hz


@dataclass(frozen=True)
class Homogeneity:
    """A channel's main resonance across amplitude levels.

    Attributes
    ----------
    channel : str
    amplitude_m : tuple of float
        Base displacement amplitude of each level at the resonance [m], ascending.
    frequency_hz : tuple of float
        Data natural frequency per level [Hz].
    damping_ratio : tuple of float
        Data damping ratio per level (nan when not estimated).
    frequency_drift_rel : float
        Change of the natural frequency from the lowest to the highest level (relative,
        from a straight-line fit against amplitude).
    damping_drift_rel : float
        The same for the damping ratio.
    frequency_trend : bool
        The frequency drift is larger than 0.6 % and follows the amplitude (|r| > 0.8).
    damping_trend : bool
        The damping drift is larger than 12 % and follows the amplitude.
    """

    channel: str
    amplitude_m: tuple[float, ...]
    frequency_hz: tuple[float, ...]
    damping_ratio: tuple[float, ...]
    frequency_drift_rel: float
    damping_drift_rel: float
    frequency_trend: bool
    damping_trend: bool


@dataclass(frozen=True)
class Localisation:
    """Everything the localisation found.

    Attributes
    ----------
    bands : tuple of BandResidual
    resonances : tuple of ResonanceMatch
    homogeneity : tuple of Homogeneity
    mismatches : tuple of Mismatch
        The flagged regions, largest first.
    flagged_rows : tuple of ndarray of bool
        Per channel entry, the steps inside a flagged region.
    """

    bands: tuple[BandResidual, ...]
    resonances: tuple[ResonanceMatch, ...]
    homogeneity: tuple[Homogeneity, ...]
    mismatches: tuple[Mismatch, ...]
    flagged_rows: tuple[np.ndarray, ...]

    @property
    def amplitude_dependent(self) -> bool:
        """A resonance moves or changes damping with the amplitude level."""
        return any(h.frequency_trend or h.damping_trend for h in self.homogeneity)

    @property
    def damping_amplitude_dependent(self) -> bool:
        return any(h.damping_trend for h in self.homogeneity)

    def extra_resonances(self, force: bool) -> int:
        """Data peaks the model lacks, in the force (``True``) or the sensors."""
        return sum(1 for r in self.resonances if r.model is None and r.data is not None
                   and (r.channel == FORCE) == force)


def _band_edges(f: np.ndarray) -> np.ndarray:
    return np.geomspace(f.min(), f.max() * (1 + 1e-9), BANDS + 1)


def _bands(campaign: Campaign, blocks: Sequence[np.ndarray], raw: Sequence[np.ndarray]
           ) -> list[BandResidual]:
    out = []
    for i, (c, b, z) in enumerate(zip(campaign.channels, blocks, raw, strict=True)):
        edges = _band_edges(c.frequency_hz)
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            m = (c.frequency_hz >= lo) & (c.frequency_hz < hi)
            if not np.any(m):
                continue
            out.append(BandResidual(
                i, float(c.frequency_hz[m].min()), float(c.frequency_hz[m].max()),
                int(m.sum()), float(np.sum(np.abs(b[m]) ** 2)),
                float(np.sqrt(np.mean(z[m].real ** 2))),
                float(np.rad2deg(np.sqrt(np.mean(z[m].imag ** 2))))))
    return out


def _model_recording(rec: SteppedSine, model: Mapping[str, np.ndarray]) -> SteppedSine:
    base = np.asarray(rec.base_acc_amp_m_s2, dtype=float)
    chans = {k: model[k] * base for k in rec.channels}
    force = None if rec.force is None else model[FORCE] * base
    return SteppedSine(rec.frequency_hz, base, chans, force, rec.test, rec.eccentricity_mm)


def _match(label: str, data: Sequence[ResonanceEstimate], model: Sequence[ResonanceEstimate]
           ) -> list[ResonanceMatch]:
    out: list[ResonanceMatch] = []
    for ch in sorted({r.channel for r in data} | {r.channel for r in model}):
        d = [r for r in data if r.channel == ch]
        m = [r for r in model if r.channel == ch]
        used: set[int] = set()
        for r in d:
            best, dist = None, MATCH_REL
            for j, s in enumerate(m):
                rel = abs(r.frequency_hz - s.frequency_hz) / s.frequency_hz
                if j not in used and rel < dist:
                    best, dist = j, rel
            if best is not None:
                used.add(best)
            out.append(ResonanceMatch(label, ch, r, None if best is None else m[best]))
        out += [ResonanceMatch(label, ch, None, s) for j, s in enumerate(m) if j not in used]
    return out


def _trend(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(relative change over the range of x from a line fit, correlation coefficient)."""
    ok = np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return 0.0, 0.0
    slope, icpt = np.polyfit(x, y, 1)
    mean = float(np.mean(y))
    r = float(np.corrcoef(x, y)[0, 1])
    return float(slope * np.ptp(x) / mean) if mean else 0.0, r


def _homogeneity(campaign: Campaign, data_res: Sequence[Sequence[ResonanceEstimate]]
                 ) -> list[Homogeneity]:
    levels = [i for i, r in enumerate(campaign.recordings) if r.test == "cam"]
    if len({campaign.recordings[i].eccentricity_mm for i in levels}) < 3:
        return []
    out = []
    names = sorted({r.channel for i in levels for r in data_res[i]})
    for ch in names:
        rows = []
        for i in levels:
            peaks = [r for r in data_res[i] if r.channel == ch]
            if not peaks:
                continue
            main = max(peaks, key=lambda r: r.peak_magnitude)
            rows.append((main.base_displacement_amp_m, main.frequency_hz,
                         np.nan if main.damping_ratio is None else main.damping_ratio))
        if len(rows) < 3:
            continue
        rows.sort()
        a = np.array([r[0] for r in rows])
        fn = np.array([r[1] for r in rows])
        if np.ptp(fn) > SAME_RESONANCE_SPREAD * np.mean(fn):  # not the same resonance at every level
            continue
        z = np.array([r[2] for r in rows])
        df, rf = _trend(a, fn)
        dz, rz = _trend(a, z)
        out.append(Homogeneity(ch, tuple(a), tuple(fn), tuple(z), df, dz,
                               abs(df) > FREQUENCY_TREND_REL and abs(rf) > TREND_CORRELATION,
                               abs(dz) > DAMPING_TREND_REL and abs(rz) > TREND_CORRELATION))
    return out


def _describe_region(label: str, ch: str, lo: float, hi: float, chi2: float, mag: float,
                     ph: float, matches: Sequence[ResonanceMatch]) -> str:
    what = "clamp force" if ch == FORCE else f"sensor {ch}"
    text = (f"{what} in {label}, {lo:.2f}-{hi:.2f} Hz: the model is off by {100 * mag:.1f} % "
            f"in magnitude and {ph:.1f} deg in phase (rms), {chi2:.1f} times the noise "
            f"variance")
    for m in matches:
        if m.data is None or m.model is None:
            continue
        if not lo * 0.97 <= m.data.frequency_hz <= hi * 1.03:
            continue
        s = 100 * (m.shift_rel or 0.0)
        side = "lower" if s < 0 else "higher"
        text += (f"; the measured resonance at {m.data.frequency_hz:.2f} Hz is {abs(s):.1f} % "
                 f"{side} than the model's {m.model.frequency_hz:.2f} Hz")
        if m.data.damping_ratio and m.model.damping_ratio:
            text += (f", damping ratio {100 * m.data.damping_ratio:.1f} % vs "
                     f"{100 * m.model.damping_ratio:.1f} %")
        break
    return text


def localise(campaign: Campaign, blocks: Sequence[np.ndarray], raw: Sequence[np.ndarray],
             model: Sequence[Mapping[str, np.ndarray]]) -> Localisation:
    """Localise the baseline's mismatch.

    Parameters
    ----------
    campaign : Campaign
    blocks : sequence of complex ndarray
        Per channel entry, the weighted residuals of the baseline
        (:meth:`sbcore.fitting.Problem.residual_blocks`).
    raw : sequence of complex ndarray
        Per channel entry, the unweighted ``log(model / data)``.
    model : sequence of mapping
        Per recording, channel -> the baseline's complex response (at every step).

    Returns
    -------
    Localisation
    """
    bands = _bands(campaign, blocks, raw)
    data_res = [estimate_resonances(r, min_prominence=PEAK_PROMINENCE) for r in campaign.recordings]
    matches: list[ResonanceMatch] = []
    for i, rec in enumerate(campaign.recordings):
        mres = estimate_resonances(_model_recording(rec, model[i]), min_prominence=PEAK_PROMINENCE)
        matches += _match(campaign.labels[i], data_res[i], mres)
    homog = _homogeneity(campaign, data_res)

    mism: list[Mismatch] = []
    flagged = [np.zeros(c.size, dtype=bool) for c in campaign.channels]
    by_entry: dict[int, list[BandResidual]] = {}
    for b in bands:
        by_entry.setdefault(b.entry, []).append(b)
    for i, bl in by_entry.items():
        c = campaign.channels[i]
        label = campaign.labels[c.recording]
        run: list[BandResidual] = []
        ended: list[BandResidual | None] = [*bl, None]
        for band in ended:
            if band is not None and band.flagged:
                run.append(band)
                continue
            if run:
                lo, hi = run[0].f_low_hz, run[-1].f_high_hz
                n = sum(r.points for r in run)
                chi2 = sum(r.chi2 for r in run) / (2 * n)
                mag = float(np.sqrt(sum(r.magnitude_error_rel ** 2 * r.points for r in run) / n))
                ph = float(np.sqrt(sum(r.phase_error_deg ** 2 * r.points for r in run) / n))
                flagged[i] |= (c.frequency_hz >= lo) & (c.frequency_hz <= hi)
                mine = [m for m in matches if m.dataset == label and m.channel == c.channel]
                mism.append(Mismatch(label, c.channel, lo, hi, "residual", chi2, mag, ph,
                                     _describe_region(label, c.channel, lo, hi, chi2, mag, ph,
                                                      mine)))
                run = []
    entry_of = {(campaign.labels[c.recording], c.channel): i
                for i, c in enumerate(campaign.channels)}
    for m in matches:
        if (m.data is None) == (m.model is None):
            continue
        r = m.data if m.data is not None else m.model
        assert r is not None
        what = "clamp force" if m.channel == FORCE else f"sensor {m.channel}"
        lo, hi = r.frequency_hz * 0.95, r.frequency_hz * 1.05
        e = entry_of.get((m.dataset, m.channel))
        if e is None:
            continue
        fe = campaign.channels[e].frequency_hz
        if not np.any(flagged[e] & (fe >= lo) & (fe <= hi)):
            continue  # a peak within the noise: not a finding
        if m.data is not None:
            kind, text = "extra_resonance", (
                f"{what} in {m.dataset}: a resonance at {r.frequency_hz:.2f} Hz in the data "
                f"that the model does not have")
        else:
            kind, text = "missing_resonance", (
                f"{what} in {m.dataset}: the model has a resonance at {r.frequency_hz:.2f} Hz "
                f"that the data do not show")
        mism.append(Mismatch(m.dataset, m.channel, float(lo), float(hi), kind, float("nan"),
                             float("nan"), float("nan"), text))
    for h in homog:
        if not (h.frequency_trend or h.damping_trend):
            continue
        what = "clamp force" if h.channel == FORCE else f"sensor {h.channel}"
        text = (f"{what}: the main resonance moves from {h.frequency_hz[0]:.2f} Hz at "
                f"{1e3 * h.amplitude_m[0]:.2f} mm to {h.frequency_hz[-1]:.2f} Hz at "
                f"{1e3 * h.amplitude_m[-1]:.2f} mm ({100 * h.frequency_drift_rel:+.1f} %)")
        if np.all(np.isfinite(h.damping_ratio)):
            text += (f"; its damping ratio goes from {100 * h.damping_ratio[0]:.1f} % to "
                     f"{100 * h.damping_ratio[-1]:.1f} % ({100 * h.damping_drift_rel:+.0f} %)")
        text += "; a linear model cannot follow the amplitude"
        fmin, fmax = min(h.frequency_hz), max(h.frequency_hz)
        mism.append(Mismatch("all", h.channel, fmin * 0.97, fmax * 1.03, "amplitude_dependence",
                             float("nan"), float("nan"), float("nan"), text))
    order = {"amplitude_dependence": 0, "extra_resonance": 1, "missing_resonance": 2,
             "residual": 3}
    mism.sort(key=lambda m: (order[m.kind], -(m.chi2_per_point if np.isfinite(
        m.chi2_per_point) else 0.0)))
    return Localisation(tuple(bands), tuple(matches), tuple(homog), tuple(mism),
                        tuple(flagged))


def fit_error(model: Sequence[Mapping[str, np.ndarray]], campaign: Campaign) -> float:
    """RMS over all points and channels of ``|model - data| / |data|`` (complex)."""
    acc, n = 0.0, 0
    for c in campaign.channels:
        m = model[c.recording][c.channel][c.rows]
        e = np.abs(m - c.data) / np.abs(c.data)
        acc += float(np.sum(e * e))
        n += e.size
    return float(np.sqrt(acc / max(n, 1)))


def log_ratios(model: Sequence[Mapping[str, np.ndarray]], campaign: Campaign
               ) -> list[np.ndarray]:
    """Per channel entry, the unweighted ``log(model / data)``; 0 where not finite (such
    steps carry no information on the noise or the shape of the misfit)."""
    out = []
    for c in campaign.channels:
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.log(model[c.recording][c.channel][c.rows] / c.data)
        out.append(np.where(np.isfinite(z), z, 0.0))
    return out


def reading_levels(campaign: Campaign, raw: Sequence[np.ndarray]) -> list[np.ndarray]:
    """Per channel entry, the magnitude of each reading (sensor: acceleration [m/s^2];
    force [N]) where an additive noise floor is judged: the geometric mean of the
    measured and the modelled magnitude (``raw``: ``log(model / data)``), so that neither
    a model's anti-resonance the data lack nor one of the data the model lacks is taken
    for a place where noise dominates."""
    out = []
    for c, z in zip(campaign.channels, raw, strict=True):
        base = np.asarray(campaign.recordings[c.recording].base_acc_amp_m_s2, float)[c.rows]
        out.append(np.abs(c.data) * base * np.exp(0.5 * np.asarray(z).real))
    return out


def refined_noise(campaign: Campaign, raw: Sequence[np.ndarray]) -> list[ChannelNoise]:
    """Noise re-estimated from the baseline residuals' second differences (per group).

    The baseline removes the resonances' curvature that biases the raw estimate upward;
    where the baseline misfits, its residuals are not smooth and the raw estimate is kept:
    the smaller of the two, never below half the raw estimate (a safety against a
    degenerate residual).  With an additive noise floor (:func:`sbcore.quality.floor_noise`,
    found only when significant and white) the relative parts are the floor model's,
    bounded by the raw estimate above and the absolute floors of :mod:`sbcore.quality`
    below (the raw estimate then mixes the floor into the relative noise).
    """
    out: list[ChannelNoise] = list(campaign.noise)
    levels = reading_levels(campaign, raw)
    for members in campaign.groups().values():
        freqs = [campaign.channels[i].frequency_hz for i in members]
        floors = floor_noise(freqs, [raw[i] for i in members], [levels[i] for i in members])
        if any(n.floor > 0 for n in floors):
            for i, n in zip(members, floors, strict=True):
                first = campaign.noise[i]
                out[i] = ChannelNoise(
                    float(np.clip(n.magnitude_rel, MAGNITUDE_FLOOR, first.magnitude_rel)),
                    float(np.clip(n.phase_rad, PHASE_FLOOR_RAD, first.phase_rad)), n.points,
                    n.floor, n.floor_rel)
            continue
        est = residual_noise(freqs, [raw[i] for i in members])
        for i in members:
            first = campaign.noise[i]
            out[i] = ChannelNoise(
                float(np.clip(est.magnitude_rel, 0.5 * first.magnitude_rel, first.magnitude_rel)),
                float(np.clip(est.phase_rad, 0.5 * first.phase_rad, first.phase_rad)), est.points)
    return out
