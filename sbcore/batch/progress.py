"""A terminal progress bar: counts, elapsed time and ETA, on one line of a terminal (or one
line per update when the stream is not a terminal, as in a log file)."""

from __future__ import annotations

import sys
from typing import TextIO

__all__ = ["ProgressBar", "format_duration"]


def format_duration(seconds: float | None) -> str:
    """``h:mm:ss`` (or ``m:ss``); ``--:--`` when unknown."""
    if seconds is None:
        return "--:--"
    s = int(round(max(0.0, seconds)))
    h, rem = divmod(s, 3600)
    m, s = divmod(rem, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class ProgressBar:
    """Draw ``[#####.....]  7/12  ok 5  failed 1  skipped 1  0:41 elapsed  ETA 0:30``.

    Parameters
    ----------
    stream : text stream, default ``sys.stderr``
    width : int
        Characters of the bar itself.
    """

    def __init__(self, stream: TextIO | None = None, width: int = 30) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._drawn = False

    def line(self, done: int, total: int, counts: dict[str, int], elapsed_s: float,
             eta_s: float | None, note: str = "") -> str:
        filled = int(self.width * done / total) if total else self.width
        bar = "#" * filled + "." * (self.width - filled)
        parts = [f"[{bar}] {done:>{len(str(total))}}/{total}"]
        parts += [f"{name} {n}" for name, n in counts.items()]
        parts += [f"{format_duration(elapsed_s)} elapsed", f"ETA {format_duration(eta_s)}"]
        text = "  ".join(parts)
        return f"{text}  {note}" if note else text

    def update(self, done: int, total: int, counts: dict[str, int], elapsed_s: float,
               eta_s: float | None, note: str = "") -> None:
        text = self.line(done, total, counts, elapsed_s, eta_s, note)
        if self.tty:
            self.stream.write("\r\x1b[K" + text)
            self._drawn = True
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty and self._drawn:
            self.stream.write("\n")
            self.stream.flush()
        self._drawn = False
