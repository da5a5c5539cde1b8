"""Recent files, kept in QSettings."""

from __future__ import annotations

from pathlib import Path

from PySide6.QtCore import QSettings

__all__ = ["RecentFiles"]

MAX_RECENT = 8


class RecentFiles:
    """Most recently opened project files, newest first."""

    KEY = "recent_projects"

    def __init__(self, settings: QSettings | None = None) -> None:
        self._settings = settings or QSettings("sbcore", "sbgui")

    def paths(self) -> list[str]:
        value = self._settings.value(self.KEY, [])
        if isinstance(value, str):
            value = [value]
        return [str(v) for v in (value or [])]

    def add(self, path: str) -> None:
        p = str(Path(path).resolve())
        paths = [p, *[q for q in self.paths() if q != p]][:MAX_RECENT]
        self._settings.setValue(self.KEY, paths)

    def clear(self) -> None:
        self._settings.setValue(self.KEY, [])
