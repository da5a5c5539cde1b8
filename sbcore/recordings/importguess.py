"""Column roles of an export: a first guess from the column names, and the map they make.

The import dialog shows one row per column — its role (frequency, reference, a channel's
amplitude/phase/real/imag, the force's, or ignored), the sensor it belongs to, its quantity
and unit — guessed here from names such as ``"Point 1:+Z [dB]"``, ``"A1 phase (rad)"``,
``"F re (kN)"``, ``"Frequency [rad/s]"``.  The user corrects the guess; :func:`map_from_roles`
turns the rows into an :class:`~.importmap.ImportMap` (validated like a map file), and
:func:`roles_from_map` shows a saved map (an import profile) on another export's columns.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ._table import read_text
from .importmap import (
    ImportMap,
    ImportMapError,
    ReferenceLevel,
    import_map_from_dict,
)

__all__ = ["ROLES", "ColumnRole", "guess_file_layout", "guess_layout", "guess_roles", "is_foreign_export",
           "map_from_roles", "roles_from_map"]

ROLES = ("ignore", "frequency", "reference", "amplitude", "phase", "real", "imag")
FORCE = "force"

_UNIT_ALIASES = {
    "hz": "Hz", "rad/s": "rad/s", "1/s": "rad/s",
    "g": "g", "m/s2": "m/s2", "m/s^2": "m/s2", "m/s²": "m/s2", "mm/s2": "mm/s2",
    "mm/s^2": "mm/s2", "mm/s²": "mm/s2",
    "m/s": "m/s", "mm/s": "mm/s",
    "m": "m", "mm": "mm", "um": "um", "µm": "um", "μm": "um",
    "db": "dB", "ratio": "ratio", "-": "ratio", "1": "ratio",
    "n": "N", "kn": "kN", "lbf": "lbf",
    "deg": "deg", "°": "deg", "degree": "deg", "degrees": "deg", "rad": "rad",
}
_QUANTITY_OF_UNIT = {"g": "acceleration", "m/s2": "acceleration", "mm/s2": "acceleration",
                     "m/s": "velocity", "mm/s": "velocity", "m": "displacement",
                     "mm": "displacement", "um": "displacement", "dB": "transmissibility",
                     "ratio": "transmissibility", "N": "force", "kN": "force", "lbf": "force"}
_BRACKETED = re.compile(r"[\(\[]\s*([^\)\]]*?)\s*[\)\]]")
_WORDS = re.compile(r"[A-Za-z°µμ]+|\d+")


@dataclass(frozen=True)
class ColumnRole:
    """What one column of an export is.

    Attributes
    ----------
    column : str
        The column name in the export.
    role : str
        One of :data:`ROLES`.
    target : str
        Sensor name for a channel column, ``"force"`` for the force, ``""`` otherwise.
    quantity : str
        ``acceleration``, ``velocity``, ``displacement``, ``transmissibility`` or ``force``
        (amplitude/real/imag/reference); ``""`` for frequency and phase.
    unit : str
        Unit of the quantity; ``Hz``/``rad/s`` for the frequency; ``deg``/``rad`` for a phase.
    """

    column: str
    role: str = "ignore"
    target: str = ""
    quantity: str = ""
    unit: str = ""


def _unit_of(name: str) -> str | None:
    found = _BRACKETED.findall(name)
    for text in reversed(found):
        unit = _UNIT_ALIASES.get(text.strip().lower())
        if unit is not None:
            return unit
    last = name.strip().split()[-1].lower() if name.strip() else ""
    return _UNIT_ALIASES.get(last) if last not in ("m", "n", "g", "1", "-") else None


def _words(name: str) -> list[str]:
    return [w.lower() for w in _WORDS.findall(_BRACKETED.sub(" ", name))]


def _stem(name: str) -> str:
    drop = {"phase", "phi", "angle", "arg", "re", "real", "im", "imag", "imaginary", "amp",
            "amplitude", "mag", "magnitude", "abs", "deg", "rad", "db", "velocity",
            "acceleration", "displacement", "accel", "acc", "vel", "disp", "z", "x", "y"}
    words = [w for w in _words(name) if w not in drop]
    return " ".join(words)


def _role_of(name: str, unit: str | None) -> str:
    words = set(_words(name))
    if unit in ("Hz", "rad/s"):
        return "frequency"
    if unit in ("deg", "rad") or words & {"phase", "phi", "angle", "arg"} or "°" in name:
        return "phase"
    if words & {"re", "real"}:
        return "real"
    if words & {"im", "imag", "imaginary"}:
        return "imag"
    if words & {"freq", "frequency", "f", "hz"}:
        return "frequency"
    return "amplitude"


def _is_reference(name: str) -> bool:
    words = set(_words(name))
    return bool(words & {"ref", "reference", "drive", "base", "clamp", "control", "input"})


def _is_force(name: str, unit: str | None) -> bool:
    words = set(_words(name))
    return unit in ("N", "kN", "lbf") or bool(words & {"force", "load"}) or \
        name.strip().lower().startswith(("f ", "f(", "f["))


def guess_roles(header: Sequence[str]) -> tuple[ColumnRole, ...]:
    """A first guess of every column's role from its name (the user checks it).

    Amplitude and phase (or real and imaginary) columns with the same name once units and
    words such as *phase* / *re* are removed belong to one sensor; sensors are named
    ``acc1``, ``acc2``, … in column order, unless a column's name starts with a sensor
    name like ``acc2``.
    """
    out: list[ColumnRole] = []
    have_frequency = have_reference = False
    targets: dict[str, str] = {}
    count = 0
    for name in header:
        if not name:
            out.append(ColumnRole(name))
            continue
        unit = _unit_of(name)
        role = _role_of(name, unit)
        if role == "frequency":
            if have_frequency:
                out.append(ColumnRole(name))
                continue
            have_frequency = True
            out.append(ColumnRole(name, "frequency", "", "", unit if unit in ("Hz", "rad/s")
                                  else "Hz"))
            continue
        if role == "amplitude" and not have_reference and _is_reference(name):
            quantity = _QUANTITY_OF_UNIT.get(unit or "", "acceleration")
            if quantity in ("acceleration", "velocity", "displacement"):
                have_reference = True
                out.append(ColumnRole(name, "reference", "", quantity,
                                      unit or "m/s2"))
                continue
        if _is_force(name, unit if role != "phase" else None):
            target = FORCE
        else:
            stem = _stem(name)
            if stem not in targets:
                count += 1
                first = name.strip().split()[0]
                direct = re.fullmatch(r"acc[0-9]+", first, flags=re.IGNORECASE)
                targets[stem] = first.lower() if direct else f"acc{count}"
            target = targets[stem]
        if role == "phase":
            out.append(ColumnRole(name, "phase", target, "", unit if unit in ("deg", "rad")
                                  else "deg"))
            continue
        if target == FORCE:
            quantity, unit_out = "force", unit if unit in ("N", "kN", "lbf") else "N"
        else:
            quantity = _QUANTITY_OF_UNIT.get(unit or "", "acceleration")
            if quantity == "force":
                quantity = "acceleration"
            unit_out = unit if unit and _QUANTITY_OF_UNIT.get(unit) == quantity else {
                "acceleration": "m/s2", "transmissibility": "ratio"}.get(quantity, "m/s2")
            if unit is None and set(_words(name)) & {"t", "trans", "transmissibility", "frf"}:
                quantity, unit_out = "transmissibility", "ratio"
        out.append(ColumnRole(name, role, target, quantity, unit_out))
    return tuple(out)


def map_from_roles(roles: Sequence[ColumnRole], *, base: ImportMap | None = None,
                   reference_level: ReferenceLevel | None = None,
                   source: str | None = None) -> ImportMap:
    """The import map the column roles describe.

    Parameters
    ----------
    roles : sequence of ColumnRole
    base : ImportMap, optional
        Settings kept from it: sheet, header row, skipped rows, decimal, delimiter, test,
        eccentricity, name, description.
    reference_level : ReferenceLevel, optional
        Used when no column has the role ``reference``.
    source : str, optional
        For messages (e.g. ``"import dialog"``).

    Raises
    ------
    ImportMapError
        The roles do not make a valid map (no frequency, a phase without its amplitude, a
        sensor with two quantities, …), naming the map field.
    """
    data: dict = {"format": "sbcore-import/1"}
    if base is not None:
        for key in ("sheet", "decimal", "delimiter", "test", "eccentricity_mm"):
            value = getattr(base, key)
            if value is not None:
                data[key] = value
        data["header_row"] = base.header_row
        data["skip_rows_after_header"] = base.skip_rows_after_header
        if base.name:
            data["name"] = base.name
        if base.description:
            data["description"] = base.description
    channels: dict[str, dict] = {}
    for r in roles:
        if r.role == "ignore":
            continue
        if r.role == "frequency":
            if "frequency" in data:
                raise ImportMapError(f"two frequency columns: '{data['frequency']['column']}' "
                                     f"and '{r.column}'", file=source, field="frequency")
            data["frequency"] = {"column": r.column, "unit": r.unit or "Hz"}
        elif r.role == "reference":
            if "reference" in data:
                raise ImportMapError(f"two reference columns: '{data['reference']['column']}' "
                                     f"and '{r.column}'", file=source, field="reference")
            data["reference"] = {"column": r.column, "quantity": r.quantity, "unit": r.unit}
        else:
            where = "force" if r.target == FORCE else f"channels.{r.target}"
            if not r.target:
                raise ImportMapError(f"column '{r.column}' ({r.role}) belongs to no sensor: "
                                     "name the sensor (or 'force')", file=source, field=where)
            entry = channels.setdefault(r.target, {})
            if r.role in entry:
                raise ImportMapError(f"'{r.target}' has two {r.role} columns: "
                                     f"'{entry[r.role]}' and '{r.column}'", file=source,
                                     field=f"{where}.{r.role}")
            entry[r.role] = r.column
            if r.role == "phase":
                entry["phase_unit"] = r.unit or "deg"
            else:
                if "quantity" in entry and (entry["quantity"], entry["unit"]) != (r.quantity,
                                                                                   r.unit):
                    raise ImportMapError(
                        f"'{r.target}' columns disagree: {entry['quantity']} in "
                        f"{entry['unit']} and {r.quantity} in {r.unit}", file=source,
                        field=f"{where}.unit")
                entry["quantity"], entry["unit"] = r.quantity, r.unit
    if "frequency" not in data:
        raise ImportMapError("no column has the role 'frequency'", file=source,
                             field="frequency")
    if "reference" not in data and reference_level is not None:
        data["reference_level"] = {"quantity": reference_level.quantity,
                                   "unit": reference_level.unit,
                                   "value": reference_level.value}
    force = channels.pop(FORCE, None)
    if force is not None:
        force.setdefault("quantity", "force")
        force.setdefault("unit", "N")
        data["force"] = force
    for entry in channels.values():
        entry.setdefault("quantity", "acceleration")
        entry.setdefault("unit", "m/s2")
    data["channels"] = channels
    return import_map_from_dict(data, source)


def roles_from_map(imap: ImportMap, header: Sequence[str]) -> tuple[ColumnRole, ...]:
    """Show a map on an export's columns (columns the map does not name are ignored)."""
    by_column: dict[str, ColumnRole] = {}
    by_column[imap.frequency.column] = ColumnRole(imap.frequency.column, "frequency", "", "",
                                                  imap.frequency.unit)
    if imap.reference is not None:
        ref = imap.reference
        by_column[ref.column] = ColumnRole(ref.column, "reference", "", ref.quantity, ref.unit)
    entries = list(imap.channels.items())
    if imap.force is not None:
        entries.append((FORCE, imap.force))
    for target, ch in entries:
        for role in ("amplitude", "real", "imag"):
            column = getattr(ch, role)
            if column is not None:
                by_column[column] = ColumnRole(column, role, target, ch.quantity, ch.unit)
        if ch.phase is not None:
            by_column[ch.phase] = ColumnRole(ch.phase, "phase", target, "",
                                             ch.phase_unit or "deg")
    return tuple(by_column.get(name, ColumnRole(name)) for name in header)


def is_foreign_export(path: str | Path) -> bool:
    """True for a workbook, or a text table that is neither ``sbcore-steppedsine/1`` nor an
    sbcore time history (its first table line names no ``frequency_hz`` / ``time_s``)."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix in (".xlsx", ".xlsm", ".tsv"):
        return True
    if suffix not in (".csv", ".txt") or not p.is_file():
        return False
    try:
        text, _ = read_text(p)
    except Exception:  # unreadable: let the ordinary reader say why
        return False
    for line in text.split("\n"):
        stripped = line.strip()
        if stripped.startswith("#"):
            if "sbcore-" in stripped:
                return False
            continue
        if stripped:
            return not ("frequency_hz" in stripped or "time_s" in stripped)
    return False


_NUMERIC = re.compile(r"^[+-]?(?:\d+[.,]?\d*|[.,]\d+)(?:[eE][+-]?\d+)?$")


def _numeric_share(cells: Sequence[object]) -> float:
    filled = [c for c in cells if c is not None and str(c).strip()]
    if not filled:
        return 0.0
    numbers = sum(isinstance(c, float) or bool(_NUMERIC.match(str(c).strip())) for c in filled)
    return numbers / len(filled)


def guess_layout(lines: Sequence[Sequence[object]]) -> tuple[int, int]:
    """Guess ``(header_row, skip_rows_after_header)`` of an export from its first lines.

    Parameters
    ----------
    lines : sequence of sequences of cells
        The lines that are neither blank nor ``#`` comments, split into cells, in order.

    Returns
    -------
    (header_row, skip_rows_after_header)
        The header is the last line before the first run of three numeric lines that is
        not itself numeric; a short line of unit names between them (``Hz; g; dB``) is
        skipped.  ``(0, 0)`` when no such run is found.
    """
    rows = [list(c) for c in lines]
    for d in range(1, len(rows)):
        run = rows[d:d + 3]
        if len(run) < min(3, len(rows) - d) or not run:
            break
        if all(_numeric_share(r) >= 0.8 and len(r) >= 2 for r in run):
            h = d - 1
            while h >= 0 and _numeric_share(rows[h]) >= 0.8:
                h -= 1
            if h < 0:
                return 0, 0
            skip = d - 1 - h
            units = [str(c).strip() for c in rows[h] if c is not None and str(c).strip()]
            if skip == 0 and h > 0 and units and all(_unit_like(u) for u in units):
                return h - 1, 1  # a units row under the header
            return h, skip
    return 0, 0


def guess_file_layout(path: str | Path, sheet: str | None = None, *, max_lines: int = 400
                      ) -> tuple[int, int]:
    """:func:`guess_layout` of a file's first lines (text in any encoding of §2, or a sheet).

    Unreadable files give ``(0, 0)``: the reader then reports the problem.
    """
    import csv

    p = Path(path)
    lines: list[Sequence[object]] = []
    try:
        if p.suffix.lower() in (".xlsx", ".xlsm"):
            import openpyxl

            book = openpyxl.load_workbook(p, read_only=True, data_only=True)
            try:
                ws = book[sheet] if sheet in book.sheetnames else book[book.sheetnames[0]]
                for k, values in enumerate(ws.iter_rows(values_only=True)):
                    if k >= max_lines:
                        break
                    lines.append(list(values))
            finally:
                book.close()
        else:
            text, _ = read_text(p)
            raw = text.split("\n")[:max_lines]
            counts = {d: sum(d in line for line in raw) for d in (";", "\t")}
            delimiter = max(counts, key=lambda d: counts[d]) if max(counts.values()) >= 3 \
                else ","
            lines = [next(csv.reader([line], delimiter=delimiter)) if line.strip() else []
                     for line in raw]
    except Exception:  # noqa: BLE001 - a guess only; the reader names the problem
        return 0, 0
    kept = [c for c in lines
            if any(x is not None and str(x).strip() for x in c)
            and not str(next(x for x in c if x is not None and str(x).strip())).lstrip()
            .startswith("#")]
    return guess_layout(kept)


def _unit_like(text: str) -> bool:
    inner = text.strip("()[] ")
    return inner.lower() in _UNIT_ALIASES or inner in ("°", "%", "")

