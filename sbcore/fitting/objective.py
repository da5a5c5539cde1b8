"""Fit objectives: residuals between recordings and a model, for a whole population.

Data
----
Each recording contributes its acceleration channels as transmissibilities
``H = channel / base_acc_amp`` (absolute sensor acceleration per unit base
acceleration, complex) and optionally its force channel as force per unit base
acceleration [N s^2/m].  The impedance ``Z = i w F / a0`` differs from the latter by a
known factor, so fitting the force channel is fitting the impedance.

Objectives
----------
``"log"`` (default)
    Weighted least squares on log-magnitude and phase: the complex residual
    ``log(H_model / H_data)`` has real part ``ln|H_m| - ln|H_d|`` (relative magnitude
    error) and imaginary part the phase difference [rad], wrapped to (-pi, pi]; they are
    divided by the noise standard deviations of :class:`NoiseModel`.  ``cost`` is the
    mean of the squared weighted residuals (about 1 when model and noise model fit).
``"paper"``
    The seed paper's error: mean absolute difference of the transmissibility magnitude
    ``| |H_m| - |H_d| |`` over a band of +/- ``half_width_hz`` around each acceleration
    channel's measured resonance peak.

Model evaluation is pluggable (:class:`ModelEvaluator`): the linear FE model
(:class:`LinearEvaluator`, one :func:`sbcore.response.population_response` call per
distinct population) by default; the harmonic-balance evaluator
(:class:`sbcore.fitting.nonlinear.HarmonicBalanceEvaluator`) can take its place, as it
receives the recordings (and hence the excitation amplitude of every step).

An evaluator may also offer ``evaluate_layout(layout, X, recordings, rows)``
(:class:`LayoutEvaluator`): it then gets the parameter values themselves instead of
built dampers, which the linear evaluator uses to skip building P damper variants
(:func:`sbcore.response.population_response_for`) and the harmonic-balance evaluator
needs for the nonlinear coefficients.  Model values that are not finite (e.g. a
harmonic-balance point that did not converge, returned as NaN) are penalised: a weighted
residual of ``1e6`` (``"log"``) or an error of :data:`PAPER_PENALTY` (``"paper"``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Literal, Protocol, runtime_checkable

import numpy as np

from ..errors import InputError
from ..model import Damper
from .spec import ParameterLayout

if TYPE_CHECKING:
    from ..recordings import SteppedSine

__all__ = [
    "DEFAULT_NOISE",
    "PAPER_PENALTY",
    "ChannelData",
    "LayoutEvaluator",
    "LinearEvaluator",
    "ModelEvaluator",
    "NoiseModel",
    "Objective",
    "ObjectiveKind",
    "build_channels",
    "paper_error",
    "recording_labels",
]

ObjectiveKind = Literal["log", "paper"]
FORCE = "force"
#: error given to a non-finite model value by the paper objective (transmissibility units)
PAPER_PENALTY = 1e3
#: weighted residual given to a non-finite model value by the log objective
LOG_PENALTY = 1e6


@dataclass(frozen=True)
class NoiseModel:
    """Standard deviations of the measurement noise used as residual weights.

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
    sigma_magnitude : float
        Weight of the log-magnitude residuals (standard deviation, relative).
    sigma_phase_rad : float
        Weight of the phase residuals [rad].
    band : numpy.ndarray
        (m,) bool, the paper objective's band around the measured resonance.
    """

    recording: int
    channel: str
    rows: np.ndarray
    frequency_hz: np.ndarray
    data: np.ndarray
    sigma_magnitude: float
    sigma_phase_rad: float
    band: np.ndarray = field(repr=False)

    @property
    def size(self) -> int:
        return int(self.rows.size)


def recording_labels(recordings: Sequence[SteppedSine]) -> tuple[str, ...]:
    """Unique labels: each file's stem, else ``rec<i>``; duplicates get ``#<i>``."""
    import os

    raw = []
    for i, rec in enumerate(recordings):
        src = getattr(rec, "source", None)
        raw.append(os.path.splitext(os.path.basename(src))[0] if src else f"rec{i}")
    out = []
    for i, lab in enumerate(raw):
        out.append(lab if raw.count(lab) == 1 else f"{lab}#{i}")
    return tuple(out)


def _band(f: np.ndarray, data: np.ndarray, half_width_hz: float) -> np.ndarray:
    peak = f[int(np.argmax(np.abs(data)))]
    band = np.abs(f - peak) <= half_width_hz + 1e-12
    return band


def build_channels(
    damper: Damper,
    recordings: Sequence[SteppedSine],
    *,
    channels: Sequence[str] | None = None,
    use_force: bool = True,
    frequency_range_hz: tuple[float, float] | None = None,
    noise: NoiseModel = DEFAULT_NOISE,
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
    noise : NoiseModel
        Initial residual weights.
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
    sig_m, sig_p = noise.magnitude_rel, np.deg2rad(noise.phase_deg)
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
    return tuple(out)


class ModelEvaluator(Protocol):
    """Computes model channels for populations of dampers.

    ``evaluator(dampers, recordings)`` gets, per recording, a list of P dampers (the same
    list object for recordings that share all parameters) and returns, per recording, a
    mapping channel name (sensor or ``"force"``) -> (P, n) complex response per unit base
    acceleration at every step of that recording.
    """

    name: str

    def __call__(
        self, dampers: Sequence[Sequence[Damper]], recordings: Sequence[SteppedSine]
    ) -> list[dict[str, np.ndarray]]: ...


@runtime_checkable
class LayoutEvaluator(Protocol):
    """A :class:`ModelEvaluator` that can also evaluate parameter vectors directly.

    ``evaluate_layout(layout, X, recordings, rows)`` gets the physical parameter vectors
    ``X`` (P, k) of ``layout`` and, per recording, the step indices the objective uses
    (``None``: all); it returns what :class:`ModelEvaluator` returns, with arrays over
    every step of each recording (steps not computed may be NaN).
    """

    name: str

    def __call__(
        self, dampers: Sequence[Sequence[Damper]], recordings: Sequence[SteppedSine]
    ) -> list[dict[str, np.ndarray]]: ...

    def evaluate_layout(
        self,
        layout: ParameterLayout,
        X: np.ndarray,
        recordings: Sequence[SteppedSine],
        rows: Sequence[np.ndarray | None],
    ) -> list[dict[str, np.ndarray]]: ...


def _channels_of(resp: object) -> dict[str, np.ndarray]:
    ch = dict(resp.acceleration)  # type: ignore[attr-defined]
    ch[FORCE] = resp.force  # type: ignore[attr-defined]
    return ch


def _group_by_grid(
    recordings: Sequence[SteppedSine], members: list[int], compute: object,
    out: list[dict[str, np.ndarray] | None],
) -> None:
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


@dataclass(frozen=True)
class LinearEvaluator:
    """The linear FE model (:func:`sbcore.response.population_response`).

    Recordings that share a population are computed in one call on the union of their
    frequencies.  Through :meth:`evaluate_layout`, parameter sets that only touch bending
    stiffness, damping coefficients and clamp values are computed without building a
    damper per member (:func:`sbcore.response.population_response_for`; same results).
    """

    name: str = "linear"

    def evaluate_layout(
        self,
        layout: ParameterLayout,
        X: np.ndarray,
        recordings: Sequence[SteppedSine],
        rows: Sequence[np.ndarray | None] = (),
    ) -> list[dict[str, np.ndarray]]:
        """Per recording, channel -> (P, n) for physical parameter vectors ``X`` (P, k)."""
        from ..response import fast_parameter_names, population_response_for

        if layout.has_nonlinear:
            raise InputError("nonlinear parameters need the harmonic-balance model "
                             "(model='harmonic_balance', sbcore fit --nonlinear)")
        X = np.atleast_2d(np.asarray(X, dtype=float))
        names0, _ = layout.value_matrix(X[:1], 0)
        overridden = type(self).__call__ is not LinearEvaluator.__call__  # a subclass's own
        if overridden or not set(names0) <= set(fast_parameter_names(layout.damper)):
            return self(layout.population_dampers(X), recordings)
        out: list[dict[str, np.ndarray] | None] = [None] * len(recordings)
        n_groups = 1 if not layout.has_per_recording else len(recordings)
        for g in range(n_groups):
            members = list(range(len(recordings))) if n_groups == 1 else [g]
            names, V = layout.value_matrix(X, g)

            def compute(f: np.ndarray, names: tuple[str, ...] = names,
                        V: np.ndarray = V) -> object:
                return population_response_for(layout.damper, names, V, f)

            _group_by_grid(recordings, members, compute, out)
        return [o for o in out if o is not None]

    def __call__(
        self, dampers: Sequence[Sequence[Damper]], recordings: Sequence[SteppedSine]
    ) -> list[dict[str, np.ndarray]]:
        from ..response import population_response

        out: list[dict[str, np.ndarray] | None] = [None] * len(recordings)
        groups: dict[int, list[int]] = {}
        for r, pop in enumerate(dampers):
            groups.setdefault(id(pop), []).append(r)
        for members in groups.values():
            pop = dampers[members[0]]
            freqs = [np.asarray(recordings[r].frequency_hz, dtype=float) for r in members]
            if all(np.array_equal(fr, freqs[0]) for fr in freqs[1:]):
                # the common case (one frequency grid): one solve, no re-indexing
                resp = population_response(pop, freqs[0])
                ch = dict(resp.acceleration)
                ch[FORCE] = resp.force
                for r in members:
                    out[r] = ch
                continue
            union, inverse = np.unique(np.concatenate(freqs), return_inverse=True)
            resp = population_response(pop, union)
            start = 0
            for r, fr in zip(members, freqs, strict=True):
                idx = inverse[start : start + fr.size]
                start += fr.size
                ch = {name: a[:, idx] for name, a in resp.acceleration.items()}
                ch[FORCE] = resp.force[:, idx]
                out[r] = ch
        return [o for o in out if o is not None]


@dataclass(frozen=True, eq=False)
class Objective:
    """Residuals and cost of a population of parameter vectors.

    Parameters
    ----------
    layout : ParameterLayout
        Maps parameter vectors to per-recording dampers.
    recordings : sequence of SteppedSine
    channels : tuple of ChannelData
        From :func:`build_channels`.
    kind : {"log", "paper"}
        Objective (module docstring).
    evaluator : ModelEvaluator
        Linear model by default.
    """

    layout: ParameterLayout
    recordings: tuple[SteppedSine, ...]
    channels: tuple[ChannelData, ...]
    kind: ObjectiveKind = "log"
    evaluator: ModelEvaluator = field(default_factory=LinearEvaluator)

    def __post_init__(self) -> None:
        if self.kind not in ("log", "paper"):
            raise InputError(f"unknown objective {self.kind!r}; use 'log' or 'paper'")
        if self.kind == "paper" and not any(c.channel != FORCE for c in self.channels):
            raise InputError("the paper objective needs acceleration channels")

    # -- model ---------------------------------------------------------------------
    @cached_property
    def rows_used(self) -> tuple[np.ndarray | None, ...]:
        """Per recording, the sorted step indices some channel uses (None: none)."""
        out: list[np.ndarray | None] = []
        for r in range(len(self.recordings)):
            rows = [c.rows for c in self.channels if c.recording == r and c.size]
            out.append(np.unique(np.concatenate(rows)) if rows else None)
        return tuple(out)

    def model_channels(self, X: np.ndarray) -> list[dict[str, np.ndarray]]:
        """Per recording, channel -> (P, n) model response for physical parameters X (P, k)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        ev = self.evaluator
        if isinstance(ev, LayoutEvaluator):
            return ev.evaluate_layout(self.layout, X, self.recordings, self.rows_used)
        if self.layout.has_nonlinear:
            raise InputError(f"the {ev.name!r} model cannot take nonlinear parameters")
        return ev(self.layout.population_dampers(X), self.recordings)

    def _ratios(self, X: np.ndarray) -> list[np.ndarray]:
        model = self.model_channels(X)
        out = []
        for c in self.channels:
            m = model[c.recording][c.channel]
            if c.rows.size != m.shape[1]:
                m = m[:, c.rows]
            out.append(m / c.data[None])
        return out

    # -- residuals -----------------------------------------------------------------
    @property
    def n_residuals(self) -> int:
        """Number of real residuals of the ``"log"`` objective (2 per point)."""
        return 2 * sum(c.size for c in self.channels)

    def log_residual_blocks(self, X: np.ndarray) -> list[np.ndarray]:
        """Per channel, the unweighted complex residual log(H_m / H_d), (P, m)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return [np.log(q) for q in self._ratios(X)]

    def weighted_log_residuals(self, X: np.ndarray) -> np.ndarray:
        """(P, N) weighted real residuals: log-magnitude / sigma_m, phase / sigma_p."""
        blocks = self.log_residual_blocks(X)
        parts = []
        for c, z in zip(self.channels, blocks, strict=True):
            parts.append(z.real / c.sigma_magnitude)
            parts.append(z.imag / c.sigma_phase_rad)
        r = np.concatenate(parts, axis=1)
        return np.where(np.isfinite(r), r, LOG_PENALTY)

    def paper_errors(self, X: np.ndarray) -> np.ndarray:
        """(P, N_band) absolute magnitude differences in the resonance bands."""
        model = self.model_channels(X)
        parts = []
        for c in self.channels:
            if c.channel == FORCE:
                continue
            m = model[c.recording][c.channel][:, c.rows][:, c.band]
            parts.append(np.abs(np.abs(m) - np.abs(c.data[c.band])[None]))
        e = np.concatenate(parts, axis=1)
        return np.where(np.isfinite(e), e, PAPER_PENALTY)

    def residuals(self, X: np.ndarray) -> np.ndarray:
        """(P, N) residuals whose squares sum to ``N * cost`` (least-squares polish)."""
        if self.kind == "log":
            return self.weighted_log_residuals(X)
        e = self.paper_errors(X)
        return np.sqrt(e + 1e-12)

    def cost(self, X: np.ndarray) -> np.ndarray:
        """(P,) cost: mean squared weighted residual (``"log"``) or the paper's error."""
        if self.kind == "log":
            r = self.weighted_log_residuals(X)
            return np.mean(r * r, axis=1)
        return np.mean(self.paper_errors(X), axis=1)

    # -- noise ---------------------------------------------------------------------
    def reweighted(self, x: np.ndarray, *, floor: NoiseModel = NoiseModel(1e-4, 1e-3)) -> Objective:
        """A copy whose weights are the residual RMS of each channel at ``x`` (k,).

        Each channel's log-magnitude and phase weights become the root-mean-square of
        its own residuals (no lower than ``floor``), so that channels and recordings are
        weighted by how well they can be fitted: an estimate of their noise.
        """
        blocks = self.log_residual_blocks(np.atleast_2d(x))
        new = []
        for c, z in zip(self.channels, blocks, strict=True):
            z = z[0]
            sm = max(float(np.sqrt(np.mean(z.real**2))), floor.magnitude_rel)
            sp = max(float(np.sqrt(np.mean(z.imag**2))), np.deg2rad(floor.phase_deg))
            new.append(ChannelData(c.recording, c.channel, c.rows, c.frequency_hz, c.data,
                                   sm, sp, c.band))
        return Objective(self.layout, self.recordings, tuple(new), self.kind, self.evaluator)


def paper_error(
    damper: Damper,
    recording: SteppedSine,
    *,
    half_width_hz: float = 1.0,
    evaluator: ModelEvaluator | None = None,
) -> float:
    """The seed paper's error of ``damper`` against one recording.

    Mean over the acceleration channels' steps within +/- ``half_width_hz`` of each
    channel's measured resonance of ``| |H_model| - |H_data| |`` (transmissibility
    magnitudes, dimensionless).  NaN when the recording has no acceleration channel.
    """
    try:
        chans = build_channels(damper, [recording], use_force=False,
                               band_half_width_hz=half_width_hz)
    except InputError:
        return float("nan")
    ev = evaluator or LinearEvaluator()
    model = ev([[damper]], [recording])[0]
    errs = [np.abs(np.abs(model[c.channel][0, c.rows][c.band]) - np.abs(c.data[c.band]))
            for c in chans]
    return float(np.mean(np.concatenate(errs)))
