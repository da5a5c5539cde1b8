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
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from . import limits
from .errors import InputError
from .limits import read_input_bytes

__all__ = ["read_json_file", "parse_json_text", "FieldReader", "MISSING", "finite_float",
           "describe_json_value"]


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


MISSING = object()  # a field with no default: its absence is an error


class FieldReader:
    """Pulls typed fields out of parsed JSON, raising ``error`` with the file and field path.

    The one reader behind the model and conductor files: every number is finite and within
    :data:`sbcore.limits.MAX_MAGNITUDE`, every string valid Unicode, every message names the
    dotted field.
    """

    def __init__(self, source: str | None, error: type[InputError] = InputError) -> None:
        self.source = source
        self.error = error

    def fail(self, field: str, message: str) -> InputError:
        return self.error(message, file=self.source, field=field or None)

    def obj(self, value: Any, path: str) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(path, f"must be a JSON object, got {describe_json_value(value)}")
        return value

    def get(self, d: Mapping[str, Any], key: str, path: str, default: Any = MISSING) -> Any:
        full = f"{path}.{key}" if path else key
        if key not in d:
            if default is MISSING:
                raise self.fail(full, "is missing")
            return default
        return d[key]

    def number(
        self,
        d: Mapping[str, Any],
        key: str,
        path: str,
        *,
        default: Any = MISSING,
        positive: bool = False,
        nonnegative: bool = False,
        nullable: bool = False,
    ) -> Any:
        full = f"{path}.{key}" if path else key
        value = self.get(d, key, path, default)
        if value is None and nullable:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(full, f"must be a number, got {describe_json_value(value)}")
        number = finite_float(value)
        if number is None and isinstance(value, int):
            raise self.fail(full, f"a {len(str(abs(value)))}-digit integer is out of range "
                                  f"(magnitude at most {limits.MAX_MAGNITUDE:g})")
        if number is None:
            raise self.fail(full, "must be finite")
        value = number
        if positive and value <= 0:
            raise self.fail(full, f"must be positive, got {value:g}")
        if nonnegative and value < 0:
            raise self.fail(full, f"must not be negative, got {value:g}")
        if abs(value) > limits.MAX_MAGNITUDE:
            raise self.fail(full, f"{value:g} is out of range (magnitude at most "
                                  f"{limits.MAX_MAGNITUDE:g})")
        if positive and value < limits.MIN_POSITIVE:
            raise self.fail(full, f"{value:g} is out of range (at least {limits.MIN_POSITIVE:g})")
        return value

    def integer(self, d: Mapping[str, Any], key: str, path: str, default: Any) -> int:
        full = f"{path}.{key}"
        value = self.get(d, key, path, default)
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(full, f"must be a whole number, got {describe_json_value(value)}")
        if value < 1:
            raise self.fail(full, f"must be at least 1, got {value}")
        return value

    def string(self, d: Mapping[str, Any], key: str, path: str, default: Any = MISSING) -> str:
        full = f"{path}.{key}" if path else key
        value = self.get(d, key, path, default)
        if not isinstance(value, str):
            raise self.fail(full, f"must be a string, got {describe_json_value(value)}")
        try:
            value.encode("utf-8")
        except UnicodeEncodeError:
            raise self.fail(full, "is not valid Unicode text (a lone surrogate escape)") from None
        return value


def finite_float(value: int | float) -> float | None:
    """``float(value)``, or None when it is not finite (NaN, inf, an int beyond float)."""
    try:
        out = float(value)
    except OverflowError:
        return None
    return out if math.isfinite(out) else None


def describe_json_value(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true/false"
    if isinstance(value, str):
        return f"text {value!r}"
    if isinstance(value, (int, float)):
        text = repr(value)
        return f"number {text if len(text) <= 24 else text[:12] + '...'}"
    if isinstance(value, list):
        return "a list"
    return "an object" if isinstance(value, Mapping) else type(value).__name__
