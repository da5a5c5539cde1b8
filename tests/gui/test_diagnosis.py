"""Diagnosis on a worker: verdict, candidates, explanation, before/after, apply."""

from __future__ import annotations

import json
from pathlib import Path

from sbgui.components.results import DiagnosisView
from sbgui.project import Project


def test_run_diagnosis_and_apply(make_window, half_model, campaign, qtbot) -> None:
    project = Project(half_model)
    project.add_recordings(campaign)
    window = make_window(project)
    panel = window.diagnosis_panel
    window.tabs.setCurrentWidget(panel)
    panel.run_button.click()
    assert panel.running
    qtbot.waitUntil(lambda: not panel.running, timeout=60_000)
    view = project.diagnosis
    # the recordings are simulated from the model itself: nothing is missing
    assert view is not None and view.verdict == "none", view.explanation
    assert panel.verdict.text().startswith("Verdict")
    assert panel.candidates.rowCount() == len(view.candidates) > 0
    assert panel.explanation.toPlainText().startswith(view.explanation[:40])
    assert panel.progress.value() == 100
    # nothing to add: Apply says that it takes the refitted values only
    assert panel.apply_button.isEnabled()
    assert panel.apply_button.text() == "Apply refitted values"
    panel.apply_button.click()
    assert project.damper == view.best_model
    project.undo()
    assert project.damper == half_model


def test_load_report_shows_it(make_window, half_model, tmp_path: Path) -> None:
    report = {
        "format": "sbcore-diagnosis/1", "verdict": "sensor_mass",
        "baseline": {"parameters": {"large.bending_stiffness_Nm2": 1.8}, "error": 0.08},
        "best": {"effect": "sensor_mass", "parameters": {"sensor": "acc2", "mass_kg": 0.02},
                 "error": 0.02, "bic": -10.0},
        "candidates": [{"effect": "sensor_mass", "parameters": {"sensor": "acc2",
                                                               "mass_kg": 0.02},
                        "error": 0.02, "bic": -10.0, "delta_bic": -55.0}],
        "mismatch": [{"dataset": "cam_1p5mm.csv", "channel": "acc2", "f_low_hz": 7.5,
                      "f_high_hz": 9.0, "description": "resonance lower"}],
        "explanation": "The end accelerometer's own mass lowers the first resonance.",
    }
    path = tmp_path / "report.json"
    path.write_text(json.dumps(report))
    window = make_window(Project(half_model))
    window.diagnosis_panel.load_report(str(path))
    view = window.project.diagnosis
    assert isinstance(view, DiagnosisView) and view.best.effect == "sensor_mass"
    assert window.diagnosis_panel.candidates.item(0, 1).text() == "-55.0"
    assert not window.diagnosis_panel.apply_button.isEnabled()  # a report has no model
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    window.diagnosis_panel.load_report(str(bad))
    assert "bad.json" in window.diagnosis_panel.status.text()
