"""The import mapping ``sbcore-import/1`` (spec/formats.md §4): which column of another tool's
export is what, in which unit.

A map is read strictly: an unknown key, a unit that does not belong to its quantity, a channel
with both amplitude/phase and real/imag columns, a column used for two roles — each is refused
with an :class:`ImportMapError` naming the map file and the dotted field.  Nothing is guessed
silently; where the map leaves a choice to the importer (no ``phase_unit``, no ``frequency``
unit) the default is stated in the notes of the imported recording.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from ..atomic import write_json_atomic
from ..errors import InputError

__all__ = [
    "CHANNEL_QUANTITIES",
    "FORMAT",
    "FREQUENCY_UNITS",
    "G_M_S2",
    "LBF_N",
    "QUANTITY_UNITS",
    "REFERENCE_QUANTITIES",
    "ChannelMap",
    "FrequencyMap",
    "ImportMap",
    "ImportMapError",
    "ReferenceLevel",
    "ReferenceMap",
    "import_map_from_dict",
    "import_map_to_dict",
    "load_import_map",
    "save_import_map",
    "unit_factor",
]

FORMAT = "sbcore-import/1"
G_M_S2 = 9.80665
"""Standard gravity [m/s^2]: the unit ``g``."""
LBF_N = 4.4482216152605
"""One pound-force [N]."""

QUANTITY_UNITS: dict[str, dict[str, float]] = {
    "acceleration": {"m/s2": 1.0, "mm/s2": 1e-3, "g": G_M_S2},
    "velocity": {"m/s": 1.0, "mm/s": 1e-3},
    "displacement": {"m": 1.0, "mm": 1e-3, "um": 1e-6},
    "transmissibility": {"ratio": 1.0, "dB": 1.0},
    "force": {"N": 1.0, "kN": 1e3, "lbf": LBF_N},
}
"""Units of each quantity and their factor to SI (m/s^2, m/s, m, ratio, N)."""
REFERENCE_QUANTITIES = ("acceleration", "velocity", "displacement")
CHANNEL_QUANTITIES = ("acceleration", "velocity", "displacement", "transmissibility")
FREQUENCY_UNITS = {"Hz": 1.0, "rad/s": 1.0 / (2.0 * math.pi)}
"""Frequency units and their factor to Hz."""
PHASE_UNITS = ("deg", "rad")

Quantity = Literal["acceleration", "velocity", "displacement", "transmissibility", "force"]

_TOP_KEYS = ("format", "name", "description", "sheet", "header_row", "skip_rows_after_header",
             "decimal", "delimiter", "test", "eccentricity_mm", "frequency", "reference",
             "reference_level", "channels", "force")
_CHANNEL_KEYS = ("quantity", "unit", "amplitude", "phase", "phase_unit", "real", "imag")


class ImportMapError(InputError):
    """An import map (``sbcore-import/1``) is invalid, or does not fit the export it maps."""


def unit_factor(quantity: str, unit: str) -> float:
    """Factor from ``unit`` to the SI unit of ``quantity`` (1 for ``ratio`` and ``dB``)."""
    return QUANTITY_UNITS[quantity][unit]


@dataclass(frozen=True)
class FrequencyMap:
    """The frequency column and its unit (``Hz`` or ``rad/s``)."""

    column: str
    unit: str = "Hz"


@dataclass(frozen=True)
class ReferenceMap:
    """The reference (clamp) motion column: acceleration, velocity or displacement amplitude."""

    column: str
    quantity: str = "acceleration"
    unit: str = "m/s2"


@dataclass(frozen=True)
class ReferenceLevel:
    """A stated constant reference level instead of a column (e.g. 0.1 m/s velocity control)."""

    quantity: str
    unit: str
    value: float


@dataclass(frozen=True)
class ChannelMap:
    """One sensor channel (or the force): its quantity, unit and columns.

    Either ``amplitude`` (+ ``phase``) or ``real`` + ``imag`` is set.  ``phase_unit`` None
    means the map did not say (degrees are used, and the notes say so).
    """

    quantity: str
    unit: str
    amplitude: str | None = None
    phase: str | None = None
    phase_unit: str | None = None
    real: str | None = None
    imag: str | None = None

    @property
    def columns(self) -> tuple[str, ...]:
        """The export columns this channel reads."""
        return tuple(c for c in (self.amplitude, self.phase, self.real, self.imag)
                     if c is not None)

    @property
    def cartesian(self) -> bool:
        """True for real/imag columns, False for amplitude/phase."""
        return self.real is not None


@dataclass(frozen=True)
class ImportMap:
    """A parsed ``sbcore-import/1`` mapping.

    Attributes
    ----------
    frequency : FrequencyMap
    channels : dict[str, ChannelMap]
        Sensor name (as in the damper model) -> its columns.
    reference : ReferenceMap, optional
        The reference column; exactly one of ``reference`` and ``reference_level`` is set.
    reference_level : ReferenceLevel, optional
    force : ChannelMap, optional
        Clamp force (quantity ``force``).
    sheet : str, optional
        Sheet of an ``.xlsx`` workbook (default: the first).
    header_row : int
        0-based index of the column-name line among the lines that are neither blank nor
        ``#`` comments.
    skip_rows_after_header : int
        Lines after the header that are not data (units, descriptions).
    decimal : {".", ","}, optional
        Decimal separator of the numbers; None: a decimal comma is accepted only in
        semicolon- or tab-separated text (and noted).
    delimiter : {",", ";", "\\t"}, optional
        Column separator of text files; None: found from the header line.
    test : {"cam", "shaker"}, optional
    eccentricity_mm : float, optional
    name, description : str
        Free text of an import profile.
    source : str, optional
        The map file, for messages.
    """

    frequency: FrequencyMap
    channels: dict[str, ChannelMap]
    reference: ReferenceMap | None = None
    reference_level: ReferenceLevel | None = None
    force: ChannelMap | None = None
    sheet: str | None = None
    header_row: int = 0
    skip_rows_after_header: int = 0
    decimal: str | None = None
    delimiter: str | None = None
    test: str | None = None
    eccentricity_mm: float | None = None
    name: str = ""
    description: str = ""
    source: str | None = field(default=None, compare=False)

    @property
    def columns(self) -> tuple[str, ...]:
        """Every export column the map reads, frequency first."""
        out = [self.frequency.column]
        if self.reference is not None:
            out.append(self.reference.column)
        for channel in self.channels.values():
            out += channel.columns
        if self.force is not None:
            out += self.force.columns
        return tuple(out)


# --- parsing -----------------------------------------------------------------------------
class _Reader:
    def __init__(self, source: str | None) -> None:
        self.source = source

    def fail(self, message: str, where: str) -> ImportMapError:
        return ImportMapError(message, file=self.source, field=where)

    def obj(self, value: Any, where: str, keys: tuple[str, ...]) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(f"must be a JSON object, not {_kind(value)}", where)
        for key in value:
            if key not in keys:
                raise self.fail(f"unknown key '{key}' (known: {', '.join(keys)})",
                                f"{where}.{key}" if where else key)
        return value

    def text(self, value: Any, where: str, *, optional: bool = False) -> str | None:
        if value is None and optional:
            return None
        if not isinstance(value, str) or not value.strip():
            raise self.fail(f"must be a non-empty text, not {_kind(value)}", where)
        return value.strip()

    def choice(self, value: Any, where: str, options: tuple[str, ...] | Mapping[str, Any],
               *, optional: bool = False) -> str | None:
        if value is None and optional:
            return None
        if not isinstance(value, str) or value not in options:
            raise self.fail(f"must be one of {', '.join(repr(o) for o in options)}, "
                            f"not {value!r}", where)
        return value

    def integer(self, value: Any, where: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise self.fail(f"must be a whole number >= 0, not {value!r}", where)
        return value

    def positive(self, value: Any, where: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value) or value <= 0:
            raise self.fail(f"must be a positive number, not {value!r}", where)
        return float(value)

    def unit(self, quantity: str, value: Any, where: str) -> str:
        units = QUANTITY_UNITS[quantity]
        if not isinstance(value, str) or value not in units:
            raise self.fail(f"unit of a {quantity} must be one of "
                            f"{', '.join(repr(u) for u in units)}, not {value!r}", where)
        return value


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true/false"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        return f"'{value}'" if value.strip() else "an empty text"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__


def _channel(r: _Reader, value: Any, where: str, quantities: tuple[str, ...]) -> ChannelMap:
    data = r.obj(value, where, _CHANNEL_KEYS)
    if "quantity" not in data:
        raise r.fail("missing 'quantity' (one of " + ", ".join(quantities) + ")", where)
    quantity = r.choice(data["quantity"], f"{where}.quantity", quantities)
    assert quantity is not None
    if "unit" not in data:
        raise r.fail(f"missing 'unit' (for a {quantity}: "
                     f"{', '.join(QUANTITY_UNITS[quantity])})", where)
    unit = r.unit(quantity, data["unit"], f"{where}.unit")
    cols = {k: r.text(data.get(k), f"{where}.{k}", optional=True)
            for k in ("amplitude", "phase", "real", "imag")}
    polar = cols["amplitude"] is not None or cols["phase"] is not None
    cartesian = cols["real"] is not None or cols["imag"] is not None
    if polar and cartesian:
        raise r.fail("give either 'amplitude' + 'phase' or 'real' + 'imag', not both", where)
    if not polar and not cartesian:
        raise r.fail("no columns: give 'amplitude' + 'phase' or 'real' + 'imag'", where)
    if polar:
        for key in ("amplitude", "phase"):
            if cols[key] is None:
                raise r.fail(f"missing '{key}' column ('amplitude' and 'phase' go together)",
                             where)
    else:
        for key in ("real", "imag"):
            if cols[key] is None:
                raise r.fail(f"missing '{key}' column ('real' and 'imag' go together)", where)
        if unit == "dB":
            raise r.fail("a dB transmissibility has no real and imaginary parts: use "
                         "'amplitude' + 'phase', or unit 'ratio'", f"{where}.unit")
    phase_unit = r.choice(data.get("phase_unit"), f"{where}.phase_unit", PHASE_UNITS,
                          optional=True)
    if phase_unit is not None and cartesian:
        raise r.fail("'phase_unit' without a 'phase' column", f"{where}.phase_unit")
    return ChannelMap(quantity, unit, cols["amplitude"], cols["phase"], phase_unit,
                      cols["real"], cols["imag"])


def import_map_from_dict(data: Any, source: str | Path | None = None) -> ImportMap:
    """Validate a decoded ``sbcore-import/1`` JSON document.

    Raises
    ------
    ImportMapError
        Naming the map file and the dotted field.
    """
    r = _Reader(None if source is None else str(source))
    top = r.obj(data, "", _TOP_KEYS)
    if "format" not in top:
        raise r.fail(f"missing 'format' (expected '{FORMAT}')", "format")
    if top["format"] != FORMAT:
        raise r.fail(f"unknown format {top['format']!r} (this sbcore reads '{FORMAT}')",
                     "format")
    for key in ("frequency", "channels"):
        if key not in top:
            raise r.fail("missing (required)", key)
    if "reference" in top and "reference_level" in top:
        raise r.fail("give either 'reference' (a column) or 'reference_level' (a stated "
                     "level), not both", "reference_level")
    if "reference" not in top and "reference_level" not in top:
        raise r.fail("missing: give 'reference' (the clamp motion column) or "
                     "'reference_level' (the controlled level)", "reference")
    freq = r.obj(top["frequency"], "frequency", ("column", "unit"))
    if "column" not in freq:
        raise r.fail("missing 'column'", "frequency")
    frequency = FrequencyMap(r.text(freq["column"], "frequency.column") or "",
                             r.choice(freq.get("unit", "Hz"), "frequency.unit",
                                      FREQUENCY_UNITS) or "Hz")
    reference = level = None
    if "reference" in top:
        ref = r.obj(top["reference"], "reference", ("column", "quantity", "unit"))
        for key in ("column", "quantity", "unit"):
            if key not in ref:
                raise r.fail(f"missing '{key}'", "reference")
        quantity = r.choice(ref["quantity"], "reference.quantity", REFERENCE_QUANTITIES) or ""
        reference = ReferenceMap(r.text(ref["column"], "reference.column") or "", quantity,
                                 r.unit(quantity, ref["unit"], "reference.unit"))
    else:
        ref = r.obj(top["reference_level"], "reference_level", ("quantity", "unit", "value"))
        for key in ("quantity", "unit", "value"):
            if key not in ref:
                raise r.fail(f"missing '{key}'", "reference_level")
        quantity = r.choice(ref["quantity"], "reference_level.quantity",
                            REFERENCE_QUANTITIES) or ""
        level = ReferenceLevel(quantity, r.unit(quantity, ref["unit"], "reference_level.unit"),
                               r.positive(ref["value"], "reference_level.value"))
    raw_channels = top["channels"]
    if not isinstance(raw_channels, Mapping):
        raise r.fail(f"must be an object of sensor name -> columns, not {_kind(raw_channels)}",
                     "channels")
    channels: dict[str, ChannelMap] = {}
    for name, value in raw_channels.items():
        if not name or not name.replace("_", "a").replace("-", "a").replace(".", "a").isalnum() \
                or name == "force":
            raise r.fail(f"sensor name {name!r} must be letters, digits, '_', '-' or '.' "
                         "(and not 'force')", f"channels.{name}")
        channels[name] = _channel(r, value, f"channels.{name}", CHANNEL_QUANTITIES)
    force = None
    if "force" in top and top["force"] is not None:
        force = _channel(r, top["force"], "force", ("force",))
    if not channels and force is None:
        raise r.fail("no channels and no force: nothing to import", "channels")
    decimal = r.choice(top.get("decimal"), "decimal", (".", ","), optional=True)
    delimiter = r.choice(top.get("delimiter"), "delimiter", (",", ";", "\t"), optional=True)
    if decimal == "," and delimiter == ",":
        raise r.fail("decimal ',' with delimiter ',' cannot be told apart", "decimal")
    test = r.choice(top.get("test"), "test", ("cam", "shaker"), optional=True)
    ecc = top.get("eccentricity_mm")
    eccentricity = None if ecc is None else r.positive(ecc, "eccentricity_mm")
    if test == "shaker" and eccentricity is not None:
        raise r.fail("eccentricity_mm is for cam tests; this map says test 'shaker'",
                     "eccentricity_mm")
    if level is not None and test == "cam" and level.quantity != "displacement":
        raise r.fail("a cam test holds the displacement, not a "
                     f"{level.quantity} level", "reference_level.quantity")
    imap = ImportMap(
        frequency=frequency, channels=channels, reference=reference, reference_level=level,
        force=force,
        sheet=r.text(top.get("sheet"), "sheet", optional=True),
        header_row=r.integer(top.get("header_row", 0), "header_row"),
        skip_rows_after_header=r.integer(top.get("skip_rows_after_header", 0),
                                         "skip_rows_after_header"),
        decimal=decimal, delimiter=delimiter, test=test, eccentricity_mm=eccentricity,
        name=str(top.get("name") or ""), description=str(top.get("description") or ""),
        source=r.source)
    _check_columns_unique(imap, r)
    return imap


def _check_columns_unique(imap: ImportMap, r: _Reader) -> None:
    roles: dict[str, str] = {}

    def claim(column: str | None, role: str) -> None:
        if column is None:
            return
        if column in roles:
            raise r.fail(f"column '{column}' is already mapped as {roles[column]}", role)
        roles[column] = role

    claim(imap.frequency.column, "frequency.column")
    if imap.reference is not None:
        claim(imap.reference.column, "reference.column")
    entries = [(f"channels.{n}", c) for n, c in imap.channels.items()]
    if imap.force is not None:
        entries.append(("force", imap.force))
    for where, channel in entries:
        for key in ("amplitude", "phase", "real", "imag"):
            claim(getattr(channel, key), f"{where}.{key}")


def load_import_map(path: str | Path) -> ImportMap:
    """Read and validate an ``sbcore-import/1`` JSON file.

    Raises
    ------
    ImportMapError
        The file is missing, not JSON (with its line), or invalid (with the field).
    """
    from ..jsonfile import read_json_file

    path = Path(path)
    data = read_json_file(path, error=ImportMapError)
    try:
        return import_map_from_dict(data, path)
    except RecursionError:
        raise ImportMapError("is not an import map: nested too deeply", file=path) from None


def _channel_dict(channel: ChannelMap) -> dict[str, Any]:
    out: dict[str, Any] = {"quantity": channel.quantity, "unit": channel.unit}
    if channel.cartesian:
        out.update(real=channel.real, imag=channel.imag)
    else:
        out.update(amplitude=channel.amplitude, phase=channel.phase)
        if channel.phase_unit is not None:
            out["phase_unit"] = channel.phase_unit
    return out


def import_map_to_dict(imap: ImportMap) -> dict[str, Any]:
    """The JSON document of a map (inverse of :func:`import_map_from_dict`)."""
    out: dict[str, Any] = {"format": FORMAT}
    if imap.name:
        out["name"] = imap.name
    if imap.description:
        out["description"] = imap.description
    if imap.sheet is not None:
        out["sheet"] = imap.sheet
    out["header_row"] = imap.header_row
    out["skip_rows_after_header"] = imap.skip_rows_after_header
    if imap.decimal is not None:
        out["decimal"] = imap.decimal
    if imap.delimiter is not None:
        out["delimiter"] = imap.delimiter
    if imap.test is not None:
        out["test"] = imap.test
    if imap.eccentricity_mm is not None:
        out["eccentricity_mm"] = imap.eccentricity_mm
    out["frequency"] = {"column": imap.frequency.column, "unit": imap.frequency.unit}
    if imap.reference is not None:
        out["reference"] = {"column": imap.reference.column,
                            "quantity": imap.reference.quantity, "unit": imap.reference.unit}
    if imap.reference_level is not None:
        lvl = imap.reference_level
        out["reference_level"] = {"quantity": lvl.quantity, "unit": lvl.unit,
                                  "value": lvl.value}
    out["channels"] = {name: _channel_dict(c) for name, c in imap.channels.items()}
    if imap.force is not None:
        out["force"] = _channel_dict(imap.force)
    return out


def save_import_map(imap: ImportMap, path: str | Path) -> None:
    """Write a map as ``sbcore-import/1`` JSON, atomically."""
    write_json_atomic(path, import_map_to_dict(imap))
