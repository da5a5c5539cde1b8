"""Read a JSON input file safely: one typed error for every way it can be wrong.

Models, import maps and conductor files are read through :func:`read_json_file`: the file
is checked before it is opened (a regular file within the size limit,
:func:`sbcore.limits.check_input_file`), decoded as UTF-8, and parsed; what Python's
``json`` module raises besides :class:`json.JSONDecodeError` — :class:`RecursionError` on
deeply nested arrays, :class:`ValueError` on integers of more than 4300 digits — becomes
the caller's error class with a message, never a traceback.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from .errors import InputError
from .limits import read_input_bytes

__all__ = ["read_json_file", "parse_json_text"]


def parse_json_text(text: str, *, source: str | os.PathLike[str] | None,
                    error: type[InputError] = InputError) -> Any:
    """Parse JSON ``text``; every failure is an ``error`` naming ``source`` (and the line)."""
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"is not valid JSON: {exc.msg}", file=source, line=exc.lineno) from None
    except RecursionError:
        raise error("is not valid JSON here: nested too deeply", file=source) from None
    except ValueError as exc:  # e.g. an integer of more than 4300 digits
        raise error(f"is not valid JSON here: {str(exc)[:120]}", file=source) from None


def read_json_file(path: str | os.PathLike[str], *, error: type[InputError] = InputError,
                   model: bool = True) -> Any:
    """Parsed JSON of ``path`` (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The file.
    error : type
        The :class:`~sbcore.errors.InputError` subclass to raise.
    model : bool
        Apply the (smaller) model-file size limit.

    Raises
    ------
    InputError (or ``error``)
        Not a regular file, too large, not UTF-8, not JSON, nested too deeply.
    """
    p = Path(path)
    raw = read_input_bytes(p, model=model, error=error)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise error("is not a UTF-8 text file", file=p, line=line) from None
    return parse_json_text(text, source=p, error=error)
