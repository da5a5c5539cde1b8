"""Run the diagnosis on the ladder suite (tests/diagnosis/ladder_suite.py, issue 10).

Usage::

    python benchmarks/ladder_diagnosis.py [--cache DIR] [--json OUT.json] [--shard K/N]
                                          [--workers N] [--suite NAME] [NAME-FILTER ...]

Prints, per campaign: kind, the hidden effects, the effects the report names, whether
that is correct, false alarms, the fit error before -> after, the unexplained regions
and seconds (wall, and the CPU seconds of this process and its worker processes
together: the wall time of an otherwise idle single core); then accuracy per kind, false
alarms and the slowest campaign.  The populations are solved by ``--workers`` processes
(default: as ``sbcore diagnose``, one per core, at most 4).  The
recordings of the time-integrated (nonlinear) truths take a minute or two each to
simulate: ``--cache`` keeps them between runs.  ``--json`` writes every row.
``--suite ladder_holdout`` runs the held-out multi-effect suite
(tests/diagnosis/ladder_holdout.py, not tuned on) instead of the tuning suite.
"""

from __future__ import annotations

import json
import sys
import time
from collections import defaultdict
from dataclasses import asdict
from pathlib import Path

import diagnosis_suites


def _tree_cpu_s() -> float:
    """CPU seconds of this process and its children (the worker pool) so far."""
    import psutil

    me = psutil.Process()
    total = 0.0
    for p in [me, *me.children(recursive=True)]:
        try:
            t = p.cpu_times()
        except psutil.Error:  # a process that ended meanwhile
            continue
        total += t.user + t.system
    return total


def main(argv: list[str]) -> int:
    from sbcore.diagnosis import diagnose
    from sbcore.fitting.nonlinear import set_population_workers

    args = list(argv)
    cache, out, shard, workers, suite_name = None, None, (0, 1), None, "ladder_suite"
    while args and args[0].startswith("--"):
        opt, val, args = args[0], args[1], args[2:]
        if opt == "--workers":
            workers = int(val)
        elif opt == "--cache":
            cache = Path(val)
        elif opt == "--json":
            out = Path(val)
        elif opt == "--suite":
            suite_name = val
        elif opt == "--shard":
            k, n = val.split("/")
            shard = (int(k), int(n))
    set_population_workers(workers)  # as the command line does
    suite = diagnosis_suites.suite(suite_name)
    cases = [c for c in suite.CASES if not args or any(a in c.name for a in args)]
    cases = cases[shard[0]::shard[1]]
    rows = []
    print(f"{'campaign':40s} {'kind':15s} ok  {'named':44s} fa {'err before->after':>17s} "
          f"{'sim s':>6s} {'diag s':>6s} {'cpu s':>6s}", flush=True)
    for case in cases:
        t0 = time.perf_counter()
        recs = case.recordings(cache)
        t_sim = time.perf_counter() - t0
        t0, c0 = time.perf_counter(), _tree_cpu_s()
        d = diagnose(case.model, recs, seed=1)
        dt, cpu = time.perf_counter() - t0, _tree_cpu_s() - c0
        report = d.to_dict()
        s = suite.score(case, report)
        regions = [f"{r['channel']}@{r['f_low_hz']:.1f}-{r['f_high_hz']:.1f}Hz"
                   for r in report.get("unexplained", [])]
        print(f"{case.name:40s} {case.kind:15s} {'yes' if s.correct else 'NO '} "
              f"{','.join(s.named) or '(' + s.verdict + ')':44s} {s.false_alarms:2d} "
              f"{s.error_before:8.3f}->{s.error_after:7.3f} {t_sim:6.1f} {dt:6.1f} {cpu:6.1f}"
              + (f"  unexplained: {' '.join(regions)}" if regions else ""), flush=True)
        row = asdict(s)
        row.update(name=case.name, kind=case.kind, expected=list(case.expect.effects),
                   seconds=dt, cpu_seconds=cpu, format=report["format"], regions=regions,
                   explanation=report.get("explanation", ""))
        rows.append(row)
    by_kind: dict[str, list[dict]] = defaultdict(list)
    for r in rows:
        by_kind[r["kind"]].append(r)
    print("\nper kind: correct / campaigns, false alarms, median error before -> after")
    for kind, rs in by_kind.items():
        import numpy as np

        print(f"  {kind:16s} {sum(r['correct'] for r in rs):2d}/{len(rs):2d}  "
              f"fa {sum(r['false_alarms'] for r in rs):2d}  "
              f"{np.median([r['error_before'] for r in rs]):.3f} -> "
              f"{np.median([r['error_after'] for r in rs]):.3f}")
    if rows:
        slow = max(rows, key=lambda r: r["seconds"])
        busy = max(rows, key=lambda r: r["cpu_seconds"])
        print(f"  all              {sum(r['correct'] for r in rows):2d}/{len(rows):2d}  "
              f"fa {sum(r['false_alarms'] for r in rows):2d}; slowest {slow['name']} "
              f"{slow['seconds']:.1f} s wall; most CPU {busy['name']} "
              f"{busy['cpu_seconds']:.1f} s")
    if out is not None:
        from sbcore.atomic import write_text_atomic

        write_text_atomic(str(out), json.dumps(rows, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
