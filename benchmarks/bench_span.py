"""Span study speed: the damper-position sweep against a per-point brentq reference.

Run: ``python benchmarks/bench_span.py``.  Prints wall times, the ratio to a straightforward
reference run in this process (scipy.optimize.brentq on every position and frequency, on the
same bracket) and the largest difference between the two; nothing is asserted.
The issue's target: the position sweep 0.5:3.0:0.05 m over 5-50 Hz in under 10 s.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
import scipy.optimize

from sbcore.modelfile import load_damper
from sbcore.nonlinear import StrandFriction
from sbcore.resources import resource_path
from sbcore.span import (
    linear_impedance,
    load_span,
    net_power,
    position_sweep,
    solve_span,
    strain_pkpk_microstrain,
    sweep_positions,
)
from sbcore.span.wind import wind_domain_max

ROOT = Path(__file__).resolve().parents[1]


def timed(fn):
    """(result, wall seconds); the CPU seconds of this process are printed alongside."""
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"    [wall {wall:.3f} s, cpu {cpu:.3f} s]")
    return out, wall


def reference_sweep(case, damper, positions):
    """One brentq per (position, frequency): scan for the first sign change, then brentq."""
    f = case.frequency_hz
    Z = linear_impedance(damper, f)
    D = case.conductor.diameter_m
    grid = np.geomspace(1e-5, wind_domain_max(case.wind.model), 240) * D
    strain = np.full((len(positions), len(f)), np.nan)
    for i, x in enumerate(positions):
        for j, fj in enumerate(f):
            def net(Y, fj=fj, j=j, x=x):
                return float(net_power(case, np.array(Y), np.array(fj), np.array([Z[j]]), np.array([x])))
            values = [net(Y) for Y in grid[:2]]
            k = 1
            while k < len(grid) - 1 and values[-1] > 0:
                k += 1
                values.append(net(grid[k]))
            if values[0] > 0 >= values[-1]:
                Y = scipy.optimize.brentq(net, grid[k - 1], grid[k], xtol=1e-14, rtol=1e-12)
                strain[i, j] = strain_pkpk_microstrain(case, np.array(Y), np.array(fj))
    return strain


def main() -> None:
    case = load_span(resource_path("conductors", "aster570.json"))
    damper = load_damper(ROOT / "sample_data" / "sample_damper.json")
    positions = sweep_positions(0.5, 3.0, 0.05)
    n_points = len(positions) * len(case.frequency_hz)
    print(f"{case.name}: {len(positions)} positions x {len(case.frequency_hz)} frequencies = {n_points}")

    sweep, t_sweep = timed(lambda: position_sweep(case, damper, positions))
    print(f"linear damper, position sweep:           {t_sweep:7.3f} s")
    sub = positions[::10]
    ref, t_ref = timed(lambda: reference_sweep(case, damper, sub))
    t_ref_all = t_ref * len(positions) / len(sub)
    err = np.nanmax(np.abs(sweep.strain_pkpk[::10] / ref - 1))
    print(f"  brentq reference ({len(sub)} positions, scaled): {t_ref_all:7.3f} s  "
          f"-> ratio {t_ref_all / t_sweep:.0f}x, max rel. difference {err:.1e}")

    friction = dataclasses.replace(damper, nonlinear=(StrandFriction("large", 0.5, 0.05),
                                                      StrandFriction("small", 0.5, 0.05)))
    nl, t_nl = timed(lambda: solve_span(case, friction))
    print(f"friction damper, balance at 1.3 m:        {t_nl:7.3f} s  ({nl.iterations} iterations, "
          f"converged {int(nl.converged.sum())}/{len(nl.converged)})")
    nls, t_nls = timed(lambda: position_sweep(case, friction, positions))
    exact = solve_span(case, friction, positions_m=(1.3,))
    i = int(np.argmin(np.abs(positions - 1.3)))
    err = np.nanmax(np.abs(nls.strain_pkpk[i] / exact.strain_pkpk - 1))
    print(f"friction damper, position sweep:          {t_nls:7.3f} s  (tabulated Z; at 1.3 m "
          f"max rel. difference to the exact iteration {err:.1e})")


if __name__ == "__main__":
    main()
