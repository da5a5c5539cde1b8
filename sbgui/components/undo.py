"""Undo / redo of model edits as a stack of immutable snapshots.

A :class:`sbcore.Damper` is a frozen dataclass, so a snapshot is the object itself.
Consecutive edits that share a ``merge_key`` (a spin box being typed into, a sensor being
dragged) collapse into one undo step, as ``QUndoCommand.mergeWith`` does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, TypeVar

__all__ = ["SnapshotStack"]

T = TypeVar("T")


@dataclass(frozen=True)
class _Step(Generic[T]):
    state: T
    label: str
    merge_key: str | None


class SnapshotStack(Generic[T]):
    """Past and future states around the current one.

    Parameters
    ----------
    initial : T
        The current state.
    limit : int
        Most undo steps kept.
    """

    def __init__(self, initial: T, limit: int = 200) -> None:
        self._current = initial
        self._undo: list[_Step[T]] = []
        self._redo: list[_Step[T]] = []
        self._limit = limit
        self._last_key: str | None = None

    @property
    def current(self) -> T:
        return self._current

    def push(self, state: T, label: str, merge_key: str | None = None) -> None:
        """Make ``state`` current; the previous state becomes one undo step."""
        if merge_key is not None and merge_key == self._last_key and self._undo:
            self._current = state  # same gesture: keep the state before it as the undo step
            self._redo.clear()
            return
        self._undo.append(_Step(self._current, label, merge_key))
        del self._undo[: -self._limit]
        self._redo.clear()
        self._current = state
        self._last_key = merge_key

    def reset(self, state: T) -> None:
        """Forget the history (a newly opened project)."""
        self._current = state
        self._undo.clear()
        self._redo.clear()
        self._last_key = None

    def end_gesture(self) -> None:
        """The next push starts a new undo step even with the same merge key."""
        self._last_key = None

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    @property
    def undo_label(self) -> str:
        return self._undo[-1].label if self._undo else ""

    @property
    def redo_label(self) -> str:
        return self._redo[-1].label if self._redo else ""

    def undo(self) -> T:
        step = self._undo.pop()
        self._redo.append(_Step(self._current, step.label, step.merge_key))
        self._current = step.state
        self._last_key = None
        return self._current

    def redo(self) -> T:
        step = self._redo.pop()
        self._undo.append(_Step(self._current, step.label, step.merge_key))
        self._current = step.state
        self._last_key = None
        return self._current
