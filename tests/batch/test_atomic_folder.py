"""sbcore.atomic.atomic_folder: readers see the old folder or the new one, never a mixture."""

from __future__ import annotations

import pytest

from sbcore.atomic import atomic_folder


def test_new_folder_replaces_old_one_whole(tmp_path):
    target = tmp_path / "job"
    target.mkdir()
    (target / "old.txt").write_text("old")
    with atomic_folder(target) as tmp:
        assert tmp.parent == tmp_path and tmp != target
        (tmp / "new.txt").write_text("new")
        assert (target / "old.txt").is_file()  # untouched until the end
    assert sorted(p.name for p in target.iterdir()) == ["new.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["job"]  # nothing left aside


def test_an_error_keeps_the_old_folder_and_removes_the_temporary_one(tmp_path):
    target = tmp_path / "job"
    target.mkdir()
    (target / "old.txt").write_text("old")
    with pytest.raises(RuntimeError), atomic_folder(target) as tmp:
        (tmp / "half.txt").write_text("half")
        raise RuntimeError("crash")
    assert sorted(p.name for p in target.iterdir()) == ["old.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["job"]
    with atomic_folder(tmp_path / "fresh") as tmp:
        (tmp / "a").write_text("a")
    assert (tmp_path / "fresh" / "a").read_text() == "a"
