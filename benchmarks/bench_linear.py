"""Linear-response speed: exact modal/Schur evaluation against a per-frequency solve loop.

Run: ``python benchmarks/bench_linear.py``.  Prints medians and ratios measured in this
process; nothing is asserted.
"""

from __future__ import annotations

import time

import numpy as np

from sbcore.fe import assemble
from sbcore.model import (
    Arm,
    Cable,
    Clamp,
    ConstantDamping,
    Damper,
    InverseFrequencyDamping,
    Sensor,
    Weight,
)
from sbcore.parameters import with_parameters
from sbcore.response import frequency_response, population_response


def two_arm(elements_per_arm: int, pitching: float | None) -> Damper:
    large = Arm("large", "right", Cable(0.095, 1.9, 0.42, elements_per_arm, InverseFrequencyDamping(6.0)),
                Weight(0.8, 0.02, 0.0035))
    small = Arm("small", "left", Cable(0.07, 1.9, 0.42, elements_per_arm, ConstantDamping(0.06)),
                Weight(0.55, 0.016, 0.0016))
    return Damper("bench", Clamp(0.35, pitching), (large, small),
                  (Sensor("acc1", "large", 0.0475), Sensor("acc2", "large", 0.095)))


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def reference_loop(damper: Damper, f: np.ndarray) -> dict[str, np.ndarray]:
    """The straightforward way: assemble, then one numpy.linalg.solve per frequency."""
    asm = assemble(damper)
    out = {name: np.empty(f.size, complex) for name in asm.sensor_rows}
    force = np.empty(f.size, complex)
    for k, fk in enumerate(f):
        w = 2 * np.pi * fk
        q = np.linalg.solve(asm.stiffness(w) - w**2 * asm.M, asm.base_load())
        for name, row in asm.sensor_rows.items():
            out[name][k] = 1 - w**2 * (row @ q)
        force[k] = asm.clamp_force(q, w)
    return out


def main() -> None:
    f500 = np.linspace(5, 80, 500)
    f49 = np.linspace(5, 17, 49)
    print("linear response benchmark (median of repeated runs, this machine, this process)")
    for per_arm, pitching in [(8, None), (8, 30.0), (16, 30.0)]:
        d = two_arm(per_arm, pitching)
        ref = median_time(lambda d=d: reference_loop(d, f500), 7)
        fast = median_time(lambda d=d: frequency_response(d, f500), 30)
        direct = median_time(lambda d=d: frequency_response(d, f500, method="direct"), 15)
        a, b = frequency_response(d, f500), reference_loop(d, f500)
        err = max(np.max(np.abs(a.acceleration[k] - b[k]) / np.abs(b[k])) for k in b)
        clamp = "pitching" if pitching else "rigid"
        print(f"two arms x {per_arm} elements ({2 * per_arm} in all), {clamp} clamp, 500 freqs, 2 sensors:")
        print(f"  per-frequency solve loop  {ref * 1e3:8.2f} ms")
        print(f"  batched direct solve      {direct * 1e3:8.2f} ms   ({ref / direct:5.1f}x)")
        print(f"  modal (default)           {fast * 1e3:8.2f} ms   ({ref / fast:5.1f}x)   max rel. diff {err:.1e}")

    d = two_arm(8, None)
    rng = np.random.default_rng(0)
    variants = [with_parameters(d, {"large.bending_stiffness_Nm2": 1.9 * rng.uniform(0.5, 2)}) for _ in range(200)]
    it = iter(variants * 10)
    one = median_time(lambda: frequency_response(next(it), f49), 200)
    print(f"one model evaluation at 49 frequencies (new EI each call): {one * 1e3:.3f} ms")
    pop = [with_parameters(d, {"large.bending_stiffness_Nm2": 1.9 * rng.uniform(0.5, 2),
                               "large.eta_i_rad_s": rng.uniform(1, 12)}) for _ in range(100)]
    tp = median_time(lambda: population_response(pop, f49), 20)
    loop = median_time(lambda: [frequency_response(m, f49) for m in pop], 5)
    print(f"population of 100 at 49 frequencies: {tp * 1e3:.2f} ms in one call "
          f"({tp / 100 * 1e6:.1f} us per member; {loop / tp:.1f}x faster than member by member)")


if __name__ == "__main__":
    main()
