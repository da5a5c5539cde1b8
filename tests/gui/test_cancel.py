"""Cancel acts within a second, also inside a harmonic-balance generation; progress shows
elapsed time and an estimate; "cancelling…" is not overwritten (issue 12)."""

from __future__ import annotations

import time
from dataclasses import replace

import pytest
from PySide6.QtCore import Qt

import sbcore
from sbcore.nonlinear import StrandFriction
from sbgui.components.eta import format_duration, progress_text, remaining_s
from sbgui.project import Project

FRICTION = StrandFriction("large", 0.25, (0.08, 0.16, 0.32))


@pytest.mark.parametrize("workers", [1, 2])
def test_cancel_of_a_harmonic_balance_fit_within_a_second(make_window, small_model,
                                                          short_campaign, qtbot, monkeypatch,
                                                          workers) -> None:
    """In the GUI's process (1) and with the population solved by worker processes (2, as
    ``sbgui`` runs on a 2-core machine)."""
    import sbcore.fitting.nonlinear as nl

    monkeypatch.setattr(nl, "_PROCESS_WORKERS", workers)
    start = sbcore.with_parameters(replace(small_model, nonlinear=(FRICTION,)),
                                   {"large.bending_stiffness_Nm2": 2.3})
    project = Project(start)
    project.add_recordings(short_campaign)
    setup = project.fit_setup
    # a generation of 60 members takes several seconds: before, Cancel waited for its end
    project.set_fit_setup(replace(setup, settings=replace(setup.settings, population=60,
                                                          generations=50, seed=3)))
    window = make_window(project)
    panel = window.fit_panel
    window.tabs.setCurrentWidget(panel)
    qtbot.mouseClick(panel.start_button, Qt.MouseButton.LeftButton)
    assert panel.running
    qtbot.wait(1500)  # inside the first (initial population) generation
    assert "elapsed" in panel.status.text()
    qtbot.mouseClick(panel.cancel_button, Qt.MouseButton.LeftButton)
    t0 = time.perf_counter()
    qtbot.wait(400)  # the redraw timer ran: the message is still there
    assert not panel.running or panel.status.text().startswith("cancelling")
    qtbot.waitUntil(lambda: not panel.running, timeout=10_000)
    latency = time.perf_counter() - t0
    print(f"cancel latency {latency:.2f} s")
    assert latency < 1.0
    record = project.latest_fit
    assert record is not None and record.stopped, panel.status.text()
    assert panel.progress.value() < panel.progress.maximum()  # not "100 %"
    assert panel.status.text().startswith("cancelled after")
    assert project.preview_label.startswith("cancelled fit")


def test_progress_shows_elapsed_and_estimate(make_window, half_model, campaign, qtbot) -> None:
    project = Project(half_model)
    project.add_recordings(campaign)
    setup = project.fit_setup
    project.set_fit_setup(replace(setup, settings=replace(setup.settings, population=20,
                                                          generations=400, patience=400)))
    window = make_window(project)
    panel = window.fit_panel
    window.tabs.setCurrentWidget(panel)
    qtbot.mouseClick(panel.start_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: "left" in panel.status.text(), timeout=10_000)
    assert "elapsed" in panel.status.text() and "generation" in panel.status.text()
    qtbot.mouseClick(panel.cancel_button, Qt.MouseButton.LeftButton)
    qtbot.waitUntil(lambda: not panel.running, timeout=10_000)


def test_estimate_words() -> None:
    assert remaining_s(10.0, 2, 10) == 40.0
    assert format_duration(125) == "2 min 05 s" and format_duration(7) == "7 s"
    assert progress_text(10.0, 2, 10) == "elapsed 10 s, about 40 s left"
    assert "estimating" in progress_text(3.0, 0, 10)
