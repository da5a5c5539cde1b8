"""The diagnosis page's before / after plots work as the Plots page's (issue 12, item 7):
a cursor snapping to the nearest shown point with a readout, a click fixing a reference for
the difference cursor, and per-recording show/hide from the recordings list or a legend."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtTest import QTest

from sbgui.project import Project

REPORT = {
    "format": "sbcore-diagnosis/1", "verdict": "sensor_mass",
    "baseline": {"parameters": {"large.bending_stiffness_Nm2": 1.8}, "error": 0.08},
    "best": {"effect": "sensor_mass", "parameters": {"sensor": "acc2", "mass_kg": 0.02},
             "error": 0.02, "bic": -10.0},
    "candidates": [{"effect": "sensor_mass", "parameters": {"sensor": "acc2", "mass_kg": 0.02},
                    "error": 0.02, "bic": -10.0, "delta_bic": -55.0}],
    "mismatch": [{"dataset": "cam_1p5mm.csv", "channel": "acc2", "f_low_hz": 7.5,
                  "f_high_hz": 9.0, "description": "resonance lower"}],
    "explanation": "The end accelerometer's own mass lowers the first resonance.",
}


@pytest.fixture
def window(make_window, half_model, campaign, tmp_path: Path, qtbot):
    project = Project(half_model)
    project.add_recordings(campaign)
    w = make_window(project)
    w.tabs.setCurrentWidget(w.diagnosis_panel)
    path = tmp_path / "report.json"
    path.write_text(json.dumps(REPORT))
    w.diagnosis_panel.load_report(str(path))
    qtbot.wait(50)  # the plots laid out
    return w


def _points(panel, sensor: str, label: str):
    item = next(i for i in panel.plots[sensor].listDataItems() if i.name() == label)
    x, y = item.getData()
    return item, np.asarray(x, float), np.asarray(y, float)


def _screen(panel, sensor: str, x_view: float, y_view: float) -> QPoint:
    scene = panel.plots[sensor].vb.mapViewToScene(QPointF(x_view, y_view))
    return panel.before_after.mapFromScene(scene)


def test_cursor_snaps_reads_out_and_differences(window, qtbot) -> None:
    panel = window.diagnosis_panel
    label, other = window.project.recording_labels
    _, x, y = _points(panel, "acc2", label)
    _, _, y_other = _points(panel, "acc2", other)
    i = int(np.argmax(np.abs(y - y_other)))  # where the two recordings' points lie apart
    # a second point apart from the other recording's too (the plots share the page's
    # height with the force plot: neighbouring points of two recordings may overlap)
    far = np.abs(np.arange(len(x)) - i) >= 10
    j = int(np.flatnonzero(far)[np.argmax(np.abs(y - y_other)[far])])
    vp = panel.before_after.viewport()
    target = _screen(panel, "acc2", x[i], y[i]) + QPoint(2, 1)  # near the point: snaps
    QTest.mouseMove(vp, target)
    f, value = 10 ** x[i], 10 ** y[i]
    qtbot.waitUntil(lambda: f"f = {f:.3f} Hz" in panel.readout.text(), timeout=2000)
    text = panel.readout.text()
    assert text.startswith(f"acc2 · {label}:")  # the plot and the recording, by name
    assert f"value = {value:.4g}" in text
    QTest.mouseClick(vp, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, target)
    assert panel.cursor.reference is not None
    assert panel.cursor.reference[2] == pytest.approx(f)
    QTest.mouseMove(vp, _screen(panel, "acc2", x[j], y[j]))
    qtbot.waitUntil(lambda: "Δf" in panel.readout.text(), timeout=2000)
    text = panel.readout.text()
    assert f"Δf = {10 ** x[j] - f:+.3f} Hz" in text
    assert f"Δ = {10 ** y[j] - value:+.4g}" in text
    assert f"({20 * np.log10(10 ** y[j] / value):+.2f} dB)" in text


def test_hide_a_recording_in_the_diagnosis_plots_too(window, qtbot) -> None:
    panel = window.diagnosis_panel
    project = window.project
    label = project.recording_labels[0]
    table = window.recordings_panel.table
    cell = table.visualItemRect(table.item(0, 0))
    QTest.mouseClick(table.viewport(), Qt.MouseButton.LeftButton,
                     Qt.KeyboardModifier.NoModifier, QPoint(cell.left() + 10, cell.center().y()))
    path = project.recordings[0].path
    assert path in project.hidden_recordings
    items = panel.visibility.items[0]
    assert len(items) == len(panel.plots) and not any(i.isVisible() for i in items)
    assert all(i.isVisible() for i in panel.visibility.items[1])
    # a hidden recording's points are not snapped to
    _, x, y = _points(panel, "acc2", label)
    vp = panel.before_after.viewport()
    QTest.mouseMove(vp, _screen(panel, "acc2", x[10], y[10]))
    qtbot.waitUntil(lambda: panel.readout.text().startswith("acc2"), timeout=2000)
    assert label not in panel.readout.text()
    # a click on its (real) legend entry shows it again, here and on the Plots page
    legend = panel.plots["acc1"].legend  # one legend, right of the plots
    sample = next(s for s, text in legend.items if text.text == label)
    centre = panel.before_after.mapFromScene(sample.sceneBoundingRect().center())
    QTest.mouseClick(vp, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, centre)
    assert path not in project.hidden_recordings
    assert all(i.isVisible() for i in items)
    window.plots.refresh_now()
    assert all(i.isVisible() for i in window.plots.visibility.items[0])
    # and the legend click hides it in every plot of both pages
    QTest.mouseClick(vp, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, centre)
    assert path in project.hidden_recordings
    assert not any(i.isVisible() for i in items)
    assert not any(i.isVisible() for i in window.plots.visibility.items[0])
