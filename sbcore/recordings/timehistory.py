"""Time histories -> stepped-sine: least-squares reduction of one record per frequency step.

Each :class:`StepRecord` holds the samples of one frequency step: time, the reference (clamp)
acceleration, the sensor accelerations and optionally the clamp force.  :func:`reduce_steps`
fits, to every signal at once,

    y(t) = p0 + p1 tau + p2 tau^2 + sum_{k=1..H} (a_k cos(k w t) + b_k sin(k w t)),

(``tau`` = time scaled to [-1, 1]; the polynomial absorbs offset and drift), with ``w`` the
excitation frequency — given, or estimated from the reference by maximising the fitted energy
around the FFT peak.  The fundamental ``A e^{i phi} = a_1 - i b_1`` (for ``A cos(w t + phi)``)
of every channel is rotated to the reference phase; the harmonics give the distortion (the
cam rig adds harmonics).  Each step gets a :class:`StepQuality`: cycles, SNR, distortion,
phase uncertainty and flags for too few cycles, clipping or a dead channel.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from ..errors import RecordingError
from ..limits import MAX_MAGNITUDE, MIN_POSITIVE
from .steppedsine import SteppedSine, TestKind

__all__ = ["REFERENCE", "SignalFit", "StepQuality", "StepRecord", "TimeHistorySet", "estimate_frequency",
           "fit_signals", "reduce_steps"]

REFERENCE = "reference"
FORCE = "force"


@dataclass(frozen=True, eq=False)
class StepRecord:
    """Samples of one frequency step.

    Parameters
    ----------
    time_s : ndarray, shape (m,)
        Sample times [s], strictly increasing (need not be uniform).
    reference_m_s2 : ndarray, shape (m,)
        Reference (clamp / base) acceleration [m/s^2].
    channels : dict[str, ndarray, shape (m,)]
        Sensor name -> absolute acceleration [m/s^2].
    force_N : ndarray, shape (m,), optional
        Clamp force [N].
    frequency_hz : float, optional
        Excitation frequency [Hz]; estimated from the reference when absent.
    label : str
        Where the step comes from, for messages (e.g. ``"run.tdms, group 'step_03'"``).
    """

    time_s: np.ndarray
    reference_m_s2: np.ndarray
    channels: dict[str, np.ndarray]
    force_N: np.ndarray | None = None
    frequency_hz: float | None = None
    label: str = ""

    def __post_init__(self) -> None:
        label = self.label or "step"
        t = np.array(self.time_s, dtype=float)
        if t.ndim != 1 or t.size < 8:
            raise RecordingError(f"{label}: needs at least 8 samples, has {t.size}")
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise RecordingError(f"{label}: time must be finite and strictly increasing",
                                 column="time_s")
        if np.max(np.abs(t)) > MAX_MAGNITUDE or np.min(np.diff(t)) < MIN_POSITIVE:
            raise RecordingError(f"{label}: time out of range (|t| at most {MAX_MAGNITUDE:g} s, "
                                 f"sampling interval at least {MIN_POSITIVE:g} s)",
                                 column="time_s")

        def signal(name: str, values: object) -> np.ndarray:
            y = np.array(values, dtype=float)
            if y.shape != t.shape:
                raise RecordingError(f"{label}: signal '{name}' has {y.size} samples, time has "
                                     f"{t.size}", column=name)
            if not np.all(np.isfinite(y)):
                raise RecordingError(f"{label}: signal '{name}' has NaN or infinite samples",
                                     column=name)
            if np.max(np.abs(y)) > MAX_MAGNITUDE:
                raise RecordingError(f"{label}: signal '{name}' out of range (magnitude at "
                                     f"most {MAX_MAGNITUDE:g})", column=name)
            y.setflags(write=False)
            return y

        t.setflags(write=False)
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "reference_m_s2", signal(REFERENCE, self.reference_m_s2))
        object.__setattr__(self, "channels",
                           {n: signal(n, v) for n, v in dict(self.channels).items()})
        if self.force_N is not None:
            object.__setattr__(self, "force_N", signal(FORCE, self.force_N))
        if self.frequency_hz is not None:
            try:
                f = float(self.frequency_hz)
            except (TypeError, ValueError, OverflowError):
                raise RecordingError(f"{label}: frequency must be a number, not "
                                     f"{str(self.frequency_hz)[:40]!r}") from None
            if not (math.isfinite(f) and f > 0):
                raise RecordingError(f"{label}: frequency must be positive, not {f}")
            if not MIN_POSITIVE <= f <= MAX_MAGNITUDE:
                raise RecordingError(f"{label}: frequency {f:g} Hz out of range")
            object.__setattr__(self, "frequency_hz", f)

    @property
    def signals(self) -> dict[str, np.ndarray]:
        """Reference, channels and force (if any), by name."""
        out = {REFERENCE: self.reference_m_s2, **self.channels}
        if self.force_N is not None:
            out[FORCE] = self.force_N
        return out


@dataclass(frozen=True)
class SignalFit:
    """Least-squares fit of one signal of one step.

    Attributes
    ----------
    harmonics : ndarray of complex, shape (H,)
        ``C_k = a_k - i b_k``: harmonic k is ``|C_k| cos(k w t + arg C_k)`` (signal units),
        phase relative to the record's time origin.
    residual_rms : float
        RMS of the residual (noise) in signal units.
    snr_db : float
        ``20 log10((|C_1| / sqrt 2) / residual_rms)``: fundamental RMS over noise RMS [dB].
    thd : float
        Total harmonic distortion ``sqrt(sum_{k>=2} |C_k|^2) / |C_1|`` (fraction).
    phase_sigma_deg : float
        Standard uncertainty of the fundamental's phase [deg].
    """

    harmonics: np.ndarray
    residual_rms: float
    snr_db: float
    thd: float
    phase_sigma_deg: float

    @property
    def fundamental(self) -> complex:
        """Complex amplitude of the fundamental (time-origin phase)."""
        return complex(self.harmonics[0])


@dataclass(frozen=True)
class StepQuality:
    """Quality figures of one reduced step.

    Attributes
    ----------
    index : int
        Position of the step in the input (0-based).
    label : str
        Where the step comes from.
    frequency_hz : float
        Excitation frequency used [Hz].
    frequency_estimated : bool
        True when the frequency was estimated from the reference.
    cycles : float
        Number of excitation periods in the record.
    snr_db : float
        Worst signal-to-noise ratio of the step's signals [dB] (the quality figure).
    thd : dict[str, float]
        Total harmonic distortion of each signal (fraction), ``"reference"`` included.
    phase_sigma_deg : float
        Worst standard phase uncertainty of a channel relative to the reference [deg].
    flags : tuple[str, ...]
        Problems, in plain words (too few cycles, clipping, dead channel).
    kept : bool
        Whether the step is in the reduced recording.
    """

    index: int
    label: str
    frequency_hz: float
    frequency_estimated: bool
    cycles: float
    snr_db: float
    thd: dict[str, float]
    phase_sigma_deg: float
    flags: tuple[str, ...] = ()
    kept: bool = True

    @property
    def ok(self) -> bool:
        """True when no flag was raised."""
        return not self.flags


def _design(t: np.ndarray, f_hz: float, harmonics: int, drift_order: int) -> np.ndarray:
    tau = 2 * (t - t[0]) / (t[-1] - t[0]) - 1
    columns = [tau ** p for p in range(drift_order + 1)]
    w = 2 * np.pi * f_hz
    for k in range(1, harmonics + 1):
        columns += [np.cos(k * w * (t - t[0])), np.sin(k * w * (t - t[0]))]
    return np.column_stack(columns)


def _harmonic_count(t: np.ndarray, f_hz: float, harmonics: int) -> int:
    nyquist = 0.5 / float(np.median(np.diff(t)))
    return max(1, min(harmonics, int(np.floor(0.98 * nyquist / f_hz))))


def estimate_frequency(time_s: np.ndarray, signal: np.ndarray, *, harmonics: int = 5,
                       drift_order: int = 2) -> float:
    """Estimate the frequency [Hz] of the dominant sinusoid of ``signal``.

    The FFT peak (Hann window, 8x zero padding) brackets the frequency; a bounded scalar
    search then maximises the energy captured by the harmonic least-squares model.
    """
    t = np.asarray(time_s, dtype=float)
    y = np.asarray(signal, dtype=float)
    dt = float(np.median(np.diff(t)))
    duration = t[-1] - t[0] + dt
    y0 = y - np.polyval(np.polyfit(t - t[0], y, min(drift_order, 2)), t - t[0])
    n = 8 * y.size
    spectrum = np.abs(np.fft.rfft(y0 * np.hanning(y.size), n))
    freqs = np.fft.rfftfreq(n, dt)
    spectrum[freqs < 1.0 / duration] = 0.0
    peak = float(freqs[int(np.argmax(spectrum))])
    if peak <= 0:
        raise RecordingError("no oscillation found in the reference signal")
    width = 1.0 / duration

    def cost(f: float) -> float:
        x = _design(t, f, _harmonic_count(t, f, harmonics), drift_order)
        beta, *_ = np.linalg.lstsq(x, y, rcond=None)
        return float(np.sum((y - x @ beta) ** 2))

    lo, hi = max(peak - width, 0.5 * peak), peak + width
    result = minimize_scalar(cost, bounds=(lo, hi), method="bounded",
                             options={"xatol": 1e-10 * peak})
    return float(result.x)


def fit_signals(time_s: np.ndarray, signals: Mapping[str, np.ndarray], frequency_hz: float, *,
                harmonics: int = 5, drift_order: int = 2) -> dict[str, SignalFit]:
    """Least-squares harmonic fit of several signals sampled at the same times.

    Parameters
    ----------
    time_s : ndarray, shape (m,)
        Sample times [s].
    signals : dict[str, ndarray, shape (m,)]
        Signals to fit.
    frequency_hz : float
        Excitation (fundamental) frequency [Hz].
    harmonics : int
        Harmonics fitted (limited below the Nyquist frequency).
    drift_order : int
        Degree of the drift polynomial (0 = offset only).

    Returns
    -------
    dict[str, SignalFit]
    """
    t = np.asarray(time_s, dtype=float)
    h = _harmonic_count(t, frequency_hz, harmonics)
    x = _design(t, frequency_hz, h, drift_order)
    names = list(signals)
    y = np.column_stack([np.asarray(signals[n], dtype=float) for n in names])
    beta, *_ = np.linalg.lstsq(x, y, rcond=None)
    residual = y - x @ beta
    dof = max(t.size - x.shape[1], 1)
    p = drift_order + 1
    out: dict[str, SignalFit] = {}
    for j, name in enumerate(names):
        c = beta[p::2, j] - 1j * beta[p + 1::2, j]
        rms = float(np.sqrt(np.sum(residual[:, j] ** 2) / dof))
        a1 = abs(c[0])
        snr = 300.0 if rms == 0 else (-300.0 if a1 == 0 else
                                      20 * math.log10(a1 / math.sqrt(2) / rms))
        thd = float(np.sqrt(np.sum(np.abs(c[1:]) ** 2)) / a1) if a1 > 0 else math.inf
        sigma = math.degrees(rms * math.sqrt(2.0 / t.size) / a1) if a1 > 0 else 180.0
        out[name] = SignalFit(c, rms, float(snr), thd, min(sigma, 180.0))
    return out


def _clipped(y: np.ndarray) -> str | None:
    """Flat tops: >= 1 % of the samples at the extreme value in runs averaging >= 3."""
    span = float(np.ptp(y))
    if span == 0:
        return None
    tol = 1e-9 * span
    for side, extreme, at in (("top", y.max(), y >= y.max() - tol),
                              ("bottom", y.min(), y <= y.min() + tol)):
        count = int(np.count_nonzero(at))
        if count < max(3, 0.01 * y.size):
            continue
        runs = int(np.count_nonzero(np.diff(np.concatenate([[0], at.astype(np.int8)])) == 1))
        if count / max(runs, 1) >= 3:
            return f"clipped at the {side} ({extreme:.6g}, {count} samples flat)"
    return None


@dataclass(frozen=True)
class _Limits:
    min_cycles: float
    dead_snr_db: float
    full_scale: Mapping[str, float]


def _flags(step: StepRecord, fits: Mapping[str, SignalFit], cycles: float,
           limits: _Limits) -> list[str]:
    flags: list[str] = []
    if cycles < limits.min_cycles:
        flags.append(f"too few cycles: {cycles:.2f} periods recorded, need at least "
                     f"{limits.min_cycles:g}")
    for name, y in step.signals.items():
        fs = limits.full_scale.get(name)
        clip = _clipped(y)
        if fs is not None and np.max(np.abs(y)) >= 0.999 * fs:
            clip = f"reaches full scale {fs:g}"
        if clip:
            flags.append(f"signal '{name}' {clip}")
        if np.ptp(y) == 0:
            flags.append(f"signal '{name}' is dead (constant {y[0]:g})")
        elif fits[name].snr_db < limits.dead_snr_db:
            flags.append(f"signal '{name}' looks dead: no coherent response at the excitation "
                         f"frequency (SNR {fits[name].snr_db:.1f} dB)")
    return flags


def reduce_steps(steps: Sequence[StepRecord], *, test: TestKind = "shaker",
                 eccentricity_mm: float | None = None, harmonics: int = 5,
                 drift_order: int = 2, min_cycles: float = 3.0, dead_snr_db: float = 0.0,
                 full_scale: Mapping[str, float] | None = None, drop_flagged: bool = True,
                 metadata: Mapping[str, str] | None = None, source: str | None = None,
                 notes: Sequence[str] = ()) -> tuple[SteppedSine, tuple[StepQuality, ...]]:
    """Reduce time-history steps to a stepped-sine recording.

    Parameters
    ----------
    steps : sequence of StepRecord
        One record per frequency step, in sweep order; all with the same channels.
    test : {"cam", "shaker"}
        Test kind of the result.
    eccentricity_mm : float, optional
        Cam eccentricity [mm]; for a cam test without it, the median measured base
        displacement is used (and said in the notes).
    harmonics : int
        Harmonics fitted (fundamental included), default 5.
    drift_order : int
        Degree of the polynomial that absorbs offset and drift (default 2).
    min_cycles : float
        Fewer excitation periods than this flags the step.
    dead_snr_db : float
        A signal whose fundamental SNR is below this is flagged dead.
    full_scale : dict[str, float], optional
        Signal name (``"reference"``, sensor, ``"force"``) -> acquisition full scale; reaching
        it flags clipping (besides the flat-top detection).
    drop_flagged : bool
        Leave flagged steps out of the recording (default).  Steps whose reference is dead
        or clipped are always left out.
    metadata, source, notes
        Passed to the :class:`SteppedSine`.

    Returns
    -------
    recording : SteppedSine
    quality : tuple of StepQuality
        One per input step (kept or not).

    Raises
    ------
    RecordingError
        No steps, channels that differ between steps, no usable step, or frequencies that
        are not one monotonic sweep.
    """
    if not steps:
        raise RecordingError("no time-history steps to reduce", file=source)
    names = tuple(steps[0].channels)
    has_force = steps[0].force_N is not None
    limits = _Limits(min_cycles, dead_snr_db, dict(full_scale or {}))
    qualities: list[StepQuality] = []
    rows: list[tuple[float, float, dict[str, complex], complex | None]] = []
    for index, step in enumerate(steps):
        label = step.label or f"step {index + 1}"
        if tuple(step.channels) != names or (step.force_N is not None) != has_force:
            raise RecordingError(f"{label}: channels {list(step.signals)} differ from the "
                                 f"first step's", file=source)
        t = step.time_s
        estimated = step.frequency_hz is None
        f = estimate_frequency(t, step.reference_m_s2, harmonics=harmonics,
                               drift_order=drift_order) if estimated else step.frequency_hz
        fits = fit_signals(t, step.signals, f, harmonics=harmonics, drift_order=drift_order)
        cycles = float(f * (t[-1] - t[0] + float(np.median(np.diff(t)))))
        flags = _flags(step, fits, cycles, limits)
        ref = fits[REFERENCE].fundamental
        reference_bad = any(f"signal '{REFERENCE}'" in fl for fl in flags) or abs(ref) == 0
        kept = not reference_bad and not (drop_flagged and flags)
        sigma_ref = fits[REFERENCE].phase_sigma_deg
        phase_sigma = max([math.hypot(fits[n].phase_sigma_deg, sigma_ref)
                           for n in step.signals if n != REFERENCE] or [sigma_ref])
        qualities.append(StepQuality(
            index=index, label=label, frequency_hz=f, frequency_estimated=estimated,
            cycles=cycles, snr_db=min(fit.snr_db for fit in fits.values()),
            thd={n: fit.thd for n, fit in fits.items()}, phase_sigma_deg=phase_sigma,
            flags=tuple(flags), kept=kept))
        if kept:
            rotate = np.conj(ref) / abs(ref)
            channels = {n: fits[n].fundamental * rotate for n in names}
            force = fits[FORCE].fundamental * rotate if has_force else None
            rows.append((f, abs(ref), channels, force))
    dropped = [q for q in qualities if not q.kept]
    all_notes = list(notes)
    all_notes += [f"{q.label} ({q.frequency_hz:.4g} Hz) left out: {'; '.join(q.flags)}"
                  for q in dropped]
    all_notes += [f"{q.label} ({q.frequency_hz:.4g} Hz) kept despite: {'; '.join(q.flags)}"
                  for q in qualities if q.kept and q.flags]
    if not rows:
        raise RecordingError("no usable step: every step was flagged ("
                             + "; ".join(f"{q.label}: {q.flags[0]}" for q in dropped if q.flags)
                             + ")", file=source)
    freq = np.array([r[0] for r in rows])
    if freq.size > 1:
        d = np.diff(freq)
        if not (np.all(d > 0) or np.all(d < 0)):
            kept = [q for q in qualities if q.kept]
            bad = int(np.argmax(np.sign(d) != np.sign(d[0]))) + 1
            raise RecordingError(
                f"step frequencies are not one monotonic sweep: {kept[bad].label} at "
                f"{freq[bad]:.6g} Hz follows {kept[bad - 1].label} at {freq[bad - 1]:.6g} Hz",
                file=source)
    base = np.array([r[1] for r in rows])
    if test == "cam" and eccentricity_mm is None:
        eccentricity_mm = float(f"{np.median(1e3 * base / (2 * np.pi * freq) ** 2):.6g}")
        all_notes.append(f"cam test without eccentricity_mm: assumed {eccentricity_mm:.6g} mm, "
                         "the median base acceleration / w^2")
    meta = {"reduced_by": "sbcore least-squares harmonic fit",
            "harmonics": str(harmonics), **dict(metadata or {})}
    rec = SteppedSine(
        frequency_hz=freq, base_acc_amp_m_s2=base,
        channels={n: np.array([r[2][n] for r in rows]) for n in names},
        force=np.array([r[3] for r in rows]) if has_force else None, test=test,
        eccentricity_mm=eccentricity_mm, metadata=meta, source=source,
        notes=tuple(all_notes))
    return rec, tuple(qualities)


@dataclass(frozen=True, eq=False)
class TimeHistorySet:
    """Steps read from a time-history file, with the file's test description.

    Attributes
    ----------
    steps : tuple of StepRecord
    test : {"cam", "shaker"}
    eccentricity_mm : float or None
    metadata : dict[str, str]
    source : str
    notes : tuple[str, ...]
    """

    steps: tuple[StepRecord, ...]
    test: TestKind = "shaker"
    eccentricity_mm: float | None = None
    metadata: dict[str, str] = field(default_factory=dict)
    source: str = ""
    notes: tuple[str, ...] = ()

    def reduce(self, **options: object) -> tuple[SteppedSine, tuple[StepQuality, ...]]:
        """:func:`reduce_steps` with this set's test, eccentricity, metadata and notes."""
        return reduce_steps(self.steps, test=self.test, eccentricity_mm=self.eccentricity_mm,
                            metadata=self.metadata, source=self.source, notes=self.notes,
                            **options)  # type: ignore[arg-type]
