"""``sbcore batch MANIFEST.(csv|json) --out DIR [--scheduler ADDRESS] [--workers N]``: run
many fits, diagnoses and responses on Dask (``spec/formats.md`` section 5).

Exit 0 when the batch ran, even if jobs failed (the summary says which and why); 2 for a
malformed manifest (row and column named).  Progress (a bar with counts and ETA) on stderr.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``batch`` subcommand."""
    p = subparsers.add_parser(
        "batch", help="run a manifest of fit / diagnose / response jobs on Dask",
        description="Run every job of a manifest (CSV: job,kind,model,recordings,options) on "
                    "dask.distributed: a local cluster by default, any scheduler with "
                    "--scheduler. Per job its outputs in DIR/<job>/, one summary in "
                    "DIR/summary.csv and DIR/summary.parquet. Jobs whose inputs and options "
                    "are unchanged since they last succeeded are skipped.")
    p.add_argument("manifest", metavar="MANIFEST", help="batch manifest (.csv or .json)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="address of a running Dask scheduler (tcp://host:8786) or its "
                        "scheduler file (JSON); default: a local cluster")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the local cluster (default: one per core)")
    p.add_argument("--rerun", action="store_true",
                   help="run every job again, even those whose inputs are unchanged")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Load the manifest, run it, print one line per failed job and the counts."""
    from ..batch import BatchResult, batch_iter, load_manifest
    from ..batch.progress import ProgressBar
    from ._checks import check_counts, check_output_folder

    check_output_folder(args.out)
    check_counts(workers=args.workers)
    manifest = load_manifest(args.manifest)
    bar = None if args.quiet else ProgressBar(sys.stderr)
    result = None
    try:
        for item in batch_iter(manifest, args.out, scheduler=args.scheduler,
                               workers=args.workers, resume=not args.rerun):
            if isinstance(item, BatchResult):
                result = item
            elif bar is not None:
                note = "" if item.outcome is None else f"{item.outcome.job}: {item.outcome.status}"
                bar.update(item.done, item.total, {"ok": item.ok, "failed": item.failed,
                                                   "skipped": item.skipped,
                                                   "running": len(item.running)},
                           item.elapsed_s, item.eta_s, note)
    finally:
        if bar is not None:
            bar.close()
    assert result is not None
    for o in result.outcomes:
        if o.status == "failed":
            print(f"{o.job}: failed: {o.message}")
    print(f"{len(result.outcomes)} jobs: {result.count('ok')} ok, {result.count('failed')} "
          f"failed, {result.count('skipped')} skipped in {result.elapsed_s:.1f} s; summary "
          f"{result.summary_csv}")
    return 0
