"""Run a short fit, watch progress, cancel a long one, and check the UI stays responsive."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pytest
from PySide6.QtCore import QElapsedTimer, Qt, QTimer
from PySide6.QtTest import QTest

import sbcore
from sbgui.components.fit_setup import GASettings
from sbgui.project import Project


@pytest.fixture
def fit_project(half_model, campaign) -> Project:
    # start away from the truth so the fit has something to do
    start = sbcore.with_parameters(half_model, {"large.bending_stiffness_Nm2": 2.6,
                                                "large.eta_i_rad_s": 3.0})
    project = Project(start)
    assert project.add_recordings(campaign) == []
    return project


def _settings(project: Project, **changes) -> None:
    setup = project.fit_setup
    project.set_fit_setup(replace(setup, settings=replace(setup.settings, **changes)))


def test_short_fit_reports_progress_and_results(make_window, fit_project, qtbot) -> None:
    _settings(fit_project, population=16, generations=8, seed=3)
    window = make_window(fit_project)
    panel = window.fit_panel
    panel.start_fit()
    assert panel.running and not panel.start_button.isEnabled()
    qtbot.waitUntil(lambda: fit_project.latest_fit is not None and not panel.running,
                    timeout=30_000)
    record = fit_project.latest_fit
    assert not record.stopped and record.seed == 3
    assert panel.updates_received >= 2
    assert panel.progress.value() == panel.progress.maximum()
    assert record.parameters["large.bending_stiffness_Nm2"] == pytest.approx(1.9, rel=0.05)
    assert 0 < record.standard_errors["large.bending_stiffness_Nm2"] < 0.1
    assert panel.results.rowCount() == 2
    assert panel.results.item(0, 3).text().startswith("±")
    assert panel.results.item(0, 1).text() == "N m²"  # units in the result table
    g, c = panel.convergence_curve.getData()
    assert len(g) >= 2 and c[-1] <= c[0]
    panel.apply_button.click()
    assert fit_project.damper == record.model
    fit_project.undo()
    assert fit_project.damper != record.model


def test_cancel_keeps_best_and_ui_stays_responsive(make_window, fit_project, qtbot) -> None:
    _settings(fit_project, population=200, generations=100_000, patience=100_000, seed=1)
    window = make_window(fit_project)
    panel = window.fit_panel
    gaps: list[float] = []
    clock = QElapsedTimer()
    ticker = QTimer()
    ticker.setInterval(10)

    def tick() -> None:
        gaps.append(clock.restart())

    ticker.timeout.connect(tick)
    # as a person does it: open the fit page, see it drawn, press Start (the page's first
    # drawing, 0.1-0.2 s once per session, is not the fit's doing and is not measured)
    bar = window.tabs.tabBar()
    QTest.mouseClick(bar, Qt.MouseButton.LeftButton,
                     pos=bar.tabRect(window.tabs.indexOf(panel)).center())
    qtbot.waitUntil(panel.isVisible, timeout=5_000)
    qtbot.wait(300)
    QTest.mouseClick(panel.start_button, Qt.MouseButton.LeftButton)
    assert panel.running
    clock.start()
    ticker.start()
    # let it run: progress must arrive and be drawn while the event loop keeps ticking
    qtbot.waitUntil(lambda: panel.redraws >= 5 and panel.progress.value() >= 10,
                    timeout=30_000)
    qtbot.wait(500)
    assert panel.running
    assert fit_project.preview is not None  # live model curves
    legend = panel.live.plots["acc1.magnitude"].legend  # one legend per page
    assert "fit (best so far)" in [label.text for _, label in legend.items]
    assert len(panel.live._items["acc2.magnitude/preview"].getData()[0]) > 0  # noqa: SLF001
    t0 = time.perf_counter()
    panel.cancel_button.click()
    qtbot.waitUntil(lambda: not panel.running, timeout=20_000)
    ticker.stop()
    assert time.perf_counter() - t0 < 15.0
    record = fit_project.latest_fit
    assert record is not None and record.stopped
    assert record.parameters["large.bending_stiffness_Nm2"] == pytest.approx(1.9, rel=0.1)
    # the cancelled fit's best stays drawn, labelled as not applied, until Apply or a new fit
    assert fit_project.preview is record.model
    assert fit_project.preview_label == "cancelled fit, best so far (not applied)"
    assert "cancelled" in panel.status.text()
    assert len(gaps) > 20
    # responsive: ticks keep coming at the 10 ms rate almost always, and no stall is long
    # enough to feel like a freeze (the bound leaves room for a loaded 2-core machine)
    ticks = np.array(gaps[1:], dtype=float)
    assert np.percentile(ticks, 95) < 60, f"95 % of event-loop gaps under {np.percentile(ticks, 95)} ms"
    assert ticks.max() < 500, f"event loop blocked for {ticks.max()} ms"


def test_bad_bounds_are_refused(make_window, fit_project) -> None:
    window = make_window(fit_project)
    panel = window.fit_panel
    row = next(i for i, r in enumerate(fit_project.fit_setup.rows)
               if r.name == "large.bending_stiffness_Nm2")
    panel.table.item(row, 2).setText("abc")
    assert "not a number" in panel.status.text()
    panel.table.item(row, 2).setText("100")  # above the upper bound
    assert "lower bound" in panel.status.text()
    assert fit_project.fit_setup.row("large.bending_stiffness_Nm2").lower < 10


def test_fit_without_recordings_says_so(make_window, half_model) -> None:
    window = make_window(Project(half_model))
    window.fit_panel.start_fit()
    assert not window.fit_panel.running
    assert "recording" in window.last_error_dialog.text()


def test_settings_are_kept(fit_project) -> None:
    _settings(fit_project, population=33)
    assert fit_project.fit_setup.settings == GASettings(population=33)
