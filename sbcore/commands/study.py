"""``sbcore study MODEL.json --vary NAME=DIST [...] --samples N [--seed S] --out DIR``: a
tolerance (Monte Carlo) study on Dask — how natural frequencies, peak transmissibility and
dissipated power spread when the model's parameters vary.
"""

from __future__ import annotations

import argparse
import sys

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``study`` subcommand."""
    p = subparsers.add_parser(
        "study", help="tolerance / Monte Carlo study of a model on Dask",
        description="Draw N variants of the model from the given distributions (seeded), "
                    "and report the spread of natural frequencies, peak transmissibility "
                    "and dissipated power: samples.csv, STUDY.json, bands.csv, "
                    "histograms.png, bands.png in DIR. Distributions: normal(mean,sd), "
                    "uniform(lo,hi), triangular(lo,mode,hi), truncnormal(mean,sd,lo,hi), "
                    "lognormal(median,sigma).")
    p.add_argument("model", metavar="MODEL.json", help="damper model (sbcore-damper/1)")
    p.add_argument("--vary", action="append", default=[], required=True, metavar="NAME=DIST",
                   help="a parameter and its distribution, e.g. large.mass_kg=normal(0.80,0.01) "
                        "(repeatable)")
    p.add_argument("--samples", type=int, required=True, metavar="N", help="number of samples")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="random seed")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--velocity", type=float, action="append", default=None, metavar="V",
                   help="clamp velocity amplitude [m/s] at which the dissipated power is "
                        "stated (repeatable; default 0.1)")
    p.add_argument("--f-min", type=float, default=5.0, help="lowest frequency [Hz] (default 5)")
    p.add_argument("--f-max", type=float, default=80.0, help="highest frequency [Hz] (default 80)")
    p.add_argument("--points", type=int, default=601, help="frequencies (default 601)")
    p.add_argument("--modes", type=int, default=4, help="natural frequencies reported (default 4)")
    p.add_argument("--chunk", type=int, default=500, help="samples per Dask task (default 500)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="address of a running Dask scheduler or its scheduler file; default: "
                        "a local cluster")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the local cluster (default: one per core)")
    p.add_argument("--no-plots", action="store_true", help="do not write the PNG pictures")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Parse, run the study, write its files, print the key quantiles."""
    import numpy as np

    from ..batch.distributions import parse_variation
    from ..batch.progress import ProgressBar
    from ..batch.study import StudyResult, StudySettings, study_iter
    from ..batch.study_report import statistics, write_study
    from ..errors import InputError
    from ..modelfile import load_damper
    from ._checks import check_counts, check_output_folder, finite

    check_output_folder(args.out)
    check_counts(samples=args.samples, workers=args.workers, frequency_points=args.points)
    if args.chunk < 1 or args.modes < 1:
        raise InputError("--chunk and --modes must be at least 1")
    finite(args.f_min, "--f-min", positive=True)
    finite(args.f_max, "--f-max", positive=True)
    for v in args.velocity or ():
        finite(v, "--velocity", positive=True)
    variations = [parse_variation(t) for t in args.vary]
    if not (0 < args.f_min < args.f_max) or args.points < 3:
        raise InputError("need 0 < --f-min < --f-max and --points >= 3")
    settings = StudySettings(args.samples, args.seed,
                             np.linspace(args.f_min, args.f_max, args.points),
                             tuple(args.velocity or (0.1,)), args.modes, args.chunk)
    damper = load_damper(args.model)
    bar = None if args.quiet else ProgressBar(sys.stderr)
    result = None
    try:
        for item in study_iter(damper, variations, settings, scheduler=args.scheduler,
                               workers=args.workers):
            if isinstance(item, StudyResult):
                result = item
            elif bar is not None:
                bar.update(item.done, item.total, {}, item.elapsed_s, item.eta_s, "samples")
    finally:
        if bar is not None:
            bar.close()
    assert result is not None
    write_study(result, args.out, pictures=not args.no_plots)
    stats = statistics(result)
    print(f"{settings.samples} samples, seed {result.seed}, {result.elapsed_s:.1f} s; "
          f"files in {args.out}")
    print(f"{'figure':<36} {'nominal':>11} {'q05':>11} {'q50':>11} {'q95':>11}")
    for name, s in stats.items():
        if name in result.names or name.endswith("_hz") and not name[1:-3].isdigit():
            continue
        print(f"{name:<36} {s['nominal']:>11.5g} {s['q05']:>11.5g} {s['q50']:>11.5g} "
              f"{s['q95']:>11.5g}")
    return 0
