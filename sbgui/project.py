"""Qt-free project state: the damper model, recordings, fit set-up and results.

Views subscribe to the :class:`~sbgui.components.events.Event` attributes of
:class:`Project` (napari style) and never keep copies of the state.  A project file
(``.sbproj``) is JSON, ``"format": "sbgui-project/1"``, written atomically; recordings
are referenced by path (relative to the project file when below it).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sbcore.atomic import write_json_atomic
from sbcore.errors import InputError
from sbcore.model import Damper
from sbcore.modelfile import damper_to_dict, load_damper

from .components.events import Event
from .components.fit_setup import FitSetup
from .components.json_reader import MAX_PROJECT_BYTES, JsonReader, parse_json_text
from .components.merge import MergePlan, plan_fit_merge, plan_model_merge
from .components.results import DiagnosisView, FitRecord, model_from_json
from .components.span_state import SpanState
from .components.undo import SnapshotStack

__all__ = [
    "PROJECT_FORMAT",
    "ProjectError",
    "RecordingEntry",
    "MissingRecording",
    "Project",
    "load_recording",
    "RECORDING_SUFFIXES",
]

PROJECT_FORMAT = "sbgui-project/1"
#: :data:`sbcore.recordings.anyfile.RECORDING_SUFFIXES` (not imported here: the
#: recordings package loads pandas, which the window's start does not need)
RECORDING_SUFFIXES = (".csv", ".txt", ".uff", ".unv", ".tdms")
#: most recordings a project may reference
MAX_RECORDINGS = 1000


class ProjectError(InputError):
    """A project file is invalid."""


def load_recording(path: str | os.PathLike[str], damper: Damper | None = None
                   ) -> tuple[Any, tuple[Any, ...]]:
    """Read one recording (file or folder) as a :class:`sbcore.SteppedSine`.

    :func:`sbcore.recordings.load_recording_with_quality` picks the reader: stepped-sine
    CSV, UFF 58 transmissibility, or time histories (sbcore-timehistory CSV, a folder of
    them, NI TDMS, UFF 58 time data), which are reduced on the way in.

    Returns
    -------
    (SteppedSine, tuple of StepQuality)
        The quality of each reduced step; empty for stepped-sine files.

    Raises
    ------
    sbcore.errors.InputError
        Naming the file, line and column of the problem.
    """
    from sbcore import recordings  # lazy: the recordings package is heavy (pandas)

    return recordings.load_recording_with_quality(Path(path), damper)


@dataclass(frozen=True)
class RecordingEntry:
    """One recording of the project: where it came from and what it holds."""

    path: str
    recording: Any  # sbcore.SteppedSine
    step_quality: tuple[Any, ...] = ()  # sbcore.recordings.StepQuality of reduced steps
    noise: tuple[Any, ...] = ()  # sbcore.quality.NoiseEstimate per channel

    @classmethod
    def read(cls, path: str | os.PathLike[str], damper: Damper | None = None
             ) -> RecordingEntry:
        """Load ``path`` and estimate its quality (see :func:`load_recording`)."""
        from sbcore.quality import noise_level

        rec, steps = load_recording(path, damper)
        return cls(str(Path(path).resolve()), rec, tuple(steps), noise_level(rec))

    @property
    def kind(self) -> str:
        """``"time history"`` when reduced from time data, else ``"stepped sine"``."""
        return "time history" if self.step_quality else "stepped sine"

    @property
    def name(self) -> str:
        return Path(self.path).name

    @property
    def test(self) -> str:
        return str(self.recording.test)

    @property
    def eccentricity_mm(self) -> float | None:
        return self.recording.eccentricity_mm

    @property
    def frequency_range_hz(self) -> tuple[float, float]:
        f = self.recording.frequency_hz
        return float(min(f[0], f[-1])), float(max(f[0], f[-1]))

    @property
    def n_steps(self) -> int:
        return int(len(self.recording.frequency_hz))

    @property
    def channel_names(self) -> tuple[str, ...]:
        return tuple(self.recording.channel_names)

    @property
    def quality(self) -> str:
        """Plain-words quality.

        Reduced time histories: worst SNR, worst harmonic distortion and flagged steps of
        the reduction.  Stepped-sine files: the reading noise estimated from the data
        (:func:`sbcore.quality.noise_level`), worst channel.
        """
        if self.step_quality:
            steps = self.step_quality
            snr = min(q.snr_db for q in steps)
            thd = max((max(q.thd.values()) for q in steps if q.thd), default=math.nan)
            flagged = sum(1 for q in steps if q.flags)
            text = f"SNR ≥ {snr:.0f} dB, distortion ≤ {100 * thd:.1f} %, "
            text += f"{flagged} of {len(steps)} steps flagged"
        else:
            mags = [n.magnitude_rel for n in self.noise if math.isfinite(n.magnitude_rel)]
            phases = [n.phase_deg for n in self.noise if math.isfinite(n.phase_deg)]
            if mags:
                text = f"noise ≈ {100 * max(mags):.1f} % magnitude, {max(phases):.1f}° phase"
            else:
                text = "too few steps for a noise estimate"
        if self.notes:
            text += f"; {len(self.notes)} note{'s' if len(self.notes) > 1 else ''}"
        return text

    @property
    def quality_details(self) -> str:
        """Per-channel noise and flagged steps, for a tooltip."""
        lines = [f"{self.n_steps} steps, sweep {self.recording.sweep_direction}"
                 + ("" if self.recording.force is not None else ", no force channel")]
        for n in self.noise:
            lines.append(f"{n.channel}: noise {100 * n.magnitude_rel:.2f} % magnitude, "
                         f"{n.phase_deg:.2f}° phase (from second differences)")
        for q in self.step_quality:
            if q.flags:
                lines.append(f"{q.label} ({q.frequency_hz:g} Hz): {'; '.join(q.flags)}")
        lines.extend(self.notes)
        return "\n".join(lines)

    @property
    def notes(self) -> tuple[str, ...]:
        return tuple(getattr(self.recording, "notes", ()))


@dataclass(frozen=True)
class MissingRecording:
    """A recording the project references but could not read (moved, deleted, damaged).

    It stays in the project (and in the saved file) until the user locates or removes it.
    """

    path: str
    problem: InputError

    @property
    def name(self) -> str:
        return Path(self.path).name


class Project:
    """Everything a lab session works on.

    Events (callbacks without arguments unless stated):

    - ``model_changed``: the damper changed (edit, undo, redo, apply).
    - ``recordings_changed``: recordings added or removed.
    - ``fit_setup_changed``, ``fits_changed``, ``diagnosis_changed``.
    - ``path_changed``, ``dirty_changed``.
    - ``preview_changed``: the transient preview model (live fit) changed; not saved.
    """

    def __init__(self, damper: Damper, *, path: str | None = None) -> None:
        self._history: SnapshotStack[Damper] = SnapshotStack(damper)
        self._recordings: list[RecordingEntry] = []
        self._missing: list[MissingRecording] = []
        self._fits: list[FitRecord] = []
        self._diagnosis: DiagnosisView | None = None
        self._fit_setup = FitSetup.for_model(damper)
        self._path = path
        self._dirty = False
        self.model_changed = Event()
        self.recordings_changed = Event()
        self.fit_setup_changed = Event()
        self.fits_changed = Event()
        self.diagnosis_changed = Event()
        self.preview_changed = Event()
        self._preview: Damper | None = None
        self.preview_label = "fit (best so far)"
        self._hidden: set[str] = set()
        self.visibility_changed = Event()
        self.path_changed = Event()
        self.dirty_changed = Event()
        self._span: SpanState | None = None  # the "On the line" page's conductor library
        self._span_default: SpanState | None = None
        self.span_changed = Event()

    # --- model ------------------------------------------------------------------
    @property
    def damper(self) -> Damper:
        return self._history.current

    def set_damper(self, damper: Damper, label: str = "edit model",
                   merge_key: str | None = None) -> None:
        """Replace the model; one undo step (edits with the same ``merge_key`` merge)."""
        if damper == self.damper:
            return
        self._history.push(damper, label, merge_key)
        self._model_changed()

    def end_gesture(self) -> None:
        """Close a merged edit (mouse released, editing finished)."""
        self._history.end_gesture()

    def _model_changed(self) -> None:
        self._fit_setup = self._fit_setup.synced(self.damper)
        self._set_dirty(True)
        self.model_changed.emit()
        self.fit_setup_changed.emit()

    @property
    def can_undo(self) -> bool:
        return self._history.can_undo

    @property
    def can_redo(self) -> bool:
        return self._history.can_redo

    @property
    def undo_label(self) -> str:
        return self._history.undo_label

    @property
    def redo_label(self) -> str:
        return self._history.redo_label

    def undo(self) -> None:
        if self._history.can_undo:
            self._history.undo()
            self._model_changed()

    def redo(self) -> None:
        if self._history.can_redo:
            self._history.redo()
            self._model_changed()

    # --- span (On the line) ---------------------------------------------------------
    @property
    def span(self) -> SpanState:
        """The conductor library; the bundled one (not saved) until it is first changed."""
        if self._span is None:
            if self._span_default is None:
                self._span_default = SpanState.bundled()
            return self._span_default
        return self._span

    def set_span(self, state: SpanState) -> None:
        if state != self.span or self._span is None:
            self._span = state
            self._set_dirty(True)
            self.span_changed.emit()

    # --- recordings -------------------------------------------------------------
    @property
    def recordings(self) -> tuple[RecordingEntry, ...]:
        return tuple(self._recordings)

    @property
    def recording_labels(self) -> tuple[str, ...]:
        from sbcore.fitting.problem import recording_labels

        return recording_labels([r.recording for r in self._recordings])

    def add_recording(self, path: str | os.PathLike[str]) -> RecordingEntry:
        """Read and add a recording; raises :class:`InputError` and leaves the project as is."""
        entry = RecordingEntry.read(path, self.damper)
        self._recordings.append(entry)
        self._set_dirty(True)
        self.recordings_changed.emit()
        return entry

    def add_recordings(self, paths: Sequence[str | os.PathLike[str]]) -> list[InputError]:
        """Add several; returns the problems of the files that could not be read."""
        problems: list[InputError] = []
        added = False
        for p in paths:
            try:
                entry = RecordingEntry.read(p, self.damper)
            except InputError as err:
                problems.append(err)
                continue
            self._recordings.append(entry)
            added = True
        if added:
            self._set_dirty(True)
            self.recordings_changed.emit()
        return problems

    @property
    def missing_recordings(self) -> tuple[MissingRecording, ...]:
        """Recordings of the project file that could not be read (kept, see the class)."""
        return tuple(self._missing)

    def locate_missing(self, index: int, path: str | os.PathLike[str]) -> RecordingEntry:
        """Replace missing recording ``index`` by the file at ``path``.

        Raises :class:`InputError` (and keeps it missing) when ``path`` cannot be read.
        """
        entry = self.add_recording(path)
        del self._missing[index]
        return entry

    def remove_missing(self, index: int) -> None:
        """Drop missing recording ``index`` from the project (the user chose to)."""
        del self._missing[index]
        self._set_dirty(True)
        self.recordings_changed.emit()

    @property
    def hidden_recordings(self) -> frozenset[str]:
        """Paths of the recordings hidden in every plot (a view choice, not saved)."""
        return frozenset(self._hidden)

    def set_recording_shown(self, path: str, shown: bool) -> None:
        if shown == (path not in self._hidden):
            return
        (self._hidden.discard if shown else self._hidden.add)(path)
        self.visibility_changed.emit()

    def remove_recording(self, index: int) -> None:
        del self._recordings[index]
        self._set_dirty(True)
        self.recordings_changed.emit()

    # --- fit ----------------------------------------------------------------------
    @property
    def fit_setup(self) -> FitSetup:
        return self._fit_setup

    def set_fit_setup(self, setup: FitSetup) -> None:
        if setup != self._fit_setup:
            self._fit_setup = setup
            self._set_dirty(True)
            self.fit_setup_changed.emit()

    @property
    def fits(self) -> tuple[FitRecord, ...]:
        return tuple(self._fits)

    @property
    def latest_fit(self) -> FitRecord | None:
        return self._fits[-1] if self._fits else None

    def add_fit(self, record: FitRecord) -> None:
        self._fits.append(record)
        self._set_dirty(True)
        self.fits_changed.emit()

    def fit_merge_plan(self, record: FitRecord) -> MergePlan:
        """How applying ``record`` changes the model as it is now (three-way merge against
        the model the fit started from; see :mod:`sbgui.components.merge`)."""
        start = record.start_model if record.start_model is not None else self.damper
        return plan_fit_merge(start, self.damper, record.parameters)

    def apply_fit(self, record: FitRecord, choices: Mapping[str, float] | None = None
                  ) -> None:
        """Merge the fitted parameters into the current model (undoable).

        Edits made while the fit ran stay; a parameter both fitted and edited, and a
        per-recording parameter, take the value in ``choices`` (else they keep the
        model's value).
        """
        self.apply_plan(self.fit_merge_plan(record), choices, "apply fit")

    def apply_plan(self, plan: MergePlan, choices: Mapping[str, float] | None, label: str,
                   *, take_nonlinear: bool = True) -> None:
        self.set_damper(plan.apply(self.damper, choices, take_nonlinear=take_nonlinear), label)
        self.set_preview(None)

    @property
    def preview(self) -> Damper | None:
        """A transient model shown next to the project's (the fit's best so far)."""
        return self._preview

    def set_preview(self, damper: Damper | None, label: str = "fit (best so far)") -> None:
        """Show ``damper`` next to the model, named ``label`` in the legends."""
        self._preview = damper
        self.preview_label = label
        self.preview_changed.emit()

    # --- diagnosis ----------------------------------------------------------------
    @property
    def diagnosis(self) -> DiagnosisView | None:
        return self._diagnosis

    def set_diagnosis(self, view: DiagnosisView | None) -> None:
        self._diagnosis = view
        self._set_dirty(True)
        self.diagnosis_changed.emit()

    def diagnosis_merge_plan(self, steps: int | None = None) -> MergePlan:
        """How applying the diagnosis' model (its first ``steps`` steps; None: all of
        them) changes the model as it is now."""
        view = self._diagnosis
        if view is None or view.best_model is None:
            raise InputError("the diagnosis has no extended model to apply", field="verdict")
        proposed = view.best_model if steps is None or steps >= len(view.steps) \
            else view.model_after(steps)
        if proposed is None:
            raise InputError("tick at least the first step to apply", field="steps")
        start = view.start_model if view.start_model is not None else self.damper
        return plan_model_merge(start, self.damper, proposed)

    def apply_diagnosis(self, choices: Mapping[str, float] | None = None, *,
                        take_nonlinear: bool = True) -> None:
        """Merge the physics the diagnosis found into the current model (undoable)."""
        view = self._diagnosis
        plan = self.diagnosis_merge_plan()
        self.apply_plan(plan, choices, f"apply {view.verdict}", take_nonlinear=take_nonlinear)

    # --- file ---------------------------------------------------------------------
    @property
    def path(self) -> str | None:
        return self._path

    @property
    def dirty(self) -> bool:
        return self._dirty

    def _set_dirty(self, dirty: bool) -> None:
        if dirty != self._dirty:
            self._dirty = dirty
            self.dirty_changed.emit()

    def adopt_path(self, path: str | None) -> None:
        """Take ``path`` as the file name and mark modified (a recovered copy)."""
        self._path = path
        self.path_changed.emit()
        self._set_dirty(True)

    def forget_path(self) -> None:
        """No file name any more (a template): the next Save asks for one."""
        self._path = None
        self.path_changed.emit()

    def mark_clean(self) -> None:
        """The project equals its file (just opened or built)."""
        self._set_dirty(False)

    @property
    def title(self) -> str:
        name = Path(self._path).name if self._path else "untitled"
        return f"{name}{' *' if self._dirty else ''} — {self.damper.name}"

    def to_dict(self, relative_to: str | os.PathLike[str] | None = None) -> dict[str, Any]:
        base = None if relative_to is None else Path(relative_to).resolve()

        def ref(path: str) -> str:
            p = Path(path)
            if base is not None:
                try:
                    return p.resolve().relative_to(base).as_posix()
                except ValueError:
                    pass
            return str(p)

        return {
            "format": PROJECT_FORMAT,
            "model": damper_to_dict(self.damper),
            "recordings": [{"path": ref(r.path)} for r in self._recordings]
            + [{"path": ref(m.path)} for m in self._missing],
            "fit_setup": self._fit_setup.to_dict(),
            "fits": [f.to_dict() for f in self._fits],
            "diagnosis": None if self._diagnosis is None else self._diagnosis.to_report(),
            **({} if self._span is None else {"span": self._span.to_dict()}),
        }

    def write(self, path: str | os.PathLike[str]) -> None:
        """Write the project file atomically, without changing :attr:`path` (autosave)."""
        p = Path(path)
        data = self.to_dict(relative_to=p.parent)
        write_json_atomic(p, _finite(data))

    def save(self, path: str | os.PathLike[str] | None = None) -> None:
        """Save (to ``path`` or the current path) and mark clean."""
        target = path if path is not None else self._path
        if target is None:
            raise ProjectError("the project has no file name yet", field="path")
        self.write(target)
        if str(target) != self._path:
            self._path = str(target)
            self.path_changed.emit()
        self._set_dirty(False)

    @classmethod
    def from_dict(cls, data: Any, source: str | None = None,
                  base_dir: str | os.PathLike[str] | None = None
                  ) -> tuple[Project, list[InputError]]:
        """A project from its JSON; also the problems of recordings that did not load.

        A recording that cannot be read stays in the project as missing
        (:attr:`missing_recordings`), so the next Save keeps its path.

        Raises
        ------
        ProjectError
            For anything else that is wrong, naming the file and the field.
        """
        rd = JsonReader(source, ProjectError)
        data = rd.obj(data, "")
        fmt = rd.get(data, "format", "", None)
        if fmt != PROJECT_FORMAT:
            raise rd.fail("format", f"unknown format {fmt!r}, expected {PROJECT_FORMAT!r}")
        damper = model_from_json(rd, rd.get(data, "model", ""), "model")
        base = Path(base_dir) if base_dir is not None else Path.cwd()
        paths = []
        for i, raw in enumerate(rd.array(rd.get(data, "recordings", "", []), "recordings",
                                         max_length=MAX_RECORDINGS)):
            r = rd.obj(raw, f"recordings[{i}]")
            text = rd.string(r, "path", f"recordings[{i}]")
            if not text or "\x00" in text:
                raise rd.fail(f"recordings[{i}].path", "must be a file name")
            p = Path(text)
            paths.append(p if p.is_absolute() else base / p)
        setup = FitSetup.from_dict(rd.get(data, "fit_setup", "", None) or {}, damper, rd)
        fits = [FitRecord.from_dict(f, reader=rd, field=f"fits[{i}]")
                for i, f in enumerate(rd.array(rd.get(data, "fits", "", None) or [], "fits"))]
        raw_diagnosis = rd.get(data, "diagnosis", "", None)
        diagnosis = None if raw_diagnosis is None else DiagnosisView.from_report(
            raw_diagnosis, reader=rd, field="diagnosis")
        span = None
        if rd.get(data, "span", "", None) is not None:
            try:
                span = SpanState.from_dict(data["span"], source)
            except ProjectError:
                raise
            except InputError as err:  # the conductor library's own error: one type here
                raise ProjectError(err.message, file=source, line=err.line,
                                   field=err.field or "span") from None
        project = cls(damper)
        project._span = span
        problems: list[InputError] = []
        for p in paths:
            try:
                project._recordings.append(RecordingEntry.read(p, damper))
            except InputError as err:
                problems.append(err)
                project._missing.append(MissingRecording(str(p), err))
        project._fit_setup = setup
        project._fits = fits
        project._diagnosis = diagnosis
        project.mark_clean()
        return project, problems

    @classmethod
    def open(cls, path: str | os.PathLike[str]) -> tuple[Project, list[InputError]]:
        """Read a ``.sbproj`` file; also the problems of recordings that did not load.

        Raises
        ------
        ProjectError
            Whatever is wrong with the file (unreadable, not UTF-8, not JSON, nested too
            deep, too large, a wrong type or a missing key), naming file, line and field.
        """
        p = Path(path)
        try:
            if p.is_dir() or (p.exists() and not p.is_file()):
                raise ProjectError("not a regular file", file=str(p))
            if p.stat().st_size > MAX_PROJECT_BYTES:
                raise ProjectError(f"file too large ({p.stat().st_size} bytes; at most "
                                   f"{MAX_PROJECT_BYTES})", file=str(p))
            raw = p.read_bytes()
        except OSError as err:
            raise ProjectError(f"cannot read: {err.strerror or err}", file=str(p)) from None
        data = parse_json_text(raw, str(p), ProjectError)
        project, problems = cls.from_dict(data, source=str(p), base_dir=p.parent)
        project._path = str(p)
        return project, problems

    @classmethod
    def from_model_file(cls, path: str | os.PathLike[str]) -> Project:
        """A new project around a ``sbcore-damper/1`` model file."""
        return cls(load_damper(path))


def _finite(value: Any) -> Any:
    """JSON-safe copy: non-finite floats become ``None``."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    return value
