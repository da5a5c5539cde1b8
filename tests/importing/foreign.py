"""Exports of known recordings written the way other tools write them, with their maps.

Written independently of :mod:`sbcore.recordings.importer`: each exported value is computed
from the recording with the plain physics of §4 (a = i w v, a = -w^2 x, T = sensor /
reference of like quantities, phases relative to the exported reference signal), so an
import that reproduces the recording proves the importer's conversions, not a mirror of them.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sbcore.recordings import SteppedSine

G = 9.80665
LBF = 4.4482216152605
SCALE = {"m/s2": 1.0, "mm/s2": 1e-3, "g": G, "m/s": 1.0, "mm/s": 1e-3, "m": 1.0, "mm": 1e-3,
         "um": 1e-6, "N": 1.0, "kN": 1e3, "lbf": LBF, "ratio": 1.0, "dB": 1.0}


@dataclass(frozen=True)
class Layout:
    """How a tool writes its export."""

    frequency_unit: str = "Hz"
    reference: tuple[str, str] | None = ("acceleration", "m/s2")  # quantity, unit
    level: tuple[str, str, float] | None = None                    # instead of a column
    channel: tuple[str, str] = ("acceleration", "m/s2")            # quantity, unit
    form: str = "polar"                                            # or "cartesian"
    phase_unit: str | None = "deg"
    force_unit: str = "N"
    force_form: str = "polar"
    delimiter: str = ","
    decimal: str | None = None
    encoding: str = "utf-8"
    preamble: tuple[str, ...] = ()
    units_row: bool = False
    xlsx: bool = False
    sheet: str = "Data"
    digits: int = 12
    names: dict[str, str] = field(default_factory=dict)  # sensor -> column stem


def _as_quantity(acc: np.ndarray, quantity: str, omega: np.ndarray) -> np.ndarray:
    """Phasor of ``quantity`` from an acceleration phasor (inverse of a = i w v, -w^2 x)."""
    if quantity == "velocity":
        return acc / (1j * omega)
    if quantity == "displacement":
        return acc / (-(omega**2))
    return acc


def export(rec: SteppedSine, layout: Layout, folder: Path, stem: str) -> tuple[Path, Path]:
    """Write ``rec`` as ``layout`` says; return (export path, map path)."""
    f = rec.frequency_hz
    omega = 2 * np.pi * f
    a0 = rec.base_acc_amp_m_s2.astype(complex)
    columns: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    fname = "Frequency" + (" [rad/s]" if layout.frequency_unit == "rad/s" else " [Hz]")
    columns[fname] = omega if layout.frequency_unit == "rad/s" else f
    units[fname] = layout.frequency_unit
    mapping: dict = {"format": "sbcore-import/1",
                     "frequency": {"column": fname, "unit": layout.frequency_unit}}
    if layout.reference is not None:
        q, u = layout.reference
        ref_phasor = _as_quantity(a0, q, omega)
        name = f"Reference {q} ({u})"
        columns[name] = np.abs(ref_phasor) / SCALE[u]
        units[name] = u
        mapping["reference"] = {"column": name, "quantity": q, "unit": u}
    else:
        q, u, value = layout.level
        ref_phasor = _as_quantity(a0, q, omega)   # its amplitude is the stated level
        mapping["reference_level"] = {"quantity": q, "unit": u, "value": value}
    ref_dir = ref_phasor / np.abs(ref_phasor)     # phase of the exported reference signal

    def put(label: str, values: np.ndarray, unit: str, form: str, db: bool) -> dict:
        entry: dict = {}
        if form == "cartesian":
            re_name, im_name = f"{label} Re ({unit})", f"{label} Im ({unit})"
            columns[re_name], columns[im_name] = values.real, values.imag
            units[re_name] = units[im_name] = unit
            entry.update(real=re_name, imag=im_name)
        else:
            amp_name = f"{label} ({unit})"
            ph_name = f"{label} Phase ({layout.phase_unit or 'deg'})"
            amp = np.abs(values)
            columns[amp_name] = 20 * np.log10(amp) if db else amp
            phase = np.angle(values)
            columns[ph_name] = phase if layout.phase_unit == "rad" else np.rad2deg(phase)
            units[amp_name], units[ph_name] = unit, layout.phase_unit or "deg"
            entry.update(amplitude=amp_name, phase=ph_name)
            if layout.phase_unit is not None:
                entry["phase_unit"] = layout.phase_unit
        return entry

    channels = {}
    q, u = layout.channel
    for name in rec.channel_names:
        label = layout.names.get(name, name.upper())
        acc = rec.channels[name]
        if q == "transmissibility":
            values = acc / a0                          # like quantities: the acceleration ratio
        else:
            values = _as_quantity(acc, q, omega) / ref_dir / SCALE[u]
        entry = {"quantity": q, "unit": u}
        entry.update(put(label, values, u, layout.form, u == "dB"))
        channels[name] = entry
    mapping["channels"] = channels
    if rec.force is not None:
        entry = {"quantity": "force", "unit": layout.force_unit}
        entry.update(put("Force", rec.force / ref_dir / SCALE[layout.force_unit],
                         layout.force_unit, layout.force_form, False))
        mapping["force"] = entry
    mapping["test"] = rec.test
    if rec.eccentricity_mm is not None:
        mapping["eccentricity_mm"] = rec.eccentricity_mm
    mapping["header_row"] = len([p for p in layout.preamble if p.strip()
                                 and not p.lstrip().startswith("#")])
    mapping["skip_rows_after_header"] = 1 if layout.units_row else 0
    if layout.decimal is not None:
        mapping["decimal"] = layout.decimal
    names = list(columns)
    rows = [[float(columns[c][i]) for c in names] for i in range(f.size)]
    if layout.xlsx:
        import openpyxl

        book = openpyxl.Workbook()
        book.active.title = "Notes"
        book.active.append(["exported by a spreadsheet"])
        sheet = book.create_sheet(layout.sheet)
        for line in layout.preamble:
            sheet.append([line] if line else [])
        sheet.append(names)
        if layout.units_row:
            sheet.append([units[c] for c in names])
        for row in rows:
            sheet.append(row)
        path = folder / f"{stem}.xlsx"
        book.save(path)
        mapping["sheet"] = layout.sheet
    else:
        def fmt(v: float) -> str:
            text = f"{v:.{layout.digits}g}"
            return text.replace(".", ",") if layout.decimal == "," else text

        d = layout.delimiter
        lines = list(layout.preamble) + [d.join(names)]
        if layout.units_row:
            lines.append(d.join(units[c] for c in names))
        lines += [d.join(fmt(v) for v in row) for row in rows]
        path = folder / f"{stem}.txt"
        path.write_bytes(("\r\n".join(lines) + "\r\n").encode(layout.encoding))
    map_path = folder / f"{stem}.map.json"
    map_path.write_text(json.dumps(mapping, indent=2, ensure_ascii=False), encoding="utf-8")
    return path, map_path
