"""Tolerance (Monte Carlo) studies: how natural frequencies, peak transmissibility and
dissipated power spread with the manufacturing tolerances of a model's parameters.

All samples are drawn up front from one seeded generator (so a study is reproducible and
does not depend on how it is split into tasks); each Dask task evaluates a chunk of them
with the vectorised population response (:func:`sbcore.response.population_response_for`).
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..fe import arm_block
from ..model import Damper
from ..parameters import get_parameter, parameter_names, with_parameters
from ..response import natural_frequencies, population_response_for
from .cluster import connect
from .distributions import Variation

__all__ = ["StudyProgress", "StudyResult", "StudySettings", "draw_samples",
           "evaluate_population", "peak", "run_study", "study_iter"]

SUB_CHUNK = 100  # members per population_response call (cache-friendly size)


@dataclass(frozen=True)
class StudySettings:
    """What a study computes.

    Parameters
    ----------
    samples : int
        Number of Monte Carlo samples.
    seed : int or None
        Seed of the sample generator (None: fresh entropy, recorded in the result).
    frequency_hz : ndarray (n,)
        Uniform grid on which transmissibility and power are evaluated [Hz]; peaks are
        refined between grid points by a parabola through log-magnitude.
    velocities_m_s : tuple of float
        Clamp velocity amplitudes at which the dissipated power is stated [m/s].
    modes : int
        Natural frequencies reported per sample (the lowest).
    chunk : int
        Samples per Dask task.
    """

    samples: int
    seed: int | None = None
    frequency_hz: np.ndarray = None  # type: ignore[assignment]
    velocities_m_s: tuple[float, ...] = (0.1,)
    modes: int = 4
    chunk: int = 500

    def __post_init__(self) -> None:
        if self.frequency_hz is None:
            object.__setattr__(self, "frequency_hz", np.linspace(5.0, 80.0, 601))
        f = np.asarray(self.frequency_hz, dtype=float)
        object.__setattr__(self, "frequency_hz", f)
        if self.samples < 1:
            raise InputError(f"--samples must be at least 1, got {self.samples}")
        if self.seed is not None and self.seed < 0:
            raise InputError(f"--seed must be a non-negative integer, got {self.seed}")
        if f.ndim != 1 or f.size < 3 or not np.all(f > 0) or not np.allclose(
                np.diff(f), f[1] - f[0], rtol=1e-9, atol=0):
            raise InputError("the frequency grid must be uniform, positive, >= 3 points")
        if not self.velocities_m_s or any(not v > 0 for v in self.velocities_m_s):
            raise InputError("--velocity must be positive [m/s]")
        if self.modes < 1:
            raise InputError("--modes must be at least 1")
        if self.chunk < 1:
            raise InputError("--chunk must be at least 1")


@dataclass(frozen=True, eq=False)
class PopulationFigures:
    """Figures of P samples (arrays lead with P)."""

    natural_frequency_hz: np.ndarray  # (P, modes)
    peak_transmissibility: dict[str, np.ndarray]  # sensor -> (P,)
    peak_transmissibility_hz: dict[str, np.ndarray]
    peak_power_W: np.ndarray  # (P, L)
    peak_power_hz: np.ndarray  # (P, L)
    transmissibility: dict[str, np.ndarray]  # sensor -> (P, n) float32 |T|
    power_W: np.ndarray  # (P, L, n) float32


@dataclass(frozen=True, eq=False)
class StudyResult:
    """A finished study: the samples and their figures.

    Attributes
    ----------
    variations : tuple of Variation
    settings : StudySettings
    seed : int
        The seed actually used.
    values : ndarray (N, k)
        The sampled parameter values, columns in the order of ``variations``.
    figures : PopulationFigures
        Of every sample.
    nominal : PopulationFigures
        Of the model as given (one member).
    elapsed_s : float
    """

    model: Damper
    variations: tuple[Variation, ...]
    settings: StudySettings
    seed: int
    values: np.ndarray
    figures: PopulationFigures
    nominal: PopulationFigures
    elapsed_s: float

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.variations)

    def quantities(self) -> dict[str, np.ndarray]:
        """Every per-sample figure as a column: name -> (N,) (the samples.csv columns)."""
        cols: dict[str, np.ndarray] = {}
        for j, name in enumerate(self.names):
            cols[name] = self.values[:, j]
        for m in range(self.figures.natural_frequency_hz.shape[1]):
            cols[f"f{m + 1}_hz"] = self.figures.natural_frequency_hz[:, m]
        for s, t in self.figures.peak_transmissibility.items():
            cols[f"{s}_peak_transmissibility"] = t
            cols[f"{s}_peak_hz"] = self.figures.peak_transmissibility_hz[s]
        for i, v in enumerate(self.settings.velocities_m_s):
            cols[f"power_peak_W_at_{v:g}_m_s"] = self.figures.peak_power_W[:, i]
            cols[f"power_peak_hz_at_{v:g}_m_s"] = self.figures.peak_power_hz[:, i]
        return cols


@dataclass(frozen=True)
class StudyProgress:
    """Samples evaluated so far, of ``total``; elapsed and expected remaining time [s]."""

    done: int
    total: int
    elapsed_s: float
    eta_s: float | None

    @property
    def fraction(self) -> float:
        return self.done / self.total if self.total else 1.0


def draw_samples(damper: Damper, variations: Sequence[Variation], samples: int,
                 seed: int) -> np.ndarray:
    """The (samples, k) parameter values, column j from ``variations[j]``, one generator.

    Raises
    ------
    InputError
        A name the model does not have, a name varied twice, draws outside the parameter's
        physical range (a mass, length or stiffness <= 0; a loss factor < 0).
    """
    known = parameter_names(damper)
    names = [v.name for v in variations]
    if not variations:
        raise InputError("give at least one --vary NAME=DIST")
    for v in variations:
        if v.name not in known:
            raise InputError(f"--vary {v}: the model has no parameter {v.name!r}; known: "
                             + ", ".join(known))
    if len(set(names)) != len(names):
        raise InputError("--vary: a parameter is varied twice")
    rng = np.random.default_rng(seed)
    values = np.column_stack([v.distribution.sample(rng, samples) for v in variations])
    for j, v in enumerate(variations):
        free_sign = v.name.endswith("cg_offset_m")
        may_be_zero = v.name.endswith((".eta", ".eta_i_rad_s")) or (
            v.name.endswith(".mass_kg") and v.name.split(".")[0] in {s.name for s in damper.sensors})
        col = values[:, j]
        bad = np.zeros(samples, bool) if free_sign else (col < 0 if may_be_zero else col <= 0)
        if np.any(bad):
            raise InputError(f"--vary {v}: {int(bad.sum())} of {samples} samples are outside "
                             "the parameter's physical range (use a narrower or a "
                             "truncnormal/uniform distribution)")
    return values


def peak(y: np.ndarray, f: np.ndarray, *, log: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Peak value and frequency of each row of ``y`` (P, n) on the uniform grid ``f``.

    The grid maximum is refined by the parabola through it and its two neighbours
    (in log-magnitude when ``log``); a maximum on the grid's edge is kept as it is.
    """
    y = np.asarray(y, dtype=float)
    k = np.argmax(y, axis=1)
    rows = np.arange(y.shape[0])
    inner = (k > 0) & (k < y.shape[1] - 1)
    kk = np.clip(k, 1, y.shape[1] - 2)
    lo, mid, hi = y[rows, kk - 1], y[rows, kk], y[rows, kk + 1]
    if log:
        with np.errstate(divide="ignore", invalid="ignore"):
            lo, mid, hi = np.log(lo), np.log(mid), np.log(hi)
    curv = lo - 2 * mid + hi
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.where(curv < 0, 0.5 * (lo - hi) / curv, 0.0)
    delta = np.where(inner & np.isfinite(delta), np.clip(delta, -0.5, 0.5), 0.0)
    top = mid - 0.25 * (lo - hi) * delta
    value = np.exp(top) if log else top
    value = np.where(inner, value, y[rows, k])
    df = f[1] - f[0]
    return value, f[k] + delta * df


def _natural_frequencies(damper: Damper) -> np.ndarray:
    """Undamped natural frequencies [Hz], ascending.

    With a rigid clamp the arms do not interact: the frequencies are those of each arm
    alone, EI times the eigenvalues of its unit-stiffness block — the block the population
    response uses too (cached), so each variant is eigen-solved once.  A pitching clamp
    couples the arms: the assembled system is solved.
    """
    if damper.clamp.pitching:
        return natural_frequencies(damper)
    w2 = np.concatenate([a.cable.bending_stiffness_Nm2 * arm_block(damper, i).eig_unit
                         for i, a in enumerate(damper.arms)])
    return np.sort(np.sqrt(np.clip(w2, 0.0, None))) / (2 * np.pi)


def evaluate_population(damper: Damper, names: Sequence[str], values: np.ndarray,
                        frequency_hz: np.ndarray, velocities_m_s: Sequence[float],
                        modes: int) -> PopulationFigures:
    """The figures of the P variants ``values`` (P, k) of ``damper`` (one Dask task).

    Natural frequencies from each variant's eigen-solution; transmissibility and clamp
    impedance Z = F/v0 by the population response in sub-chunks of :data:`SUB_CHUNK`;
    dissipated power P(f) = 1/2 Re(Z) v0^2 at each clamp velocity amplitude v0 [W].
    """
    V = np.atleast_2d(np.asarray(values, dtype=float))
    f = np.asarray(frequency_hz, dtype=float)
    omega = 2 * np.pi * f
    P, n, L = V.shape[0], f.size, len(velocities_m_s)
    fn = np.full((P, modes), np.nan)
    for p in range(P):
        d = with_parameters(damper, dict(zip(names, V[p], strict=True))) if names else damper
        w = _natural_frequencies(d)
        fn[p, :min(modes, w.size)] = w[:modes]
    sensors = [s.name for s in damper.sensors]
    T = {s: np.empty((P, n), np.float32) for s in sensors}
    peak_T = {s: np.empty(P) for s in sensors}
    peak_T_hz = {s: np.empty(P) for s in sensors}
    power = np.empty((P, L, n), np.float32)
    peak_P, peak_P_hz = np.empty((P, L)), np.empty((P, L))
    v2 = np.asarray(velocities_m_s, dtype=float) ** 2
    for a in range(0, P, SUB_CHUNK):
        b = min(P, a + SUB_CHUNK)
        if names:
            r = population_response_for(damper, list(names), V[a:b], f)
        else:
            r = population_response_for(damper, [], np.zeros((b - a, 0)), f)
        for s in sensors:
            mag = np.abs(r.acceleration[s])
            T[s][a:b] = mag
            peak_T[s][a:b], peak_T_hz[s][a:b] = peak(mag, f)
        half_re_z = 0.5 * np.real(1j * omega[None] * r.force)  # (P', n) [N s/m]
        for i in range(L):
            p_w = half_re_z * v2[i]
            power[a:b, i] = p_w
            peak_P[a:b, i], peak_P_hz[a:b, i] = peak(np.maximum(p_w, 1e-300), f)
    return PopulationFigures(fn, peak_T, peak_T_hz, peak_P, peak_P_hz, T, power)


def _concat(parts: Sequence[PopulationFigures]) -> PopulationFigures:
    first = parts[0]
    return PopulationFigures(
        np.concatenate([p.natural_frequency_hz for p in parts]),
        {s: np.concatenate([p.peak_transmissibility[s] for p in parts])
         for s in first.peak_transmissibility},
        {s: np.concatenate([p.peak_transmissibility_hz[s] for p in parts])
         for s in first.peak_transmissibility_hz},
        np.concatenate([p.peak_power_W for p in parts]),
        np.concatenate([p.peak_power_hz for p in parts]),
        {s: np.concatenate([p.transmissibility[s] for p in parts]) for s in first.transmissibility},
        np.concatenate([p.power_W for p in parts]))


def study_iter(damper: Damper, variations: Sequence[Variation], settings: StudySettings, *,
               scheduler: str | None = None, workers: int | None = None
               ) -> Iterator[StudyProgress | StudyResult]:
    """Run a study on Dask: yield :class:`StudyProgress` per finished chunk, then the
    :class:`StudyResult`.  Closing the generator cancels the chunks not yet done."""
    start = time.perf_counter()
    seed = settings.seed if settings.seed is not None else int(
        np.random.SeedSequence().generate_state(1)[0])
    values = draw_samples(damper, variations, settings.samples, seed)
    names = [v.name for v in variations]
    args = (settings.frequency_hz, settings.velocities_m_s, settings.modes)
    nominal = evaluate_population(damper, names,
                                  np.array([[get_parameter(damper, x) for x in names]]), *args)
    bounds = list(range(0, settings.samples, settings.chunk)) + [settings.samples]
    yield StudyProgress(0, settings.samples, time.perf_counter() - start, None)
    from distributed import as_completed

    with connect(scheduler, workers) as client:
        model = client.scatter(damper, broadcast=True)
        futures = {}
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            fut = client.submit(evaluate_population, model, names, values[a:b], *args,
                                pure=False, key=f"sbcore-study-{seed}-{a}-{b}")
            futures[fut.key] = (a, b, fut)
        t0 = time.perf_counter()
        parts: dict[int, PopulationFigures] = {}
        done = 0
        try:
            for fut, value in as_completed([f for _, _, f in futures.values()],
                                           with_results=True):
                a, b, _ = futures[fut.key]
                parts[a] = value
                fut.release()
                done += b - a
                elapsed = time.perf_counter() - t0
                eta = elapsed / done * (settings.samples - done)
                yield StudyProgress(done, settings.samples, time.perf_counter() - start, eta)
        finally:
            for a, _, f in futures.values():
                if a not in parts:
                    f.cancel()
    figures = _concat([parts[a] for a in bounds[:-1]])
    yield StudyResult(damper, tuple(variations), settings, seed, values, figures, nominal,
                      time.perf_counter() - start)


def run_study(damper: Damper, variations: Sequence[Variation], settings: StudySettings, *,
              scheduler: str | None = None, workers: int | None = None) -> StudyResult:
    """:func:`study_iter` to the end."""
    result = None
    for item in study_iter(damper, variations, settings, scheduler=scheduler, workers=workers):
        if isinstance(item, StudyResult):
            result = item
    assert result is not None
    return result
