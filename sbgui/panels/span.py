"""The "On the line" page: does the damper protect the conductor span?

The project's conductor library (editable, saved in the project), the span settings, and the
energy balance of :mod:`sbcore.span` run on a worker: Y/D and clamp strain against frequency
with and without the damper and the limit line, and the worst strain against the damper's
distance from the clamp.  "Save PDF report" writes the same report as ``sbcore span --report``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Generator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtWidgets import (
    QComboBox,
    QFileDialog,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QProgressBar,
    QPushButton,
    QScrollArea,
    QSplitter,
    QVBoxLayout,
    QWidget,
)
from superqt.utils import GeneratorWorker

from sbcore.errors import InputError
from sbcore.model import Damper
from sbcore.span import (
    ConductorError,
    PositionSweep,
    SpanCase,
    SpanResult,
    SweepProgress,
    iter_position_sweep,
    load_span,
    solve_span,
    span_from_dict,
    span_to_dict,
    sweep_positions,
)

from ..components.decimal_input import parse_decimal
from ..components.span_state import SpanState
from ..project import Project
from ..workers import start
from .plots import LEGEND_BRUSH, TEXT_COLOR, FrequencyAxis, style_plot

__all__ = ["SpanPanel", "SpanJob", "SpanUpdate", "SpanOutcome", "ReportJob"]

BARE_PEN = pg.mkPen("#616161", width=2, style=Qt.PenStyle.DashLine)
DAMPED_PEN = pg.mkPen("#1565c0", width=2.5)
LIMIT_PEN = pg.mkPen("#c62828", width=2)

#: (key in the sbcore-conductor/1 object, label) of the plain number fields
NUMBER_FIELDS = (
    ("mass_per_length_kg_m", "mass [kg/m]"),
    ("diameter_m", "diameter D [m]"),
    ("rts_N", "RTS [N]"),
    ("bending_stiffness_min_Nm2", "EI min [N m²]"),
    ("bending_stiffness_max_Nm2", "EI max [N m²]"),
    ("outer_wire_diameter_m", "outer wire d [m]"),
    ("wire_modulus_Pa", "wire modulus E [Pa]"),
    ("tension_percent_rts", "tension [% RTS]"),
    ("span_m", "span [m]"),
    ("wind.turbulence_intensity", "turbulence I_v"),
    ("wind.strouhal", "Strouhal St"),
    ("frequency_hz.start", "from [Hz]"),
    ("frequency_hz.stop", "to [Hz]"),
    ("frequency_hz.step", "step [Hz]"),
    ("limit.strain_pkpk_microstrain", "limit [µε pk-pk]"),
)
#: what each field is, for its tooltip (docs/span.md has the formulas)
FIELD_TIPS = {
    "name": "Name of the conductor in the project's library",
    "mass_per_length_kg_m": "Conductor mass per unit length m [kg/m]",
    "diameter_m": "Conductor outer diameter D [m]: the wind power scales with D⁴ and the "
                  "vortex-shedding frequency is St·U/D",
    "rts_N": "Rated tensile strength RTS [N]; the tension is given as a percentage of it",
    "bending_stiffness_min_Nm2": "Bending stiffness with the strands slipping, EI_min [N m²]: "
                                 "sets the bending strain at the suspension clamp",
    "bending_stiffness_max_Nm2": "Bending stiffness with the strands stuck, EI_max [N m²]: "
                                 "enters the conductor's self-damping",
    "outer_wire_diameter_m": "Diameter d of an outer-layer wire [m]: the strain is read at "
                             "its surface",
    "wire_modulus_Pa": "Young's modulus E of the outer wires [Pa] (aluminium about 69e9), "
                       "for the Poffenberger–Swart stress",
    "tension_percent_rts": "Everyday tension T as a percentage of the RTS [%]",
    "span_m": "Span length L between the suspension clamps [m]",
    "wind.turbulence_intensity": "Turbulence intensity I_v [-]: the wind power is divided by "
                                 "√(1 + (I_v/0.09)²)",
    "wind.strouhal": "Strouhal number St [-] (about 0.185 for a stranded conductor)",
    "frequency_hz.start": "Lowest frequency of the energy balance [Hz]",
    "frequency_hz.stop": "Highest frequency of the energy balance [Hz]",
    "frequency_hz.step": "Frequency step of the energy balance [Hz]",
    "limit.strain_pkpk_microstrain": "Allowed bending strain at the suspension clamp, peak to "
                                     "peak [µε]; frequencies above it are reported as "
                                     "exceedances",
}
SELF_DAMPING_KEYS = {"foti_martinelli": ("alpha_per_m",), "power_law": ("k", "l", "m", "n")}


@dataclass(frozen=True)
class SpanUpdate:
    """Progress of a span computation: fraction done (0..1) and a message; ``result`` is
    set once the balance at the case's positions is known."""

    fraction: float
    message: str
    result: SpanResult | None = None


@dataclass(frozen=True)
class SpanOutcome:
    """What a span computation ends with; ``sweep`` is None when cancelled before it."""

    result: SpanResult | None
    sweep: PositionSweep | None


class SpanJob:
    """The balance at the case's damper positions, then the damper-position sweep."""

    def __init__(self, case: SpanCase, damper: Damper, positions_m: tuple[float, float, float]) -> None:
        start_m, stop_m, step_m = positions_m
        if not 0 < start_m <= stop_m or step_m <= 0:
            raise InputError("the sweep needs 0 < from <= to and step > 0", field="positions")
        if stop_m >= case.span_m / 2:
            raise InputError(f"the sweep must stay below half the span ({case.span_m / 2:g} m)",
                             field="positions")
        self.case, self.damper = case, damper
        self.positions = sweep_positions(start_m, stop_m, step_m)
        self._stop = False

    def cancel(self) -> None:
        self._stop = True

    def run(self) -> Generator[SpanUpdate, None, SpanOutcome]:
        kind = "harmonic balance, iterated" if self.damper.nonlinear else "linear damper"
        yield SpanUpdate(0.0, f"balance with and without the damper ({kind})")
        result = solve_span(self.case, self.damper)
        yield SpanUpdate(0.3, "damper-position sweep", result)
        sweep = None
        for item in iter_position_sweep(self.case, self.damper, self.positions):
            if self._stop:
                return SpanOutcome(result, None)
            if isinstance(item, SweepProgress):
                yield SpanUpdate(0.3 + 0.7 * item.done / max(item.total, 1), item.message)
            else:
                sweep = item
        return SpanOutcome(result, sweep)


class ReportJob:
    """Write the PDF report (matplotlib, :func:`sbcore.span.report.write_span_report`)."""

    def __init__(self, path: str, result: SpanResult, sweep: PositionSweep | None, damper_name: str) -> None:
        self.path, self.result, self.sweep, self.damper_name = path, result, sweep, damper_name

    def cancel(self) -> None:  # writing takes a second; nothing to stop
        pass

    def run(self) -> Generator[None, None, str]:
        from sbcore.span.report import write_span_report

        try:
            write_span_report(self.result, self.path, damper_name=self.damper_name, sweep=self.sweep)
        except OSError as err:
            raise InputError(f"cannot write: {err.strerror or err}", file=self.path) from None
        return self.path
        yield  # a generator for the worker


def _set_path(d: dict[str, Any], key: str, value: Any) -> None:
    *parents, last = key.split(".")
    for p in parents:
        d = d.setdefault(p, {})
    d[last] = value


def _get_path(d: dict[str, Any], key: str) -> Any:
    for p in key.split("."):
        if not isinstance(d, dict) or p not in d:
            return None
        d = d[p]
    return d


def _number(text: str, field: str) -> float:
    # the point or a decimal comma; never inf/nan (parse_decimal refuses non-finite text)
    return parse_decimal(text, decimal_point=",", field=field)


def _numbers(text: str, field: str) -> list[float]:
    parts = [p for p in text.replace(";", " ").replace(",", " ").split() if p]
    return [_number(p, field) for p in parts]


class SpanPanel(QWidget):
    """Conductor library and span settings on the left, the span plots on the right."""

    def __init__(self, project: Project, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._project = project
        self._job: SpanJob | None = None
        self._worker: GeneratorWorker | None = None
        self._report_worker: GeneratorWorker | None = None
        self.result: SpanResult | None = None
        self.sweep: PositionSweep | None = None
        self.last_report: str | None = None
        self.fields: dict[str, QLineEdit] = {}

        form_box = QWidget()
        left = QVBoxLayout(form_box)
        row = QHBoxLayout()  # the library: which conductor, copy, remove, import
        self.conductor_combo = QComboBox()
        self.conductor_combo.setObjectName("conductor_combo")
        self.conductor_combo.setToolTip("The conductor of this span: the bundled library "
                                        "(read-only) and the project's own conductors")
        self.conductor_combo.activated.connect(self._select)
        row.addWidget(self.conductor_combo, 1)
        self.copy_button = QPushButton("Copy")
        self.copy_button.setToolTip("add a copy of this conductor to the project's library")
        self.copy_button.clicked.connect(self._copy)
        self.remove_button = QPushButton("Remove")
        self.remove_button.setToolTip("remove this conductor from the project's library "
                                      "(bundled conductors stay)")
        self.remove_button.clicked.connect(self._remove)
        self.import_button = QPushButton("Import…")
        self.import_button.setToolTip("add a sbcore-conductor/1 file to the project's library")
        self.import_button.clicked.connect(self._import)
        for b in (self.copy_button, self.remove_button, self.import_button):
            row.addWidget(b)

        conductor = QGroupBox("Conductor and span")
        form = QFormLayout(conductor)
        self.fields["name"] = self._line("name")
        form.addRow("name", self.fields["name"])
        for key, label in NUMBER_FIELDS[:7]:
            self.fields[key] = self._line(key)
            form.addRow(label, self.fields[key])
        self.self_damping_combo = QComboBox()
        self.self_damping_combo.setObjectName("self_damping_combo")
        self.self_damping_combo.setToolTip("The conductor's self-damping law: Foti–Martinelli "
                                           "(micro- and gross slip of the strands) or an "
                                           "empirical power law k Y^l f^m / (T/1000)^n")
        self.self_damping_combo.addItems(list(SELF_DAMPING_KEYS))
        self.self_damping_combo.activated.connect(self._self_damping_model_changed)
        form.addRow("self-damping", self.self_damping_combo)
        self.fields["self_damping"] = self._line("self_damping")
        self.fields["self_damping"].setToolTip("Foti–Martinelli: alpha [1/m]; power law: k, l, m, n")
        form.addRow("constants", self.fields["self_damping"])
        for key, label in NUMBER_FIELDS[7:9]:
            self.fields[key] = self._line(key)
            form.addRow(label, self.fields[key])
        self.fields["damper_positions_m"] = self._line("damper_positions_m")
        self.fields["damper_positions_m"].setToolTip("distance of each damper from its span end "
                                                     "[m]; two numbers = one damper at each end")
        form.addRow("dampers at [m]", self.fields["damper_positions_m"])
        self.wind_combo = QComboBox()
        self.wind_combo.setObjectName("wind_combo")
        self.wind_combo.setToolTip("Wind power input: CIGRE (Foti–Martinelli 2018) or Diana & "
                                   "Falco's fit of the EPRI table (valid up to Y/D = 0.85)")
        self.wind_combo.addItems(["cigre", "diana_falco"])
        self.wind_combo.activated.connect(self._wind_model_changed)
        form.addRow("wind model", self.wind_combo)
        for key, label in NUMBER_FIELDS[9:]:
            self.fields[key] = self._line(key)
            form.addRow(label, self.fields[key])
        left.addWidget(conductor)

        sweep_box = QGroupBox("Damper-position sweep [m]")
        srow = QHBoxLayout(sweep_box)
        self.sweep_fields = []
        for name in ("from", "to", "step"):
            edit = QLineEdit()
            edit.setObjectName(f"sweep_{name}")
            edit.setToolTip(f"Damper distance from the span end: {name} [m] (at most 2000 "
                            "distances, below half the span)")
            edit.editingFinished.connect(self._sweep_edited)
            srow.addWidget(QLabel(name))
            srow.addWidget(edit)
            self.sweep_fields.append(edit)
        left.addWidget(sweep_box)
        left.addStretch(1)
        scroll = QScrollArea()
        scroll.setWidget(form_box)
        scroll.setWidgetResizable(True)
        side = QWidget()
        side.setMinimumWidth(380)
        column = QVBoxLayout(side)
        column.setContentsMargins(0, 0, 0, 0)
        column.addLayout(row)
        column.addWidget(scroll, 1)

        buttons = QHBoxLayout()
        self.compute_button = QPushButton("Compute")
        self.compute_button.setObjectName("span_compute")
        self.compute_button.setToolTip("Energy balance at the dampers' positions, then the "
                                       "damper-position sweep (on a worker; Cancel keeps the "
                                       "balance)")
        self.compute_button.clicked.connect(self.run)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setEnabled(False)
        self.cancel_button.setToolTip("Stop the sweep; the balance already computed is kept")
        self.cancel_button.clicked.connect(self.cancel)
        self.report_button = QPushButton("Save PDF report…")
        self.report_button.setToolTip("Balance, strain against the limit and the sweep, with "
                                      "the inputs, as a PDF")
        self.report_button.setObjectName("span_report")
        self.report_button.setEnabled(False)
        self.report_button.clicked.connect(self._report_dialog)
        for b in (self.compute_button, self.cancel_button, self.report_button):
            buttons.addWidget(b)
        column.addLayout(buttons)
        self.progress = QProgressBar()
        self.progress.setRange(0, 100)
        column.addWidget(self.progress)
        self.status = QLabel("")
        self.status.setWordWrap(True)
        column.addWidget(self.status)
        self.verdict = QLabel("")
        self.verdict.setObjectName("span_verdict")
        self.verdict.setWordWrap(True)
        self.verdict.setStyleSheet("font-weight: bold")
        column.addWidget(self.verdict)

        self.graphics = pg.GraphicsLayoutWidget()
        self.graphics.setBackground("w")
        self.yd_plot = self.graphics.addPlot(row=0, col=0, axisItems={"left": FrequencyAxis("left")})
        style_plot(self.yd_plot, "Antinode amplitude Y/D (zero-to-peak)")
        self.yd_plot.setLogMode(y=True)
        self.strain_plot = self.graphics.addPlot(row=1, col=0)
        style_plot(self.strain_plot, "Clamp strain, outer wire, peak-to-peak [µε]")
        self.strain_plot.setXLink(self.yd_plot)
        self.strain_plot.setLabel("bottom", "frequency [Hz]")
        self.position_plot = self.graphics.addPlot(row=2, col=0)
        style_plot(self.position_plot, "Worst strain over the frequencies vs damper distance [µε]")
        self.position_plot.setLabel("bottom", "damper distance from the clamp [m]")
        for plot in (self.yd_plot, self.strain_plot, self.position_plot):
            plot.showGrid(x=True, y=True, alpha=0.25)
            plot.getAxis("left").setWidth(56)
            plot.addLegend(offset=(-5, 5), brush=LEGEND_BRUSH, labelTextColor=TEXT_COLOR)
        self.yd_bare = self.yd_plot.plot([], [], pen=BARE_PEN, name="bare")
        self.yd_damped = self.yd_plot.plot([], [], pen=DAMPED_PEN, name="with damper")
        self.strain_bare = self.strain_plot.plot([], [], pen=BARE_PEN, name="bare")
        self.strain_damped = self.strain_plot.plot([], [], pen=DAMPED_PEN, name="with damper")
        self.strain_limit = self.strain_plot.plot([], [], pen=LIMIT_PEN, name="limit")
        self.position_curve = self.position_plot.plot([], [], pen=DAMPED_PEN, symbol="o", symbolSize=5,
                                                      symbolBrush="#1565c0", name="with damper")
        self.position_bare = self.position_plot.plot([], [], pen=BARE_PEN, name="bare span")
        self.position_limit = self.position_plot.plot([], [], pen=LIMIT_PEN, name="limit")

        splitter = QSplitter(Qt.Orientation.Horizontal)
        splitter.addWidget(side)
        splitter.addWidget(self.graphics)
        splitter.setStretchFactor(1, 1)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(4, 4, 4, 4)
        layout.addWidget(splitter)

        project.span_changed.connect(self._refresh)
        project.model_changed.connect(self._stale)
        self._refresh()

    # --- the library and the form -----------------------------------------------------
    def _line(self, key: str) -> QLineEdit:
        edit = QLineEdit()
        edit.setObjectName(f"field_{key}")
        if key in FIELD_TIPS:
            edit.setToolTip(FIELD_TIPS[key])
        edit.editingFinished.connect(lambda k=key: self._edited(k))
        return edit

    @property
    def state(self) -> SpanState:
        return self._project.span

    def _refresh(self) -> None:
        state = self.state
        self.conductor_combo.clear()
        self.conductor_combo.addItems([c.name or c.conductor.name for c in state.cases])
        self.conductor_combo.setCurrentIndex(state.selected)
        case = state.case
        self.remove_button.setEnabled(len(state.cases) > 1)
        for edit, value in zip(self.sweep_fields, state.positions_m, strict=True):
            edit.setText(f"{value:g}")
        if case is None:
            return
        d = span_to_dict(case)
        d.setdefault("tension_percent_rts", 100 * case.tension_N / case.conductor.rts_N)
        self.fields["name"].setText(d["name"])
        for key, _ in NUMBER_FIELDS:
            value = _get_path(d, key)
            self.fields[key].setText("" if value is None else f"{value:.6g}")
        sd = d["self_damping"]
        self.self_damping_combo.setCurrentText(sd["model"])
        self.fields["self_damping"].setText(", ".join(f"{sd[k]:g}" for k in SELF_DAMPING_KEYS[sd["model"]]))
        self.fields["damper_positions_m"].setText(", ".join(f"{x:g}" for x in case.damper_positions_m))
        self.wind_combo.setCurrentText(case.wind.model)
        self._stale()

    def _stale(self) -> None:
        if self.result is not None:
            self.status.setText("the model or the conductor changed: compute again")

    def _apply(self, change: Callable[[dict[str, Any]], None]) -> None:
        """Apply ``change`` to the selected case's JSON; a bad value shows a dialog and the
        form returns to the case's values."""
        case = self.state.case
        if case is None:
            return
        d = span_to_dict(case)
        try:
            change(d)
            new = span_from_dict(d)
        except InputError as err:
            self._show_error("Invalid conductor value", err)
            self._refresh()
            return
        if new != case:
            self._project.set_span(self.state.with_case(new))

    def _edited(self, key: str) -> None:
        text = self.fields[key].text()

        def change(d: dict[str, Any]) -> None:
            if key == "name":
                d["name"] = text
            elif key == "self_damping":
                model = d["self_damping"]["model"]
                values = _numbers(text, "self_damping")
                names = SELF_DAMPING_KEYS[model]
                if len(values) != len(names):
                    raise InputError(f"needs {len(names)} number(s): {', '.join(names)}", field="self_damping")
                d["self_damping"] = {"model": model, **dict(zip(names, values, strict=True))}
            elif key == "damper_positions_m":
                d["damper_positions_m"] = _numbers(text, key)
            elif key == "tension_percent_rts":
                d.pop("tension_N", None)
                d["tension_percent_rts"] = _number(text, key)
            elif key == "limit.strain_pkpk_microstrain" and not text.strip():
                d["limit"] = {}
            else:
                _set_path(d, key, _number(text, key))

        self._apply(change)

    def _self_damping_model_changed(self) -> None:
        model = self.self_damping_combo.currentText()
        case = self.state.case
        if case is None:
            return

        def change(d: dict[str, Any]) -> None:
            if d["self_damping"]["model"] == model:
                return
            if model == "power_law":
                from sbcore.span import lilien_k

                c = case.conductor
                d["self_damping"] = {"model": "power_law", "k": round(lilien_k(c.diameter_m, c.mass_per_length_kg_m,
                                                                               c.rts_N), 4),
                                     "l": 2.44, "m": 5.63, "n": 2.76}
            else:
                d["self_damping"] = {"model": "foti_martinelli", "alpha_per_m": 0.14}

        self._apply(change)

    def _wind_model_changed(self) -> None:
        model = self.wind_combo.currentText()
        self._apply(lambda d: _set_path(d, "wind.model", model))

    def _sweep_edited(self) -> None:
        try:
            values = tuple(_number(e.text(), f"sweep {n}") for e, n in zip(
                self.sweep_fields, ("from", "to", "step"), strict=True))
            if not 0 < values[0] <= values[1] or values[2] <= 0:
                raise InputError("needs 0 < from <= to and step > 0", field="sweep")
            if (values[1] - values[0]) / values[2] > 2000:
                raise InputError("gives more than 2000 distances", field="sweep")
        except InputError as err:
            self._show_error("Invalid sweep", err)
            self._refresh()
            return
        if values != self.state.positions_m:
            self._project.set_span(dataclasses.replace(self.state, positions_m=values))

    def _select(self, index: int) -> None:
        if 0 <= index < len(self.state.cases) and index != self.state.selected:
            self._project.set_span(dataclasses.replace(self.state, selected=index))

    def _copy(self) -> None:
        case = self.state.case
        if case is not None:
            self._project.set_span(self.state.with_added(dataclasses.replace(case, name=f"{case.name} (copy)")))

    def _remove(self) -> None:
        if len(self.state.cases) > 1:
            self._project.set_span(self.state.without_selected())

    def _import(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Conductor", "", "Conductor files (*.json);;All files (*)")
        if not path:
            return
        try:
            case = load_span(path)
        except ConductorError as err:
            self._show_error("Cannot read the conductor", err)
            return
        self._project.set_span(self.state.with_added(case))

    def _show_error(self, title: str, err: InputError) -> None:
        self.status.setText(str(err))
        window = self.window()
        if hasattr(window, "show_errors"):
            window.show_errors(title, [err])

    # --- computing ------------------------------------------------------------------------
    @property
    def running(self) -> bool:
        return self._worker is not None

    def run(self) -> None:
        if self._worker is not None or self.state.case is None:
            return
        try:
            job = SpanJob(self.state.case, self._project.damper, self.state.positions_m)
        except InputError as err:
            self._show_error("Cannot compute the span", err)
            return
        self._job = job
        self.compute_button.setEnabled(False)
        self.cancel_button.setEnabled(True)
        self.progress.setValue(0)
        self.status.setText("computing…")
        self._worker = start(job, yielded=self._on_update, returned=self._on_done,
                             errored=self._on_error, finished=self._on_finished)

    def cancel(self) -> None:
        """Stop the computation; the balance already computed is kept."""
        if self._job is not None:
            self._job.cancel()

    def _on_update(self, update: SpanUpdate) -> None:
        self.progress.setValue(int(round(100 * update.fraction)))
        self.status.setText(f"computing: {update.message}")
        if update.result is not None:
            self._show(update.result, None)

    def _on_done(self, outcome: SpanOutcome) -> None:
        if outcome.result is not None:
            self._show(outcome.result, outcome.sweep)
        self.progress.setValue(100 if outcome.sweep is not None else self.progress.value())
        self.status.setText("done" if outcome.sweep is not None else
                            "cancelled: the balance at the dampers' positions is shown, no sweep")

    def _on_error(self, err: Exception) -> None:
        if isinstance(err, InputError):
            self.status.setText(f"span failed: {err}")
            return
        raise err

    def _on_finished(self) -> None:
        self._worker = None
        self._job = None
        self.compute_button.setEnabled(True)
        self.cancel_button.setEnabled(False)

    def _show(self, result: SpanResult, sweep: PositionSweep | None) -> None:
        self.result, self.sweep = result, sweep
        f = result.frequency_hz
        self.yd_bare.setData(f, result.y_over_d_bare, connect="finite")
        self.yd_damped.setData(f, result.y_over_d, connect="finite")
        self.strain_bare.setData(f, result.strain_pkpk_bare, connect="finite")
        self.strain_damped.setData(f, result.strain_pkpk, connect="finite")
        limit = result.case.limit.strain_pkpk_microstrain
        if limit is not None:
            self.strain_limit.setData([f[0], f[-1]], [limit, limit])
        else:
            self.strain_limit.setData([], [])
        if sweep is not None:
            x = sweep.position_m
            self.position_curve.setData(x, sweep.worst_strain_pkpk, connect="finite")
            self.position_bare.setData([x[0], x[-1]], [sweep.bare_worst_strain_pkpk] * 2)
            self.position_limit.setData(*(([x[0], x[-1]], [limit, limit]) if limit is not None else ([], [])))
        else:
            for c in (self.position_curve, self.position_bare, self.position_limit):
                c.setData([], [])
        self.report_button.setEnabled(True)
        self.verdict.setText(self._verdict_text(result, sweep))

    @staticmethod
    def _verdict_text(result: SpanResult, sweep: PositionSweep | None) -> str:
        over = result.exceedances()
        worst = np.nanmax(result.strain_pkpk) if result.balanced.any() else float("nan")
        lines = [f"worst clamp strain {worst:.4g} µε pk-pk with the damper"
                 f" (bare {np.nanmax(result.strain_pkpk_bare):.4g})"
                 if result.balanced_bare.any() else "no balance anywhere"]
        if result.case.limit.strain_pkpk_microstrain is not None or result.case.limit.yb_pkpk_m is not None:
            if over:
                lines.append("NOT SAFE: limit exceeded at " + ", ".join(
                    f"{e.f_low_hz:g}–{e.f_high_hz:g} Hz" for e in over))
            else:
                lines.append("safe: below the limit at every frequency with a balance")
        missing = int((~result.balanced).sum())
        if missing:
            lines.append(f"no balance at {missing} frequencies (not drawn)")
        if not result.converged.all():
            lines.append(f"nonlinear iteration not converged at {int((~result.converged).sum())} frequencies")
        if sweep is not None and np.isfinite(sweep.worst_strain_pkpk).any():
            lines.append(f"best damper distance {sweep.best_position_m:g} m "
                         f"({np.nanmin(sweep.worst_strain_pkpk):.4g} µε)")
        return "\n".join(lines)

    # --- report ---------------------------------------------------------------------------
    def _report_dialog(self) -> None:
        if self.result is None:
            return
        path, _ = QFileDialog.getSaveFileName(self, "Span report", "", "PDF (*.pdf)")
        if path:
            self.save_report(path if path.lower().endswith(".pdf") else path + ".pdf")

    def save_report(self, path: str) -> None:
        """Write the PDF report of the last result on a worker."""
        if self.result is None or self._report_worker is not None:
            return
        job = ReportJob(path, self.result, self.sweep, self._project.damper.name)
        self.status.setText(f"writing {Path(path).name}…")
        self._report_worker = start(job, returned=self._on_report, errored=self._on_report_error,
                                    finished=self._on_report_finished)

    def _on_report(self, path: str) -> None:
        self.last_report = path
        self.status.setText(f"report written to {path}")

    def _on_report_error(self, err: Exception) -> None:
        if isinstance(err, InputError):
            self._show_error("Cannot write the report", err)
            return
        raise err

    def _on_report_finished(self) -> None:
        self._report_worker = None
