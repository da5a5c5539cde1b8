"""Fit speed: sbcore's vectorised GA + polish against scipy's differential evolution.

Problem: the paper's half model, 2 free parameters (bending stiffness, eta_i), 5 cam
recordings x 49 steps x 2 sensors with 2 % / 1 deg noise, the default weighted
log-magnitude + phase objective, the same search box (log coordinates).

sbcore runs with ``reweight=False`` and fixed 2 % / 1 deg weights so that both minimise
exactly the same cost.

Reference: :func:`scipy.optimize.differential_evolution` with its defaults (one
individual per cost call, ``updating="immediate"``, L-BFGS-B polish), stopped as soon as
it reaches the cost of sbcore's fit (or at its own convergence).

The linear evaluator computes populations with
:func:`sbcore.response.population_response_for` (no damper variant built); the script
also times that path against building the P dampers.

Run: ``python benchmarks/bench_fit.py``.  Prints figures and ratios measured in this
process; nothing is asserted.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.optimize import differential_evolution

from sbcore.fitting import FitOptions, Fitter, NoiseModel
from sbcore.model import Arm, Cable, Clamp, Damper, InverseFrequencyDamping, Sensor, Weight
from sbcore.recordings import SteppedSine
from sbcore.testing import CamTest, Noise, Truth, simulate

FREQS_HZ = np.arange(5.0, 17.0 + 1e-9, 0.25)
ECCENTRICITIES_MM = (0.25, 0.5, 0.75, 1.25, 1.5)


def half_model(ei: float, eta_i: float) -> Damper:
    cable = Cable(0.095, ei, 0.42, 8, InverseFrequencyDamping(eta_i))
    arm = Arm("large", "right", cable, Weight(0.8, 0.02, 0.0035))
    return Damper("bench", Clamp(0.35), (arm,),
                  (Sensor("acc1", "large", 0.0475), Sensor("acc2", "large", 0.095)))


def campaign(truth: Damper, seed: int) -> list[SteppedSine]:
    """Five cam levels by the repository's one generator (:mod:`sbcore.testing`)."""
    rng = np.random.default_rng(seed)
    noise = Noise(magnitude_rel=0.02, phase_deg=1.0, calibration_rel=0.0,
                  calibration_phase_deg=0.0)
    return [simulate(Truth(truth), CamTest(e, frequencies_hz=tuple(FREQS_HZ)), rng=rng,
                     noise=noise, force=False, source=f"cam_{e}mm.csv")
            for e in ECCENTRICITIES_MM]


def main() -> None:
    truth = half_model(1.62, 4.4)
    recs = campaign(truth, 1)
    start = half_model(1.9, 6.0)

    # --- sbcore ------------------------------------------------------------------
    times, results = [], []
    for seed in range(3):
        t0 = time.perf_counter()
        job = Fitter(start, recs, seed=seed, options=FitOptions(reweight=False),
                     noise=NoiseModel(0.02, 1.0))
        for _ in job:
            pass
        times.append(time.perf_counter() - t0)
        results.append(job.result)
    res = results[0]
    t_sb = float(np.median(times))
    evals_sb = res.evaluations
    target = max(r.cost for r in results)
    print("sbcore fit (GA + polish), median of 3 seeds")
    print(f"  wall time      {t_sb:8.3f} s")
    print(f"  evaluations    {evals_sb:8d}   ({evals_sb / t_sb:,.0f} evaluations/s)")
    print(f"  cost           {res.cost:.6f}  (worst of the 3 seeds {target:.6f})")
    print("  parameters     " + ", ".join(f"{k}={v:.5g}" for k, v in res.parameters.items()))

    # --- the same objective, one individual at a time ----------------------------
    objective = job.problem
    layout = job.layout
    bounds = layout.search_bounds()
    count = [0]

    def cost1(z: np.ndarray) -> float:
        count[0] += 1
        return float(objective.cost(layout.to_physical(z[None]))[0])

    reached = [None]
    t0 = time.perf_counter()

    def stop_at_target(intermediate_result) -> bool:
        if intermediate_result.fun <= target * (1 + 1e-9):
            reached[0] = time.perf_counter() - t0
            return True
        return False

    de = differential_evolution(cost1, bounds, rng=0, callback=stop_at_target)
    t_de = time.perf_counter() - t0
    x_de = layout.to_physical(de.x)
    print("scipy differential_evolution (defaults, one evaluation per call)")
    print(f"  wall time      {t_de:8.3f} s   ({'reached' if reached[0] else 'did not reach'} "
          f"the sbcore cost before its own end)")
    print(f"  evaluations    {count[0]:8d}   ({count[0] / t_de:,.0f} evaluations/s)")
    print(f"  cost           {de.fun:.6f}")
    print("  parameters     " + ", ".join(f"{k}={v:.5g}" for k, v in zip(layout.labels, x_de, strict=True)))

    # --- raw evaluation throughput ------------------------------------------------
    Z = np.random.default_rng(0).uniform(bounds[:, 0], bounds[:, 1], (30, bounds.shape[0]))
    t0 = time.perf_counter()
    for _ in range(20):
        objective.cost(layout.to_physical(Z))
    vec = 20 * 30 / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    for z in Z:
        for _ in range(2):
            objective.cost(layout.to_physical(z[None]))
    one = 60 / (time.perf_counter() - t0)
    print("objective throughput")
    print(f"  population of 30 per call  {vec:10,.0f} evaluations/s")
    print(f"  one per call               {one:10,.0f} evaluations/s   (ratio {vec / one:.1f})")
    # --- the fast population path against building P damper variants --------------
    from sbcore.response import population_response, population_response_for

    X = layout.to_physical(Z)
    names, V = layout.value_matrix(X, 0)
    reps = 50
    t0 = time.perf_counter()
    for _ in range(reps):
        slow = population_response(layout.population_dampers(X)[0], FREQS_HZ)
    t_slow = (time.perf_counter() - t0) / reps
    t0 = time.perf_counter()
    for _ in range(reps):
        fast = population_response_for(layout.damper, names, V, FREQS_HZ)
    t_fast = (time.perf_counter() - t0) / reps
    same = all(np.array_equal(fast.acceleration[k], slow.acceleration[k]) for k in slow.acceleration)
    print("linear population of 30 (one recording grid)")
    print(f"  building dampers + population_response   {t_slow * 1e3:8.3f} ms")
    print(f"  population_response_for (shared blocks)  {t_fast * 1e3:8.3f} ms   "
          f"(speed-up {t_slow / t_fast:.1f} x, identical results: {same})")
    print("ratios (sbcore / differential_evolution)")
    print(f"  evaluations/s  {evals_sb / t_sb / (count[0] / t_de):6.1f} x")
    print(f"  wall time      {t_sb / t_de:6.3f}   (speed-up {t_de / t_sb:.1f} x)")
    print(f"  evaluations    {evals_sb / count[0]:6.3f}")


if __name__ == "__main__":
    main()
