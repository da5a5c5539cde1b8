"""UFF 58 exchange (via pyuff): measured and modelled transmissibility, time responses.

Transmissibility is written as universal-file data set 58, function type 4 (frequency
response function) with ordinate and denominator both acceleration (specific data type 12),
i.e. sensor / reference (the seed paper's P_aa), complex real-imaginary, one data set per
channel, abscissa in Hz ascending (most modal tools expect it), uneven spacing allowed.
The sweep direction is kept in ID line 4 (``sweep=down``) and restored on import.  The clamp
force per base acceleration (apparent mass, N per m/s^2) is written as a function-type-4 data
set with the ordinate force (specific data type 13), response name ``force``.  The base
acceleration amplitude of a measured recording is written as function type 0 (general),
response name ``reference``, so a recording round-trips completely.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import atomic_path
from ..errors import RecordingError
from ..limits import read_input_bytes
from .steppedsine import SteppedSine

__all__ = ["TransmissibilitySet", "load_steppedsine_uff", "read_uff_sets",
           "read_uff_transmissibility", "save_steppedsine_uff", "write_uff_sets",
           "write_uff_transmissibility"]

_ACC, _FORCE_TYPE, _GENERAL = 12, 13, 0
_FIELDS = dict(binary=0, id1="NONE", id2="NONE", id3="NONE", id4="NONE", id5="NONE", ver_num=0,
               load_case_id=0, rsp_ent_name="NONE", ref_ent_name="NONE", z_axis_value=0.0,
               rsp_node=1, rsp_dir=3, ref_node=0, ref_dir=3,
               abscissa_spec_data_type=18, abscissa_len_unit_exp=0, abscissa_force_unit_exp=0,
               abscissa_temp_unit_exp=0, abscissa_axis_units_lab="Hz",
               ordinate_spec_data_type=_ACC, ordinate_len_unit_exp=1,
               ordinate_force_unit_exp=0, ordinate_temp_unit_exp=0,
               ordinate_axis_units_lab="m/s^2", orddenom_spec_data_type=_ACC,
               orddenom_len_unit_exp=1, orddenom_force_unit_exp=0, orddenom_temp_unit_exp=0,
               orddenom_axis_units_lab="m/s^2", z_axis_spec_data_type=0, z_axis_len_unit_exp=0,
               z_axis_force_unit_exp=0, z_axis_temp_unit_exp=0, z_axis_axis_units_lab="NONE")


def dataset_58(**fields: object) -> dict:
    """A complete pyuff data-set-58 dictionary (defaults for every optional field)."""
    import pyuff

    data = {k: v for k, v in fields.items() if v is not None}
    full = pyuff.prepare_58(return_full_dict=True, **data)
    for key, value in _FIELDS.items():
        if full.get(key) is None:
            full[key] = value
    return full


def write_uff_sets(path: str | Path, sets: list[dict]) -> None:
    """Write pyuff data sets to ``path`` atomically (temporary file, then ``os.replace``)."""
    import pyuff

    with atomic_path(path) as tmp:
        os.unlink(tmp)  # pyuff appends to an existing file
        pyuff.UFF(str(tmp)).write_sets(sets, mode="overwrite")


def read_uff_sets(path: str | Path) -> list[dict]:
    """Read every data set of a universal file (pyuff), as a list of dictionaries.

    Raises
    ------
    RecordingError
        Missing or unreadable file.
    """
    import pyuff

    p = Path(path)
    problem = uff_truncation(read_input_bytes(p, error=RecordingError))
    if problem:
        raise RecordingError(f"truncated or damaged universal file: {problem}", file=p)
    try:
        sets = pyuff.UFF(str(p)).read_sets()
    except Exception as exc:  # pyuff raises bare Exception on foreign input
        raise RecordingError(f"not a readable universal file ({str(exc)[:200]})",
                             file=p) from None
    sets = [sets] if isinstance(sets, dict) else list(sets)
    for k, ds in enumerate(sets, start=1):
        declared, data = ds.get("num_pts"), ds.get("data")
        if declared is not None and data is not None and len(data) != int(declared):
            raise RecordingError(f"truncated or damaged universal file: data set {k} declares "
                                 f"{int(declared)} points and holds {len(data)}", file=p)
    return sets


def uff_truncation(raw: bytes) -> str | None:
    """Why a universal file is cut short, or None when every data set is complete.

    A data set opens and closes with a line holding only ``-1``; pyuff silently drops a last
    data set whose closing line is missing (a file cut during copying or writing).  Binary
    data sets (``58b``) are checked by their declared length instead (after reading).
    """
    opened = None
    lines = raw.split(b"\n")
    last = len(lines)
    for lineno, line in enumerate(lines, start=1):
        stripped = line.strip()
        # a cut line ("  -1" of "  -1.1003e+00") is a delimiter only if it is the whole one
        complete = lineno < last or line.rstrip(b"\r") == b"    -1"
        if stripped == b"-1" and complete:
            opened = None if opened else lineno
            continue
        if opened == lineno - 1:
            kind = stripped.split(b" ", 1)[0]
            if kind.endswith(b"b"):  # binary data set: lines mean nothing inside it
                return None
    if opened:
        return (f"the data set opened on line {opened} has no closing '-1' line (the file "
                f"ends on line {len(lines)})")
    return None


@dataclass(frozen=True, eq=False)
class TransmissibilitySet:
    """Complex transmissibilities read from (or written to) a universal file.

    Attributes
    ----------
    frequency_hz : ndarray, shape (n,)
        Frequencies [Hz], in sweep order.
    transmissibility : dict[str, ndarray of complex, shape (n,)]
        Sensor name -> sensor / base acceleration (dimensionless).
    force_per_base_acceleration : ndarray of complex, shape (n,), optional
        Clamp force / base acceleration [N per m/s^2].
    base_acc_amp_m_s2 : ndarray, shape (n,), optional
        Base acceleration amplitude (measured recordings) [m/s^2].
    description : str
        ID line 1 of the first data set.
    source : str
        File name.
    """

    frequency_hz: np.ndarray
    transmissibility: dict[str, np.ndarray]
    force_per_base_acceleration: np.ndarray | None = None
    base_acc_amp_m_s2: np.ndarray | None = None
    description: str = ""
    source: str = ""
    metadata: dict[str, str] = field(default_factory=dict)


def write_uff_transmissibility(path: str | Path, frequency_hz: np.ndarray,
                               transmissibility: Mapping[str, np.ndarray], *,
                               force_per_base_acceleration: np.ndarray | None = None,
                               base_acc_amp_m_s2: np.ndarray | None = None,
                               description: str = "sbcore transmissibility",
                               metadata: Mapping[str, str] | None = None) -> None:
    """Write measured or modelled transmissibility as UFF 58 (function type 4, acc/acc).

    Parameters
    ----------
    path : str or Path
        Destination ``.uff`` file (written atomically).
    frequency_hz : ndarray, shape (n,)
        Frequencies [Hz], any monotonic order (written ascending).
    transmissibility : dict[str, ndarray of complex]
        Sensor name (<= 10 characters kept by UFF) -> sensor / base acceleration.
        ``sbcore.frequency_response(...).acceleration`` is exactly this.
    force_per_base_acceleration : ndarray of complex, optional
        Clamp force / base acceleration [N per m/s^2].
    base_acc_amp_m_s2 : ndarray, optional
        Measured base acceleration amplitude [m/s^2].
    description : str
        ID line 1 (<= 80 characters).
    metadata : dict[str, str], optional
        ``key=value`` pairs stored in ID line 3 (keep it short: 80 characters).
    """
    f = np.asarray(frequency_hz, dtype=float)
    order = np.argsort(f)
    down = f.size > 1 and f[1] < f[0]
    x = f[order]
    even = f.size > 2 and np.allclose(np.diff(x), x[1] - x[0], rtol=1e-9, atol=0)
    spacing = dict(abscissa_spacing=1, abscissa_min=float(x[0]),
                   abscissa_inc=float(x[1] - x[0])) if even else dict(abscissa_spacing=0)
    id3 = ";".join(f"{k}={v}" for k, v in (metadata or {}).items())[:80] or "NONE"
    common = dict(id1=description[:80], id3=id3, id4=f"sweep={'down' if down else 'up'}",
                  x=x, **spacing)
    sets = []
    for node, (name, values) in enumerate(transmissibility.items(), start=1):
        if len(name) > 10:
            raise RecordingError(f"channel name '{name}' is longer than the 10 characters UFF "
                                 "keeps", file=path)
        sets.append(dataset_58(func_type=4, rsp_ent_name=name, rsp_node=node, rsp_dir=3,
                               ref_ent_name="reference", ref_node=0, ref_dir=3,
                               id2="transmissibility sensor/reference (P_aa)",
                               data=np.asarray(values, dtype=complex)[order], **common))
    if force_per_base_acceleration is not None:
        sets.append(dataset_58(func_type=4, rsp_ent_name="force", rsp_node=0, rsp_dir=3,
                               ref_ent_name="reference", ref_node=0, ref_dir=3,
                               id2="clamp force / base acceleration [N/(m/s^2)]",
                               ordinate_spec_data_type=_FORCE_TYPE, ordinate_len_unit_exp=0,
                               ordinate_force_unit_exp=1, ordinate_axis_units_lab="N",
                               data=np.asarray(force_per_base_acceleration,
                                               dtype=complex)[order], **common))
    if base_acc_amp_m_s2 is not None:
        sets.append(dataset_58(func_type=0, rsp_ent_name="reference", rsp_node=0, rsp_dir=3,
                               id2="base acceleration amplitude [m/s^2]",
                               ordinate_spec_data_type=_ACC, orddenom_spec_data_type=_GENERAL,
                               orddenom_len_unit_exp=0, orddenom_axis_units_lab="NONE",
                               data=np.asarray(base_acc_amp_m_s2, dtype=float)[order],
                               **common))
    if not sets:
        raise RecordingError("nothing to write: no channels", file=path)
    write_uff_sets(path, sets)


def read_uff_transmissibility(path: str | Path) -> TransmissibilitySet:
    """Read transmissibilities (UFF 58, function type 4 or 5) written by sbcore or another tool.

    Every FRF data set whose response name is not ``force`` is taken as a sensor /
    reference transmissibility named by its response entity name (or ``node<N>`` when the
    name is empty).  All data sets must share one abscissa.

    Raises
    ------
    RecordingError
        No transmissibility data sets, or different abscissae.
    """
    p = Path(path)
    sets = [s for s in read_uff_sets(p) if s.get("type") == 58]
    frf = [s for s in sets if s.get("func_type") in (4, 5)]
    if not frf:
        raise RecordingError("no UFF 58 frequency-response (type 4/5) data sets", file=p)
    x = np.asarray(frf[0]["x"], dtype=float)
    down = "sweep=down" in str(frf[0].get("id4", ""))
    order = np.arange(x.size)[::-1] if down else np.arange(x.size)
    channels: dict[str, np.ndarray] = {}
    force = base = None
    for s in sets:
        if s.get("func_type") not in (0, 4, 5):
            continue
        other = np.asarray(s.get("x", ()), dtype=float)
        if other.shape != x.shape or not np.allclose(other, x, rtol=1e-6, atol=0):
            raise RecordingError(f"data set '{s.get('rsp_ent_name')}' has another abscissa",
                                 file=p)
        name = str(s.get("rsp_ent_name") or "").strip()
        if not name or name == "NONE":
            name = f"node{s.get('rsp_node')}"
        values = np.asarray(s.get("data", ()))
        if values.shape != x.shape:  # a truncated or damaged data set
            raise RecordingError(f"data set '{name}' has {values.size} values for "
                                 f"{x.size} frequencies", file=p)
        values = values[order]
        if s.get("func_type") == 0:
            if name == "reference":
                base = np.real(values).astype(float)
            continue
        if name == "force":
            force = values.astype(complex)
        else:
            if name in channels:
                raise RecordingError(f"channel '{name}' appears twice", file=p)
            channels[name] = values.astype(complex)
    meta = {}
    for part in str(frf[0].get("id3", "")).split(";"):
        if "=" in part:
            key, value = part.split("=", 1)
            meta[key.strip()] = value.strip()
    return TransmissibilitySet(x[order], channels, force, base,
                               str(frf[0].get("id1", "")).strip(), str(p), meta)


def save_steppedsine_uff(rec: SteppedSine, path: str | Path) -> None:
    """Write a measured recording as UFF 58: transmissibilities, force / base acceleration and
    the base acceleration amplitude (see module docstring)."""
    meta = {"test": rec.test}
    if rec.eccentricity_mm is not None:
        meta["eccentricity_mm"] = repr(rec.eccentricity_mm)
    write_uff_transmissibility(
        path, rec.frequency_hz, {n: rec.transmissibility(n) for n in rec.channel_names},
        force_per_base_acceleration=None if rec.force is None
        else rec.force_per_base_acceleration(),
        base_acc_amp_m_s2=rec.base_acc_amp_m_s2,
        description=f"sbcore stepped-sine {Path(rec.source or 'recording').name}", metadata=meta)


def load_steppedsine_uff(path: str | Path) -> SteppedSine:
    """Read a recording written by :func:`save_steppedsine_uff` (needs the base amplitude).

    Raises
    ------
    RecordingError
        The file has no base acceleration data set (then use
        :func:`read_uff_transmissibility`).
    """
    data = read_uff_transmissibility(path)
    if data.base_acc_amp_m_s2 is None:
        raise RecordingError("no base acceleration data set ('reference', function type 0): "
                             "only transmissibility is stored; use read_uff_transmissibility",
                             file=path)
    base = data.base_acc_amp_m_s2
    ecc = data.metadata.get("eccentricity_mm")
    test = data.metadata.get("test", "shaker")
    notes = () if "test" in data.metadata else ("no test kind in the UFF file; assumed 'shaker'",)
    return SteppedSine(
        frequency_hz=data.frequency_hz, base_acc_amp_m_s2=base,
        channels={n: t * base for n, t in data.transmissibility.items()},
        force=None if data.force_per_base_acceleration is None
        else data.force_per_base_acceleration * base,
        test=test if test in ("cam", "shaker") else "shaker",
        eccentricity_mm=None if ecc is None else _metadata_number(ecc, "eccentricity_mm", path),
        source=str(path), notes=notes)


def _metadata_number(text: str, name: str, path: str | Path) -> float:
    try:
        return float(text)
    except ValueError:
        raise RecordingError(f"{name} must be a number, not {text[:40]!r}", file=path,
                             field=name) from None
