"""The dialog for recordings a project references but could not read.

For each one: **Locate…** (the file where it is now), **Keep as missing** (the project keeps
its path, Save writes it again) or **Remove** (from the project).  Nothing is dropped
without the user saying so.
"""

from __future__ import annotations

from PySide6.QtWidgets import (
    QDialog,
    QDialogButtonBox,
    QFileDialog,
    QGridLayout,
    QLabel,
    QPushButton,
    QVBoxLayout,
    QWidget,
)

from sbcore.errors import InputError

from ..project import Project
from .recordings import FILE_FILTER

__all__ = ["MissingRecordingsDialog"]


class MissingRecordingsDialog(QDialog):
    """Locate / keep / remove, one row per missing recording of ``project``."""

    def __init__(self, project: Project, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("missing_recordings_dialog")
        self.setWindowTitle("Recordings not found")
        self._project = project
        self.rows = QGridLayout()
        self.message = QLabel()
        self.message.setObjectName("missing_message")
        self.message.setWordWrap(True)
        self.message.setStyleSheet("color: #b00020;")
        intro = QLabel("The project refers to recordings that could not be read. Locate "
                       "each one, keep it as missing (the project keeps its path), or "
                       "remove it from the project.")
        intro.setWordWrap(True)
        buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Close)
        buttons.rejected.connect(self.reject)
        buttons.accepted.connect(self.accept)
        layout = QVBoxLayout(self)
        layout.addWidget(intro)
        layout.addLayout(self.rows)
        layout.addWidget(self.message)
        layout.addWidget(buttons)
        self.locate_path = self._ask_path  # replaced by tests (a file dialog is modal)
        self._fill()

    def _fill(self) -> None:
        while self.rows.count():
            item = self.rows.takeAt(0)
            if item.widget() is not None:
                item.widget().deleteLater()
        missing = self._project.missing_recordings
        for i, m in enumerate(missing):
            label = QLabel(f"<b>{m.name}</b><br>{m.path}<br><i>{m.problem.message}</i>")
            label.setWordWrap(True)
            label.setToolTip(str(m.problem))
            self.rows.addWidget(label, i, 0)
            for col, (text, slot, tip) in enumerate((
                    ("Locate…", self.locate, "choose the file where this recording is now"),
                    ("Keep as missing", self.keep, "the project keeps its path; Save writes it"),
                    ("Remove", self.remove, "remove it from the project"))):
                button = QPushButton(text)
                button.setObjectName(f"missing_{i}_{text.split()[0].strip('…').lower()}")
                button.setToolTip(tip)
                button.clicked.connect(lambda _c=False, k=i, f=slot: f(k))
                self.rows.addWidget(button, i, col + 1)
        self._kept: set[str] = getattr(self, "_kept", set())
        if not missing or all(m.path in self._kept for m in missing):
            self.accept()

    def _ask_path(self, name: str) -> str:
        path, _ = QFileDialog.getOpenFileName(self, f"Locate {name}", "", FILE_FILTER)
        return path

    def locate(self, index: int) -> None:
        m = self._project.missing_recordings[index]
        path = self.locate_path(m.name)
        if not path:
            return
        try:
            self._project.locate_missing(index, path)
        except InputError as err:
            self.message.setText(str(err))
            return
        self.message.clear()
        self._fill()

    def keep(self, index: int) -> None:
        self._kept.add(self._project.missing_recordings[index].path)
        self._fill()

    def remove(self, index: int) -> None:
        self._project.remove_missing(index)
        self._fill()
