"""The diagnosis page's ladder: steps with parameters and errors, ticking, the winner per
step highlighted, unexplained regions shaded on the plots, Apply of the ticked steps."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

from PySide6.QtCore import QPoint, Qt
from PySide6.QtTest import QTest

from sbgui.components.results import DiagnosisView
from sbgui.project import Project

REPORT = {
    "format": "sbcore-diagnosis/2", "verdict": "missing_arm",
    "headline": "Two things the model leaves out: the other arm and a sensor's mass.",
    "baseline": {"parameters": {"large.bending_stiffness_Nm2": 1.8}, "error": 0.55},
    "effects": [
        {"effect": "missing_arm", "parameters": {"mass_kg": 0.52, "length_m": 0.071},
         "standard_errors": {"mass_kg": 0.01}, "delta_bic": -5210.4, "error_after": 0.21},
        {"effect": "sensor_mass", "parameters": {"sensor": "acc2", "mass_kg": 0.015},
         "standard_errors": {"mass_kg": 0.002}, "delta_bic": -310.9, "error_after": 0.031},
    ],
    "unexplained": [
        {"dataset": "shaker.csv", "channel": "acc2", "f_low_hz": 62.0, "f_high_hz": 75.0,
         "description": "acc2 alone lags the model: suspect its measurement chain",
         "excess": 37.2}],
    "best": {"effects": ["missing_arm", "sensor_mass"], "parameters": {}, "error": 0.031,
             "bic": -8331.3},
    "candidates": [
        {"effect": "clamp_compliance", "parameters": {}, "error": 0.4, "bic": 1.0,
         "delta_bic": -900.0, "step": 1},
        {"effect": "missing_arm", "parameters": {}, "error": 0.21, "bic": 1.0,
         "delta_bic": -5210.4, "step": 1},
        {"effect": "sensor_mass", "parameters": {}, "error": 0.031, "bic": 1.0,
         "delta_bic": -310.9, "step": 2}],
    "mismatch": [],
    "explanation": "statistics ...",
}


def _click_check(table, row: int) -> None:
    rect = table.visualItemRect(table.item(row, 0))
    QTest.mouseClick(table.viewport(), Qt.MouseButton.LeftButton, pos=QPoint(rect.x() + 10,
                                                                             rect.center().y()))


def test_ladder_from_a_v2_report(make_window, half_model, tmp_path: Path) -> None:
    path = tmp_path / "report.json"
    path.write_text(json.dumps(REPORT))
    window = make_window(Project(half_model))
    panel = window.diagnosis_panel
    window.tabs.setCurrentWidget(panel)
    panel.load_report(str(path))
    view = window.project.diagnosis
    assert isinstance(view, DiagnosisView) and len(view.steps) == 2
    assert panel.ladder.rowCount() == 2
    assert panel.ladder.item(0, 0).text() == "1: missing arm"
    assert "mass_kg = 0.52 ± 0.01" in panel.ladder.item(0, 1).text()
    assert panel.ladder.item(0, 2).text() == "55.0 % → 21.0 %"
    assert panel.ladder.item(1, 2).text() == "21.0 % → 3.1 %"
    assert "missing arm, sensor mass" in panel.verdict.text()
    assert panel.headline.text() == REPORT["headline"]
    # candidates per step by delta BIC, the adopted one of each step highlighted
    assert [panel.candidates.item(r, 0).text() for r in range(3)] == [
        "missing_arm", "clamp_compliance", "sensor_mass"]
    assert panel.candidates.item(0, 0).font().bold()
    assert not panel.candidates.item(1, 0).font().bold()
    assert panel.candidates.item(2, 0).font().bold()
    # the unexplained region: words and a shaded band on acc2's plot
    assert "measurement chain" in panel.unexplained.text()
    assert [name for name, _ in panel.unexplained_items] == ["acc2"]
    lo, hi = panel.unexplained_items[0][1].getRegion()
    assert math.isclose(10 ** lo, 62.0) and math.isclose(10 ** hi, 75.0)
    # a saved project keeps the ladder (format /2)
    again = DiagnosisView.from_report(view.to_report())
    assert again.steps == view.steps and again.unexplained == view.unexplained


def test_apply_the_ticked_steps(make_window, half_model) -> None:
    step1 = half_model.replace_sensor("acc1", mass_kg=0.01)
    final = step1.replace_sensor("acc2", mass_kg=0.02)
    view = replace(DiagnosisView.from_report(REPORT), best_model=final, step_models=(step1,))
    project = Project(half_model)
    window = make_window(project)
    panel = window.diagnosis_panel
    window.tabs.setCurrentWidget(panel)
    project.set_diagnosis(view)
    assert panel.ticked_steps() == 2
    _click_check(panel.ladder, 0)  # unticking the first step unticks the second
    assert panel.ticked_steps() == 0 and not panel.apply_button.isEnabled()
    _click_check(panel.ladder, 0)
    assert panel.ticked_steps() == 1 and panel.apply_button.isEnabled()
    QTest.mouseClick(panel.apply_button, Qt.MouseButton.LeftButton)
    assert project.damper == step1
    project.undo()
    _click_check(panel.ladder, 1)  # ticking the second ticks both: the whole ladder
    assert panel.ticked_steps() == 2
    QTest.mouseClick(panel.apply_button, Qt.MouseButton.LeftButton)
    assert project.damper == final
