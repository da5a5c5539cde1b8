"""Typed values are taken exactly as typed or refused visibly at the field (issue 12)."""

from __future__ import annotations

import pytest
from PySide6.QtCore import QLocale, QPoint, Qt
from PySide6.QtTest import QTest

import sbcore
from sbgui.components.decimal_input import parse_decimal
from sbgui.project import Project

from .interact import type_number


def _beside(field) -> bool:
    """The message is shown, and right below the line edit (within 60 px)."""
    edit, message = field.edit, field.message
    top = edit.mapTo(field.window(), QPoint(0, edit.height())).y()
    y = message.mapTo(field.window(), QPoint(0, 0)).y()
    return message.isVisible() and 0 <= y - top < 60


@pytest.mark.parametrize(("name", "text", "says"), [
    ("large.mass_per_length_kg_m", "25", "at most 20 kg/m"),  # was silently 2.0
    ("large.length_m", "0,5", "decimal separator"),           # was silently 5.0
    ("large.length_m", "-1", "at least 0.001 m"),             # was reverted silently
    ("large.length_m", "abc", "not a number"),
    ("large.length_m", "0", "at least 0.001 m"),
])
def test_refused_text_stays_with_a_red_frame_and_a_message(make_window, half_model, qtbot,
                                                            name, text, says) -> None:
    window = make_window(Project(half_model))
    window.tabs.setCurrentIndex(0)
    field = window.model_tab.editor.field(name)
    window.model_tab.editor.ensureWidgetVisible(field)
    type_number(field, text)
    assert window.project.damper == half_model  # the model keeps its value
    assert field.edit.text() == text  # what was typed stays, never rescaled
    assert field.invalid
    assert says in field.message.text()
    assert _beside(field)
    QTest.keyClick(field.edit, Qt.Key.Key_Escape)  # Esc brings the model's value back
    assert not field.invalid and not field.message.isVisible()
    assert field.value() == pytest.approx(sbcore.get_parameter(half_model, name))


def test_a_valid_value_is_taken_exactly(make_window, half_model, qtbot) -> None:
    window = make_window(Project(half_model))
    field = window.model_tab.editor.field("large.mass_per_length_kg_m")
    type_number(field, "12.5")
    assert window.project.damper.arm("large").cable.mass_per_length_kg_m == 12.5
    assert not field.invalid


def test_locale_decimal_comma(make_window, half_model, qtbot) -> None:
    QLocale.setDefault(QLocale(QLocale.Language.German, QLocale.Country.Germany))
    try:
        window = make_window(Project(half_model))
        field = window.model_tab.editor.field("large.length_m")
        assert "," in field.edit.text()  # shown with the locale's separator
        type_number(field, "0,11")
        assert window.project.damper.arm("large").cable.length_m == 0.11
        type_number(field, "0.12")  # the point is accepted too
        assert window.project.damper.arm("large").cable.length_m == 0.12
        type_number(field, "1.000,5")  # thousands separators: refused, not 1000.5 or 1.0005
        assert field.invalid and window.project.damper.arm("large").cable.length_m == 0.12
    finally:
        QLocale.setDefault(QLocale.c())


def test_refused_sensor_position_is_explained_beside_its_field(make_window, half_model,
                                                               qtbot) -> None:
    window = make_window(Project(half_model))
    editor = window.model_tab.editor
    name = f"{half_model.sensors[0].name}.position_m"
    field = editor.field(name)
    editor.ensureWidgetVisible(field)
    type_number(field, "0.5")  # beyond the arm's reach: the model refuses it
    assert window.project.damper == half_model
    assert field.invalid and "refused" in field.message.text()
    assert _beside(field)
    # visible in the scroll area's viewport (not ~1000 px below, out of view)
    viewport = editor.viewport()
    y = field.message.mapTo(viewport, QPoint(0, 0)).y()
    assert 0 <= y < viewport.height()


def test_parse_decimal_never_reinterprets() -> None:
    assert parse_decimal("0.5") == 0.5
    assert parse_decimal("−6.5e8") == -6.5e8
    assert parse_decimal("0,5", decimal_point=",") == 0.5
    for text in ("0,5", "1,000", "1e999", "nan", "inf", "", "1..2", "0x10"):
        with pytest.raises(sbcore.InputError):
            parse_decimal(text)
    with pytest.raises(sbcore.InputError, match="at most 20"):
        parse_decimal("25", maximum=20.0)


def test_refused_nonlinear_text_is_marked_beside_its_field(make_window, half_model,
                                                           qtbot) -> None:
    from dataclasses import replace

    from sbcore.nonlinear import StrandFriction

    model = replace(half_model, nonlinear=(StrandFriction("large", 0.25, (0.1,)),))
    window = make_window(Project(model))
    editor = window.model_tab.editor
    qtbot.waitUntil(lambda: editor.nonlinear_labels() != [], timeout=2000)
    edit = editor.nonlinear_widget(0, "thresholds")
    editor.ensureWidgetVisible(edit)
    edit.setFocus()
    QTest.keyClick(edit, Qt.Key.Key_A, Qt.KeyboardModifier.ControlModifier)
    QTest.keyClicks(edit, "0.1/abc")
    QTest.keyClick(edit, Qt.Key.Key_Return)
    assert window.project.damper == model
    assert edit.text() == "0.1/abc"  # kept as typed
    message = editor.findChild(type(editor.message), "nonlinear[0].thresholds.message")
    assert message.isVisible() and "not a number" in message.text()
    top = edit.mapTo(window, QPoint(0, edit.height())).y()
    assert 0 <= message.mapTo(window, QPoint(0, 0)).y() - top < 60
