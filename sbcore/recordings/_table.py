"""Tolerant reader for the small CSV tables of sbcore recordings (no pandas needed).

It accepts what real exports contain — a UTF-8 byte-order mark, UTF-16 text, CRLF or CR line
ends, comma, semicolon or tab separators, decimal commas in semicolon/tab files, quoted
cells, a trailing separator on every line — and reports every problem as a
:class:`~sbcore.errors.RecordingError` naming the file, the 1-based line and the column.
What it had to assume is returned as plain-language notes.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import RecordingError
from ..limits import MAX_MAGNITUDE, read_input_bytes

__all__ = ["Table", "parse_number", "read_table", "read_text", "split_table"]

_METADATA = re.compile(r"^#\s*([A-Za-z_][A-Za-z0-9_.\-]*)\s*:\s*(.*?)\s*$")
_NUMBER = re.compile(r"^[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?$")
_NAN = {"nan", "+nan", "-nan", "nan(ind)", "#n/a", "n/a", "na", "#num!"}
_INF = {"inf", "+inf", "-inf", "infinity", "+infinity", "-infinity", "1.#inf", "-1.#inf"}


@dataclass(frozen=True)
class Table:
    """A CSV table split into metadata, header and data rows.

    Attributes
    ----------
    source : str
        File name used in messages.
    metadata : dict[str, str]
        ``# key: value`` comments, in file order.
    metadata_lines : dict[str, int]
        Line of each metadata key.
    header : tuple[str, ...]
        Column names, stripped.
    header_line : int
        1-based line of the header.
    rows : tuple[tuple[int, tuple[str, ...]], ...]
        ``(line, cells)`` of each data row; every row has ``len(header)`` cells.
    delimiter : str
        The separator found in the header.
    decimal_comma : bool
        True when cells use a decimal comma (only with ``;`` or tab separators).
    notes : tuple[str, ...]
        What the reader assumed, in plain words.
    """

    source: str
    metadata: dict[str, str]
    metadata_lines: dict[str, int]
    header: tuple[str, ...]
    header_line: int
    rows: tuple[tuple[int, tuple[str, ...]], ...]
    delimiter: str
    decimal_comma: bool
    notes: tuple[str, ...]

    def number(self, line: int, column: str, cell: str) -> float:
        """Parse one cell as a finite float (see :func:`parse_number`)."""
        return parse_number(cell, file=self.source, line=line, column=column,
                            decimal_comma=self.decimal_comma)


def read_text(path: str | Path) -> tuple[str, tuple[str, ...]]:
    """Read a text file, guessing its encoding.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    text : str
        The decoded text, without a byte-order mark.
    notes : tuple[str, ...]
        What was assumed about the encoding.

    Raises
    ------
    RecordingError
        The file cannot be read, is empty or is binary.
    """
    data = read_input_bytes(path, error=RecordingError)
    notes: list[str] = []
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        try:
            text = data.decode("utf-16")
        except UnicodeDecodeError:
            raise RecordingError("starts with a UTF-16 mark but is not UTF-16 text",
                                 file=path, line=1) from None
        notes.append("read as UTF-16 text")
    else:
        if b"\x00" in data:
            line = data[: data.index(b"\x00")].count(b"\n") + 1
            raise RecordingError("binary data (NUL byte): not a CSV text file", file=path,
                                 line=line)
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            text = data.decode("latin-1")
            line = data[: exc.start].count(b"\n") + 1
            notes.append(f"not UTF-8 (first odd byte on line {line}); read as Latin-1")
    text = text.lstrip("\ufeff").replace("\r\n", "\n").replace("\r", "\n")
    if not text.strip():
        raise RecordingError("the file is empty", file=path)
    return text, tuple(notes)


def _split(line: str, delimiter: str, file: str, lineno: int) -> list[str]:
    try:
        cells = next(csv.reader([line], delimiter=delimiter, skipinitialspace=True))
    except (csv.Error, StopIteration) as exc:
        raise RecordingError(f"unreadable CSV line ({exc})", file=file, line=lineno) from None
    return [c.strip() for c in cells]


def _detect_delimiter(header: str) -> str:
    for candidate in (";", "\t", ","):
        if candidate in header:
            return candidate
    return ","


def split_table(text: str, source: str) -> Table:
    """Split decoded CSV text into metadata, header and rows.

    Parameters
    ----------
    text : str
        Decoded text with ``\\n`` line ends.
    source : str
        File name for messages.

    Returns
    -------
    Table

    Raises
    ------
    RecordingError
        No header, an empty or duplicate column name, a ragged row, duplicate metadata.
    """
    metadata: dict[str, str] = {}
    metadata_lines: dict[str, int] = {}
    notes: list[str] = []
    header: list[str] | None = None
    header_line = 0
    delimiter = ","
    raw_rows: list[tuple[int, list[str]]] = []
    trailing = False
    for lineno, line in enumerate(text.split("\n"), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            match = _METADATA.match(stripped.rstrip(",;\t "))
            if match:
                key, value = match.group(1), match.group(2).strip()
                if key in metadata and metadata[key] != value:
                    raise RecordingError(
                        f"metadata '{key}' given twice with different values "
                        f"('{metadata[key]}' on line {metadata_lines[key]}, '{value}' here)",
                        file=source, line=lineno, field=key)
                metadata[key] = value
                metadata_lines.setdefault(key, lineno)
            continue
        if header is None:
            delimiter = _detect_delimiter(stripped)
            header = _split(stripped, delimiter, source, lineno)
            header_line = lineno
            if len(header) > 1 and header[-1] == "":
                header.pop()
                trailing = True
            seen: set[str] = set()
            for position, name in enumerate(header, start=1):
                if not name:
                    raise RecordingError(f"column {position} of the header has no name",
                                         file=source, line=lineno)
                if name in seen:
                    raise RecordingError("duplicate column name", file=source, line=lineno,
                                         column=name)
                seen.add(name)
            continue
        cells = _split(stripped, delimiter, source, lineno)
        if trailing and len(cells) == len(header) + 1 and cells[-1] == "":
            cells.pop()
        if len(cells) < len(header):
            raise RecordingError(
                f"ragged row: {len(cells)} cells where the header has {len(header)}; "
                f"missing from here on", file=source, line=lineno, column=header[len(cells)])
        if len(cells) > len(header):
            raise RecordingError(
                f"ragged row: {len(cells)} cells where the header has {len(header)} "
                f"(extra cell '{cells[len(header)]}' after the last column)",
                file=source, line=lineno, column=header[-1])
        raw_rows.append((lineno, cells))
    if header is None:
        raise RecordingError("no header line (only comments or blank lines)", file=source)
    decimal_comma = delimiter != "," and any("," in c for _, cells in raw_rows for c in cells)
    if delimiter != ",":
        name = {";": "semicolon", "\t": "tab"}[delimiter]
        notes.append(f"{name}-separated file" + (
            "; read ',' in numbers as the decimal point" if decimal_comma else ""))
    rows = tuple((n, tuple(c)) for n, c in raw_rows)
    return Table(source, metadata, metadata_lines, tuple(header), header_line, rows,
                 delimiter, decimal_comma, tuple(notes))


def read_table(path: str | Path) -> Table:
    """Read and split a CSV file (see :func:`read_text` and :func:`split_table`)."""
    text, notes = read_text(path)
    table = split_table(text, str(path))
    if notes:
        table = Table(table.source, table.metadata, table.metadata_lines, table.header,
                      table.header_line, table.rows, table.delimiter, table.decimal_comma,
                      notes + table.notes)
    return table


def parse_number(cell: str, *, file: str, line: int, column: str,
                 decimal_comma: bool = False) -> float:
    """Parse a CSV cell as a finite float.

    Parameters
    ----------
    cell : str
        The stripped cell text.
    file, line, column
        Where the cell is, for messages.
    decimal_comma : bool
        Accept ``,`` as the decimal point.

    Returns
    -------
    float

    Raises
    ------
    RecordingError
        Empty, non-numeric, NaN or infinite cells, each with its own message.
    """
    text = cell.strip()
    if decimal_comma and text.count(",") == 1 and "." not in text:
        text = text.replace(",", ".")
    if not text:
        raise RecordingError("empty cell where a number is required", file=file, line=line,
                             column=column)
    lowered = text.lower()
    if lowered in _NAN:
        raise RecordingError(f"NaN value '{cell}': every cell must be a finite number",
                             file=file, line=line, column=column)
    if lowered in _INF:
        raise RecordingError(f"infinite value '{cell}': every cell must be a finite number",
                             file=file, line=line, column=column)
    if not _NUMBER.match(text):
        shown = cell if len(cell) <= 24 else f"{cell[:12]}...({len(cell)} characters)"
        raise RecordingError(f"not a number: '{shown}'", file=file, line=line, column=column)
    value = float(text)
    shown = cell if len(cell) <= 24 else f"{cell[:12]}...({len(cell)} characters)"
    if not math.isfinite(value):
        raise RecordingError(f"value '{shown}' overflows to infinity", file=file, line=line,
                             column=column)
    if abs(value) > MAX_MAGNITUDE:
        raise RecordingError(f"value '{shown}' is out of range (magnitude at most "
                             f"{MAX_MAGNITUDE:g})", file=file, line=line, column=column)
    return value
