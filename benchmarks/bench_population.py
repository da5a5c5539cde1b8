"""Benchmark: a harmonic-balance GA population solved in worker processes vs in this process.

The demo's nonlinear fit (sample campaign ``sample_data/cam_*.csv``, ``sample_damper.json``)
spends its time in one function, the population evaluation
:func:`sbcore.fitting.nonlinear.population_nonlinear_response`: one harmonic-balance sweep
per member and recording.  This script draws ``--population`` members (seeded) with cubic
stiffness and Coulomb friction on the large arm -- the parameters ``sbcore fit --nonlinear``
adds -- and solves the five recordings with ``workers=1`` (in this process, as before) and
``workers=W``, side by side, ``--repeat`` times each (best time).  The first parallel call
also starts the worker pool; its time is printed separately (a fit pays it once).

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/bench_population.py [--population P] [--workers W]
Wall-clock times: on a shared machine the ratio is bounded by the idle cores.
"""

from __future__ import annotations

import argparse
import glob
import os
import time
from pathlib import Path

import numpy as np

from sbcore.fitting.nonlinear import default_workers, population_nonlinear_response
from sbcore.hbm.damper import CubicStiffness, FrictionDamping
from sbcore.modelfile import load_damper
from sbcore.recordings import load_recording

ROOT = Path(__file__).resolve().parents[1] / "sample_data"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--population", type=int, default=16)
    ap.add_argument("--workers", type=int, default=default_workers())
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    damper = load_damper(ROOT / "sample_damper.json")
    recs = [load_recording(p) for p in sorted(glob.glob(str(ROOT / "cam_*.csv")))]
    rng = np.random.default_rng(1)
    arm = damper.arms[0].name
    members = [(CubicStiffness(arm, float(rng.uniform(-3e7, 3e7))),
                FrictionDamping(arm, float(rng.uniform(0.01, 0.5)))) for _ in range(args.population)]
    dampers = [damper] * args.population

    def evaluate(workers: int) -> tuple[float, list[dict[str, np.ndarray]]]:
        t = time.perf_counter()
        out = [population_nonlinear_response(dampers, members, rec, workers=workers)[0] for rec in recs]
        return time.perf_counter() - t, out

    print(f"cpus usable: {os.cpu_count()}, workers: {args.workers}, population {args.population},"
          f" {len(recs)} recordings ({sum(r.frequency_hz.size for r in recs)} steps)")
    t_first, _ = evaluate(args.workers)
    serial, parallel = [], []
    for _ in range(args.repeat):
        ts, a = evaluate(1)
        tp, b = evaluate(args.workers)
        serial.append(ts)
        parallel.append(tp)
    same = all(np.allclose(x[k], y[k], equal_nan=True) for x, y in zip(a, b, strict=True) for k in x)
    print(f"first parallel call (starts the pool): {t_first:.2f} s")
    print(f"serial (workers=1): {min(serial):.2f} s   parallel (workers={args.workers}):"
          f" {min(parallel):.2f} s   ratio {min(serial) / min(parallel):.2f}x   identical: {same}")


if __name__ == "__main__":
    main()
