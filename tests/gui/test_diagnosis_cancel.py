"""Cancel of a running diagnosis, clicked as a person does: the page stops within seconds,
also inside the harmonic-balance fits of a model with strand friction, and the project's
diagnosis is left as it was (issue 10: progress and cancel per step)."""

from __future__ import annotations

import time
from dataclasses import replace

from PySide6.QtCore import Qt

from sbcore.nonlinear import StrandFriction
from sbgui.project import Project

FRICTION = StrandFriction("large", 0.25, (0.08, 0.16, 0.32))


def _cancel_after(window, qtbot, wait_ms: int) -> float:
    panel = window.diagnosis_panel
    window.tabs.setCurrentWidget(panel)
    qtbot.mouseClick(panel.run_button, Qt.MouseButton.LeftButton)
    assert panel.running
    # the first progress message: the diagnosis is under way (a linear one ends in 1-2 s)
    qtbot.waitUntil(lambda: " — " in panel.status.text() or not panel.running, timeout=10_000)
    qtbot.wait(wait_ms)
    assert panel.running, "the diagnosis ended before Cancel could be clicked"
    assert panel.status.text().startswith("diagnosing")
    qtbot.mouseClick(panel.cancel_button, Qt.MouseButton.LeftButton)
    assert panel.status.text() == "diagnosing: cancelling…"
    t0 = time.perf_counter()
    qtbot.waitUntil(lambda: not panel.running, timeout=30_000)
    latency = time.perf_counter() - t0
    print(f"diagnosis cancel latency {latency:.2f} s")
    assert panel.status.text() == "cancelled"
    assert window.project.diagnosis is None
    assert panel.run_button.isEnabled() and not panel.cancel_button.isEnabled()
    return latency


def test_cancel_of_a_linear_diagnosis(make_window, half_model, campaign, qtbot) -> None:
    project = Project(half_model)
    project.add_recordings(campaign)
    window = make_window(project)
    # the linear diagnosis of this campaign takes 1.3-1.9 s in all (measured): cancel well inside
    assert _cancel_after(window, qtbot, 0) < 5.0


def test_cancel_inside_harmonic_balance_fits(make_window, small_model, short_campaign,
                                             qtbot) -> None:
    project = Project(replace(small_model, nonlinear=(FRICTION,)))
    project.add_recordings(short_campaign)
    window = make_window(project)
    assert _cancel_after(window, qtbot, 3000) < 5.0
