"""The "Characteristic test" page: the damper characteristic test of IEC 61897 / IEEE 664.

Pick a shaker recording with force (from the project, or a file), type the declared
resonance frequencies and their tolerance, optionally a minimum-power curve and the nominal
velocity, and *Evaluate*: |Z| and the power at the nominal velocity are drawn with the
resonance peaks and their ± U bars (and the project's model beside them when chosen), the
pass/fail and resonance tables filled.  *Save report* writes the same PDF and table as
``sbcore characteristic``.  Evaluation and report run on workers; the numbers are sbcore's
(:mod:`sbcore.characteristic`).
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDoubleSpinBox,
    QFileDialog,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QLineEdit,
    QPushButton,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)
from superqt.utils import GeneratorWorker

from sbcore.characteristic import (
    CharacteristicResult,
    evaluate_characteristic,
    load_minimum_power,
    parse_declared,
)
from sbcore.errors import InputError

from ..components.decimal_input import parse_decimal
from ..project import Project
from ..workers import start
from .dialogs import input_error_dialog

__all__ = ["CharacteristicPage", "CharacteristicJob", "ReportJob"]

OPEN_FILE = "(a file…)"


@dataclass(frozen=True)
class CharacteristicUpdate:
    """Progress of an evaluation."""

    fraction: float
    message: str


class CharacteristicJob:
    """:func:`sbcore.characteristic.evaluate_characteristic` on a worker."""

    def __init__(self, recording: Any, **options: Any) -> None:
        self.recording = recording
        self.options = options
        self._cancelled = False

    def cancel(self) -> None:
        self._cancelled = True

    def run(self) -> Generator[CharacteristicUpdate, None, CharacteristicResult | None]:
        yield CharacteristicUpdate(0.0, "impedance, power and resonance peaks")
        if self._cancelled:
            return None
        result = evaluate_characteristic(self.recording, **self.options)
        yield CharacteristicUpdate(1.0, "done")
        return result


class ReportJob:
    """Write the PDF report and the table on a worker."""

    def __init__(self, result: CharacteristicResult, pdf: str, table: str | None,
                 inputs: list[tuple[str, str]], title: str) -> None:
        # (role, path) of each input: their checksums are taken here, on the worker
        self.result, self.pdf, self.table, self.inputs, self.title = (result, pdf, table,
                                                                      inputs, title)

    def cancel(self) -> None:  # writing takes seconds; nothing to stop
        pass

    def run(self) -> Generator[None, None, str]:
        from sbcore.characteristic_report import input_file, write_report_pdf, write_table_csv

        yield
        inputs = [input_file(role, path) for role, path in self.inputs]
        if self.table:
            write_table_csv(self.result, self.table, inputs)
        write_report_pdf(self.result, self.pdf, inputs, title=self.title)
        return self.pdf


class CharacteristicPage(QWidget):
    """Evaluate a characteristic test and write its report."""

    def __init__(self, project: Project, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("characteristic_page")
        self.project = project
        self.result: CharacteristicResult | None = None
        self.recording_path: str | None = None
        self._file_recording: Any = None
        self._worker: GeneratorWorker | None = None
        self._report_worker: GeneratorWorker | None = None
        self._job: CharacteristicJob | None = None
        self._build()
        project.recordings_changed.connect(self._fill_recordings)
        self._fill_recordings()

    # --- layout ------------------------------------------------------------------------
    def _build(self) -> None:
        self.recording_combo = QComboBox(objectName="recording_combo")
        self.recording_combo.activated.connect(self._recording_chosen)
        self.recording_combo.setToolTip("A shaker recording with the clamp force: the test "
                                        "reads the impedance Z = F/v and the power from it")
        self.declared_edit = QLineEdit(objectName="declared_edit")
        self.declared_edit.setPlaceholderText("e.g. 7.1, 13.3, 36.2, 66.3")
        self.declared_edit.setToolTip("The manufacturer's declared resonance frequencies [Hz], "
                                      "separated by commas; each measured peak of |Z| must "
                                      "lie within the tolerance of one")
        self.tolerance_spin = QDoubleSpinBox(objectName="tolerance_spin", decimals=1,
                                             minimum=0.1, maximum=100.0, value=10.0,
                                             suffix=" %")
        self.tolerance_spin.setToolTip("Allowed deviation of a measured resonance from its "
                                       "declared frequency [%]")
        self.velocity_edit = QLineEdit(objectName="velocity_edit")
        self.velocity_edit.setPlaceholderText("median held")
        self.velocity_edit.setToolTip("The clamp velocity amplitude the test held [m/s]; the "
                                      "power is scaled to it (empty: the median held)")
        self.velocity_tolerance_spin = QDoubleSpinBox(
            objectName="velocity_tolerance_spin", decimals=1, minimum=0.1, maximum=100.0,
            value=10.0, suffix=" %")
        self.velocity_tolerance_spin.setToolTip("The velocity check: every step's clamp "
                                                "velocity within this of the nominal [%]")
        self.min_power_edit = QLineEdit(objectName="min_power_edit")
        self.min_power_edit.setPlaceholderText("CSV: frequency_hz, min_power_W (optional)")
        self.min_power_edit.setToolTip("Optional specified minimum dissipated power: a CSV "
                                       "with columns frequency_hz, min_power_W")
        browse = QPushButton("…", objectName="browse_min_power")
        browse.setToolTip("Choose the minimum-power CSV")
        browse.clicked.connect(self._choose_min_power)
        min_power = QHBoxLayout()
        min_power.addWidget(self.min_power_edit, 1)
        min_power.addWidget(browse)
        self.model_check = QCheckBox("show the project's model beside the measurement",
                                     objectName="model_check")
        self.model_check.setToolTip("Draw the project's damper model's impedance and power "
                                    "next to the measured ones")
        form = QFormLayout()
        form.addRow("Shaker recording (with force)", self.recording_combo)
        form.addRow("Declared resonances [Hz]", self.declared_edit)
        form.addRow("Tolerance", self.tolerance_spin)
        form.addRow("Nominal velocity [m/s]", self.velocity_edit)
        form.addRow("Velocity tolerance", self.velocity_tolerance_spin)
        form.addRow("Minimum power", min_power)
        form.addRow("", self.model_check)
        self.evaluate_button = QPushButton("Evaluate", objectName="evaluate_button")
        self.evaluate_button.clicked.connect(self.evaluate)
        self.evaluate_button.setToolTip("Impedance, power and resonances of the chosen "
                                        "recording, checked against the declared values")
        self.report_button = QPushButton("Save report…", objectName="report_button")
        self.report_button.setToolTip("The evaluated test as a PDF report with its inputs' "
                                      "checksums")
        self.report_button.setEnabled(False)
        self.report_button.clicked.connect(self._choose_report)
        self.status_label = QLabel(objectName="status_label")
        self.status_label.setWordWrap(True)
        buttons = QHBoxLayout()
        buttons.addWidget(self.evaluate_button)
        buttons.addWidget(self.report_button)
        buttons.addStretch(1)
        settings = QGroupBox("Test")
        settings_layout = QVBoxLayout(settings)
        settings_layout.addLayout(form)
        settings_layout.addLayout(buttons)
        settings_layout.addWidget(self.status_label)

        self.checks_table = QTableWidget(0, 4, objectName="checks_table")
        self.checks_table.setHorizontalHeaderLabels(["check", "requirement", "measured",
                                                     "result"])
        self.peaks_table = QTableWidget(0, 5, objectName="peaks_table")
        self.peaks_table.setHorizontalHeaderLabels(["curve", "f [Hz]", "U [Hz]", "method",
                                                    "model f [Hz]"])
        for t in (self.checks_table, self.peaks_table):
            t.setEditTriggers(QTableWidget.EditTrigger.NoEditTriggers)
            t.verticalHeader().setVisible(False)
            t.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
            t.horizontalHeader().setStretchLastSection(True)
        left = QWidget()
        left_layout = QVBoxLayout(left)
        left_layout.addWidget(settings)
        left_layout.addWidget(QLabel("Pass / fail"))
        left_layout.addWidget(self.checks_table, 1)
        left_layout.addWidget(QLabel("Resonance frequencies (U: expanded, k = 2)"))
        left_layout.addWidget(self.peaks_table, 1)

        self.impedance_plot = pg.PlotWidget(objectName="impedance_plot")
        self.impedance_plot.setLogMode(x=True, y=True)
        self.impedance_plot.setLabel("left", "|Z| = |F / v|", units="N s/m")
        self.power_plot = pg.PlotWidget(objectName="power_plot")
        self.power_plot.setLogMode(x=True, y=True)
        self.power_plot.setLabel("left", "power at the nominal velocity", units="W")
        self.power_plot.setLabel("bottom", "frequency", units="Hz")
        self.power_plot.setXLink(self.impedance_plot)
        for p in (self.impedance_plot, self.power_plot):
            p.showGrid(x=True, y=True, alpha=0.3)
            p.addLegend(offset=(-10, 10))
        right = QWidget()
        right_layout = QVBoxLayout(right)
        right_layout.addWidget(self.impedance_plot, 1)
        right_layout.addWidget(self.power_plot, 1)
        splitter = QSplitter()
        splitter.addWidget(left)
        splitter.addWidget(right)
        splitter.setSizes([420, 700])
        layout = QVBoxLayout(self)
        layout.addWidget(splitter)

    def _fill_recordings(self) -> None:
        current = self.recording_combo.currentData()
        self.recording_combo.clear()
        for entry in self.project.recordings:
            if entry.recording.force is not None:
                self.recording_combo.addItem(entry.name, entry.path)
        if self._file_recording is not None and self.recording_path is not None:
            self.recording_combo.addItem(Path(self.recording_path).name, self.recording_path)
        self.recording_combo.addItem(OPEN_FILE, None)
        index = self.recording_combo.findData(current) if current is not None else -1
        self.recording_combo.setCurrentIndex(max(index, 0))

    def _recording_chosen(self) -> None:
        if self.recording_combo.currentData() is None:
            path, _ = QFileDialog.getOpenFileName(self, "Shaker recording", "",
                                                  "Recordings (*.csv *.txt *.uff *.unv)")
            if path:
                self.open_recording_file(path)

    def open_recording_file(self, path: str) -> None:
        """Use a recording file that is not in the project."""
        from sbcore.recordings import load_recording

        try:
            rec = load_recording(path)
        except InputError as err:
            input_error_dialog(self, "Recording not loaded", [err])
            return
        self._file_recording = rec
        self.recording_path = str(Path(path).resolve())
        self._fill_recordings()
        self.recording_combo.setCurrentIndex(self.recording_combo.findData(self.recording_path))

    def _choose_min_power(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Minimum power curve", "", "CSV (*.csv)")
        if path:
            self.min_power_edit.setText(path)

    # --- evaluation --------------------------------------------------------------------
    def _selected(self) -> tuple[Any, str]:
        path = self.recording_combo.currentData()
        if path is None:
            raise InputError("choose a shaker recording with force", field="recording")
        for entry in self.project.recordings:
            if entry.path == path:
                return entry.recording, path
        if self._file_recording is not None and path == self.recording_path:
            return self._file_recording, path
        raise InputError("the recording is no longer in the project", file=path)

    def _options(self) -> dict[str, Any]:
        declared = self.declared_edit.text().strip()
        velocity_text = self.velocity_edit.text().strip()
        velocity = None
        if velocity_text:
            velocity = parse_decimal(velocity_text, decimal_point=",", unit="m/s",
                                     field="nominal velocity")
        minimum = None
        min_path = self.min_power_edit.text().strip()
        if min_path:
            minimum = load_minimum_power(min_path)
        return {"declared_hz": parse_declared(declared) if declared else (),
                "tolerance_percent": self.tolerance_spin.value(),
                "minimum_power": minimum,
                "model": self.project.damper if self.model_check.isChecked() else None,
                "nominal_velocity_m_s": velocity,
                "velocity_tolerance_percent": self.velocity_tolerance_spin.value()}

    @property
    def busy(self) -> bool:
        """True while an evaluation or a report runs."""
        return self._worker is not None or self._report_worker is not None

    def evaluate(self) -> None:
        """Check the settings (a dialog names a problem) and evaluate on a worker."""
        if self._worker is not None:
            return
        try:
            recording, path = self._selected()
            job = CharacteristicJob(recording, **self._options())
        except InputError as err:
            input_error_dialog(self, "Cannot evaluate", [err])
            return
        self.recording_path = path
        self._job = job
        self.evaluate_button.setEnabled(False)
        self.status_label.setText("evaluating…")
        self._worker = start(job, yielded=self._on_update, returned=self._on_done,
                             errored=self._on_error)

    def _on_update(self, update: CharacteristicUpdate) -> None:
        self.status_label.setText(update.message)

    def _on_error(self, err: Exception) -> None:
        self._worker = None
        self.evaluate_button.setEnabled(True)
        if isinstance(err, InputError):
            self.status_label.setText(str(err))
            input_error_dialog(self, "Cannot evaluate", [err])
        else:
            self.status_label.setText(f"internal error: {err!r}")

    def _on_done(self, result: CharacteristicResult | None) -> None:
        self._worker = None
        self.evaluate_button.setEnabled(True)
        if result is None:
            self.status_label.setText("cancelled")
            return
        self.result = result
        self.report_button.setEnabled(True)
        verdict = "PASS" if result.passed else "FAIL"
        self.status_label.setText(f"verdict: {verdict}" + "".join(
            f"\n• {n}" for n in result.notes))
        self._draw(result)
        self._fill_tables(result)

    def _draw(self, result: CharacteristicResult) -> None:
        c = result.curves
        zp, pp = self.impedance_plot, self.power_plot
        zp.clear()
        pp.clear()
        measured = pg.mkPen("#1f4e79", width=1)
        zp.plot(c.frequency_hz, c.impedance_magnitude_N_s_m, pen=measured, symbol="o",
                symbolSize=4, symbolBrush="#1f4e79", name="measured")
        ok = c.power_at_nominal_W > 0
        pp.plot(c.frequency_hz[ok], c.power_at_nominal_W[ok], pen=measured, symbol="o",
                symbolSize=4, symbolBrush="#1f4e79", name="measured")
        if result.model is not None:
            m = result.model
            model_pen = pg.mkPen("#c55a11", width=2)
            zp.plot(m.frequency_hz, np.abs(m.impedance_N_s_m), pen=model_pen, name=m.name)
            okm = m.power_at_nominal_W > 0
            pp.plot(m.frequency_hz[okm], m.power_at_nominal_W[okm], pen=model_pen, name=m.name)
        if result.minimum_power is not None:
            mp = result.minimum_power
            pp.plot(mp.frequency_hz, mp.power_W, pen=pg.mkPen("#b3261e", width=2),
                    name="specified minimum")
        for plot, peaks in ((zp, result.impedance_peaks), (pp, result.power_peaks)):
            if not peaks:
                continue
            f = np.array([p.frequency_hz for p in peaks])
            u = np.array([p.uncertainty_hz for p in peaks])
            v = np.array([p.value for p in peaks])
            # log axes: error bars in log10 coordinates
            bars = pg.ErrorBarItem(x=np.log10(f), y=np.log10(v),
                                   left=np.log10(f) - np.log10(f - u),
                                   right=np.log10(f + u) - np.log10(f),
                                   beam=0.05, pen=pg.mkPen("#2e7d32", width=2))
            plot.addItem(bars)
            plot.plot(f, v, pen=None, symbol="t", symbolSize=10, symbolBrush="#2e7d32",
                      name="peaks ± U")
        for fd in result.declared_hz:
            line = pg.InfiniteLine(np.log10(fd), angle=90,
                                   pen=pg.mkPen("#616161", style=Qt.PenStyle.DashLine))
            zp.addItem(line)

    def _fill_tables(self, result: CharacteristicResult) -> None:
        t = self.checks_table
        t.setRowCount(len(result.checks))
        for r, ch in enumerate(result.checks):
            for c, text in enumerate((ch.item, ch.requirement, ch.measured,
                                      "PASS" if ch.passed else "FAIL")):
                item = QTableWidgetItem(text)
                if c == 3:
                    item.setBackground(QColor("#e3f4e8" if ch.passed else "#fbe3e1"))
                t.setItem(r, c, item)
        peaks = result.impedance_peaks + result.power_peaks
        model = result.model.peaks if result.model is not None else ()
        t = self.peaks_table
        t.setRowCount(len(peaks))
        for r, p in enumerate(peaks):
            same = [m for m in model if m.curve == p.curve]
            near = min(same, key=lambda m: abs(m.frequency_hz - p.frequency_hz)) if same \
                else None
            for c, text in enumerate((p.curve, f"{p.frequency_hz:.3f}",
                                      f"{p.uncertainty_hz:.3f}", p.method,
                                      "" if near is None else f"{near.frequency_hz:.3f}")):
                t.setItem(r, c, QTableWidgetItem(text))

    # --- report ------------------------------------------------------------------------
    def _choose_report(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Save the characteristic report",
                                              "characteristic.pdf", "PDF (*.pdf)")
        if path:
            self.save_report(path)

    def save_report(self, pdf: str, table: str | None = None) -> None:
        """Write the PDF (and the per-step table, default beside it) on a worker."""
        if self.result is None or self._report_worker is not None:
            return
        table = table or str(Path(pdf).with_suffix(".csv"))
        inputs = []
        if self.recording_path and Path(self.recording_path).is_file():
            inputs.append(("recording", self.recording_path))
        minimum = self.result.minimum_power  # the evaluated one, not the field's newer text
        if minimum is not None and minimum.source:
            inputs.append(("minimum power", str(minimum.source)))
        title = f"{self.project.damper.name}; {Path(self.recording_path or '').name}"
        job = ReportJob(self.result, pdf, table, inputs, title)
        self.report_button.setEnabled(False)
        self.status_label.setText(f"writing {Path(pdf).name}…")
        self._report_worker = start(job, returned=self._on_report,
                                    errored=self._on_report_error)

    def _on_report(self, path: str) -> None:
        self._report_worker = None
        self.report_button.setEnabled(True)
        self.status_label.setText(f"report written: {path}")

    def _on_report_error(self, err: Exception) -> None:
        self._report_worker = None
        self.report_button.setEnabled(True)
        self.status_label.setText(f"report not written: {err}")
        if isinstance(err, (InputError, OSError)):
            input_error_dialog(self, "Report not written",
                               [err if isinstance(err, InputError) else InputError(str(err))])

    def cancel(self) -> None:
        """Stop an evaluation (the previous result stays)."""
        if self._job is not None:
            self._job.cancel()
