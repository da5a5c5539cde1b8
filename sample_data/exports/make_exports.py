"""Write the sample recordings the way other tools export them, with their import maps, and
the sample characteristic test's declared frequencies and minimum-power curve.

    python sample_data/exports/make_exports.py [--seed 2026]

* ``testlab_cam_0p5mm.txt`` + ``.map.json``: ``cam_0p5mm.csv`` as a Simcenter-Testlab-like
  FRF export — a preamble, semicolon-separated, decimal commas, Latin-1 (``°`` in the header),
  the reference in g, transmissibility in dB with phase in degrees, a units row.
* ``spreadsheet_shaker_0p1ms.xlsx`` + ``.map.json``: ``shaker_0p1ms.csv`` as a spreadsheet —
  sheet ``Run 1`` after a notes sheet, clamp and sensor velocities in mm/s, force as real and
  imaginary parts in N, phases relative to the clamp velocity.
* ``../characteristic/declared_frequencies.txt``: the manufacturer's declared resonance
  frequencies: the |Z| peaks of the concealed truth at 0.1 m/s (strand friction included,
  simulated without reading noise), each scattered by a seeded random 0-3 % (a catalogue
  value is not the truth), rounded to 0.1 Hz; ``../characteristic/minimum_power.csv``: a
  specified minimum power at 0.1 m/s over 6.5-15 Hz, a quarter of the truth's lower power
  envelope there.

The exports are computed here from the recordings with the plain physics (v = a / (i w),
T = a / a0, phases relative to the exported reference), independently of ``sbcore import``,
which ``tests/importing/test_sample_exports.py`` checks against the originals.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SAMPLE = HERE.parent
G = 9.80665


def _dec(value: float, digits: int = 9) -> str:
    return f"{value:.{digits}g}".replace(".", ",")


def testlab(out: Path) -> None:
    from sbcore.recordings import load_steppedsine

    rec = load_steppedsine(SAMPLE / "cam_0p5mm.csv")
    a0 = rec.base_acc_amp_m_s2
    header = ["Frequency [Hz]", "Drive (g)"]
    units = ["Hz", "g"]
    columns = [rec.frequency_hz, a0 / G]
    channels = {}
    for k, name in enumerate(rec.channel_names, start=1):
        t = rec.channels[name] / a0
        amp, ph = f"Point {k}:+Z [dB]", f"Point {k}:+Z phase [°]"
        header += [amp, ph]
        units += ["dB", "°"]
        columns += [20 * np.log10(np.abs(t)), np.rad2deg(np.angle(t))]
        channels[name] = {"quantity": "transmissibility", "unit": "dB", "amplitude": amp,
                          "phase": ph, "phase_unit": "deg"}
    lines = ["Simcenter Testlab 2306 - FRF export", "Project;Stockbridge damper type A",
             "Section;Cam machine, run 7 (0.5 mm)", "Reference;Drive:+Z", "",
             ";".join(header), ";".join(units)]
    lines += [";".join(_dec(float(c[i])) for c in columns) for i in range(rec.n_steps)]
    (out / "testlab_cam_0p5mm.txt").write_bytes(("\r\n".join(lines) + "\r\n").encode("latin-1"))
    imap = {"format": "sbcore-import/1", "name": "Testlab FRF export (g, dB, decimal comma)",
            "header_row": 4, "skip_rows_after_header": 1, "decimal": ",", "test": "cam",
            "eccentricity_mm": 0.5,
            "frequency": {"column": "Frequency [Hz]", "unit": "Hz"},
            "reference": {"column": "Drive (g)", "quantity": "acceleration", "unit": "g"},
            "channels": channels}
    _write_map(out / "testlab_cam_0p5mm.map.json", imap)


def spreadsheet(out: Path) -> None:
    import openpyxl

    from sbcore.recordings import load_steppedsine

    rec = load_steppedsine(SAMPLE / "shaker_0p1ms.csv")
    omega = 2 * np.pi * rec.frequency_hz
    v0 = rec.base_acc_amp_m_s2 / (1j * omega)        # the reference signal: clamp velocity
    turn = v0 / np.abs(v0)
    book = openpyxl.Workbook()
    book.active.title = "Notes"
    book.active.append(["Shaker characteristic run, velocity control 0.1 m/s"])
    book.active.append(["Phases relative to the clamp velocity"])
    sheet = book.create_sheet("Run 1")
    header = ["f (Hz)", "Clamp velocity (mm/s)"]
    columns = [rec.frequency_hz, 1e3 * np.abs(v0)]
    channels = {}
    for name in rec.channel_names:
        v = rec.channels[name] / (1j * omega) / turn
        header += [f"{name} velocity (mm/s)", f"{name} phase (deg)"]
        columns += [1e3 * np.abs(v), np.rad2deg(np.angle(v))]
        channels[name] = {"quantity": "velocity", "unit": "mm/s",
                          "amplitude": f"{name} velocity (mm/s)",
                          "phase": f"{name} phase (deg)", "phase_unit": "deg"}
    force = rec.force / turn
    header += ["Force Re (N)", "Force Im (N)"]
    columns += [force.real, force.imag]
    sheet.append(["Exported from the shaker controller"])
    sheet.append([])
    sheet.append(header)
    for i in range(rec.n_steps):
        sheet.append([float(c[i]) for c in columns])
    book.save(out / "spreadsheet_shaker_0p1ms.xlsx")
    imap = {"format": "sbcore-import/1", "name": "Shaker controller sheet (mm/s, force re/im)",
            "sheet": "Run 1", "header_row": 1, "test": "shaker",
            "frequency": {"column": "f (Hz)", "unit": "Hz"},
            "reference": {"column": "Clamp velocity (mm/s)", "quantity": "velocity",
                          "unit": "mm/s"},
            "channels": channels,
            "force": {"quantity": "force", "unit": "N", "real": "Force Re (N)",
                      "imag": "Force Im (N)"}}
    _write_map(out / "spreadsheet_shaker_0p1ms.map.json", imap)


def _campaign_truth():
    """The concealed truth of ``make_sample_campaign.py`` (loaded from that file)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("make_sample_campaign",
                                                  SAMPLE / "make_sample_campaign.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.truth()


def characteristic(folder: Path, seed: int) -> None:
    from sbcore.characteristic import evaluate_characteristic
    from sbcore.testing import Noise, ShakerTest, simulate

    # the damper as it behaves at 0.1 m/s (strand friction included), without reading noise
    quiet = Noise(0.0, 0.0, 0.0, 0.0)
    rec = simulate(_campaign_truth(), ShakerTest(points=240), ["acc1"], rng=seed, noise=quiet)
    result = evaluate_characteristic(rec, nominal_velocity_m_s=0.1)
    rng = np.random.default_rng(seed)
    peaks = [p.frequency_hz for p in result.impedance_peaks]
    declared = [round(p * (1 + rng.uniform(-0.03, 0.03)), 1) for p in peaks]
    folder.mkdir(exist_ok=True)
    listed = ",".join(f"{d:g}" for d in declared)
    (folder / "declared_frequencies.txt").write_text(
        "# declared resonance frequencies [Hz] of the sample damper (catalogue values)\n"
        f"# use: sbcore characteristic ... --declared {listed}\n{listed}\n", encoding="utf-8")
    f = result.curves.frequency_hz
    power = result.curves.power_at_nominal_W
    points = np.array([6.5, 8.0, 10.0, 12.0, 15.0])
    envelope = [float(power[(f >= p / 1.15) & (f <= p * 1.15)].min()) for p in points]
    rows = "".join(f"{float(p)!r},{0.25 * e:.4g}\n"
                   for p, e in zip(points, envelope, strict=True))
    (folder / "minimum_power.csv").write_text(
        "# specified minimum dissipated power at 0.1 m/s (sample specification)\n"
        "frequency_hz,min_power_W\n" + rows, encoding="utf-8")


def _write_map(path: Path, imap: dict) -> None:
    path.write_text(json.dumps(imap, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=2026)
    args = parser.parse_args()
    testlab(HERE)
    spreadsheet(HERE)
    characteristic(SAMPLE / "characteristic", args.seed)
    print("exports, maps and the characteristic specification written")


if __name__ == "__main__":
    main()
