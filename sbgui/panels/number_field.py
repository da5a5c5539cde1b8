"""A number field that never changes what was typed behind the user's back.

The text is read by :func:`sbgui.components.decimal_input.parse_decimal` when editing
ends (Enter or leaving the field): a value it refuses — not a number, out of range, or
refused by the model — is kept as typed, the field gets a red frame and the reason stands
right beside it; the model keeps its value.  Esc brings back the model's value; Up/Down
step by the field's step.
"""

from __future__ import annotations

import math

from PySide6.QtCore import QLocale, Qt, Signal
from PySide6.QtWidgets import QHBoxLayout, QLabel, QLineEdit, QVBoxLayout, QWidget

from sbcore.errors import InputError

from ..components.decimal_input import format_decimal, parse_decimal

__all__ = ["NumberField", "decimal_point"]


def decimal_point() -> str:
    """The decimal separator of the user's locale."""
    return QLocale().decimalPoint() or "."


class NumberField(QWidget):
    """Line edit + unit + message; emits ``edited(name, value)`` for an accepted number.

    Parameters
    ----------
    name : str
        The parameter name (``large.length_m``); also the object name.
    unit : str
    minimum, maximum : float
        Inclusive limits in ``unit``; a value outside is refused, never clamped.
    step : float
        Up/Down arrow step.
    digits : int
        Significant digits shown.
    tooltip : str
    """

    edited = Signal(str, float)

    def __init__(self, name: str, unit: str, minimum: float, maximum: float, step: float,
                 digits: int = 6, tooltip: str = "", parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.name = name
        self.setObjectName(name)
        self.unit_text = unit
        self.minimum, self.maximum, self.step, self.digits = minimum, maximum, step, digits
        self._value = math.nan
        self.edit = QLineEdit()
        self.edit.setObjectName(f"{name}.text")
        self.edit.setProperty("invalid", False)
        limits = f"{minimum:g} … {maximum:g} {unit}".rstrip()
        self.edit.setToolTip(f"{tooltip + chr(10) if tooltip else ''}{name}: {limits}; "
                             "Enter applies, Esc restores, Up/Down step")
        self.edit.editingFinished.connect(self.commit)
        self.edit.installEventFilter(self)
        self.unit = QLabel(unit)
        self.unit.setMinimumWidth(40)
        self.message = QLabel()
        self.message.setObjectName(f"{name}.message")
        self.message.setProperty("role", "field_message")
        self.message.setStyleSheet("color: #b00020;")
        self.message.setWordWrap(True)
        self.message.hide()
        row = QHBoxLayout()
        row.setContentsMargins(0, 0, 0, 0)
        row.addWidget(self.edit, 1)
        row.addWidget(self.unit)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.setSpacing(1)
        layout.addLayout(row)
        layout.addWidget(self.message)
        self.setFocusProxy(self.edit)

    # --- model -> view ------------------------------------------------------------
    def value(self) -> float:
        """The model's value the field shows (not a refused text)."""
        return self._value

    def show_value(self, value: float) -> None:
        """Show the model's ``value``; clears a refusal."""
        self._value = float(value)
        self.edit.setText(format_decimal(value, decimal_point=decimal_point(),
                                         digits=self.digits))
        self.clear_error()

    @property
    def invalid(self) -> bool:
        return bool(self.edit.property("invalid"))

    def show_error(self, message: str, text: str | None = None) -> None:
        """Red frame and ``message`` beside the field; ``text`` (what was typed) stays."""
        if text is not None:
            self.edit.setText(text)
        self.edit.setProperty("invalid", True)
        self.edit.setStyleSheet("border: 2px solid #b00020; background: #fff3f3;")
        self.message.setText(message)
        self.message.show()

    def clear_error(self) -> None:
        if self.invalid or self.message.isVisible():
            self.edit.setProperty("invalid", False)
            self.edit.setStyleSheet("")
            self.message.clear()
            self.message.hide()

    # --- view -> model ------------------------------------------------------------
    def setValue(self, value: float) -> None:  # noqa: N802 (the spin box API scripts use)
        """Type ``value`` and press Enter."""
        self.edit.setText(format_decimal(value, decimal_point=decimal_point(), digits=12))
        self.commit()

    def commit(self) -> None:
        text = self.edit.text()
        try:
            value = parse_decimal(text, decimal_point=decimal_point(), minimum=self.minimum,
                                  maximum=self.maximum, unit=self.unit_text, field=self.name)
        except InputError as err:
            self.show_error(err.message, text)
            return
        if value == self._value and not self.invalid:
            return
        self.clear_error()
        self.edited.emit(self.name, value)

    def eventFilter(self, obj, event) -> bool:  # noqa: N802
        from PySide6.QtCore import QEvent

        if obj is self.edit and event.type() == QEvent.Type.ShortcutOverride \
                and event.key() == Qt.Key.Key_Escape:
            event.accept()  # Esc restores this field (not the window's Cancel shortcut)
            return True
        if obj is self.edit and event.type() == QEvent.Type.KeyPress:
            key = event.key()
            if key == Qt.Key.Key_Escape:
                self.show_value(self._value)
                return True
            if key in (Qt.Key.Key_Up, Qt.Key.Key_Down) and math.isfinite(self._value):
                sign = 1 if key == Qt.Key.Key_Up else -1
                target = min(max(self._value + sign * self.step, self.minimum), self.maximum)
                self.setValue(round(target, 12))
                return True
        return super().eventFilter(obj, event)
