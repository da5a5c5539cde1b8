"""A diagnosis report opened from its file is applied exactly as the run that wrote it.

``sbcore diagnose`` writes the models with the report (the engineer's model, the model
after each step, the final one).  Loaded with the page's "Load report…" button, Apply adopts
the whole ladder or the ticked steps, and the model is the one the live run's Apply gives.
A hostile report says why on the page and changes nothing.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest
from PySide6.QtCore import QPoint, Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QFileDialog

from sbcore.diagnosis import diagnose
from sbgui.project import Project
from sbgui.workers import diagnosis_view

from ..diagnosis.ladder_suite import CASES


@pytest.fixture(scope="module")
def diagnosed():
    """Two steps (a sensor mass and a clamp spring left out of the model)."""
    case = next(c for c in CASES if c.name == "pair_sensor_mass+clamp_compliance")
    d = diagnose(case.model, case.recordings(), seed=1)
    assert len(d.steps) == 2, d.effects
    return case.model, d


def _click(widget) -> None:
    QTest.mouseClick(widget, Qt.MouseButton.LeftButton)


def _click_check(table, row: int) -> None:
    rect = table.visualItemRect(table.item(row, 0))
    QTest.mouseClick(table.viewport(), Qt.MouseButton.LeftButton,
                     pos=QPoint(rect.x() + 10, rect.center().y()))


def _page(make_window, model):
    project = Project(model)
    window = make_window(project)
    panel = window.diagnosis_panel
    window.tabs.setCurrentWidget(panel)
    return project, panel


def _applied(project, panel, steps: int | None = None):
    """Apply (all steps, or tick only the first ``steps``); the model it gives; undone."""
    if steps is not None:
        _click_check(panel.ladder, steps)  # unticking a step unticks the ones after it
        assert panel.ticked_steps() == steps
    assert panel.apply_button.isEnabled()
    _click(panel.apply_button)
    model = project.damper
    project.undo()
    if steps is not None:
        _click_check(panel.ladder, panel.ladder.rowCount() - 1)  # all ticked again
    return model


def test_a_loaded_report_applies_like_the_live_run(make_window, diagnosed, tmp_path: Path,
                                                   monkeypatch) -> None:
    model, d = diagnosed
    # the live run's view, as the page's diagnosis job hands it over
    project, panel = _page(make_window, model)
    project.set_diagnosis(replace(diagnosis_view(d), start_model=model))
    live_all, live_first = _applied(project, panel), _applied(project, panel, 1)
    assert live_all == d.best_model and live_first == d.steps[0].model
    # the report file, opened with the button as a person does
    path = tmp_path / "REPORT.json"
    d.write(path)
    project, panel = _page(make_window, model)
    monkeypatch.setattr(QFileDialog, "getOpenFileName",
                        staticmethod(lambda *a, **k: (str(path), "")))
    _click(panel.load_button)
    view = project.diagnosis
    assert view is not None and [e.effect for e in view.steps] == list(d.effects)
    assert panel.ladder.rowCount() == 2 and panel.apply_button.isEnabled()
    assert _applied(project, panel) == live_all
    assert _applied(project, panel, 1) == live_first
    assert project.damper == model  # undone
    # a saved project keeps what Apply needs
    again = type(view).from_report(view.to_report())
    assert again.step_models == view.step_models and again.start_model == model


@pytest.mark.parametrize("breakage", ["nan_in_a_model", "model_is_a_list", "effect_missing"])
def test_a_hostile_report_is_refused_on_the_page(make_window, diagnosed, tmp_path: Path,
                                                 breakage: str) -> None:
    model, d = diagnosed
    rep = d.to_dict()
    field = {"nan_in_a_model": "effects[1].model_after.clamp.mass_kg",
             "model_is_a_list": "effects[0].model_after",
             "effect_missing": "effects[1].effect"}[breakage]
    if breakage == "nan_in_a_model":
        rep["effects"][1]["model_after"]["clamp"]["mass_kg"] = float("nan")
    elif breakage == "model_is_a_list":
        rep["effects"][0]["model_after"] = [1, 2]
    else:
        del rep["effects"][1]["effect"]
    path = tmp_path / "hostile.json"
    path.write_text(json.dumps(rep))
    project, panel = _page(make_window, model)
    panel.load_report(str(path))
    assert project.diagnosis is None and not panel.apply_button.isEnabled()
    assert "hostile.json" in panel.status.text() and field in panel.status.text()
