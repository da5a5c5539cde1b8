"""The "On the line" page, driven as a person does: type, click, wait, look."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from sbcore.nonlinear import StrandFriction
from sbcore.span import FrequencyGrid, solve_span
from sbgui.project import Project

from .interact import click, type_text


def _short(project: Project) -> None:
    """Fewer frequencies and distances: the tests stay fast."""
    state = project.span
    case = dataclasses.replace(state.case, frequencies=FrequencyGrid(5.0, 30.0, 1.0))
    project.set_span(dataclasses.replace(state.with_case(case), positions_m=(0.6, 2.0, 0.2)))


def test_edit_compute_plot_and_report(make_window, half_model, qtbot, tmp_path: Path, monkeypatch) -> None:
    project = Project(half_model)
    window = make_window(project)
    panel = window.span_panel
    window.tabs.setCurrentWidget(panel)
    assert any("Aster 570" in panel.conductor_combo.itemText(i) for i in range(panel.conductor_combo.count()))
    _short(project)
    type_text(panel.fields["tension_percent_rts"], "20")
    assert project.span.case.tension_N == np.float64(0.2 * 185300.0)
    assert project.dirty
    type_text(panel.fields["damper_positions_m"], "1.1, 1.1")
    assert project.span.case.damper_positions_m == (1.1, 1.1)
    click(panel.compute_button)
    assert panel.running
    qtbot.waitUntil(lambda: not panel.running, timeout=60_000)
    assert panel.status.text() == "done"
    expected = solve_span(project.span.case, half_model)
    x, y = panel.strain_damped.getData()
    np.testing.assert_allclose(y, expected.strain_pkpk, rtol=1e-9)
    assert panel.strain_limit.getData()[1][0] == 150.0
    assert len(panel.position_curve.getData()[0]) == 8
    assert "worst clamp strain" in panel.verdict.text()
    panel.grab().save(str(tmp_path / "span_page.png"))
    # the PDF report, on a worker
    target = tmp_path / "span.pdf"
    from PySide6.QtWidgets import QFileDialog

    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (str(target), "PDF (*.pdf)"))
    click(panel.report_button)
    qtbot.waitUntil(lambda: panel.last_report is not None, timeout=30_000)
    assert target.read_bytes().startswith(b"%PDF")


def test_bad_value_shows_a_dialog_and_keeps_the_case(make_window, half_model, qtbot) -> None:
    project = Project(half_model)
    window = make_window(project)
    panel = window.span_panel
    window.tabs.setCurrentWidget(panel)
    before = project.span.case
    type_text(panel.fields["span_m"], "-5")
    assert project.span.case == before
    box = window.last_error_dialog
    assert box is not None and "span_m" in box.text() and "positive" in box.text()
    assert panel.fields["span_m"].text() == "350"
    box.close()
    type_text(panel.fields["diameter_m"], "thick")
    assert "'thick' is not a number" in window.last_error_dialog.text()
    assert project.span.case == before


def test_library_edits_are_saved_in_the_project(make_window, half_model, qtbot, tmp_path: Path) -> None:
    project = Project(half_model)
    window = make_window(project)
    panel = window.span_panel
    window.tabs.setCurrentWidget(panel)
    n = len(project.span.cases)
    click(panel.copy_button)
    assert len(project.span.cases) == n + 1 and project.span.selected == n
    type_text(panel.fields["name"], "My line")
    type_text(panel.fields["span_m"], "420")
    path = tmp_path / "p.sbproj"
    project.save(path)
    again, problems = Project.open(path)
    assert not problems
    assert again.span.case.name == "My line" and again.span.case.span_m == 420.0
    assert len(again.span.cases) == n + 1
    # a project that never opened the page keeps its file as before
    plain = tmp_path / "plain.sbproj"
    Project(half_model).save(plain)
    assert '"span"' not in plain.read_text()


def test_cancel_keeps_the_balance(make_window, half_model, qtbot) -> None:
    friction = dataclasses.replace(half_model, nonlinear=(StrandFriction("large", 0.5, 0.05),))
    project = Project(friction)
    window = make_window(project)
    panel = window.span_panel
    window.tabs.setCurrentWidget(panel)
    _short(project)
    # 1400 distances with friction: the sweep is still running when Cancel is clicked
    project.set_span(dataclasses.replace(project.span, positions_m=(0.6, 2.0, 0.001)))
    click(panel.compute_button)
    qtbot.waitUntil(lambda: panel.result is not None or not panel.running, timeout=60_000)
    assert panel.running, "the sweep ended before Cancel could be clicked"
    click(panel.cancel_button)
    qtbot.waitUntil(lambda: not panel.running, timeout=20_000)
    assert panel.result is not None and panel.result.converged.all()
    assert panel.sweep is None
    assert panel.status.text().startswith("cancelled")


def test_opening_the_page_does_not_change_the_project_file(make_window, half_model, tmp_path: Path) -> None:
    project = Project(half_model)
    window = make_window(project)
    window.tabs.setCurrentWidget(window.span_panel)
    assert not project.dirty
    path = tmp_path / "p.sbproj"
    project.save(path)
    assert '"span"' not in path.read_text()
