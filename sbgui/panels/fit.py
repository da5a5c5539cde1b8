"""The fit page: parameter table, GA settings, Start / Cancel, live progress, results.

The fit runs on a worker thread (:mod:`sbgui.workers`); each generation's update is
kept and drawn by a timer (throttled), so the window stays responsive whatever the
engine's pace.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import pyqtgraph as pg
from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import (
    QAbstractItemView,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QProgressBar,
    QPushButton,
    QSpinBox,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)
from superqt.utils import GeneratorWorker

from sbcore.errors import InputError

from ..components.decimal_input import parse_decimal
from ..components.eta import format_duration, progress_text
from ..components.fit_setup import FitParameterRow, GASettings
from ..components.provenance import unit_of
from ..components.results import FitRecord
from ..project import Project
from ..workers import FitJob, FitUpdate, start
from .number_field import decimal_point
from .plots import TEXT_COLOR, ResponsePlots, style_plot
from .status_line import StatusLine

__all__ = ["FitPanel", "PARAMETER_COLUMNS"]

PARAMETER_COLUMNS = ("parameter", "value", "lower", "upper", "free", "per recording")
RESULT_COLUMNS = ("parameter", "unit", "value", "± standard error")
DRAW_INTERVAL_MS = 150
PREVIEW_INTERVAL_MS = 600
#: the convergence plot is redrawn at most this often [ms]: a redraw of its log axes costs
#: 20 ms of the GUI thread, too much for every 150 ms status update
CONVERGENCE_INTERVAL_MS = 1000


class FitPanel(QWidget):
    """Fit set-up and a live view of a running fit."""

    def __init__(self, project: Project, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._project = project
        self._job: FitJob | None = None
        self._finished_record: FitRecord | None = None
        self._cancelling = False
        self._started = 0.0
        self._worker: GeneratorWorker | None = None
        self._latest: FitUpdate | None = None
        self._history: list[tuple[int, float]] = []
        self._convergence_drawn = (0, -math.inf)  # points drawn, when [s, monotonic]
        self._filling = False
        self.updates_received = 0
        self.redraws = 0

        self.table = QTableWidget(0, len(PARAMETER_COLUMNS))
        self.table.setObjectName("fit_parameters")
        self.table.setHorizontalHeaderLabels(PARAMETER_COLUMNS)
        self.table.verticalHeader().setVisible(False)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        self.table.itemChanged.connect(self._on_item)

        self.population = QSpinBox()
        self.population.setRange(4, 2000)
        self.generations = QSpinBox()
        self.generations.setRange(1, 10000)
        self.seed = QSpinBox()
        self.seed.setRange(0, 2**31 - 1)
        self.patience = QSpinBox()
        self.patience.setRange(1, 10000)
        self.patience.setToolTip("generations without improvement before the search stops")
        self.population.setToolTip("individuals per generation of the genetic algorithm")
        self.generations.setToolTip("most generations of the genetic algorithm")
        self.seed.setToolTip("random seed: the same seed reproduces the fit")
        for box in (self.population, self.generations, self.seed, self.patience):
            box.setKeyboardTracking(False)
            box.valueChanged.connect(self._on_settings)
        settings = QGroupBox("Genetic algorithm")
        form = QFormLayout(settings)
        form.addRow("Population", self.population)
        form.addRow("Generations", self.generations)
        form.addRow("Random seed", self.seed)
        form.addRow("Patience", self.patience)

        self.start_button = QPushButton("Start fit")
        self.start_button.setObjectName("start_fit")
        self.start_button.clicked.connect(self.start_fit)
        self.start_button.setToolTip("Fit the ticked parameters to the recordings (Ctrl+Enter)")
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setObjectName("cancel_fit")
        self.cancel_button.setEnabled(False)
        self.cancel_button.clicked.connect(self.cancel)
        self.cancel_button.setToolTip("Stop the fit within a second; the best parameters so "
                                      "far are kept (Esc)")
        self.progress = QProgressBar()
        self.progress.setObjectName("fit_progress")
        self.status = StatusLine("ready", lines=2)
        self.status.setObjectName("fit_status")
        self.model_kind = QLabel()
        self.model_kind.setObjectName("fit_model_kind")
        self.model_kind.setWordWrap(True)
        buttons = QHBoxLayout()
        buttons.addWidget(self.start_button)
        buttons.addWidget(self.cancel_button)

        self.results = QTableWidget(0, len(RESULT_COLUMNS))
        self.results.setObjectName("fit_results")
        self.results.setHorizontalHeaderLabels(RESULT_COLUMNS)
        self.results.verticalHeader().setVisible(False)
        self.results.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.results.horizontalHeader().setSectionResizeMode(
            QHeaderView.ResizeMode.ResizeToContents)
        self.result_label = QLabel("no fit yet")
        self.apply_button = QPushButton("Apply to model")
        self.apply_button.setObjectName("apply_fit")
        self.apply_button.setEnabled(False)
        self.apply_button.clicked.connect(self._apply)
        self.apply_button.setToolTip("Merge the fitted parameters into the model as it is now "
                                     "(edits made meanwhile stay; a conflict asks); undoable")

        left = QWidget()
        lv = QVBoxLayout(left)
        lv.addWidget(QLabel("Parameters (tick to fit; bounds in the parameter's unit)"))
        lv.addWidget(self.table, 3)
        lv.addWidget(settings)
        lv.addWidget(self.model_kind)
        lv.addLayout(buttons)
        lv.addWidget(self.progress)
        lv.addWidget(self.status)
        lv.addWidget(self.result_label)
        lv.addWidget(self.results, 2)
        lv.addWidget(self.apply_button)

        self.convergence = pg.PlotWidget()
        self.convergence.setBackground("w")
        style_plot(self.convergence.getPlotItem(), "Convergence: best cost per generation")
        self.convergence.setLabel("bottom", "generation", color=TEXT_COLOR)
        self.convergence.setLabel("left", "best cost (objective)", color=TEXT_COLOR)
        self.convergence.setLogMode(y=True)
        self.convergence.showGrid(x=True, y=True, alpha=0.3)
        self.convergence_curve = self.convergence.plot(pen=pg.mkPen("#1565c0", width=2),
                                                       symbol="o", symbolSize=4)
        self.live = ResponsePlots(project, compact=True)
        right = QSplitter(Qt.Orientation.Vertical)
        right.addWidget(self.convergence)
        right.addWidget(self.live)
        right.setSizes([250, 450])
        split = QSplitter(Qt.Orientation.Horizontal)
        split.addWidget(left)
        split.addWidget(right)
        split.setSizes([610, 670])
        layout = QHBoxLayout(self)
        layout.addWidget(split)

        self._draw_timer = QTimer(self)
        self._draw_timer.setInterval(DRAW_INTERVAL_MS)
        self._draw_timer.timeout.connect(self._draw_latest)
        self._preview_timer = QTimer(self)
        self._preview_timer.setInterval(PREVIEW_INTERVAL_MS)
        self._preview_timer.timeout.connect(self._push_preview)
        project.fit_setup_changed.connect(self.refresh_setup)
        project.fits_changed.connect(self.show_latest_result)
        project.model_changed.connect(self.show_model_kind)
        self.show_model_kind()
        self.refresh_setup()
        self.show_latest_result()

    def show_model_kind(self) -> None:
        """Which model the engine fits: the linear response, or harmonic balance when the
        model carries nonlinear elements (:mod:`sbcore.fitting` switches by itself)."""
        elements = self._project.damper.nonlinear
        if elements:
            from ..components.nonlinear_text import describe

            self.model_kind.setText(
                "Model: harmonic balance at each recording's level (nonlinear elements: "
                + "; ".join(describe(e) for e in elements)
                + ") — each generation takes longer than a linear fit")
            self.model_kind.setStyleSheet("color: #5d4037; font-weight: bold;")
        else:
            self.model_kind.setText("Model: linear frequency response")
            self.model_kind.setStyleSheet("color: #606060;")

    # --- set-up table -------------------------------------------------------------
    def refresh_setup(self) -> None:
        setup = self._project.fit_setup
        self._filling = True
        self.table.setRowCount(len(setup.rows))
        for i, r in enumerate(setup.rows):
            name = QTableWidgetItem(r.name)
            name.setFlags(Qt.ItemFlag.ItemIsEnabled | Qt.ItemFlag.ItemIsSelectable)
            value = QTableWidgetItem(f"{r.value:.6g}")
            value.setFlags(Qt.ItemFlag.ItemIsEnabled | Qt.ItemFlag.ItemIsSelectable)
            self.table.setItem(i, 0, name)
            self.table.setItem(i, 1, value)
            self.table.setItem(i, 2, QTableWidgetItem(f"{r.lower:.6g}"))
            self.table.setItem(i, 3, QTableWidgetItem(f"{r.upper:.6g}"))
            for col, on in ((4, r.free), (5, r.per_recording)):
                item = QTableWidgetItem()
                item.setFlags(Qt.ItemFlag.ItemIsEnabled | Qt.ItemFlag.ItemIsUserCheckable)
                item.setCheckState(Qt.CheckState.Checked if on else Qt.CheckState.Unchecked)
                self.table.setItem(i, col, item)
        s = setup.settings
        for box, v in ((self.population, s.population), (self.generations, s.generations),
                       (self.seed, s.seed), (self.patience, s.patience)):
            box.blockSignals(True)
            box.setValue(v)
            box.blockSignals(False)
        self._filling = False

    def _on_item(self, item: QTableWidgetItem) -> None:
        if self._filling:
            return
        setup = self._project.fit_setup
        row = setup.rows[item.row()]
        col = item.column()
        try:
            if col in (2, 3):  # as typed (locale decimal separator or point), never rescaled
                number = parse_decimal(item.text(), decimal_point=decimal_point(),
                                       field=f"{row.name} {PARAMETER_COLUMNS[col]}")
                row = replace(row, **{"lower" if col == 2 else "upper": number})
            elif col == 4:
                row = replace(row, free=item.checkState() == Qt.CheckState.Checked)
                if not row.free:
                    row = replace(row, per_recording=False)
            elif col == 5:
                row = replace(row, per_recording=item.checkState() == Qt.CheckState.Checked)
                if row.per_recording:
                    row = replace(row, free=True)
            row.checked()
        except InputError as err:
            self.status.setText(str(err))
            self.refresh_setup()
            return
        self.status.setText("ready")
        self._project.set_fit_setup(setup.with_row(row))
        self.refresh_setup()

    def set_row(self, row: FitParameterRow) -> None:
        """Change one row programmatically (scripts, tests)."""
        self._project.set_fit_setup(self._project.fit_setup.with_row(row.checked()))

    def _on_settings(self) -> None:
        settings = GASettings(self.population.value(), self.generations.value(),
                              self.seed.value(), self.patience.value())
        self._project.set_fit_setup(replace(self._project.fit_setup, settings=settings))

    # --- running ----------------------------------------------------------------
    @property
    def running(self) -> bool:
        return self._worker is not None

    def start_fit(self) -> None:
        if self.running:
            return
        project = self._project
        try:
            job = FitJob(project.damper, [e.recording for e in project.recordings],
                         project.fit_setup)
        except InputError as err:
            self.status.setText(f"cannot start: {err}")
            window = self.window()
            if hasattr(window, "show_errors"):
                window.show_errors("Cannot start the fit", [err])
            return
        self._job = job
        self._latest = None
        self._history = []
        self._convergence_drawn = (0, -math.inf)
        self.updates_received = 0
        self.redraws = 0
        self.progress.setRange(0, job.generations)
        self.progress.setValue(0)
        self.start_button.setEnabled(False)
        self.cancel_button.setEnabled(True)
        self.status.setText("fitting…")
        self._cancelling = False
        self._started = time.monotonic()
        self._worker = start(job, yielded=self._on_update, returned=self._on_done,
                             errored=self._on_error, finished=self._on_finished)
        self._draw_timer.start()
        self._preview_timer.start()

    def cancel(self) -> None:
        """Stop the running fit; the best parameters so far are kept."""
        if self._job is not None:
            self._job.cancel()
            self._cancelling = True
            self.status.setText("cancelling… (keeping the best so far)")

    def shutdown(self) -> None:
        """The window closes: stop the fit and the live view's workers."""
        self.cancel()
        self.live.shutdown()

    def wait(self, timeout_ms: int = 30_000) -> None:
        """Block until the worker ends (tests, shutdown)."""
        from PySide6.QtCore import QThreadPool

        QThreadPool.globalInstance().waitForDone(timeout_ms)

    def _on_update(self, update: FitUpdate) -> None:
        self._latest = update
        self.updates_received += 1
        if update.stage == "ga":
            self._history.append((update.generation, update.best_cost))

    def _draw_latest(self, *, final: bool = False) -> None:
        """Progress, elapsed time and the estimate (every 150 ms, also between updates);
        the convergence plot every second and at the end (``final``)."""
        u = self._latest
        elapsed = time.monotonic() - self._started if self.running else \
            (u.elapsed_s if u is not None else 0.0)
        if self._cancelling:
            self.status.setText(f"cancelling… (keeping the best so far), "
                                f"elapsed {format_duration(elapsed)}")
            return
        if u is None:
            if self.running:
                self.status.setText(f"fitting… first generation, {progress_text(elapsed, 0, 1)}")
            return
        self.redraws += 1
        self.progress.setValue(min(u.generation, u.generations))
        pace = progress_text(elapsed, u.generation, u.generations, upper_bound=True) \
            if u.stage == "ga" else f"elapsed {format_duration(elapsed)}"
        self.status.setText(f"{u.stage}: generation {u.generation}/{u.generations}, best cost "
                            f"{u.best_cost:.4g}, {u.evaluations} evaluations; {pace}")
        drawn, drawn_at = self._convergence_drawn
        now = time.monotonic()
        if len(self._history) > drawn and (
                final or now - drawn_at >= CONVERGENCE_INTERVAL_MS / 1000):
            self._convergence_drawn = (len(self._history), now)
            g, c = zip(*self._history, strict=True)
            self.convergence_curve.setData(list(g), [max(x, 1e-300) for x in c])

    def _push_preview(self) -> None:
        if self._latest is not None:
            self._project.set_preview(self._latest.best_model)

    def _on_done(self, record: FitRecord) -> None:
        self._cancelling = False
        self._draw_latest(final=True)
        self._finished_record = record
        self._project.add_fit(record)
        elapsed = format_duration(time.monotonic() - self._started)
        if record.stopped:  # the bar stays where the fit stopped
            self.status.setText(f"cancelled after {elapsed}: best parameters so far kept "
                                "(not applied)")
        else:
            self.progress.setValue(self.progress.maximum())
            self.status.setText(f"finished in {elapsed}")

    def _on_error(self, err: Exception) -> None:
        if isinstance(err, InputError):
            self.status.setText(f"fit failed: {err}")
            window = self.window()
            if hasattr(window, "show_errors"):
                window.show_errors("Fit failed", [err])
            return
        raise err

    def _on_finished(self) -> None:
        self._draw_timer.stop()
        self._preview_timer.stop()
        self._worker = None
        self._job = None
        record = self._project.latest_fit
        if record is not None and self._finished_record is record:
            # the result stays drawn until it is applied (or another fit starts)
            self._project.set_preview(record.model, "cancelled fit, best so far (not applied)"
                                      if record.stopped else "fit result (not applied)")
        else:
            self._project.set_preview(None)
        self.start_button.setEnabled(True)
        self.cancel_button.setEnabled(False)

    # --- results ----------------------------------------------------------------
    def show_latest_result(self) -> None:
        record = self._project.latest_fit
        self.apply_button.setEnabled(record is not None)
        if record is None:
            self.results.setRowCount(0)
            return
        self.results.setRowCount(len(record.parameters))
        for i, (name, value) in enumerate(record.parameters.items()):
            se = record.standard_errors.get(name, math.nan)
            cells = (name, unit_of(name), f"{value:.6g}",
                     "not estimated" if not math.isfinite(se) else f"± {se:.3g}")
            for col, text in enumerate(cells):
                self.results.setItem(i, col, QTableWidgetItem(text))
        paper = "" if not math.isfinite(record.paper_error) else \
            f", paper error {record.paper_error:.4g}"
        self.result_label.setText(
            f"{'cancelled' if record.stopped else 'finished'} fit: cost {record.cost:.4g}"
            f"{paper}, {record.evaluations} evaluations, seed {record.seed}")
        if record.history and not self._history:
            self.convergence_curve.setData(list(range(len(record.history))),
                                           [max(x, 1e-300) for x in record.history])

    def _apply(self) -> None:
        """Merge the fitted parameters into the model as it is now; ask about a parameter
        edited while the fit ran and about per-recording results."""
        from .merge_dialog import MergeDialog

        record = self._project.latest_fit
        if record is None:
            return
        plan = self._project.fit_merge_plan(record)
        if not plan.needs_questions:
            self._project.apply_plan(plan, {}, "apply fit")
            self.status.setText("fit applied to the model")
            return

        def accept(choices: dict[str, float], _take_nonlinear: bool) -> None:
            self._project.apply_plan(plan, choices, "apply fit")
            self.status.setText("fit applied to the model")

        self.merge_dialog = MergeDialog(plan, "Apply the fit", accept, self)
        self.merge_dialog.open()
