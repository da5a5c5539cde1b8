"""The model page: forms on the left, schematic and modes on the right."""

from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QSplitter, QWidget

from ..project import Project
from .damper_editor import DamperEditor
from .modes import ModesPanel
from .schematic import SchematicView

__all__ = ["ModelTab"]


class ModelTab(QSplitter):
    def __init__(self, project: Project, parent: QWidget | None = None) -> None:
        super().__init__(Qt.Orientation.Horizontal, parent)
        self.editor = DamperEditor(project)
        self.schematic = SchematicView(project)
        self.modes = ModesPanel(project)
        right = QSplitter(Qt.Orientation.Vertical)
        right.addWidget(self.schematic)
        right.addWidget(self.modes)
        right.setSizes([300, 300])
        self.addWidget(self.editor)
        self.addWidget(right)
        self.setStretchFactor(1, 1)
        self.setSizes([470, 900])
