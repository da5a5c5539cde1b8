"""Typed errors raised at the edges (files, command line) for user mistakes.

The command line maps :class:`InputError` to exit code 2 and the GUI to a dialog;
nothing else catches broad exceptions.
"""

from __future__ import annotations

import os

__all__ = ["InputError", "ModelError", "RecordingError"]


class InputError(ValueError):
    """A user mistake in a file or an argument, with where it is.

    Parameters
    ----------
    message : str
        What is wrong, in plain words.
    file : str or Path, optional
        The file concerned.
    line : int, optional
        1-based line number in that file.
    column : str, optional
        Column (CSV) name.
    field : str, optional
        Dotted field path (JSON), e.g. ``arms[0].cable.length_m``.
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | os.PathLike[str] | None = None,
        line: int | None = None,
        column: str | None = None,
        field: str | None = None,
    ) -> None:
        self.message = message
        self.file = None if file is None else str(file)
        self.line = line
        self.column = column
        self.field = field
        super().__init__(self.__str__())

    #: how the message names ``line`` and ``field`` (subclasses name their own kind of place)
    line_word = "line"
    field_word = "field"

    def _within_file(self) -> list[str]:
        """Places inside the file between the file and the line (none here)."""
        return []

    def __str__(self) -> str:
        where = [] if self.file is None else [self.file]
        where += self._within_file()
        if self.line is not None:
            where.append(f"{self.line_word} {self.line}")
        if self.column is not None:
            where.append(f"column '{self.column}'")
        if self.field is not None:
            where.append(f"{self.field_word} '{self.field}'")
        prefix = ", ".join(where)
        return f"{prefix}: {self.message}" if prefix else self.message


class ModelError(InputError):
    """A damper model file or model value is invalid."""


class RecordingError(InputError):
    """A recording file is invalid."""
