"""``sbcore fit MODEL.json DATA [DATA ...] --out RESULT.json [--free NAME=LO:HI ...]
[--seed N]``: identify model parameters (genetic algorithm, then least-squares polish).

DATA is any recording the GUI opens: a stepped-sine CSV, a UFF file, or time histories
(a CSV file, a folder of them, a TDMS file), through :func:`sbcore.recordings.load_recording`.
The residual weights are each channel's noise estimated from the recordings, as in
``sbcore diagnose`` (``--noise`` fixes them instead).

Extra options: per-recording parameters, fixed and tied parameters, the objective, a
parameter table per recording (the paper's Table 1 form) and the per-eccentricity
workflow with its curves against base displacement.  Progress goes to stderr.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InputError

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``fit`` subcommand."""
    p = subparsers.add_parser(
        "fit", help="identify model parameters from recordings",
        description="Fit model parameters to stepped-sine recordings (genetic algorithm, "
                    "then local least-squares polish). Default free set: every cable's "
                    "bending stiffness and damping coefficient.")
    p.add_argument("model", metavar="MODEL.json", help="damper model (sbcore-damper/1)")
    p.add_argument("data", nargs="+", metavar="DATA",
                   help="recording(s): stepped-sine CSV, UFF, or time histories (CSV file, "
                        "folder, TDMS)")
    p.add_argument("--out", required=True, metavar="RESULT.json", help="result (sbcore-fit/1)")
    p.add_argument("--free", action="append", default=[], metavar="NAME=LO:HI",
                   help="free parameter with bounds (repeatable; NAME alone: default bounds); "
                        "replaces the default free set")
    p.add_argument("--seed", type=int, default=None, metavar="N", help="random seed")
    p.add_argument("--per-recording", action="append", default=[], metavar="NAME",
                   help="fit this free parameter once per recording (repeatable)")
    p.add_argument("--fix", action="append", default=[], metavar="NAME=VALUE",
                   help="hold a parameter at a value (repeatable)")
    p.add_argument("--tie", action="append", default=[], metavar="NAME=OTHER",
                   help="hold a parameter equal to another (repeatable)")
    p.add_argument("--objective", choices=("log", "paper"), default="log",
                   help="log: weighted log-magnitude + phase least squares (default); "
                        "paper: mean absolute transmissibility error around resonance")
    p.add_argument("--nonlinear", action="store_true",
                   help="use the harmonic-balance model (describing function); nonlinear "
                        "parameters <arm>.cubic_k3_N_per_m3, <arm>.friction_slip_force_N, "
                        "<arm>.strand_slip_fraction, <arm>.strand_slip_curvature_per_m; without "
                        "any in --free, every arm's cubic_k3_N_per_m3 and friction_slip_force_N "
                        "are added")
    p.add_argument("--no-force", action="store_true", help="ignore recorded force channels")
    p.add_argument("--noise", metavar="REL:DEG",
                   help="fixed residual weights: relative magnitude and phase [deg] noise "
                        "of every channel (default: estimated from the recordings)")
    p.add_argument("--band", metavar="LO:HI", help="fit only steps in this frequency band [Hz]")
    p.add_argument("--population", type=int, default=None, help="GA population size")
    p.add_argument("--generations", type=int, default=None, help="maximum GA generations")
    p.add_argument("--table", metavar="TABLE.csv",
                   help="write a per-recording parameter table (paper Table 1 form)")
    p.add_argument("--per-eccentricity", action="store_true",
                   help="fit each cam eccentricity separately (paper workflow); with "
                        "--table writes Table 1 and with --curves the Fig. 7 curves")
    p.add_argument("--curves", metavar="CURVES.csv",
                   help="with --per-eccentricity: parameters against base displacement")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes that solve a harmonic-balance population in parallel "
                        "(default: one per core, at most 4; 1: in this process); the result "
                        "does not depend on it")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(run=run)


def _pairs(items: list[str], option: str) -> dict[str, str]:
    out = {}
    for text in items:
        name, sep, value = text.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise InputError(f"{option} {text!r}: expected NAME=VALUE")
        out[name.strip()] = value.strip()
    return out


def _band(text: str | None) -> tuple[float, float] | None:
    if text is None:
        return None
    lo, sep, hi = text.partition(":")
    try:
        band = (float(lo), float(hi))
    except ValueError:
        band = None
    if not sep or band is None or not band[0] < band[1]:
        raise InputError(f"--band {text!r}: expected LO:HI with LO < HI [Hz]")
    return band


def _noise(text: str | None) -> object:
    from ..fitting import NoiseModel

    if text is None:
        return None
    rel, sep, deg = text.partition(":")
    try:
        if sep:
            return NoiseModel(float(rel), float(deg))
    except ValueError:
        pass
    raise InputError(f"--noise {text!r}: expected REL:DEG with positive numbers, e.g. 0.02:1")


def run(args: argparse.Namespace) -> int:
    """Run the command with its populations solved by ``--workers`` processes."""
    from ..fitting.nonlinear import using_population_workers

    with using_population_workers(getattr(args, "workers", None)):
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from ..fitting import FitOptions, FitParameter, FitProgress, Fitter, parse_free_option
    from ..fitting.workflow import paper_table, result_table, write_curves_csv
    from ..modelfile import load_damper
    from ..recordings import load_recording
    from ._checks import check_bounds, check_counts, check_outputs, check_values

    check_outputs({"--out": args.out, "--table": args.table, "--curves": args.curves})
    check_counts(population=args.population, generations=args.generations,
                 workers=args.workers)
    damper = load_damper(args.model)
    recordings = [load_recording(Path(f), damper) for f in args.data]
    free = [parse_free_option(t) for t in args.free] or None
    if args.nonlinear:
        from ..fitting.nonlinear import default_nonlinear_free
        from ..fitting.spec import is_nonlinear_name
        from ..parameters import default_free_parameters

        base = free if free is not None else [FitParameter(n)
                                              for n in default_free_parameters(damper)]
        if not any(is_nonlinear_name(damper, p.name) for p in base):
            base = base + default_nonlinear_free(damper)
        free = base
    fixed = {}
    for name, value in _pairs(args.fix, "--fix").items():
        try:
            fixed[name] = float(value)
        except ValueError:
            raise InputError(f"--fix {name}={value}: value must be a number") from None
    check_values(damper, fixed, "--fix")
    check_bounds(damper, [(p.name, p.lower, p.upper) for p in free or ()])
    tied = _pairs(args.tie, "--tie")
    if args.population is not None and args.population < 4:
        raise InputError("--population must be at least 4")
    if args.generations is not None and args.generations < 0:
        raise InputError("--generations must be >= 0")
    if args.curves and not args.per_eccentricity:
        raise InputError("--curves needs --per-eccentricity")
    options = FitOptions()
    if args.population is not None or args.generations is not None:
        from dataclasses import replace

        options = replace(options, population=args.population,
                          generations=args.generations if args.generations is not None
                          else options.generations)
    kwargs = dict(per_recording=tuple(args.per_recording), fixed=fixed, tied=tied,
                  objective=args.objective,
                  model="harmonic_balance" if args.nonlinear else "linear",
                  use_force=not args.no_force, frequency_range_hz=_band(args.band),
                  noise=_noise(args.noise), options=options)

    def show(p: FitProgress) -> None:
        if args.quiet:
            return
        values = " ".join(f"{k}={v:.5g}" for k, v in p.best_parameters.items())
        print(f"fit: {p.stage:6s} gen {p.generation:3d}  cost {p.best_cost:.6g}  "
              f"evals {p.evaluations:6d}  {values}", file=sys.stderr)

    job = Fitter(damper, recordings, free, seed=args.seed, **kwargs)  # type: ignore[arg-type]
    for progress in job:
        show(progress)
    result = job.result
    result.to_json(args.out)
    if not args.quiet:
        print(f"fit: wrote {args.out} (cost {result.cost:.6g}, {result.evaluations} "
              f"evaluations, {result.time_s:.2f} s, seed {result.seed})", file=sys.stderr)
    for warning in result.warnings:
        print(f"fit: warning: {warning}", file=sys.stderr)
    if args.per_eccentricity:
        if not args.quiet:
            print("fit: fitting each eccentricity separately", file=sys.stderr)
        kw = {k: v for k, v in kwargs.items() if k not in ("per_recording", "model")}
        table = paper_table(damper, recordings, free, seed=result.seed,
                            nonlinear=args.nonlinear, **kw)  # type: ignore[arg-type]
        if args.table:
            table.to_csv(args.table)
        if args.curves:
            write_curves_csv(table.curves(), args.curves)
    elif args.table:
        result_table(result, recordings).to_csv(args.table)
    return 0
