"""``sbcore span MODEL.json CONDUCTOR.json --out SPAN.csv [--report SPAN.pdf] [--positions a:b:step]``.

The damper model on the conductor span of CONDUCTOR.json (``sbcore-conductor/1``): per
frequency the wind speed, Y/D without and with the damper(s), the damper power, Y_b, the clamp
strain and the margin to the limit.  ``--positions`` also sweeps the damper distance and writes
the worst strain per distance to ``<SPAN>_positions.csv``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..modelfile import load_damper

__all__ = ["register", "run", "parse_positions"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "span",
        help="the damper on a conductor span: energy balance, clamp strain, margin",
        description="Solve the energy balance of aeolian vibration on the span of CONDUCTOR "
        "without and with the damper MODEL and write one row per frequency to SPAN.csv.",
    )
    p.add_argument("model", help="damper model, sbcore-damper/1 JSON (nonlinear elements allowed)")
    p.add_argument("conductor", help="conductor and span, sbcore-conductor/1 JSON")
    p.add_argument("--out", required=True, help="SPAN.csv, one row per frequency")
    p.add_argument("--report", help="also write a PDF report")
    p.add_argument("--positions", metavar="A:B:STEP",
                   help="sweep the damper distance from A to B m in steps of STEP; writes "
                   "<out>_positions.csv")
    p.add_argument("--harmonics", type=int, default=1,
                   help="harmonics of a nonlinear damper's balance (default 1)")
    p.set_defaults(run=run)


def parse_positions(text: str) -> np.ndarray:
    """``a:b:step`` -> distances a..b inclusive [m]."""
    from ..span import sweep_positions

    parts = text.split(":")
    try:
        a, b, step = (float(x) for x in parts)
    except ValueError:
        raise InputError(f"--positions must be A:B:STEP in metres, got {text!r}") from None
    if not (np.isfinite([a, b, step]).all() and 0 < a <= b and step > 0):
        raise InputError(f"--positions needs 0 < A <= B and STEP > 0, got {text!r}")
    if (b - a) / step > 10_000:
        raise InputError(f"--positions gives more than 10000 distances: {text!r}")
    return sweep_positions(a, b, step)


def _write(path: Path, writer: Callable[[], None]) -> None:
    """Run ``writer``; a failure to write becomes an InputError naming ``path``."""
    try:
        writer()
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror or exc}", file=path) from None


def run(args: argparse.Namespace) -> int:
    from ..span import load_span, position_sweep, solve_span
    from ..span.tables import write_span_table, write_sweep_table
    from ._checks import check_outputs

    check_outputs({"--out": args.out, "--report": args.report})
    if args.harmonics < 1:
        raise InputError("--harmonics must be at least 1")
    positions = parse_positions(args.positions) if args.positions else None
    damper = load_damper(args.model)
    case = load_span(args.conductor)
    if positions is not None and positions[-1] >= case.span_m / 2:
        raise InputError(f"--positions must stay below half the span ({case.span_m / 2:g} m)")
    if not case.damper_positions_m:
        print("sbcore span: the conductor file lists no damper_positions_m; only the bare span "
              "is solved", file=sys.stderr)
    result = solve_span(case, damper, harmonics=args.harmonics)
    sweep = None
    if positions is not None:
        sweep = position_sweep(case, damper, positions, harmonics=args.harmonics)
    out = Path(args.out)
    _write(out, lambda: write_span_table(result, out))
    if sweep is not None:
        sweep_path = out.with_name(out.stem + "_positions.csv")
        _write(sweep_path, lambda: write_sweep_table(sweep, sweep_path, case.limit.strain_pkpk_microstrain))
    if args.report:
        from ..span.report import write_span_report

        _write(Path(args.report), lambda: write_span_report(result, args.report, damper_name=damper.name,
                                                            sweep=sweep))
    worst = np.nanmax(result.strain_pkpk) if result.balanced.any() else float("nan")
    bare = np.nanmax(result.strain_pkpk_bare) if result.balanced_bare.any() else float("nan")
    print(f"{case.name or args.conductor}: worst clamp strain {worst:.4g} µε peak-to-peak with "
          f"the damper (bare {bare:.4g}); no balance at {int((~result.balanced).sum())} of "
          f"{len(result.frequency_hz)} frequencies", file=sys.stderr)
    for e in result.exceedances():
        print(f"  limit exceeded {e.f_low_hz:g}-{e.f_high_hz:g} Hz (up to {e.worst_strain_pkpk_microstrain:.4g} µε)",
              file=sys.stderr)
    if not result.converged.all():
        print(f"  nonlinear iteration not converged at {int((~result.converged).sum())} frequencies",
              file=sys.stderr)
    if sweep is not None:
        print(f"  best damper distance {sweep.best_position_m:g} m", file=sys.stderr)
    return 0
