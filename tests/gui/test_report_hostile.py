"""Hostile diagnosis reports opened on the Diagnosis page: one message naming the file, a
dialog, the project's diagnosis unchanged; never a traceback (issue 17's rules for the report
files the GUI opens)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sbgui.project import Project

V2 = {"format": "sbcore-diagnosis/2", "verdict": "none"}
CASES = {
    "nested.json": "[" * 100_000 + "]" * 100_000,
    "huge_integer.json": '{"format": "sbcore-diagnosis/2", "verdict": ' + "9" * 5000 + "}",
    "not_utf8.json": b"\xff\xfe{\x00}",
    "a_list.json": "[1, 2]",
    "truncated.json": json.dumps(V2)[:30],
    "wrong_types.json": json.dumps({**V2, "effects": "x", "baseline": [], "best": 3}),
    "not_finite.json": '{"format": "sbcore-diagnosis/2", "verdict": "none", '
                       '"baseline": {"error": NaN, "parameters": {}}, "best": {"error": 1},'
                       ' "candidates": [], "effects": []}',
    "unknown_format.json": json.dumps({"format": "sbcore-diagnosis/9"}),
    "a_folder": None,
    "empty.json": "",
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_hostile_report_is_refused_with_one_message(make_window, half_model, tmp_path: Path,
                                                      name: str) -> None:
    path = tmp_path / name
    content = CASES[name]
    if content is None:
        path.mkdir()
    elif isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    window = make_window(Project(half_model))
    panel = window.diagnosis_panel
    window.tabs.setCurrentWidget(panel)
    panel.load_report(str(path))  # what "Load report…" calls with the chosen file
    assert window.project.diagnosis is None
    text = panel.status.text()
    assert str(path) in text and "\n" not in text and "Traceback" not in text
    dialog = window.last_error_dialog
    assert dialog is not None and dialog.isVisible()
    dialog.close()
