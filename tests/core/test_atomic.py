"""Atomic writes: all or nothing, normal permissions, no stray temporary files."""

from __future__ import annotations

import os
import stat

import pytest

from sbcore.atomic import atomic_path, write_json_atomic, write_text_atomic


def test_write_replaces_content_with_normal_permissions(tmp_path):
    p = tmp_path / "a.json"
    write_json_atomic(p, {"x": 1})
    write_json_atomic(p, {"x": 2})
    assert p.read_text() == '{\n  "x": 2\n}\n'
    mode = stat.S_IMODE(os.stat(p).st_mode)
    assert mode == 0o666 & ~_umask()
    assert os.listdir(tmp_path) == ["a.json"]


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    p = tmp_path / "model.json"
    write_text_atomic(p, "old\n")
    with pytest.raises(ValueError):
        write_json_atomic(p, {"bad": float("nan")})
    with pytest.raises(RuntimeError), atomic_path(p) as tmp:
        tmp.write_text("half")
        raise RuntimeError("crash while writing")
    assert p.read_text() == "old\n"
    assert os.listdir(tmp_path) == ["model.json"]
