"""The screening model of a fitting problem: harmonic balance linearised at frozen amplitudes.

A fit on top of a nonlinear model (the diagnosis, once strand friction or a cubic spring
has been adopted) costs a set of harmonic-balance sweeps per model evaluation.  To *rank*
several linear extensions of such a model, each can be fitted against the model's
equivalent linearisation instead: every nonlinear element is replaced, at every recorded
step, by its describing function at the amplitude it has in the harmonic-balance solution
of the model so far (:mod:`sbcore.hbm.linearised`).  The result is a linear model per step
— one complex solve per step and member, no Newton iteration.  At the frozen solution it
equals the harmonic balance (to the Newton tolerance); for parameter changes that move
the amplitudes it is a first-order approximation, so its fits are **screening** fits: a
decision (BIC, held-out prediction) is made only on harmonic-balance fits.

:class:`EquivalentLinear` is the model kind (``Problem(harmonic_balance=EquivalentLinear(...))``),
:func:`freeze` makes one from a harmonic-balance problem at a parameter vector, and
:func:`equivalent_linear_channels` is its batch evaluation.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..hbm.linearised import FrozenResponse, amplitudes_of, frozen_response
from ..model import Damper
from . import nonlinear
from .nonlinear import EvaluationCancelled, nonlinear_elements
from .spec import ParameterLayout

if TYPE_CHECKING:
    from ..recordings import SteppedSine
    from .problem import Problem

__all__ = ["EquivalentLinear", "equivalent_linear_channels", "freeze", "frozen_responses"]

FORCE = "force"

#: distinct members of a population at least, for its frozen solves to be shared out to
#: the worker processes (each member costs ~10 ms; fewer are not worth the messages)
PARALLEL_MEMBERS = 6


@dataclass(frozen=True, eq=False)
class EquivalentLinear:
    """The harmonic-balance model linearised at frozen element amplitudes.

    Parameters
    ----------
    amplitudes : tuple of numpy.ndarray
        Per recording, (n_steps, m) amplitude of each nonlinear element's coordinate
        [m or rad] at every step of the recording; NaN where the frozen solution has no
        value (a step not solved, or not converged): the model is NaN there.
    strand_spread : tuple of float
        As :class:`~sbcore.fitting.problem.HarmonicBalance` (which sliders strand friction
        parameters make).
    """

    amplitudes: tuple[np.ndarray, ...]
    strand_spread: tuple[float, ...] = (1.0,)

    name = "equivalent_linear"


def freeze(problem: Problem, x: np.ndarray) -> EquivalentLinear:
    """The equivalent linearisation of harmonic-balance ``problem`` at physical
    parameters ``x`` (k,): one sweep per recording at the steps the problem uses."""
    hb = problem.harmonic_balance
    if hb is None or isinstance(hb, EquivalentLinear):
        raise ValueError("freeze needs a harmonic-balance problem")
    out = []
    m = None
    sweeps: list[tuple[Damper, np.ndarray, np.ndarray]] = []
    used = []
    for r, rec in enumerate(problem.recordings):
        rows = problem.rows_used[r]
        d = problem.model_for(np.asarray(x, dtype=float), r)
        if m is None:
            m = _element_count(d)
        out.append(np.full((rec.frequency_hz.size, m), np.nan))
        if rows is not None and rows.size:
            used.append((r, rows))
            sweeps.append((d, np.asarray(rec.frequency_hz, dtype=float)[rows],
                           np.asarray(rec.base_acc_amp_m_s2, dtype=float)[rows]))
    settings = (hb.harmonics, hb.samples, hb.tol, hb.max_iter)
    # the recordings' sweeps are independent: shared out to the worker processes, the
    # longest first (:func:`share_out`; identical to solving them here)
    order = sorted(range(len(sweeps)), key=lambda i: -sweeps[i][1].size)
    requested = nonlinear.population_workers() if hb.workers is None else max(1, hb.workers)
    n = min(requested, len(sweeps))
    shares: list[list[int]] = [[] for _ in range(max(n, 1))]
    load = [0] * len(shares)
    for i in order:
        w = load.index(min(load))
        load[w] += sweeps[i][1].size
        shares[w].append(i)
    parts = share_out(_amplitude_share, [([sweeps[i] for i in sh], settings) for sh in shares],
                      workers=requested)
    for sh, part in zip(shares, parts, strict=True):
        for i, X in zip(sh, part, strict=True):
            r, rows = used[i]
            out[r][rows] = X
    if hb.early_jumps:  # frozen in the state each reading was found in
        from .branches import early_jump_channels

        x = np.asarray(x, dtype=float)
        _, _, choices = early_jump_channels(problem.layout, x[None], problem.recordings,
                                            problem.rows_used, hb, problem.channels)
        for i, (r, rows) in enumerate(used):
            other = choices[r][0][rows]
            if other.any():
                d, f, a0 = sweeps[i]
                Xr = _amplitude_share([(d, f[::-1], a0[::-1])], settings)[0][::-1]
                out[r][rows] = np.where(other[:, None], Xr, out[r][rows])
    return EquivalentLinear(tuple(out), tuple(hb.strand_spread))


def _amplitude_share(sweeps: Sequence[tuple[Damper, np.ndarray, np.ndarray]],
                     settings: tuple[int, int | None, float, int]) -> list[np.ndarray]:
    """One worker's share of :func:`freeze`'s sweeps: the element amplitudes of each."""
    harmonics, samples, tol, max_iter = settings
    return [amplitudes_of(d, f, a0, harmonics=harmonics, samples=samples, tol=tol,
                          max_iter=max_iter)[0] for d, f, a0 in sweeps]


def _element_count(damper: Damper) -> int:
    from ..hbm.damper import damper_system

    return len(damper_system(damper)[0].elements)


def _member_damper(layout: ParameterLayout, x: np.ndarray, recording: int,
                   spread: Sequence[float]) -> Damper:
    d = layout.damper_for(x, recording)
    els = nonlinear_elements(layout.damper, layout.nonlinear_values(x, recording),
                             strand_spread=spread)
    return replace(d, nonlinear=tuple(d.nonlinear) + els) if els else d


def equivalent_linear_channels(
    layout: ParameterLayout,
    X: np.ndarray,
    recordings: Sequence[SteppedSine],
    rows: Sequence[np.ndarray | None],
    settings: EquivalentLinear,
    cancel: Callable[[], bool] | None = None,
    workers: int | None = None,
) -> tuple[list[dict[str, np.ndarray]], np.ndarray]:
    """The screening model of a population: per recording, channel -> (P, n), and (P,)
    steps without a value (NaN: no frozen amplitude there, or a member whose nonlinear
    elements differ in number from the frozen ones).

    Without per-recording parameters each distinct member is solved once over the steps
    of every recording together; the distinct members are shared out to the worker
    processes (:func:`frozen_responses`; ``workers=None``: the process's setting,
    :func:`~sbcore.fitting.nonlinear.population_workers`).  ``cancel`` is polled while
    workers solve; true raises :class:`~sbcore.fitting.nonlinear.EvaluationCancelled`.
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    P = X.shape[0]
    names = None
    out: list[dict[str, np.ndarray]] = [{} for _ in recordings]
    bad = np.zeros(P, dtype=int)
    groups = [list(range(len(recordings)))] if not layout.has_per_recording else \
        [[r] for r in range(len(recordings))]
    for members in groups:
        used: list[tuple[int, np.ndarray]] = []
        for r in members:
            rr = rows[r] if r < len(rows) else None
            if rr is not None and rr.size:
                used.append((r, rr))
        if not used:
            continue
        f = np.concatenate([np.asarray(recordings[r].frequency_hz, float)[rr] for r, rr in used])
        A = np.concatenate([settings.amplitudes[r][rr] for r, rr in used])
        index: dict[tuple[tuple[str, float], ...], int] = {}
        distinct: list[Damper] = []
        member = []
        for x in X:
            key = tuple(sorted(layout.values(x, members[0]).items()))
            if key not in index:
                index[key] = len(distinct)
                distinct.append(_member_damper(layout, x, members[0], settings.strand_spread))
            member.append(index[key])
        solved = frozen_responses(distinct, f, A, cancel=cancel, workers=workers)
        results = [solved[i] for i in member]
        if names is None:
            names = list(_member_damper(layout, X[0], members[0],
                                        settings.strand_spread).sensor_names) + [FORCE]
        start = 0
        for r, rr in used:
            n = recordings[r].frequency_hz.size
            chans = {k: np.full((P, n), np.nan, dtype=complex) for k in names}
            for p, res in enumerate(results):
                if res is None:
                    bad[p] += rr.size
                    continue
                for k in names:
                    v = res.force if k == FORCE else res.acceleration[k]  # type: ignore[attr-defined]
                    chans[k][p, rr] = v[start:start + rr.size]
            out[r] = chans
            start += rr.size
    if names is None:
        names = list(layout.damper.sensor_names) + [FORCE]
    for r, rec in enumerate(recordings):
        if not out[r]:
            n = rec.frequency_hz.size
            out[r] = {k: np.full((P, n), np.nan, dtype=complex) for k in names}
    return out, bad


def _frozen_or_none(damper: Damper, freqs_hz: np.ndarray, amplitudes: np.ndarray
                    ) -> FrozenResponse | None:
    try:
        return frozen_response(damper, freqs_hz, amplitudes)
    except ValueError:  # another set of nonlinear elements than the frozen one: no value
        return None


def _frozen_share(dampers: Sequence[Damper], freqs_hz: np.ndarray, amplitudes: np.ndarray
                  ) -> list[FrozenResponse | None]:
    """One worker's share of :func:`frozen_responses`."""
    return [_frozen_or_none(d, freqs_hz, amplitudes) for d in dampers]


def frozen_responses(dampers: Sequence[Damper], freqs_hz: np.ndarray, amplitudes: np.ndarray,
                     *, cancel: Callable[[], bool] | None = None, workers: int | None = None
                     ) -> list[FrozenResponse | None]:
    """:func:`~sbcore.hbm.linearised.frozen_response` of several dampers at the same
    frozen amplitudes (``None`` for a damper with another number of nonlinear elements).

    With more than one worker (``None``: :func:`~sbcore.fitting.nonlinear.population_workers`)
    and at least :data:`PARALLEL_MEMBERS` dampers, the dampers are split into one share
    per worker: this process solves the first while the persistent worker pool of the
    harmonic balance solves the others (cancel polled every
    :data:`~sbcore.fitting.nonlinear.CANCEL_POLL_S`).  The results are identical to the
    evaluation in this process (each damper is the same solve wherever it runs).
    """
    requested = nonlinear.population_workers() if workers is None else max(1, int(workers))
    n_workers = min(requested, len(dampers) // max(PARALLEL_MEMBERS // 2, 1))
    if n_workers <= 1 or len(dampers) < PARALLEL_MEMBERS:
        return _frozen_share(dampers, freqs_hz, amplitudes)
    shares = [list(c) for c in np.array_split(np.arange(len(dampers)), n_workers)]
    parts = share_out(_frozen_share, [([dampers[i] for i in share], freqs_hz, amplitudes)
                                      for share in shares], workers=requested, cancel=cancel)
    return [r for part in parts for r in part]


def share_out(function: Callable[..., list], shares: Sequence[tuple], *, workers: int,
              cancel: Callable[[], bool] | None = None) -> list[list]:
    """``[function(*share) for share in shares]``, the first share solved in this process
    while the persistent worker pool of the harmonic balance
    (:func:`~sbcore.fitting.nonlinear.population_workers` processes) solves the others.

    ``cancel`` is polled every :data:`~sbcore.fitting.nonlinear.CANCEL_POLL_S` while the
    workers solve; true drops the shares not started and raises
    :class:`~sbcore.fitting.nonlinear.EvaluationCancelled`.  A worker that dies makes this
    call solve every share in this process (and the next call start a fresh pool).
    """
    if cancel is not None and cancel():
        raise EvaluationCancelled
    if len(shares) <= 1 or workers <= 1:
        return [function(*share) for share in shares]
    try:
        pool = nonlinear._pool(workers)
        futures = [pool.submit(function, *share) for share in shares[1:]]
        mine = function(*shares[0])
        pending = set(futures)
        while pending:
            _, pending = wait(pending, timeout=nonlinear.CANCEL_POLL_S,
                              return_when=FIRST_COMPLETED)
            if pending and cancel is not None and cancel():
                for fu in futures:
                    fu.cancel()
                raise EvaluationCancelled
        return [mine, *[fu.result() for fu in futures]]
    except BrokenProcessPool:
        nonlinear._POOL = None
        return [function(*share) for share in shares]
