"""Save changes? on close / New / Open; arms and sensors added and removed (undoable);
the bundled sample project; exports through sbcore.atomic."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QApplication, QMessageBox, QPushButton

from sbgui.project import Project

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"
Btn = QMessageBox.StandardButton


def _edit(window) -> None:
    window.model_tab.editor.field("large.mass_kg").setValue(0.95)
    assert window.project.dirty


def test_real_dialog_asks_save_discard_cancel(make_window, half_model, qtbot) -> None:
    window = make_window(Project(half_model), unsaved_answer=None)
    _edit(window)
    seen = {}

    def answer() -> None:
        box = QApplication.activeModalWidget()
        seen["buttons"] = box.standardButtons()
        seen["name"] = box.objectName()
        box.button(Btn.Cancel).click()

    QTimer.singleShot(50, answer)
    assert window.close() is False  # Cancel keeps the window
    assert seen["name"] == "unsaved_changes_dialog"
    assert seen["buttons"] == Btn.Save | Btn.Discard | Btn.Cancel
    assert window.isVisible()
    QTimer.singleShot(50, lambda: QApplication.activeModalWidget().button(Btn.Discard).click())
    assert window.close() is True


def test_open_with_unsaved_changes(make_window, half_model, tmp_path: Path) -> None:
    other = tmp_path / "other.sbproj"
    Project(half_model).save(other)
    asked = []
    window = make_window(Project(half_model))
    window.ask_unsaved = lambda: asked.append(1) or Btn.Cancel
    _edit(window)
    assert window.open_project(str(other)) is False  # cancelled: nothing replaced
    assert window.project.damper.arm("large").weight.mass_kg == 0.95 and asked == [1]
    saved = tmp_path / "mine.sbproj"
    window.project.save(saved)
    window.model_tab.editor.field("large.mass_kg").setValue(0.97)
    window.ask_unsaved = lambda: Btn.Save
    assert window.open_project(str(other)) is True  # saved first, then opened
    assert json.loads(saved.read_text())["model"]["arms"][0]["weight"]["mass_kg"] == 0.97
    assert window.project.path == str(other)


def test_new_from_model_with_unsaved_changes(make_window, half_model, monkeypatch) -> None:
    from PySide6.QtWidgets import QFileDialog

    window = make_window(Project(half_model))
    _edit(window)
    window.ask_unsaved = lambda: Btn.Cancel
    chosen = []
    monkeypatch.setattr(QFileDialog, "getOpenFileName",
                        lambda *a, **k: chosen.append(1) or ("", ""))
    window._new_from_model()  # noqa: SLF001
    assert chosen == []  # cancelled before the file dialog
    window.ask_unsaved = lambda: Btn.Discard
    window._new_from_model()  # noqa: SLF001
    assert chosen == [1]


def test_clean_project_closes_without_asking(make_window, half_model) -> None:
    window = make_window(Project(half_model), unsaved_answer=None)
    window.ask_unsaved = lambda: pytest.fail("asked although nothing changed")
    assert window.close() is True


def test_add_and_remove_arm_undoable(make_window, half_model, qtbot) -> None:
    project = Project(half_model)
    window = make_window(project)
    editor = window.model_tab.editor
    modes = window.model_tab.modes
    modes_before = modes.frequencies_hz.size
    editor.findChild(QPushButton, "add_arm").click()
    assert [(a.name, a.side) for a in project.damper.arms] == [("large", "right"),
                                                               ("left", "left")]
    qtbot.waitUntil(lambda: "left.length_m" in editor._fields)  # noqa: SLF001
    assert modes.frequencies_hz.size > modes_before  # the new arm's modes
    assert modes.frequencies_hz[1] == pytest.approx(modes.frequencies_hz[0], rel=1e-6)
    assert editor.findChild(QPushButton, "add_arm") is None  # max two arms
    # a sensor on the new arm, then remove the arm: its sensors go with it
    editor._add_sensor()  # noqa: SLF001
    name = project.damper.sensors[-1].name
    project.set_damper(project.damper.replace_sensor(name, arm="left"), "move")
    assert project.damper.sensor(name).arm == "left"
    qtbot.waitUntil(lambda: editor.findChild(QPushButton, "remove_arm_left") is not None)
    editor.findChild(QPushButton, "remove_arm_left").click()
    assert [a.name for a in project.damper.arms] == ["large"]
    assert name not in project.damper.sensor_names
    project.undo()
    assert len(project.damper.arms) == 2 and name in project.damper.sensor_names
    for _ in range(3):
        project.undo()
    assert project.damper == half_model


def test_sample_project_and_demo(tmp_path: Path) -> None:
    from sbgui.demo import demo_project

    data = json.loads((SAMPLE / "sample.sbproj").read_text())
    assert data["format"] == "sbgui-project/1"
    paths = sorted(r["path"] for r in data["recordings"])
    assert paths == sorted([p.name for p in SAMPLE.glob("cam_*.csv")] + ["shaker_0p1ms.csv"])
    half = json.loads((SAMPLE / "sample_half_model.json").read_text())
    assert data["model"] == half
    project, problems = demo_project()
    assert problems == [] and len(project.recordings) == 6
    assert project.path is None and not project.dirty  # Save asks for a new name


def test_exports_use_the_engine_atomic_writer(make_window, half_model, campaign,
                                              tmp_path: Path, monkeypatch) -> None:
    from sbgui import exports

    project = Project(half_model)
    project.add_recordings(campaign)
    window = make_window(project)
    calls = []
    import sbcore.atomic as atomic

    real_path, real_bytes = atomic.atomic_path, atomic.write_bytes_atomic
    monkeypatch.setattr(exports, "atomic_path",
                        lambda p: calls.append(("path", Path(p).suffix)) or real_path(p))
    monkeypatch.setattr(exports, "write_bytes_atomic",
                        lambda p, d: calls.append(("bytes", Path(p).suffix)) or real_bytes(p, d))
    monkeypatch.setattr(exports, "write_text_atomic",
                        lambda p, t: calls.append(("text", Path(p).suffix))
                        or atomic.write_text_atomic(p, t))
    exports.export_parameter_table(project, tmp_path / "p.csv")
    exports.export_parameter_table(project, tmp_path / "p.xlsx")
    exports.export_plots(window.plots, tmp_path / "p.png")
    exports.export_plots(window.plots, tmp_path / "p.svg")
    exports.export_report(project, window.plots, tmp_path / "r.html")
    assert calls == [("text", ".csv"), ("path", ".xlsx"), ("bytes", ".png"), ("bytes", ".svg"),
                     ("text", ".html")]
    assert (tmp_path / "p.svg").read_text().lstrip().startswith("<?xml")
    assert (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no leftovers
