"""A fitting problem: which parameters, which data with which weights, which model.

A :class:`Problem` is frozen data — the parameter layout (:mod:`.spec`), the recordings,
their fitted channels with the noise standard deviations that weight them, the model kind
(linear FE, or harmonic balance with its settings) and the objective — and it has **one**
residual function, :meth:`Problem.residuals`, evaluated for a whole population of
parameter vectors at once.  Every fit of the project (``sbcore fit``, the GUI fit, every
step of the diagnosis) is a :class:`Problem` solved by :func:`sbcore.fitting.solve.solve`.

Data
----
Each recording contributes its acceleration channels as transmissibilities
``H = channel / base_acc_amp`` (absolute sensor acceleration per unit base acceleration,
complex) and its force channel (if any, and wanted) as force per unit base acceleration
[N s^2/m]; the impedance ``Z = i w F / a0`` differs from it by a known factor.

Weights
-------
The noise of every channel is estimated from the recordings themselves
(:func:`sbcore.quality.pooled_noise`, pooled over the recordings of one channel and test
kind: one sensor on one rig has one noise level), unless a fixed :class:`NoiseModel` is
given.  The same recordings are therefore weighted the same by ``sbcore fit`` and
``sbcore diagnose``.

Objectives
----------
``"log"`` (default)
    Weighted least squares on log-magnitude and phase: the complex residual
    ``log(H_model / H_data)`` has real part ``ln|H_m| - ln|H_d|`` (relative magnitude
    error) and imaginary part the phase difference [rad], wrapped to (-pi, pi]; each is
    divided by its channel's noise standard deviation.  The sum of squares is a
    chi-square; ``cost`` is its mean (about 1 when model and noise agree).
``"paper"``
    The seed paper's error: mean absolute difference of the transmissibility magnitude
    ``| |H_m| - |H_d| |`` within +/- ``band_half_width_hz`` of each acceleration channel's
    measured resonance peak.

The rule for values that are not finite
---------------------------------------
A model value that is not finite (a harmonic-balance step whose Newton iteration did not
converge is returned as NaN; a model value of zero has no logarithm) gives every residual
it enters the value :data:`NONFINITE_RESIDUAL` — in both objectives, for every fit — and
is counted (:attr:`Residuals.nonfinite`, :attr:`Residuals.nonconverged`, reported in the
:class:`~sbcore.fitting.result.FitResult`).  Candidates compared by their chi-square
(the diagnosis' BIC) are therefore always scored under the same rule.

Calibration
-----------
With ``calibration=True`` (the diagnosis), each channel of each recording may carry a
small unknown gain and phase error (a calibration error of the accelerometer or force
cell).  It is profiled out: every model channel is scaled by the complex factor that
minimises its log residual over the computed steps of the recording, bounded to
:data:`MAX_GAIN_REL` in magnitude and :data:`MAX_GAIN_PHASE_DEG` in phase, so that a
calibration error is not mistaken for missing physics (and missing physics, which depends
on frequency, is not absorbed by it).

Evaluation
----------
:meth:`Problem.evaluate` computes the model for a batch of parameter vectors (P, k):
the linear model in one vectorised call per distinct parameter population
(:func:`sbcore.response.population_response_for`), the harmonic-balance model one sweep
per distinct member and recording (:func:`sbcore.fitting.nonlinear.population_nonlinear_response`),
only at the steps the channels use.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING, Literal

import numpy as np

from ..errors import InputError
from ..model import Damper
from ..quality import ChannelNoise, pooled_noise
from .spec import ParameterLayout

if TYPE_CHECKING:
    from ..recordings import SteppedSine
    from .linearised import EquivalentLinear

__all__ = [
    "DEFAULT_NOISE",
    "FORCE",
    "MAX_GAIN_PHASE_DEG",
    "MAX_GAIN_REL",
    "NONFINITE_RESIDUAL",
    "ChannelData",
    "Evaluation",
    "HarmonicBalance",
    "NoiseModel",
    "ObjectiveKind",
    "Problem",
    "Residuals",
    "build_channels",
    "estimate_channel_noise",
    "paper_error",
    "recording_labels",
    "with_noise",
]

ObjectiveKind = Literal["log", "paper"]
FORCE = "force"
#: the residual of every point whose model value is not finite (module docstring)
NONFINITE_RESIDUAL = 1e6
#: bound of the per-channel calibration gain (relative magnitude)
MAX_GAIN_REL = 0.03
#: bound of the per-channel calibration phase [deg]
MAX_GAIN_PHASE_DEG = 1.5


@dataclass(frozen=True)
class NoiseModel:
    """Fixed noise standard deviations used as residual weights of every channel.

    Parameters
    ----------
    magnitude_rel : float
        Relative (log) magnitude noise of a channel, e.g. 0.02 for 2 %.
    phase_deg : float
        Phase noise [deg].
    """

    magnitude_rel: float = 0.02
    phase_deg: float = 1.0

    def __post_init__(self) -> None:
        if not (self.magnitude_rel > 0 and self.phase_deg > 0):
            raise InputError("noise standard deviations must be positive")


DEFAULT_NOISE = NoiseModel()


@dataclass(frozen=True)
class HarmonicBalance:
    """The harmonic-balance model and its settings.

    Parameters
    ----------
    harmonics : int
        Harmonics of the balance; 1 (default) is the describing function of the paper.
    tol : float
        Newton tolerance on the relative residual ``||R|| / ||F||``.
    max_iter : int
        Newton iterations per step.
    samples : int or None
        AFT time samples per period (engine default: 64 for H = 1); fewer make strand
        friction (a time march) faster at a small loss of accuracy.
    strand_spread : tuple of float
        Strand friction: the Jenkins sliders' curvature thresholds relative to
        ``<arm>.strand_slip_curvature_per_m`` (one slider at the threshold by default;
        several spread the softening over a range of amplitudes).
    workers : int or None
        Processes that solve a population's sweeps in parallel; None (default) uses this
        process's setting (:func:`sbcore.fitting.nonlinear.set_population_workers`: 1 in
        the library, the usable CPUs up to 4 in ``sbcore fit`` / ``diagnose`` and the GUI);
        1 solves them in this process.  Worker processes start by ``forkserver``, which
        re-imports the calling script: a script asking for more than 1 must guard its top
        level with ``if __name__ == "__main__":``.  The results do not depend on it.
    early_jumps : bool
        Where the model has two stable states at a step (the overhang of a hardening or
        softening resonance), the reading may be in either: the sweep's jump may come
        early (:mod:`sbcore.fitting.branches`; each recording is solved in both
        directions, twice the sweeps).  Off by default: the state the recorded sweep
        reaches.
    """

    harmonics: int = 1
    tol: float = 1e-8
    max_iter: int = 30
    samples: int | None = None
    strand_spread: tuple[float, ...] = (1.0,)
    workers: int | None = None
    early_jumps: bool = False

    def __post_init__(self) -> None:
        if int(self.harmonics) < 1:
            raise InputError("harmonics must be >= 1")

    name = "harmonic_balance"


@dataclass(frozen=True, eq=False)
class ChannelData:
    """One fitted channel of one recording.

    Attributes
    ----------
    recording : int
        Index of the recording.
    channel : str
        Sensor name, or ``"force"``.
    rows : numpy.ndarray
        Indices of the used steps in the recording.
    frequency_hz : numpy.ndarray
        (m,) their frequencies [Hz].
    data : numpy.ndarray
        (m,) complex transmissibility (sensors) or force per base acceleration [N s^2/m].
    sigma_magnitude : float or numpy.ndarray
        Weight of the log-magnitude residuals (standard deviation, relative); one per
        step (m,) where the noise varies over the steps (an additive noise floor,
        :class:`sbcore.quality.ChannelNoise`).
    sigma_phase_rad : float or numpy.ndarray
        Weight of the phase residuals [rad], likewise.
    band : numpy.ndarray
        (m,) bool, the paper objective's band around the measured resonance.
    """

    recording: int
    channel: str
    rows: np.ndarray
    frequency_hz: np.ndarray
    data: np.ndarray
    sigma_magnitude: float | np.ndarray
    sigma_phase_rad: float | np.ndarray
    band: np.ndarray = field(repr=False)

    @property
    def size(self) -> int:
        return int(self.rows.size)

    def restricted(self, mask: np.ndarray) -> ChannelData:
        """This channel at the steps where ``mask`` (m,) holds."""
        m = np.asarray(mask, dtype=bool)

        def per_step(s: float | np.ndarray) -> float | np.ndarray:
            return s[m] if isinstance(s, np.ndarray) else s

        return ChannelData(self.recording, self.channel, self.rows[m], self.frequency_hz[m],
                           self.data[m], per_step(self.sigma_magnitude),
                           per_step(self.sigma_phase_rad), self.band[m])


def recording_labels(recordings: Sequence[SteppedSine]) -> tuple[str, ...]:
    """Unique labels: each file's stem, else ``rec<i>``; duplicates get ``#<i>``."""
    raw = []
    for i, rec in enumerate(recordings):
        src = getattr(rec, "source", None)
        raw.append(os.path.splitext(os.path.basename(src))[0] if src else f"rec{i}")
    return tuple(lab if raw.count(lab) == 1 else f"{lab}#{i}" for i, lab in enumerate(raw))


def _band(f: np.ndarray, data: np.ndarray, half_width_hz: float) -> np.ndarray:
    peak = f[int(np.argmax(np.abs(data)))]
    return np.abs(f - peak) <= half_width_hz + 1e-12


def estimate_channel_noise(channels: Sequence[ChannelData],
                           recordings: Sequence[SteppedSine]) -> tuple[ChannelNoise, ...]:
    """The noise of every channel entry, pooled over the recordings of one channel and
    test kind (:func:`sbcore.quality.pooled_noise`)."""
    groups: dict[tuple[str, str], list[int]] = {}
    for i, c in enumerate(channels):
        groups.setdefault((c.channel, recordings[c.recording].test), []).append(i)
    pooled: dict[int, ChannelNoise] = {}
    for members in groups.values():
        n = pooled_noise([(channels[i].frequency_hz, channels[i].data) for i in members])
        pooled.update(dict.fromkeys(members, n))
    return tuple(pooled[i] for i in range(len(channels)))


def with_noise(channels: Sequence[ChannelData], noise: Sequence[ChannelNoise]
               ) -> tuple[ChannelData, ...]:
    """The channels weighted by ``noise`` (one entry per channel)."""
    return tuple(replace(c, sigma_magnitude=n.magnitude_rel, sigma_phase_rad=n.phase_rad)
                 for c, n in zip(channels, noise, strict=True))


def build_channels(
    damper: Damper,
    recordings: Sequence[SteppedSine],
    *,
    channels: Sequence[str] | None = None,
    use_force: bool = True,
    frequency_range_hz: tuple[float, float] | None = None,
    noise: NoiseModel | None = DEFAULT_NOISE,
    band_half_width_hz: float = 1.0,
) -> tuple[ChannelData, ...]:
    """The fitted channels of ``recordings`` against ``damper``.

    Parameters
    ----------
    damper : Damper
    recordings : sequence of SteppedSine
    channels : sequence of str, optional
        Restrict to these sensor names (and ``"force"``); default: every recorded one.
    use_force : bool
        Fit the force channel where recorded.
    frequency_range_hz : (float, float), optional
        Use only steps within this band [Hz].
    noise : NoiseModel or None
        Fixed residual weights; ``None`` estimates each channel's noise from the data
        (:func:`estimate_channel_noise`).
    band_half_width_hz : float
        Half-width of the paper objective's band around the resonance [Hz].

    Raises
    ------
    InputError
        A recording channel the model does not have, an unknown channel in
        ``channels``, or nothing left to fit.
    """
    if len(recordings) == 0:
        raise InputError("no recordings to fit")
    sensors = set(damper.sensor_names)
    wanted = None if channels is None else set(channels)
    if wanted is not None:
        unknown = wanted - sensors - {FORCE}
        if unknown:
            raise InputError(
                f"unknown channel(s) {', '.join(sorted(unknown))}; the model has sensors "
                f"{', '.join(sorted(sensors)) or '(none)'} and 'force'"
            )
    out: list[ChannelData] = []
    fixed = noise if noise is not None else DEFAULT_NOISE
    sig_m, sig_p = fixed.magnitude_rel, float(np.deg2rad(fixed.phase_deg))
    for r, rec in enumerate(recordings):
        f = np.asarray(rec.frequency_hz, dtype=float)
        rows = np.arange(f.size)
        if frequency_range_hz is not None:
            lo, hi = frequency_range_hz
            rows = rows[(f >= lo) & (f <= hi)]
        base = np.asarray(rec.base_acc_amp_m_s2, dtype=float)
        for name in rec.channels:
            if name not in sensors:
                raise InputError(
                    f"recording channel {name!r} is not a sensor of the model "
                    f"(sensors: {', '.join(sorted(sensors)) or 'none'})",
                    file=rec.source, column=f"{name}_amp_m_s2",
                )
        names = [n for n in rec.channels if wanted is None or n in wanted]
        if use_force and rec.force is not None and (wanted is None or FORCE in wanted):
            names.append(FORCE)
        if rows.size == 0:
            continue
        for name in names:
            values = rec.force if name == FORCE else rec.channels[name]
            data = np.asarray(values, dtype=complex)[rows] / base[rows]
            if np.any(np.abs(data) == 0):
                raise InputError(f"channel {name!r} has zero amplitudes; cannot fit its log",
                                 file=rec.source)
            out.append(ChannelData(r, name, rows, f[rows], data, sig_m, sig_p,
                                   _band(f[rows], data, band_half_width_hz)))
    if not out:
        raise InputError("the recordings have no channel (and frequency) to fit")
    if noise is None:
        return with_noise(out, estimate_channel_noise(out, recordings))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class Evaluation:
    """The model of a population at every recording.

    Attributes
    ----------
    channels : list of dict
        Per recording, channel name -> (P, n) complex response per unit base
        acceleration at every step (NaN at steps not computed or not converged).
    nonconverged : numpy.ndarray
        (P,) harmonic-balance steps of each member whose Newton iteration did not
        converge (0 for the linear model).
    """

    channels: list[dict[str, np.ndarray]]
    nonconverged: np.ndarray


@dataclass(frozen=True, eq=False)
class Residuals:
    """Residuals of a population.

    Attributes
    ----------
    values : numpy.ndarray
        (P, N) real residuals (non-finite ones replaced by :data:`NONFINITE_RESIDUAL`).
    nonfinite : numpy.ndarray
        (P,) residuals of each member that were not finite.
    nonconverged : numpy.ndarray
        (P,) harmonic-balance steps of each member that did not converge.
    """

    values: np.ndarray
    nonfinite: np.ndarray
    nonconverged: np.ndarray


def _finite(r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ok = np.isfinite(r)
    return np.where(ok, r, NONFINITE_RESIDUAL), np.sum(~ok, axis=-1)


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything a fit needs, and its one residual function.

    Parameters
    ----------
    layout : ParameterLayout
        The search vector and its mapping to per-recording models.
    recordings : tuple of SteppedSine
    channels : tuple of ChannelData
        From :func:`build_channels`, weighted by their noise.
    objective : {"log", "paper"}
    harmonic_balance : HarmonicBalance, EquivalentLinear or None
        The harmonic-balance model; ``None`` is the linear FE model;
        :class:`~sbcore.fitting.linearised.EquivalentLinear` the harmonic balance
        linearised at frozen amplitudes (a screening model).
    calibration : bool
        Profile out a bounded calibration factor per channel (module docstring).
    noise : tuple of ChannelNoise or None
        The noise estimates behind the weights (for reports), one per channel.
    """

    layout: ParameterLayout
    recordings: tuple[SteppedSine, ...]
    channels: tuple[ChannelData, ...]
    objective: ObjectiveKind = "log"
    harmonic_balance: HarmonicBalance | EquivalentLinear | None = None
    calibration: bool = False
    noise: tuple[ChannelNoise, ...] | None = None

    def __post_init__(self) -> None:
        if self.objective not in ("log", "paper"):
            raise InputError(f"unknown objective {self.objective!r}; use 'log' or 'paper'")
        if self.objective == "paper" and not any(c.channel != FORCE for c in self.channels):
            raise InputError("the paper objective needs acceleration channels")
        if self.harmonic_balance is None and (self.layout.has_nonlinear
                                              or self.layout.damper.nonlinear):
            raise InputError("nonlinear parameters need the harmonic-balance model "
                             "(model='harmonic_balance', sbcore fit --nonlinear)")

    # -- derived problems --------------------------------------------------------------

    def restricted(self, masks: Sequence[np.ndarray]) -> Problem:
        """The problem with channel ``i`` restricted to the steps where ``masks[i]`` holds."""
        return replace(self, channels=tuple(c.restricted(m) for c, m in
                                            zip(self.channels, masks, strict=True)))

    def reweighted(self, x: np.ndarray, *, floor: NoiseModel = NoiseModel(1e-4, 1e-3)) -> Problem:
        """A copy whose weights are the residual RMS of each channel at ``x`` (k,)."""
        blocks = self.log_ratios(np.atleast_2d(x))
        new = []
        for c, z in zip(self.channels, blocks, strict=True):
            z = np.where(np.isfinite(z[0]), z[0], 0.0)
            sm = max(float(np.sqrt(np.mean(z.real**2))), floor.magnitude_rel)
            sp = max(float(np.sqrt(np.mean(z.imag**2))), np.deg2rad(floor.phase_deg))
            new.append(replace(c, sigma_magnitude=sm, sigma_phase_rad=sp))
        return replace(self, channels=tuple(new))

    # -- sizes -------------------------------------------------------------------------
    @property
    def n_residuals(self) -> int:
        """Real residuals of the ``"log"`` objective (2 per point)."""
        return 2 * sum(c.size for c in self.channels)

    @property
    def model_name(self) -> str:
        return "linear" if self.harmonic_balance is None else self.harmonic_balance.name

    @cached_property
    def rows_used(self) -> tuple[np.ndarray | None, ...]:
        """Per recording, the sorted step indices some channel uses (None: none)."""
        out: list[np.ndarray | None] = []
        for r in range(len(self.recordings)):
            rows = [c.rows for c in self.channels if c.recording == r and c.size]
            out.append(np.unique(np.concatenate(rows)) if rows else None)
        return tuple(out)

    # -- the model -----------------------------------------------------------------------
    def evaluate(self, X: np.ndarray, cancel: Callable[[], bool] | None = None) -> Evaluation:
        """The model for physical parameter vectors ``X`` (P, k), calibrated if asked.

        ``cancel`` (harmonic balance) is polled before each member's sweep; true raises
        :class:`~sbcore.fitting.nonlinear.EvaluationCancelled`.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        from .linearised import EquivalentLinear, equivalent_linear_channels

        if self.harmonic_balance is None:
            ev = Evaluation(_linear_channels(self.layout, X, self.recordings),
                            np.zeros(X.shape[0], dtype=int))
        elif isinstance(self.harmonic_balance, EquivalentLinear):
            ev = Evaluation(*equivalent_linear_channels(self.layout, X, self.recordings,
                                                        self.rows_used, self.harmonic_balance,
                                                        cancel))
        elif self.harmonic_balance.early_jumps:
            from .branches import early_jump_channels

            chans, bad, _ = early_jump_channels(self.layout, X, self.recordings,
                                                self.rows_used, self.harmonic_balance,
                                                self.channels, cancel)
            ev = Evaluation(chans, bad)
        else:
            from .nonlinear import harmonic_balance_channels

            chans, bad = harmonic_balance_channels(self.layout, X, self.recordings,
                                                   self.rows_used, self.harmonic_balance,
                                                   cancel)
            ev = Evaluation(chans, bad)
        if self.calibration:
            ev = Evaluation(_calibrated(self.recordings, ev.channels), ev.nonconverged)
        return ev

    def model_channels(self, X: np.ndarray) -> list[dict[str, np.ndarray]]:
        """Per recording, channel -> (P, n) model response for physical parameters X."""
        return self.evaluate(X).channels

    def model_for(self, x: np.ndarray, recording: int = 0) -> Damper:
        """The fitted model of ``recording`` at physical parameters ``x`` (k,), with the
        nonlinear elements its nonlinear parameters describe."""
        d = self.layout.damper_for(x, recording)
        if self.harmonic_balance is None:
            return d
        from .nonlinear import nonlinear_elements

        els = nonlinear_elements(self.layout.damper, self.layout.nonlinear_values(x, recording),
                                 strand_spread=self.harmonic_balance.strand_spread)
        return replace(d, nonlinear=tuple(d.nonlinear) + els) if els else d

    def curves(self, x: np.ndarray) -> list[dict[str, np.ndarray]]:
        """Per recording, channel -> (n,) model response at one parameter vector ``x``."""
        return [{k: v[0] for k, v in ch.items()} for ch in self.model_channels(x[None])]

    # -- residuals ---------------------------------------------------------------------
    def _ratios(self, model: list[dict[str, np.ndarray]]) -> list[np.ndarray]:
        out = []
        for c in self.channels:
            m = model[c.recording][c.channel]
            if c.rows.size != m.shape[1]:
                m = m[:, c.rows]
            out.append(m / c.data[None])
        return out

    def log_ratios(self, X: np.ndarray) -> list[np.ndarray]:
        """Per channel, the unweighted complex ``log(H_m / H_d)`` (P, m); NaN where the
        model is not finite."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return [np.log(q) for q in self._ratios(self.model_channels(X))]

    def blocks_of(self, model: list[dict[str, np.ndarray]]) -> list[np.ndarray]:
        """Per channel, the weighted complex residual (P, m) of model channels ``model``,
        non-finite values replaced by the rule of the module docstring."""
        out = []
        with np.errstate(divide="ignore", invalid="ignore"):
            for c, q in zip(self.channels, self._ratios(model), strict=True):
                z = np.log(q)
                re, _ = _finite(z.real / c.sigma_magnitude)
                im, _ = _finite(z.imag / c.sigma_phase_rad)
                out.append(re + 1j * im)
        return out

    def residual_blocks(self, x: np.ndarray) -> list[np.ndarray]:
        """Per channel, the weighted complex residual (m,) at one parameter vector."""
        return [b[0] for b in self.blocks_of(self.model_channels(x[None]))]

    def residuals(self, X: np.ndarray, cancel: Callable[[], bool] | None = None) -> Residuals:
        """The residuals of a population ``X`` (P, k) of physical parameter vectors.

        ``"log"``: per channel the weighted log-magnitude residuals, then the weighted
        phase residuals; ``"paper"``: the square roots of the absolute magnitude errors
        in the resonance bands, so that the sum of squares is ``N * cost``.
        """
        ev = self.evaluate(X, cancel)
        if self.objective == "log":
            parts = []
            with np.errstate(divide="ignore", invalid="ignore"):
                for c, q in zip(self.channels, self._ratios(ev.channels), strict=True):
                    z = np.log(q)
                    parts.append(z.real / c.sigma_magnitude)
                    parts.append(z.imag / c.sigma_phase_rad)
            values, bad = _finite(np.concatenate(parts, axis=1))
            return Residuals(values, bad, ev.nonconverged)
        e, bad = self._paper_errors(ev)
        return Residuals(np.sqrt(e + 1e-12), bad, ev.nonconverged)

    def _paper_errors(self, ev: Evaluation) -> tuple[np.ndarray, np.ndarray]:
        parts = []
        for c in self.channels:
            if c.channel == FORCE:
                continue
            m = ev.channels[c.recording][c.channel][:, c.rows][:, c.band]
            parts.append(np.abs(np.abs(m) - np.abs(c.data[c.band])[None]))
        return _finite(np.concatenate(parts, axis=1))

    def cost(self, X: np.ndarray, cancel: Callable[[], bool] | None = None) -> np.ndarray:
        """(P,) mean squared weighted residual (``"log"``) or the paper's error."""
        if self.objective == "log":
            r = self.residuals(X, cancel).values
            return np.mean(r * r, axis=1)
        return np.mean(self._paper_errors(self.evaluate(X, cancel))[0], axis=1)

    def paper_cost(self, x: np.ndarray) -> float:
        """The paper's error at ``x`` (NaN without acceleration channels)."""
        if not any(c.channel != FORCE for c in self.channels):
            return float("nan")
        return float(replace(self, objective="paper").cost(x[None])[0])


def _channels_of(resp: object) -> dict[str, np.ndarray]:
    ch = dict(resp.acceleration)  # type: ignore[attr-defined]
    ch[FORCE] = resp.force  # type: ignore[attr-defined]
    return ch


def _on_grids(recordings: Sequence[SteppedSine], members: list[int], compute: object,
              out: list[dict[str, np.ndarray] | None]) -> None:
    """Compute ``members`` (recordings of one population) on their union of frequencies."""
    freqs = [np.asarray(recordings[r].frequency_hz, dtype=float) for r in members]
    if all(np.array_equal(fr, freqs[0]) for fr in freqs[1:]):
        ch = _channels_of(compute(freqs[0]))  # type: ignore[operator]
        for r in members:
            out[r] = ch
        return
    union, inverse = np.unique(np.concatenate(freqs), return_inverse=True)
    full = _channels_of(compute(union))  # type: ignore[operator]
    start = 0
    for r, fr in zip(members, freqs, strict=True):
        idx = inverse[start : start + fr.size]
        start += fr.size
        out[r] = {name: a[:, idx] for name, a in full.items()}


def _linear_channels(layout: ParameterLayout, X: np.ndarray,
                     recordings: Sequence[SteppedSine]) -> list[dict[str, np.ndarray]]:
    """Per recording, channel -> (P, n) of the linear model at every step.

    Recordings sharing a population are computed in one call on the union of their
    frequencies; parameter sets of bending stiffness, damping coefficients and clamp
    values need no damper per member (:func:`sbcore.response.population_response_for`).
    """
    from ..response import fast_parameter_names, population_response, population_response_for

    out: list[dict[str, np.ndarray] | None] = [None] * len(recordings)
    n_groups = 1 if not layout.has_per_recording else len(recordings)
    names0, _ = layout.value_matrix(X[:1], 0)
    fast = layout.size > 0 and set(names0) <= set(fast_parameter_names(layout.damper))
    for g in range(n_groups):
        members = list(range(len(recordings))) if n_groups == 1 else [g]
        if fast:
            names, V = layout.value_matrix(X, g)

            def by_values(f: np.ndarray, names: tuple[str, ...] = names,
                          V: np.ndarray = V) -> object:
                return population_response_for(layout.damper, names, V, f)

            _on_grids(recordings, members, by_values, out)
        else:
            pop = [layout.damper_for(x, g) for x in X]

            def by_dampers(f: np.ndarray, pop: list[Damper] = pop) -> object:
                return population_response(pop, f)

            _on_grids(recordings, members, by_dampers, out)
    return [o for o in out if o is not None]


def _profile_gain(model: np.ndarray, data: np.ndarray) -> np.ndarray:
    """Bounded complex log-gain per member, (P,) for model (P, n), data (n,)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.log(data[None] / model)
    ok = np.isfinite(z)
    g = np.sum(np.where(ok, z, 0.0), axis=1) / np.maximum(np.sum(ok, axis=1), 1)
    lim = np.deg2rad(MAX_GAIN_PHASE_DEG)
    return np.clip(g.real, -MAX_GAIN_REL, MAX_GAIN_REL) + 1j * np.clip(g.imag, -lim, lim)


def _calibrated(recordings: Sequence[SteppedSine], model: list[dict[str, np.ndarray]]
                ) -> list[dict[str, np.ndarray]]:
    out = []
    for rec, chans in zip(recordings, model, strict=True):
        base = np.asarray(rec.base_acc_amp_m_s2, dtype=float)
        new = {}
        for name, m in chans.items():
            raw = rec.force if name == FORCE else rec.channels.get(name)
            if raw is None:
                new[name] = m
                continue
            data = np.asarray(raw, dtype=complex) / base
            new[name] = m * np.exp(_profile_gain(m, data))[:, None]
        out.append(new)
    return out


def paper_error(damper: Damper, recording: SteppedSine, *, half_width_hz: float = 1.0,
                harmonic_balance: HarmonicBalance | None = None) -> float:
    """The seed paper's error of ``damper`` (with its nonlinear elements) at one recording.

    Mean over the acceleration channels' steps within +/- ``half_width_hz`` of each
    channel's measured resonance of ``| |H_model| - |H_data| |`` (transmissibility
    magnitudes, dimensionless).  NaN when the recording has no acceleration channel.
    """
    try:
        chans = build_channels(damper, [recording], use_force=False,
                               band_half_width_hz=half_width_hz)
    except InputError:
        return float("nan")
    hb = harmonic_balance
    if hb is None and damper.nonlinear:
        hb = HarmonicBalance()
    layout = ParameterLayout.fixed(damper, recording_labels([recording]))
    problem = Problem(layout, (recording,), chans, "paper", hb)
    return float(problem.cost(np.zeros((1, 0)))[0])
