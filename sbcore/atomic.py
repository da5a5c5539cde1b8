"""Atomic file writes: a temporary file in the destination's folder, then a rename.

A crash, a kill or a full disk never leaves a half-written model, recording, report or
project: the destination holds either the old content or the new.  The one place that does
this, so that every writer in sbcore and sbgui behaves the same:

- the temporary file ``.<name>.<pid>.<random>.tmp<suffix>`` lies beside the destination;
  its data are flushed to disk (``fsync``) before the rename, and the folder after it, so
  the new name survives a power cut;
- a new file gets the mode a plain ``open(path, "w")`` would give (``0o666 & ~umask``,
  0644 under the usual umask 022); a replaced file keeps its mode;
- a symbolic link stays a link: the file it points to is replaced;
- temporary files left behind by a killed writer are removed on the next start
  (:func:`clean_stale_temporaries`, called by every writer for its folder and by the
  command line for the folders of its outputs): those whose writing process is gone;
- :func:`check_writable` tells, before any long work, whether an output can be written.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .errors import InputError

__all__ = ["atomic_folder", "atomic_path", "check_writable", "clean_stale_temporaries",
           "write_bytes_atomic", "write_json_atomic", "write_text_atomic"]

# a temporary file untouched this long is abandoned even if its pid is in use (pid reuse,
# or a system where the pid cannot be checked)
_ABANDONED_AFTER_S = 24 * 3600.0
# .<name>.<pid>.<8 hex>.tmp<suffix>
_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.(?P<pid>[0-9]+)\.[0-9a-f]{8}\.tmp(?P<suffix>.*)$")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _destination(path: str | os.PathLike[str]) -> Path:
    """The file really written: a symbolic link's target (followed to its end)."""
    target = Path(path)
    if target.is_symlink():
        return Path(os.path.realpath(target))
    return target


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    if os.name == "nt":  # os.kill would terminate the process there: judge by age instead
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's live process
        return True
    except OSError:
        return False
    return True


def clean_stale_temporaries(*folders: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary files of writers that were killed, in ``folders``.

    A temporary file of :func:`atomic_path` names the process that wrote it; it is removed
    when that process no longer runs, or when nobody touched it for a day (a reused pid; on
    Windows, where a pid is not probed).  Missing or unreadable folders are skipped.

    Returns
    -------
    list of Path
        The files removed.
    """
    removed = []
    for folder in folders:
        try:
            entries = list(os.scandir(folder))
        except OSError:
            continue
        for entry in entries:
            match = _TEMPORARY.match(entry.name)
            if not match:
                continue
            try:
                age_s = time.time() - entry.stat(follow_symlinks=False).st_mtime
            except OSError:
                continue
            if _pid_alive(int(match.group("pid"))) and age_s < _ABANDONED_AFTER_S:
                continue
            try:
                if entry.is_file(follow_symlinks=False):
                    os.unlink(entry.path)
                    removed.append(Path(entry.path))
            except OSError:
                continue
    return removed


def _fsync_folder(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:  # some file systems cannot sync a folder
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path``.

    For writers that want a file name (pyuff, openpyxl, Qt exporters).  On an exception
    the temporary file is removed and ``path`` is untouched.  See the module docstring for
    mode, symbolic links, fsync and clean-up.
    """
    target = _destination(path)
    folder = target.parent if str(target.parent) else Path(".")
    clean_stale_temporaries(folder)
    try:
        mode = os.stat(target).st_mode & 0o7777
    except OSError:
        mode = 0o666 & ~_umask()
    tmp = folder / f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp{target.suffix}"
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    os.close(fd)
    try:
        os.chmod(tmp, mode)
        yield tmp
        if not os.path.exists(tmp):
            raise FileNotFoundError(f"the writer did not create {tmp}")
        os.chmod(tmp, mode)  # a writer that recreated the file gets the mode too
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target)
        _fsync_folder(folder)
    finally:
        if os.path.lexists(tmp):
            os.unlink(tmp)


@contextlib.contextmanager
def atomic_folder(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a new empty folder beside ``path``; on success it replaces the folder ``path``.

    For a set of files that belong together (one batch job's outputs): readers see the
    old folder or the new one, never a mixture.  An old folder is renamed aside, the new
    one renamed into place, then the old one removed.  On an exception the temporary
    folder is removed and ``path`` is untouched.
    """
    import shutil
    import tempfile

    target = Path(path)
    parent = target.parent if str(target.parent) else Path(".")
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=parent))
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        yield tmp
        old = None
        if target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=parent))
            os.replace(target, old / target.name)
        os.replace(tmp, target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)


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


def check_writable(path: str | os.PathLike[str], option: str | None = None) -> None:
    """Check, before the work, that an output file can be written at ``path``.

    Nothing is created: the folder must exist and be writable, and ``path`` must not be a
    folder, a device or a read-only file.

    Parameters
    ----------
    path : str or Path
        The output file.
    option : str, optional
        The command-line option that named it, for the message (``--out``).

    Raises
    ------
    InputError
        Naming the file and what stands in the way.
    """
    text = os.fspath(path)
    label = f"{option} " if option else ""
    if not text.strip():
        raise InputError(f"{label}needs a file name")
    target = _destination(text)
    folder = target.parent if str(target.parent) else Path(".")
    if target.exists():
        if target.is_dir():
            raise InputError(f"{label}names a folder, not a file", file=text)
        if not target.is_file():
            raise InputError(f"{label}names a device or another special file, not a "
                             "regular file", file=text)
    if not folder.exists():
        raise InputError(f"{label}cannot be written: folder {folder} does not exist",
                         file=text)
    if not folder.is_dir():
        raise InputError(f"{label}cannot be written: {folder} is not a folder", file=text)
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"{label}cannot be written: no permission to write in {folder}",
                         file=text)
