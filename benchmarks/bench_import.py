"""Import and characteristic-test speed.

Usage::

    python benchmarks/bench_import.py [--steps 20000] [--repeat 3]

1. ``sbcore import`` of a large semicolon/decimal-comma export (``--steps`` rows, two dB
   channels and a real/imag force, Latin-1) against the straightforward reference in the
   same process: ``pandas.read_csv(sep=";", decimal=",")`` of the same file plus the same
   unit conversions in numpy — without any of the importer's per-cell checks and messages.
2. The characteristic evaluation of the sample shaker test (150 steps) and the PDF report.

Wall times depend on what else the machine runs: the load average is printed beside them.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

SAMPLE = Path(__file__).resolve().parents[1] / "sample_data"


def _load() -> str:
    return " ".join(f"{x:.1f}" for x in os.getloadavg())


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def _write_export(folder: Path, steps: int) -> tuple[Path, Path]:
    f = np.linspace(5.0, 80.0, steps)
    rng = np.random.default_rng(1)
    a0 = 2 * np.pi * f * 0.1 / 9.80665
    cols = [f, a0, 20 * np.log10(1 + rng.random(steps)), rng.uniform(-180, 180, steps),
            20 * np.log10(1 + rng.random(steps)), rng.uniform(-180, 180, steps),
            rng.normal(size=steps), rng.normal(size=steps)]
    header = "f (Hz);Ref (g);T1 (dB);T1 (°);T2 (dB);T2 (°);F re (N);F im (N)"
    lines = ["Export", header] + [";".join(f"{c[i]:.9g}".replace(".", ",") for c in cols)
                                  for i in range(steps)]
    path = folder / "big.txt"
    path.write_bytes(("\r\n".join(lines) + "\r\n").encode("latin-1"))
    imap = {"format": "sbcore-import/1", "header_row": 1, "decimal": ",", "test": "shaker",
            "frequency": {"column": "f (Hz)", "unit": "Hz"},
            "reference": {"column": "Ref (g)", "quantity": "acceleration", "unit": "g"},
            "channels": {f"acc{k}": {"quantity": "transmissibility", "unit": "dB",
                                     "amplitude": f"T{k} (dB)", "phase": f"T{k} (°)",
                                     "phase_unit": "deg"} for k in (1, 2)},
            "force": {"quantity": "force", "unit": "N", "real": "F re (N)", "imag": "F im (N)"}}
    map_path = folder / "big.map.json"
    map_path.write_text(json.dumps(imap), encoding="utf-8")
    return path, map_path


def _reference(path: Path) -> None:
    import pandas as pd

    df = pd.read_csv(path, sep=";", decimal=",", skiprows=1, encoding="latin-1")
    base = df["Ref (g)"].to_numpy() * 9.80665
    for k in (1, 2):
        t = 10 ** (df[f"T{k} (dB)"].to_numpy() / 20) * np.exp(1j * np.deg2rad(
            df[f"T{k} (°)"].to_numpy()))
        _ = t * base
    _ = df["F re (N)"].to_numpy() + 1j * df["F im (N)"].to_numpy()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    from sbcore.characteristic import evaluate_characteristic
    from sbcore.characteristic_report import write_report_pdf
    from sbcore.recordings import load_steppedsine
    from sbcore.recordings.importer import import_recording

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        path, map_path = _write_export(folder, args.steps)
        t_import = _best(lambda: import_recording(path, map_path), args.repeat)
        t_ref = _best(lambda: _reference(path), args.repeat)
        print(f"import of {args.steps} rows: {t_import:.3f} s; pandas reference "
              f"{t_ref:.3f} s; ratio {t_import / t_ref:.1f} (load {_load()})")
        rec = load_steppedsine(SAMPLE / "shaker_0p1ms.csv")
        result = evaluate_characteristic(rec)
        t_eval = _best(lambda: evaluate_characteristic(rec), args.repeat)
        t_pdf = _best(lambda: write_report_pdf(result, folder / "r.pdf"), 1)
        print(f"characteristic evaluation (150 steps): {t_eval:.3f} s; PDF report "
              f"{t_pdf:.2f} s (load {_load()})")


if __name__ == "__main__":
    main()
