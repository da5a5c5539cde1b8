"""Run a manifest on Dask: resume, submit, collect, summarise.

Every job is one task (:func:`sbcore.batch.jobs.execute_job`) submitted to a
``distributed.Client``.  A job whose ``DIR/<job>/JOB.json`` says ``ok`` with the same
fingerprint (input checksums, options) is skipped and its result kept.  A worker that dies
while it runs a job is replaced (the nanny) and the scheduler runs the job again; only when
it has killed ``distributed.scheduler.allowed-failures`` workers does it count as failed.
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

from ..errors import InputError
from .cluster import connect
from .jobs import JobInputs, JobOutcome, execute_job, failed_outcome, job_inputs, read_outcome
from .manifest import JobSpec, Manifest
from .summary import write_summary

__all__ = ["BatchProgress", "BatchResult", "batch_iter", "run_batch"]


@dataclass(frozen=True)
class BatchProgress:
    """Where a batch stands.

    Attributes
    ----------
    total, ok, failed, skipped : int
        Jobs in the manifest; finished ok, failed, skipped (kept from an earlier run).
    elapsed_s : float
        Since the batch started [s].
    eta_s : float or None
        Expected time to the end [s] from the mean rate so far; None before the first job
        ends.
    outcome : JobOutcome or None
        The job that just finished (None for the first report and for a change of
        ``running``).
    running : tuple of str
        Jobs a worker has started and not yet finished.
    """

    total: int
    ok: int
    failed: int
    skipped: int
    elapsed_s: float
    eta_s: float | None
    outcome: JobOutcome | None = None
    running: tuple[str, ...] = ()

    @property
    def done(self) -> int:
        return self.ok + self.failed + self.skipped

    @property
    def fraction(self) -> float:
        return self.done / self.total if self.total else 1.0


@dataclass(frozen=True)
class BatchResult:
    """The outcome of every job, in manifest order, and where the summary went."""

    outcomes: tuple[JobOutcome, ...]
    out_dir: Path
    summary_csv: Path
    summary_parquet: Path
    elapsed_s: float

    def outcome(self, job: str) -> JobOutcome:
        for o in self.outcomes:
            if o.job == job:
                return o
        raise KeyError(job)

    def count(self, status: str) -> int:
        return sum(o.status == status for o in self.outcomes)


def _skip_or_inputs(spec: JobSpec, out_dir: Path, resume: bool
                    ) -> tuple[JobOutcome | None, JobInputs | None]:
    """(outcome, None) for a job that need not run, else (None, its inputs)."""
    try:
        inputs = job_inputs(spec)
    except InputError as exc:
        return failed_outcome(spec, str(exc), out_dir), None
    if resume:
        previous = read_outcome(out_dir, spec.name)
        if (previous is not None and previous.status == "ok"
                and previous.fingerprint == inputs.fingerprint and previous.kind == spec.kind):
            from .figures import job_figures

            try:  # the figures say what the kept outputs say
                figures = job_figures(spec.kind, out_dir / spec.name)
            except (OSError, ValueError, KeyError):
                return None, inputs  # outputs damaged since: run it again
            return replace(previous, status="skipped", figures=figures), None
    return None, inputs


def _running(out: Path, names: list[str]) -> tuple[str, ...]:
    """Of ``names``, the jobs whose start a worker has recorded (``DIR/.attempts``)."""
    return tuple(n for n in names if (out / ".attempts" / n).exists())


def batch_iter(manifest: Manifest, out_dir: str | Path, *, scheduler: str | None = None,
               workers: int | None = None, resume: bool = True,
               stop: Callable[[], bool] | None = None, poll_s: float = 0.2
               ) -> Iterator[BatchProgress | BatchResult]:
    """Run ``manifest`` into ``out_dir``: yield :class:`BatchProgress`, then the
    :class:`BatchResult`.

    When ``stop()`` turns true (checked every ``poll_s`` seconds) the jobs not yet done are
    cancelled and reported ``cancelled``; finished jobs keep their outputs and a resume
    picks up the rest.  Closing the generator early cancels them too.

    Parameters
    ----------
    manifest : Manifest
    out_dir : str or Path
        ``DIR``: ``DIR/<job>/`` per job, ``DIR/summary.csv`` and ``DIR/summary.parquet``.
    scheduler, workers
        See :func:`sbcore.batch.cluster.connect`.
    resume : bool
        Skip jobs whose recorded result has the same inputs and options.
    """
    out = Path(out_dir).resolve()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the output folder: {exc.strerror or exc}",
                         file=out) from None
    start = time.perf_counter()
    outcomes: dict[str, JobOutcome] = {}
    pending: list[tuple[JobSpec, JobInputs]] = []
    for spec in manifest.jobs:
        done, inputs = _skip_or_inputs(spec, out, resume)
        if done is not None:
            outcomes[spec.name] = done
        else:
            assert inputs is not None
            attempts = out / ".attempts" / spec.name
            if attempts.exists():
                attempts.unlink()
            pending.append((spec, inputs))
    total = len(manifest.jobs)
    ran: list[float] = []

    def progress(last: JobOutcome | None) -> BatchProgress:
        counts = {s: sum(o.status == s for o in outcomes.values())
                  for s in ("ok", "failed", "skipped")}
        elapsed = time.perf_counter() - start
        left = total - len(outcomes)
        eta = None
        if left == 0:
            eta = 0.0
        elif ran:
            eta = (elapsed - pre) / len(ran) * left
        return BatchProgress(total, counts["ok"], counts["failed"], counts["skipped"], elapsed,
                             eta, last)

    pre = time.perf_counter() - start
    yield progress(None)
    if pending:
        from distributed import as_completed

        with connect(scheduler, workers) as client:
            futures = {}
            for spec, inputs in pending:
                f = client.submit(execute_job, spec, inputs, str(out), pure=False,
                                  key=f"sbcore-job-{spec.name}-{inputs.fingerprint[:12]}")
                futures[f.key] = (f, spec, inputs)
            pre = time.perf_counter() - start
            # results are fetched as each job ends: a worker that dies later cannot lose them
            waiting = as_completed([f for f, _, _ in futures.values()], with_results=True,
                                   raise_errors=False)
            running: tuple[str, ...] = ()
            try:
                while not waiting.is_empty():
                    if stop is not None and stop():
                        break
                    finished = waiting.next_batch(block=False)
                    for future, value in finished:
                        _, spec, inputs = futures[future.key]
                        if isinstance(value, JobOutcome):
                            outcome = value
                        else:
                            exc = value[1] if isinstance(value, tuple) and len(value) == 3 \
                                else value
                            name = type(exc).__name__
                            message = (f"the workers running it kept dying ({exc}); the "
                                       "scheduler gave up" if name == "KilledWorker"
                                       else f"internal error: {name}: {exc}")
                            outcome = failed_outcome(spec, message, out, inputs=inputs)
                        future.release()  # done: never computed again
                        outcomes[spec.name] = outcome
                        ran.append(outcome.seconds)
                        yield replace(progress(outcome), running=running)
                    now = _running(out, [s.name for s, _ in pending if s.name not in outcomes])
                    if now != running:
                        running = now
                        yield replace(progress(None), running=running)
                    if not finished:
                        time.sleep(poll_s)
            finally:
                for f, spec, _ in futures.values():
                    if spec.name not in outcomes:
                        f.cancel()
    for spec, _ in pending:  # staging folders left behind by workers that died
        for stale in list(out.glob(f".{spec.name}.*.tmp")) + list(out.glob(f".{spec.name}.*.old")):
            shutil.rmtree(stale, ignore_errors=True)
    for spec, _ in pending:
        if spec.name not in outcomes:  # stopped before it finished
            outcomes[spec.name] = JobOutcome(spec.name, spec.kind, "cancelled",
                                             "cancelled before it finished")
    ordered = tuple(outcomes[j.name] for j in manifest.jobs)
    csv_path, parquet_path = write_summary(ordered, out, manifest)
    yield BatchResult(ordered, out, csv_path, parquet_path, time.perf_counter() - start)


def run_batch(manifest: Manifest, out_dir: str | Path, *, scheduler: str | None = None,
              workers: int | None = None, resume: bool = True,
              on_progress: Callable[[BatchProgress], None] | None = None,
              stop: Callable[[], bool] | None = None) -> BatchResult:
    """:func:`batch_iter` to the end; ``on_progress`` sees every progress report."""
    result = None
    for item in batch_iter(manifest, out_dir, scheduler=scheduler, workers=workers,
                           resume=resume, stop=stop):
        if isinstance(item, BatchResult):
            result = item
        elif on_progress is not None:
            on_progress(item)
    assert result is not None
    return result
