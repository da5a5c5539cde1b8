"""Typed reading of parsed project JSON: every wrong type names its field.

A project file (``.sbproj``) and a recovery file are user input; whatever they hold, reading
them raises one typed error (:class:`sbcore.errors.InputError` or a subclass given by the
caller) naming the file and the dotted field, never a ``KeyError``/``TypeError``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from sbcore.errors import InputError

__all__ = ["JsonReader", "parse_json_text", "read_json_object", "MAX_PROJECT_BYTES",
           "MAX_JSON_DEPTH"]

#: largest project or recovery file read [bytes]; a project holds paths, not data
MAX_PROJECT_BYTES = 64 * 1024 * 1024
#: deepest nesting of JSON arrays/objects accepted (a project needs fewer than 10)
MAX_JSON_DEPTH = 64

_MISSING = object()


def _depth_ok(text: str, limit: int) -> int | None:
    """The 1-based line where nesting first exceeds ``limit``, else None (strings skipped)."""
    depth = 0
    line = 1
    in_string = False
    escaped = False
    for ch in text:
        if ch == "\n":
            line += 1
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
            continue
        if ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > limit:
                return line
        elif ch in "]}":
            depth -= 1
    return None


def parse_json_text(raw: bytes, file: str, error: type[InputError] = InputError) -> Any:
    """Decode UTF-8 ``raw`` and parse it as JSON (no NaN/Infinity, bounded nesting).

    Raises
    ------
    InputError (or ``error``)
        Naming ``file`` and, where known, the line.
    """
    if len(raw) > MAX_PROJECT_BYTES:
        raise error(f"file too large ({len(raw)} bytes; at most {MAX_PROJECT_BYTES})", file=file)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        line = raw[:err.start].count(b"\n") + 1
        raise error(f"not a UTF-8 text file (byte {err.start})", file=file, line=line) from None
    deep = _depth_ok(text, MAX_JSON_DEPTH)
    if deep is not None:
        raise error(f"JSON nested deeper than {MAX_JSON_DEPTH} levels", file=file, line=deep)

    def constant(name: str) -> float:
        raise ValueError(f"{name} is not a number JSON allows")

    try:
        return json.loads(text, parse_constant=constant)
    except json.JSONDecodeError as err:
        raise error(f"not valid JSON: {err.msg}", file=file, line=err.lineno) from None
    except (ValueError, RecursionError) as err:  # 4300+ digit integers, NaN, Infinity
        raise error(f"not valid JSON: {err}", file=file) from None


@dataclass(frozen=True)
class JsonReader:
    """Reads typed values out of parsed JSON, raising ``error`` with file and field."""

    file: str | None = None
    error: type[InputError] = InputError

    def fail(self, field: str, message: str) -> InputError:
        return self.error(message, file=self.file, field=field or None)

    def obj(self, value: Any, field: str) -> Mapping[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(field, f"must be a JSON object, not {_kind(value)}")
        return value

    def array(self, value: Any, field: str, *, max_length: int = 100_000) -> list[Any]:
        if not isinstance(value, list):
            raise self.fail(field, f"must be a JSON array, not {_kind(value)}")
        if len(value) > max_length:
            raise self.fail(field, f"has {len(value)} entries; at most {max_length}")
        return value

    def get(self, data: Mapping[str, Any], key: str, field: str, default: Any = _MISSING) -> Any:
        if key in data:
            return data[key]
        if default is _MISSING:
            raise self.fail(_join(field, key), "missing")
        return default

    def number(self, data: Mapping[str, Any], key: str, field: str, default: Any = _MISSING,
               *, nullable: bool = False, finite: bool = True) -> float:
        """A JSON number (``None`` gives NaN when ``nullable``)."""
        value = self.get(data, key, field, default)
        where = _join(field, key)
        if value is None and nullable:
            return math.nan
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(where, f"must be a number, not {_kind(value)}")
        try:
            number = float(value)
        except OverflowError:
            raise self.fail(where, "number too large") from None
        if finite and not math.isfinite(number):
            raise self.fail(where, "must be a finite number")
        return number

    def integer(self, data: Mapping[str, Any], key: str, field: str, default: Any = _MISSING,
                *, minimum: int | None = None, maximum: int | None = None) -> int:
        value = self.get(data, key, field, default)
        where = _join(field, key)
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(where, f"must be a whole number, not {_kind(value)}")
        if minimum is not None and value < minimum:
            raise self.fail(where, f"must be at least {minimum}")
        if maximum is not None and value > maximum:
            raise self.fail(where, f"must be at most {maximum}")
        return value

    def boolean(self, data: Mapping[str, Any], key: str, field: str,
                default: Any = _MISSING) -> bool:
        value = self.get(data, key, field, default)
        if not isinstance(value, bool):
            raise self.fail(_join(field, key), f"must be true or false, not {_kind(value)}")
        return value

    def string(self, data: Mapping[str, Any], key: str, field: str,
               default: Any = _MISSING) -> str:
        value = self.get(data, key, field, default)
        if not isinstance(value, str):
            raise self.fail(_join(field, key), f"must be a string, not {_kind(value)}")
        return value

    def numbers(self, data: Mapping[str, Any], key: str, field: str,
                default: Any = _MISSING, *, nullable: bool = False) -> dict[str, float]:
        """An object of name -> number."""
        value = self.get(data, key, field, default)
        where = _join(field, key)
        if value is None:
            return {}
        out = {}
        for name in self.obj(value, where):
            out[str(name)] = self.number(value, name, where, nullable=nullable)
        return out


def _join(field: str, key: str) -> str:
    return f"{field}.{key}" if field else key


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    return {bool: "true/false", int: "a number", float: "a number", str: "a string",
            list: "an array", dict: "an object"}.get(type(value), type(value).__name__)


def read_json_object(path: str, error: type[InputError] = InputError) -> dict[str, Any]:
    """The JSON object in the file ``path`` (a report or result the GUI opens).

    Raises
    ------
    InputError (or ``error``)
        Not a regular file, too large, not UTF-8, not JSON, nested too deeply, or not an
        object -- naming the file and, where known, the line.
    """
    from sbcore.jsonfile import read_json_file

    data = read_json_file(path, error=error)
    if not isinstance(data, dict):
        raise error(f"must hold a JSON object, not {_kind(data)}", file=path)
    return data
