"""Run the missing-physics diagnosis on the independent QA suite (tests/diagnosis/qa_suite.py).

Usage::

    python benchmarks/qa_diagnosis.py [--shard K/N] [NAME-FILTER ...]

Prints, per campaign: rig, truth, verdict, the fit error before -> after, the "2x closer"
ratios measured from the CURVES.csv columns (RMS over points and channels of
|baseline - data| / |best - data|, complex from amplitude and phase; raw and beyond the
noise), identified sensor mass / clamp stiffness vs the truth and seconds; then a summary
per effect and rig.
"""

from __future__ import annotations

import csv
import sys
import tempfile
import time
from collections import defaultdict

import diagnosis_suites
import numpy as np


def curve_ratios(curves_csv: str, noise: float) -> tuple[float, float, float, float]:
    """(rms |baseline-data|, rms |best-data|, raw ratio, beyond-noise ratio) from CURVES.csv.

    Residuals relative to |data| (amplitudes differ by orders of magnitude between
    channels); the beyond-noise ratio compares sqrt(rms^2 - noise^2).
    """
    eb, ef = [], []
    with open(curves_csv, newline="") as fh:
        for row in csv.DictReader(fh):
            d = float(row["data_amp"]) * np.exp(1j * np.deg2rad(float(row["data_phase_deg"])))
            b = float(row["baseline_amp"]) * np.exp(1j * np.deg2rad(float(row["baseline_phase_deg"])))
            f = float(row["best_amp"]) * np.exp(1j * np.deg2rad(float(row["best_phase_deg"])))
            eb.append(abs(b - d) / abs(d))
            ef.append(abs(f - d) / abs(d))
    rb = float(np.sqrt(np.mean(np.square(eb))))
    rf = float(np.sqrt(np.mean(np.square(ef))))
    xb = np.sqrt(max(rb**2 - noise**2, 0.0))
    xf = np.sqrt(max(rf**2 - noise**2, 0.0))
    # capped at 100 (the best model is then within the noise)
    return rb, rf, rb / max(rf, 1e-12), float(min(xb / max(xf, 1e-12), 100.0))


def main(argv: list[str]) -> int:
    from sbcore.diagnosis import diagnose

    shard = (0, 1)
    args = list(argv)
    if args and args[0] == "--shard":
        k, n = args[1].split("/")
        shard, args = (int(k), int(n)), args[2:]
    cases = [c for c in diagnosis_suites.suite("qa_suite").QA_CASES if not args or any(a in c.name for a in args)]
    cases = cases[shard[0]::shard[1]]
    print(f"{'campaign':36s} {'rig':6s} {'truth':19s} {'verdict':19s} ok  "
          f"{'err before->after':>17s} {'raw x':>6s} {'excess x':>8s} {'chi2 b->a':>13s} "
          f"{'recov/true':>10s} {'s':>5s}", flush=True)
    rows = []
    tmp = tempfile.mkdtemp()
    for case in cases:
        recs = case.recordings()
        t0 = time.perf_counter()
        d = diagnose(case.model, recs, seed=1)
        dt = time.perf_counter() - t0
        path = f"{tmp}/{case.name}.csv"
        d.write(f"{tmp}/{case.name}.json", path)
        # the transmissibility carries the magnitude noise of the sensor and of the
        # reference accelerometer, the phase noise of the sensor
        noise = np.sqrt(2 * case.noise.magnitude_rel**2 + np.deg2rad(case.noise.phase_deg)**2)
        rb, rf, raw, exc = curve_ratios(path, float(noise))
        after = d.final.reduced_chi2 if d.final is not None else d.baseline.reduced_chi2
        rec = "-"
        rec_ok = True
        if d.best is not None and case.recover and d.verdict == case.expected:
            key, truth = case.recover[0]
            value = d.best.fit.values[d.best.hypothesis.report_keys[key]]
            rec = f"{value / truth:.3f}"
            rec_ok = abs(value - truth) <= 0.35 * truth
        # the ladder (issue 10): the hidden effect alone, nothing extra
        extra = [e for e in d.effects if e != case.expected] + \
            ([case.expected] * (d.effects.count(case.expected) - 1) if case.expected in
             d.effects else [])
        ok = d.verdict == case.expected and not extra
        rows.append((case, d.verdict, ok, raw, exc, rec_ok, dt))
        print(f"{case.name:36s} {case.rig:6s} {case.expected:19s} {d.verdict:19s} "
              f"{'yes' if ok else 'NO ':3s} {100 * d.baseline_error:6.1f}->{100 * rf:5.1f} %  "
              f"{raw:6.2f} {exc:8.2f} {d.baseline.reduced_chi2:6.2f}->{after:5.2f} "
              f"{rec:>10s} {dt:5.1f}" + (f"  extra: {','.join(extra)}" if extra else ""),
              flush=True)
    by = defaultdict(list)
    for case, _, ok, *_ in rows:
        by[(case.expected, case.rig)].append(ok)
    print("\nper effect and rig (right / campaigns):")
    for (eff, rig), oks in sorted(by.items()):
        print(f"  {eff:20s} {rig:6s} {sum(oks)}/{len(oks)}")
    n_ok = sum(r[2] for r in rows)
    nulls = [r for r in rows if r[0].expected == "none"]
    eff = [r for r in rows if r[0].expected != "none" and r[2]]
    print(f"verdicts right: {n_ok}/{len(rows)}; null false alarms: "
          f"{sum(not r[2] for r in nulls)}/{len(nulls)}; "
          f"'2x closer' raw (right verdicts): min {min((r[3] for r in eff), default=0):.2f}, "
          f"beyond noise min {min((r[4] for r in eff), default=0):.2f}; "
          f"recovery within 35 %: {sum(r[5] for r in rows)}/{len(rows)}; "
          f"slowest {max((r[6] for r in rows), default=0):.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
