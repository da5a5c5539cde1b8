"""Autosave and crash recovery, one set of files per running instance, Qt-free.

Each running sbgui writes its recovery copy to its own files in the recovery folder::

    recovery-<pid>-<token>.sbproj   the project (recording paths absolute)
    recovery-<pid>-<token>.json     where it came from: pid, original path, time
    recovery-<pid>-<token>.lock     held (``flock``) for as long as the instance runs

The lock is the proof of life: the operating system releases it when the process ends,
however it ends (a clean exit, a crash, ``kill -9``), so at start-up only files whose lock
can be taken belong to a dead instance and are offered for recovery.  A second window
never touches the files of a running one.  A recovery file that cannot be read is moved
aside to ``damaged/`` (kept for the user, never offered again) and reported.
"""

from __future__ import annotations

import os
import secrets
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from sbcore.atomic import write_json_atomic
from sbcore.errors import InputError

from .components.json_reader import JsonReader, parse_json_text
from .project import Project, ProjectError

__all__ = ["Autosaver", "RecoveryFile", "default_recovery_dir", "DAMAGED_FOLDER"]

PREFIX = "recovery-"
DAMAGED_FOLDER = "damaged"

try:  # POSIX
    import fcntl
except ImportError:  # pragma: no cover - Windows: msvcrt byte-range lock
    fcntl = None  # type: ignore[assignment]


def default_recovery_dir() -> Path:
    root = os.environ.get("SBGUI_RECOVERY_DIR")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "sbgui"


def _try_lock(handle: IO[bytes]) -> bool:
    """Take an exclusive lock on ``handle`` without waiting; False when another has it."""
    try:
        if fcntl is not None:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        else:  # pragma: no cover
            import msvcrt

            msvcrt.locking(handle.fileno(), msvcrt.LK_NBLCK, 1)
    except OSError:
        return False
    return True


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True
    return True


@dataclass(frozen=True)
class RecoveryFile:
    """The recovery copy of an instance that is no longer running.

    Attributes
    ----------
    project_file : Path
        ``recovery-<pid>-<token>.sbproj``.
    pid : int
        Process id of the instance that wrote it.
    original_path : str or None
        The project file it was a copy of (None: untitled).
    saved_at : float
        When it was written (seconds since the epoch).
    """

    project_file: Path
    pid: int
    original_path: str | None
    saved_at: float

    @property
    def stem(self) -> str:
        return self.project_file.stem

    @property
    def files(self) -> tuple[Path, ...]:
        folder = self.project_file.parent
        return tuple(folder / f"{self.stem}{s}" for s in (".sbproj", ".json", ".lock"))

    @property
    def description(self) -> str:
        when = time.strftime("%Y-%m-%d %H:%M", time.localtime(self.saved_at))
        name = Path(self.original_path).name if self.original_path else "an untitled project"
        return f"{name}, autosaved {when} by process {self.pid}"


class Autosaver:
    """Writes this instance's recovery copy and finds those of dead instances."""

    def __init__(self, folder: Path | None = None) -> None:
        self.folder = Path(folder) if folder is not None else default_recovery_dir()
        self.stem = f"{PREFIX}{os.getpid()}-{secrets.token_hex(4)}"
        self._lock: IO[bytes] | None = None
        self._owned = False  # this instance wrote (or took over) its recovery file

    # --- this instance -----------------------------------------------------------------
    @property
    def recovery_file(self) -> Path:
        """This instance's recovery copy."""
        return self.folder / f"{self.stem}.sbproj"

    @property
    def _meta_file(self) -> Path:
        return self.folder / f"{self.stem}.json"

    @property
    def _lock_file(self) -> Path:
        return self.folder / f"{self.stem}.lock"

    def _hold_lock(self) -> None:
        if self._lock is None:
            self.folder.mkdir(parents=True, exist_ok=True)
            handle = open(self._lock_file, "ab")  # noqa: SIM115 (held while running)
            if not _try_lock(handle):  # pragma: no cover - our own fresh name
                handle.close()
                raise OSError(f"cannot lock {self._lock_file}")
            self._lock = handle

    def save(self, project: Project) -> None:
        """Write the recovery copy (recording paths absolute) and where it came from."""
        self._hold_lock()
        project.write(self.recovery_file)
        self._owned = True
        write_json_atomic(self._meta_file, {"format": "sbgui-recovery/1", "pid": os.getpid(),
                                            "original_path": project.path,
                                            "saved_at": time.time()})

    def discard_own(self) -> None:
        """Remove this instance's files and release its lock (a clean exit)."""
        for p in (self.recovery_file, self._meta_file):
            _unlink(p)
        self._owned = False
        self.release_lock()
        _unlink(self._lock_file)

    def release_lock(self) -> None:
        """Let go of the lock but keep the files — what a crash does (tests)."""
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    # --- other (dead) instances ------------------------------------------------------
    def orphans(self) -> list[RecoveryFile]:
        """Recovery copies of instances that no longer run, newest first."""
        if not self.folder.is_dir():
            return []
        found = []
        for path in self.folder.glob(f"{PREFIX}*.sbproj"):
            if path.stem == self.stem or not _is_dead(path):
                continue
            found.append(_describe(path))
        return sorted(found, key=lambda r: r.saved_at, reverse=True)

    def pending(self) -> bool:
        """A recovery copy of a dead instance is waiting."""
        return bool(self.orphans())

    def recover(self, orphan: RecoveryFile | None = None) -> tuple[Project, list[InputError]]:
        """Open ``orphan`` (default: the newest) and take it over as this instance's copy.

        Returns the project (marked modified, with its original file name) and the problems
        of recordings that could not be read.

        Raises
        ------
        ProjectError
            The recovery file is damaged; it has been moved to ``damaged/`` (the message
            says where) and is not offered again.
        """
        if orphan is None:
            found = self.orphans()
            if not found:
                raise ProjectError("no recovery file of an ended session", file=str(self.folder))
            orphan = found[0]
        try:
            project, problems = Project.open(orphan.project_file)
        except ProjectError as err:
            kept = self.set_aside(orphan)
            raise ProjectError(f"{err.message} — the damaged copy is kept as {kept}",
                               file=err.file, line=err.line, field=err.field) from None
        self._hold_lock()
        os.replace(orphan.project_file, self.recovery_file)
        for p in orphan.files[1:]:
            _unlink(p)
        self._owned = True
        project.adopt_path(orphan.original_path)
        write_json_atomic(self._meta_file, {"format": "sbgui-recovery/1", "pid": os.getpid(),
                                            "original_path": orphan.original_path,
                                            "saved_at": time.time()})
        return project, problems

    def set_aside(self, orphan: RecoveryFile) -> Path:
        """Move ``orphan``'s files to ``damaged/``; returns the new project file."""
        target = self.folder / DAMAGED_FOLDER
        target.mkdir(parents=True, exist_ok=True)
        kept = target / orphan.project_file.name
        for p in orphan.files:
            if p.suffix == ".lock":
                _unlink(p)
            elif p.exists():
                os.replace(p, target / p.name)
        return kept

    def discard(self, orphan: RecoveryFile) -> None:
        """Delete a dead instance's recovery copy (the user chose to)."""
        for p in orphan.files:
            _unlink(p)


def _is_dead(project_file: Path) -> bool:
    """True when no running process holds the lock of ``project_file``'s instance."""
    lock = project_file.with_suffix(".lock")
    if not lock.exists():
        # no lock file: written by an instance that never locked (older sbgui) -- judge by pid
        return not _pid_alive(_pid_of(project_file))
    try:
        with open(lock, "ab") as handle:
            return _try_lock(handle)  # released when the handle closes
    except OSError:
        return False


def _pid_of(project_file: Path) -> int:
    parts = project_file.stem[len(PREFIX):].split("-")
    try:
        return int(parts[0])
    except (ValueError, IndexError):
        return -1


def _describe(project_file: Path) -> RecoveryFile:
    meta_file = project_file.with_suffix(".json")
    original: str | None = None
    saved_at = project_file.stat().st_mtime
    pid = _pid_of(project_file)
    try:
        meta = JsonReader(str(meta_file)).obj(parse_json_text(meta_file.read_bytes(),
                                                              str(meta_file)), "")
        value = meta.get("original_path")
        original = value if isinstance(value, str) else None
        stamp = meta.get("saved_at")
        if isinstance(stamp, (int, float)) and not isinstance(stamp, bool) \
                and 0 < stamp < 1e11:
            saved_at = float(stamp)
    except (OSError, InputError):
        pass  # the project file is what counts; without its metadata it stays untitled
    return RecoveryFile(project_file, pid, original, saved_at)


def _unlink(path: Path) -> None:
    try:
        path.unlink()
    except FileNotFoundError:
        pass
