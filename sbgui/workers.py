"""Background jobs as generators: the work yields progress, the GUI only draws it.

A job object is built in the GUI thread (so that bad settings raise
:class:`sbcore.errors.InputError` before anything starts), then its :meth:`run`
generator is handed to a superqt generator worker.  ``cancel()`` only sets the engine's
stop flag (thread-safe); the generator then ends soon and returns the best result so far.
"""

from __future__ import annotations

import gc
import sys
from collections.abc import Generator, Sequence
from dataclasses import dataclass, replace
from typing import Any

from pyqtgraph.util.garbage_collector import GarbageCollector
from PySide6.QtCore import QObject, QTimer, Signal
from superqt.utils import GeneratorWorker, create_worker

from sbcore.model import Damper
from sbcore.parameters import with_parameters

from .components.curves import RecordingPrediction, predict_recording
from .components.fit_setup import FitSetup
from .components.results import DiagnosisView, FitRecord

__all__ = ["FitJob", "FitUpdate", "DiagnosisJob", "DiagnosisUpdate", "diagnosis_view", "start",
           "PredictionJob", "PredictionRunner"]


@dataclass(frozen=True)
class FitUpdate:
    """What the fit page draws after one generation or polish step."""

    stage: str
    generation: int
    generations: int
    best_cost: float
    evaluations: int
    elapsed_s: float
    best_model: Damper


class FitJob:
    """A fit of ``damper`` to ``recordings`` with the table and settings of ``setup``."""

    def __init__(self, damper: Damper, recordings: Sequence[Any], setup: FitSetup) -> None:
        from sbcore.fitting import FitOptions, Fitter

        if not recordings:
            from sbcore.errors import InputError

            raise InputError("open at least one recording to fit", field="recordings")
        params = setup.fit_parameters()
        s = setup.settings
        self.damper = damper
        self.generations = s.generations
        self.fitter = Fitter(
            damper, list(recordings), params,
            per_recording=[p.name for p in params if p.per_recording],
            seed=s.seed,
            options=FitOptions(population=s.population, generations=s.generations,
                               patience=s.patience),
        )

    def cancel(self) -> None:
        self.fitter.stop()

    def run(self) -> Generator[FitUpdate, None, FitRecord]:
        for p in self.fitter:
            shared = {k: v for k, v in p.best_parameters.items() if "[" not in k}
            yield FitUpdate(p.stage, p.generation, self.generations, p.best_cost,
                            p.evaluations, p.elapsed_s, with_parameters(self.damper, shared))
        return replace(FitRecord.from_result(self.fitter.result), start_model=self.damper)


@dataclass(frozen=True)
class DiagnosisUpdate:
    """A stage of a running diagnosis: name, fraction done (0..1), plain-words message."""

    stage: str
    fraction: float
    message: str


class DiagnosisJob:
    """A diagnosis by :class:`sbcore.diagnosis.Diagnoser` of ``damper`` and ``recordings``."""

    def __init__(self, damper: Damper, recordings: Sequence[Any], seed: int = 1) -> None:
        from sbcore.diagnosis import Diagnoser

        self.diagnoser = Diagnoser(damper, list(recordings), seed=seed)
        self.damper = damper

    def cancel(self) -> None:
        self.diagnoser.stop()

    def run(self) -> Generator[DiagnosisUpdate, None, DiagnosisView | None]:
        for p in self.diagnoser:
            yield DiagnosisUpdate(str(p.stage), float(p.fraction), str(p.message))
        result = self.diagnoser.outcome  # None when cancelled
        if result is None or result.cancelled:
            return None
        return replace(diagnosis_view(result), start_model=self.damper)


def diagnosis_view(result: Any) -> DiagnosisView:
    """A :class:`DiagnosisView` from the engine's result (its sbcore-diagnosis dict), with
    the models to apply (the final one and the one after each step)."""
    from dataclasses import replace

    report = result.to_dict() if hasattr(result, "to_dict") else result
    view = DiagnosisView.from_report(report)
    best_model = getattr(result, "best_model", None)
    if isinstance(best_model, Damper):
        view = replace(view, best_model=best_model)
    steps = tuple(m for m in getattr(result, "step_models", ()) if isinstance(m, Damper))
    if steps:
        view = replace(view, step_models=steps)
    return view


_collector: GarbageCollector | None = None


def collect_garbage_in_gui_thread() -> None:
    """Move Python's cyclic garbage collection to the GUI thread (idempotent).

    A collection triggered on a worker thread may destroy Qt objects that live in the GUI
    thread (a discarded plot's context menu, a closed dialog) and deadlock on Qt's
    connection lock against the GUI thread.  pyqtgraph's collector disables automatic
    collection and collects on a GUI-thread timer instead.  Call from the GUI thread.
    """
    global _collector
    if _collector is None:
        gc.collect()  # what is garbage now goes here, in the GUI thread
        # what survives (modules, the loaded project) is never scanned again, so the
        # timer's full collections stay short however large the heap has grown
        gc.freeze()
        _collector = GarbageCollector(interval=1.0)


#: GIL switch interval while workers run [s].  Every call from Qt into Python (a paint,
#: a timer, a signal) must take the GIL back from a busy worker, waiting up to this long;
#: at CPython's default 5 ms a pyqtgraph repaint with dozens of such calls stalled the
#: window for 0.3-0.8 s during a harmonic-balance fit.
GUI_SWITCH_INTERVAL_S = 0.0005


def start(job: FitJob | DiagnosisJob | PredictionJob, **connect: Any) -> GeneratorWorker:
    """Run ``job.run`` on a worker thread; ``connect`` maps signal names to slots."""
    collect_garbage_in_gui_thread()
    sys.setswitchinterval(min(sys.getswitchinterval(), GUI_SWITCH_INTERVAL_S))
    worker = create_worker(job.run, _start_thread=False, _connect=connect or None)
    assert isinstance(worker, GeneratorWorker)
    worker.start()
    return worker


class PredictionJob:
    """:func:`sbcore.prediction.predict` of ``damper`` at every recording, one at a time.

    Yields a :class:`RecordingPrediction` per recording (harmonic balance at the recording's
    own excitation for a nonlinear model: 0.05--0.5 s each); ``cancel()`` ends it before
    the next recording.
    """

    def __init__(self, damper: Damper, recordings: Sequence[Any]) -> None:
        self.damper = damper
        self.recordings = tuple(recordings)
        self._stop = False

    def cancel(self) -> None:
        self._stop = True

    @property
    def cancelled(self) -> bool:
        return self._stop

    def run(self) -> Generator[RecordingPrediction, None, None]:
        for k, rec in enumerate(self.recordings):
            if self._stop:
                return
            yield predict_recording(self.damper, rec, k)


class PredictionRunner(QObject):
    """Keeps the per-recording predictions of one model up to date, off the GUI thread.

    :meth:`request` (cheap, call it from any slot) asks for the predictions of a model at
    some recordings; a new request cancels the running job and starts another after
    ``delay_ms`` (a drag of a spin box starts one job, not fifty).  Results arrive in
    :attr:`results` (recording index -> :class:`RecordingPrediction`); ``updated`` is
    emitted at most every ``redraw_ms`` while they arrive, ``state_changed`` when a job
    starts or ends.
    """

    updated = Signal()
    state_changed = Signal()

    def __init__(self, parent: QObject | None = None, delay_ms: int = 120,
                 redraw_ms: int = 150, restart: bool = True) -> None:
        super().__init__(parent)
        self._restart = restart  # False: let a running job finish, then start the latest
        self.error = ""
        self._key: tuple[Damper | None, tuple[int, ...]] = (None, ())
        self._damper: Damper | None = None
        self._recordings: tuple[Any, ...] = ()
        self._job: PredictionJob | None = None
        self._workers: list[GeneratorWorker] = []
        self.results: dict[int, RecordingPrediction] = {}
        self._start_timer = QTimer(self)
        self._start_timer.setSingleShot(True)
        self._start_timer.setInterval(delay_ms)
        self._start_timer.timeout.connect(self._start)
        self._redraw_timer = QTimer(self)
        self._redraw_timer.setSingleShot(True)
        self._redraw_timer.setInterval(redraw_ms)
        self._redraw_timer.timeout.connect(self.updated.emit)
        self.jobs_started = 0
        self._job_key: object = None

    @property
    def damper(self) -> Damper | None:
        """The model of the current results (None: nothing requested)."""
        return self._damper

    @property
    def busy(self) -> bool:
        """A job is waiting or running for the current request."""
        return self._start_timer.isActive() or self._job is not None

    @property
    def total(self) -> int:
        return len(self._recordings)

    @property
    def failed_steps(self) -> int:
        return sum(r.failed_steps for r in self.results.values())

    @property
    def done(self) -> bool:
        return not self.busy and len(self.results) == self.total

    def request(self, damper: Damper | None, recordings: Sequence[Any]) -> None:
        """Predictions of ``damper`` at ``recordings`` (None or no recordings: none)."""
        recordings = tuple(recordings)
        key = (damper, tuple(id(r) for r in recordings))
        if key[1] == self._key[1] and damper is not None and damper == self._key[0]:
            return
        self._key = key
        self._damper = damper
        self._recordings = recordings
        self.error = ""
        if self._restart or damper is None or not recordings:
            self.cancel()
        if damper is None or not recordings:
            self.results = {}
            self.state_changed.emit()
            self.updated.emit()
            return
        if self._job is None:
            self._start_timer.start()
        # else (no restart): the running job's end starts the latest request
        self.state_changed.emit()

    def cancel(self) -> None:
        """Stop the running job (its results so far are dropped)."""
        self._start_timer.stop()
        if self._job is not None:
            self._job.cancel()
            self._job = None

    def _start(self) -> None:
        if self._damper is None or not self._recordings:
            return
        job = PredictionJob(self._damper, self._recordings)
        self._job = job
        self._job_key = self._key
        self.results = {}
        self.jobs_started += 1
        worker = start(job, yielded=lambda r, j=job: self._on_result(j, r),
                       errored=lambda e, j=job: self._on_error(j, e),
                       finished=lambda j=job: self._on_finished(j))
        self._workers.append(worker)
        self.state_changed.emit()

    def _on_result(self, job: PredictionJob, result: RecordingPrediction) -> None:
        if job is not self._job:
            return  # an edit came in meanwhile: stale
        self.results[result.index] = result
        if not self._redraw_timer.isActive():
            self._redraw_timer.start()

    def _on_error(self, job: PredictionJob, err: Exception) -> None:
        from sbcore.errors import InputError

        if job is not self._job:
            return
        if isinstance(err, (InputError, ValueError)):
            self.error = str(err)
            return
        raise err

    def _on_finished(self, job: PredictionJob) -> None:
        self._workers = [w for w in self._workers if w.is_running]
        if job is self._job:
            self._job = None
            self._redraw_timer.stop()
            if self._job_key is not self._key:  # newer request while running (no restart)
                self._start_timer.start()
            self.updated.emit()
            self.state_changed.emit()

    def wait(self, timeout_ms: int = 30_000) -> None:
        """Block until every job has ended (shutdown, tests)."""
        from PySide6.QtCore import QThreadPool

        self.cancel()
        QThreadPool.globalInstance().waitForDone(timeout_ms)
