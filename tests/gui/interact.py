"""How the GUI tests drive widgets: as a person does, with the mouse and the keyboard."""

from __future__ import annotations

from PySide6.QtCore import QPoint, Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QToolTip


def click(widget) -> None:
    """A left click in the middle of ``widget``."""
    QTest.mouseClick(widget, Qt.MouseButton.LeftButton, pos=widget.rect().center())


def move_in(widget, pos: QPoint, qtbot) -> None:
    """Hide any tooltip; the mouse comes onto ``widget`` (from 6 px to the left of
    ``pos``) and rests at ``pos``: a single move to where an earlier test left the cursor
    sends no event, and no tooltip comes."""
    QToolTip.hideText()
    QTest.mouseMove(widget, pos - QPoint(6, 0))
    qtbot.wait(50)
    QTest.mouseMove(widget, pos)


def hover(widget, pos: QPoint, qtbot, timeout_ms: int = 5000) -> str:
    """:func:`move_in` and wait for a tooltip; its text."""
    move_in(widget, pos, qtbot)
    qtbot.waitUntil(QToolTip.isVisible, timeout=timeout_ms)
    return QToolTip.text()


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


def controls_without_tooltip(root) -> list[str]:
    """The buttons, fields, boxes and spin boxes shown in ``root`` that have no tooltip."""
    from PySide6.QtWidgets import QAbstractButton, QAbstractSpinBox, QComboBox, QLineEdit

    missing = []
    for kind in (QAbstractButton, QLineEdit, QComboBox, QAbstractSpinBox):
        for w in root.findChildren(kind):
            if isinstance(w, QLineEdit) and isinstance(w.parent(), (QComboBox, QAbstractSpinBox)):
                continue  # the editor inside a combo or spin box: the box has the tooltip
            if w.objectName().startswith("qt_"):
                continue  # Qt's own parts (a table's corner button)
            if w.isVisibleTo(root) and not w.toolTip().strip():
                label = w.objectName() or (w.text() if hasattr(w, "text") else "")
                missing.append(f"{type(w).__name__} {label!r}")
    return missing
