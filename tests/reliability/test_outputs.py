"""Outputs: checked writable before the work, written atomically through ``sbcore.atomic``
(fsync of file and folder, mode from the umask or kept, symbolic links kept, temporary files
of killed writers cleaned up)."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import sbcore.atomic as atomic
from sbcore.atomic import (
    atomic_path,
    check_writable,
    clean_stale_temporaries,
    write_json_atomic,
    write_text_atomic,
)
from sbcore.cli import main
from sbcore.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / "sample_data" / "sample_half_model.json"


def _mode(path: Path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.fixture
def umask_022():
    old = os.umask(0o022)
    yield
    os.umask(old)


def test_new_file_gets_0644_under_umask_022_and_a_replaced_file_keeps_its_mode(
        tmp_path, umask_022):
    p = tmp_path / "a.json"
    write_json_atomic(p, {"x": 1})
    assert _mode(p) == 0o644
    os.chmod(p, 0o600)
    write_json_atomic(p, {"x": 2})
    assert _mode(p) == 0o600 and p.read_text() == '{\n  "x": 2\n}\n'
    with atomic_path(tmp_path / "b.uff") as tmp:  # a writer that recreates its file
        os.unlink(tmp)
        tmp.write_text("data")
    assert _mode(tmp_path / "b.uff") == 0o644


def test_a_symbolic_link_stays_a_link_and_its_target_is_replaced(tmp_path):
    real = tmp_path / "store" / "model.json"
    real.parent.mkdir()
    real.write_text("old")
    link = tmp_path / "model.json"
    link.symlink_to(real)
    write_text_atomic(link, "new")
    assert link.is_symlink() and real.read_text() == "new"
    assert sorted(os.listdir(real.parent)) == ["model.json"]


def test_file_and_folder_are_fsynced(tmp_path, monkeypatch):
    synced = []
    real_fsync = os.fsync

    def spy(fd):
        synced.append(stat.S_ISDIR(os.fstat(fd).st_mode))
        real_fsync(fd)

    monkeypatch.setattr(atomic.os, "fsync", spy)
    write_text_atomic(tmp_path / "r.csv", "a,b\n")
    assert False in synced and True in synced  # the file's data, then the folder entry


def test_temporaries_of_killed_writers_are_removed_on_the_next_write(tmp_path):
    # a writer killed between creating its temporary file and the rename
    code = ("import os, sys\nfrom sbcore.atomic import atomic_path\n"
            "with atomic_path(sys.argv[1]) as tmp:\n"
            "    tmp.write_text('half')\n    os._exit(9)\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    subprocess.run([sys.executable, "-c", code, str(tmp_path / "m.json")], env=env,
                   check=False, timeout=120)
    left = [n for n in os.listdir(tmp_path) if n.endswith(".tmp.json")]
    assert len(left) == 1 and not (tmp_path / "m.json").exists()
    mine = tmp_path / f".other.json.{os.getpid()}.0123abcd.tmp.json"  # a live writer's
    mine.write_text("in progress")
    unrelated = tmp_path / ".notes.tmp"
    unrelated.write_text("keep")
    write_text_atomic(tmp_path / "m.json", "whole")
    assert sorted(os.listdir(tmp_path)) == sorted([".notes.tmp", mine.name, "m.json"])
    assert clean_stale_temporaries(tmp_path, tmp_path / "missing") == []


def test_check_writable_refuses_what_cannot_be_written(tmp_path):
    check_writable(tmp_path / "new.json")
    (tmp_path / "old.json").write_text("x")
    check_writable(tmp_path / "old.json")
    cases = {"/nonexistent/r.json": "does not exist", str(tmp_path): "names a folder",
             "/dev/null": "device", str(tmp_path / "old.json" / "r.json"): "not a folder",
             "": "needs a file name"}
    for path, message in cases.items():
        with pytest.raises(InputError, match=message):
            check_writable(path, "--out")
    if os.geteuid() != 0:  # root writes anywhere
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        with pytest.raises(InputError, match="no permission"):
            check_writable(locked / "r.json")


def test_fit_with_an_unwritable_out_fails_at_once(tmp_path, capsys, monkeypatch):
    import sbcore.modelfile

    def never(*args, **kwargs):  # the check comes before even the model is read
        raise AssertionError("the work started")

    import sbcore.commands.response  # noqa: F401 - imported before the patch, as usual

    monkeypatch.setattr(sbcore.modelfile, "load_damper", never)
    data = ROOT / "sample_data" / "cam_0p5mm.csv"
    for out in ("/nonexistent/r.json", str(tmp_path)):
        assert main(["fit", str(SAMPLE), str(data), "--out", out]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--out" in err
    assert main(["fit", str(SAMPLE), str(data), "--out", str(tmp_path / "r.json"),
                 "--table", "/nonexistent/t.csv"]) == 2
    assert main(["diagnose", str(SAMPLE), str(data), "--report", str(tmp_path / "d.json"),
                 "--curves", "/nonexistent/c.csv"]) == 2


def test_response_out_is_atomic_and_keeps_the_old_file_on_failure(tmp_path, monkeypatch,
                                                                   umask_022):
    out = tmp_path / "r.csv"
    assert main(["response", str(SAMPLE), "--points", "5", "--out", str(out)]) == 0
    assert _mode(out) == 0o644
    first = out.read_text()
    assert first.startswith("frequency_hz,") and first.count("\n") == 6

    import sbcore.commands.response as response_command

    def crash(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(response_command, "impedance", crash)
    assert main(["response", str(SAMPLE), "--points", "7", "--out", str(out)]) == 2
    assert out.read_text() == first and os.listdir(tmp_path) == ["r.csv"]


def test_report_and_curves_come_out_0644(tmp_path, umask_022):
    from sbcore.recordings import save_steppedsine

    from .corpus import small_recording

    data = tmp_path / "rec.csv"
    save_steppedsine(small_recording(), data)
    report, curves = tmp_path / "d.json", tmp_path / "c.csv"
    assert main(["diagnose", str(SAMPLE), str(data), "--report", str(report), "--curves",
                 str(curves), "--quiet", "--seed", "1"]) == 0
    assert _mode(report) == 0o644 and _mode(curves) == 0o644
    assert sorted(os.listdir(tmp_path)) == ["c.csv", "d.json", "rec.csv"]


def test_a_temporary_untouched_for_a_day_is_abandoned_even_if_its_pid_lives(tmp_path):
    old = tmp_path / f".m.json.{os.getpid()}.0123abcd.tmp.json"
    old.write_text("left by a process whose pid was reused")
    two_days = os.stat(old).st_mtime - 2 * 24 * 3600
    os.utime(old, (two_days, two_days))
    assert clean_stale_temporaries(tmp_path) == [old]
