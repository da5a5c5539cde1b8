"""Import another tool's export (spec/formats.md §4) as a ``sbcore-steppedsine/1`` recording.

The export is a table — CSV, TSV or semicolon text in any encoding the stepped-sine reader
accepts (UTF-8 with or without a byte-order mark, UTF-16, Latin-1; decoded by
:func:`._table.read_text`), or a sheet of an ``.xlsx`` workbook (openpyxl) — and an
``sbcore-import/1`` map (:mod:`.importmap`) says which column is what.

Conversion to the stepped-sine convention (complex amplitudes ``A e^{i phi}`` of
``a(t) = A cos(w t + phi)``, phases relative to the base acceleration, SI units):

- every value is first scaled to SI (g = 9.80665 m/s^2, mm, um, kN, lbf = 4.4482216152605 N);
- the export's phases are relative to its **reference signal as exported**: the reference
  amplitude ``R`` (a column, or the map's ``reference_level``) has phase 0 in its own quantity;
- velocity and displacement become acceleration with ``a = i w v`` and ``a = -w^2 x``; the
  reference itself becomes ``a_ref = conv(R)``, and every channel is then turned by
  ``-arg(a_ref)`` so that the base acceleration has phase 0 (for a velocity reference and a
  velocity channel the two ``i w`` cancel: the phase is the same as exported);
- a transmissibility ``T`` (ratio, or dB = 20 log10 |T|) is the sensor / reference ratio
  of like quantities, so the sensor acceleration is ``T |a_ref|``;
- the force is scaled to N and turned like the channels.

Every problem is refused with a :class:`ForeignTableError` (a
:class:`~sbcore.errors.RecordingError`) naming the export file (and sheet), the row — the
1-based line of a text file, the row number of the sheet — and the column, or an
:class:`~.importmap.ImportMapError` naming the map's field.  What was converted or assumed
is in the recording's ``notes`` and, in the written file, in ``# import_note_NN:`` lines.
"""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..checksum import file_sha256
from ..errors import RecordingError
from ._table import Table, _detect_delimiter, _split, parse_number, read_text
from .csvfile import _test_and_eccentricity, save_steppedsine
from .importmap import (
    FREQUENCY_UNITS,
    ChannelMap,
    ImportMap,
    ImportMapError,
    load_import_map,
    unit_factor,
)
from .steppedsine import SteppedSine

__all__ = [
    "ForeignTable",
    "ForeignTableError",
    "convert_table",
    "import_recording",
    "import_to_file",
    "read_foreign_table",
]

XLSX_SUFFIXES = (".xlsx", ".xlsm")
Cell = str | float | None


class ForeignTableError(RecordingError):
    """A cell, row or column of an export does not fit its import map.

    ``line`` is the row: the 1-based line of a text file, or the sheet's row number of an
    ``.xlsx`` file (then ``sheet`` names the sheet).
    """

    def __init__(self, message: str, *, file: str | Path | None = None,
                 line: int | None = None, column: str | None = None,
                 field: str | None = None, sheet: str | None = None) -> None:
        self.sheet = sheet
        super().__init__(message, file=file, line=line, column=column, field=field)

    field_word = "map field"

    @property
    def line_word(self) -> str:  # type: ignore[override]
        return "row" if self.sheet is not None else "line"

    def _within_file(self) -> list[str]:
        return [] if self.sheet is None else [f"sheet '{self.sheet}'"]


@dataclass(frozen=True)
class ForeignTable:
    """An export split into header and rows, before any interpretation of the numbers.

    Attributes
    ----------
    source : str
        The export file.
    sheet : str or None
        Sheet name for a workbook, None for text.
    header : tuple[str, ...]
        Column names (stripped).
    header_row : int
        Row (text line, or sheet row) of the header, 1-based.
    rows : tuple[tuple[int, tuple[Cell, ...]], ...]
        ``(row number, cells)`` of each data row; text cells are strings, sheet cells
        numbers, strings or None.
    delimiter : str or None
        Separator of a text file.
    notes : tuple[str, ...]
        What the reader assumed (encoding, separator, skipped lines, sheet).
    preview : tuple[tuple[int, tuple[str, ...]], ...]
        The first lines of the file as they are (before the header too), for a preview.
    """

    source: str
    sheet: str | None
    header: tuple[str, ...]
    header_row: int
    rows: tuple[tuple[int, tuple[Cell, ...]], ...]
    delimiter: str | None
    notes: tuple[str, ...]
    preview: tuple[tuple[int, tuple[str, ...]], ...] = ()

    def error(self, message: str, *, row: int | None = None, column: str | None = None,
              field: str | None = None) -> ForeignTableError:
        """A :class:`ForeignTableError` located in this table."""
        return ForeignTableError(message, file=self.source, line=row, column=column,
                                 field=field, sheet=self.sheet)


# --- reading the table -------------------------------------------------------------------
def _is_blank(cells: Sequence[Cell]) -> bool:
    return all(c is None or (isinstance(c, str) and not c.strip()) for c in cells)


def _is_comment(cells: Sequence[Cell]) -> bool:
    for cell in cells:
        if cell is None or (isinstance(cell, str) and not cell.strip()):
            continue
        return isinstance(cell, str) and cell.lstrip().startswith("#")
    return False


def _locate_header(lines: Sequence[tuple[int, Sequence[Cell]]], imap: ImportMap, source: str,
                   sheet: str | None) -> tuple[int, int, int]:
    """Return (index of header in ``lines``, first data index, comment lines skipped)."""
    counted = 0
    comments = 0
    for k, (_, cells) in enumerate(lines):
        if _is_blank(cells):
            continue
        if _is_comment(cells):
            comments += 1
            continue
        if counted == imap.header_row:
            start = k + 1
            skipped = 0
            while skipped < imap.skip_rows_after_header and start < len(lines):
                if not _is_blank(lines[start][1]) and not _is_comment(lines[start][1]):
                    skipped += 1
                start += 1
            if skipped < imap.skip_rows_after_header:
                raise ForeignTableError(
                    f"the map skips {imap.skip_rows_after_header} row(s) after the header but "
                    f"the file ends after {skipped}", file=source, sheet=sheet,
                    field="skip_rows_after_header")
            return k, start, comments
        counted += 1
    raise ForeignTableError(
        f"no header: the map puts the column names on row {imap.header_row} (0-based, not "
        f"counting blank and '#' lines) but the file has only {counted} such row(s)",
        file=source, sheet=sheet, field="header_row")


def _header_names(cells: Sequence[Cell], row: int, source: str, sheet: str | None
                  ) -> tuple[str, ...]:
    names = ["" if c is None else str(c).strip() for c in cells]
    while names and not names[-1]:
        names.pop()
    return tuple(names)


def _read_text_table(path: Path, imap: ImportMap) -> ForeignTable:
    text, notes_in = read_text(path)
    source = str(path)
    notes = list(notes_in)
    raw = [(n, line) for n, line in enumerate(text.split("\n"), start=1)]
    delimiter = imap.delimiter
    # blank/comment detection works on the raw line: split only what is needed
    marks: list[tuple[int, Sequence[Cell]]] = [(n, [line]) for n, line in raw]
    k, start, comments = _locate_header(marks, imap, source, None)
    header_lineno, header_text = raw[k]
    if delimiter is None:
        delimiter = _detect_delimiter(header_text.strip())
        name = {";": "semicolon", "\t": "tab", ",": "comma"}[delimiter]
        notes.append(f"{name}-separated (found in the header, line {header_lineno})")
    header = _header_names(_split(header_text.strip(), delimiter, source, header_lineno),
                           header_lineno, source, None)
    rows: list[tuple[int, tuple[Cell, ...]]] = []
    for lineno, line in raw[start:]:
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            comments += bool(stripped)
            continue
        cells = _split(stripped, delimiter, source, lineno)
        while len(cells) > len(header) and cells[-1] == "":
            cells.pop()
        if len(cells) > len(header):
            raise ForeignTableError(
                f"ragged row: {len(cells)} cells where the header has {len(header)} "
                f"(extra cell '{cells[len(header)]}' after the last column)", file=source,
                line=lineno, column=header[-1] if header else None)
        rows.append((lineno, tuple(cells)))
    if comments:
        notes.append(f"skipped {comments} '#' comment line(s)")
    preview = tuple((n, _preview_cells(line, delimiter)) for n, line in raw[:200])
    return ForeignTable(source, None, header, header_lineno, tuple(rows), delimiter,
                        tuple(notes), preview)


def _preview_cells(line: str, delimiter: str) -> tuple[str, ...]:
    """A line split for display; a line the CSV reader cannot split is shown whole."""
    import csv

    if not line.strip():
        return ()
    try:
        return tuple(c.strip() for c in next(csv.reader([line.strip()], delimiter=delimiter)))
    except (csv.Error, StopIteration):
        return (line,)


def _xlsx_cell(value: object) -> Cell:
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, (_dt.datetime, _dt.date, _dt.time, _dt.timedelta)):
        return f"<date/time {value}>"
    return str(value)


def _read_xlsx_table(path: Path, imap: ImportMap) -> ForeignTable:
    try:
        import openpyxl
    except ImportError as exc:  # pragma: no cover - openpyxl is a core dependency
        raise ForeignTableError(f"reading .xlsx needs openpyxl ({exc})", file=path) from None
    source = str(path)
    try:
        book = openpyxl.load_workbook(path, read_only=True, data_only=True)
    except FileNotFoundError:
        raise ForeignTableError("no such file", file=path) from None
    except Exception as exc:  # openpyxl raises many kinds for a damaged or foreign file
        raise ForeignTableError(f"not a readable .xlsx workbook ({type(exc).__name__}: {exc})",
                                file=path) from None
    try:
        names = book.sheetnames
        notes: list[str] = []
        if imap.sheet is None:
            sheet = names[0]
            if len(names) > 1:
                notes.append(f"workbook has {len(names)} sheets; read the first, '{sheet}' "
                             "(the map names no sheet)")
        elif imap.sheet in names:
            sheet = imap.sheet
        else:
            raise ImportMapError(f"no sheet '{imap.sheet}' in {path.name} (its sheets: "
                                 f"{', '.join(names)})", file=imap.source, field="sheet")
        lines = [(n, tuple(_xlsx_cell(v) for v in values)) for n, values in
                 enumerate(book[sheet].iter_rows(values_only=True), start=1)]
    finally:
        book.close()
    if not lines:
        raise ForeignTableError("the sheet is empty", file=path, sheet=sheet)
    k, start, comments = _locate_header(lines, imap, source, sheet)
    header_row, header_cells = lines[k]
    header = _header_names(header_cells, header_row, source, sheet)
    rows = []
    for n, cells in lines[start:]:
        if _is_blank(cells):
            continue
        if _is_comment(cells):
            comments += 1
            continue
        extra = [c for c in cells[len(header):] if not _is_blank([c])]
        if extra:
            raise ForeignTableError(f"ragged row: a value '{extra[0]}' right of the last named "
                                    "column", file=path, sheet=sheet, line=n,
                                    column=header[-1] if header else None)
        rows.append((n, cells[: len(header)]))
    if comments:
        notes.append(f"skipped {comments} '#' comment row(s)")
    preview = tuple((n, tuple("" if c is None else str(c) for c in cells))
                    for n, cells in lines[:200])
    return ForeignTable(source, sheet, header, header_row, tuple(rows), None, tuple(notes),
                        preview)


def read_foreign_table(path: str | Path, imap: ImportMap) -> ForeignTable:
    """Split an export into header and rows as its map says (header row, skipped rows).

    Parameters
    ----------
    path : str or Path
        ``.xlsx``/``.xlsm`` workbook, or text (CSV, TSV, semicolon) in any encoding of §2.
    imap : ImportMap

    Raises
    ------
    ForeignTableError, ImportMapError
    """
    from ..limits import check_input_file

    path = Path(path)
    check_input_file(path, error=ForeignTableError)  # regular file within the size limit
    if path.suffix.lower() in XLSX_SUFFIXES:
        return _read_xlsx_table(path, imap)
    if path.suffix.lower() == ".xls":
        raise ForeignTableError("old binary Excel .xls is not read: save the sheet as .xlsx "
                                "or CSV", file=path)
    return _read_text_table(path, imap)


# --- interpreting the numbers ------------------------------------------------------------
@dataclass(frozen=True)
class _Columns:
    table: ForeignTable
    index: dict[str, int]
    decimal_comma: bool
    decimal_stated: bool = False

    def values(self, column: str, *, positive: bool = False, nonnegative: bool = False
               ) -> np.ndarray:
        table = self.table
        i = self.index[column]
        out = np.empty(len(table.rows))
        for r, (row, cells) in enumerate(table.rows):
            if i >= len(cells):
                raise table.error(f"ragged row: {len(cells)} cell(s), the column is number "
                                  f"{i + 1}", row=row, column=column)
            cell = cells[i]
            if cell is None or (isinstance(cell, str) and not cell.strip()):
                raise table.error("empty cell where a number is required", row=row,
                                  column=column)
            if isinstance(cell, float):
                if not math.isfinite(cell):
                    raise table.error(f"not a finite number: {cell}", row=row, column=column)
                value = cell
            else:
                try:
                    value = parse_number(cell, file=table.source, line=row, column=column,
                                         decimal_comma=self.decimal_comma)
                except RecordingError as exc:
                    hint = ""
                    if not self.decimal_comma and "," in cell and "." not in cell:
                        hint = (" (the map says decimal '.')" if self.decimal_stated else
                                " (a decimal comma? give \"decimal\": \",\" in the map)")
                    raise table.error(exc.message + hint, row=row, column=column) from None
            if positive and value <= 0:
                raise table.error(f"must be positive, not {cell}", row=row, column=column)
            if nonnegative and value < 0:
                raise table.error(f"negative amplitude {cell}", row=row, column=column)
            out[r] = value
        return out


def _has_comma(cell: Cell) -> bool:
    return isinstance(cell, str) and "," in cell


def _decimal_comma(table: ForeignTable, imap: ImportMap, notes: list[str]) -> bool:
    if imap.decimal is not None:
        if imap.decimal == "," and table.delimiter == ",":
            raise ImportMapError("decimal ',' in a comma-separated file cannot be told apart "
                                 "from the separator", file=imap.source, field="decimal")
        return imap.decimal == ","
    if table.delimiter in (None, ","):
        return False
    columns = [table.header.index(c) for c in imap.columns if c in table.header]
    found = any(_has_comma(cells[i]) for _, cells in table.rows for i in columns
                if i < len(cells))
    if found:
        notes.append("the map gives no 'decimal'; read ',' in numbers as the decimal point "
                     f"({'semicolon' if table.delimiter == ';' else 'tab'}-separated file)")
    return found


def _column_index(table: ForeignTable, imap: ImportMap) -> dict[str, int]:
    where = []
    where.append(("frequency.column", imap.frequency.column))
    if imap.reference is not None:
        where.append(("reference.column", imap.reference.column))
    for name, channel in imap.channels.items():
        where += [(f"channels.{name}.{k}", getattr(channel, k))
                  for k in ("amplitude", "phase", "real", "imag") if getattr(channel, k)]
    if imap.force is not None:
        where += [(f"force.{k}", getattr(imap.force, k))
                  for k in ("amplitude", "phase", "real", "imag") if getattr(imap.force, k)]
    index: dict[str, int] = {}
    for field, column in where:
        count = table.header.count(column)
        if count == 0:
            shown = ", ".join(f"'{h}'" for h in table.header if h)
            lowered = [h for h in table.header if h.lower() == column.lower()]
            hint = f" (found '{lowered[0]}': names are case-sensitive)" if lowered else ""
            raise table.error(f"no column '{column}' in the header{hint}; the header has: "
                              f"{shown}", row=table.header_row, column=column, field=field)
        if count > 1:
            raise table.error(f"the header names '{column}' {count} times: the map cannot "
                              "tell which is meant", row=table.header_row, column=column,
                              field=field)
        index[column] = table.header.index(column)
    return index


def _check_sweep(freq: np.ndarray, table: ForeignTable, column: str) -> None:
    rows = [r for r, _ in table.rows]
    seen: dict[float, int] = {}
    for i, f in enumerate(freq):
        if f in seen:
            raise table.error(f"duplicate frequency {f:g} Hz (also on row {seen[f]})",
                              row=rows[i], column=column)
        seen[f] = rows[i]
    if freq.size < 2:
        return
    up = freq[1] > freq[0]
    for i in range(2, freq.size):
        if (freq[i] > freq[i - 1]) != up:
            raise table.error(
                f"frequencies not monotonic: {freq[i]:g} Hz after {freq[i - 1]:g} Hz in a "
                f"sweep that starts {'increasing' if up else 'decreasing'}; a recording is "
                "one sweep, up or down", row=rows[i], column=column)


def _to_acceleration(quantity: str, values: np.ndarray, omega: np.ndarray) -> np.ndarray:
    if quantity == "velocity":
        return 1j * omega * values
    if quantity == "displacement":
        return -(omega**2) * values
    return values.astype(complex)


_RULE = {"velocity": "a = i w v", "displacement": "a = -w^2 x"}


def _describe_scale(quantity: str, unit: str) -> str:
    factor = unit_factor(quantity, unit)
    si = {"acceleration": "m/s2", "velocity": "m/s", "displacement": "m", "force": "N"}[quantity]
    return f"{unit}" if factor == 1.0 else f"{unit} (x {factor:g} to {si})"


def _complex_channel(cols: _Columns, channel: ChannelMap, label: str, notes: list[str]
                     ) -> np.ndarray:
    if channel.cartesian:
        assert channel.real is not None and channel.imag is not None
        value = cols.values(channel.real) + 1j * cols.values(channel.imag)
        notes.append(f"{label}: real/imaginary columns '{channel.real}', '{channel.imag}'")
        return value
    assert channel.amplitude is not None and channel.phase is not None
    db = channel.quantity == "transmissibility" and channel.unit == "dB"
    amplitude = cols.values(channel.amplitude, nonnegative=not db)
    if db:
        amplitude = 10.0 ** (amplitude / 20.0)
    phase = cols.values(channel.phase)
    if channel.phase_unit is None:
        notes.append(f"{label}: the map gives no phase_unit; phase '{channel.phase}' read in "
                     "degrees")
    if channel.phase_unit != "rad":
        phase = np.deg2rad(phase)
    elif channel.phase_unit == "rad":
        notes.append(f"{label}: phase '{channel.phase}' in rad")
    return amplitude * np.exp(1j * phase)


def convert_table(table: ForeignTable, imap: ImportMap) -> SteppedSine:
    """Interpret a split export with its map: units, quantities and phases to §2.

    Raises
    ------
    ForeignTableError
        A cell that is empty, not a number, NaN/infinite, a negative amplitude, a zero
        reference, a non-positive, duplicate or non-monotonic frequency — with row and column.
    ImportMapError
        A map column missing from the export.
    """
    notes = list(table.notes)
    if not table.rows:
        raise table.error("no data rows after the header", row=table.header_row)
    index = _column_index(table, imap)
    cols = _Columns(table, index, _decimal_comma(table, imap, notes), imap.decimal is not None)
    fcol = imap.frequency.column
    raw_f = cols.values(fcol, positive=True)
    frequency_hz = raw_f * FREQUENCY_UNITS[imap.frequency.unit]
    if imap.frequency.unit == "rad/s":
        notes.append(f"frequency: '{fcol}' in rad/s, divided by 2 pi")
    _check_sweep(frequency_hz, table, fcol)
    omega = 2.0 * np.pi * frequency_hz
    rows = [r for r, _ in table.rows]

    if imap.reference is not None:
        ref = imap.reference
        level = cols.values(ref.column, nonnegative=True)
        for i, value in enumerate(level):
            if value == 0:
                raise table.error("zero reference: the reference must move", row=rows[i],
                                  column=ref.column)
        quantity, unit = ref.quantity, ref.unit
        notes.append(f"reference: '{ref.column}', {quantity} in "
                     f"{_describe_scale(quantity, unit)}"
                     + (f", {_RULE[quantity]}" if quantity in _RULE else ""))
    else:
        assert imap.reference_level is not None
        lvl = imap.reference_level
        quantity, unit = lvl.quantity, lvl.unit
        level = np.full(frequency_hz.size, lvl.value)
        notes.append(f"reference: no column; the map states a constant {quantity} level of "
                     f"{lvl.value:g} {unit}"
                     + (f" ({_RULE[quantity]})" if quantity in _RULE else "")
                     + f"; phases are relative to that {quantity}")
    a_ref = _to_acceleration(quantity, level * unit_factor(quantity, unit), omega)
    base = np.abs(a_ref)
    turn = np.conj(a_ref / base)
    if quantity != "acceleration":
        shift = {"velocity": "-90", "displacement": "-180"}[quantity]
        notes.append(f"phases turned by {shift} deg: from the reference {quantity} to the "
                     "base acceleration")

    channels: dict[str, np.ndarray] = {}
    for name, channel in imap.channels.items():
        value = _complex_channel(cols, channel, name, notes)
        if channel.quantity == "transmissibility":
            channels[name] = value * base
            notes.append(f"{name}: transmissibility ({channel.unit}"
                         + (", |T| = 10^(dB/20)" if channel.unit == "dB" else "")
                         + ") x base acceleration")
        else:
            scaled = value * unit_factor(channel.quantity, channel.unit)
            channels[name] = _to_acceleration(channel.quantity, scaled, omega) * turn
            notes.append(f"{name}: {channel.quantity} in "
                         f"{_describe_scale(channel.quantity, channel.unit)}"
                         + (f", {_RULE[channel.quantity]}" if channel.quantity in _RULE else ""))
    force = None
    if imap.force is not None:
        value = _complex_channel(cols, imap.force, "force", notes)
        force = value * unit_factor("force", imap.force.unit) * turn
        notes.append(f"force: {_describe_scale('force', imap.force.unit)}")

    meta: dict[str, str] = {}
    if imap.test is not None:
        meta["test"] = imap.test
    if imap.eccentricity_mm is not None:
        meta["eccentricity_mm"] = repr(imap.eccentricity_mm)
    shim = Table(imap.source or "<map>", meta, {k: 0 for k in meta}, (), 0, (), ",", False, ())
    inferred: list[str] = []
    test, eccentricity = _test_and_eccentricity(shim, frequency_hz, base, inferred)
    notes += [n.replace("no '# test:' line", "the map gives no 'test'") for n in inferred]
    try:
        return SteppedSine(frequency_hz=frequency_hz, base_acc_amp_m_s2=base,
                           channels=channels, force=force, test=test,  # type: ignore[arg-type]
                           eccentricity_mm=eccentricity, source=table.source,
                           notes=tuple(notes))
    except RecordingError as exc:  # pragma: no cover - every check above comes first
        raise table.error(exc.message) from None


def import_recording(source: str | Path, imap: ImportMap | str | Path) -> SteppedSine:
    """Read an export with its map (or the map's file) as a :class:`SteppedSine`.

    The recording's metadata say where it came from (``import_source``, its SHA-256, the
    map) and its notes what was converted; :func:`import_to_file` writes both to the file.
    """
    if not isinstance(imap, ImportMap):
        map_path = Path(imap)
        imap = load_import_map(map_path)
    rec = convert_table(read_foreign_table(source, imap), imap)
    meta = {"import_source": Path(source).name, "import_source_sha256": file_sha256(source)}
    if imap.source is not None and Path(imap.source).is_file():
        meta["import_map"] = Path(imap.source).name
        meta["import_map_sha256"] = file_sha256(imap.source)
    elif imap.name or imap.source:  # a map built in the import dialog
        meta["import_map"] = " ".join(f"{imap.name or ''} ({imap.source or 'no file'})".split())
    for k, note in enumerate(rec.notes, start=1):
        meta[f"import_note_{k:02d}"] = " ".join(note.split())
    from dataclasses import replace

    return replace(rec, metadata=meta)


def import_to_file(source: str | Path, imap: ImportMap | str | Path, out: str | Path
                   ) -> SteppedSine:
    """:func:`import_recording`, then write ``out`` as ``sbcore-steppedsine/1`` (atomic)."""
    rec = import_recording(source, imap)
    save_steppedsine(rec, out)
    return rec
