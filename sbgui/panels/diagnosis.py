"""The diagnosis page: run on a worker; verdict and headline, the model-building ladder
(each adopted effect with its parameters, error before -> after, tickable), ranked
candidates per step (the winner highlighted), what is still unexplained (shaded on the
plots), the statistics in a details box, before / after curves, and "Apply to model"
(the whole ladder, or the steps ticked).

A best model with nonlinear elements depends on each recording's excitation level: its
"after" curves are :func:`sbcore.prediction.predict` at every recording, solved on a worker
(:class:`sbgui.workers.PredictionRunner`) and drawn dashed in the recording's colour.

It shows a :class:`sbgui.components.results.DiagnosisView`, built from the engine's
result (``sbcore.diagnosis``) or from a saved ``sbcore-diagnosis/1`` or ``/2`` report.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtGui import QBrush, QColor, QFont
from PySide6.QtWidgets import (
    QAbstractItemView,
    QFileDialog,
    QFrame,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QProgressBar,
    QPushButton,
    QScrollArea,
    QSizePolicy,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QTextEdit,
    QVBoxLayout,
    QWidget,
)
from superqt.utils import GeneratorWorker

from sbcore.errors import InputError
from sbcore.fitting.problem import FORCE

from ..components.curves import frequency_grid, model_curves
from ..components.eta import progress_text
from ..components.json_reader import read_json_object
from ..components.results import DIAGNOSIS_FORMATS, DiagnosisView
from ..project import Project, ProjectError
from ..workers import DiagnosisJob, DiagnosisUpdate, PredictionRunner, start
from .plot_interaction import RecordingVisibility, SnapCursor
from .plots import (
    TEXT_COLOR,
    frequency_axes,
    nonlinear_pen,
    recording_color,
    side_legend,
    style_plot,
)
from .status_line import StatusLine

__all__ = ["DiagnosisPanel"]

#: shading of a region the final model still misses
UNEXPLAINED_BRUSH = (255, 152, 0, 60)
WINNER_BRUSH = QColor("#c8e6c9")


def _measured(recording: Any, channel: str) -> np.ndarray | None:
    """A recording's transmissibility of sensor ``channel``, or its clamp force per base
    acceleration for ``"force"``; None when the recording lacks the channel."""
    if channel == FORCE:
        return None if recording.force is None else recording.force_per_base_acceleration()
    if channel in recording.channel_names:
        return np.asarray(recording.transmissibility(channel))
    return None


def _modelled(curves: Any, channel: str) -> np.ndarray:
    """A model's curve of ``channel`` (sensor transmissibility or force per base
    acceleration)."""
    if channel == FORCE:
        return np.asarray(curves.force_per_base_acc)
    return np.asarray(curves.transmissibility[channel])


def _value(v: object, se: float | None = None) -> str:
    if isinstance(v, float):
        text = f"{v:.4g}"
        if se is not None and math.isfinite(se):
            text += f" ± {se:.2g}"
        return text
    return str(v)


def _caption(text: str) -> QLabel:
    """A section caption that wraps (the column is only as wide as the splitter gives)."""
    label = QLabel(text)
    label.setWordWrap(True)
    return label


class DiagnosisPanel(QWidget):
    """Verdict, candidates, explanation and before/after curves."""

    def __init__(self, project: Project, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._project = project
        self._job: DiagnosisJob | None = None
        self._started = 0.0
        self._cancelling = False
        self._worker: GeneratorWorker | None = None
        self.run_button = QPushButton("Run diagnosis")
        self.run_button.setObjectName("run_diagnosis")
        self.run_button.clicked.connect(self.run)
        self.run_button.setToolTip("Fit the model to all recordings, locate where they "
                                   "disagree and try the missing physics (Ctrl+Enter)")
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setEnabled(False)
        self.cancel_button.clicked.connect(self.cancel)
        self.cancel_button.setToolTip("Stop the diagnosis (Esc)")
        self.load_button = QPushButton("Load report…")
        self.load_button.clicked.connect(self._load_report)
        self.load_button.setToolTip("Show a saved sbcore-diagnosis report (sbcore diagnose)")
        self.apply_button = QPushButton("Apply to model")
        self.apply_button.setObjectName("apply_diagnosis")
        self.apply_button.clicked.connect(self._apply)
        self._label_apply(None)
        self.status = StatusLine("", lines=2)
        self.status.setObjectName("diagnosis_status")
        self.progress = QProgressBar()
        self.progress.setRange(0, 100)
        self.verdict = QLabel()
        self.verdict.setObjectName("diagnosis_verdict")
        self.verdict.setStyleSheet("font-size: 15pt; font-weight: bold;")
        self.verdict.setWordWrap(True)  # three effects' names do not fit on one line
        self.headline = QLabel()
        self.headline.setObjectName("diagnosis_headline")
        self.headline.setWordWrap(True)
        self.ladder = QTableWidget(0, 5)
        self.ladder.setObjectName("diagnosis_ladder")
        self.ladder.setHorizontalHeaderLabels(
            ("step: added", "parameters ± SE", "error before → after", "ΔBIC", ""))
        self.ladder.verticalHeader().setVisible(False)
        self.ladder.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.ladder.horizontalHeader().setSectionResizeMode(
            QHeaderView.ResizeMode.ResizeToContents)
        self.ladder.horizontalHeader().setStretchLastSection(True)
        self.ladder.itemChanged.connect(self._on_ladder_tick)
        self.unexplained = QLabel()
        self.unexplained.setObjectName("diagnosis_unexplained")
        self.unexplained.setWordWrap(True)
        self.unexplained.setStyleSheet("color: #e65100;")
        #: (sensor, region item) of the shaded unexplained regions on the plots
        self.unexplained_items: list[tuple[str, pg.LinearRegionItem]] = []
        self.candidates = QTableWidget(0, 5)
        self.candidates.setObjectName("diagnosis_candidates")
        self.candidates.setHorizontalHeaderLabels(("effect", "ΔBIC", "error", "parameters",
                                                   "step"))
        self.candidates.verticalHeader().setVisible(False)
        self.candidates.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.candidates.horizontalHeader().setSectionResizeMode(
            QHeaderView.ResizeMode.ResizeToContents)
        self.candidates.horizontalHeader().setStretchLastSection(True)
        self.explanation = QTextEdit()
        self.explanation.setReadOnly(True)
        self.before_after = pg.GraphicsLayoutWidget()
        self.before_after.setBackground("w")
        self.after_status = QLabel("")
        self.after_status.setObjectName("diagnosis_after_status")
        self.after_status.setWordWrap(True)
        self.after_status.setStyleSheet("color: #5d4037;")
        # a nonlinear best model: "after" per recording, harmonic balance on a worker
        self.after_runner = PredictionRunner(self)
        self.after_runner.updated.connect(self._apply_after)
        self.after_runner.state_changed.connect(self._show_after_state)
        #: (sensor, recording index) -> the empty curve the worker's prediction fills
        self.after_curves: dict[tuple[str, int], pg.PlotDataItem] = {}
        self._after_key: tuple[object, tuple[int, ...]] = (None, ())
        # the Plots page's cursor and show/hide: snap, readout, difference to a reference
        self.readout = QLabel("move the mouse over a plot: the cursor snaps to the nearest "
                              "point; click to fix a reference")
        self.readout.setObjectName("diagnosis_readout")
        self.readout.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.readout.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Preferred)
        self.readout.setMinimumWidth(120)
        self.readout.setWordWrap(True)
        #: sensor -> its before / after plot
        self.plots: dict[str, pg.PlotItem] = {}
        self.visibility = RecordingVisibility(project)
        self._after_items: set[int] = set()
        self.cursor = SnapCursor(self.readout, self._curve_name, lambda key: "")

        buttons = QHBoxLayout()
        for b in (self.run_button, self.cancel_button, self.load_button, self.apply_button):
            buttons.addWidget(b)
        buttons.addStretch(1)
        left = QWidget()
        lv = QVBoxLayout(left)
        lv.addLayout(buttons)
        lv.addWidget(self.progress)
        lv.addWidget(self.status)
        lv.addWidget(self.verdict)
        lv.addWidget(self.headline)
        lv.addWidget(_caption("Model building, step by step (tick the steps to apply)"))
        lv.addWidget(self.ladder, 1)
        lv.addWidget(self.unexplained)
        lv.addWidget(_caption("Candidates per step, by ΔBIC (< 0: better than the model "
                              "before that step; the adopted one highlighted)"))
        lv.addWidget(self.candidates, 2)
        lv.addWidget(_caption("Details: statistics and reasoning"))
        lv.addWidget(self.explanation, 1)
        # the wrapped headline and unexplained texts keep their full height: the column
        # scrolls instead of squeezing them under the tables (a 3-step demo overlapped)
        for table, rows in ((self.ladder, 4), (self.candidates, 6)):
            table.setMinimumHeight(table.horizontalHeader().sizeHint().height()
                                   + rows * table.verticalHeader().defaultSectionSize() + 6)
        self.explanation.setMinimumHeight(110)
        column = QScrollArea()
        column.setObjectName("diagnosis_column")
        column.setWidget(left)
        column.setWidgetResizable(True)
        column.setFrameShape(QFrame.Shape.NoFrame)
        # as wide as the splitter gives it: the texts wrap, the tables scroll sideways
        column.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        split = QSplitter(Qt.Orientation.Horizontal)
        split.addWidget(column)
        right = QWidget()
        rv = QVBoxLayout(right)
        rv.setContentsMargins(0, 0, 0, 0)
        rv.addWidget(self.after_status)
        rv.addWidget(self.readout)
        rv.addWidget(self.before_after, 1)
        split.addWidget(right)
        split.setSizes([520, 800])
        layout = QVBoxLayout(self)
        layout.addWidget(split)
        project.diagnosis_changed.connect(self.refresh)
        project.recordings_changed.connect(self.refresh)
        project.visibility_changed.connect(self.visibility.apply)
        self.refresh()

    # --- view ---------------------------------------------------------------------
    def refresh(self) -> None:
        view = self._project.diagnosis
        self.apply_button.setEnabled(view is not None and view.best_model is not None)
        self._label_apply(view)
        if view is None:
            self.verdict.setText("No diagnosis yet")
            self.headline.setText("")
            self.unexplained.setText("")
            self.ladder.setRowCount(0)
            self.candidates.setRowCount(0)
            self.explanation.setPlainText(
                "Run the diagnosis to fit the model to all recordings, locate where they "
                "disagree, and try the physics the model leaves out (friction, cubic "
                "stiffness, damping law, sensor mass, clamp compliance, missing arm), "
                "step by step until the model explains the recordings.")
        else:
            self._show(view)
        self._draw_curves(view)

    def _label_apply(self, view: DiagnosisView | None) -> None:
        # with no effect adopted, Apply adds no physics: it takes the refitted values
        if view is not None and not view.steps:
            self.apply_button.setText("Apply refitted values")
            self.apply_button.setToolTip("No physics was found to add: merge the baseline "
                                         "model's refitted values into the model; undoable")
        else:
            self.apply_button.setText("Apply to model")
            self.apply_button.setToolTip("Merge the ticked steps' physics into the model as "
                                         "it is now (a conflict asks); undoable")

    def _show(self, view: DiagnosisView) -> None:
        if view.verdict == "none":
            text = "Verdict: the model explains the recordings"
        elif view.verdict == "unexplained":
            text = "Verdict: unexplained — the model misses the data, no catalogue effect fits"
        else:
            names = ", ".join(e.effect.replace("_", " ") for e in view.steps) or \
                view.verdict.replace("_", " ")
            text = f"Verdict: {names}"
        self.verdict.setText(text)
        self.headline.setText(view.headline)
        self._fill_ladder(view)
        order = sorted(range(len(view.candidates)),
                       key=lambda i: (view.candidates[i].step, view.candidates[i].delta_bic))
        adopted = {(k + 1, e.effect) for k, e in enumerate(view.steps)}
        winners: set[int] = set()
        for step in {c.step for c in view.candidates}:
            mine = [i for i in order if view.candidates[i].step == step
                    and (step, view.candidates[i].effect) in adopted]
            winners.update(mine[:1])
        self.candidates.setRowCount(len(order))
        bold = QFont()
        bold.setBold(True)
        for row, i in enumerate(order):
            c = view.candidates[i]
            params = ", ".join(f"{k} = {_value(v)}" for k, v in c.parameters.items())
            cells = (c.effect, f"{c.delta_bic:.1f}",
                     f"{c.error:.4g}" if math.isfinite(c.error) else "—", params, str(c.step))
            for col, text in enumerate(cells):
                item = QTableWidgetItem(text)
                if i in winners:
                    item.setBackground(QBrush(WINNER_BRUSH))
                    item.setFont(bold)
                self.candidates.setItem(row, col, item)
        if view.unexplained:
            self.unexplained.setText("Still unexplained (shaded on the plots):\n" + "\n".join(
                f"• {u.description}" for u in view.unexplained[:6]))
        else:
            self.unexplained.setText("")
        bands = "\n".join(f"• {m.dataset} {m.channel}: {m.f_low_hz:g}–{m.f_high_hz:g} Hz — "
                          f"{m.description}" for m in view.mismatch)
        self.explanation.setPlainText(view.explanation + ("\n\nWhere the model as it was "
                                                          "disagreed:\n" + bands
                                                          if bands else ""))

    def _fill_ladder(self, view: DiagnosisView) -> None:
        self.ladder.blockSignals(True)
        self.ladder.setRowCount(len(view.steps))
        for k, e in enumerate(view.steps):
            params = ", ".join(f"{name} = {_value(v, e.standard_errors.get(name))}"
                               for name, v in e.parameters.items())
            err = (f"{100 * e.error_before:.1f} % → {100 * e.error_after:.1f} %"
                   if math.isfinite(e.error_before) and math.isfinite(e.error_after) else "—")
            first = QTableWidgetItem(f"{k + 1}: {e.effect.replace('_', ' ')}")
            first.setFlags(first.flags() | Qt.ItemFlag.ItemIsUserCheckable)
            first.setCheckState(Qt.CheckState.Checked)
            self.ladder.setItem(k, 0, first)
            for col, text in enumerate((params, err, f"{e.delta_bic:.1f}", ""), start=1):
                self.ladder.setItem(k, col, QTableWidgetItem(text))
        self.ladder.blockSignals(False)

    def ticked_steps(self) -> int:
        """Leading steps of the ladder that are ticked (a step builds on the ones before)."""
        n = 0
        for k in range(self.ladder.rowCount()):
            item = self.ladder.item(k, 0)
            if item is None or item.checkState() != Qt.CheckState.Checked:
                break
            n += 1
        return n

    def _on_ladder_tick(self, item: QTableWidgetItem) -> None:
        """Ticking a step ticks the ones before it; unticking unticks the ones after."""
        if item.column() != 0:
            return
        row = item.row()
        on = item.checkState() == Qt.CheckState.Checked
        self.ladder.blockSignals(True)
        for k in range(self.ladder.rowCount()):
            other = self.ladder.item(k, 0)
            if other is None:
                continue
            if on and k < row:
                other.setCheckState(Qt.CheckState.Checked)
            if not on and k > row:
                other.setCheckState(Qt.CheckState.Unchecked)
        self.ladder.blockSignals(False)
        view = self._project.diagnosis
        n = self.ticked_steps()
        self.apply_button.setEnabled(view is not None and n > 0
                                     and view.model_after(n) is not None)

    def _draw_curves(self, view: DiagnosisView | None) -> None:
        self.before_after.clear()
        self.after_curves = {}
        self.unexplained_items = []
        self.plots = {}
        self.visibility.clear()
        self._after_items = set()
        labels = self._project.recording_labels
        project = self._project
        before = project.damper
        after = None if view is None else view.best_model
        per_recording = after is not None and bool(after.nonlinear) and bool(project.recordings)
        grid = frequency_grid(before, [r.frequency_range_hz for r in project.recordings])
        b = model_curves(before, grid)
        a = None if after is None or per_recording else model_curves(after, grid)
        has_force = any(e.recording.force is not None for e in project.recordings)
        channels = list(before.sensor_names) + ([FORCE] if has_force else [])
        for col, name in enumerate(channels):
            plot = self.before_after.addPlot(row=col, col=0, axisItems=frequency_axes())
            if name == FORCE:
                style_plot(plot, "clamp force: |F / a_reference| [kg], before / after")
                plot.setLabel("left", "|F / a|", color=TEXT_COLOR)
            else:
                style_plot(plot, f"{name}: |T| = |a_{name} / a_reference|, before / after")
                plot.setLabel("left", "|T|", color=TEXT_COLOR)
            plot.setLogMode(x=True, y=True)
            plot.showGrid(x=True, y=True, alpha=0.25)
            plot.setLabel("bottom", "frequency", units="Hz", color=TEXT_COLOR)
            self.plots[name] = plot
            self._shade_unexplained(plot, name, () if view is None else view.unexplained)
            for k, e in enumerate(project.recordings):
                measured = _measured(e.recording, name)
                if measured is not None:
                    self.visibility.own(k, plot.plot(
                        e.recording.frequency_hz, np.abs(measured),
                        pen=None, symbol="o", symbolSize=4, symbolPen=None,
                        symbolBrush=recording_color(k), name=labels[k]))
            plot.plot(grid, np.abs(_modelled(b, name)), pen=pg.mkPen("k", width=2),
                      name="before (current model)")
            if per_recording:
                label: str | None = "after, at each recording's level"
                for k, e in enumerate(project.recordings):
                    if _measured(e.recording, name) is not None:
                        item = plot.plot([], [], pen=nonlinear_pen(k), name=label)
                        self.after_curves[(name, k)] = self.visibility.own(k, item)
                        self._after_items.add(id(item))
                        label = None  # one legend entry
            elif a is not None and (name == FORCE or name in a.transmissibility):
                # a nonlinear best model without recordings to solve it at: its linear part
                label = "after: linear part (no recording)" \
                    if after.nonlinear else "after (with found physics)"
                plot.plot(grid, np.abs(_modelled(a, name)),
                          pen=pg.mkPen("#2e7d32", width=2), name=label)
        if self.plots:  # one legend, right of the plots (it hides no data), as on Plots
            legend = side_legend(self.before_after, next(iter(self.plots.values())), 1)
            # a click on a recording's entry hides (shows) it in every plot of every page
            self.visibility.follow_legend(legend, lambda i: id(i) not in self._after_items)
        self.cursor.attach(self.plots, (self.before_after,))
        recordings = [e.recording for e in project.recordings]
        key = (after if per_recording else None, tuple(id(r) for r in recordings))
        if key != self._after_key:  # another model or recordings: drop the old results
            self._after_key = key
            self.after_runner.request(key[0], recordings)
            self.after_runner.results = {}
        self._apply_after()  # results already there (same model and recordings)
        self._show_after_state()

    def _shade_unexplained(self, plot: pg.PlotItem, channel: str,
                           regions: Sequence[Any]) -> None:
        """Shade on ``plot`` (the plot of ``channel``) the unexplained regions of that
        channel, each with its words as tooltip."""
        for u in regions:
            if u.channel != channel or not (u.f_low_hz > 0 and u.f_high_hz > 0):
                continue
            region = pg.LinearRegionItem(
                values=(math.log10(u.f_low_hz), math.log10(max(u.f_high_hz,
                                                               1.0001 * u.f_low_hz))),
                movable=False, brush=UNEXPLAINED_BRUSH, pen=pg.mkPen(None))
            region.setToolTip(u.description)
            region.setZValue(-10)
            plot.addItem(region, ignoreBounds=True)  # it does not stretch the axes
            self.unexplained_items.append((channel, region))

    def _curve_name(self, item: pg.PlotDataItem) -> str:
        """The name the cursor reads ``item`` out by: a recording, "before", "after"."""
        k = self.visibility.recording_of(item)
        labels = self._project.recording_labels
        label = labels[k] if k is not None and k < len(labels) else "?"
        if id(item) in self._after_items:
            return f"after, at {label}"
        return item.name() or label

    def _apply_after(self) -> None:
        """Fill the per-recording "after" curves with the predictions that have arrived."""
        for k, r in self.after_runner.results.items():
            c = r.curves
            series = dict(c.transmissibility)
            if c.force_per_base_acc is not None:
                series[FORCE] = c.force_per_base_acc
            for name, t in series.items():
                item = self.after_curves.get((name, k))
                if item is not None:
                    item.setData(c.frequency_hz, np.abs(t), connect="finite")  # gaps: NaN
        self._show_after_state()

    def _show_after_state(self) -> None:
        runner = self.after_runner
        if runner.damper is None:
            text = ""
        elif runner.busy:
            text = (f"computing the 'after' curves at each recording's level… "
                    f"{len(runner.results)}/{runner.total} recordings")
        elif runner.error:
            text = f"'after' curves failed: {runner.error}"
        else:
            failed = runner.failed_steps
            text = "after: nonlinear model, harmonic balance at each recording's level"
            if failed:
                text += f"; {failed} step{'s' if failed > 1 else ''} did not converge (gaps)"
        self.after_status.setText(text)

    # --- actions ------------------------------------------------------------------
    def run(self) -> None:
        if self._worker is not None:
            return
        project = self._project
        try:
            job = DiagnosisJob(project.damper, [e.recording for e in project.recordings],
                               project.fit_setup.settings.seed)
        except InputError as err:
            self.status.setText(str(err))
            window = self.window()
            if hasattr(window, "show_errors"):
                window.show_errors("Cannot start the diagnosis", [err])
            return
        self._job = job
        self.run_button.setEnabled(False)
        self.cancel_button.setEnabled(True)
        self.status.setText("diagnosing…")
        self._started = time.monotonic()
        self._cancelling = False
        self.progress.setValue(0)
        self._worker = start(job, yielded=self._on_update, returned=self._on_done,
                             errored=self._on_error, finished=self._on_finished)

    @property
    def running(self) -> bool:
        return self._worker is not None

    def _on_update(self, update: DiagnosisUpdate) -> None:
        self.progress.setValue(int(round(100 * update.fraction)))
        if self._cancelling:
            return
        elapsed = time.monotonic() - self._started
        self.status.setText(f"diagnosing: {update.message or update.stage} — "
                            f"{progress_text(elapsed, update.fraction, 1.0)}")

    def _on_done(self, view: DiagnosisView | None) -> None:
        if view is None:
            self.status.setText("cancelled")
            return
        self.progress.setValue(100)
        self._project.set_diagnosis(view)

    def cancel(self) -> None:
        """Stop the running diagnosis; with none running (the window closes), the worker
        of the per-recording "after" curves."""
        if self._job is not None:
            self._job.cancel()
            self._cancelling = True
            self.status.setText("diagnosing: cancelling…")
        else:
            self.after_runner.cancel()

    def shutdown(self) -> None:
        """The window closes: stop the diagnosis and the "after" curves' worker."""
        if self._job is not None:
            self._job.cancel()
        self.after_runner.cancel()

    def _on_error(self, err: Exception) -> None:
        if isinstance(err, InputError):
            self.status.setText(f"diagnosis failed: {err}")
            return
        raise err

    def _on_finished(self) -> None:
        self._worker = None
        self._job = None
        self.run_button.setEnabled(True)
        self.cancel_button.setEnabled(False)
        if self.status.text().startswith("diagnosing"):
            self.status.setText("finished" if self._project.diagnosis is not None else "")

    def _apply(self) -> None:
        """Merge the found physics into the model as it is now (asks about conflicts)."""
        from .merge_dialog import MergeDialog

        view = self._project.diagnosis
        n = self.ticked_steps()
        try:
            plan = self._project.diagnosis_merge_plan(n)
        except InputError as err:
            self.status.setText(str(err))
            return
        if view is None or n >= len(view.steps):
            label = f"apply {view.verdict if view is not None else 'diagnosis'}"
        else:
            label = (f"apply diagnosis steps 1-{n} "
                     f"({', '.join(e.effect for e in view.steps[:n])})")
        if not plan.needs_questions:
            self._project.apply_plan(plan, {}, label)
            return
        self.merge_dialog = MergeDialog(
            plan, "Apply the diagnosis",
            lambda choices, nl: self._project.apply_plan(plan, choices, label,
                                                         take_nonlinear=nl), self)
        self.merge_dialog.open()

    def _load_report(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Diagnosis report", "",
                                              "Diagnosis reports (*.json)")
        if path:
            self.load_report(path)

    def load_report(self, path: str) -> None:
        """Show a ``sbcore-diagnosis/1`` or ``/2`` report file (e.g. from ``sbcore diagnose``)."""
        try:
            # the one safe reader: special files, size, encoding, nesting, huge integers
            data = read_json_object(path, error=ProjectError)
            if data.get("format") not in DIAGNOSIS_FORMATS:
                raise ProjectError(f"unknown format {data.get('format')!r}", file=path,
                                   field="format")
            view = DiagnosisView.from_report(data, source=path)
        except (KeyError, TypeError) as err:
            self._report_refused(ProjectError(f"missing or bad entry {err}", file=path))
            return
        except InputError as err:
            self._report_refused(err)
            return
        self._project.set_diagnosis(view)

    def _report_refused(self, err: InputError) -> None:
        """Say why a report cannot be shown, on the page and in a dialog; nothing changes."""
        self.status.setText(str(err))
        window = self.window()
        if hasattr(window, "show_errors"):
            window.show_errors("Cannot load the diagnosis report", [err])
