"""Error dialogs for bad input: they name the file, line, column or field, and return."""

from __future__ import annotations

from collections.abc import Sequence

from PySide6.QtWidgets import QMessageBox, QWidget

from sbcore.errors import InputError

__all__ = ["input_error_dialog", "describe"]


def describe(err: InputError) -> str:
    """Where (file, line, column, field) and what, on separate lines."""
    parts = []
    if err.file:
        parts.append(f"File: {err.file}")
    if err.line is not None:
        parts.append(f"Line: {err.line}")
    if err.column:
        parts.append(f"Column: {err.column}")
    if err.field:
        parts.append(f"Field: {err.field}")
    parts.append(f"Problem: {err.message}")
    return "\n".join(parts)


def input_error_dialog(parent: QWidget | None, title: str,
                       errors: Sequence[InputError]) -> QMessageBox:
    """Show a window-modal, non-blocking warning for ``errors``; returns the box."""
    box = QMessageBox(QMessageBox.Icon.Warning, title,
                      "\n\n".join(describe(e) for e in errors), QMessageBox.StandardButton.Ok,
                      parent)
    box.setObjectName("input_error_dialog")
    box.open()
    return box
