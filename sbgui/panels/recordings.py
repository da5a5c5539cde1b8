"""The list of recordings: test kind, eccentricity, frequency range and quality.

Files (stepped-sine CSV, UFF, time histories as CSV, TDMS or UFF) and folders of
time-history files are opened with the buttons, the File menu, or dropped onto the main
window; a file that cannot be read gives a dialog naming the problem and the rest are
still added.  The quality column summarises the reduction of time histories (SNR,
distortion, flagged steps) or the noise estimated from stepped-sine data.
"""

from __future__ import annotations

from collections.abc import Sequence

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QColor
from PySide6.QtWidgets import (
    QAbstractItemView,
    QFileDialog,
    QHBoxLayout,
    QHeaderView,
    QPushButton,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from ..project import Project
from .plots import recording_color

__all__ = ["RecordingsPanel", "COLUMNS"]

COLUMNS = ("recording", "test", "data", "eccentricity [mm]", "range [Hz]", "channels",
           "quality")
QUALITY_COLUMN = COLUMNS.index("quality")
FILE_FILTER = ("Recordings (*.csv *.txt *.uff *.unv *.tdms);;"
               "Stepped-sine or time-history CSV (*.csv *.txt);;"
               "Universal file format 58 (*.uff *.unv);;NI TDMS time histories (*.tdms);;"
               "All files (*)")


class RecordingsPanel(QWidget):
    """Table of the project's recordings with Open and Remove."""

    files_requested = Signal(list)  # paths chosen in the file dialog

    def __init__(self, project: Project, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._project = project
        self._filling = False
        self.table = QTableWidget(0, len(COLUMNS))
        self.table.setObjectName("recordings_table")
        self.table.setHorizontalHeaderLabels(COLUMNS)
        self.table.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.table.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        self.table.horizontalHeader().setStretchLastSection(True)
        self.table.verticalHeader().setVisible(False)
        open_button = QPushButton("Open recordings…")
        open_button.setObjectName("open_recordings")
        open_button.setToolTip("Stepped-sine CSV, UFF 58, or time histories (CSV, TDMS, UFF), "
                               "which are reduced to stepped-sine data")
        open_button.clicked.connect(self._choose)
        folder_button = QPushButton("Open time-history folder…")
        folder_button.setObjectName("open_folder")
        folder_button.setToolTip("A folder of sbcore-timehistory CSV files, one per step")
        folder_button.clicked.connect(self.choose_folder)
        import_button = QPushButton("Import other tool's export…")
        import_button.setObjectName("import_export")
        import_button.setToolTip("Testlab, m+p, Dewesoft, LabVIEW or spreadsheet exports "
                                 "(text or .xlsx): map the columns, see the result, import")
        import_button.clicked.connect(self._import_export)
        steps = QPushButton("Time-history steps…")
        steps.setObjectName("show_steps")
        steps.setToolTip("The raw samples of each step of the selected time-history "
                         "recording, with the fitted sine (or double-click its row)")
        steps.clicked.connect(self.show_steps)
        self.table.cellDoubleClicked.connect(lambda row, _col: self.show_steps(row))
        remove = QPushButton("Remove")
        remove.setObjectName("remove_recordings")
        remove.setToolTip("Remove the selected recordings from the project (Delete)")
        remove.clicked.connect(self._remove)
        buttons = QHBoxLayout()
        buttons.addWidget(open_button)
        buttons.addWidget(folder_button)
        buttons.addWidget(import_button)
        buttons.addWidget(steps)
        buttons.addWidget(remove)
        buttons.addStretch(1)
        layout = QVBoxLayout(self)
        layout.addLayout(buttons)
        layout.addWidget(self.table)
        project.recordings_changed.connect(self.refresh)
        project.visibility_changed.connect(self.refresh)
        self.table.itemChanged.connect(self._on_item)
        self.refresh()

    def _on_item(self, item: QTableWidgetItem) -> None:
        """The "shown" box of a recording: hide or show it in every plot."""
        entries = self._project.recordings
        if item.column() != 0 or item.row() >= len(entries) or self._filling:
            return
        self._project.set_recording_shown(entries[item.row()].path,
                                          item.checkState() == Qt.CheckState.Checked)

    def _import_export(self) -> None:
        from .import_dialog import open_import_dialog

        path, _ = QFileDialog.getOpenFileName(
            self, "Import another tool's export", "",
            "Exports (*.csv *.txt *.tsv *.xlsx *.xlsm);;All files (*)")
        if path:
            open_import_dialog(self.window(), path, self._project)

    def refresh(self) -> None:
        self._filling = True
        try:
            self._refresh()
        finally:
            self._filling = False

    def _refresh(self) -> None:
        entries = self._project.recordings
        labels = self._project.recording_labels
        missing = self._project.missing_recordings
        self.table.setRowCount(len(entries) + len(missing))
        for row, (e, label) in enumerate(zip(entries, labels, strict=True)):
            lo, hi = e.frequency_range_hz
            ecc = "—" if e.eccentricity_mm is None else f"{e.eccentricity_mm:g}"
            cells = (label, e.test, e.kind, ecc, f"{lo:g} – {hi:g}",
                     ", ".join(e.channel_names) + (", force" if e.recording.force is not None
                                                   else ""), e.quality)
            for col, text in enumerate(cells):
                item = QTableWidgetItem(text)
                if col == 0:
                    item.setForeground(QColor(recording_color(row)))
                    item.setToolTip(f"{e.path}\nuntick to hide it in every plot")
                    item.setFlags(item.flags() | Qt.ItemFlag.ItemIsUserCheckable)
                    item.setCheckState(Qt.CheckState.Unchecked if e.path in
                                       self._project.hidden_recordings
                                       else Qt.CheckState.Checked)
                if col == QUALITY_COLUMN:
                    item.setToolTip(e.quality_details)
                    if any(q.flags for q in e.step_quality):
                        item.setForeground(QColor("#b00020"))
                self.table.setItem(row, col, item)
        for k, m in enumerate(missing):  # kept by the project, shown so nobody forgets them
            row = len(entries) + k
            cells = (m.name, "—", "missing", "—", "—", "—", f"not read: {m.problem.message}")
            for col, text in enumerate(cells):
                item = QTableWidgetItem(text)
                item.setForeground(QColor("#9e9e9e") if col else QColor("#b00020"))
                item.setToolTip(f"{m.path}\n{m.problem}\nFile → Locate missing recordings… "
                                "or Remove")
                self.table.setItem(row, col, item)

    def _choose(self) -> None:
        paths, _ = QFileDialog.getOpenFileNames(self, "Open recordings", "", FILE_FILTER)
        if paths:
            self.files_requested.emit(list(paths))

    def choose_folder(self) -> None:
        path = QFileDialog.getExistingDirectory(self, "Open a folder of time histories")
        if path:
            self.files_requested.emit([path])

    def _remove(self) -> None:
        rows = sorted({i.row() for i in self.table.selectedIndexes()}, reverse=True)
        loaded = len(self._project.recordings)
        for r in rows:
            if r >= loaded:
                self._project.remove_missing(r - loaded)
            else:
                self._project.remove_recording(r)

    def show_steps(self, row: int | None = None) -> None:
        """Open the step viewer of a time-history recording (the selected one)."""
        from sbcore.errors import InputError

        from .steps import StepViewer

        rows = [row] if isinstance(row, int) else list(self.selected_rows())
        entries = self._project.recordings
        if not rows or rows[0] >= len(entries):
            return
        entry = entries[rows[0]]
        if entry.kind != "time history":
            window = self.window()
            if hasattr(window, "statusBar"):
                window.statusBar().showMessage(f"{entry.name} is stepped-sine data: it has no "
                                               "time history", 5000)
            return
        try:
            self.step_viewer = StepViewer(entry.path, self)
        except InputError as err:
            window = self.window()
            if hasattr(window, "show_errors"):
                window.show_errors("Cannot show the steps", [err])
            return
        self.step_viewer.show()

    def selected_rows(self) -> Sequence[int]:
        return sorted({i.row() for i in self.table.selectedIndexes()})

    def sizeHint(self):  # noqa: N802
        hint = super().sizeHint()
        hint.setWidth(max(hint.width(), 480))
        return hint

