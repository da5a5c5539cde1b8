"""Time one diagnosis per campaign of the synthetic suite (tests/diagnosis/suite.py).

Usage::

    python benchmarks/bench_diagnosis.py [NAME-FILTER ...]

Prints, per campaign, the number of recordings and points, the verdict, the expected
verdict, the time of each stage and the total wall time of :func:`sbcore.diagnose`
(the recordings are simulated beforehand and not timed).
"""

from __future__ import annotations

import sys
import time

import diagnosis_suites


def main(argv: list[str]) -> int:
    from sbcore.diagnosis import diagnose

    CASES = diagnosis_suites.suite("suite").CASES  # noqa: N806

    print(f"{'campaign':32s} {'recs':>4s} {'points':>6s} {'verdict':20s} {'ok':3s} "
          f"{'err_before':>10s} {'err_after':>9s} {'chi2_before':>11s} {'chi2_after':>10s} "
          f"{'recovered/true':>16s} {'baseline_s':>10s} {'cands_s':>7s} {'total_s':>7s}")
    worst = 0.0
    for case in CASES:
        if argv and not any(a in case.name for a in argv):
            continue
        recs = case.recordings()
        t0 = time.perf_counter()
        d = diagnose(case.model, recs, seed=1)
        total = time.perf_counter() - t0
        worst = max(worst, total)
        points = sum(r.frequency_hz.size for r in recs)
        after = d.best.error if d.best else d.baseline_error
        chi2_after = d.best.fit.reduced_chi2 if d.best else d.baseline.reduced_chi2
        recovered = "-"
        if d.best is not None and case.recover:
            key, truth = case.recover[0]
            value = d.best.fit.values[d.best.hypothesis.report_keys[key]]
            recovered = f"{value / truth:.3f}"
        print(f"{case.name:32s} {len(recs):4d} {points:6d} {d.verdict:20s} "
              f"{'yes' if d.verdict == case.expected else 'NO':3s} "
              f"{100 * d.baseline_error:9.1f}% {100 * after:8.1f}% "
              f"{d.baseline.reduced_chi2:11.2f} {chi2_after:10.2f} {recovered:>16s} "
              f"{d.timings_s.get('baseline', 0.0):10.2f} {d.timings_s.get('candidates', 0.0):7.2f} "
              f"{total:7.2f}", flush=True)
    print(f"slowest campaign: {worst:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
