"""Apply merges a result into the model as it is now (issue 12): edits made while the job
ran stay, a parameter both fitted and edited asks, a per-recording result asks."""

from __future__ import annotations

from dataclasses import replace

import pytest
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QDialogButtonBox

import sbcore
from sbgui.components.merge import plan_fit_merge, plan_model_merge
from sbgui.components.results import FitRecord
from sbgui.project import Project

from .interact import type_number

EI, ETA, MASS = "large.bending_stiffness_Nm2", "large.eta_i_rad_s", "large.mass_kg"


def _record(start: sbcore.Damper, parameters: dict[str, float]) -> FitRecord:
    shared = {k: v for k, v in parameters.items() if "[" not in k}
    return FitRecord(parameters, {k: 0.01 for k in parameters}, 1.0, 100, 1,
                     sbcore.with_parameters(start, shared), start_model=start)


def test_plan_three_way(half_model: sbcore.Damper) -> None:
    current = sbcore.with_parameters(half_model, {MASS: 0.8, ETA: 4.0})
    plan = plan_fit_merge(half_model, current, {EI: 2.2, ETA: 3.1})
    assert plan.updates == {EI: 2.2}  # untouched by the user: takes the fit
    assert [(c.name, c.current, c.proposed) for c in plan.conflicts] == [(ETA, 4.0, 3.1)]
    merged = plan.apply(current)
    assert sbcore.get_parameter(merged, MASS) == 0.8  # the edit made meanwhile stays
    assert sbcore.get_parameter(merged, EI) == 2.2
    assert sbcore.get_parameter(merged, ETA) == 4.0  # conflict, no choice: yours
    assert sbcore.get_parameter(plan.apply(current, {ETA: 3.1}), ETA) == 3.1


def test_plan_of_a_diagnosis_keeps_edits_and_adds_elements(half_model) -> None:
    from sbcore.nonlinear import StrandFriction

    found = replace(sbcore.with_parameters(half_model, {EI: 2.05}),
                    nonlinear=(StrandFriction("large", 0.25, (0.1,)),))
    current = sbcore.with_parameters(half_model, {MASS: 0.9})
    plan = plan_model_merge(half_model, current, found)
    merged = plan.apply(current)
    assert merged.nonlinear == found.nonlinear and not plan.needs_questions
    assert sbcore.get_parameter(merged, MASS) == 0.9
    assert sbcore.get_parameter(merged, EI) == 2.05


def test_apply_keeps_edits_made_while_the_fit_ran(make_window, half_model, qtbot) -> None:
    """Before: Apply replaced the model by the fit's, reverting the edit of the mass."""
    project = Project(half_model)
    window = make_window(project)
    editor = window.model_tab.editor
    type_number(editor.field(MASS), "0.77")  # typed while the fit "ran"
    project.add_fit(_record(half_model, {EI: 2.3, ETA: 3.3}))
    window.tabs.setCurrentWidget(window.fit_panel)
    qtbot.mouseClick(window.fit_panel.apply_button, Qt.MouseButton.LeftButton)
    d = project.damper
    assert sbcore.get_parameter(d, MASS) == 0.77
    assert sbcore.get_parameter(d, EI) == 2.3 and sbcore.get_parameter(d, ETA) == 3.3
    project.undo()  # one undo step
    assert sbcore.get_parameter(project.damper, EI) == sbcore.get_parameter(half_model, EI)
    assert sbcore.get_parameter(project.damper, MASS) == 0.77


@pytest.mark.parametrize("pick", ["result", "yours"])
def test_a_parameter_fitted_and_edited_asks(make_window, half_model, qtbot, pick) -> None:
    project = Project(half_model)
    window = make_window(project)
    type_number(window.model_tab.editor.field(EI), "2.5")
    project.add_fit(_record(half_model, {EI: 2.3, ETA: 3.3}))
    window.tabs.setCurrentWidget(window.fit_panel)
    qtbot.mouseClick(window.fit_panel.apply_button, Qt.MouseButton.LeftButton)
    dialog = window.fit_panel.merge_dialog
    assert dialog.isVisible()
    combo = dialog.combos[EI]
    if pick == "yours":
        combo.setFocus()
        QTest.keyClick(combo, Qt.Key.Key_Down)
    ok = dialog.findChild(QDialogButtonBox).button(QDialogButtonBox.StandardButton.Ok)
    qtbot.mouseClick(ok, Qt.MouseButton.LeftButton)
    ei = sbcore.get_parameter(project.damper, EI)
    assert ei == (2.3 if pick == "result" else 2.5)
    assert sbcore.get_parameter(project.damper, ETA) == 3.3


def test_a_per_recording_result_asks_which_recording(make_window, half_model, qtbot) -> None:
    """Before: the first recording's value was applied silently."""
    project = Project(half_model)
    window = make_window(project)
    project.add_fit(_record(half_model, {f"{EI}[cam 0.5 mm]": 2.1, f"{EI}[cam 1.5 mm]": 1.8,
                                         ETA: 3.3}))
    window.tabs.setCurrentWidget(window.fit_panel)
    qtbot.mouseClick(window.fit_panel.apply_button, Qt.MouseButton.LeftButton)
    dialog = window.fit_panel.merge_dialog
    combo = dialog.combos[EI]
    assert [combo.itemText(i).split(":")[0] for i in range(combo.count())][1:] == \
        ["cam 0.5 mm", "cam 1.5 mm"]
    combo.setFocus()
    QTest.keyClick(combo, Qt.Key.Key_Down)
    QTest.keyClick(combo, Qt.Key.Key_Down)  # the 1.5 mm recording
    qtbot.mouseClick(dialog.findChild(QDialogButtonBox).button(
        QDialogButtonBox.StandardButton.Ok), Qt.MouseButton.LeftButton)
    assert sbcore.get_parameter(project.damper, EI) == 1.8
    assert sbcore.get_parameter(project.damper, ETA) == 3.3
