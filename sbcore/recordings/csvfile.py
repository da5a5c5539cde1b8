"""Read and write ``sbcore-steppedsine/1`` CSV files (docs/formats.md).

Reading is tolerant of what real exports contain (see :mod:`._table`) and strict about the
numbers: every bad input of the spec is refused with a :class:`RecordingError` naming the
file, the line and the column.  What the reader had to assume ends up in
:attr:`SteppedSine.notes`.  Writing uses the shortest representation that reads back to the
same float (``repr``), so save -> load is bit-exact, and is atomic.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..atomic import write_text_atomic
from ..errors import RecordingError
from ..limits import MIN_POSITIVE
from ._table import Table, read_table, split_table
from .steppedsine import FORMAT, RESERVED_METADATA, SteppedSine, polar_to_complex

if TYPE_CHECKING:
    from ..model import Damper

__all__ = [
    "check_against",
    "format_steppedsine",
    "load_steppedsine",
    "parse_steppedsine",
    "save_steppedsine",
]

FREQUENCY = "frequency_hz"
BASE = "base_acc_amp_m_s2"
FORCE_AMP = "force_amp_N"
FORCE_PHASE = "force_phase_deg"
AMP_SUFFIX = "_amp_m_s2"
PHASE_SUFFIX = "_phase_deg"
_FORMAT_NAME = re.compile(r"^sbcore-steppedsine/(.+)$")


def load_steppedsine(path: str | Path, damper: Damper | None = None) -> SteppedSine:
    """Load a stepped-sine CSV file.

    Parameters
    ----------
    path : str or Path
        The ``sbcore-steppedsine/1`` file.
    damper : Damper, optional
        When given, every sensor column must name one of ``damper.sensor_names``.

    Returns
    -------
    SteppedSine
        With ``notes`` saying what was assumed (separator, decimal comma, missing test or
        eccentricity, ignored columns).

    Raises
    ------
    RecordingError
        Any bad input of the spec, naming the file, the line and the column.
    """
    table = read_table(path)
    return _from_table(table, damper)


def parse_steppedsine(text: str, source: str = "<text>",
                      damper: Damper | None = None) -> SteppedSine:
    """Parse the text of a stepped-sine CSV file (see :func:`load_steppedsine`)."""
    text = text.lstrip("\ufeff").replace("\r\n", "\n").replace("\r", "\n")
    if not text.strip():
        raise RecordingError("the file is empty", file=source)
    return _from_table(split_table(text, source), damper)


def _classify(table: Table) -> tuple[list[str], list[tuple[str, str, str]], list[str]]:
    """Return (sensor names, [(name, amp column, phase column)], ignored columns)."""
    header = table.header
    where = {"file": table.source, "line": table.header_line}
    for required in (FREQUENCY, BASE):
        if required not in header:
            hint = ""
            lowered = {h.lower(): h for h in header}
            if required in lowered:
                hint = f" (found '{lowered[required]}': names are case-sensitive)"
            raise RecordingError(f"missing required column{hint}", **where, column=required)
    pairs: list[tuple[str, str, str]] = []
    names_in_header = set(header)
    used = {FREQUENCY, BASE}
    for column in header:
        if column.endswith(AMP_SUFFIX) and column != BASE:
            name = column[: -len(AMP_SUFFIX)]
            phase = name + PHASE_SUFFIX
            if not name:
                raise RecordingError("amplitude column without a sensor name", **where,
                                     column=column)
            if phase not in names_in_header:
                raise RecordingError(f"amplitude column has no phase column '{phase}'", **where,
                                     column=column)
            pairs.append((name, column, phase))
            used.update((column, phase))
    if FORCE_AMP in header or FORCE_PHASE in header:
        if FORCE_AMP not in header:
            raise RecordingError(f"'{FORCE_PHASE}' without '{FORCE_AMP}'", **where,
                                 column=FORCE_PHASE)
        if FORCE_PHASE not in header:
            raise RecordingError(f"'{FORCE_AMP}' without '{FORCE_PHASE}'", **where,
                                 column=FORCE_AMP)
        used.update((FORCE_AMP, FORCE_PHASE))
    for column in header:
        if column.endswith(PHASE_SUFFIX) and column not in used:
            raise RecordingError(
                f"phase column has no amplitude column "
                f"'{column[: -len(PHASE_SUFFIX)]}{AMP_SUFFIX}'", **where, column=column)
    if not pairs and FORCE_AMP not in header:
        raise RecordingError(
            f"no channel columns: expected '<sensor>{AMP_SUFFIX}' and '<sensor>{PHASE_SUFFIX}' "
            f"pairs or '{FORCE_AMP}'", **where)
    ignored = [c for c in header if c not in used]
    return [p[0] for p in pairs], pairs, ignored


def _check_format(table: Table, notes: list[str]) -> None:
    value = table.metadata.get("format")
    if value is None:
        notes.append(f"no '# format:' line; read as {FORMAT}")
        return
    where = {"file": table.source, "line": table.metadata_lines["format"], "field": "format"}
    match = _FORMAT_NAME.match(value)
    if not match:
        raise RecordingError(f"not a stepped-sine file: format '{value}' (expected '{FORMAT}')",
                             **where)
    if value != FORMAT:
        raise RecordingError(f"unknown format version '{value}' (this sbcore reads '{FORMAT}')",
                             **where)


def _from_table(table: Table, damper: Damper | None) -> SteppedSine:
    notes = list(table.notes)
    _check_format(table, notes)
    names, pairs, ignored = _classify(table)
    src = table.source
    if not table.rows:
        raise RecordingError("no data rows after the header", file=src, line=table.header_line)
    index = {c: i for i, c in enumerate(table.header)}
    numeric = [FREQUENCY, BASE] + [c for _, a, p in pairs for c in (a, p)]
    if FORCE_AMP in index:
        numeric += [FORCE_AMP, FORCE_PHASE]
    data = {c: np.empty(len(table.rows)) for c in numeric}
    for r, (line, cells) in enumerate(table.rows):
        for column in numeric:
            value = table.number(line, column, cells[index[column]])
            if column == FREQUENCY and value <= 0:
                raise RecordingError(f"frequency must be positive, not {cells[index[column]]}",
                                     file=src, line=line, column=column)
            if column == BASE and value == 0:
                raise RecordingError("zero base acceleration: the reference must move",
                                     file=src, line=line, column=column)
            if column in (FREQUENCY, BASE) and 0 < value < MIN_POSITIVE:
                raise RecordingError(f"{cells[index[column]]} is out of range (at least "
                                     f"{MIN_POSITIVE:g})", file=src, line=line, column=column)
            if (column == BASE or column.endswith(AMP_SUFFIX) or column == FORCE_AMP) \
                    and value < 0:
                raise RecordingError(f"negative amplitude {cells[index[column]]}", file=src,
                                     line=line, column=column)
            data[column][r] = value
    _check_sweep(data[FREQUENCY], [line for line, _ in table.rows], src)
    if damper is not None:
        _check_sensors(names, pairs, damper, src, table.header_line)
    test, eccentricity = _test_and_eccentricity(table, data[FREQUENCY], data[BASE], notes)
    if ignored:
        notes.append("ignored column(s) not in " + FORMAT + ": "
                     + ", ".join(f"'{c}'" for c in ignored))
    polar = {name: (data[a], data[p]) for name, a, p in pairs}
    channels = {name: polar_to_complex(*polar[name]) for name in names}
    force = force_polar = None
    if FORCE_AMP in data:
        force_polar = (data[FORCE_AMP], data[FORCE_PHASE])
        force = polar_to_complex(*force_polar)
    metadata = {k: v for k, v in table.metadata.items() if k not in RESERVED_METADATA}
    return SteppedSine(frequency_hz=data[FREQUENCY], base_acc_amp_m_s2=data[BASE],
                       channels=channels, force=force, test=test, eccentricity_mm=eccentricity,
                       metadata=metadata, source=src, notes=tuple(notes), polar=polar,
                       force_polar=force_polar, header_line=table.header_line)


def _check_sweep(freq: np.ndarray, lines: Sequence[int], src: str) -> None:
    seen: dict[float, int] = {}
    for i, f in enumerate(freq):
        if f in seen:
            raise RecordingError(f"duplicate frequency {f:g} Hz (also on line {seen[f]})",
                                 file=src, line=lines[i], column=FREQUENCY)
        seen[f] = lines[i]
    if freq.size < 2:
        return
    up = freq[1] > freq[0]
    for i in range(2, freq.size):
        if (freq[i] > freq[i - 1]) != up:
            direction = "increasing" if up else "decreasing"
            raise RecordingError(
                f"frequencies not monotonic: {freq[i]:g} Hz after {freq[i - 1]:g} Hz in a sweep "
                f"that starts {direction} (lines {lines[0]}–{lines[1]}); a recording is one "
                f"sweep, up or down", file=src, line=lines[i], column=FREQUENCY)


def _check_sensors(names: Sequence[str], pairs: Sequence[tuple[str, str, str]], damper: Damper,
                   src: str, line: int | None) -> None:
    known = tuple(damper.sensor_names)
    for name, amp, _ in pairs:
        if name not in known:
            raise RecordingError(
                f"sensor '{name}' is not in the model '{damper.name}' (its sensors: "
                f"{', '.join(known) or 'none'})", file=src, line=line, column=amp)


def check_against(rec: SteppedSine, damper: Damper) -> None:
    """Check that every channel of ``rec`` is a sensor of ``damper``.

    Raises
    ------
    RecordingError
        Naming the recording's file, header line and the offending column.
    """
    pairs = [(n, n + AMP_SUFFIX, n + PHASE_SUFFIX) for n in rec.channel_names]
    _check_sensors(rec.channel_names, pairs, damper, rec.source or "<recording>",
                   rec.header_line)


def _test_and_eccentricity(table: Table, freq: np.ndarray, base: np.ndarray,
                           notes: list[str]) -> tuple[str, float | None]:
    src = table.source
    meta, lines = table.metadata, table.metadata_lines
    displacement_mm = 1e3 * base / (2 * np.pi * freq) ** 2
    median_mm = float(np.median(displacement_mm))
    spread = float(np.max(np.abs(displacement_mm / median_mm - 1.0)))
    eccentricity = None
    if "eccentricity_mm" in meta:
        where = {"file": src, "line": lines["eccentricity_mm"], "field": "eccentricity_mm"}
        text = meta["eccentricity_mm"]
        try:
            eccentricity = float(text.replace(",", ".")) if text.count(",") <= 1 else None
        except ValueError:
            eccentricity = None
        if eccentricity is None or not np.isfinite(eccentricity):
            raise RecordingError(f"eccentricity_mm must be a number, not '{text}'", **where)
        if eccentricity <= 0:
            raise RecordingError(f"eccentricity_mm must be positive, not {text}", **where)
    if "test" in meta:
        test = meta["test"].strip().lower()
        if test not in ("cam", "shaker"):
            raise RecordingError(f"test must be 'cam' or 'shaker', not '{meta['test']}'",
                                 file=src, line=lines["test"], field="test")
    elif eccentricity is not None:
        test = "cam"
        notes.append("no '# test:' line; assumed 'cam' because eccentricity_mm is given")
    elif freq.size >= 3 and spread < 0.05:
        test = "cam"
        notes.append(f"no '# test:' line; assumed 'cam' because the base displacement is "
                     f"constant ({median_mm:.4g} mm within {100 * spread:.1f} %)")
    else:
        test = "shaker"
        notes.append("no '# test:' line; assumed 'shaker' (base motion varies with frequency)")
    if test == "cam" and eccentricity is None:
        eccentricity = float(f"{median_mm:.6g}")
        notes.append(f"cam test without eccentricity_mm: assumed {eccentricity:.6g} mm, the "
                     f"median base acceleration / w^2 (steps within {100 * spread:.1f} % of it)")
    elif test == "cam" and abs(median_mm / eccentricity - 1) > 0.1:
        notes.append(f"measured base displacement (median {median_mm:.4g} mm) differs from "
                     f"eccentricity_mm {eccentricity:.6g} mm by more than 10 %")
    if test == "shaker" and eccentricity is not None:
        notes.append("eccentricity_mm given for a shaker test; kept but not used")
    return test, eccentricity


def format_steppedsine(rec: SteppedSine) -> str:
    """The ``sbcore-steppedsine/1`` text of a recording (``\\n`` line ends)."""
    lines = [f"# format: {FORMAT}", f"# test: {rec.test}"]
    if rec.eccentricity_mm is not None:
        lines.append(f"# eccentricity_mm: {rec.eccentricity_mm!r}")
    lines += [f"# {k}: {v}" for k, v in rec.metadata.items()]
    header = [FREQUENCY, BASE]
    columns: list[np.ndarray] = [rec.frequency_hz, rec.base_acc_amp_m_s2]
    for name in rec.channel_names:
        header += [name + AMP_SUFFIX, name + PHASE_SUFFIX]
        columns += list(rec.polar[name])
    if rec.force is not None:
        header += [FORCE_AMP, FORCE_PHASE]
        columns += list(rec.force_polar)
    lines.append(",".join(header))
    for row in zip(*columns, strict=True):
        lines.append(",".join(repr(float(v)) for v in row))
    return "\n".join(lines) + "\n"


def save_steppedsine(rec: SteppedSine, path: str | Path) -> None:
    """Write a recording as ``sbcore-steppedsine/1`` CSV, atomically.

    Floats are written with ``repr`` (shortest exact representation), so loading the file
    gives bit-identical frequency, amplitude and phase values.

    Parameters
    ----------
    rec : SteppedSine
        The recording.
    path : str or Path
        Destination; written to a temporary file in the same folder, then renamed.
    """
    write_text_atomic(path, format_steppedsine(rec))


