"""How the GUI tests drive widgets: as a person does, with the mouse and the keyboard."""

from __future__ import annotations

from PySide6.QtCore import QPoint, Qt
from PySide6.QtTest import QTest


def click(widget) -> None:
    """A left click in the middle of ``widget``."""
    QTest.mouseClick(widget, Qt.MouseButton.LeftButton, pos=widget.rect().center())


def type_text(edit, text: str) -> None:
    """Double-click into a line edit, select its text, type ``text``, press Enter."""
    QTest.mouseDClick(edit, Qt.MouseButton.LeftButton, pos=QPoint(5, edit.height() // 2))
    edit.selectAll()
    QTest.keyClicks(edit, text)
    QTest.keyClick(edit, Qt.Key.Key_Return)


def type_number(field, text: str) -> None:
    """Click into a number field, select all with Ctrl+A, type ``text``, press Enter."""
    edit = field.edit
    edit.setFocus()
    QTest.mouseClick(edit, Qt.MouseButton.LeftButton)
    QTest.keyClick(edit, Qt.Key.Key_A, Qt.KeyboardModifier.ControlModifier)
    QTest.keyClicks(edit, text)
    QTest.keyClick(edit, Qt.Key.Key_Return)
