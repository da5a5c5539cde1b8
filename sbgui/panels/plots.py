"""Response plots: transmissibility magnitude and phase per sensor, force, impedance,
power, and the residuals of every recording against the model.

Measured points and model curves are overlaid with one colour per recording; the model
alone is black, a live preview (the fit's best so far) dashed red.  All frequency axes
share one range (zoom or pan one, all follow, also across the pages); a crosshair reads
frequency and value; log/linear toggles act on every plot.  Residuals come from
:func:`sbcore.compare.model_residuals`; this module only draws.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import (
    QCheckBox,
    QHBoxLayout,
    QLabel,
    QSizePolicy,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from sbcore.compare import model_residuals

from ..components.curves import (
    Curves,
    Quantity,
    frequency_grid,
    measured_curves,
    model_at_recording,
    model_curves,
)
from ..project import Project
from ..workers import PredictionRunner
from .plot_interaction import CursorPoint, RecordingVisibility, SnapCursor

__all__ = ["ResponsePlots", "recording_color", "style_plot", "frequency_axes",
           "LEGEND_BRUSH", "TEXT_COLOR"]

PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
           "#17becf", "#bcbd22", "#7f7f7f")
MODEL_PEN = pg.mkPen("k", width=2)
#: the linear part of a nonlinear model (its small-amplitude limit): grey, behind the rest
LINEAR_PART_PEN = pg.mkPen("#8a8a8a", width=1.5, style=Qt.PenStyle.DotLine)
#: legend sample of the per-recording nonlinear model curves (drawn in each recording's colour)
NONLINEAR_SAMPLE_PEN = pg.mkPen("#404040", width=1.5, style=Qt.PenStyle.DashLine)
PREVIEW_PEN = pg.mkPen("#c62828", width=2, style=Qt.PenStyle.DashLine)
BAND_BRUSH = pg.mkBrush(255, 80, 80, 30)
TEXT_COLOR = "#202020"
LEGEND_BRUSH = pg.mkBrush(255, 255, 255, 210)


#: units of the cursor readout by plotted quantity (magnitudes: "dB" when shown in dB)
READOUT_UNITS = {"residual": "dB", "phase_residual": "°", "phase": "°"}


def _is_magnitude(key: str) -> bool:
    """Item key of a magnitude (|T|, force, impedance): shown in dB when asked."""
    head = key.split("/")[0]
    return head.endswith(".magnitude") or head in ("force", "impedance")


def recording_color(index: int) -> str:
    return PALETTE[index % len(PALETTE)]


def nonlinear_pen(index: int) -> object:
    """Model curve of recording ``index`` (nonlinear model): its colour, dashed, thin."""
    return pg.mkPen(recording_color(index), width=1.5, style=Qt.PenStyle.DashLine)


def nonlinear_preview_pen() -> object:
    return pg.mkPen("#c62828", width=1.5, style=Qt.PenStyle.DashDotLine)


class FrequencyAxis(pg.AxisItem):
    """Bottom axis that labels a log frequency axis with plain numbers (20, not 2·10¹)."""

    def logTickStrings(self, values, scale, spacing):  # noqa: N802 (pyqtgraph API)
        numbers = [10.0 ** v * scale for v in values]
        if len(numbers) <= 6:
            return [f"{x:g}" for x in numbers]
        # many ticks (more than a decade): label 1, 2, 3, 5 x 10^k, the rest stay marks
        return [f"{x:g}" if round(x / 10 ** math.floor(math.log10(x)), 6) in (1, 2, 3, 5)
                else "" for x in numbers]


def style_plot(plot: pg.PlotItem, title: str | None = None) -> None:
    """Dark, legible title and axes (pyqtgraph's default grey is hard to read)."""
    if title is not None:
        plot.setTitle(title, color=TEXT_COLOR, size="10pt")
    for side in ("left", "bottom"):
        axis = plot.getAxis(side)
        axis.setTextPen(TEXT_COLOR)
        axis.setPen("#606060")
        axis.label.setDefaultTextColor(pg.mkColor(TEXT_COLOR))


def frequency_axes() -> dict[str, pg.AxisItem]:
    """Axis items for ``addPlot(axisItems=...)`` with readable log labels."""
    return {"bottom": FrequencyAxis("bottom"), "left": FrequencyAxis("left")}


def _new_plot(layout: pg.GraphicsLayoutWidget, row: int, col: int, title: str,
              left: str, units: str | None = None) -> pg.PlotItem:
    plot = layout.addPlot(row=row, col=col, axisItems=frequency_axes())
    plot.setTitle(title, color=TEXT_COLOR, size="10pt")
    plot.showGrid(x=True, y=True, alpha=0.25)
    for side in ("left", "bottom"):
        axis = plot.getAxis(side)
        axis.setTextPen(TEXT_COLOR)
        axis.setPen("#606060")
    plot.setLabel("left", left, units=units, color=TEXT_COLOR)
    plot.setLabel("bottom", "frequency", units="Hz", color=TEXT_COLOR)
    # SI prefixes would turn a transmissibility of 0.1 into "100 m": plain numbers
    plot.getAxis("left").enableAutoSIPrefix(False)
    plot.getAxis("bottom").enableAutoSIPrefix(False)
    return plot


def side_legend(view: pg.GraphicsLayoutWidget, plot: pg.PlotItem, column: int
                ) -> pg.LegendItem:
    """One legend per page, in its own column right of the plots, so it hides no data.

    The recordings' colours are the same in every plot (and in the Recordings list); the
    legend lists the named curves of ``plot`` and becomes ``plot.legend``.
    """
    legend = pg.LegendItem(brush=LEGEND_BRUSH, pen=pg.mkPen("#b0b0b0"),
                           labelTextColor=TEXT_COLOR, verSpacing=-6)
    for item in plot.listDataItems():
        if item.name():
            legend.addItem(item, item.name())
    legend.setSizePolicy(QSizePolicy.Policy.Fixed, QSizePolicy.Policy.Fixed)
    view.ci.addItem(legend, row=0, col=column)
    view.ci.layout.setAlignment(legend, Qt.AlignmentFlag.AlignTop | Qt.AlignmentFlag.AlignLeft)
    view.ci.layout.setColumnStretchFactor(column, 0)
    # a hidden page has no font metrics yet: reserve room for names like "shaker_0p1ms"
    longest = max((len(item.name()) for item in plot.listDataItems() if item.name()), default=5)
    view.ci.layout.setColumnMinimumWidth(column, 40 + 8 * longest)
    plot.legend = legend
    return legend


class ResponsePlots(QWidget):
    """All response plots of the project.

    Parameters
    ----------
    project : Project
    compact : bool
        Only the transmissibility magnitudes (the live view of the fit page).
    """

    def __init__(self, project: Project, compact: bool = False,
                 parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._project = project
        self._compact = compact
        self.log_frequency = QCheckBox("log frequency")
        self.log_frequency.setChecked(True)
        self.log_magnitude = QCheckBox("log magnitude")
        self.log_magnitude.setChecked(True)
        self.show_phase = QCheckBox("phase")
        self.show_phase.setChecked(True)
        self.decibel = QCheckBox("dB")
        self.decibel.setObjectName("magnitude_db")
        self.log_frequency.setToolTip("Frequency axes logarithmic (ticks 5, 10, 20, 50 Hz) or "
                                      "linear")
        self.log_magnitude.setToolTip("Magnitude axes logarithmic or linear")
        self.show_phase.setToolTip("Show the phase plots under the magnitudes")
        self.decibel.setToolTip("Magnitudes in dB (20 log10 |T|) instead of linear values "
                                "(power stays in W)")
        self.readout = QLabel("move the mouse over a plot: the cursor snaps to the nearest "
                              "point; click to fix a reference")
        self.readout.setObjectName("crosshair_readout")
        self.readout.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        # a long readout must not widen the window: it is cut, the tooltip has all of it
        self.readout.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Preferred)
        self.readout.setMinimumWidth(120)
        controls = QHBoxLayout()
        for w in (self.log_frequency, self.log_magnitude, self.decibel) + (
                () if compact else (self.show_phase,)):
            controls.addWidget(w)
            w.toggled.connect(self.redraw)
        self.nonlinear_status = QLabel("")
        self.nonlinear_status.setObjectName("nonlinear_status")
        self.nonlinear_status.setStyleSheet("color: #5d4037;")
        controls.addWidget(self.nonlinear_status)
        controls.addStretch(1)

        self.transmissibility_view = pg.GraphicsLayoutWidget()
        self.transmissibility_view.setBackground("w")
        self.exciter_view = pg.GraphicsLayoutWidget()
        self.exciter_view.setBackground("w")
        self.residual_view = pg.GraphicsLayoutWidget()
        self.residual_view.setBackground("w")
        self.tabs = QTabWidget()
        self.tabs.addTab(self.transmissibility_view, "Transmissibility")
        if not compact:
            self.tabs.addTab(self.exciter_view, "Force · impedance · power")
            self.tabs.addTab(self.residual_view, "Residuals")
            self.nyquist_view = pg.GraphicsLayoutWidget()
            self.nyquist_view.setBackground("w")
            self.nyquist_view.setToolTip("Nyquist view: imaginary against real part of T per "
                                         "sensor; points measured, line the model")
            self.tabs.addTab(self.nyquist_view, "Nyquist")
            from PySide6.QtWidgets import QTableWidget

            from ..components.resonances import RESONANCE_COLUMNS

            self.resonance_table = QTableWidget(0, len(RESONANCE_COLUMNS))
            self.resonance_table.setObjectName("resonance_table")
            self.resonance_table.setHorizontalHeaderLabels(RESONANCE_COLUMNS)
            self.resonance_table.setToolTip("Resonances per recording and of the model: peak "
                                            "frequency, damping ratio (SDOF fit, else half "
                                            "power), peak value, half-power band")
            self.resonance_table.verticalHeader().setVisible(False)
            self.tabs.addTab(self.resonance_table, "Resonances")
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addLayout(controls)
        layout.addWidget(self.readout)  # its own row: a long readout stays readable
        layout.addWidget(self.tabs)
        self.plots: dict[str, pg.PlotItem] = {}
        self._items: dict[str, pg.PlotDataItem] = {}
        self._predicted: set[str] = set()  # item keys drawn from the worker's predictions
        self._built: tuple[object, ...] | None = None
        self._stale = True
        self._syncing = False
        # a nonlinear model's curves depend on each recording's level: harmonic balance per
        # recording, on worker threads (restarted by every edit); the fit's best so far
        # is solved when the previous one is done (it changes faster than it is solved)
        self.runner = PredictionRunner(self)
        self.runner.updated.connect(self._apply_predictions)
        self.runner.state_changed.connect(self._show_runner_state)
        self.preview_runner = PredictionRunner(self, delay_ms=0, restart=False)
        self.preview_runner.updated.connect(self._apply_predictions)
        for event in (project.model_changed, project.recordings_changed,
                      project.preview_changed, project.diagnosis_changed):
            event.connect(self.redraw)
        project.visibility_changed.connect(self.apply_visibility)
        # the model's rows of the resonance table follow parameter edits, at most every
        # 300 ms (a drag of a parameter must not solve the fine-grid response each frame)
        self._resonance_timer = QTimer(self)
        self._resonance_timer.setSingleShot(True)
        self._resonance_timer.setInterval(300)
        self._resonance_timer.timeout.connect(self._fill_resonances)
        #: the recordings' resonance rows and the (label, recording) key they are for
        self._recording_rows: tuple[tuple[tuple[str, int], ...], list] = ((), [])
        self.visibility = RecordingVisibility(project)
        self.cursor = SnapCursor(self.readout, self._curve_name, self._unit)

    def shutdown(self) -> None:
        """Stop the nonlinear-curve workers after the recording being solved."""
        self.runner.cancel()
        self.preview_runner.cancel()

    # --- drawing ---------------------------------------------------------------------
    def _grid(self) -> np.ndarray:
        ranges = [r.frequency_range_hz for r in self._project.recordings]
        return frequency_grid(self._project.damper, ranges)

    def _structure(self) -> tuple[object, ...]:
        p = self._project
        return (p.damper.sensor_names, tuple(id(e.recording) for e in p.recordings),
                self.log_frequency.isChecked(), self.log_magnitude.isChecked(),
                self.show_phase.isChecked(), id(p.diagnosis), self._nonlinear,
                self.decibel.isChecked())

    @property
    def _nonlinear(self) -> bool:
        """The model carries nonlinear elements and there are recordings to solve it at."""
        p = self._project
        return bool(p.damper.nonlinear) and bool(p.recordings)

    def redraw(self) -> None:
        """Bring the plots up to date: a rebuild when what is shown changed, otherwise
        only the model-dependent curves get new data (cheap, e.g. while dragging)."""
        if not self.isVisible():
            self._stale = True
            return
        self.refresh_now()

    def refresh_now(self) -> None:
        """Update even when hidden (exports, tests)."""
        self._stale = False
        self._request_predictions()
        if self._structure() != self._built:
            self._rebuild()
            self._update_curves()
            grid = self._grid()
            lo, hi = float(grid[0]), float(grid[-1])
            if self.log_frequency.isChecked():
                lo, hi = math.log10(lo), math.log10(hi)
            for plot in self.plots.values():
                plot.setXRange(lo, hi, padding=0.02)
            self._apply_predictions()
        else:
            self._update_curves()
            if not self._compact:
                self._resonance_timer.start()
        self._show_runner_state()

    def showEvent(self, event) -> None:  # noqa: N802
        super().showEvent(event)
        if getattr(self, "_stale", True):
            self.redraw()

    def _series(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Every model-dependent curve, by item key; the numbers come from sbcore."""
        project = self._project
        damper = project.damper
        grid = self._grid()
        model = model_curves(damper, grid)
        nonlinear = self._nonlinear
        # a nonlinear best-so-far is drawn per recording (preview_runner), not linearised
        preview = None if project.preview is None or (
            project.preview.nonlinear and project.recordings) else \
            model_curves(project.preview, grid)
        empty = (np.empty(0), np.empty(0))
        out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for name in damper.sensor_names:
            t = model.transmissibility[name]
            out[f"{name}.magnitude/model"] = (grid, np.abs(t))
            out[f"{name}.phase/model"] = (grid, np.degrees(np.angle(t)))
            if preview is not None:
                tp = preview.transmissibility[name]
                out[f"{name}.magnitude/preview"] = (grid, np.abs(tp))
                out[f"{name}.phase/preview"] = (grid, np.degrees(np.angle(tp)))
            else:
                out[f"{name}.magnitude/preview"] = out[f"{name}.phase/preview"] = empty
        if self._compact:
            return out
        picks = {"force": lambda c: c.force_per_base_acc, "impedance": lambda c: c.impedance_N_s_m,
                 "power": lambda c: c.power_W}
        for key, pick in picks.items():
            out[f"{key}/model"] = (grid, np.abs(pick(model)))
            out[f"{key}/preview"] = empty if preview is None or key == "power" else \
                (grid, np.abs(pick(preview)))
        if nonlinear:
            return out  # per recording: _apply_predictions, from the worker's results
        for k, e in enumerate(project.recordings):
            m = model_at_recording(damper, e.recording)
            out[f"power/rec{k}"] = (m.frequency_hz, np.abs(m.power_W))
            for r in model_residuals(e.recording, damper):
                out[f"{r.channel}.residual/rec{k}"] = (r.frequency_hz, r.magnitude_db)
                out[f"{r.channel}.phase_residual/rec{k}"] = (r.frequency_hz, r.phase_deg)
        return out

    def _update_curves(self) -> None:
        series = self._series()
        for key, item in self._items.items():
            if key in self._predicted:
                continue  # the worker's results (_apply_predictions) keep these
            x, y = series.get(key, (np.empty(0), np.empty(0)))
            item.setData(x, self._db(key, y))
            if key.endswith("/preview"):  # in the legend only while a fit runs
                legend = self.plots[key.split("/")[0]].legend
                if legend is not None:
                    legend.removeItem(item)
                    if len(x):
                        legend.addItem(item, self._project.preview_label)

    def _curve(self, plot: pg.PlotItem, key: str, pen: object, name: str | None = None,
               predicted: bool = False, **style: object) -> None:
        self._items[key] = plot.plot([], [], pen=pen, name=name, **style)
        if predicted:
            self._predicted.add(key)
        tail = key.rpartition("/")[2]
        for tag in ("rec", "pnl", "nl"):
            if tail.startswith(tag) and tail[len(tag):].isdigit():
                self._own(int(tail[len(tag):]), self._items[key])
                break

    def _own(self, k: int, item: pg.PlotDataItem) -> pg.PlotDataItem:
        """Register ``item`` as drawn for recording ``k`` (shown/hidden together)."""
        return self.visibility.own(k, item)

    @property
    def _rec_items(self) -> dict[int, list[pg.PlotDataItem]]:
        return self.visibility.items

    def apply_visibility(self) -> None:
        """Show or hide every recording's items in every plot (the project's choice)."""
        self.visibility.apply()

    # --- nonlinear model: per-recording predictions from the worker ---------------
    def _request_predictions(self) -> None:
        p = self._project
        recordings = [e.recording for e in p.recordings]
        self.runner.request(p.damper if p.damper.nonlinear else None, recordings)
        preview = p.preview
        self.preview_runner.request(
            preview if preview is not None and preview.nonlinear else None, recordings)

    def _apply_predictions(self) -> None:
        """Draw the per-recording predictions that have arrived (throttled by the runner)."""
        if not self._items:
            return
        self._fill(self.runner, "nl")
        self._fill(self.preview_runner, "pnl")
        self._show_runner_state()

    def _db(self, key: str, y: np.ndarray) -> np.ndarray:
        """Magnitudes (|T|, force, impedance) in dB when the dB box is ticked."""
        if not self.decibel.isChecked() or not _is_magnitude(key):
            return y
        with np.errstate(divide="ignore", invalid="ignore"):
            return 20.0 * np.log10(np.asarray(y, dtype=float))

    def _set(self, key: str, x: np.ndarray, y: np.ndarray) -> None:
        item = self._items.get(key)
        y = self._db(key, y)
        if item is not None:
            item.setData(x, y, connect="finite")  # non-converged steps: gaps

    def _fill(self, runner: PredictionRunner, tag: str) -> None:
        if tag == "pnl":
            shown = runner.damper is not None
            for key, item in self._items.items():
                if f"/{tag}" in key and not shown:
                    item.setData([], [])
            legend_items = {}
        for k, r in runner.results.items():
            c = r.curves
            f = c.frequency_hz
            for name, t in c.transmissibility.items():
                self._set(f"{name}.magnitude/{tag}{k}", f, np.abs(t))
                self._set(f"{name}.phase/{tag}{k}", f, np.degrees(np.angle(t)))
                if tag == "pnl":
                    legend_items.setdefault(name, self._items.get(f"{name}.magnitude/pnl{k}"))
            if self._compact:
                continue
            if c.force_per_base_acc is not None:
                self._set(f"force/{tag}{k}", f, np.abs(c.force_per_base_acc))
                self._set(f"impedance/{tag}{k}", f, np.abs(c.impedance_N_s_m))
            if tag == "nl":
                self._set(f"power/rec{k}", f, np.abs(c.power_W))
                for res in r.residuals:
                    self._set(f"{res.channel}.residual/rec{k}", res.frequency_hz,
                              res.magnitude_db)
                    self._set(f"{res.channel}.phase_residual/rec{k}", res.frequency_hz,
                              res.phase_deg)
        if tag == "pnl":  # "fit (best so far)" in the legend while a fit runs
            for name in self._project.damper.sensor_names:
                plot = self.plots.get(f"{name}.magnitude")
                if plot is None or plot.legend is None:
                    continue
                for key, item in self._items.items():
                    if key.startswith(f"{name}.magnitude/pnl"):
                        plot.legend.removeItem(item)
                first = legend_items.get(name)
                if first is not None:
                    plot.legend.addItem(first, self._project.preview_label)

    def _show_runner_state(self) -> None:
        p = self._project
        runner = self.runner
        if not p.damper.nonlinear:
            text = ""
        elif not p.recordings:
            text = ("nonlinear model: its response depends on the excitation level — open a "
                    "recording; the linear part is shown")
        elif runner.busy:
            text = f"computing nonlinear curves… {len(runner.results)}/{runner.total} recordings"
        elif runner.error:
            text = f"nonlinear curves failed: {runner.error}"
        else:
            failed = runner.failed_steps
            text = "nonlinear model: harmonic balance at each recording's level"
            if failed:
                text += f"; {failed} step{'s' if failed > 1 else ''} did not converge (gaps)"
        self.nonlinear_status.setText(text)

    def _rebuild(self) -> None:
        project = self._project
        damper = project.damper
        entries = project.recordings
        measured = [measured_curves(e.recording) for e in entries]
        labels = project.recording_labels
        for view in (self.transmissibility_view, self.exciter_view, self.residual_view,
                     getattr(self, "nyquist_view", None)):
            if view is not None:
                view.clear()
        self.plots = {}
        self._items = {}
        self._predicted = set()
        self.visibility.clear()
        nonlinear = self._nonlinear
        model_pen, model_name = (LINEAR_PART_PEN, "linear part (small amplitude)") \
            if nonlinear else (MODEL_PEN, "model")
        log_x = self.log_frequency.isChecked()
        log_y = self.log_magnitude.isChecked()
        for col, name in enumerate(damper.sensor_names):
            mag = _new_plot(self.transmissibility_view, 0, col,
                            f"{name}: |T| = |a_{name} / a_reference|", "|T|")
            db = self.decibel.isChecked()
            mag.setLogMode(x=log_x, y=log_y and not db)
            if db:
                mag.setLabel("left", "|T|", units="dB", color=TEXT_COLOR)
            self.plots[f"{name}.magnitude"] = mag
            for k, (c, lab) in enumerate(zip(measured, labels, strict=True)):
                if name in c.transmissibility:
                    self._own(k, mag.plot(
                        c.frequency_hz, self._db(".magnitude", np.abs(c.transmissibility[name])),
                        pen=None, symbol="o", symbolSize=5, symbolBrush=recording_color(k),
                        symbolPen=None, name=lab))
            self._curve(mag, f"{name}.magnitude/model", model_pen, model_name)
            self._curve(mag, f"{name}.magnitude/preview", PREVIEW_PEN)
            if nonlinear:
                self._curve(mag, f"{name}.magnitude/nl_legend", NONLINEAR_SAMPLE_PEN,
                            "model at each recording's level")
                self._nonlinear_curves(mag, f"{name}.magnitude", name, measured)
            if self.show_phase.isChecked() and not self._compact:
                ph = _new_plot(self.transmissibility_view, 1, col,
                               f"{name}: phase of T (sensor − reference)", "phase", "°")
                ph.setLogMode(x=log_x, y=False)
                self.plots[f"{name}.phase"] = ph
                for k, c in enumerate(measured):
                    if name in c.transmissibility:
                        self._own(k, ph.plot(
                            c.frequency_hz, np.degrees(np.angle(c.transmissibility[name])),
                            pen=None, symbol="o", symbolSize=5,
                            symbolBrush=recording_color(k), symbolPen=None))
                self._curve(ph, f"{name}.phase/model", model_pen)
                self._curve(ph, f"{name}.phase/preview", PREVIEW_PEN)
                if nonlinear:
                    self._nonlinear_curves(ph, f"{name}.phase", name, measured)
        sensors = damper.sensor_names
        if sensors and self._compact:
            # the fit's live view is narrow: a small legend (model, fit) in the empty lower
            # left of the first plot; the recordings' colours are those of the list
            first = self.plots[f"{sensors[0]}.magnitude"]
            legend = first.addLegend(offset=(5, -5), brush=LEGEND_BRUSH,
                                     labelTextColor=TEXT_COLOR, verSpacing=-6)
            legend.addItem(self._items[f"{sensors[0]}.magnitude/model"], model_name)
            if nonlinear:
                legend.addItem(self._items[f"{sensors[0]}.magnitude/nl_legend"],
                               "model at each recording's level")
        elif sensors:
            side_legend(self.transmissibility_view, self.plots[f"{sensors[0]}.magnitude"],
                         len(sensors))
        if not self._compact:
            self._build_exciter(measured, labels, log_x, log_y)
            self._build_residuals(measured, labels, sensors, log_x)
            side_legend(self.exciter_view, self.plots["force"], 1)
            side_legend(self.residual_view, self.plots[f"{[*sensors, 'force'][0]}.residual"],
                         len(sensors) + 1)
        self._link_and_crosshair()
        if not self._compact:
            self._build_nyquist(measured, labels)
            self._fill_resonances()
        for plot in self.plots.values():
            self.visibility.follow_legend(plot.legend)
        self._built = self._structure()

    def _nonlinear_curves(self, plot: pg.PlotItem, prefix: str, channel: str | None,
                          measured: Sequence[Curves]) -> None:
        """Empty per-recording model (and fit preview) curves, filled by the worker."""
        for k, c in enumerate(measured):
            has = c.force_per_base_acc is not None if channel is None else \
                channel in c.transmissibility
            if has:
                self._curve(plot, f"{prefix}/nl{k}", nonlinear_pen(k), predicted=True)
                self._curve(plot, f"{prefix}/pnl{k}", nonlinear_preview_pen(), predicted=True)

    def _build_exciter(self, measured: Sequence[Curves], labels: Sequence[str], log_x: bool,
                       log_y: bool) -> None:
        nonlinear = self._nonlinear
        specs = (
            ("force", Quantity.FORCE, "|F / a₀|", "N s²/m", lambda c: c.force_per_base_acc),
            ("impedance", Quantity.IMPEDANCE, "|Z|", "N s/m", lambda c: c.impedance_N_s_m),
            ("power", Quantity.POWER, "P", "W", lambda c: c.power_W),
        )
        have_recordings = bool(measured)
        for row, (key, quantity, left, units, pick) in enumerate(specs):
            title = quantity.value
            if key == "power":
                title += (": points measured, lines model at each recording's base motion"
                          if have_recordings else " at 0.1 m/s clamp velocity")
            plot = _new_plot(self.exciter_view, row, 0, title, left, units)
            db = self.decibel.isChecked() and key != "power"
            plot.setLogMode(x=log_x, y=log_y and not db)
            if db:
                plot.setLabel("left", left, units="dB", color=TEXT_COLOR)
            self.plots[key] = plot
            for k, (c, lab) in enumerate(zip(measured, labels, strict=True)):
                values = pick(c)
                if values is not None:
                    self._own(k, plot.plot(c.frequency_hz, self._db(key, np.abs(values)),
                                           pen=None, symbol="o", symbolSize=5,
                                           symbolBrush=recording_color(k), symbolPen=None,
                                           name=lab))
                if key == "power":  # power depends on each recording's base motion
                    self._curve(plot, f"power/rec{k}", nonlinear_pen(k) if nonlinear else
                                pg.mkPen(recording_color(k), width=1.5), predicted=nonlinear)
            if key != "power" or not have_recordings:
                self._curve(plot, f"{key}/model", LINEAR_PART_PEN if nonlinear else MODEL_PEN,
                            "linear part (small amplitude)" if nonlinear else "model")
            if key != "power":
                self._curve(plot, f"{key}/preview", PREVIEW_PEN)
                if nonlinear:
                    if key == "force":
                        self._curve(plot, "force/nl_legend", NONLINEAR_SAMPLE_PEN,
                                    "model at each recording's level")
                    self._nonlinear_curves(plot, key, None, measured)

    def _build_residuals(self, measured: Sequence[Curves], labels: Sequence[str],
                         sensors: Sequence[str], log_x: bool) -> None:
        diagnosis = self._project.diagnosis
        rows = (("residual", "level difference", "dB",
                 "{name}: 20 log10(|measured| / |model|)"),
                ("phase_residual", "phase difference", "°", "{name}: phase measured − model"))
        for col, name in enumerate([*sensors, "force"]):
            for row, (kind, left, units, title) in enumerate(rows):
                plot = _new_plot(self.residual_view, row, col, title.format(name=name),
                                 left, units)
                plot.setLogMode(x=log_x, y=False)
                plot.addItem(pg.InfiniteLine(0, angle=0, pen=pg.mkPen("k", width=1)))
                self.plots[f"{name}.{kind}"] = plot
                for k, (c, lab) in enumerate(zip(measured, labels, strict=True)):
                    has = c.force_per_base_acc is not None if name == "force" else \
                        name in c.transmissibility
                    if has:
                        color = recording_color(k)
                        self._curve(plot, f"{name}.{kind}/rec{k}", pg.mkPen(color, width=1),
                                    lab if row == 0 else None, predicted=self._nonlinear,
                                    symbol="o", symbolSize=4, symbolBrush=color,
                                    symbolPen=None)
                if diagnosis is None:
                    continue
                for band in diagnosis.mismatch:
                    if band.channel != name:
                        continue
                    lo, hi = band.f_low_hz, band.f_high_hz
                    if log_x:
                        lo, hi = math.log10(lo), math.log10(hi)
                    region = pg.LinearRegionItem((lo, hi), movable=False, brush=BAND_BRUSH)
                    region.setToolTip(f"{band.dataset}: {band.description}")
                    plot.addItem(region)

    # --- linking and crosshair -----------------------------------------------------
    def _link_and_crosshair(self) -> None:
        plots = list(self.plots.values())
        if not plots:
            return
        # pyqtgraph's setXLink aligns views by their screen geometry, which is wrong for
        # plots on other (hidden) pages: share the range by value instead
        for p in plots:
            p.vb.sigXRangeChanged.connect(self._x_range_changed)
        self.cursor.attach(self.plots, (self.transmissibility_view, self.exciter_view,
                                        self.residual_view))

    def _x_range_changed(self, view: pg.ViewBox, x_range: tuple[float, float]) -> None:
        if self._syncing:
            return
        self._syncing = True
        try:
            for plot in self.plots.values():
                if plot.vb is not view:
                    plot.vb.setXRange(*x_range, padding=0)
        finally:
            self._syncing = False

    def _curve_name(self, item: pg.PlotDataItem) -> str:
        """The name the cursor reads ``item`` out by."""
        k = self.visibility.recording_of(item)
        labels = self._project.recording_labels
        return item.name() or (labels[k] if k is not None and k < len(labels) else
                               next((n for n, i in self._items.items() if i is item), "curve"))

    def _unit(self, key: str) -> str:
        quantity = key.rpartition(".")[2] if "." in key else key
        return READOUT_UNITS.get(quantity, "dB" if self.decibel.isChecked()
                                 and _is_magnitude(key) else "")

    def snap(self, key: str, scene_pos: object) -> CursorPoint | None:
        """Snap the cursor to the nearest shown point of plot ``key`` (within 30 px) and
        read it out; returns (plot, curve name, frequency Hz, value) or None."""
        return self.cursor.snap(key, scene_pos)

    @property
    def reference(self) -> CursorPoint | None:
        """The difference cursor's reference point (a click fixes it)."""
        return self.cursor.reference

    @property
    def _snapped(self) -> CursorPoint | None:
        return self.cursor.snapped

    def set_reference(self, point: CursorPoint | None) -> None:
        self.cursor.set_reference(point)

    def show_crosshair(self, key: str, x_view: float, y_view: float) -> None:
        """Put the crosshair at view coordinates of plot ``key`` and update the readout."""
        self.cursor.show_crosshair(key, x_view, y_view)

    # --- Nyquist and resonances ------------------------------------------------------
    def _build_nyquist(self, measured: Sequence[Curves], labels: Sequence[str]) -> None:
        view = self.nyquist_view
        damper = self._project.damper
        ranges = [r.frequency_range_hz for r in self._project.recordings]
        # dense: a lightly damped resonance is a circle drawn in a few hertz
        model = model_curves(damper, frequency_grid(damper, ranges, points=6000))
        self.nyquist_plots: dict[str, pg.PlotItem] = {}
        for col, name in enumerate(damper.sensor_names):
            plot = view.addPlot(row=0, col=col)
            style_plot(plot, f"{name}: Nyquist, Im T against Re T")
            plot.setLabel("bottom", "Re T", color=TEXT_COLOR)
            plot.setLabel("left", "Im T", color=TEXT_COLOR)
            plot.showGrid(x=True, y=True, alpha=0.25)
            plot.setAspectLocked(True)
            for k, c in enumerate(measured):
                if name in c.transmissibility:
                    t = c.transmissibility[name]
                    self._own(k, plot.plot(t.real, t.imag, pen=None, symbol="o", symbolSize=5,
                                           symbolBrush=recording_color(k), symbolPen=None,
                                           name=labels[k] if col == 0 else None))
            tm = model.transmissibility[name]
            plot.plot(tm.real, tm.imag, pen=MODEL_PEN if not self._nonlinear else LINEAR_PART_PEN,
                      name=("model" if not self._nonlinear else "linear part") if col == 0
                      else None)
            self.nyquist_plots[name] = plot
        if damper.sensor_names:
            side_legend(view, self.nyquist_plots[damper.sensor_names[0]],
                         len(damper.sensor_names))

    def _fill_resonances(self) -> None:
        from PySide6.QtWidgets import QTableWidgetItem

        from ..components.resonances import model_rows, recording_rows

        p = self._project
        recordings = list(zip(p.recording_labels, [e.recording for e in p.recordings],
                              strict=True))
        # the recordings' rows change only with the recordings: a parameter edit (the
        # debounced refresh) re-estimates the model's rows alone
        key = tuple((label, id(rec)) for label, rec in recordings)
        if self._recording_rows[0] != key:
            self._recording_rows = (key, recording_rows(recordings))
        rows = self._recording_rows[1] + model_rows(p.damper, recordings)
        table = self.resonance_table
        table.setRowCount(len(rows))
        for i, r in enumerate(rows):
            for j, text in enumerate(r.cells()):
                item = QTableWidgetItem(text)
                if j == 0 and r.source != "model":
                    k = list(p.recording_labels).index(r.source)
                    item.setForeground(pg.mkColor(recording_color(k)))
                table.setItem(i, j, item)
        table.resizeColumnsToContents()
        self.resonance_rows = rows
