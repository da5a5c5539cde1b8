"""Diagnosis page, nonlinear best model: one "after" curve per recording, from a worker."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

import sbcore
from sbcore.nonlinear import StrandFriction
from sbcore.prediction import predict
from sbgui.components.results import DiagnosisView
from sbgui.project import Project

FRICTION = StrandFriction("large", 0.25, (0.08, 0.16, 0.32))


def _view(best: sbcore.Damper, verdict: str) -> DiagnosisView:
    view = DiagnosisView.from_report({
        "format": "sbcore-diagnosis/1", "verdict": verdict,
        "baseline": {"parameters": {}, "error": 0.08},
        "best": {"effect": verdict, "parameters": {}, "error": 0.02, "bic": -10.0},
        "candidates": [], "mismatch": [], "explanation": verdict})
    return replace(view, best_model=best)


def _data(item) -> tuple[np.ndarray, np.ndarray]:
    """An item's data as set (getData gives log10 values in log mode)."""
    if item.xData is None:
        return np.empty(0), np.empty(0)
    return np.asarray(item.xData, float), np.asarray(item.yData, float)


def test_nonlinear_after_curves_per_recording_equal_predict(make_window, small_model,
                                                            short_campaign, qtbot) -> None:
    project = Project(small_model)
    project.add_recordings(short_campaign)
    window = make_window(project)
    panel = window.diagnosis_panel
    window.tabs.setCurrentWidget(panel)
    best = replace(small_model, nonlinear=(FRICTION,))
    project.set_diagnosis(_view(best, "friction_hysteresis"))
    runner = panel.after_runner
    assert runner.busy  # solved on a worker, not in the slot
    assert "computing the 'after' curves" in panel.after_status.text()
    qtbot.waitUntil(lambda: runner.done and runner.damper == best, timeout=30_000)
    qtbot.wait(50)  # the throttled redraw after the last result
    assert "harmonic balance at each recording's level" in panel.after_status.text()
    n = len(project.recordings)
    assert {k for _, k in panel.after_curves} == set(range(n))
    for k, entry in enumerate(project.recordings):
        expected = predict(best, entry.recording)
        ok = np.asarray(expected.converged, dtype=bool)
        assert ok.any()
        for name in best.sensor_names:
            x, y = _data(panel.after_curves[(name, k)])
            np.testing.assert_allclose(x, expected.frequency_hz)
            np.testing.assert_allclose(y[ok], np.abs(expected.acceleration[name])[ok],
                                       rtol=1e-9)
    # the per-recording curves differ from the linear response (else this proves nothing)
    rec = project.recordings[1].recording
    linear = np.abs(sbcore.frequency_response(best, rec.frequency_hz).acceleration["acc2"])
    _, y = _data(panel.after_curves[("acc2", 1)])
    assert np.nanmax(np.abs(y / linear - 1)) > 0.02
    # dashed, in the recording's colour; one legend entry
    from PySide6.QtCore import Qt

    from sbgui.panels.plots import recording_color

    pen = panel.after_curves[("acc2", 1)].opts["pen"]
    assert pen.style() == Qt.PenStyle.DashLine
    assert pen.color().name().lower() == recording_color(1).lower()
    plot = panel.before_after.getItem(0, 0)
    names = [label.text for _, label in plot.legend.items]
    assert names.count("after, at each recording's level") == 1

    # a linear best model: one linear "after" curve, no worker
    project.set_diagnosis(_view(small_model, "none"))
    assert panel.after_curves == {} and not runner.busy and runner.damper is None
    assert panel.after_status.text() == ""
    names = [label.text for _, label in panel.before_after.getItem(0, 0).legend.items]
    assert "after (with found physics)" in names
