"""The plots as a lab tool (issue 12): snapping cursor with readout and a difference
cursor, dB/linear, Nyquist view, resonance table, per-recording show/hide in every plot."""

from __future__ import annotations

import numpy as np
import pytest
from PySide6.QtCore import QPoint, QPointF, Qt
from PySide6.QtTest import QTest

from sbcore.response import modes
from sbgui.project import Project


@pytest.fixture
def window(make_window, half_model, campaign):
    project = Project(half_model)
    project.add_recordings(campaign)
    w = make_window(project)
    w.tabs.setCurrentWidget(w.plots)
    w.plots.refresh_now()
    return w


def _screen_point(plots, key: str, x_view: float, y_view: float) -> QPoint:
    plot = plots.plots[key]
    scene = plot.vb.mapViewToScene(QPointF(x_view, y_view))
    view = plots.transmissibility_view
    return view.mapFromScene(scene)


def test_cursor_snaps_to_a_point_and_reads_the_difference(window, qtbot) -> None:
    plots = window.plots
    key = "acc2.magnitude"
    item = next(i for i in plots.plots[key].listDataItems() if i.name() == "cam_0p5mm")
    x, y = item.getData()
    vp = plots.transmissibility_view.viewport()
    target = _screen_point(plots, key, x[10], y[10])
    QTest.mouseMove(vp, target + QPoint(1, 1))  # on the point (within a pixel): it snaps
    f = 10 ** x[10]
    qtbot.waitUntil(lambda: f"f = {f:.3f} Hz" in plots.readout.text(), timeout=2000)
    snapped = plots._snapped  # noqa: SLF001
    assert snapped[1] in window.project.recording_labels  # a measured point, by name
    QTest.mouseClick(vp, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                     target + QPoint(1, 1))
    assert plots.reference is not None and plots.reference[2] == pytest.approx(f)
    other = _screen_point(plots, key, x[20], y[20])
    QTest.mouseMove(vp, other)
    qtbot.waitUntil(lambda: "Δf" in plots.readout.text(), timeout=2000)
    assert f"Δf = {10 ** x[20] - f:+.3f} Hz" in plots.readout.text()


def test_db_toggle(window, qtbot) -> None:
    plots = window.plots
    item = next(i for i in plots.plots["acc2.magnitude"].listDataItems()
                if i.name() == "cam_0p5mm")
    linear = np.asarray(item.yData, float).copy()
    qtbot.mouseClick(plots.decibel, Qt.MouseButton.LeftButton)
    item = next(i for i in plots.plots["acc2.magnitude"].listDataItems()
                if i.name() == "cam_0p5mm")
    np.testing.assert_allclose(item.yData, 20 * np.log10(linear))
    model = plots._items["acc2.magnitude/model"]  # noqa: SLF001
    assert np.nanmax(model.yData) > 5  # dB of a resonance peak, not |T|


def test_nyquist_view_and_resonance_table(window, half_model) -> None:
    plots = window.plots
    assert plots.tabs.tabText(3) == "Nyquist" and plots.tabs.tabText(4) == "Resonances"
    plot = plots.nyquist_plots["acc1"]
    model = next(i for i in plot.listDataItems() if i.name() == "model")
    x, y = model.getData()
    assert np.max(np.hypot(x, y)) > 1.0  # the resonance circle
    rows = plots.resonance_rows
    sources = {r.source for r in rows}
    assert "model" in sources and set(window.project.recording_labels) <= sources
    f1 = modes(half_model).frequency_hz[0]
    model_acc2 = [r for r in rows if r.source == "model" and r.channel == "acc2"]
    assert min(abs(r.frequency_hz - f1) for r in model_acc2) < 0.03 * f1
    assert plots.resonance_table.rowCount() == len(rows)


def test_model_resonances_follow_a_typed_parameter(window, half_model, qtbot) -> None:
    """The table's model rows are the edited model's, not the model the table was built for."""
    import sbcore

    from .interact import type_number

    plots = window.plots
    name = "large.bending_stiffness_Nm2"
    before = [r.frequency_hz for r in plots.resonance_rows if r.source == "model"]
    window.tabs.setCurrentIndex(0)
    field = window.model_tab.editor.field(name)
    window.model_tab.editor.ensureWidgetVisible(field)
    stiffer = 4 * sbcore.get_parameter(half_model, name)
    type_number(field, f"{stiffer:g}")
    assert sbcore.get_parameter(window.project.damper, name) == pytest.approx(stiffer)
    window.tabs.setCurrentWidget(plots)
    expected = modes(window.project.damper).frequency_hz[0]
    qtbot.waitUntil(lambda: any(abs(r.frequency_hz - expected) < 0.03 * expected
                                for r in plots.resonance_rows if r.source == "model"),
                    timeout=5000)
    after = [r.frequency_hz for r in plots.resonance_rows if r.source == "model"]
    assert after != before
    assert plots.resonance_table.rowCount() == len(plots.resonance_rows)


def test_hide_a_recording_in_every_plot(window, qtbot) -> None:
    plots = window.plots
    table = window.recordings_panel.table
    cell = table.visualItemRect(table.item(0, 0))
    box = QPoint(cell.left() + 10, cell.center().y())  # the check box of the first column
    QTest.mouseClick(table.viewport(), Qt.MouseButton.LeftButton,
                     Qt.KeyboardModifier.NoModifier, box)
    path = window.project.recordings[0].path
    assert path in window.project.hidden_recordings
    items = plots._rec_items[0]  # noqa: SLF001
    assert len(items) >= 6 and not any(i.isVisible() for i in items)
    assert all(i.isVisible() for i in plots._rec_items[1])  # noqa: SLF001
    # a click on a legend entry shows it again, in every plot
    legend = plots.plots["acc1.magnitude"].legend
    sample = next(s for s, label in legend.items if label.text == "cam_0p5mm")
    legend.sigSampleClicked.emit(sample.item)
    assert path not in window.project.hidden_recordings
    assert all(i.isVisible() for i in items)


def test_time_history_step_viewer_shows_samples_and_the_fitted_sine(make_window, half_model,
                                                                     qtbot) -> None:
    from pathlib import Path

    from sbgui.panels.steps import fitted_wave

    raw = Path(__file__).resolve().parents[2] / "sample_data" / "raw" / \
        "cam_0p5mm_timehistory.csv"
    project = Project(half_model)
    project.add_recordings([raw])
    window = make_window(project)
    table = window.recordings_panel.table
    assert project.recordings[0].kind == "time history"
    rect = table.visualItemRect(table.item(0, 2))
    QTest.mouseClick(table.viewport(), Qt.MouseButton.LeftButton,
                     Qt.KeyboardModifier.NoModifier, rect.center())  # select the row
    from PySide6.QtWidgets import QPushButton

    qtbot.mouseClick(window.recordings_panel.findChild(QPushButton, "show_steps"),
                     Qt.MouseButton.LeftButton)
    viewer = window.recordings_panel.step_viewer
    assert viewer.isVisible() and viewer.step_box.count() == len(viewer.data.steps) > 1
    viewer.step_box.setCurrentIndex(2)
    step = viewer.data.steps[2]
    # the fitted wave follows the samples: the residual is the fit's small noise
    for name, y in {"reference": step.reference_m_s2, **step.channels}.items():
        fit = viewer.fits[name]
        wave = fitted_wave(fit.harmonics, viewer.frequency_hz, step.time_s)
        y = np.asarray(y, float)
        residual = (y - wave) - np.mean(y - wave)
        assert np.std(residual) < 0.2 * np.std(y), name
    assert "SNR" in viewer.info.text()
    viewer.close()
