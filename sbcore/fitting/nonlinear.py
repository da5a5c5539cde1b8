"""The harmonic-balance model of a fitting problem: nonlinear damper coefficients.

:func:`harmonic_balance_channels` is the batch evaluation of a
:class:`~sbcore.fitting.problem.Problem` whose model is
:class:`~sbcore.fitting.problem.HarmonicBalance`: each population member's response by
:func:`sbcore.hbm.damper.nonlinear_frequency_response`, one sweep per distinct member and
recording, at the recording's *measured* base acceleration (cam or shaker) and in its
sweep order (each step starts from the previous step's solution).

Nonlinear parameters (per arm, :data:`sbcore.fitting.spec.NONLINEAR_KEYS`):

``<arm>.cubic_k3_N_per_m3``
    The paper's beta (eqs. 15/19): cubic spring ``f = k3 v^3`` on the deflection of the
    weight's attachment node relative to the clamp [N/m^3]
    (:class:`~sbcore.hbm.damper.CubicStiffness`).
``<arm>.friction_slip_force_N``
    The paper's gamma (eq. 21): Coulomb friction of slip force ``F_s`` [N] on the same
    node's deflection (:class:`~sbcore.hbm.damper.FrictionDamping`, tanh-regularised).
``<arm>.strand_slip_fraction``, ``<arm>.strand_slip_curvature_per_m``
    Strand friction (:class:`~sbcore.hbm.damper.StrandFriction`): the fraction alpha of
    EI carried by Jenkins sliders and their slip curvature kappa_s [1/m].
``<arm>.strand_slip_spread``
    Optional: the sliders' thresholds ``kappa_s (1/s, 1, s)`` with ``s >= 1`` (how
    gradually the softening sets in); unset (0), the harmonic balance's
    ``strand_spread`` setting.

A coefficient of 0 leaves its element out; a member without any nonlinear element is
computed by the linear engine (equal to the harmonic balance to round-off), so a fit
whose nonlinear coefficients are all 0 is the linear fit.

Speed: one harmonic (describing function) by default; members whose damper parameters
coincide share one :class:`~sbcore.model.Damper` (and the FE blocks are cached by
:func:`sbcore.fe.arm_block`); only the steps the objective uses are solved.  Steps where
Newton did not converge are returned as NaN and counted; the problem's one rule for
non-finite values (:data:`sbcore.fitting.problem.NONFINITE_RESIDUAL`) penalises them.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..hbm.damper import (
    CubicStiffness,
    FrictionDamping,
    Nonlinearity,
    NonlinearResponse,
    StrandFriction,
    nonlinear_frequency_responses,
)
from ..hbm.population import SweepCancelled
from ..model import Damper
from .spec import NONLINEAR_KEYS, FitParameter, ParameterLayout, is_nonlinear_name

if TYPE_CHECKING:
    from ..recordings import SteppedSine
    from .problem import HarmonicBalance

__all__ = [
    "EvaluationCancelled",
    "harmonic_balance_channels",
    "default_nonlinear_free",
    "nonlinear_elements",
    "population_nonlinear_response",
    "default_workers",
    "population_workers",
    "set_population_workers",
    "using_population_workers",
    "MAX_DEFAULT_WORKERS",
    "single_threaded_blas",
]

FORCE = "force"


def nonlinear_elements(damper: Damper, values: Mapping[str, float], *,
                       strand_spread: Sequence[float] = (1.0,)) -> tuple[Nonlinearity, ...]:
    """The :mod:`sbcore.hbm.damper` elements of nonlinear parameter ``values``.

    Parameters
    ----------
    damper : Damper
        The model (its arm names).
    values : mapping str -> float
        Nonlinear parameter name -> value; unlisted ones are 0.
    strand_spread : sequence of float
        Slip-curvature thresholds of the strand friction's sliders relative to
        ``<arm>.strand_slip_curvature_per_m`` (:class:`~.problem.HarmonicBalance`), where
        ``<arm>.strand_slip_spread`` is not given.

    Returns
    -------
    tuple
        Per arm, in order: :class:`CubicStiffness` when ``cubic_k3_N_per_m3 != 0``,
        :class:`FrictionDamping` when ``friction_slip_force_N > 0``,
        :class:`StrandFriction` when ``strand_slip_fraction > 0``.

    Raises
    ------
    InputError
        An unknown name, a negative slip force or curvature, a slip fraction outside 0..1,
        a spread below 1 (other than 0: unset).
    """
    for name in values:
        if not is_nonlinear_name(damper, name):
            raise InputError(f"{name!r} is not a nonlinear parameter of this model "
                             f"(per arm: {', '.join(NONLINEAR_KEYS)})")
    out: list[Nonlinearity] = []
    for a in damper.arms:
        def get(key: str, arm: str = a.name) -> float:
            return float(values.get(f"{arm}.{key}", 0.0))

        k3, fs = get("cubic_k3_N_per_m3"), get("friction_slip_force_N")
        alpha, kappa = get("strand_slip_fraction"), get("strand_slip_curvature_per_m")
        s = get("strand_slip_spread")
        if fs < 0 or kappa < 0 or not 0 <= alpha <= 1 or not (s == 0 or s >= 1):
            raise InputError(f"arm {a.name!r}: slip force and curvature must be >= 0, the "
                             "slip fraction in 0..1 and the slip spread >= 1 (0: unset)")
        if k3 != 0:
            out.append(CubicStiffness(a.name, k3))
        if fs > 0:
            out.append(FrictionDamping(a.name, fs))
        if alpha > 0:
            spread = (1.0 / s, 1.0, s) if s else tuple(float(f) for f in strand_spread)
            out.append(StrandFriction(a.name, alpha, kappa if spread == (1.0,)
                                      else tuple(kappa * f for f in spread)))
    return tuple(out)


def default_nonlinear_free(damper: Damper) -> list[FitParameter]:
    """The paper's nonlinear parameters of every arm with default bounds.

    ``<arm>.cubic_k3_N_per_m3`` (beta) within +/- ``k_tip / (0.75 (1 mm)^2)``, the cubic
    coefficient that doubles the arm's cantilever tip stiffness ``k_tip = 3 EI / L^3`` at
    1 mm deflection, and ``<arm>.friction_slip_force_N`` (gamma) within 0..1 N.
    """
    out = []
    for a in damper.arms:
        k_tip = 3 * a.cable.bending_stiffness_Nm2 / a.cable.length_m**3
        b = k_tip / (0.75 * 1e-6)
        out.append(FitParameter(f"{a.name}.cubic_k3_N_per_m3", -b, b, value=0.0))
        out.append(FitParameter(f"{a.name}.friction_slip_force_N", 0.0, 1.0, value=0.0))
    return out


class EvaluationCancelled(Exception):
    """A population evaluation stopped early because its job was cancelled (the solver
    catches it and keeps the best parameters so far)."""


def harmonic_balance_channels(
    layout: ParameterLayout,
    X: np.ndarray,
    recordings: Sequence[SteppedSine],
    rows: Sequence[np.ndarray | None],
    settings: HarmonicBalance,
    cancel: Callable[[], bool] | None = None,
) -> tuple[list[dict[str, np.ndarray]], np.ndarray]:
    """The harmonic-balance model of a population: the batch evaluation of a problem.

    Parameters
    ----------
    layout : ParameterLayout
    X : numpy.ndarray
        (P, k) physical parameter vectors of ``layout``.
    recordings : sequence of SteppedSine
    rows : sequence of ndarray or None
        Per recording, the steps to solve (in sweep order); ``None``: the recording is
        not used (nothing is solved).
    settings : HarmonicBalance
    cancel : callable, optional
        Polled before each member's sweep (0.05-0.5 s each); true raises
        :class:`EvaluationCancelled`, so a cancelled job ends within one sweep.

    Returns
    -------
    channels : list of dict
        Per recording, channel -> (P, n); NaN at steps not solved or not converged.
    nonconverged : numpy.ndarray
        (P,) non-converged steps of each member.
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    jobs = []
    shared: list[Damper] | None = None
    for r, rec in enumerate(recordings):
        if shared is None or layout.has_per_recording:
            pop = _dampers(layout, X, r)
            if not layout.has_per_recording:
                shared = pop
        else:
            pop = shared
        els = [nonlinear_elements(layout.damper, layout.nonlinear_values(x, r),
                                  strand_spread=settings.strand_spread) for x in X]
        rr = rows[r] if r < len(rows) else None
        if rr is None:
            rr = np.zeros(0, dtype=int)  # no channel uses a step of this recording
        jobs.append((pop, els, rec, rr))
    solved = _population_responses(jobs, (settings.harmonics, settings.tol, settings.max_iter,
                                          settings.samples), cancel, settings.workers)
    bad = np.zeros(X.shape[0], dtype=int)
    for _, nonconverged, _ in solved:
        bad += nonconverged
    return [ch for ch, _, _ in solved], bad


def _dampers(layout: ParameterLayout, X: np.ndarray, recording: int) -> list[Damper]:
    """The members' dampers; members with equal damper parameters share one object."""
    cache: dict[tuple[tuple[str, float], ...], Damper] = {}
    out = []
    for x in X:
        values = layout.linear_values(x, recording)
        key = tuple(sorted(values.items()))
        if key not in cache:
            cache[key] = layout.damper_for(x, recording)
        out.append(cache[key])
    return out


def population_nonlinear_response(
    dampers: Sequence[Damper],
    elements: Sequence[tuple[Nonlinearity, ...]],
    rec: SteppedSine,
    rows: np.ndarray | None = None,
    *,
    harmonics: int = 1,
    tol: float = 1e-8,
    max_iter: int = 30,
    samples: int | None = None,
    cancel: Callable[[], bool] | None = None,
    workers: int | None = 1,
) -> tuple[dict[str, np.ndarray], np.ndarray, int]:
    """Responses of P dampers, each with its own nonlinear elements, to one recording.

    Every member is solved at the recording's measured base acceleration, in its sweep
    order, by :func:`sbcore.hbm.damper.nonlinear_frequency_response`; members without
    nonlinear elements go through the linear engine in one call, and members sharing a
    damper object and elements share one sweep.

    Parameters
    ----------
    dampers : sequence of Damper (P,)
    elements : sequence of tuple (P,)
        Nonlinear elements of :mod:`sbcore.hbm.damper` of each member.
    rec : SteppedSine
    rows : ndarray of int, optional
        Steps to compute (default all); the others are NaN.
    harmonics, tol, max_iter, samples
        Harmonic-balance settings.
    cancel : callable, optional
        Polled before each member's sweep (serial) or every :data:`CANCEL_POLL_S` (parallel);
        true raises :class:`EvaluationCancelled`.
    workers : int or None
        Processes for the members' sweeps: 1 (default) = in this process, ``None`` =
        :func:`population_workers` (a calling script with more than 1 needs an
        ``if __name__ == "__main__":`` guard: workers start by ``forkserver``).  Whole
        recordings go to the workers (members split only for fewer recordings than
        workers); the results are identical to the evaluation in this process.

    Returns
    -------
    channels : dict
        Channel name (sensor or ``"force"``) -> (P, n) complex response per unit base
        acceleration; NaN at steps not computed or not converged (never silently used).
    nonconverged : ndarray (P,)
        Steps of each member whose Newton iteration did not converge.
    sweeps : int
        Nonlinear sweeps solved.
    """
    return _population_responses([(dampers, elements, rec, rows)],
                                 (harmonics, tol, max_iter, samples), cancel, workers)[0]


_Settings = tuple[int, float, int, "int | None"]
_Task = tuple[Damper, tuple[Nonlinearity, ...]]


def _population_responses(
    jobs: Sequence[tuple[Sequence[Damper], Sequence[tuple[Nonlinearity, ...]], SteppedSine,
                         np.ndarray | None]],
    settings: _Settings, cancel: Callable[[], bool] | None, workers: int | None,
) -> list[tuple[dict[str, np.ndarray], np.ndarray, int]]:
    """:func:`population_nonlinear_response` of several (dampers, elements, recording, rows)
    jobs, their sweeps solved together (all recordings' sweeps in one round of workers)."""
    from ..response import population_response

    out = []
    sweeps: list[tuple[list[_Task], np.ndarray, np.ndarray]] = []
    assign = []
    for dampers, elements, rec, rows in jobs:
        n = rec.frequency_hz.size
        P = len(dampers)
        names = list(dampers[0].sensor_names) + [FORCE]
        ch = {k: np.full((P, n), np.nan, dtype=complex) for k in names}
        bad = np.zeros(P, dtype=int)
        idx = np.arange(n) if rows is None else np.asarray(rows, dtype=int)
        out.append((ch, bad, 0))
        assign.append((idx, names, np.full(P, -1)))
        if idx.size == 0:
            sweeps.append(([], np.zeros(0), np.zeros(0)))
            continue
        f = np.asarray(rec.frequency_hz, dtype=float)[idx]
        a0 = np.asarray(rec.base_acc_amp_m_s2, dtype=float)[idx]
        linear = [p for p in range(P) if not elements[p] and not dampers[p].nonlinear]
        if linear:
            resp = population_response([dampers[p] for p in linear], f)
            for j, p in enumerate(linear):
                for k, v in resp.acceleration.items():
                    ch[k][p, idx] = v[j]
                ch[FORCE][p, idx] = resp.force[j]
        keys: dict[tuple[int, tuple[Nonlinearity, ...]], int] = {}
        tasks: list[_Task] = []
        member_task = assign[-1][2]
        solved_linearly = set(linear)
        for p in range(P):
            if p in solved_linearly:
                continue
            key = (id(dampers[p]), tuple(elements[p]))
            if key not in keys:
                keys[key] = len(tasks)
                tasks.append((dampers[p], tuple(elements[p])))
            member_task[p] = keys[key]
        sweeps.append((tasks, f, a0))
    results = _solve_sweeps(sweeps, settings, cancel, workers)
    final = []
    for (ch, bad, _), (idx, names, member_task), res, (tasks, _, _) in zip(
            out, assign, results, sweeps, strict=True):
        for p in range(len(member_task)):
            if member_task[p] < 0:
                continue
            got, nbad = res[member_task[p]]
            for k in names:
                ch[k][p, idx] = got[k]
            bad[p] += nbad
        final.append((ch, bad, len(tasks)))
    return final


def _channels(res: NonlinearResponse) -> tuple[dict[str, np.ndarray], int]:
    """Channels of one member's sweep (NaN where not converged) and its failed steps."""
    ok = np.asarray(res.converged, dtype=bool)
    got = {k: np.where(ok, v, np.nan) for k, v in res.acceleration.items()}
    got[FORCE] = np.where(ok, res.force, np.nan)
    return got, int(np.count_nonzero(~ok))


def _sweeps(tasks: Sequence[_Task], f: np.ndarray, a0: np.ndarray, settings: _Settings,
            cancel: Callable[[], bool] | None = None
            ) -> list[tuple[dict[str, np.ndarray], int]]:
    """Several members' sweeps of one recording, solved side by side (in this process or in
    a worker process) by :func:`sbcore.hbm.damper.nonlinear_frequency_responses`."""
    if not tasks:
        return []
    harmonics, tol, max_iter, samples = settings
    try:
        res = nonlinear_frequency_responses([d for d, _ in tasks], f, a0, [e for _, e in tasks],
                                            harmonics, samples=samples, tol=tol,
                                            max_iter=max_iter, cancel=cancel)
    except SweepCancelled:
        raise EvaluationCancelled from None
    return [_channels(r) for r in res]


def _sweep_jobs(jobs: Sequence[tuple[Sequence[_Task], np.ndarray, np.ndarray]], settings: _Settings
                ) -> list[list[tuple[dict[str, np.ndarray], int]]]:
    """Several recordings' batches of sweeps in one worker call."""
    return [_sweeps(t, f, a0, settings) for t, f, a0 in jobs]


_POOL: tuple[int, ProcessPoolExecutor] | None = None

#: Seconds between polls of the cancel callback while worker processes solve.
CANCEL_POLL_S = 0.05


#: The command line's and the GUI's default worker count is the usable CPUs, at most this
#: many (a fit has a handful of recordings, each solved by one worker at a time).
MAX_DEFAULT_WORKERS = 4

_PROCESS_WORKERS = 1


def default_workers(cap: int | None = None) -> int:
    """The CPUs this process may use (at most ``cap``; 1 inside a worker process)."""
    if multiprocessing.parent_process() is not None:
        return 1  # already a worker (batch jobs, a pool): never nest pools
    try:
        n = max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        n = max(1, os.cpu_count() or 1)
    return n if cap is None else max(1, min(n, int(cap)))


def set_population_workers(workers: int | None) -> None:
    """Set this process's worker count for populations whose :class:`HarmonicBalance`
    leaves it open (``workers=None``, the default); ``None``: :func:`default_workers`
    capped at :data:`MAX_DEFAULT_WORKERS`.

    The library's own setting is 1 (solved in the calling process), so a script without an
    ``if __name__ == "__main__":`` guard stays safe (worker processes start by
    ``forkserver``, which re-imports the main script).  ``sbcore fit`` / ``sbcore diagnose``
    (``--workers``) and the GUI (``sbgui --workers``) set it at start-up.
    """
    global _PROCESS_WORKERS
    _PROCESS_WORKERS = default_workers(MAX_DEFAULT_WORKERS) if workers is None else \
        max(1, int(workers))


@contextmanager
def using_population_workers(workers: int | None) -> Iterator[None]:
    """:func:`set_population_workers` for the duration of a ``with`` block (a command run
    in a longer-lived process, e.g. ``sbcore.cli.main`` called by a test or a script)."""
    global _PROCESS_WORKERS
    before = _PROCESS_WORKERS
    set_population_workers(workers)
    try:
        yield
    finally:
        _PROCESS_WORKERS = before


def population_workers() -> int:
    """This process's worker count for populations (:func:`set_population_workers`; 1 in a
    worker process)."""
    if multiprocessing.parent_process() is not None:
        return 1
    return _PROCESS_WORKERS


@contextmanager
def single_threaded_blas() -> Iterator[None]:
    """BLAS (both OpenBLAS builds numpy and scipy load) on one thread in this block.

    The fits' linear algebra is small (batched 16 x 16 solves, SVDs of N x k Jacobians
    with k <= 10); OpenBLAS's own threads gain nothing on it and, spinning while the
    worker processes solve, take the machine's cores from them (on 2 cores a diagnosis
    used 15-20 % more CPU with them).  The results are the same (each product and solve
    is the same sequence of operations on one thread).
    """
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        yield


_WORKER_BLAS: object = None


def _start_worker() -> None:
    """A worker process's BLAS on one thread (the pool's processes split the cores)."""
    from threadpoolctl import threadpool_limits

    global _WORKER_BLAS
    _WORKER_BLAS = threadpool_limits(limits=1, user_api="blas")


def _pool(workers: int) -> ProcessPoolExecutor:
    """The persistent worker pool (created on first use, resized when ``workers`` changes).

    Worker processes start by ``forkserver`` where available (never by forking a process that
    may run GUI threads) and stay alive between generations, so their imports and the FE arm
    block caches are paid once.
    """
    global _POOL
    if _POOL is not None and _POOL[0] == workers:
        return _POOL[1]
    if _POOL is not None:
        _POOL[1].shutdown(wait=False, cancel_futures=True)
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    _POOL = (workers, ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                          initializer=_start_worker))
    return _POOL[1]


def _solve_sweeps(sweeps: Sequence[tuple[Sequence[_Task], np.ndarray, np.ndarray]],
                  settings: _Settings, cancel: Callable[[], bool] | None, workers: int | None
                  ) -> list[list[tuple[dict[str, np.ndarray], int]]]:
    """Every recording's member sweeps: in this process, or split over worker processes.

    In this process the members of a recording are solved side by side and cancel is
    polled before every frequency.  With workers > 1 each recording's members are split
    into one share per worker (each share solved side by side in its worker, all
    recordings' shares sent at once) and cancel is polled every :data:`CANCEL_POLL_S`; when
    true, the shares not yet started are dropped and :class:`EvaluationCancelled` is raised
    (running ones finish unseen).  With more recordings than workers this process solves
    one share itself meanwhile (cancel polled before each of its frequencies).  Either way
    the results are identical.
    """
    global _POOL
    requested = population_workers() if workers is None else max(1, int(workers))
    biggest = max((len(t) for t, _, _ in sweeps), default=0)
    used = [s for s in range(len(sweeps)) if sweeps[s][0]]
    # one member at several recordings (the polish) is worth sharing out too
    n_workers = min(requested, max(biggest, len(used)))
    if n_workers <= 1:
        return [_sweeps(t, f, a0, settings, cancel) for t, f, a0 in sweeps]
    if cancel is not None and cancel():
        raise EvaluationCancelled
    pool = _pool(requested)  # keyed on the request: a smaller population reuses the pool
    # one message per worker.  A recording's members are solved side by side, so its time
    # is set by its slowest member's iterations rather than by the number of members:
    # whole recordings are dealt to the workers (longest first, to the least loaded), and
    # only when there are fewer recordings than workers are the members split.  With more
    # recordings than workers this process takes a share too (share 0, solved while it
    # waits): three recordings on two workers end after one and a half recordings' time
    # on two cores, not after two.
    n_shares = n_workers + 1 if len(used) > n_workers else n_workers
    shares: list[list[tuple[list[_Task], np.ndarray, np.ndarray]]] = [[] for _ in range(n_shares)]
    where: list[list[tuple[int, int]]] = [[] for _ in sweeps]
    if len(used) >= n_workers:
        load = [0] * n_shares
        for s in sorted(used, key=lambda s: -len(sweeps[s][1]) * len(sweeps[s][0]) ** 0.5):
            w = load.index(min(load))
            load[w] += len(sweeps[s][1])
            where[s].append((w, len(shares[w])))
            shares[w].append((list(sweeps[s][0]), sweeps[s][1], sweeps[s][2]))
    else:
        for s in used:
            t, f, a0 = sweeps[s]
            for w, c in enumerate(np.array_split(np.arange(len(t)), n_workers)):
                if c.size:
                    where[s].append((w, len(shares[w])))
                    shares[w].append(([t[i] for i in c], f, a0))
    local = n_shares > n_workers
    try:
        futures = [pool.submit(_sweep_jobs, share, settings)
                   for share in (shares[1:] if local else shares)]
        try:
            mine = [_sweeps(t, f, a0, settings, cancel) for t, f, a0 in shares[0]] \
                if local else None
        except EvaluationCancelled:
            for fu in futures:
                fu.cancel()
            raise
        pending = set(futures)
        while pending:
            _, pending = wait(pending, timeout=CANCEL_POLL_S, return_when=FIRST_COMPLETED)
            if pending and cancel is not None and cancel():
                for fu in futures:
                    fu.cancel()
                raise EvaluationCancelled
        results = ([mine] if mine is not None else []) + [fu.result() for fu in futures]
    except BrokenProcessPool:
        _POOL = None  # a worker died: next time a fresh pool; this time serially
        return _solve_sweeps(sweeps, settings, cancel, 1)
    return [[r for w, k in where[s] for r in results[w][k]] for s in range(len(sweeps))]
