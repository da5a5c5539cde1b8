"""The least-squares polish of a harmonic-balance fit: one population call per step.

Problem: the bundled sample campaign's five cam recordings (``sample_data/cam_*.csv``) and
the paper's half model with strand friction on the large arm (``StrandFriction("large",
0.32, 0.16)``, its slip curvature fixed), three free parameters (bending stiffness, eta_i,
the strand friction's slip fraction) started at 2.5 N m^2, 2.5 rad/s and 0.32; no genetic
search (``generations=0``), one polish of at most 40 steps without reweighting, in this
process (one worker): the kind of refit the diagnosis runs for every candidate and step.

Now: :func:`sbcore.fitting.polish.polish` evaluates each point it tries together with its
Jacobian's 2k central-difference points, in one call (one side-by-side population of
sweeps).  Reference: the straightforward polish it replaced, in the same process -- one
call for the point, then, for an accepted step, another for the 2k points.  The script
prints the wall time, the residual calls and points of both and whether they reach the
same parameters.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_polish.py [--repeat 2]``.  Nothing
is asserted.
"""

from __future__ import annotations

import argparse
import importlib
import os
import time
from dataclasses import replace
from glob import glob
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from sbcore.fitting import FitOptions, Fitter, NoiseModel
from sbcore.fitting.polish import PolishResult, jacobian, polish
from sbcore.modelfile import load_damper
from sbcore.nonlinear import StrandFriction
from sbcore.parameters import with_parameters
from sbcore.recordings import load_recording

DATA = Path(__file__).resolve().parents[1] / "sample_data"
#: the module, not the function ``sbcore.fitting.solve`` that the package exports
solve = importlib.import_module("sbcore.fitting.solve")
FREE = ("large.bending_stiffness_Nm2", "large.eta_i_rad_s", "large.strand_slip_fraction")


def reference_polish(residuals, z0, bounds, *, max_evaluations=200, xtol=1e-10, ftol=1e-10):
    """The polish as it was: the point and its Jacobian in two calls."""
    count = [0]

    def fun(z):
        count[0] += 1
        return residuals(z[None])[0]

    def jac(z):
        count[0] += 2 * z.size
        return jacobian(residuals, z, bounds)

    lo, hi = bounds[:, 0], bounds[:, 1]
    span = hi - lo
    z0 = np.clip(np.clip(np.asarray(z0, dtype=float), lo, hi), lo + 1e-12 * span,
                 hi - 1e-12 * span)
    sol = least_squares(fun, z0, jac=jac, bounds=(lo, hi), method="trf", x_scale="jac",
                        xtol=xtol, ftol=ftol, gtol=1e-12, max_nfev=max_evaluations)
    return PolishResult(sol.x, float(2 * sol.cost), count[0], bool(sol.success),
                        str(sol.message))


def run(polisher) -> tuple[float, int, int, float, dict[str, float]]:
    calls = [0, 0]

    def counted(residuals, z0, bounds, **kw):
        def wrapped(Z):
            calls[0] += 1
            calls[1] += len(Z)
            return residuals(Z)
        return polisher(wrapped, z0, bounds, **kw)

    solve.polish = counted  # the fitter's polish, swapped for this run
    damper = load_damper(DATA / "sample_half_model.json")
    damper = replace(with_parameters(damper, {"large.bending_stiffness_Nm2": 2.5,
                                              "large.eta_i_rad_s": 2.5}),
                     nonlinear=(StrandFriction("large", 0.32, 0.16),))
    recordings = [load_recording(Path(p)) for p in sorted(glob(str(DATA / "cam_*.csv")))]
    options = FitOptions(generations=0, reweight=False, max_polish_evaluations=40,
                         standard_errors=False)
    fitter = Fitter(damper, recordings, list(FREE), seed=1, options=options,
                    noise=NoiseModel(0.02, 1.0),
                    fixed={"large.strand_slip_curvature_per_m": 0.16})
    t0 = time.perf_counter()
    try:
        for _ in fitter:
            pass
    finally:
        solve.polish = polish
    wall = time.perf_counter() - t0
    result = fitter.result
    return wall, calls[0], calls[1], result.cost, {k: result.parameters[k] for k in FREE}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}")
    walls: dict[str, list[float]] = {"reference": [], "now": []}
    reached: dict[str, dict[str, float]] = {}
    for _ in range(args.repeat):
        for name, polisher in (("reference", reference_polish), ("now", polish)):
            wall, calls, points, cost, values = run(polisher)
            walls[name].append(wall)
            reached[name] = values
            shown = ", ".join(f"{k.split('.')[-1]} {v:.6g}" for k, v in values.items())
            print(f"{name:9s} {wall:6.1f} s  {calls:3d} calls  {points:4d} points  "
                  f"cost {cost:.6g}  {shown}")
    best = {k: min(v) for k, v in walls.items()}
    same = max(abs(reached["now"][k] / reached["reference"][k] - 1.0)
               if reached["reference"][k] else abs(reached["now"][k]) for k in FREE)
    print(f"now / reference wall time: {best['now'] / best['reference']:.2f} (best of "
          f"{args.repeat}); parameters agree to {same:.1e} (relative); load average "
          f"{os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
