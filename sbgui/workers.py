"""Background jobs as generators: the work yields progress, the GUI only draws it.

A job object is built in the GUI thread (so that bad settings raise
:class:`sbcore.errors.InputError` before anything starts), then its :meth:`run`
generator is handed to a superqt generator worker.  ``cancel()`` only sets the engine's
stop flag (thread-safe); the generator then ends soon and returns the best result so far.
"""

from __future__ import annotations

from collections.abc import Generator, Sequence
from dataclasses import dataclass
from typing import Any

from superqt.utils import GeneratorWorker, create_worker

from sbcore.model import Damper
from sbcore.parameters import with_parameters

from .components.fit_setup import FitSetup
from .components.results import DiagnosisView, FitRecord

__all__ = ["FitJob", "FitUpdate", "DiagnosisJob", "start"]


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


class DiagnosisJob:
    """A diagnosis run by :mod:`sbcore.diagnosis` (when the engine provides it)."""

    def __init__(self, damper: Damper, recordings: Sequence[Any], seed: int = 1) -> None:
        from sbcore.errors import InputError

        try:
            from sbcore import diagnosis
        except ImportError as err:
            raise InputError(f"the diagnosis engine is not available yet ({err.name})",
                             field="diagnosis") from None
        if not recordings:
            raise InputError("open at least one recording to diagnose", field="recordings")
        self._engine = diagnosis
        self.damper = damper
        self.recordings = list(recordings)
        self.seed = seed
        self._job: Any = None

    def cancel(self) -> None:
        if self._job is not None and hasattr(self._job, "stop"):
            self._job.stop()

    def run(self) -> Generator[str, None, DiagnosisView]:
        engine = self._engine
        iterate = getattr(engine, "diagnose_iter", None)
        if iterate is not None:
            result = None
            for item in iterate(self.damper, self.recordings, seed=self.seed):
                if hasattr(item, "verdict"):
                    result = item
                else:
                    yield str(getattr(item, "stage", item))
        else:
            yield "diagnosing"
            result = engine.diagnose(self.damper, self.recordings, seed=self.seed)
        return diagnosis_view(result)


def diagnosis_view(result: Any) -> DiagnosisView:
    """A :class:`DiagnosisView` from the engine's result (its sbcore-diagnosis/1 dict)."""
    report = result.to_dict() if hasattr(result, "to_dict") else result
    view = DiagnosisView.from_report(report)
    best_model = getattr(result, "best_model", None) or getattr(result, "extended_damper", None)
    if isinstance(best_model, Damper):
        from dataclasses import replace

        view = replace(view, best_model=best_model)
    return view


def start(job: FitJob | DiagnosisJob, **connect: Any) -> GeneratorWorker:
    """Run ``job.run`` on a worker thread; ``connect`` maps signal names to slots."""
    worker = create_worker(job.run, _start_thread=False, _connect=connect or None)
    assert isinstance(worker, GeneratorWorker)
    worker.start()
    return worker
