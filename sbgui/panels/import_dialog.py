"""The import dialog: another tool's export as a stepped-sine recording (spec §4).

The file is shown as it is (first lines, the header row highlighted); every column gets a
row in the mapping table — role, sensor, quantity, unit — first guessed from the column
names (:func:`sbcore.recordings.importguess.guess_roles`) and editable; the converted
transmissibility is drawn live, and any problem of the map or the file is shown with its
row and column instead of the plot.  A map can be saved as an *import profile* (an
``sbcore-import/1`` file in the profiles folder) and chosen again for the next export of the
same tool.  *Import* writes the ``sbcore-steppedsine/1`` file and adds it to the project.

All conversion is sbcore's (:mod:`sbcore.recordings.importer`); this module only shows it.
"""

from __future__ import annotations

import os
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QStandardPaths, Qt, QTimer, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QComboBox,
    QDialog,
    QFileDialog,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QLineEdit,
    QPushButton,
    QSpinBox,
    QSplitter,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)
from superqt.utils import create_worker

from sbcore.errors import InputError
from sbcore.recordings.importer import (
    ForeignTable,
    convert_table,
    import_to_file,
    read_foreign_table,
)
from sbcore.recordings.importguess import (
    ROLES,
    ColumnRole,
    guess_file_layout,
    guess_roles,
    is_foreign_export,
    map_from_roles,
    roles_from_map,
)
from sbcore.recordings.importmap import (
    QUANTITY_UNITS,
    REFERENCE_QUANTITIES,
    FrequencyMap,
    ImportMap,
    ReferenceLevel,
    load_import_map,
    save_import_map,
)
from sbcore.recordings.steppedsine import SteppedSine

from ..components.decimal_input import parse_decimal
from .dialogs import describe

__all__ = ["ImportDialog", "is_foreign_export", "open_import_dialog", "profiles_folder"]

GUESS = "(guess from the column names)"
AUTO = "auto"
QUANTITIES = ("acceleration", "velocity", "displacement", "transmissibility", "force")
PREVIEW_LINES = 60


def profiles_folder() -> Path:
    """Where import profiles are kept (``SBGUI_IMPORT_PROFILES_DIR`` overrides)."""
    override = os.environ.get("SBGUI_IMPORT_PROFILES_DIR")
    if override:
        return Path(override)
    base = QStandardPaths.writableLocation(QStandardPaths.StandardLocation.AppDataLocation)
    return Path(base or Path.home() / ".sbgui") / "import_profiles"


def _units_for(role: str, quantity: str) -> tuple[str, ...]:
    if role == "frequency":
        return ("Hz", "rad/s")
    if role == "phase":
        return ("deg", "rad")
    if role == "ignore":
        return ("",)
    return tuple(QUANTITY_UNITS.get(quantity, {"": 1.0}))


def _quantities_for(role: str) -> tuple[str, ...]:
    if role in ("frequency", "phase", "ignore"):
        return ("",)
    if role == "reference":
        return REFERENCE_QUANTITIES
    return QUANTITIES


class ImportDialog(QDialog):
    """Preview an export, map its columns, see the result, import it.

    Parameters
    ----------
    source : str or Path
        The export.
    profiles_dir : Path, optional
        Folder of import profiles (default :func:`profiles_folder`).
    """

    imported = Signal(str)  # path of the written sbcore-steppedsine/1 file

    def __init__(self, source: str | Path, parent: QWidget | None = None, *,
                 profiles_dir: Path | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("import_dialog")
        self.setWindowTitle(f"Import {Path(source).name}")
        self.resize(1100, 760)
        self.source = Path(source)
        self.profiles_dir = Path(profiles_dir) if profiles_dir is not None else profiles_folder()
        self.table: ForeignTable | None = None
        self.roles: tuple[ColumnRole, ...] = ()
        self.recording: SteppedSine | None = None
        self.error: InputError | None = None
        self._loading = False
        self._pending_profile: ImportMap | None = None
        self._generation = 0
        self._workers: set = set()
        self._closed = False
        self._refresh_timer = QTimer(self, singleShot=True, interval=120)
        self._refresh_timer.timeout.connect(self._convert)
        self._build()
        self._fill_profiles()
        self.sheet_combo.setEnabled(self.source.suffix.lower() in (".xlsx", ".xlsm"))
        if self.sheet_combo.isEnabled():
            self._fill_sheets()
        self._guess_layout()
        self._reread()

    # --- layout ------------------------------------------------------------------------
    def _build(self) -> None:
        self.profile_combo = QComboBox(objectName="profile_combo")
        self.profile_combo.currentIndexChanged.connect(self._profile_chosen)
        self.profile_combo.setToolTip("A saved import profile: how another tool's exports "
                                      "are read (columns, units, separators)")
        self.profile_name = QLineEdit(objectName="profile_name")
        self.profile_name.setPlaceholderText("profile name, e.g. Testlab FRF (g, dB)")
        self.profile_name.setToolTip("Name under which Save profile keeps these settings")
        save_profile = QPushButton("Save profile", objectName="save_profile")
        save_profile.setToolTip("Keep these settings as a profile for the next export of the "
                                "same tool")
        save_profile.clicked.connect(self.save_profile)
        load_map = QPushButton("Load map…", objectName="load_map")
        load_map.setToolTip("Read the settings from an import map file (sbcore-import/1)")
        load_map.clicked.connect(self._choose_map)
        profiles = QHBoxLayout()
        for w in (QLabel("Profile:"), self.profile_combo, self.profile_name, save_profile,
                  load_map):
            profiles.addWidget(w)

        self.sheet_combo = QComboBox(objectName="sheet_combo")
        self.header_row = QSpinBox(objectName="header_row", maximum=10_000)
        self.skip_rows = QSpinBox(objectName="skip_rows", maximum=10_000)
        self.decimal_combo = QComboBox(objectName="decimal_combo")
        self.decimal_combo.addItems([AUTO, ".", ","])
        self.sheet_combo.setToolTip("The worksheet of an .xlsx file that holds the data")
        self.header_row.setToolTip("The line (row) with the column names; 0 = the first line "
                                   "that is not a comment")
        self.skip_rows.setToolTip("Lines between the header and the first data row (e.g. a "
                                  "units line)")
        self.decimal_combo.setToolTip("Decimal separator of the numbers; auto = guessed from "
                                      "the file")
        self.test_combo = QComboBox(objectName="test_combo")
        self.test_combo.addItems([AUTO, "cam", "shaker"])
        self.test_combo.setToolTip("Cam machine (the clamp's displacement is fixed by the "
                                   "cam's eccentricity) or shaker")
        self.eccentricity = QLineEdit(objectName="eccentricity")
        self.eccentricity.setPlaceholderText("mm (cam tests)")
        self.eccentricity.setToolTip("The cam's eccentricity [mm]: the clamp's displacement "
                                     "amplitude of a cam test")
        self.level_quantity = QComboBox(objectName="level_quantity")
        self.level_quantity.addItems(["(none)", *REFERENCE_QUANTITIES])
        self.level_unit = QComboBox(objectName="level_unit")
        self.level_value = QLineEdit(objectName="level_value")
        self.level_value.setPlaceholderText("e.g. 0.1")
        self.level_quantity.setToolTip("When the export has no reference column: the quantity "
                                       "the test held constant at the clamp")
        self.level_unit.setToolTip("Unit of the held reference level")
        self.level_value.setToolTip("The held reference level, in the unit beside it")
        for w in (self.header_row, self.skip_rows):
            w.valueChanged.connect(self._reread)
        self.sheet_combo.currentIndexChanged.connect(self._sheet_changed)
        for combo in (self.decimal_combo, self.test_combo, self.level_unit):
            combo.currentIndexChanged.connect(self._schedule)
        self.level_quantity.currentIndexChanged.connect(self._level_quantity_changed)
        for edit in (self.eccentricity, self.level_value):
            edit.textChanged.connect(self._schedule)
        form = QFormLayout()
        form.addRow("Sheet", self.sheet_combo)
        form.addRow("Header row (0 = first non-comment line)", self.header_row)
        form.addRow("Rows to skip after the header", self.skip_rows)
        form.addRow("Decimal separator", self.decimal_combo)
        form.addRow("Test", self.test_combo)
        form.addRow("Eccentricity [mm]", self.eccentricity)
        level = QHBoxLayout()
        for w in (self.level_quantity, self.level_unit, self.level_value):
            level.addWidget(w)
        form.addRow("Reference level (no reference column)", level)
        settings = QGroupBox("File")
        settings.setLayout(form)

        self.preview_table = QTableWidget(objectName="preview_table")
        self.preview_table.setEditTriggers(QTableWidget.EditTrigger.NoEditTriggers)
        self.mapping_table = QTableWidget(0, 5, objectName="mapping_table")
        self.mapping_table.setHorizontalHeaderLabels(["column", "role", "sensor", "quantity",
                                                      "unit"])
        self.mapping_table.horizontalHeader().setSectionResizeMode(
            QHeaderView.ResizeMode.ResizeToContents)
        self.mapping_table.verticalHeader().setVisible(False)

        self.plot = pg.PlotWidget(objectName="transmissibility_plot")
        self.plot.setLogMode(x=False, y=True)
        self.plot.setLabel("bottom", "frequency", units="Hz")
        self.plot.setLabel("left", "|transmissibility| (sensor / reference)")
        self.plot.addLegend(offset=(-10, 10))
        self.plot.showGrid(x=True, y=True, alpha=0.3)
        self.status_label = QLabel(objectName="status_label")
        self.status_label.setWordWrap(True)
        self.status_label.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)

        self.output_path = QLineEdit(objectName="output_path")
        self.output_path.setToolTip("The sbcore stepped-sine CSV that the import writes")
        self.output_path.setText(str(self.source.with_name(self.source.stem + "_sbcore.csv")))
        browse = QPushButton("…", objectName="browse_output")
        browse.clicked.connect(self._choose_output)
        browse.setToolTip("Choose where the imported recording is written")
        self.import_button = QPushButton("Import", objectName="import_button")
        self.import_button.setToolTip("Write the recording and add it to the project")
        self.import_button.setDefault(True)
        self.import_button.clicked.connect(self.do_import)
        cancel = QPushButton("Cancel", objectName="cancel_button")
        cancel.setToolTip("Close without importing (a saved profile stays)")
        cancel.clicked.connect(self.reject)
        bottom = QHBoxLayout()
        bottom.addWidget(QLabel("Write to:"))
        bottom.addWidget(self.output_path, 1)
        bottom.addWidget(browse)
        bottom.addWidget(self.import_button)
        bottom.addWidget(cancel)

        left = QWidget()
        left_layout = QVBoxLayout(left)
        left_layout.setContentsMargins(0, 0, 0, 0)
        left_layout.addWidget(settings)
        left_layout.addWidget(QLabel("The file as it is (header row highlighted)"))
        left_layout.addWidget(self.preview_table, 1)
        right = QWidget()
        right_layout = QVBoxLayout(right)
        right_layout.setContentsMargins(0, 0, 0, 0)
        right_layout.addWidget(QLabel("Columns: role, sensor, quantity and unit"))
        right_layout.addWidget(self.mapping_table, 1)
        right_layout.addWidget(self.plot, 1)
        right_layout.addWidget(self.status_label)
        splitter = QSplitter()
        splitter.addWidget(left)
        splitter.addWidget(right)
        splitter.setSizes([450, 650])
        layout = QVBoxLayout(self)
        layout.addLayout(profiles)
        layout.addWidget(splitter, 1)
        layout.addLayout(bottom)

    # --- profiles ----------------------------------------------------------------------
    def _fill_profiles(self) -> None:
        self._loading = True
        self.profile_combo.clear()
        self.profile_combo.addItem(GUESS, None)
        if self.profiles_dir.is_dir():
            for path in sorted(self.profiles_dir.glob("*.json")):
                try:
                    name = load_import_map(path).name or path.stem
                except InputError:
                    continue  # a broken profile is not offered
                self.profile_combo.addItem(name, str(path))
        self._loading = False

    def save_profile(self) -> None:
        """Save the current map under the name typed (an ``sbcore-import/1`` file)."""
        name = self.profile_name.text().strip()
        if not name:
            self._show_error(InputError("type a name for the profile", field="profile name"))
            return
        try:
            imap = replace(self.current_map(), name=name)
        except InputError as err:
            self._show_error(err)
            return
        slug = re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "profile"
        self.profiles_dir.mkdir(parents=True, exist_ok=True)
        path = self.profiles_dir / f"{slug}.json"
        save_import_map(imap, path)
        self._fill_profiles()
        self.profile_combo.setCurrentIndex(self.profile_combo.findData(str(path)))
        self.status_label.setText(f"profile '{name}' saved ({path})")

    def _choose_map(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Import map", str(self.source.parent),
                                              "Import maps (*.json)")
        if path:
            self.apply_map_file(path)

    def apply_map_file(self, path: str | Path) -> None:
        """Use a map file (or profile) on this export."""
        try:
            imap = load_import_map(path)
        except InputError as err:
            self._show_error(err)
            return
        self.apply_map(imap)

    def apply_map(self, imap: ImportMap) -> None:
        """Show a map's settings and column roles."""
        self._loading = True
        self.header_row.setValue(imap.header_row)
        self.skip_rows.setValue(imap.skip_rows_after_header)
        self.decimal_combo.setCurrentText(imap.decimal or AUTO)
        self.test_combo.setCurrentText(imap.test or AUTO)
        self.eccentricity.setText("" if imap.eccentricity_mm is None
                                  else f"{imap.eccentricity_mm:g}")
        lvl = imap.reference_level
        self.level_quantity.setCurrentText(lvl.quantity if lvl else "(none)")
        self._level_quantity_changed()
        if lvl is not None:
            self.level_unit.setCurrentText(lvl.unit)
            self.level_value.setText(f"{lvl.value:g}")
        if imap.sheet is not None and self.sheet_combo.findText(imap.sheet) >= 0:
            self.sheet_combo.setCurrentText(imap.sheet)
        self.profile_name.setText(imap.name)
        self._loading = False
        self._pending_profile = imap
        self._reread()

    def _profile_chosen(self) -> None:
        if self._loading:
            return
        path = self.profile_combo.currentData()
        if path is None:
            self._pending_profile = None
            self._reread(guess=True)
        else:
            self.apply_map_file(path)

    # --- reading and mapping -----------------------------------------------------------
    def _reading_map(self) -> ImportMap:
        sheet = self.sheet_combo.currentText() or None
        return ImportMap(frequency=FrequencyMap("?"), channels={},
                         header_row=self.header_row.value(),
                         skip_rows_after_header=self.skip_rows.value(), sheet=sheet)

    def _reread(self, *_args: object, guess: bool = False) -> None:
        if self._loading:
            return
        if self.source.suffix.lower() in (".xlsx", ".xlsm") and self.sheet_combo.count() == 0:
            self._fill_sheets()
        try:
            table = read_foreign_table(self.source, self._reading_map())
        except InputError as err:
            self.table = None
            self._show_preview(None)
            self._set_roles(())
            self._show_error(err)
            return
        old_header = self.table.header if self.table is not None else None
        self.table = table
        self._show_preview(table)
        if self._pending_profile is not None:
            self._set_roles(roles_from_map(self._pending_profile, table.header))
            self._pending_profile = None
        elif guess or table.header != old_header:
            self._set_roles(guess_roles(table.header))
        self._schedule()

    def _guess_layout(self) -> None:
        """Header row and units row guessed from the first lines (the user may change them)."""
        header, skip = guess_file_layout(self.source, self.sheet_combo.currentText() or None)
        was = self._loading
        self._loading = True
        self.header_row.setValue(header)
        self.skip_rows.setValue(skip)
        self._loading = was

    def _sheet_changed(self) -> None:
        if self._loading:
            return
        self._guess_layout()
        self._reread()

    def _fill_sheets(self) -> None:
        import openpyxl

        self._loading = True
        try:
            book = openpyxl.load_workbook(self.source, read_only=True)
            sizes = {name: book[name].max_row or 0 for name in book.sheetnames}
            book.close()
        except Exception:  # the reader below reports the problem with the file's name
            sizes = {}
        self.sheet_combo.addItems(list(sizes))
        if sizes:  # the data, not a notes sheet: start on the sheet with the most rows
            self.sheet_combo.setCurrentText(max(sizes, key=lambda n: sizes[n]))
        self._loading = False

    def _show_preview(self, table: ForeignTable | None) -> None:
        t = self.preview_table
        lines = table.preview[:PREVIEW_LINES] if table is not None else ()
        width = max((len(cells) for _, cells in lines), default=0)
        t.setRowCount(len(lines))
        t.setColumnCount(width)
        t.setVerticalHeaderLabels([str(n) for n, _ in lines])
        for r, (n, cells) in enumerate(lines):
            for c, text in enumerate(cells):
                item = QTableWidgetItem(str(text))
                if table is not None and n == table.header_row:
                    item.setBackground(QColor("#cfe3f7"))
                t.setItem(r, c, item)

    def _set_roles(self, roles: tuple[ColumnRole, ...]) -> None:
        self.roles = roles
        self._loading = True
        t = self.mapping_table
        t.setRowCount(len(roles))
        for r, role in enumerate(roles):
            name = QTableWidgetItem(role.column)
            name.setFlags(name.flags() & ~Qt.ItemFlag.ItemIsEditable)
            t.setItem(r, 0, name)
            combo = QComboBox(objectName=f"role_{r}")
            combo.addItems(ROLES)
            combo.setToolTip("What this column holds: frequency, the reference, a channel's "
                             "amplitude/phase or real/imaginary part, or ignore")
            combo.setCurrentText(role.role)
            combo.currentTextChanged.connect(lambda text, r=r: self._edit(r, role=text))
            t.setCellWidget(r, 1, combo)
            target = QLineEdit(role.target, objectName=f"sensor_{r}")
            target.setPlaceholderText("acc1 / force")
            target.setToolTip("The model's sensor name this column belongs to, or force")
            target.textEdited.connect(lambda text, r=r: self._edit(r, target=text.strip()))
            t.setCellWidget(r, 2, target)
            self._fill_quantity_unit(r, role)
        self._loading = False

    def _fill_quantity_unit(self, r: int, role: ColumnRole) -> None:
        t = self.mapping_table
        quantity = QComboBox(objectName=f"quantity_{r}")
        quantity.addItems(_quantities_for(role.role))
        quantity.setToolTip("The physical quantity of the column")
        quantity.setCurrentText(role.quantity)
        quantity.currentTextChanged.connect(lambda text, r=r: self._edit(r, quantity=text))
        t.setCellWidget(r, 3, quantity)
        unit = QComboBox(objectName=f"unit_{r}")
        unit.addItems(_units_for(role.role, role.quantity))
        unit.setToolTip("The column's unit; converted to SI on import")
        unit.setCurrentText(role.unit)
        unit.currentTextChanged.connect(lambda text, r=r: self._edit(r, unit=text))
        t.setCellWidget(r, 4, unit)

    def _edit(self, r: int, **changes: str) -> None:
        if self._loading:
            return
        role = replace(self.roles[r], **changes)
        if "role" in changes or "quantity" in changes:
            quantities = _quantities_for(role.role)
            if role.quantity not in quantities:
                role = replace(role, quantity=quantities[0])
            units = _units_for(role.role, role.quantity)
            if role.unit not in units:
                role = replace(role, unit=units[0])
            if role.role in ("frequency", "reference", "ignore"):
                role = replace(role, target="")
            self._loading = True
            self._fill_quantity_unit(r, role)
            target = self.mapping_table.cellWidget(r, 2)
            if isinstance(target, QLineEdit):
                target.setText(role.target)
            self._loading = False
        self.roles = tuple(role if k == r else x for k, x in enumerate(self.roles))
        self._schedule()

    def _level_quantity_changed(self) -> None:
        quantity = self.level_quantity.currentText()
        was = self._loading
        self._loading = True
        self.level_unit.clear()
        if quantity in QUANTITY_UNITS:
            self.level_unit.addItems(list(QUANTITY_UNITS[quantity]))
        self._loading = was
        self._schedule()

    def current_map(self) -> ImportMap:
        """The map the dialog shows now.

        Raises
        ------
        InputError
            The roles or settings do not make a valid map.
        """
        decimal = self.decimal_combo.currentText()
        test = self.test_combo.currentText()
        ecc_text = self.eccentricity.text().strip()
        eccentricity = None
        if ecc_text:
            eccentricity = parse_decimal(ecc_text, decimal_point=",", unit="mm",
                                         field="eccentricity_mm")
        level = None
        if self.level_quantity.currentText() in REFERENCE_QUANTITIES:
            value = parse_decimal(self.level_value.text(), decimal_point=",",
                                  field="reference_level.value")
            level = ReferenceLevel(self.level_quantity.currentText(),
                                   self.level_unit.currentText(), value)
        base = replace(self._reading_map(), decimal=None if decimal == AUTO else decimal,
                       test=None if test == AUTO else test, eccentricity_mm=eccentricity,
                       sheet=self.sheet_combo.currentText() or None,
                       name=self.profile_name.text().strip())
        if not self.roles:
            raise InputError("no columns: check the header row", field="header_row")
        return map_from_roles(self.roles, base=base, reference_level=level,
                              source="import dialog")

    # --- conversion --------------------------------------------------------------------
    def _schedule(self, *_args: object) -> None:
        if not self._loading:
            self._refresh_timer.start()

    def refresh_now(self) -> None:
        """Convert at once (the dialog otherwise waits 120 ms after the last edit)."""
        self._refresh_timer.stop()
        self._convert()

    @property
    def busy(self) -> bool:
        """True while a conversion or the import runs on a worker."""
        return bool(self._workers)

    def _run(self, func, *args, returned, errored) -> None:
        """``func(*args)`` on a worker thread; the dialog keeps responding meanwhile."""
        worker = create_worker(func, *args, _start_thread=False,
                               _connect={"returned": returned, "errored": errored})
        self._workers.add(worker)
        worker.finished.connect(lambda: self._workers.discard(worker))
        worker.start()

    def _convert(self) -> None:
        self.recording = None
        if self.table is None:
            return
        try:
            imap = self.current_map()
        except InputError as err:
            self._show_error(err)
            return
        self._generation += 1
        generation = self._generation
        self.error = None
        self._run(convert_table, self.table, imap,
                  returned=lambda rec: self._converted(generation, rec),
                  errored=lambda err: self._failed(generation, err))

    def done(self, result: int) -> None:  # noqa: D102 - QDialog.done: late results are dropped
        self._closed = True
        self._generation += 1
        super().done(result)

    def _failed(self, generation: int, err: Exception) -> None:
        if self._closed or generation != self._generation:
            return  # a later edit has asked again
        self._show_error(err if isinstance(err, InputError)
                         else InputError(f"internal error: {err!r}"))

    def _converted(self, generation: int, rec: SteppedSine) -> None:
        if self._closed or generation != self._generation:
            return
        self.recording = rec
        self.error = None
        self.import_button.setEnabled(True)
        self.plot.clear()
        order = np.argsort(rec.frequency_hz)
        colours = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2")
        for k, name in enumerate(rec.channel_names):
            self.plot.plot(rec.frequency_hz[order], np.abs(rec.transmissibility(name))[order],
                           pen=pg.mkPen(colours[k % len(colours)], width=2), symbol="o",
                           symbolSize=4, name=name)
        self.status_label.setStyleSheet("")
        lines = [f"{rec.n_steps} steps, {rec.frequency_hz.min():g}–{rec.frequency_hz.max():g} "
                 f"Hz, {rec.test} test; channels {', '.join(rec.channel_names) or 'none'}"
                 + (" + force" if rec.force is not None else "")]
        lines += [f"• {n}" for n in rec.notes]
        self.status_label.setText("\n".join(lines))

    def _show_error(self, err: InputError) -> None:
        self.error = err
        self.recording = None
        self.plot.clear()
        self.import_button.setEnabled(False)
        self.status_label.setStyleSheet("color: #b3261e;")
        self.status_label.setText(describe(err))

    # --- import ------------------------------------------------------------------------
    def _choose_output(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Write the recording to",
                                              self.output_path.text(),
                                              "Stepped-sine CSV (*.csv)")
        if path:
            self.output_path.setText(path)

    def do_import(self) -> None:
        """Write the recording on a worker and close; on a problem, show it and stay open."""
        out = self.output_path.text().strip()
        try:
            if not out:
                raise InputError("choose where to write the recording", field="output")
            if Path(out).resolve() == self.source.resolve():
                raise InputError("would overwrite the export itself", file=out)
            imap = self.current_map()
        except InputError as err:
            self._show_error(err)
            return
        self.import_button.setEnabled(False)
        self.status_label.setText(f"writing {out}…")
        self._run(import_to_file, self.source, imap, out,
                  returned=lambda _rec: self._imported(out),
                  errored=lambda err: self._import_failed(out, err))

    def _imported(self, out: str) -> None:
        if self._closed:
            return
        self.imported.emit(out)
        self.accept()

    def _import_failed(self, out: str, err: Exception) -> None:
        if self._closed:
            return
        if isinstance(err, InputError):
            self._show_error(err)
        elif isinstance(err, OSError):
            self._show_error(InputError(f"cannot write ({err.strerror or err})", file=out))
        else:
            self._show_error(InputError(f"internal error: {err!r}", file=out))


def open_import_dialog(parent: QWidget | None, path: str | Path, project=None,
                       *, profiles_dir: Path | None = None) -> ImportDialog:
    """Open the import dialog for ``path`` (non-blocking); an imported recording is added to
    ``project`` (a :class:`sbgui.project.Project`), problems shown in a dialog."""
    dialog = ImportDialog(path, parent, profiles_dir=profiles_dir)
    if project is not None:
        def add(out: str) -> None:
            from .dialogs import input_error_dialog

            problems = project.add_recordings([out])
            if problems:
                input_error_dialog(parent, "Recording not loaded", problems)

        dialog.imported.connect(add)
    dialog.setAttribute(Qt.WidgetAttribute.WA_DeleteOnClose)
    dialog.open()
    return dialog
