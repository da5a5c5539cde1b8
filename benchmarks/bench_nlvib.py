"""Benchmark: sbcore.hbm against NLvib 1.3 (Octave) on NLvib's own two examples, side by side.

Systems (``/work/shared/peers/nlvib/README.md``), rebuilt in sbcore:

* example 02, two-DOF chain with cubic springs, H = 7, Omega 0.8 -> 1.4 rad/s; amplitude: the
  fundamental of DOF 2;
* example 08, clamped beam (8 Hermite elements) with dry friction at node 4, H = 7 and 13,
  tip force 0.2 N and 1.0 N, Omega 370 -> 110 rad/s; amplitude: the tip fundamental.

NLvib runs through ``octave-cli`` when it is on the PATH (otherwise only sbcore is timed):
a driver script written to a temporary folder calls NLvib's ``solve_and_continue`` and
``HB_residual`` with the settings of its examples (chain: arc length ds = 0.02; beam:
sequential continuation, fixed 5 rad/s steps, tanh friction eps = 6e-7 m/s, N = 128), times
the continuation with tic/toc inside Octave and writes the curve.  sbcore runs in this
process, single-threaded BLAS, best of ``--repeat`` runs, without stability (NLvib computes
none either).  Times are CPU times of the continuation (Octave ``cputime``, Python
``time.process_time``) -- on the shared machine wall-clock times of the same Octave run varied
by 6x between runs -- with the wall-clock time in brackets; ratios are of CPU times.

sbcore laws on the beam: ``tanh`` = NLvib's regularised law (same eps); ``exact`` = the
default ``CoulombFriction(1.5, dof=4)`` solved by the default method, which for a single exact
contact in a linear structure is the event-driven shooting of :mod:`sbcore.hbm.shooting` (no
harmonic truncation; the result reports the first H harmonics of the exact orbit); ``exact HB``
= the same law by the harmonic balance (``method="harmonic_balance"``: dynamic Lagrangian,
:mod:`sbcore.hbm.coulomb`, contact harmonics refined to H_c = 127); ``exact H`` = the harmonic
balance at H harmonics only (``contact_harmonics=0``).

Accuracy:
* chain -- against a dense, converged sbcore curve (H = 15, max_step 0.01): peak amplitude and
  frequency, turning points, and the largest amplitude error at the reference's frequencies
  on the first branch (relative to the response range);
* beam -- against exact-Coulomb time integration (:func:`sbcore.hbm.timeint.periodic_steady_state`,
  512 steps per period, fundamental settled to 1e-9) every 10 rad/s from 120 to 350 and every
  5 rad/s from 185 to 205 (on NLvib's 5 rad/s grid, so NLvib's points are compared without
  interpolation).  ``curve`` = the sbcore curve interpolated there, ``points`` = sbcore solved
  at those frequencies (:func:`sbcore.hbm.solve`, what a point of the curve is worth without
  the interpolation between sparse points); errors in % of the response range.  The peak is
  found on a 1 rad/s and then a 0.1 rad/s grid at 2048 steps per period (the time
  integration's own convergence is printed: 512 against 2048 steps).
* ``--nlvib-eps`` also runs NLvib with eps = 6e-7, 6e-8, 6e-9 m/s at H = 13 (1 rad/s steps,
  210 -> 182 rad/s, 0.2 N; several minutes) to show where its curve goes as eps -> 0.

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/bench_nlvib.py [--repeat R] [--no-octave]
      [--nlvib-eps]
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sbcore import hbm
from sbcore.hbm import examples
from sbcore.hbm.timeint import periodic_steady_state, stuck_linear_response

NLVIB = Path(os.environ.get("NLVIB_DIR", "/work/shared/peers/nlvib"))


def chain_system() -> hbm.System:
    """NLvib example 02: M = diag(1, 0.05), springs/dampers ground-1-2, cubic springs."""
    return examples.nlvib_two_dof_cubic()


@dataclass(frozen=True)
class Beam:
    system: hbm.System  # exact Coulomb friction (the default law)
    tanh: hbm.System  # NLvib's regularised law
    tip: int
    contact: int


def beam_system(tip_force: float) -> Beam:
    """NLvib example 08: clamped-free beam, friction 1.5 N grounded at node 4, tip force."""
    b = examples.nlvib_beam(tip_force)
    return Beam(b.system, b.tanh(6e-7), b.tip, b.contact)


# -- NLvib under Octave ------------------------------------------------------------------------

_CHAIN_M = """
addpath('{src}'); addpath('{src}/MechanicalSystems');
mi = [1 .05]; ki = [1 .0453 0]; di = [.002 .013 0]; Fex1 = [.11;0];
nonlinear_elements{{1}} = struct('type','cubicSpring','stiffness',1,'force_direction',[1;0]);
nonlinear_elements{{2}} = struct('type','cubicSpring','stiffness',.0042,'force_direction',[1;-1]);
oscillator = ChainOfOscillators(mi,di,ki,nonlinear_elements,Fex1);
n = oscillator.n; H = 7; N = 4*H+1; Om_s = .8; Om_e = 1.4;
Q1 = (-Om_s^2*oscillator.M + 1i*Om_s*oscillator.D + oscillator.K)\\Fex1;
y0 = zeros((2*H+1)*length(Q1),1); y0(length(Q1)+(1:2*length(Q1))) = [real(Q1);-imag(Q1)];
Sopt = struct('Dscale',[1e-0*ones(size(y0));Om_s]);
c0 = cputime; tic; X = solve_and_continue(y0,@(X) HB_residual(X,oscillator,H,N,'FRF'),Om_s,Om_e,.02,Sopt); t = toc; c = cputime - c0;
a = sqrt(X(n+2,:).^2 + X(2*n+2,:).^2);
dlmwrite('{out}', [c*ones(1,size(X,2)); t*ones(1,size(X,2)); X(end,:); a]', 'precision', 12);
"""

_BEAM_M = """
addpath('{src}'); addpath('{src}/MechanicalSystems');
load('{mat}','M','D','K','Fex1','W','T_tip');
nonlinear_elements{{1}} = struct('type','tanhDryFriction','friction_limit_force',1.5,'eps',6e-7,'force_direction',W);
beam = MechanicalSystem(M,D,K,nonlinear_elements,Fex1*{scale});
H = {H}; N = 2^7; Om_s = 370; Om_e = 110; x0 = zeros((2*H+1)*length(M),1);
Sopt = struct('flag',0,'stepadapt',0,'Dscale',[1e-7*ones(size(x0));Om_s]);
c0 = cputime; tic; X = solve_and_continue(x0,@(X) HB_residual(X,beam,H,N,'FRF'),Om_s,Om_e,5,Sopt); t = toc; c = cputime - c0;
Q = X(1:end-1,:); Qtip = kron(eye(2*H+1),T_tip)*Q; a = sqrt(Qtip(2,:).^2+Qtip(3,:).^2);
dlmwrite('{out}', [c*ones(1,size(X,2)); t*ones(1,size(X,2)); X(end,:); a]', 'precision', 12);
"""


@dataclass(frozen=True)
class Curve:
    seconds: float  # CPU time of the continuation [s]
    omega: np.ndarray
    amplitude: np.ndarray
    wall: float = float("nan")  # wall-clock time [s]


def run_octave(script: str) -> Curve | None:
    """Run an NLvib driver under octave-cli (single-threaded BLAS); None if it failed."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "curve.csv"
        path = Path(tmp) / "run.m"
        path.write_text(script.replace("{out}", str(out)))
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
        proc = subprocess.run(["octave-cli", "-q", str(path)], env=env, capture_output=True,
                              text=True, timeout=900, check=False)
        if not out.exists():
            print("  NLvib failed:", proc.stderr.strip()[-300:])
            return None
        data = np.loadtxt(out, delimiter=",", ndmin=2)
    return Curve(float(data[0, 0]), data[:, 2], data[:, 3], float(data[0, 1]))


def nlvib_chain() -> Curve | None:
    src = NLVIB / "SRC"
    return run_octave(_CHAIN_M.format(src=src, out="{out}"))


def nlvib_beam(H: int, scale: float) -> Curve | None:
    src = NLVIB / "SRC"
    return run_octave(_BEAM_M.format(src=src, mat=NLVIB / "examples" / "beam.mat", H=H,
                                     scale=scale, out="{out}"))


# -- sbcore ---------------------------------------------------------------------------------------

def sbcore_curve(system: hbm.System, w0: float, w1: float, H: int, dof: int, repeat: int,
                 **options: object) -> tuple[Curve, hbm.Branch]:
    best, wall, branch = np.inf, np.inf, None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        branch = hbm.continuation(system, w0, w1, harmonics=H, stability=False, **options)
        best = min(best, time.process_time() - c)
        wall = min(wall, time.perf_counter() - t)
    return Curve(best, branch.omega, branch.amplitude(dof), wall), branch


def first_branch_interp(c: Curve, w: np.ndarray) -> np.ndarray:
    """Amplitude at frequencies ``w`` along the curve up to its first turning point."""
    d = np.diff(c.omega)
    turn = np.nonzero(d[:-1] * d[1:] < 0)[0]
    end = turn[0] + 2 if len(turn) else len(c.omega)
    om, a = c.omega[:end], c.amplitude[:end]
    order = np.argsort(om)
    out = np.interp(w, om[order], a[order], left=np.nan, right=np.nan)
    return out


def peak(c: Curve) -> tuple[float, float]:
    j = int(np.argmax(c.amplitude))
    return float(c.amplitude[j]), float(c.omega[j])


def report(name: str, c: Curve | None, ref_w: np.ndarray, ref_a: np.ndarray, span: float,
           ref_peak: tuple[float, float]) -> None:
    if c is None:
        print(f"  {name:28s} (not run)")
        return
    a = first_branch_interp(c, ref_w)
    err = np.nanmax(np.abs(a - ref_a)) / span
    pa, pw = peak(c)
    print(f"  {name:28s} {c.seconds:8.3f} s cpu ({c.wall:7.3f} wall) {len(c.omega):5d} pts {1e3 * c.seconds / len(c.omega):7.2f} ms/pt"
          f"   peak {pa:.5e} ({100 * (pa / ref_peak[0] - 1):+6.2f} %) at {pw:8.3f}"
          f"   max err {100 * err:6.2f} % of range")


def chain_benchmark(repeat: int, octave: bool) -> None:
    print("\n== NLvib 02: two-DOF chain, cubic springs, H = 7, 0.8 -> 1.4 rad/s ==")
    s = chain_system()
    ref_c, ref_b = sbcore_curve(s, 0.8, 1.4, 15, 1, 1, max_step=0.01, step=0.005)
    tp = ref_b.omega[ref_b.turning_points()]
    ref_peak = peak(ref_c)
    print(f"  reference: H = 15 dense ({len(ref_b)} pts), peak {ref_peak[0]:.6f} at {ref_peak[1]:.5f},"
          f" turning points {np.round(tp, 5)}")
    d = np.diff(ref_c.omega)
    first = np.nonzero(d[:-1] * d[1:] < 0)[0][0] + 1
    ref_w, ref_a = ref_c.omega[:first:3], ref_c.amplitude[:first:3]
    span = float(ref_c.amplitude.max() - ref_c.amplitude.min())
    nl = nlvib_chain() if octave else None
    sb, b = sbcore_curve(s, 0.8, 1.4, 7, 1, repeat)
    report("NLvib (Octave)", nl, ref_w, ref_a, span, ref_peak)
    report("sbcore", sb, ref_w, ref_a, span, ref_peak)
    print(f"  sbcore turning points {np.round(b.omega[b.turning_points()], 5)}")
    if nl is not None:
        print(f"  ratio NLvib / sbcore per curve: {nl.seconds / sb.seconds:.1f}x;"
              f" per point: {(nl.seconds / len(nl.omega)) / (sb.seconds / len(sb.omega)):.1f}x")


def exact_ti(bm: Beam, w: float, steps: int = 512) -> float:
    """Tip fundamental amplitude [m] of exact-Coulomb time integration at ``w`` [rad/s]."""
    r = periodic_steady_state(bm.system, w, steps=steps, harmonics=3,
                              initial=stuck_linear_response(bm.system, w), rtol_steady=1e-9,
                              max_periods=6000)
    return float(abs(r.harmonic(1)[bm.tip]))


def points_report(name: str, bm: Beam, H: int, ref_w: np.ndarray, ref_a: np.ndarray,
                  span: float, **options) -> None:
    """sbcore solved at the reference frequencies themselves (no curve interpolation)."""
    t = time.process_time()
    a = np.array([hbm.solve(bm.system, w, harmonics=H, **options).amplitude(bm.tip) for w in ref_w])
    c = time.process_time() - t
    e = np.abs(a - ref_a) / span
    print(f"  {name:28s} {c:8.3f} s cpu for {len(ref_w)} points ({1e3 * c / len(ref_w):6.1f} ms/pt)"
          f"   max err {100 * e.max():5.2f} % of range (at {ref_w[np.argmax(e)]:.0f} rad/s)")


def beam_benchmark(repeat: int, octave: bool, harmonics: tuple[int, ...]) -> None:
    for fex in (0.2, 1.0):
        bm = beam_system(fex)
        print(f"\n== NLvib 08: beam with dry friction, tip force {fex} N, 370 -> 110 rad/s ==")
        ref_w = np.unique(np.r_[np.arange(120.0, 351.0, 10.0), np.arange(185.0, 206.0, 5.0)])
        t = time.process_time()
        ref_a = np.array([exact_ti(bm, w) for w in ref_w])
        # the peak on a fine grid around the coarse maximum, converged in the steps
        w0 = ref_w[np.argmax(ref_a)]
        fine = np.arange(w0 - 5.0, w0 + 5.1, 1.0)
        a512 = np.array([exact_ti(bm, w) for w in fine])
        a2048 = np.array([exact_ti(bm, w, steps=2048) for w in fine])
        # and on a 0.1 rad/s grid around the best of those (the 1.0 N peak is sharp)
        finer = fine[np.argmax(a2048)] + np.arange(-1.0, 1.05, 0.1)
        a_finer = np.array([exact_ti(bm, w, steps=2048) for w in finer])
        t_ti = time.process_time() - t
        span = float(a_finer.max() - ref_a.min())
        ref_peak = (float(a_finer.max()), float(finer[np.argmax(a_finer)]))
        print(f"  reference: exact-Coulomb time integration at {len(ref_w)} + {len(fine)} +"
              f" {len(finer)} frequencies ({t_ti:.1f} s cpu): peak {ref_peak[0]:.5e} at"
              f" {ref_peak[1]:.1f} rad/s (0.1 rad/s grid, 2048 steps; on the 1 rad/s grid 512 steps"
              f" give {100 * (a512.max() / a2048.max() - 1):+.3f} % against 2048); range {span:.4e}")
        for H in harmonics:
            nl = nlvib_beam(H, fex / 0.2) if octave else None
            tanh, _ = sbcore_curve(bm.tanh, 370.0, 110.0, H, bm.tip, repeat)
            plain, _ = sbcore_curve(bm.system, 370.0, 110.0, H, bm.tip, repeat, contact_harmonics=0)
            exact, _ = sbcore_curve(bm.system, 370.0, 110.0, H, bm.tip, repeat)
            exact_hb, _ = sbcore_curve(bm.system, 370.0, 110.0, H, bm.tip, repeat,
                                       method="harmonic_balance")
            print(f" H = {H}")
            report("NLvib (Octave, tanh)", nl, ref_w, ref_a, span, ref_peak)
            report("sbcore tanh (NLvib's law)", tanh, ref_w, ref_a, span, ref_peak)
            report("sbcore exact H only", plain, ref_w, ref_a, span, ref_peak)
            report("sbcore exact HB (H_c = 127)", exact_hb, ref_w, ref_a, span, ref_peak)
            report("sbcore exact (default)", exact, ref_w, ref_a, span, ref_peak)
            points_report("sbcore exact HB points", bm, H, ref_w, ref_a, span,
                          method="harmonic_balance")
            points_report("sbcore exact (default) points", bm, H, ref_w, ref_a, span)
            if nl is not None:
                print(f"  ratio NLvib / sbcore per curve: tanh {nl.seconds / tanh.seconds:.1f}x,"
                      f" exact H only {nl.seconds / plain.seconds:.1f}x,"
                      f" exact HB {nl.seconds / exact_hb.seconds:.1f}x,"
                      f" exact (default) {nl.seconds / exact.seconds:.1f}x;"
                      f" per point (default) {(nl.seconds / len(nl.omega)) / (exact.seconds / len(exact.omega)):.1f}x")
                pa, pw = peak(nl)
                ta = first_branch_interp(tanh, nl.omega)
                ok = np.isfinite(ta)
                print(f"  sbcore tanh vs NLvib's own curve: max diff"
                      f" {100 * np.max(np.abs(ta[ok] - nl.amplitude[ok])) / pa:.2f} % of NLvib's peak")


_BEAM_EPS_M = """
addpath('{src}'); addpath('{src}/MechanicalSystems');
load('{mat}','M','D','K','Fex1','W','T_tip');
nonlinear_elements{{1}} = struct('type','tanhDryFriction','friction_limit_force',1.5,'eps',{eps},'force_direction',W);
beam = MechanicalSystem(M,D,K,nonlinear_elements,Fex1);
H = {H}; N = 2^9; Om_s = 210; Om_e = 182; x0 = zeros((2*H+1)*length(M),1);
Sopt = struct('flag',0,'stepadapt',0,'Dscale',[1e-7*ones(size(x0));Om_s]);
c0 = cputime; tic; X = solve_and_continue(x0,@(X) HB_residual(X,beam,H,N,'FRF'),Om_s,Om_e,1,Sopt); t = toc; c = cputime - c0;
Q = X(1:end-1,:); Qtip = kron(eye(2*H+1),T_tip)*Q; a = sqrt(Qtip(2,:).^2+Qtip(3,:).^2);
dlmwrite('{out}', [c*ones(1,size(X,2)); t*ones(1,size(X,2)); X(end,:); a]', 'precision', 12);
"""


def nlvib_eps_study(H: int = 13) -> None:
    """NLvib's peak at 0.2 N as its regularisation eps shrinks, against exact time integration."""
    bm = beam_system(0.2)
    fine = np.arange(190.0, 201.0, 1.0)
    ref = max(exact_ti(bm, w, steps=2048) for w in fine)
    print(f"\n== NLvib's tanh law as eps -> 0 (beam 0.2 N, H = {H}, 210 -> 182 rad/s, 1 rad/s steps) ==")
    print(f"  exact-Coulomb time integration peak {ref:.5e}")
    src = NLVIB / "SRC"
    for eps in (6e-7, 6e-8, 6e-9):
        c = run_octave(_BEAM_EPS_M.format(src=src, mat=NLVIB / "examples" / "beam.mat", H=H,
                                          eps=eps, out="{out}"))
        if c is None:
            continue
        pa, pw = peak(c)
        print(f"  eps {eps:.0e} m/s: peak {pa:.5e} ({100 * (pa / ref - 1):+.2f} %) at {pw:.0f} rad/s,"
              f" {c.seconds:.1f} s cpu")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--nlvib-eps", action="store_true", help="also NLvib's eps -> 0 study")
    ap.add_argument("--no-octave", action="store_true")
    ap.add_argument("--harmonics", type=int, nargs="+", default=[7, 13])
    args = ap.parse_args()
    octave = not args.no_octave and shutil.which("octave-cli") is not None
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}; NLvib: "
          f"{'octave-cli' if octave else 'not run'}")
    chain_benchmark(args.repeat, octave)
    beam_benchmark(args.repeat, octave, tuple(args.harmonics))
    if octave and args.nlvib_eps:
        nlvib_eps_study()


if __name__ == "__main__":
    main()
