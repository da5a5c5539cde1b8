"""Atomic file writes: a temporary file in the destination's folder, then a rename.

A crash or a full disk never leaves a half-written model, recording, report or project:
the destination holds either the old content or the new.  The one place that does this,
so that every writer in sbcore and sbgui behaves the same (permissions, fsync, clean-up).
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = ["atomic_path", "write_text_atomic", "write_bytes_atomic", "write_json_atomic"]


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path``.

    For writers that want a file name (pyuff, openpyxl, Qt exporters).  On an exception
    the temporary file is removed and ``path`` is untouched.
    """
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp" + target.suffix, dir=folder)
    os.close(fd)
    try:
        # mkstemp creates 0600; give the file the permissions a normal write would
        os.chmod(tmp, 0o666 & ~_umask())
        yield Path(tmp)
        if not os.path.exists(tmp):
            raise FileNotFoundError(f"the writer did not create {tmp}")
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically, flushed to disk."""
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8, ``\\n`` line ends) to ``path`` atomically."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_json_atomic(path: str | os.PathLike[str], data: Any) -> None:
    """Write ``data`` as indented JSON (no NaN) to ``path`` atomically."""
    write_text_atomic(path, json.dumps(data, indent=2, allow_nan=False) + "\n")
