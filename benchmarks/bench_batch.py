"""Batch and study speed on Dask.

Usage::

    python benchmarks/bench_batch.py [--diagnoses 12] [--samples 10000]

1. A batch of 12 diagnoses of the sample campaign (pairs of cam recordings, seeds 1…12,
   the command's default options) on a LocalCluster of 1 and of 2 worker processes, against
   the straightforward reference: the same 12 ``sbcore diagnose`` calls one after another in
   this process.  Cluster start-up is timed separately from the batch.
2. A 10 000-sample tolerance study of the sample damper (mass and bending stiffness varied)
   on 2 workers, against a straightforward per-sample loop (``with_parameters`` +
   ``frequency_response`` + ``natural_frequencies``) timed on a subset and scaled.

Wall times depend on what else the machine runs: the load average is printed beside them.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import itertools
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

SAMPLE = Path(__file__).resolve().parents[1] / "sample_data"


def _load() -> str:
    return " ".join(f"{x:.1f}" for x in os.getloadavg())


def _manifest(folder: Path, n: int) -> Path:
    cams = sorted(SAMPLE.glob("cam_*.csv"))
    pairs = list(itertools.combinations(cams, 2))
    lines = ["job,kind,model,recordings,options"]
    for k in range(n):
        a, b = pairs[k % len(pairs)]
        lines.append(f'd{k:02d},diagnose,{SAMPLE / "sample_half_model.json"},{a};{b},'
                     f'"{{""seed"": {k + 1}}}"')
    path = folder / "manifest.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


def bench_batch(n: int) -> None:
    from distributed import Client, LocalCluster

    from sbcore.batch import load_manifest, run_batch
    from sbcore.cli import main

    tmp = Path(tempfile.mkdtemp(prefix="bench_batch_"))
    try:
        manifest = load_manifest(_manifest(tmp, n))
        t0 = time.perf_counter()
        for job in manifest.jobs:
            with contextlib.redirect_stdout(io.StringIO()):
                main(["diagnose", str(job.model), *job.recordings, "--report",
                      str(tmp / f"{job.name}.json"), "--seed", str(job.options["seed"]),
                      "--quiet"])
        serial = time.perf_counter() - t0
        print(f"{n} diagnoses one after another in-process: {serial:7.1f} s   (load {_load()})")
        times = {}
        for workers in (1, 2):
            t0 = time.perf_counter()
            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                              dashboard_address=":0", silence_logs=40) as cluster, \
                    Client(cluster):
                start = time.perf_counter() - t0
                t1 = time.perf_counter()
                result = run_batch(manifest, tmp / f"out{workers}",
                                   scheduler=cluster.scheduler_address, resume=False)
                times[workers] = time.perf_counter() - t1
            ok = result.count("ok")
            print(f"batch on {workers} worker(s): {times[workers]:7.1f} s  ({ok}/{n} ok; cluster "
                  f"start {start:.1f} s; {serial / times[workers]:.2f}x the serial loop)   "
                  f"(load {_load()})")
        print(f"scaling 1 -> 2 workers: {times[1] / times[2]:.2f}x "
              f"(parallel efficiency {times[1] / times[2] / 2:.0%})")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def bench_study(samples: int) -> None:
    from distributed import LocalCluster

    from sbcore.batch.distributions import parse_variation
    from sbcore.batch.study import StudySettings, run_study
    from sbcore.modelfile import load_damper
    from sbcore.parameters import with_parameters
    from sbcore.response import frequency_response, natural_frequencies

    damper = load_damper(SAMPLE / "sample_damper.json")
    variations = [parse_variation("large.mass_kg=normal(0.80,0.01)"),
                  parse_variation("large.bending_stiffness_Nm2=uniform(1.7,2.1)")]
    settings = StudySettings(samples, seed=1)
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=":0", silence_logs=40) as cluster:
            t0 = time.perf_counter()
            result = run_study(damper, variations, settings,
                               scheduler=cluster.scheduler_address)
            study = time.perf_counter() - t0
        print(f"tolerance study, {samples} samples x {settings.frequency_hz.size} frequencies, "
              f"{workers} worker(s): {study:6.1f} s ({1e3 * study / samples:.2f} ms/sample)   "
              f"(load {_load()})")
    subset = 200
    t0 = time.perf_counter()
    for row in result.values[:subset]:
        d = with_parameters(damper, dict(zip(result.names, row, strict=True)))
        r = frequency_response(d, settings.frequency_hz)
        natural_frequencies(d)
        np.abs(r.acceleration["acc2"]).max()
    loop = (time.perf_counter() - t0) / subset * samples
    print(f"per-sample loop (timed on {subset}, scaled to {samples}): {loop:6.1f} s; the study "
          f"is {loop / study:.2f}x faster   (load {_load()})")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--diagnoses", type=int, default=12)
    parser.add_argument("--samples", type=int, default=10_000)
    args = parser.parse_args()
    print(f"cores: {os.cpu_count()}")
    if args.diagnoses:
        bench_batch(args.diagnoses)
    if args.samples:
        bench_study(args.samples)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
