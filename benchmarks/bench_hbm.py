"""Benchmark: harmonic balance vs time integration for a two-arm damper with strand friction.

System: the FE model of a two-arm damper (rigid clamp, 4 Hermite elements per cable) with the
Iwan strand-friction law on both cables (alpha = 0.5, kappa_s = 0.05 /m: one Jenkins slider per
element), excited by a cam (e = 0.75 mm, base acceleration omega^2 e) at 49 frequencies
5-29 Hz.  The cables' hysteretic damping (constant eta = 0.05) has no time-domain form, so
*both* methods use its equivalent viscous damping at each excitation frequency,
C_eq = D(Omega)/Omega (exact for the fundamental of a linear system): the same system.

Harmonic balance: Newton frequency by frequency from the previous point, H = 1 (closed-form
describing functions, :mod:`sbcore.hbm.describing`) and H = 5 (AFT, default samples
:func:`sbcore.hbm.aft.default_time_samples`), a HarmonicProblem built per point for its C_eq
(included in the time).
Time integration (:func:`sbcore.hbm.timeint.periodic_steady_state`): Newmark average
acceleration with the exact return mapping of the sliders, from the linear response with
stuck sliders, period by period until the fundamental changes by < 1e-7 per period for two
periods.  Steps per period N = 32 ... 512; the converged fundamental is the Richardson value
of N = 256 and 512 (rate 2, checked by the observed order).  A subset of the 49 points
(default 9, spread over the band, including the resonance) is integrated and the time is
extrapolated per point to 49 -- the output says so.

Accuracy: fundamental of both tip deflections, relative to the converged time integration.
"Equal accuracy": the coarsest N whose largest error over the subset is no larger than the
harmonic balance's largest error, rerun with a steady-state tolerance matched to that error
(rtol_steady = error / 20; kept only if the error still holds); the speed ratio is that time
integration over HB.  The ratio against the converged integration (N = 512,
rtol_steady = 1e-7) is printed as well.

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/bench_hbm.py [--ti-points N] [--repeat R]
(small dense matrices: a threaded BLAS only adds overhead, and on a loaded machine a lot).
Timings are wall-clock in this process; HB sweeps are the best of R runs, each
time-integration run is timed once.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from sbcore import hbm
from sbcore.hbm import damper as hd
from sbcore.hbm.aft import default_time_samples
from sbcore.hbm.reference import steady_state
from sbcore.hbm.residual import HarmonicProblem
from sbcore.hbm.solve import newton
from sbcore.hbm.timeint import (
    equivalent_viscous_system,
    periodic_steady_state,
    stuck_linear_response,
)
from sbcore.model import Arm, Cable, Clamp, ConstantDamping, Damper, Sensor, Weight

STEPS = (32, 64, 128, 256, 512)


def two_arm(elements: int) -> Damper:
    large = Arm("large", "right", Cable(0.095, 1.8, 0.42, elements, ConstantDamping(0.05)),
                Weight(0.8, 0.02, 0.004))
    small = Arm("small", "left", Cable(0.07, 1.5, 0.40, elements, ConstantDamping(0.05)),
                Weight(0.5, 0.015, 0.002))
    return Damper("bench", Clamp(0.35), (large, small),
                  (Sensor("tip_l", "large", 0.095), Sensor("tip_s", "small", 0.07)))


def point_system(s: hbm.System, omega: float, acc: float) -> hbm.System:
    """The damper at one frequency: C_eq = D(Omega)/Omega, load scaled to the cam."""
    e = equivalent_viscous_system(s, omega)
    return hbm.System(e.M, e.K, C=e.C, force=s.force * acc, elements=list(s.elements))


def hb_sweep(s: hbm.System, w: np.ndarray, acc: np.ndarray, H: int) -> tuple[list[np.ndarray], float]:
    t0 = time.perf_counter()
    x, sols = None, []
    for wj, aj in zip(w, acc, strict=True):
        p = HarmonicProblem(point_system(s, wj, aj), H)
        res = newton(p, wj, p.linear_guess(wj) if x is None else x)
        assert res.converged, f"HB did not converge at {wj / 2 / np.pi:.2f} Hz"
        x = res.x
        sols.append(p.expand(res.x, wj))
    return sols, time.perf_counter() - t0


def subset(n_points: int, peaks: list[int], total: int = 49) -> np.ndarray:
    """``n_points`` indices spread over the band, plus the resonance peaks."""
    idx = set(np.linspace(0, total - 1, max(n_points, 2)).round().astype(int).tolist())
    idx.update(int(p) for p in peaks)
    return np.array(sorted(idx))


def resonances(trans: np.ndarray) -> list[int]:
    """Indices of the interior local maxima of each column of |transmissibility|."""
    out = []
    for a in trans.T:
        out += [j for j in range(1, len(a) - 1) if a[j] > a[j - 1] and a[j] >= a[j + 1]]
    return sorted(set(out))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--elements", type=int, default=4, help="elements per cable")
    ap.add_argument("--ti-points", type=int, default=7,
                    help="points spread over the band integrated in time, plus the resonances")
    ap.add_argument("--repeat", type=int, default=3, help="HB sweeps timed (best is kept)")
    ap.add_argument("--solve-ivp-points", type=int, default=1,
                    help="resonance points also integrated with scipy's solve_ivp (LSODA), the "
                         "straightforward reference; 0 skips it (each takes 10-30 s)")
    args = ap.parse_args()
    d = two_arm(args.elements)
    friction = (hd.StrandFriction("large", 0.5, 0.05), hd.StrandFriction("small", 0.5, 0.05))
    s, asm = hd.damper_system(d, friction)
    rows = np.array([asm.sensor_rows["tip_l"], asm.sensor_rows["tip_s"]])
    f = np.linspace(5.0, 29.0, 49)
    w = 2 * np.pi * f
    acc = hd.cam_base_acceleration(f, 0.75e-3)
    print(f"two-arm damper, {args.elements} elements/arm, {s.n} DOFs, {len(s.elements)} Jenkins "
          f"sliders, 49 frequencies {f[0]:.0f}-{f[-1]:.0f} Hz, cam e = 0.75 mm, "
          f"damping C_eq = D(Omega)/Omega for both methods "
          f"(OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')})")
    hb = {}
    for H in (1, 5):
        runs = [hb_sweep(s, w, acc, H) for _ in range(max(args.repeat, 1))]
        hb[H] = (runs[0][0], min(r[1] for r in runs))
        how = "closed-form describing functions" if H == 1 else \
            f"AFT, {default_time_samples(H)} samples"
        print(f"HB H={H} ({how}): {hb[H][1]:.3f} s for 49 points "
              f"({1e3 * hb[H][1] / 49:.2f} ms/point, best of {len(runs)})")
    for H in (1, 5):  # the production path with the hysteretic law itself, for information
        t0 = time.perf_counter()
        hd.nonlinear_frequency_response(d, f, acc, friction, harmonics=H)
        print(f"  (nonlinear_frequency_response with D itself, H={H}: {time.perf_counter() - t0:.3f} s)")
    y_hb = {H: np.array([rows @ (Q[1] - 1j * Q[2]) for Q in hb[H][0]]) for H in hb}
    trans = np.abs(1 - w[:, None] ** 2 * y_hb[5] / acc[:, None])  # tip transmissibilities
    peaks = resonances(trans)
    idx = subset(args.ti_points, peaks)
    print(f"time integration at {len(idx)} of 49 points: {np.round(f[idx], 1).tolist()} Hz "
          f"(resonances at {np.round(f[peaks], 1).tolist()} Hz); times for 49 points are "
          f"extrapolated from these by the mean time per point")
    y_ti = np.zeros((len(STEPS), len(idx), 2), dtype=complex)
    t_ti = np.zeros((len(STEPS), len(idx)))
    periods = np.zeros((len(STEPS), len(idx)), dtype=int)
    for i, j in enumerate(idx):
        sj = point_system(s, w[j], acc[j])
        start = stuck_linear_response(sj, w[j])
        for k, N in enumerate(STEPS):
            t0 = time.perf_counter()
            r = periodic_steady_state(sj, w[j], steps=N, harmonics=5, initial=start,
                                      rtol_steady=1e-7)
            t_ti[k, i] = time.perf_counter() - t0
            assert r.settled, f"time integration did not settle at {f[j]:.1f} Hz"
            y_ti[k, i] = rows @ r.harmonic(1)
            periods[k, i] = r.periods
    ref = y_ti[-1] + (y_ti[-1] - y_ti[-2]) / 3.0  # Richardson, rate 2
    order = np.log2(np.abs(y_ti[-3] - y_ti[-2]) / np.abs(y_ti[-2] - y_ti[-1]))

    def max_err(y: np.ndarray) -> float:
        return float(np.max(np.abs(y - ref) / np.abs(ref)))

    print(f"periods to steady state: {periods.min()}-{periods.max()} (median {np.median(periods):.0f})")
    print(f"step convergence: observed order {np.median(order):.2f} (min {order.min():.2f}, "
          f"max {order.max():.2f}) from N = {STEPS[-3]}, {STEPS[-2]}, {STEPS[-1]}; "
          f"Richardson correction of N={STEPS[-1]} {max_err(y_ti[-1]):.1e}")
    scale = 49 / len(idx)
    print(" N/period  max rel. error   time (subset)  per point  49 points (extrapolated)")
    for k, N in enumerate(STEPS):
        print(f" {N:8d}  {max_err(y_ti[k]):13.2e}  {t_ti[k].sum():12.2f} s  {t_ti[k].mean():7.3f} s"
              f"  {t_ti[k].sum() * scale:9.1f} s")
    for H in (1, 5):
        e_hb = max_err(y_hb[H][idx])
        ok = [k for k in range(len(STEPS)) if max_err(y_ti[k]) <= e_hb]
        k_eq = ok[0] if ok else len(STEPS) - 1
        # the same accuracy does not need the strict steady-state tolerance: rerun at N_eq
        # with rtol_steady = error / 20 (kept only if it still meets the HB's error)
        y_eq = np.zeros((len(idx), 2), dtype=complex)
        t_eq = 0.0
        for i, j in enumerate(idx):
            sj = point_system(s, w[j], acc[j])
            t0 = time.perf_counter()
            r = periodic_steady_state(sj, w[j], steps=STEPS[k_eq], harmonics=5,
                                      initial=stuck_linear_response(sj, w[j]), rtol_steady=e_hb / 20)
            t_eq += time.perf_counter() - t0
            y_eq[i] = rows @ r.harmonic(1)
        e_eq = max_err(y_eq)
        if e_eq > e_hb:
            t_eq, e_eq = t_ti[k_eq].sum(), max_err(y_ti[k_eq])
        t_eq *= scale
        t_conv = t_ti[-1].sum() * scale
        print(f"H={H}: fundamental vs converged time integration: max rel. error {e_hb:.2e} "
              f"(median {np.median(np.abs(y_hb[H][idx] - ref) / np.abs(ref)):.1e})")
        print(f"     equal accuracy: N={STEPS[k_eq]}" + ("" if ok else " (none reaches it; finest used)")
              + f", rtol_steady={e_hb / 20:.1e}, error {e_eq:.2e}: {t_eq:.1f} s for 49 points "
              f"-> time integration / HB = {t_eq / hb[H][1]:.0f}x")
        print(f"     converged time integration (N={STEPS[-1]}, rtol_steady=1e-7): "
              f"{t_conv:.1f} s -> {t_conv / hb[H][1]:.0f}x")
    if args.solve_ivp_points:
        solve_ivp_reference(s, w, acc, rows, hb, y_hb, ref, idx, peaks[: args.solve_ivp_points])


def solve_ivp_reference(s, w, acc, rows, hb, y_hb, ref, idx, points) -> None:
    """The straightforward reference: scipy's solve_ivp (LSODA) to steady state per point,
    with its tolerances loosened until it is no more accurate than the harmonic balance."""
    print("straightforward reference: scipy solve_ivp (LSODA, slider states as ODE states) "
          "at the resonance point(s), tolerances matched to each HB's accuracy:")
    for j in points:
        i = int(np.flatnonzero(idx == j)[0])
        sj = point_system(s, w[j], acc[j])
        for H in (1, 5):
            e_hb = float(np.max(np.abs(y_hb[H][j] - ref[i]) / np.abs(ref[i])))
            tol = 10 ** np.floor(np.log10(max(e_hb, 1e-6)))  # coarsest decade not above e_hb
            t0 = time.perf_counter()
            st = steady_state(sj, w[j], method="LSODA", rtol=tol, rtol_steady=tol, max_periods=400)
            t_ivp = time.perf_counter() - t0
            e_ivp = float(np.max(np.abs(rows @ st.harmonic(1) - ref[i]) / np.abs(ref[i])))
            per_point = hb[H][1] / 49
            print(f"  {w[j] / (2 * np.pi):.1f} Hz, H={H}: HB error {e_hb:.1e} in {1e3 * per_point:.2f} ms; "
                  f"solve_ivp rtol={tol:.0e}: error {e_ivp:.1e} in {t_ivp:.1f} s "
                  f"-> solve_ivp / HB = {t_ivp / per_point:.0f}x")

if __name__ == "__main__":
    main()
