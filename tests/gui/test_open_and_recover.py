"""Damaged projects and recovery files never crash sbgui (issue 17 items 1, 4, 5) and a
missing recording is never dropped silently (issue 12)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import sbcore
from sbgui.autosave import DAMAGED_FOLDER, Autosaver
from sbgui.project import Project, ProjectError

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def saved_project(tmp_path: Path, half_model: sbcore.Damper, campaign: list[Path]) -> Path:
    project = Project(half_model)
    project.add_recordings(campaign)
    path = tmp_path / "work.sbproj"
    project.save(path)
    return path


# --- Project.open validates everything -----------------------------------------------
json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-10**30, 10**30) | st.floats(allow_nan=False)
    | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner,
                                                                 max_size=3),
    max_leaves=8)


def _paths(value: object, prefix: tuple = ()) -> list[tuple]:
    out = [prefix]
    if isinstance(value, dict):
        for k, v in value.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            out += _paths(v, (*prefix, i))
    return out


def _replaced(value: object, path: tuple, new: object) -> object:
    if not path:
        return new
    head, rest = path[0], path[1:]
    if isinstance(value, dict):
        return {k: (_replaced(v, rest, new) if k == head else v) for k, v in value.items()}
    return [(_replaced(v, rest, new) if i == head else v) for i, v in enumerate(value)]


@pytest.fixture(scope="module")
def valid_project_dict(tmp_path_factory: pytest.TempPathFactory) -> dict:
    from sbgui.components.results import DiagnosisView, FitRecord

    d = sbcore.load_damper(ROOT / "sample_data" / "sample_half_model.json")
    project = Project(d)
    fit = FitRecord({"large.bending_stiffness_Nm2": 2.0}, {"large.bending_stiffness_Nm2": 0.1},
                    1.0, 10, 1, d, history=(2.0, 1.0))
    project.add_fit(fit)
    project.set_diagnosis(DiagnosisView.from_report({
        "verdict": "friction", "candidates": [{"effect": "friction", "parameters": {"a": 1.0},
                                               "error": 0.1, "bic": 1.0, "delta_bic": -3.0}],
        "mismatch": [{"dataset": "x", "channel": "acc1", "f_low_hz": 5.0, "f_high_hz": 9.0}],
        "baseline": {"parameters": {"a": 1.0}, "error": 0.2}, "best_model": None}))
    data = project.to_dict()
    data["recordings"] = [{"path": "nowhere.csv"}]
    return json.loads(json.dumps(data))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzz_project_dict_only_typed_error(valid_project_dict: dict, data) -> None:
    """Any value at any place of a valid project: a ProjectError or a project, nothing else."""
    where = data.draw(st.sampled_from(_paths(valid_project_dict)))
    new = data.draw(json_values)
    mutated = _replaced(valid_project_dict, where, new)
    try:
        project, problems = Project.from_dict(mutated, source="fuzz.sbproj")
    except ProjectError as err:
        assert err.file == "fuzz.sbproj" and err.message
        return
    # a project that loads keeps the recording it could not read, and reports it
    recordings = mutated.get("recordings") or []
    assert len(project.missing_recordings) == len(recordings)  # none dropped silently
    if where[:1] != ("recordings",):
        assert [m.path for m in project.missing_recordings] == [str(Path.cwd() / "nowhere.csv")]
    assert len(problems) == len(project.missing_recordings)


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(raw=st.binary(max_size=300))
def test_fuzz_project_bytes_only_typed_error(tmp_path: Path, raw: bytes) -> None:
    path = tmp_path / "fuzz.sbproj"
    path.write_bytes(raw)
    with pytest.raises(ProjectError):
        Project.open(path)


@pytest.mark.parametrize(("content", "expect"), [
    (b"\xff\xfe{not utf8", "UTF-8"),
    (b"[" * 100_000 + b"]" * 100_000, "nested deeper"),
    (b'{"format": "sbgui-project/1", "model": ' + b"1" * 5000 + b"}", "not valid JSON"),
    (b'{"format": "sbgui-project/1", "model": NaN}', "not valid JSON"),
    (b'{"format": "sbgui-project/1"}', "missing"),
    (b'{"format": "sbgui-project/1", "model": {}, "fits": "x"}', "model"),
    (b"[]", "JSON object"),
])
def test_damaged_project_raises_one_typed_error(tmp_path: Path, content: bytes,
                                                expect: str) -> None:
    path = tmp_path / "bad.sbproj"
    path.write_bytes(content)
    with pytest.raises(ProjectError, match=expect) as info:
        Project.open(path)
    assert info.value.file == str(path)


def test_wrong_types_name_the_field(saved_project: Path) -> None:
    data = json.loads(saved_project.read_text())
    for key, value, field in (("fits", "x", "fits"), ("fit_setup", {"settings": []},
                                                      "fit_setup.settings"),
                              ("diagnosis", {"candidates": [{"effect": 3}]},
                               "diagnosis.candidates[0].effect"),
                              ("recordings", [{"path": 5}], "recordings[0].path")):
        bad = dict(data, **{key: value})
        with pytest.raises(ProjectError) as info:
            Project.from_dict(bad, source="p.sbproj")
        assert info.value.field == field, (key, info.value)


def test_damaged_project_on_command_line_exits_2(tmp_path: Path, capsys, qapp) -> None:
    from sbgui.app import main

    bad = tmp_path / "corrupt.sbproj"
    bad.write_text('{"format": "sbgui-project/1", "fits": "x"')
    out = tmp_path / "shot.png"
    assert main([str(bad), "--screenshot", str(out)]) == 2
    err = capsys.readouterr().err
    assert "corrupt.sbproj" in err and "Traceback" not in err
    assert not out.exists()


def test_damaged_project_interactively_is_a_dialog(tmp_path: Path, qapp, qtbot) -> None:
    """``sbgui corrupt.sbproj`` (a double-click): the window opens with the message."""
    from sbgui.app import launch

    bad = tmp_path / "corrupt.sbproj"
    bad.write_bytes(b"\x89PNG\r\n")
    window = launch([str(bad)])
    qtbot.addWidget(window)
    assert window.isVisible()
    box = window.last_error_dialog
    assert box.isVisible() and "corrupt.sbproj" in box.text() and "UTF-8" in box.text()
    box.close()
    window.project.mark_clean()


# --- autosave: one set of files per instance ---------------------------------------
def test_two_instances_never_touch_each_others_autosave(tmp_path: Path,
                                                        half_model: sbcore.Damper) -> None:
    folder = tmp_path / "rec"
    a, b = Autosaver(folder), Autosaver(folder)
    pa = Project(half_model)
    pa.set_damper(sbcore.with_parameters(half_model, {"large.mass_kg": 0.7}))
    pb = Project(half_model)
    pb.set_damper(sbcore.with_parameters(half_model, {"large.mass_kg": 0.8}))
    a.save(pa)
    b.save(pb)  # B autosaves after A: A's copy stays
    assert a.recovery_file != b.recovery_file and a.recovery_file.is_file()
    assert not a.pending() and not b.pending()  # both alive: nothing to recover
    a.release_lock()  # A crashes
    c = Autosaver(folder)
    orphans = c.orphans()
    assert [o.project_file for o in orphans] == [a.recovery_file]  # never B's (alive)
    project, _ = c.recover()
    assert project.damper.arm("large").weight.mass_kg == 0.7
    assert b.recovery_file.is_file()
    b.discard_own()
    c.discard_own()
    assert not list(folder.glob("recovery-*"))


def test_killed_process_leaves_a_recoverable_copy(tmp_path: Path) -> None:
    """A real second process autosaves and is killed -9: only then is its copy offered."""
    folder = tmp_path / "rec"
    script = textwrap.dedent(f"""
        import sys, time
        import sbcore
        from sbgui.autosave import Autosaver
        from sbgui.project import Project
        d = sbcore.load_damper({str(ROOT / 'sample_data' / 'sample_half_model.json')!r})
        p = Project(d)
        p.set_damper(sbcore.with_parameters(d, {{"large.mass_kg": 0.66}}))
        saver = Autosaver(__import__("pathlib").Path({str(folder)!r}))
        saver.save(p)
        print("saved", flush=True)
        time.sleep(60)
    """)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, env=env,
                            text=True)
    try:
        assert proc.stdout.readline().strip() == "saved"
        assert not Autosaver(folder).pending()  # running: its copy is not ours to take
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
    me = Autosaver(folder)
    assert me.pending()
    project, _ = me.recover()
    assert project.damper.arm("large").weight.mass_kg == 0.66
    me.discard_own()


def test_damaged_recovery_file_is_kept_aside(tmp_path: Path, half_model) -> None:
    folder = tmp_path / "rec"
    dead = Autosaver(folder)
    dead.save(Project(half_model))
    dead.recovery_file.write_bytes(b'{"format": "sbgui-project/1", "fits": "x"}')
    dead.release_lock()
    me = Autosaver(folder)
    with pytest.raises(ProjectError, match="kept as"):
        me.recover()
    assert (folder / DAMAGED_FOLDER / dead.recovery_file.name).is_file()
    assert not me.pending()  # never offered again, never crashes the next start


def test_damaged_recovery_at_start_shows_a_dialog_and_the_app_runs(
        tmp_path: Path, half_model, qapp, qtbot) -> None:
    from PySide6.QtCore import QTimer
    from PySide6.QtWidgets import QApplication, QMessageBox

    from sbgui.app import launch

    folder = tmp_path / "recovery"  # SBGUI_RECOVERY_DIR of the conftest
    dead = Autosaver(folder)
    dead.save(Project(half_model))
    dead.recovery_file.write_bytes(b"\x00\x01garbage")
    dead.release_lock()
    asked: list[str] = []

    def answer() -> None:  # the user clicks "Restore" in the recovery question
        box = QApplication.activeModalWidget()
        if isinstance(box, QMessageBox) and box.objectName() == "recovery_dialog":
            asked.append(box.informativeText())
            next(b for b in box.buttons() if b.text() == "Restore").click()
        elif len(asked) < 1:
            QTimer.singleShot(50, answer)

    QTimer.singleShot(50, answer)
    window = launch([])
    qtbot.addWidget(window)
    assert asked and "autosaved" in asked[0]
    assert window.isVisible()
    box = window.last_error_dialog
    assert box.windowTitle() == "Recovery failed" and "kept as" in box.text()
    assert (folder / DAMAGED_FOLDER / dead.recovery_file.name).is_file()
    box.close()
    window.project.mark_clean()


# --- a missing recording is never dropped silently ------------------------------------
def test_missing_recording_dialog_keep_locate_remove(make_window, saved_project: Path,
                                                     campaign: list[Path], half_model,
                                                     tmp_path: Path, qtbot) -> None:
    from PySide6.QtCore import Qt

    moved = tmp_path / "moved"
    moved.mkdir()
    target = moved / campaign[1].name
    campaign[1].rename(target)
    window = make_window(Project(half_model))
    assert window.open_project(str(saved_project))
    dialog = window.missing_dialog
    assert dialog.isVisible()
    assert len(window.project.recordings) == 1
    assert [m.name for m in window.project.missing_recordings] == [campaign[1].name]
    # the Recordings list shows it as missing
    table = window.recordings_panel.table
    assert table.rowCount() == 2 and table.item(1, 2).text() == "missing"
    # keep as missing: Save writes its path again
    from PySide6.QtWidgets import QPushButton

    qtbot.mouseClick(dialog.findChild(QPushButton, "missing_0_keep"), Qt.MouseButton.LeftButton)
    assert not dialog.isVisible()
    window.project.save(saved_project)
    paths = [r["path"] for r in json.loads(saved_project.read_text())["recordings"]]
    assert len(paths) == 2 and any(campaign[1].name in p for p in paths)
    # reopen, locate it where it is now
    assert window.open_project(str(saved_project))
    dialog = window.missing_dialog
    dialog.locate_path = lambda name: str(target)
    qtbot.mouseClick(dialog.findChild(QPushButton, "missing_0_locate"),
                     Qt.MouseButton.LeftButton)
    assert len(window.project.recordings) == 2 and not window.project.missing_recordings
    assert window.project.dirty
    # remove (another time): gone from the project, by the user's choice
    window.project.save(saved_project)
    target.rename(tmp_path / "gone.csv")
    assert window.open_project(str(saved_project))
    qtbot.mouseClick(window.missing_dialog.findChild(QPushButton, "missing_0_remove"),
                     Qt.MouseButton.LeftButton)
    assert not window.project.missing_recordings and len(window.project.recordings) == 1
