"""``sbcore characteristic SHAKER.csv [--declared f1,f2,... --tolerance PCT] [--min-power CSV]
[--model MODEL.json] --report OUT.pdf --table OUT.csv``: the damper characteristic test of
IEC 61897 / IEEE 664 (impedance, dissipated power, resonance frequencies against the declared
ones, power against a specified minimum), a pass/fail table and a PDF report.

Exit 0 when the evaluation ran (the verdict, PASS or FAIL, is printed and in the report),
2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TextIO

from ..characteristic import (
    DEFAULT_TOLERANCE_PERCENT,
    DEFAULT_VELOCITY_TOLERANCE_PERCENT,
    evaluate_characteristic,
    load_minimum_power,
    parse_declared,
)
from ..characteristic_report import input_file, write_checks_csv, write_report_pdf, write_table_csv
from ..errors import InputError
from ..recordings import load_recording

__all__ = ["register", "run"]


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: '{text}'") from None
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be positive, not {text}")
    return value


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``characteristic`` subcommand."""
    p = subparsers.add_parser(
        "characteristic", help="damper characteristic test (IEC 61897 / IEEE 664)",
        description="Evaluate a shaker test at constant clamp velocity: impedance |Z| and "
                    "phase, dissipated power, velocity held, resonance frequencies with "
                    "their uncertainty against the declared ones, power against a minimum "
                    "curve; write a pass/fail table, the per-step table and a PDF report.")
    p.add_argument("recording", metavar="SHAKER.csv",
                   help="shaker recording with force (any format sbcore reads)")
    p.add_argument("--declared", metavar="F1,F2,...", default=None,
                   help="declared resonance frequencies [Hz], comma-separated")
    p.add_argument("--tolerance", type=_positive, default=DEFAULT_TOLERANCE_PERCENT,
                   metavar="PCT", help="allowed deviation from a declared frequency [%%] "
                                       f"(default {DEFAULT_TOLERANCE_PERCENT:g})")
    p.add_argument("--min-power", metavar="CSV", default=None,
                   help="specified minimum power: CSV with frequency_hz, min_power_W")
    p.add_argument("--model", metavar="MODEL.json", default=None,
                   help="damper model (sbcore-damper/1): its curves beside the measured ones")
    p.add_argument("--velocity", type=_positive, default=None, metavar="M_S",
                   help="nominal clamp velocity amplitude [m/s] (default: the median held)")
    p.add_argument("--velocity-tolerance", type=_positive,
                   default=DEFAULT_VELOCITY_TOLERANCE_PERCENT, metavar="PCT",
                   help="allowed deviation of the velocity held [%%] "
                        f"(default {DEFAULT_VELOCITY_TOLERANCE_PERCENT:g})")
    p.add_argument("--report", required=True, metavar="OUT.pdf", help="PDF report to write")
    p.add_argument("--table", required=True, metavar="OUT.csv",
                   help="per-step table to write (sbcore-characteristic/1)")
    p.add_argument("--checks", metavar="CHECKS.csv", default=None,
                   help="also write the pass/fail table as CSV")
    p.add_argument("--title", default="", help="a line under the report's heading")
    p.set_defaults(run=run)


def run(args: argparse.Namespace, out: TextIO | None = None) -> int:
    """Evaluate, write the report and tables, print the pass/fail table."""
    from ._checks import check_outputs

    out = out or sys.stdout
    check_outputs({"--report": args.report, "--table": args.table, "--checks": args.checks})
    rec = load_recording(args.recording)
    inputs = [input_file("recording", args.recording)]
    declared = parse_declared(args.declared) if args.declared else ()
    minimum = None
    if args.min_power is not None:
        minimum = load_minimum_power(args.min_power)
        inputs.append(input_file("minimum power", args.min_power))
    damper = None
    if args.model is not None:
        from ..modelfile import load_damper

        damper = load_damper(args.model)
        inputs.append(input_file("model", args.model))
    for target in (args.report, args.table, args.checks):
        if target is not None and Path(target).resolve() == Path(args.recording).resolve():
            raise InputError("would overwrite the recording", file=target)
    result = evaluate_characteristic(
        rec, declared_hz=declared, tolerance_percent=args.tolerance, minimum_power=minimum,
        model=damper, nominal_velocity_m_s=args.velocity,
        velocity_tolerance_percent=args.velocity_tolerance)
    write_table_csv(result, args.table, inputs)
    if args.checks:
        write_checks_csv(result, args.checks)
    write_report_pdf(result, args.report, inputs, title=args.title)
    for note in result.notes:
        print(f"note: {note}", file=out)
    for curve, peaks in (("|Z|", result.impedance_peaks), ("power", result.power_peaks)):
        text = ", ".join(f"{p.frequency_hz:.3f} ± {p.uncertainty_hz:.3f}" for p in peaks)
        print(f"{curve} peaks [Hz]: {text or 'none'}", file=out)
    for check in result.checks:
        print(f"{'PASS' if check.passed else 'FAIL'}  {check.item}: {check.requirement}; "
              f"{check.measured}", file=out)
    print(f"verdict: {'PASS' if result.passed else 'FAIL'}", file=out)
    return 0
