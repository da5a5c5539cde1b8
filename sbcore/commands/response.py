"""``sbcore response MODEL.json``: natural frequencies and the linear response of a model."""

from __future__ import annotations

import argparse
import sys

import numpy as np
import pandas as pd

from ..atomic import write_text_atomic
from ..errors import InputError
from ..modelfile import load_damper
from ..response import frequency_response, impedance, natural_frequencies
from ._checks import check_counts, check_outputs, finite


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "response",
        help="natural frequencies and linear response of a damper model",
        description="Print the natural frequencies of MODEL and optionally write its linear "
        "response (transmissibility per sensor, clamp force, impedance) to a CSV file.",
    )
    p.add_argument("model", help="damper model, sbcore-damper/1 JSON")
    p.add_argument("--f-min", type=float, default=5.0, help="lowest frequency [Hz] (default 5)")
    p.add_argument("--f-max", type=float, default=80.0, help="highest frequency [Hz] (default 80)")
    p.add_argument("--points", type=int, default=301, help="number of frequencies (default 301)")
    p.add_argument("--out", help="write the response to this CSV file")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    f_min = finite(args.f_min, "--f-min", positive=True)
    f_max = finite(args.f_max, "--f-max", positive=True)
    if not f_min < f_max or args.points < 2:
        raise InputError("need 0 < --f-min < --f-max and --points >= 2")
    check_counts(frequency_points=args.points)
    check_outputs({"--out": args.out})
    damper = load_damper(args.model)
    f_n = natural_frequencies(damper)
    print(f"{damper.name or args.model}: {len(damper.arms)} arm(s), {len(damper.sensors)} sensor(s), "
          f"{damper.total_mass_kg:.4g} kg")
    print("natural frequencies [Hz]: " + ", ".join(f"{x:.3f}" for x in f_n[f_n < 1000]))
    if args.out:
        f = np.linspace(f_min, f_max, args.points)
        r = frequency_response(damper, f)
        cols: dict[str, np.ndarray] = {"frequency_hz": f}
        for name, t in r.acceleration.items():
            cols[f"{name}_transmissibility"] = np.abs(t)
            cols[f"{name}_phase_deg"] = np.degrees(np.angle(t))
        cols["force_per_base_acc_N_s2_m"] = np.abs(r.force)
        cols["force_phase_deg"] = np.degrees(np.angle(r.force))
        cols["impedance_N_s_m"] = np.abs(impedance(r))
        write_text_atomic(args.out, pd.DataFrame(cols).to_csv(index=False, float_format="%.6g",
                                                              lineterminator="\n"))
        print(f"response written to {args.out}", file=sys.stderr)
    return 0
