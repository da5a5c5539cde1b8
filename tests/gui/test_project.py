"""The Qt-free project: undo/redo, .sbproj round trip, bad files, autosave recovery."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import sbcore
from sbgui.autosave import Autosaver
from sbgui.components.fit_setup import FitSetup
from sbgui.project import Project


def test_import_sbcore_does_not_import_qt() -> None:
    import subprocess
    import sys

    code = ("import sys, sbcore, sbcore.response, sbcore.fitting, sbcore.recordings; "
            "print(any(m.startswith(('PySide6', 'sbgui', 'pyqtgraph')) for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_undo_redo_of_model_edits(half_model: sbcore.Damper) -> None:
    project = Project(half_model)
    seen = []
    project.model_changed.connect(lambda: seen.append(project.damper))
    stiffer = sbcore.with_parameters(half_model, {"large.bending_stiffness_Nm2": 2.5})
    project.set_damper(stiffer, "stiffer")
    assert project.dirty and project.can_undo and not project.can_redo
    project.undo()
    assert project.damper == half_model
    project.redo()
    assert project.damper == stiffer
    assert len(seen) == 3


def test_edits_with_one_merge_key_are_one_undo_step(half_model: sbcore.Damper) -> None:
    project = Project(half_model)
    for x in (0.03, 0.04, 0.05):
        project.set_damper(half_model.replace_sensor("acc1", position_m=x), "drag",
                           merge_key="drag acc1")
    project.end_gesture()
    project.set_damper(half_model.replace_sensor("acc1", position_m=0.06), "drag",
                       merge_key="drag acc1")
    project.undo()
    assert project.damper.sensor("acc1").position_m == pytest.approx(0.05)
    project.undo()
    assert project.damper == half_model
    assert not project.can_undo


def test_save_open_round_trip(tmp_path: Path, half_model: sbcore.Damper,
                              campaign: list[Path]) -> None:
    project = Project(half_model)
    assert project.add_recordings(campaign) == []
    project.set_damper(sbcore.with_parameters(half_model, {"large.mass_kg": 0.9}))
    setup = project.fit_setup
    project.set_fit_setup(setup.with_row(
        setup.row("large.mass_kg").__class__(**{**setup.row("large.mass_kg").__dict__,
                                                "free": True})))
    path = tmp_path / "session.sbproj"
    project.save(path)
    assert not project.dirty
    data = json.loads(path.read_text())
    assert data["format"] == "sbgui-project/1"
    assert [r["path"] for r in data["recordings"]] == [p.name for p in campaign]  # relative

    again, problems = Project.open(path)
    assert problems == []
    assert again.damper == project.damper
    assert [e.name for e in again.recordings] == [p.name for p in campaign]
    assert again.fit_setup == project.fit_setup
    assert again.recordings[0].recording == project.recordings[0].recording
    assert not again.dirty


def test_missing_recording_is_reported_not_fatal(tmp_path: Path, half_model: sbcore.Damper,
                                                 campaign: list[Path]) -> None:
    project = Project(half_model)
    project.add_recordings(campaign)
    path = tmp_path / "p.sbproj"
    project.save(path)
    campaign[0].unlink()
    again, problems = Project.open(path)
    assert len(again.recordings) == 1
    assert len(problems) == 1 and "cam_0p5mm.csv" in str(problems[0])


@pytest.mark.parametrize("text, where", [
    ("{not json", "line 1"),
    ('{"format": "other/1"}', "format"),
    ('{"format": "sbgui-project/1", "model": {"format": "sbcore-damper/1"}}', "name"),
])
def test_bad_project_file_names_the_problem(tmp_path: Path, text: str, where: str) -> None:
    path = tmp_path / "bad.sbproj"
    path.write_text(text)
    with pytest.raises(sbcore.InputError) as info:
        Project.open(path)
    assert str(path) in str(info.value) and where in str(info.value)


def test_bad_recording_raises_recording_error(tmp_path: Path, half_model: sbcore.Damper) -> None:
    bad = tmp_path / "bad.csv"
    bad.write_text("# format: sbcore-steppedsine/1\n"
                   "frequency_hz,base_acc_amp_m_s2,acc1_amp_m_s2,acc1_phase_deg\n"
                   "5,0.5,0.6,-1\n6,abc,0.7,-2\n")
    project = Project(half_model)
    problems = project.add_recordings([bad])
    assert len(problems) == 1 and isinstance(problems[0], sbcore.RecordingError)
    assert problems[0].line == 4 and problems[0].column == "base_acc_amp_m_s2"
    assert project.recordings == () and not project.dirty


def test_crash_recovery_restores_unsaved_work(tmp_path: Path, half_model: sbcore.Damper,
                                              campaign: list[Path]) -> None:
    saved = tmp_path / "work.sbproj"
    project = Project(half_model)
    project.add_recordings(campaign)
    project.save(saved)
    edited = sbcore.with_parameters(half_model, {"large.bending_stiffness_Nm2": 2.2})
    project.set_damper(edited)
    crashed = Autosaver(tmp_path / "rec")
    crashed.save(project)
    assert not Autosaver(tmp_path / "rec").pending()  # alive: not offered to another
    crashed.release_lock()  # the session dies here; a new one finds the recovery file
    fresh = Autosaver(tmp_path / "rec")
    assert fresh.pending()
    recovered, problems = fresh.recover()
    assert problems == []
    assert recovered.damper == edited
    assert recovered.path == str(saved) and recovered.dirty
    assert len(recovered.recordings) == 2
    fresh.discard_own()
    assert not fresh.pending()


def test_fit_setup_defaults_and_validation(half_model: sbcore.Damper) -> None:
    setup = FitSetup.for_model(half_model)
    assert setup.free_names == ("large.bending_stiffness_Nm2", "large.eta_i_rad_s")
    row = setup.row("large.bending_stiffness_Nm2")
    assert row.lower < row.value < row.upper
    bad = row.__class__(**{**row.__dict__, "lower": 5.0, "upper": 1.0})
    with pytest.raises(sbcore.InputError, match="lower bound"):
        setup.with_row(bad).fit_parameters()
