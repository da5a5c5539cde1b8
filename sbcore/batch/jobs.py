"""One job: its inputs and their checksums, and running it where a Dask worker runs it.

:func:`execute_job` is the task: the job's command called in-process (the same ``run(args)``
the ``sbcore`` command calls) into a fresh folder that replaces ``DIR/<job>/`` atomically
(:func:`sbcore.atomic.atomic_folder`), with ``JOB.json`` (status, message, seconds,
attempts, checksums, key figures) and ``LOG.txt`` (what the command printed).  A failure of
the job is its outcome, never an exception: only a worker that dies interrupts a task, and
the scheduler then runs it again elsewhere.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import socket
import sys
import threading
import time
import traceback
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..atomic import atomic_folder, write_json_atomic, write_text_atomic
from ..checksum import file_sha256
from ..errors import InputError
from .figures import job_figures
from .kinds import parse_job_args
from .manifest import JobSpec, expand_recordings

__all__ = ["JOB_FILE", "JobInputs", "JobOutcome", "execute_job", "failed_outcome",
           "job_inputs", "read_outcome", "write_outcome"]

JOB_FILE = "JOB.json"
JOB_FORMAT = "sbcore-batch-job/1"
ATTEMPTS = ".attempts"


@dataclass(frozen=True)
class JobInputs:
    """What a job reads, resolved: the files and their SHA-256, and the job's fingerprint.

    The fingerprint hashes the kind, the options (canonical JSON) and every input file's
    checksum: a job whose fingerprint is unchanged has nothing new to compute.
    """

    model: Path | None
    recordings: tuple[Path, ...]
    checksums: tuple[tuple[str, str], ...]
    fingerprint: str


def job_inputs(spec: JobSpec) -> JobInputs:
    """Expand the job's globs and checksum its files.

    Raises
    ------
    InputError
        The model or a recording is missing, or a glob matches nothing.
    """
    if spec.model is not None and not spec.model.is_file():
        raise InputError("model not found", file=spec.model)
    recordings = tuple(expand_recordings(spec.recordings))
    files = ((spec.model,) if spec.model is not None else ()) + recordings
    try:
        checksums = tuple((str(p), file_sha256(p)) for p in files)
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror or exc}", file=exc.filename) from None
    key = json.dumps({"kind": spec.kind, "options": spec.options_json,
                      "inputs": [c for _, c in checksums],
                      "names": [p.name for p in files]}, sort_keys=True)
    return JobInputs(spec.model, recordings, checksums, hashlib.sha256(key.encode()).hexdigest())


@dataclass(frozen=True)
class JobOutcome:
    """How one job ended: a row of the summary.

    Attributes
    ----------
    job, kind : str
    status : str
        ``ok``, ``failed``, ``skipped`` (unchanged inputs and options, result kept) or
        ``cancelled`` (the batch was stopped before it finished).
    message : str
        Why it failed (empty when ok).
    seconds : float
        Wall time of the job's command on its worker [s].
    attempts : int
        Times a worker started it (more than one: a worker died while running it).
    figures : dict
        The job's key figures (:func:`sbcore.batch.figures.job_figures`), column -> value.
    fingerprint : str
        Of its inputs and options (:class:`JobInputs`); empty when they could not be read.
    worker : str
        Host and process that ran it.
    """

    job: str
    kind: str
    status: str
    message: str = ""
    seconds: float = 0.0
    attempts: int = 0
    figures: dict[str, Any] = field(default_factory=dict)
    fingerprint: str = ""
    worker: str = ""

    def to_dict(self, inputs: JobInputs | None = None,
                options: dict[str, Any] | None = None) -> dict[str, Any]:
        out: dict[str, Any] = {
            "format": JOB_FORMAT, "job": self.job, "kind": self.kind, "status": self.status,
            "message": self.message, "seconds": self.seconds, "attempts": self.attempts,
            "fingerprint": self.fingerprint, "worker": self.worker, "figures": self.figures}
        if inputs is not None:
            out["inputs"] = {path: digest for path, digest in inputs.checksums}
        if options is not None:
            out["options"] = options
        return out


def _attempt(out_dir: Path, job: str) -> int:
    """Count one more start of ``job`` (a file under ``DIR/.attempts``)."""
    folder = out_dir / ATTEMPTS
    folder.mkdir(exist_ok=True)
    path = folder / job
    try:
        n = int(path.read_text().split()[0]) + 1
    except (OSError, ValueError, IndexError):
        n = 1
    write_text_atomic(path, f"{n} {os.getpid()}\n")
    return n


class _ThreadStream:
    """``sys.stdout``/``sys.stderr`` stand-in that sends a thread's writes to the buffer that
    thread captures into (else to the original stream): jobs running in threads of one
    worker keep their logs apart, and nothing is left redirected when they end."""

    def __init__(self, default: Any) -> None:
        self._default = default
        self._local = threading.local()

    def _target(self) -> Any:
        return getattr(self._local, "buffer", None) or self._default

    def write(self, text: str) -> int:
        return self._target().write(text)

    def flush(self) -> None:
        self._target().flush()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._default, name)

    @contextlib.contextmanager
    def capture(self, buffer: io.StringIO) -> Iterator[None]:
        self._local.buffer = buffer
        try:
            yield
        finally:
            self._local.buffer = None


_INSTALL = threading.Lock()


@contextlib.contextmanager
def _captured(buffer: io.StringIO) -> Iterator[None]:
    """Send this thread's stdout and stderr to ``buffer`` for the block."""
    with _INSTALL:
        if not isinstance(sys.stdout, _ThreadStream):
            sys.stdout = _ThreadStream(sys.stdout)
        if not isinstance(sys.stderr, _ThreadStream):
            sys.stderr = _ThreadStream(sys.stderr)
    out, err = sys.stdout, sys.stderr
    assert isinstance(out, _ThreadStream) and isinstance(err, _ThreadStream)
    with out.capture(buffer), err.capture(buffer):
        yield


def _clean_figures(figures: dict[str, Any]) -> dict[str, Any]:
    import math

    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in figures.items()}


def execute_job(spec: JobSpec, inputs: JobInputs, out_dir: str) -> JobOutcome:
    """Run one job into ``out_dir/<job>/`` (the Dask task).

    Returns
    -------
    JobOutcome
        ``ok`` with the figures read back from the outputs, or ``failed`` with the
        message (a bad file or option: its one-line message; anything else: the error's
        type and text, the traceback in ``LOG.txt``).
    """
    out = Path(out_dir)
    attempts = _attempt(out, spec.name)
    worker = f"{socket.gethostname()}:{os.getpid()}"
    log = io.StringIO()
    with atomic_folder(out / spec.name) as tmp:
        start = time.perf_counter()
        status, message, figures = "ok", "", {}
        try:
            model = None if inputs.model is None else str(inputs.model)
            args = parse_job_args(spec.kind, spec.options, model,
                                  [str(p) for p in inputs.recordings], str(tmp))
            if hasattr(args, "quiet"):
                args.quiet = True
            with _captured(log):
                code = int(args.run(args) or 0)
            if code != 0:
                status, message = "failed", f"the command ended with exit code {code}"
            else:
                figures = _clean_figures(job_figures(spec.kind, tmp))
        except InputError as exc:
            status, message = "failed", str(exc)
            print(f"sbcore: {exc}", file=log)
        except Exception as exc:  # an internal error of one job must not stop the batch
            status, message = "failed", f"internal error: {type(exc).__name__}: {exc}"
            traceback.print_exc(file=log)
        seconds = time.perf_counter() - start
        outcome = JobOutcome(spec.name, spec.kind, status, message, seconds, attempts,
                             figures, inputs.fingerprint, worker)
        write_text_atomic(tmp / "LOG.txt", log.getvalue())
        write_json_atomic(tmp / JOB_FILE, outcome.to_dict(inputs, dict(spec.options)))
    return outcome


def failed_outcome(spec: JobSpec, message: str, out_dir: str | Path, *,
                   inputs: JobInputs | None = None, attempts: int = 0) -> JobOutcome:
    """Record a job that failed before or outside its command (missing file, dead workers)."""
    outcome = JobOutcome(spec.name, spec.kind, "failed", message, 0.0, attempts, {},
                         inputs.fingerprint if inputs else "")
    write_outcome(outcome, out_dir, inputs=inputs, options=dict(spec.options))
    return outcome


def write_outcome(outcome: JobOutcome, out_dir: str | Path, *, inputs: JobInputs | None = None,
                  options: dict[str, Any] | None = None) -> None:
    """Replace ``DIR/<job>/`` by a folder holding only ``JOB.json``."""
    with atomic_folder(Path(out_dir) / outcome.job) as tmp:
        write_json_atomic(tmp / JOB_FILE, outcome.to_dict(inputs, options))


def read_outcome(out_dir: str | Path, job: str) -> JobOutcome | None:
    """The outcome recorded in ``DIR/<job>/JOB.json``, or None (absent or unreadable)."""
    path = Path(out_dir) / job / JOB_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("format") != JOB_FORMAT:
            return None
        return JobOutcome(data["job"], data["kind"], data["status"], data.get("message", ""),
                          float(data.get("seconds", 0.0)), int(data.get("attempts", 0)),
                          dict(data.get("figures", {})), data.get("fingerprint", ""),
                          data.get("worker", ""))
    except (OSError, ValueError, KeyError, TypeError):
        return None
