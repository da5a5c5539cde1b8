"""Benchmark: the demo's harmonic-balance fit, before issue 13 (commit 9bd47be) and now.

**The demo's harmonic-balance fit** is what ``sbcore fit`` runs on the bundled sample
campaign with ``--nonlinear``::

    sbcore fit sample_data/sample_half_model.json sample_data/cam_*.csv --nonlinear --out fit.json

the paper's half model, the five cam recordings (49 steps each), the default free set
(``large.bending_stiffness_Nm2``, ``large.eta_i_rad_s``) plus the arm's cubic stiffness and
Coulomb slip force (``large.cubic_k3_N_per_m3``, ``large.friction_slip_force_N``), the
describing function (H = 1), GA population clip(12 k, 30, 120) = 48.  (The GUI runs the same
kind of fit -- one sweep per member and recording -- once the model carries a nonlinear
element.)  Nearly all of its time is the GA: one population evaluation per generation.

This script runs that fit (seed 1, ``--generations`` after the initial population, then a
least-squares polish of at most ``--polish`` evaluations without reweighting, and the
standard errors) in fresh processes:

* **before**: the tree of commit 9bd47be (before issue 13), members solved one after another;
* **reference**: today's tree, members solved one after another by
  :func:`sbcore.hbm.damper.nonlinear_frequency_response` (the path the side-by-side solver
  must reproduce);
* **now, 1 worker**: today's tree, the population's sweeps solved side by side
  (:mod:`sbcore.hbm.population`) in the calling process;
* **now, W workers**: the same with ``--workers`` processes (recordings dealt to them).

All runs use the same fixed residual weights (2 %, 1 deg) so that before and now optimise
the same objective; the friction law differs (9bd47be: tanh regularised at 1 % of the
free-sliding velocity; now: exact Coulomb), so before/now fitted values are compared with a
tolerance, while reference / 1 worker / W workers must agree bit for bit.

Run (about 4 minutes on an idle 2-core machine with the defaults ``--generations 2 --polish
30``; the figures in ``docs/hbm.md`` were taken with ``--generations 3 --polish 40``):

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_nonlinear_fit.py [--generations 2] [--workers 2]

It needs ``git`` and the repository's history for the "before" tree (``--before-tree DIR``
gives an extracted tree instead; ``--no-before`` skips it).  Wall-clock times; the load
average is printed with every figure (other processes share the cores).

``--case gui`` times the GUI's kind of harmonic-balance fit instead: the demo project
(``sample.sbproj``: the half model, five cam recordings and the shaker recording) with the
strand friction the screenshots put on the model (``StrandFriction("large", 0.25,
(0.08, 0.16, 0.32))``, EI = 2.05, eta_i = 3.5), the project's free set EI, eta_i and a
population of 40.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BEFORE = "9bd47be"

_CHILD = r'''
import glob, json, os, sys, time
from pathlib import Path
mode, generations, population, workers, data = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), Path(sys.argv[5])
case = sys.argv[6]
import numpy as np
from sbcore.fitting import FitOptions, FitParameter, Fitter
from sbcore.fitting.nonlinear import default_nonlinear_free
from sbcore.modelfile import load_damper
from sbcore.parameters import default_free_parameters
from sbcore.recordings import load_recording
try:
    from sbcore.fitting import NoiseModel
except ImportError:
    from sbcore.fitting.objective import NoiseModel
kw = {}
if mode != "before":
    import sbcore.fitting.nonlinear as nl
    from sbcore.fitting import HarmonicBalance
    kw["model"] = HarmonicBalance(workers=workers)
    if mode == "reference":
        from sbcore.hbm.damper import nonlinear_frequency_response
        def one_by_one(tasks, f, a0, settings, cancel=None):
            h, tol, it, samples = settings
            out = []
            for d, els in tasks:
                if cancel is not None and cancel():
                    raise nl.EvaluationCancelled
                out.append(nl._channels(nonlinear_frequency_response(
                    d, f, a0, els, h, samples=samples, tol=tol, max_iter=it)))
            return out
        nl._sweeps = one_by_one
else:
    kw["model"] = "harmonic_balance"
damper = load_damper(data / "sample_half_model.json")
if case == "cli":
    recs = [load_recording(Path(p)) for p in sorted(glob.glob(str(data / "cam_*.csv")))]
    free = [FitParameter(n) for n in default_free_parameters(damper)] + default_nonlinear_free(damper)
else:  # the GUI demo project with the screenshots' strand friction (sbgui.screenshots)
    from dataclasses import replace
    from sbcore.nonlinear import StrandFriction
    from sbcore.parameters import with_parameters
    damper = replace(with_parameters(damper, {"large.bending_stiffness_Nm2": 2.05,
                                              "large.eta_i_rad_s": 3.5}),
                     nonlinear=(StrandFriction("large", 0.25, (0.08, 0.16, 0.32)),))
    recs = [load_recording(Path(p)) for p in sorted(glob.glob(str(data / "*.csv")))]
    free = ["large.bending_stiffness_Nm2", "large.eta_i_rad_s"]
    if mode == "before":
        kw = {}
    else:
        kw["model"] = HarmonicBalance(workers=workers)
    population = population or 40
opts = FitOptions(population=population or None, generations=generations, reweight=False,
                  max_polish_evaluations=int(os.environ.get("BENCH_POLISH", "40")))
job = Fitter(damper, recs, free, seed=1, options=opts, noise=NoiseModel(0.02, 1.0), **kw)
times, t = [], time.perf_counter()
t0 = t
for p in job:
    now = time.perf_counter()
    if p.stage == "ga":
        times.append(now - t)
    t = now
total = time.perf_counter() - t0
r = job.result
print(json.dumps({"times": times, "total": total, "parameters": r.parameters, "cost": r.cost,
                  "evaluations": r.evaluations, "load": os.getloadavg()}))
'''


def _load() -> str:
    return "load " + " ".join(f"{v:.2f}" for v in os.getloadavg())


def _before_tree(folder: Path) -> Path:
    out = folder / "before"
    out.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", BEFORE, "sbcore"],
                             check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(out)], input=archive, check=True)
    return out


def _run(tree: Path, mode: str, args: argparse.Namespace, workers: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), OPENBLAS_NUM_THREADS="1",
               BENCH_POLISH=str(args.polish))
    load = _load()
    t = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", _CHILD, mode, str(args.generations),
                          str(args.population), str(workers), str(ROOT / "sample_data"),
                          args.case],
                         env=env, check=True, capture_output=True, text=True, cwd=tree)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    res["wall"] = time.perf_counter() - t
    res["load_before"] = load
    return res


def _per_generation(res: dict) -> tuple[float, float]:
    """(seconds of the initial population, mean seconds of each later generation)."""
    ts = res["times"]
    later = ts[1:] if len(ts) > 1 else ts
    return ts[0], sum(later) / len(later)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generations", type=int, default=2)
    ap.add_argument("--population", type=int, default=0, help="0: the fit's default (48)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--polish", type=int, default=30, help="polish evaluations (residual calls)")
    ap.add_argument("--before-tree", type=Path, default=None,
                    help="an extracted sbcore tree of the 'before' commit")
    ap.add_argument("--no-before", action="store_true", help="skip the 'before' run")
    ap.add_argument("--case", choices=("cli", "gui"), default="cli",
                    help="cli: the demo's sbcore fit --nonlinear (default); gui: the GUI demo "
                         "project with strand friction on the model, EI and eta_i free, "
                         "six recordings, population 40")
    args = ap.parse_args()
    print(f"cpus: {os.cpu_count()}, python {sys.version.split()[0]}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, {_load()}")
    what = ("sample_half_model.json + cam_*.csv, EI, eta_i, k3, F_s" if args.case == "cli" else
            "GUI demo project + StrandFriction(large, 0.25, (0.08, 0.16, 0.32)), 6 recordings, "
            "EI, eta_i, population 40")
    print(f"fit: {what}, H = 1, seed 1, "
          f"{args.generations} generations after the initial population, polish of at most "
          f"{args.polish} evaluations, fixed weights 2 % / 1 deg")
    runs: dict[str, dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        if not args.no_before:
            tree = args.before_tree or _before_tree(Path(tmp))
            runs["before (9bd47be), 1 process"] = _run(tree, "before", args, 1)
        runs["now, member by member (reference)"] = _run(ROOT, "reference", args, 1)
        runs["now, side by side, 1 worker"] = _run(ROOT, "now", args, 1)
        runs[f"now, side by side, {args.workers} workers"] = _run(ROOT, "now", args,
                                                                  args.workers)
    base_key = next(iter(runs))
    _, base = _per_generation(runs[base_key])
    base_total = runs[base_key]["total"]
    print(f"\n{'run':40s} {'gen 0 [s]':>9s} {'per gen [s]':>11s} {'ratio':>6s} "
          f"{'fit [s]':>8s} {'ratio':>6s}  load before / after")
    for name, res in runs.items():
        g0, per = _per_generation(res)
        la = " ".join(f"{v:.2f}" for v in res["load"])
        print(f"{name:40s} {g0:9.2f} {per:11.2f} {base / per:5.2f}x {res['total']:8.1f} "
              f"{base_total / res['total']:5.2f}x  {res['load_before'][5:]} / {la}")
    print(f"(per gen: mean GA generation after the initial population; fit: the whole fit, GA + "
          f"polish + standard errors; ratios: '{base_key}' / this run)")
    names = list(runs)
    ref = runs["now, member by member (reference)"]
    print("\nfitted values (best GA member):")
    params = list(ref["parameters"])
    print("  " + "  ".join(f"{p:>28s}" for p in params) + f"  {'cost':>12s}")
    for name in names:
        values = runs[name]["parameters"]
        keyed = [values.get(p, values.get(p.replace("_N_per_m3", "_N_m3"), float("nan")))
                 for p in params]
        print("  " + "  ".join(f"{v:28.10g}" for v in keyed) + f"  {runs[name]['cost']:12.8g}"
              + f"   {name}")
    now = [runs[n] for n in names if n.startswith("now")]
    identical = all(r["parameters"] == ref["parameters"] and r["cost"] == ref["cost"]
                    for r in now)
    print(f"\nreference, 1 worker and {args.workers} workers identical (bit for bit): {identical}")
    if not args.no_before:
        b = runs[base_key]["parameters"]
        words, worst = [], 0.0
        for p in params:
            x, y = ref["parameters"][p], b.get(p, b.get(p.replace("_N_per_m3", "_N_m3"), 0.0))
            if max(abs(x), abs(y)) < 1e-9:  # a slip force at its bound 0 in both
                words.append(f"{p} 0 in both (at its bound)")
            else:
                rel = abs(x - y) / max(abs(x), abs(y))
                worst = max(worst, rel)
                words.append(f"{p} {rel:.1e}")
        cb, cn = runs[base_key]["cost"], ref["cost"]
        print("before vs now, relative difference: " + ", ".join(words)
              + f"; cost {abs(cb - cn) / abs(cn):.1e} (before: tanh friction law, now exact)")
        print(f"before and now agree within 1e-4 relative: {worst < 1e-4}")
    if not identical:
        sys.exit(1)


if __name__ == "__main__":
    main()
