"""Readers of time-history files (one record per frequency step) -> :class:`TimeHistorySet`.

Formats (docs/recordings.md):

- **CSV** (``sbcore-timehistory/1``): columns ``time_s``, ``reference_m_s2``,
  ``<sensor>_m_s2`` ..., optional ``force_N``, optional ``step`` (rows with the same
  consecutive value form one step) and optional ``frequency_hz`` (constant within a step);
  ``# test:``, ``# eccentricity_mm:`` and, for one-step files, ``# frequency_hz:`` comments.
  A **folder** of such files is read in name order, each file one step (or several with
  a ``step`` column).
- **TDMS** (NI, via npTDMS): one group per step, in file order.  Channels ``reference``,
  sensors by name (a ``_m_s2`` suffix is dropped), optional ``force``; the time is a
  ``time_s`` channel or the waveform properties ``wf_increment`` / ``wf_start_offset``; the
  frequency is the group (or reference channel) property ``frequency_hz``.  File properties
  ``test`` and ``eccentricity_mm``.
- **UFF 58** (via pyuff), function type 1 (time response): ``load_case_id`` = step number,
  ``rsp_ent_name`` (or ``id1``) = channel name (``reference``, sensors, ``force``),
  ``z_axis_value`` = excitation frequency [Hz] (0 = estimate it).
"""

from __future__ import annotations

from pathlib import Path
from typing import BinaryIO

import numpy as np

from ..errors import RecordingError
from ..limits import MAX_MAGNITUDE, MIN_POSITIVE, check_input_file
from ._table import Table, read_table
from .timehistory import FORCE, REFERENCE, StepRecord, TimeHistorySet

__all__ = ["TIME_FORMAT", "load_timehistory", "read_timehistory_csv", "read_timehistory_tdms",
           "read_timehistory_uff"]

TIME_FORMAT = "sbcore-timehistory/1"
_TIME = "time_s"
_REF = "reference_m_s2"
_FORCE = "force_N"
_SUFFIX = "_m_s2"


def load_timehistory(path: str | Path) -> TimeHistorySet:
    """Read a time-history CSV file or folder, TDMS or UFF file (chosen by extension).

    Raises
    ------
    RecordingError
        An unreadable or malformed file, naming the file (and line / column or group).
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if p.is_dir() or suffix in (".csv", ".txt"):
        return read_timehistory_csv(p)
    if suffix == ".tdms":
        return read_timehistory_tdms(p)
    if suffix in (".uff", ".unv"):
        return read_timehistory_uff(p)
    raise RecordingError("unknown time-history file type (expected .csv, a folder, .tdms, "
                         ".uff or .unv)", file=p)


def _test_of(meta: dict[str, str], source: str, notes: list[str]) -> tuple[str, float | None]:
    test = meta.get("test", "").strip().lower()
    ecc_text = meta.get("eccentricity_mm")
    ecc = None
    if ecc_text not in (None, ""):
        try:
            ecc = float(str(ecc_text).replace(",", "."))
        except ValueError:
            raise RecordingError(f"eccentricity_mm must be a number, not '{ecc_text}'",
                                 file=source, field="eccentricity_mm") from None
        if not (np.isfinite(ecc) and ecc > 0):
            raise RecordingError(f"eccentricity_mm must be positive, not '{ecc_text}'",
                                 file=source, field="eccentricity_mm")
    if not test:
        test = "cam" if ecc is not None else "shaker"
        notes.append(f"no test kind given; assumed '{test}'")
    if test not in ("cam", "shaker"):
        raise RecordingError(f"test must be 'cam' or 'shaker', not '{meta.get('test')}'",
                             file=source, field="test")
    return test, ecc


def _column(table: Table, name: str, rows: range) -> np.ndarray:
    j = table.header.index(name)
    try:
        values = np.array([float(table.rows[r][1][j].replace(",", ".")
                                 if table.decimal_comma else table.rows[r][1][j]) for r in rows])
        if np.all(np.abs(values) <= MAX_MAGNITUDE):  # also False for NaN
            return values
    except ValueError:
        pass
    return np.array([table.number(table.rows[r][0], name, table.rows[r][1][j]) for r in rows])


def _steps_of_table(table: Table, notes: list[str]) -> list[StepRecord]:
    src = table.source
    where = {"file": src, "line": table.header_line}
    for required in (_TIME, _REF):
        if required not in table.header:
            raise RecordingError("missing required column", **where, column=required)
    sensors = [c for c in table.header if c.endswith(_SUFFIX) and c != _REF]
    known = {_TIME, _REF, _FORCE, "step", "frequency_hz", *sensors}
    ignored = [c for c in table.header if c not in known]
    if ignored:
        notes.append(f"{Path(src).name}: ignored column(s) " + ", ".join(f"'{c}'" for c in ignored))
    if not table.rows:
        raise RecordingError("no data rows after the header", **where)
    if "step" in table.header:
        j = table.header.index("step")
        labels = [cells[j] for _, cells in table.rows]
    else:
        labels = ["1"] * len(table.rows)
    bounds = [0] + [i for i in range(1, len(labels)) if labels[i] != labels[i - 1]] + [len(labels)]
    seen: set[str] = set()
    steps = []
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        label_value = labels[a]
        if label_value in seen:
            raise RecordingError(f"step '{label_value}' appears again after other steps: rows "
                                 "of a step must be consecutive", file=src,
                                 line=table.rows[a][0], column="step")
        seen.add(label_value)
        rows = range(a, b)
        label = f"{Path(src).name}, step {label_value}" if "step" in table.header \
            else Path(src).name
        frequency = None
        if "frequency_hz" in table.header:
            values = _column(table, "frequency_hz", rows)
            if np.ptp(values) != 0:
                k = a + int(np.argmax(values != values[0]))
                raise RecordingError("frequency_hz changes inside a step", file=src,
                                     line=table.rows[k][0], column="frequency_hz")
            frequency = float(values[0])
        elif "frequency_hz" in table.metadata:
            frequency = table.number(table.metadata_lines["frequency_hz"], "frequency_hz",
                                     table.metadata["frequency_hz"])
        if frequency is not None and frequency <= 0:
            raise RecordingError("frequency must be positive", file=src,
                                 line=table.rows[a][0], column="frequency_hz")
        time = _column(table, _TIME, rows)
        bad = np.flatnonzero(np.diff(time) <= 0)
        if bad.size:
            raise RecordingError("time must be strictly increasing within a step", file=src,
                                 line=table.rows[a + int(bad[0]) + 1][0], column=_TIME)
        if len(rows) < 8:
            raise RecordingError(f"step has only {len(rows)} samples (need at least 8)",
                                 file=src, line=table.rows[a][0])
        steps.append(StepRecord(
            time_s=time, reference_m_s2=_column(table, _REF, rows),
            channels={c[: -len(_SUFFIX)]: _column(table, c, rows) for c in sensors},
            force_N=_column(table, _FORCE, rows) if _FORCE in table.header else None,
            frequency_hz=frequency, label=label))
    return steps


def read_timehistory_csv(path: str | Path) -> TimeHistorySet:
    """Read a ``sbcore-timehistory/1`` CSV file, or a folder of them (name order)."""
    p = Path(path)
    files = sorted(p.glob("*.csv")) if p.is_dir() else [p]
    if not files:
        raise RecordingError("folder holds no .csv time-history files", file=p)
    notes: list[str] = []
    steps: list[StepRecord] = []
    meta: dict[str, str] = {}
    for file in files:
        table = read_table(file)
        notes += [f"{file.name}: {n}" for n in table.notes]
        fmt = table.metadata.get("format")
        if fmt is not None and fmt != TIME_FORMAT:
            raise RecordingError(f"unknown format '{fmt}' (expected '{TIME_FORMAT}')", file=file,
                                 line=table.metadata_lines["format"], field="format")
        for key, value in table.metadata.items():
            meta.setdefault(key, value)
        steps += _steps_of_table(table, notes)
    test, ecc = _test_of(meta, str(p), notes)
    extra = {k: v for k, v in meta.items()
             if k not in ("format", "test", "eccentricity_mm", "frequency_hz")}
    return TimeHistorySet(tuple(steps), test, ecc, extra, str(p), tuple(notes))


def read_timehistory_tdms(path: str | Path) -> TimeHistorySet:
    """Read an NI TDMS file: one group per frequency step (see module docstring)."""
    from nptdms import TdmsFile

    p = Path(path)
    size = check_input_file(p, error=RecordingError).st_size
    with p.open("rb") as handle:
        if handle.read(4) != b"TDSm":
            raise RecordingError("not a readable TDMS file (no 'TDSm' lead-in)", file=p)
        problem = tdms_truncation(handle, size)
    if problem:
        raise RecordingError(f"truncated TDMS file: {problem}", file=p)
    try:
        tdms = TdmsFile.read(p)
    except Exception as exc:  # npTDMS raises assorted errors on foreign bytes
        raise RecordingError(f"not a readable TDMS file ({str(exc)[:200]})", file=p) from None
    notes: list[str] = []
    meta = {str(k): str(v) for k, v in tdms.properties.items()}
    steps = []
    for group in tdms.groups():
        where = f"group '{group.name}'"
        chans = {c.name: c for c in group.channels()}
        ref_name = next((n for n in (REFERENCE, _REF) if n in chans), None)
        if ref_name is None:
            raise RecordingError(f"{where} has no '{REFERENCE}' channel", file=p, field=group.name)
        ref = chans[ref_name]
        if _TIME in chans:
            time = np.asarray(chans[_TIME][:], dtype=float)
        elif "wf_increment" in ref.properties:
            start = _property_number(ref.properties.get("wf_start_offset", 0.0),
                                     "wf_start_offset", where, p)
            step = _property_number(ref.properties["wf_increment"], "wf_increment", where, p)
            if not MIN_POSITIVE <= step <= MAX_MAGNITUDE:
                raise RecordingError(f"{where}: wf_increment must be a positive sampling "
                                     f"interval [s], not {step:g}", file=p, field=group.name)
            time = start + step * np.arange(len(ref))
        else:
            raise RecordingError(f"{where}: no '{_TIME}' channel and no wf_increment property",
                                 file=p, field=group.name)
        freq = group.properties.get("frequency_hz", ref.properties.get("frequency_hz"))
        if freq is not None:
            freq = _property_number(freq, "frequency_hz", where, p)
        force_name = next((n for n in (FORCE, _FORCE) if n in chans), None)
        sensors = {n[: -len(_SUFFIX)] if n.endswith(_SUFFIX) else n: c for n, c in chans.items()
                   if n not in (ref_name, _TIME, force_name)}
        try:
            steps.append(StepRecord(
                time_s=time, reference_m_s2=ref[:],
                channels={n: c[:] for n, c in sensors.items()},
                force_N=chans[force_name][:] if force_name else None,
                frequency_hz=None if freq in (None, 0) else float(freq),
                label=f"{p.name}, {where}"))
        except RecordingError as exc:
            raise RecordingError(exc.message, file=p, field=group.name,
                                 column=exc.column) from None
    if not steps:
        raise RecordingError("TDMS file has no groups (one group per step expected)", file=p)
    test, ecc = _test_of(meta, str(p), notes)
    extra = {k: v for k, v in meta.items() if k not in ("test", "eccentricity_mm", "name")}
    return TimeHistorySet(tuple(steps), test, ecc, extra, str(p), tuple(notes))


def _property_number(value: object, name: str, where: str, path: Path) -> float:
    """A TDMS property as a finite float, or a RecordingError naming it."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise RecordingError(f"{where}: property {name} must be a number, not "
                             f"{str(value)[:40]!r}", file=path, field=name) from None
    if not np.isfinite(number):
        raise RecordingError(f"{where}: property {name} must be finite, not {number}",
                             file=path, field=name)
    return number


_LEAD_IN = 28  # b"TDSm", ToC mask, version, next segment offset, raw data offset
_BIG_ENDIAN = 1 << 6


def tdms_truncation(handle: BinaryIO, size: int) -> str | None:
    """Why a TDMS file is cut short, or None when every segment is complete.

    Each segment's lead-in declares the length of the segment; npTDMS reads a cut last
    segment silently (fewer samples), so the declared lengths are checked against the file
    size here, reading only the 28-byte lead-ins.
    """
    position = 0
    segment = 0
    while position < size:
        segment += 1
        handle.seek(position)
        lead = handle.read(_LEAD_IN)
        if len(lead) < _LEAD_IN:
            return (f"segment {segment} at byte {position} is cut inside its lead-in "
                    f"(the file has {size} bytes)")
        if lead[:4] != b"TDSm":
            return f"segment {segment} at byte {position} has no 'TDSm' lead-in"
        toc = int.from_bytes(lead[4:8], "little")
        order = "big" if toc & _BIG_ENDIAN else "little"
        next_offset = int.from_bytes(lead[12:20], order)
        if next_offset == 0xFFFF_FFFF_FFFF_FFFF:
            return f"segment {segment} at byte {position} was never completed by its writer"
        end = position + _LEAD_IN + next_offset
        if end > size:
            return (f"segment {segment} at byte {position} declares {next_offset} bytes, the "
                    f"file ends {size - position - _LEAD_IN} bytes after its lead-in")
        position = end
    return None


def read_timehistory_uff(path: str | Path) -> TimeHistorySet:
    """Read UFF 58 time responses (function type 1), grouped in steps by ``load_case_id``."""
    from .uff import read_uff_sets

    p = Path(path)
    sets = [s for s in read_uff_sets(p) if s.get("type") == 58 and s.get("func_type") == 1]
    if not sets:
        raise RecordingError("no UFF 58 time-response data sets (function type 1)", file=p)
    order: list[int] = []
    by_step: dict[int, dict[str, dict]] = {}
    for s in sets:
        step = int(s.get("load_case_id") or 0)
        name = str(s.get("rsp_ent_name") or "").strip()
        if not name or name == "NONE":
            name = str(s.get("id1") or "").strip()
        if step not in by_step:
            order.append(step)
            by_step[step] = {}
        if name in by_step[step]:
            raise RecordingError(f"step {step}: channel '{name}' appears twice", file=p)
        by_step[step][name] = s
    steps = []
    for step in order:
        chans = by_step[step]
        where = f"step (load case) {step}"
        if REFERENCE not in chans:
            raise RecordingError(f"{where} has no '{REFERENCE}' channel (rsp_ent_name)", file=p)
        if len(chans) == 1:
            raise RecordingError(f"{where} holds only the '{REFERENCE}' channel (no sensor or "
                                 "force: a data set missing, the file cut short?)", file=p)
        ref = chans[REFERENCE]
        time = np.asarray(ref["x"], dtype=float)
        freq = float(ref.get("z_axis_value") or 0.0)
        if not (np.isfinite(freq) and freq >= 0):
            raise RecordingError(f"{where}: z_axis_value must be the excitation frequency "
                                 f"[Hz] (0: estimate it), not {freq:g}", file=p,
                                 field="z_axis_value")
        try:
            for name, s in chans.items():
                if not np.array_equal(np.asarray(s["x"], dtype=float), time):
                    raise RecordingError(f"{where}: channel '{name}' has other sample times")
            steps.append(StepRecord(
                time_s=time, reference_m_s2=np.real(ref["data"]),
                channels={n: np.real(s["data"]) for n, s in chans.items()
                          if n not in (REFERENCE, FORCE)},
                force_N=np.real(chans[FORCE]["data"]) if FORCE in chans else None,
                frequency_hz=freq if freq > 0 else None, label=f"{p.name}, {where}"))
        except RecordingError as exc:
            raise RecordingError(exc.message, file=p, column=exc.column) from None
    meta_set = sets[0]
    notes: list[str] = []
    description = {str(meta_set.get("id2", "")).strip(), str(meta_set.get("id3", "")).strip()}
    meta: dict[str, str] = {}
    for text in description:
        for part in text.split(";"):
            if "=" in part:
                k, v = part.split("=", 1)
                meta[k.strip()] = v.strip()
    test, ecc = _test_of(meta, str(p), notes)
    return TimeHistorySet(tuple(steps), test, ecc, {}, str(p), tuple(notes))
