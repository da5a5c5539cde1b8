"""Benchmark: harmonic balance vs time integration for a two-arm damper with strand friction.

The system is the FE model of a two-arm damper (rigid clamp) with the Iwan strand-friction law
on both cables, excited by a cam (e = 0.75 mm) at 49 frequencies.  Time integration needs
viscous damping, so the cable loss factors are replaced by mass-proportional viscous damping
C = 0.05 omega_1 M (2.5 % of critical at the first mode) for *both* methods (the same system).

Harmonic balance: frequency by frequency, Newton from the previous point, H = 1 and H = 5.
Reference: ``scipy.integrate.solve_ivp`` (RK45) from the HB solution of the same point until
the fundamental settles to 1e-5; the fundamental of the tip deflection is compared.

Run:  python benchmarks/bench_hbm.py [--ti-points N]
Prints wall times and ratios (time integration / HB) measured in this process.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sbcore import hbm
from sbcore.hbm import damper as hd
from sbcore.hbm.reference import steady_state
from sbcore.hbm.residual import HarmonicProblem
from sbcore.hbm.solve import newton
from sbcore.model import Arm, Cable, Clamp, ConstantDamping, Damper, Sensor, Weight


def two_arm(elements: int) -> Damper:
    large = Arm("large", "right", Cable(0.095, 1.8, 0.42, elements, ConstantDamping(0.05)),
                Weight(0.8, 0.02, 0.004))
    small = Arm("small", "left", Cable(0.07, 1.5, 0.40, elements, ConstantDamping(0.05)),
                Weight(0.5, 0.015, 0.002))
    return Damper("bench", Clamp(0.35), (large, small),
                  (Sensor("tip_l", "large", 0.095), Sensor("tip_s", "small", 0.07)))


def viscous_system(d: Damper, friction) -> tuple[hbm.System, np.ndarray]:
    s, asm = hd.damper_system(d, friction)
    w1 = np.sqrt(np.min(np.linalg.eigvals(np.linalg.solve(asm.M, asm.K)).real))
    C = 0.05 * w1 * asm.M  # mass-proportional: 2.5 % of critical at the first mode, not stiff
    return hbm.System(s.M, s.K, C=C, force=s.force, elements=list(s.elements)), asm.sensor_rows["tip_l"]


def hb_sweep(s: hbm.System, w: np.ndarray, acc: np.ndarray, H: int) -> tuple[list[np.ndarray], float]:
    t0 = time.perf_counter()
    p = HarmonicProblem(s, H)
    unit = p.fex.copy()
    x, sols = None, []
    for wj, aj in zip(w, acc, strict=True):
        p.fex = unit * aj
        res = newton(p, wj, p.linear_guess(wj) * aj if x is None else x)
        assert res.converged, f"HB did not converge at {wj / 2 / np.pi:.2f} Hz"
        x = res.x
        sols.append(res.x.reshape(p.nc, p.n))
    return sols, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--elements", type=int, default=4, help="elements per cable")
    ap.add_argument("--ti-points", type=int, default=49, help="points integrated in time")
    args = ap.parse_args()
    d = two_arm(args.elements)
    friction = (hd.StrandFriction("large", 0.5, 0.05), hd.StrandFriction("small", 0.5, 0.05))
    s, row = viscous_system(d, friction)
    f = np.linspace(5.0, 29.0, 49)
    w = 2 * np.pi * f
    acc = hd.cam_base_acceleration(f, 0.75e-3)
    print(f"two-arm damper, {args.elements} elements/arm, {s.n} DOFs, "
          f"{len(s.elements)} Jenkins sliders, 49 frequencies {f[0]:.0f}-{f[-1]:.0f} Hz")
    results = {}
    for H in (1, 5):
        sols, t = hb_sweep(s, w, acc, H)
        results[H] = (sols, t)
        print(f"HB H={H}: {t:.3f} s for 49 points ({1e3 * t / 49:.1f} ms/point)")
    idx = np.unique(np.linspace(0, 48, args.ti_points).round().astype(int))
    t_ti = 0.0
    err = {1: [], 5: []}
    for j in idx:
        forced = hbm.System(s.M, s.K, C=s.C, force=s.force * acc[j], elements=s.elements)
        t0 = time.perf_counter()
        ref = steady_state(forced, w[j], harmonics=5, initial=results[5][0][j], rtol_steady=1e-5,
                           rtol=1e-7, method="RK45", block_periods=10)
        t_ti += time.perf_counter() - t0
        y_ref = row @ ref.harmonic(1)
        for H in (1, 5):
            Q = results[H][0][j]
            y = row @ (Q[1] - 1j * Q[2])
            err[H].append(abs(y - y_ref) / abs(y_ref))
    per_point = t_ti / len(idx)
    t_ti_49 = per_point * 49
    print(f"time integration: {t_ti:.1f} s for {len(idx)} points ({per_point:.2f} s/point"
          + (f", 49 points extrapolated {t_ti_49:.1f} s)" if len(idx) < 49 else ")"))
    for H in (1, 5):
        e = np.array(err[H])
        print(f"H={H}: speed-up {t_ti_49 / results[H][1]:.0f}x; fundamental of tip deflection vs "
              f"time integration: max rel. error {e.max():.2e}, median {np.median(e):.2e}")


if __name__ == "__main__":
    main()
