"""Edit a value and see the schematic, the mode list and the curves update."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPointF

import sbcore
from sbgui.project import Project


def _model_curve(window, key: str) -> np.ndarray:
    window.plots.refresh_now()
    plot = window.plots.plots[key]
    curves = [c for c in plot.listDataItems() if c.name() == "model"]
    assert len(curves) == 1
    return np.asarray(curves[0].getData()[1])


def test_edit_stiffness_updates_modes_and_curves(make_window, half_model) -> None:
    window = make_window(Project(half_model))
    before_f = window.model_tab.modes.frequencies_hz.copy()
    before_curve = _model_curve(window, "acc2.magnitude")
    field = window.model_tab.editor.field("large.bending_stiffness_Nm2")
    field.setValue(3.0)
    assert window.project.damper.arm("large").cable.bending_stiffness_Nm2 == pytest.approx(3.0)
    after_f = window.model_tab.modes.frequencies_hz
    assert after_f[0] > before_f[0] * 1.05  # stiffer cable, higher first mode
    assert window.model_tab.modes.frequency_list.item(0).text().endswith(f"{after_f[0]:8.2f} Hz")
    assert not np.allclose(_model_curve(window, "acc2.magnitude"), before_curve)
    window.undo_action.trigger()
    assert window.project.damper == half_model
    assert field.value() == pytest.approx(half_model.arm("large").cable.bending_stiffness_Nm2)


def test_edit_length_redraws_schematic_to_scale(make_window, half_model) -> None:
    window = make_window(Project(half_model))
    schematic = window.model_tab.schematic
    assert schematic.layout_mm.arm("large").cable_length_mm == pytest.approx(95.0)
    window.model_tab.editor.field("large.length_m").setValue(0.12)
    assert schematic.layout_mm.arm("large").cable_length_mm == pytest.approx(120.0)
    # the weight rectangle moved with the cable end
    rects = [i for i in schematic.scene().items() if i.type() == 3 and i.brush().color().name()
             == "#90a4ae"]
    assert rects and min(r.rect().left() for r in rects) == pytest.approx(120.0)


def test_invalid_value_is_refused_with_a_message(make_window, half_model) -> None:
    window = make_window(Project(half_model))
    editor = window.model_tab.editor
    editor.field("large.length_m").setValue(0.03)  # sensor acc2 at 0.095 m is now off the arm
    assert window.project.damper == half_model
    assert "position_m" in editor.message.text()


def test_drag_sensor_moves_it_along_the_arm(make_window, half_model) -> None:
    window = make_window(Project(half_model))
    item = window.model_tab.schematic.sensor_items["acc1"]
    item.setPos(QPointF(30.0, -40.0))  # y is ignored: the mark stays on the arm
    item.setPos(QPointF(60.0, -40.0))
    window.project.end_gesture()
    assert window.project.damper.sensor("acc1").position_m == pytest.approx(0.060)
    assert item.pos().y() == pytest.approx(-1.0)
    item.setPos(QPointF(500.0, 0.0))  # beyond the weight: stops at the arm's end
    reach = half_model.arm("large").cable.length_m + 2 * half_model.arm("large").weight.cg_offset_m
    assert window.project.damper.sensor("acc1").position_m == pytest.approx(reach)
    window.project.undo()  # each drag is one step
    assert window.project.damper.sensor("acc1").position_m == pytest.approx(0.060)
    window.project.undo()
    assert window.project.damper == half_model


def test_mode_animation_runs(make_window, half_model, qtbot) -> None:
    window = make_window(Project(half_model))
    window.tabs.setCurrentIndex(0)
    modes = window.model_tab.modes
    curve = modes._curves["large"][0]  # noqa: SLF001
    first = np.asarray(curve.getData()[1]).copy()
    qtbot.waitUntil(lambda: not np.allclose(np.asarray(curve.getData()[1]), first), timeout=3000)
    modes.frequency_list.setCurrentRow(1)
    assert "Mode 2" in modes.title.text()


def test_change_damping_law_rebuilds_form(make_window, half_model, qtbot) -> None:
    window = make_window(Project(half_model))
    editor = window.model_tab.editor
    combo = editor.findChild(type(editor.findChildren(object)[0]).__mro__[0], "large.damping_law")
    assert combo is not None
    combo.setCurrentIndex(combo.findData("constant"))
    assert isinstance(window.project.damper.arm("large").cable.damping, sbcore.ConstantDamping)
    qtbot.waitUntil(lambda: "large.eta" in editor._fields)  # noqa: SLF001
    assert editor.field("large.eta").value() == pytest.approx(
        6.0 / (2 * np.pi * 10.0), abs=1e-4)
