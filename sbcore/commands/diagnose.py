"""``sbcore diagnose MODEL.json DATA [...] --report REPORT.json [--curves CURVES.csv]
[--seed N]``: locate where the model and the recordings disagree and what is missing.

DATA is any recording the GUI opens (stepped-sine CSV, UFF, time-history CSV file or
folder, TDMS), through :func:`sbcore.recordings.load_recording`.

Bad input (model, recordings, seed) raises :class:`~sbcore.errors.InputError`, which the
command line turns into exit 2.  Progress goes to stderr.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``diagnose`` subcommand."""
    p = subparsers.add_parser(
        "diagnose", help="find the physics the model leaves out of the recordings",
        description="Fit the model to all recordings, locate where they disagree, try the "
                    "physics the model leaves out (friction, cubic stiffness, damping law, "
                    "sensor mass, clamp compliance, missing arm) and report.")
    p.add_argument("model", metavar="MODEL.json", help="damper model (sbcore-damper/1)")
    p.add_argument("data", nargs="+", metavar="DATA",
                   help="recordings: stepped-sine CSV, UFF, or time histories (CSV file, "
                        "folder, TDMS)")
    p.add_argument("--report", required=True, metavar="REPORT.json", help="report to write")
    p.add_argument("--curves", metavar="CURVES.csv", help="data/baseline/best curves to write")
    p.add_argument("--seed", type=int, default=None, metavar="N", help="random seed")
    p.add_argument("--population", type=int, default=None, metavar="N",
                   help="GA population of each fit (default 20)")
    p.add_argument("--generations", type=int, default=None, metavar="N",
                   help="GA generations of each fit (default 15)")
    p.add_argument("--linear-only", action="store_true",
                   help="do not try the harmonic-balance effects (friction, cubic stiffness)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes that solve a harmonic-balance population in parallel "
                        "(default: one per core, at most 4; 1: in this process); the result "
                        "does not depend on it")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run the command with its populations solved by ``--workers`` processes."""
    from ..fitting.nonlinear import using_population_workers

    with using_population_workers(getattr(args, "workers", None)):
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    """Load, diagnose, write; print the verdict and the explanation."""
    from dataclasses import replace

    from ..diagnosis import Diagnosis, DiagnosisOptions, diagnose_iter
    from ..errors import InputError
    from ..modelfile import load_damper
    from ..recordings import load_recording

    if args.seed is not None and args.seed < 0:
        raise InputError(f"--seed must be a non-negative integer, got {args.seed}")
    options = DiagnosisOptions()
    if getattr(args, "population", None) is not None:
        if args.population < 4:
            raise InputError("--population must be at least 4")
        options = replace(options, population=args.population)
    if getattr(args, "generations", None) is not None:
        if args.generations < 0:
            raise InputError("--generations must be >= 0")
        options = replace(options, generations=args.generations)
    if getattr(args, "linear_only", False):
        options = replace(options, nonlinear=False)
    from ._checks import check_counts, check_outputs

    check_counts(population=getattr(args, "population", None),
                 generations=getattr(args, "generations", None),
                 workers=getattr(args, "workers", None))
    check_outputs({"--report": args.report, "--curves": args.curves})
    damper = load_damper(args.model)
    recordings = [load_recording(Path(f), damper) for f in args.data]
    result = None
    for item in diagnose_iter(damper, recordings, seed=args.seed, options=options):
        if isinstance(item, Diagnosis):
            result = item
        elif not args.quiet:
            print(f"[{100 * item.fraction:3.0f} %] {item.stage}: {item.message}",
                  file=sys.stderr)
    if result is None:
        print("sbcore: diagnosis cancelled", file=sys.stderr)
        return 1
    result.write(args.report, args.curves)
    print(f"verdict: {result.verdict}")
    print(result.explanation)
    return 0
