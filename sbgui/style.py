"""The application's look: style sheet and icons from the bundled ``resources/``."""

from __future__ import annotations

from PySide6.QtGui import QIcon
from PySide6.QtWidgets import QApplication

from sbcore.resources import resource_path

__all__ = ["apply_style", "icon", "STYLE_SHEET"]

STYLE_SHEET = ("style", "sbgui.qss")


def icon(name: str) -> QIcon:
    """The action icon ``resources/icons/<name>.svg`` (an empty icon if it is missing)."""
    path = resource_path("icons", f"{name}.svg")
    return QIcon(str(path)) if path.is_file() else QIcon()


def apply_style(app: QApplication) -> None:
    """Set the application icon and the bundled style sheet."""
    app.setWindowIcon(icon("sbgui"))
    sheet = resource_path(*STYLE_SHEET)
    if sheet.is_file():
        app.setStyleSheet(sheet.read_text(encoding="utf-8"))
