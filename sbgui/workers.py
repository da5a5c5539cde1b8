"""Background jobs as generators: the work yields progress, the GUI only draws it.

A job object is built in the GUI thread (so that bad settings raise
:class:`sbcore.errors.InputError` before anything starts), then its :meth:`run`
generator is handed to a superqt generator worker.  ``cancel()`` only sets the engine's
stop flag (thread-safe); the generator then ends soon and returns the best result so far.
"""

from __future__ import annotations

import gc
from collections.abc import Generator, Sequence
from dataclasses import dataclass
from typing import Any

from pyqtgraph.util.garbage_collector import GarbageCollector
from superqt.utils import GeneratorWorker, create_worker

from sbcore.model import Damper
from sbcore.parameters import with_parameters

from .components.fit_setup import FitSetup
from .components.results import DiagnosisView, FitRecord

__all__ = ["FitJob", "FitUpdate", "DiagnosisJob", "DiagnosisUpdate", "diagnosis_view", "start"]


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
        return FitRecord.from_result(self.fitter.result)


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

    def cancel(self) -> None:
        self.diagnoser.stop()

    def run(self) -> Generator[DiagnosisUpdate, None, DiagnosisView | None]:
        for p in self.diagnoser:
            yield DiagnosisUpdate(str(p.stage), float(p.fraction), str(p.message))
        result = self.diagnoser.outcome  # None when cancelled
        return None if result is None or result.cancelled else diagnosis_view(result)


def diagnosis_view(result: Any) -> DiagnosisView:
    """A :class:`DiagnosisView` from the engine's result (its sbcore-diagnosis/1 dict)."""
    report = result.to_dict() if hasattr(result, "to_dict") else result
    view = DiagnosisView.from_report(report)
    best_model = getattr(result, "best_model", None)
    if isinstance(best_model, Damper):
        from dataclasses import replace

        view = replace(view, best_model=best_model)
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
        _collector = GarbageCollector(interval=1.0)


def start(job: FitJob | DiagnosisJob, **connect: Any) -> GeneratorWorker:
    """Run ``job.run`` on a worker thread; ``connect`` maps signal names to slots."""
    collect_garbage_in_gui_thread()
    worker = create_worker(job.run, _start_thread=False, _connect=connect or None)
    assert isinstance(worker, GeneratorWorker)
    worker.start()
    return worker
