"""Autosave and crash recovery, Qt-free.

While a project is open, :meth:`Autosaver.save` writes it every few seconds to a
recovery file in the user's cache folder (atomically); a clean exit removes it.  At
start-up, a recovery file that is still there means the last session did not end
normally, and the application offers to restore it.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from .project import Project

__all__ = ["Autosaver", "default_recovery_dir"]

RECOVERY_NAME = "recovery.sbproj"
META_NAME = "recovery.json"


def default_recovery_dir() -> Path:
    root = os.environ.get("SBGUI_RECOVERY_DIR")
    if root:
        return Path(root)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "sbgui"


class Autosaver:
    """Writes recovery copies of a project and finds them after a crash."""

    def __init__(self, folder: Path | None = None) -> None:
        self.folder = Path(folder) if folder is not None else default_recovery_dir()
        self._owned = False  # this session wrote (or took over) the recovery file

    @property
    def recovery_file(self) -> Path:
        return self.folder / RECOVERY_NAME

    @property
    def _meta_file(self) -> Path:
        return self.folder / META_NAME

    def save(self, project: Project) -> None:
        """Write the recovery copy (recording paths absolute) and where it came from."""
        self.folder.mkdir(parents=True, exist_ok=True)
        project.write(self.recovery_file)
        self._owned = True
        meta = {"original_path": project.path, "pid": os.getpid()}
        tmp = self._meta_file.with_suffix(".tmp")
        tmp.write_text(json.dumps(meta), encoding="utf-8")
        os.replace(tmp, self._meta_file)

    def pending(self) -> bool:
        """A recovery file is left by a session that did not exit cleanly."""
        return self.recovery_file.is_file()

    def original_path(self) -> str | None:
        try:
            return json.loads(self._meta_file.read_text(encoding="utf-8")).get("original_path")
        except (OSError, ValueError):
            return None

    def recover(self) -> tuple[Project, list]:
        """The recovered project (marked modified, with its original file name)."""
        project, problems = Project.open(self.recovery_file)
        self._owned = True
        project.adopt_path(self.original_path())
        return project, problems

    def discard_own(self) -> None:
        """Remove the recovery file if this session wrote it (a clean exit)."""
        if self._owned:
            self.discard()

    def discard(self) -> None:
        self._owned = False
        for p in (self.recovery_file, self._meta_file):
            try:
                p.unlink()
            except FileNotFoundError:
                pass
