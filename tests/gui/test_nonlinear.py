"""Models with nonlinear elements: editor, per-recording curves on a worker, apply, files."""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import sbcore
from sbcore.compare import residuals
from sbcore.nonlinear import CubicStiffness, StrandFriction
from sbcore.prediction import predict
from sbgui.components.results import DiagnosisView
from sbgui.project import Project

FRICTION = StrandFriction("large", 0.25, (0.08, 0.16, 0.32))


def _nonlinear(model: sbcore.Damper) -> sbcore.Damper:
    return replace(model, nonlinear=(FRICTION,))


def _data(item) -> tuple[np.ndarray, np.ndarray]:
    """An item's data as set (getData gives log10 values in log mode)."""
    if item.xData is None:
        return np.empty(0), np.empty(0)
    return np.asarray(item.xData, float), np.asarray(item.yData, float)


def _wait_curves(qtbot, plots, timeout: int = 20_000) -> None:
    qtbot.waitUntil(lambda: plots.runner.done and plots.runner.damper is not None,
                    timeout=timeout)
    qtbot.wait(50)  # the throttled redraw after the last result


def test_nonlinear_curves_on_a_worker_equal_predict(make_window, small_model, short_campaign,
                                                    qtbot) -> None:
    project = Project(small_model)
    project.add_recordings(short_campaign)
    window = make_window(project)
    plots = window.plots
    window.tabs.setCurrentWidget(plots)
    qtbot.wait(20)
    assert plots.nonlinear_status.text() == ""
    model = _nonlinear(small_model)
    # the event loop keeps ticking while the harmonic balance runs
    ticks = []
    from PySide6.QtCore import QTimer

    timer = QTimer()
    timer.setInterval(5)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    timer.start()
    project.set_damper(model, "add friction")  # rebuilds the plots (new curves), no solve
    assert plots.runner.busy and plots.runner.results == {}
    t0 = time.perf_counter()
    assert "computing nonlinear curves" in plots.nonlinear_status.text()
    _wait_curves(qtbot, plots)
    timer.stop()
    elapsed = time.perf_counter() - t0
    # no long freeze: the largest gap is the test; the count only asks that the loop kept
    # running (30 % of the 5 ms ticks failed once in CI with other jobs on the 2 cores: 11/12)
    assert len(ticks) >= max(3, int(0.15 * elapsed / 0.005))
    gaps = np.diff(ticks)
    assert gaps.max() < 0.25
    assert plots.runner.jobs_started == 1
    assert "harmonic balance at each recording's level" in plots.nonlinear_status.text()
    for k, entry in enumerate(project.recordings):
        expected = predict(model, entry.recording)
        for name in model.sensor_names:
            x, y = _data(plots._items[f"{name}.magnitude/nl{k}"])
            ok = np.asarray(expected.converged)
            np.testing.assert_allclose(x, expected.frequency_hz)
            np.testing.assert_allclose(np.asarray(y)[ok],
                                       np.abs(expected.acceleration[name])[ok], rtol=1e-9)
        # the residuals come from the same prediction
        for r in residuals(entry.recording, expected):
            _, y = _data(plots._items[f"{r.channel}.residual/rec{k}"])
            np.testing.assert_allclose(np.asarray(y)[ok], r.magnitude_db[ok], rtol=1e-9)
    # the nonlinear curves differ from the linear part (else the test proves nothing)
    rec = project.recordings[1].recording
    linear = sbcore.frequency_response(small_model, rec.frequency_hz).acceleration["acc2"]
    _, nl = _data(plots._items["acc2.magnitude/nl1"])
    assert np.nanmax(np.abs(nl / np.abs(linear) - 1)) > 0.02
    legend = plots.plots[f"{model.sensor_names[0]}.magnitude"].legend
    names = [label.text for _, label in legend.items]
    assert "linear part (small amplitude)" in names
    assert "model at each recording's level" in names


def test_edits_restart_the_job_and_undo_goes_linear(make_window, small_model, short_campaign,
                                                    qtbot) -> None:
    project = Project(_nonlinear(small_model))
    project.add_recordings(short_campaign)
    window = make_window(project)
    plots = window.plots
    window.tabs.setCurrentWidget(plots)
    _wait_curves(qtbot, plots)
    started = plots.runner.jobs_started
    for ei in (2.0, 2.05, 2.1):  # a quick series of edits: one new job
        project.set_damper(sbcore.parameters.with_parameters(
            project.damper, {"large.bending_stiffness_Nm2": ei}), "EI", "EI")
    _wait_curves(qtbot, plots)
    assert plots.runner.jobs_started == started + 1
    expected = predict(project.damper, project.recordings[0].recording)
    _, y = _data(plots._items["acc1.magnitude/nl0"])
    ok = np.asarray(expected.converged)
    np.testing.assert_allclose(np.asarray(y)[ok], np.abs(expected.acceleration["acc1"])[ok],
                               rtol=1e-9)
    project.set_damper(project.damper.linear_part, "linear")
    qtbot.wait(20)
    assert plots.nonlinear_status.text() == ""
    assert "acc1.magnitude/nl0" not in plots._items


def test_apply_diagnosis_with_a_nonlinear_best_model(make_window, small_model, short_campaign,
                                                     qtbot) -> None:
    project = Project(small_model)
    project.add_recordings(short_campaign)
    window = make_window(project)
    best = replace(sbcore.parameters.with_parameters(
        small_model, {"large.bending_stiffness_Nm2": 2.05, "large.eta_i_rad_s": 3.5}),
        nonlinear=(FRICTION,))
    view = DiagnosisView.from_report({
        "format": "sbcore-diagnosis/1", "verdict": "friction_hysteresis",
        "baseline": {"parameters": {}, "error": 0.08},
        "best": {"effect": "friction_hysteresis", "parameters": {"slip_fraction": 0.25},
                 "error": 0.02, "bic": -10.0},
        "candidates": [], "mismatch": [], "explanation": "strand friction"})
    project.set_diagnosis(replace(view, best_model=best))
    panel = window.diagnosis_panel
    window.tabs.setCurrentWidget(panel)
    assert panel.apply_button.isEnabled() and panel.apply_button.text() == "Apply to model"
    panel.apply_button.click()
    assert project.damper.nonlinear == (FRICTION,)
    qtbot.wait(20)
    editor = window.model_tab.editor
    window.tabs.setCurrentWidget(window.model_tab)
    qtbot.waitUntil(lambda: editor.nonlinear_labels() != [], timeout=2000)
    assert editor.nonlinear_labels() == [
        "strand friction on large: 25 % of EI slips, thresholds 0.08/0.16/0.32 1/m"]
    window.tabs.setCurrentWidget(window.plots)
    _wait_curves(qtbot, window.plots)
    assert window.plots.runner.damper == best
    _, y = _data(window.plots._items["acc2.magnitude/nl0"])
    assert np.isfinite(np.asarray(y, float)).any()
    project.undo()
    assert project.damper == small_model


def test_save_open_round_trip(small_model, short_campaign, tmp_path: Path) -> None:
    model = replace(small_model, nonlinear=(FRICTION, CubicStiffness("large", -6.5e8)))
    project = Project(model)
    project.add_recordings(short_campaign)
    path = tmp_path / "nonlinear.sbproj"
    project.save(path)
    assert '"nonlinear"' in path.read_text()
    again, problems = Project.open(path)
    assert not problems
    assert again.damper == model
    assert again.damper.nonlinear == (FRICTION, CubicStiffness("large", -6.5e8))


def test_editor_add_edit_remove_undo(make_window, small_model, qtbot) -> None:
    project = Project(small_model)
    window = make_window(project)
    editor = window.model_tab.editor
    assert editor.nonlinear_labels() == []
    editor.findChild(type(editor.add_nonlinear_buttons["strand_friction"]),
                     "add_strand_friction").click()
    assert project.damper.nonlinear == (StrandFriction("large", 0.2, (0.1,)),)
    qtbot.waitUntil(lambda: len(editor.nonlinear_labels()) == 1, timeout=2000)
    assert editor.nonlinear_labels() == [
        "strand friction on large: 20 % of EI slips, threshold 0.1 1/m"]
    # typed values go through the undo stack; thresholds as the lab writes them
    fraction = editor.nonlinear_widget(0, "slip_fraction")
    fraction.setValue(0.24)
    thresholds = editor.nonlinear_widget(0, "thresholds")
    thresholds.setText("0.08/0.16/0.32")
    thresholds.editingFinished.emit()
    assert project.damper.nonlinear == (StrandFriction("large", 0.24, (0.08, 0.16, 0.32)),)
    assert editor.nonlinear_labels() == [
        "strand friction on large: 24 % of EI slips, thresholds 0.08/0.16/0.32 1/m"]
    # refused values: named in red, never in the model
    before = project.damper
    assert not editor.edit_nonlinear(0, "slip_fraction", "1.5")
    assert "0..1" in editor.message.text()
    thresholds.setText("0.08/-0.1")
    thresholds.editingFinished.emit()
    assert "at least 0" in editor.message.text() and "nonlinear[0].thresholds" in \
        editor.message.text()
    assert not editor.edit_nonlinear(0, "thresholds", "abc")
    assert project.damper == before
    assert thresholds.text() == "abc"  # kept as typed, framed red, the reason below it
    # a cubic spring, with a negative (softening) k3
    editor.add_nonlinear("cubic_stiffness", "large")
    qtbot.waitUntil(lambda: len(editor.nonlinear_labels()) == 2, timeout=2000)
    k3 = editor.nonlinear_widget(1, "k3")
    k3.setText("−6.5e8")
    k3.editingFinished.emit()
    assert project.damper.nonlinear[1] == CubicStiffness("large", -6.5e8)
    assert editor.nonlinear_labels()[1] == "cubic spring on large end node: k3 = −6.5e8 N/m³"
    editor.nonlinear_widget(1, "node").setValue(2)
    assert project.damper.nonlinear[1].node == 2
    assert not editor.edit_nonlinear(1, "node", "9")  # the arm has 4 elements
    assert project.damper.nonlinear[1].node == 2
    # remove, then undo everything step by step
    editor.findChild(type(editor.add_nonlinear_buttons["strand_friction"]),
                     "remove_nonlinear_0").click()
    assert [type(e) for e in project.damper.nonlinear] == [CubicStiffness]
    project.undo()
    assert project.damper.nonlinear[0] == StrandFriction("large", 0.24, (0.08, 0.16, 0.32))
    qtbot.waitUntil(lambda: len(editor.nonlinear_labels()) == 2, timeout=2000)
    while project.can_undo:
        project.undo()
    assert project.damper == small_model
    qtbot.waitUntil(lambda: editor.nonlinear_labels() == [], timeout=2000)
    project.redo()
    assert project.damper.nonlinear == (StrandFriction("large", 0.2, (0.1,)),)


def test_fit_of_a_nonlinear_model_runs_on_harmonic_balance(make_window, small_model,
                                                           short_campaign, qtbot) -> None:
    start = sbcore.parameters.with_parameters(_nonlinear(small_model),
                                              {"large.bending_stiffness_Nm2": 2.3})
    project = Project(start)
    project.add_recordings(short_campaign)
    setup = project.fit_setup
    project.set_fit_setup(replace(setup, settings=replace(setup.settings, population=8,
                                                          generations=3, seed=2)))
    window = make_window(project)
    panel = window.fit_panel
    window.tabs.setCurrentWidget(panel)
    qtbot.wait(300)  # the page's first paint is not part of the fit
    assert panel.model_kind.text().startswith("Model: harmonic balance")
    assert "strand friction on large" in panel.model_kind.text()
    ticks = []
    from PySide6.QtCore import Qt, QTimer

    timer = QTimer()
    timer.setInterval(10)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    timer.start()
    panel.start_fit()
    assert panel.running
    # the live view shows the best so far per recording (harmonic balance, on a worker)
    qtbot.waitUntil(lambda: panel.live.preview_runner.jobs_started >= 1, timeout=30_000)
    qtbot.waitUntil(lambda: project.latest_fit is not None and not panel.running,
                    timeout=60_000)
    timer.stop()
    # the window stayed responsive: no stall long enough to feel like a freeze (the same
    # bound as the linear fit's test; a harmonic-balance fit redraws per-recording curves)
    assert np.diff(ticks).max() < 0.5
    assert panel.updates_received >= 2
    assert panel.progress.value() == panel.progress.maximum()
    record = project.latest_fit
    assert record.model.nonlinear == (FRICTION,)
    # the fitted curve stays drawn when the fit ends, named as not applied (issue 12); the
    # fit's last best model may still be queued behind the preview being solved
    qtbot.waitUntil(lambda: len(_data(panel.live._items["acc2.magnitude/pnl0"])[1]) > 0,
                    timeout=20_000)
    assert project.preview == record.model
    assert project.preview_label == "fit result (not applied)"
    qtbot.mouseClick(panel.apply_button, Qt.MouseButton.LeftButton)
    assert project.preview is None and project.damper == record.model
    panel.live.preview_runner.wait()
    qtbot.wait(50)
    _, y = _data(panel.live._items["acc2.magnitude/pnl0"])
    assert len(y) == 0  # applied: the model's own curves show it
