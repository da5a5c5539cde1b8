"""Elapsed time and a time estimate for a running job, in words (Qt-free)."""

from __future__ import annotations

import math

__all__ = ["format_duration", "remaining_s", "progress_text"]


def format_duration(seconds: float) -> str:
    """``"8 s"``, ``"2 min 05 s"``, ``"1 h 03 min"``."""
    if not math.isfinite(seconds) or seconds < 0:
        return "—"
    s = int(round(seconds))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {(s % 3600) // 60:02d} min"


def remaining_s(elapsed_s: float, done: float, total: float) -> float:
    """Time left at the pace so far: ``elapsed * (total - done) / done`` (NaN before any)."""
    if done <= 0 or total <= 0 or not math.isfinite(elapsed_s):
        return math.nan
    return elapsed_s * max(total - done, 0.0) / done


def progress_text(elapsed_s: float, done: float, total: float, *, upper_bound: bool = False
                  ) -> str:
    """``"elapsed 12 s, about 40 s left"``; ``upper_bound``: the job may end sooner."""
    left = remaining_s(elapsed_s, done, total)
    text = f"elapsed {format_duration(elapsed_s)}"
    if math.isfinite(left):
        text += f", {'at most ' if upper_bound else ''}about {format_duration(left)} left"
    else:
        text += ", estimating the time left…"
    return text
