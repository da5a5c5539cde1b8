"""Typed numbers, read exactly as typed (Qt-free): never rescaled, clamped or reinterpreted.

A field accepts the decimal separator of the user's locale and the point; thousands
separators are refused (``"0,5"`` in an English locale is not 5), so is anything out of
range — with a message that says what is wrong, for the field to show beside itself.
"""

from __future__ import annotations

import math
import re

from sbcore.errors import InputError

__all__ = ["parse_decimal", "format_decimal"]

_NUMBER = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")


def parse_decimal(text: str, *, decimal_point: str = ".", minimum: float | None = None,
                  maximum: float | None = None, unit: str = "", field: str | None = None
                  ) -> float:
    """The number typed as ``text``.

    Parameters
    ----------
    text : str
        What the user typed: ``"0.5"``, ``"-6.5e8"``, ``"−3"``; with ``decimal_point=","``
        also ``"0,5"``.
    decimal_point : str
        The locale's decimal separator (the point is always accepted too).
    minimum, maximum : float, optional
        Inclusive limits, in the field's unit.
    unit : str
        The field's unit, for the message.
    field : str, optional
        Field name for the :class:`InputError`.

    Raises
    ------
    InputError
        Not a number, not finite, or outside ``[minimum, maximum]`` — the value is never
        changed to fit.

    Examples
    --------
    >>> parse_decimal("0,5", decimal_point=",")
    0.5
    >>> parse_decimal("25", maximum=20.0, unit="kg/m")
    Traceback (most recent call last):
    ...
    sbcore.errors.InputError: 25 is too large: at most 20 kg/m
    """
    raw = text.strip().replace("−", "-").replace("\u2009", "").replace(" ", "")
    if not raw:
        raise InputError("type a number", field=field)
    normal = raw
    if decimal_point != "." and decimal_point in raw:
        if "." in raw:
            raise InputError(f"{text.strip()!r}: use one decimal separator "
                             f"({decimal_point!r} or '.')", field=field)
        normal = raw.replace(decimal_point, ".")
    if not _NUMBER.fullmatch(normal):
        if "," in raw and decimal_point == ".":
            raise InputError(f"{text.strip()!r} is not a number here: the decimal separator "
                             "is '.' (no thousands separators)", field=field)
        raise InputError(f"{text.strip()!r} is not a number", field=field)
    try:
        value = float(normal)
    except OverflowError:  # pragma: no cover - float() gives inf instead
        value = math.inf
    if not math.isfinite(value):
        raise InputError(f"{text.strip()!r} is too large to be a number", field=field)
    units = f" {unit}" if unit else ""
    if minimum is not None and value < minimum:
        raise InputError(f"{text.strip()} is too small: at least {minimum:g}{units}",
                         field=field)
    if maximum is not None and value > maximum:
        raise InputError(f"{text.strip()} is too large: at most {maximum:g}{units}",
                         field=field)
    return value


def format_decimal(value: float, *, decimal_point: str = ".", digits: int = 6) -> str:
    """``value`` with ``digits`` significant digits and the locale's decimal separator."""
    text = f"{value:.{digits}g}"
    return text.replace(".", decimal_point) if decimal_point != "." else text
