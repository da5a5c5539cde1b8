"""The Batch page, driven as a person does: build a manifest from folders, start it on a
local cluster, watch each job, open a result in the normal pages, export the summary."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QFileDialog, QPushButton

from sbgui.project import Project
from tests.batch.campaign import make_lot

from .interact import click, type_text


def _button(panel, name: str) -> QPushButton:
    button = panel.findChild(QPushButton, name)
    assert button is not None, name
    return button


def _click_row(table, row: int) -> None:
    rect = table.visualRect(table.model().index(row, 0))
    QTest.mouseClick(table.viewport(), Qt.MouseButton.LeftButton, pos=rect.center())


def test_build_run_watch_open_and_export(make_window, half_model, qtbot, tmp_path: Path,
                                         monkeypatch) -> None:
    root = tmp_path / "lab"
    root.mkdir()
    make_lot(root)
    window = make_window(Project(half_model))
    panel = window.batch_panel
    window.tabs.setCurrentWidget(panel)
    model = root / "models" / "sample_half_model.json"
    monkeypatch.setattr(QFileDialog, "getOpenFileName", lambda *a, **k: (str(model), ""))
    click(_button(panel, "batch_choose_model"))
    assert panel.model_edit.text() == str(model)
    panel.kind_combo.setFocus()
    QTest.keyClicks(panel.kind_combo, "fit")
    assert panel.kind_combo.currentText() == "fit"
    type_text(panel.pattern_edit, "cam_*.csv")
    # a folder of folders: one job per sub-folder with cam files (lot1, lot2)
    monkeypatch.setattr(QFileDialog, "getExistingDirectory", lambda *a, **k: str(root))
    click(_button(panel, "batch_add_folders"))
    assert [j.name for j in panel.manifest.jobs] == ["lot1", "lot2"]
    # and a folder of broken recordings
    type_text(panel.pattern_edit, "*.csv")
    monkeypatch.setattr(QFileDialog, "getExistingDirectory", lambda *a, **k: str(root / "broken"))
    click(_button(panel, "batch_add_folders"))
    assert [j.name for j in panel.manifest.jobs] == ["lot1", "lot2", "broken"]
    assert panel.table.rowCount() == 3
    assert panel.table.item(2, 3).text() == "queued"
    # starting without an output folder says so and starts nothing
    click(panel.start_button)
    assert not panel.running
    assert "output folder" in panel.last_error_dialog.text()
    panel.last_error_dialog.close()
    out = tmp_path / "out"
    monkeypatch.setattr(QFileDialog, "getExistingDirectory", lambda *a, **k: str(out))
    click(_button(panel, "batch_choose_out"))
    type_text(panel.workers_spin.lineEdit(), "1")
    assert panel.workers_spin.value() == 1
    click(panel.start_button)
    assert panel.running and panel.cancel_button.isEnabled()
    assert not panel.start_button.isEnabled()
    seen_running = []
    qtbot.waitUntil(lambda: seen_running.append(dict(panel._status)) or not panel.running,
                    timeout=180_000)
    assert any("running" in s.values() for s in seen_running)  # progress per job was shown
    statuses = [panel.table.item(r, 3).text() for r in range(3)]
    assert statuses == ["ok", "ok", "failed"]
    assert "broken/empty.csv: the file is empty" in panel.table.item(2, 6).text()
    assert panel.table.item(0, 5).text().startswith("cost ")
    assert panel.progress.value() == 3
    assert "2 ok, 1 failed" in panel.status_label.text()
    panel.grab().save(str(tmp_path / "batch_page.png"))
    # export the summary
    target = tmp_path / "exported.csv"
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (str(target), ""))
    click(panel.export_button)
    assert target.read_text() == (out / "summary.csv").read_text()
    assert list(pd.read_csv(target)["status"]) == ["ok", "ok", "failed"]
    # open lot2's fit in the normal pages
    _click_row(panel.table, 1)
    assert panel.selected_job() == "lot2"
    click(panel.open_button)
    result = json.loads((out / "lot2" / "RESULT.json").read_text())
    assert window.tabs.tabText(window.tabs.currentIndex()) == "Fit"
    assert len(window.project.recordings) == 2
    assert window.project.latest_fit.parameters == result["parameters"]
    assert window.batch_panel is panel and window.tabs.indexOf(panel) >= 0  # page kept
    # a failed job cannot be opened: a dialog says why
    window.tabs.setCurrentWidget(panel)
    _click_row(panel.table, 2)
    click(panel.open_button)
    assert "failed" in panel.last_error_dialog.text()
    panel.last_error_dialog.close()
    # starting again resumes: the finished jobs are skipped
    click(panel.start_button)
    qtbot.waitUntil(lambda: not panel.running, timeout=180_000)
    assert [panel.table.item(r, 3).text() for r in range(3)] == ["skipped", "skipped", "failed"]


def test_opening_a_malformed_manifest_names_line_and_column(make_window, half_model,
                                                            tmp_path: Path, monkeypatch) -> None:
    bad = tmp_path / "m.csv"
    bad.write_text("job,kind,model,recordings,options\na,fitt,m.json,x.csv,\n")
    window = make_window(Project(half_model))
    panel = window.batch_panel
    window.tabs.setCurrentWidget(panel)
    monkeypatch.setattr(QFileDialog, "getOpenFileName", lambda *a, **k: (str(bad), ""))
    click(_button(panel, "batch_open_manifest"))
    text = panel.last_error_dialog.text()
    assert "Line: 2" in text and "Column: kind" in text and "fitt" in text
    (tmp_path / "lab").mkdir()
    good = make_lot(tmp_path / "lab")
    monkeypatch.setattr(QFileDialog, "getOpenFileName", lambda *a, **k: (str(good), ""))
    click(_button(panel, "batch_open_manifest"))
    assert panel.table.rowCount() == 16
