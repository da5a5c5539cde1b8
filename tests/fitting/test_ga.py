"""The genetic algorithm on analytic functions."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.errors import InputError
from sbcore.fitting.ga import GeneticSolver, reflect_unit, sbx_crossover


def sphere(pop: np.ndarray) -> np.ndarray:
    return np.sum((pop - 1.0) ** 2, axis=1)


def rosenbrock(pop: np.ndarray) -> np.ndarray:
    x, y = pop[:, 0], pop[:, 1]
    return (1 - x) ** 2 + 100 * (y - x**2) ** 2


def test_sphere_converges_to_minimum():
    res = GeneticSolver(sphere, [(-5, 5)] * 4, population=40, generations=150, rng=3).solve()
    np.testing.assert_allclose(res.x, 1.0, atol=0.02)
    assert res.cost < 1e-3


def test_rosenbrock_reaches_valley_floor():
    res = GeneticSolver(rosenbrock, [(-2, 2), (-1, 3)], population=60, generations=300,
                        rng=7).solve()
    assert res.cost < 1e-2
    np.testing.assert_allclose(res.x, [1.0, 1.0], atol=0.2)


def test_whole_population_in_one_call():
    sizes = []

    def cost(pop):
        sizes.append(pop.shape)
        return sphere(pop)

    solver = GeneticSolver(cost, [(-1, 1)] * 3, population=20, generations=5, elitism=2,
                           rng=0)
    res = solver.solve()
    assert sizes[0] == (20, 3)
    assert all(s == (18, 3) for s in sizes[1:])
    assert len(sizes) == 6 and res.evaluations == 20 + 5 * 18


def test_same_seed_same_result_and_different_seed_differs():
    a = GeneticSolver(rosenbrock, [(-2, 2)] * 2, generations=20, rng=11).solve()
    b = GeneticSolver(rosenbrock, [(-2, 2)] * 2, generations=20, rng=11).solve()
    c = GeneticSolver(rosenbrock, [(-2, 2)] * 2, generations=20, rng=12).solve()
    np.testing.assert_array_equal(a.x, b.x)
    assert a.cost == b.cost and a.evaluations == b.evaluations
    assert not np.array_equal(a.x, c.x)


def test_bounds_respected_even_when_optimum_outside():
    seen = []

    def cost(pop):
        seen.append(pop.copy())
        return np.sum((pop - 10.0) ** 2, axis=1)  # optimum outside the box

    lo, hi = np.array([-1.0, 0.5]), np.array([2.0, 3.0])
    res = GeneticSolver(cost, np.c_[lo, hi], generations=40, rng=2).solve()
    allpop = np.concatenate(seen)
    assert np.all(allpop >= lo) and np.all(allpop <= hi)
    np.testing.assert_allclose(res.x, hi, atol=0.05)


def test_iteration_yields_monotone_best_and_stop_keeps_best():
    solver = GeneticSolver(sphere, [(-5, 5)] * 3, generations=200, rng=5, tol=0)
    bests = []
    for progress in solver:
        bests.append(progress.best_cost)
        if progress.generation == 7:
            solver.stop()
    assert len(bests) == 8  # generations 0..7
    assert all(b2 <= b1 for b1, b2 in zip(bests, bests[1:], strict=False))
    res = solver.result
    assert res.stopped and res.generations == 7
    assert res.cost == bests[-1]
    assert sphere(res.x[None])[0] == pytest.approx(res.cost)


def test_callback_can_stop():
    calls = []

    def cb(progress):
        calls.append(progress.generation)
        return progress.generation >= 3

    res = GeneticSolver(sphere, [(-5, 5)] * 2, generations=100, rng=1, tol=0,
                        callback=cb).solve()
    assert calls == [0, 1, 2, 3] and res.stopped and res.generations == 3


def test_x0_is_in_initial_population():
    res = GeneticSolver(sphere, [(-5, 5)] * 2, generations=0, x0=[1.0, 1.0], rng=0).solve()
    assert res.cost == 0.0 and res.generations == 0


def test_nan_costs_are_treated_as_worst():
    def cost(pop):
        c = sphere(pop)
        c[pop[:, 0] < 0] = np.nan
        return c

    res = GeneticSolver(cost, [(-5, 5)] * 2, generations=60, rng=4).solve()
    assert np.isfinite(res.cost) and res.x[0] >= 0


@pytest.mark.parametrize("bounds", [[(1, 1)], [(2, 1)], [(0, np.inf)], [1, 2], []])
def test_bad_bounds_raise_input_error(bounds):
    with pytest.raises(InputError):
        GeneticSolver(sphere, bounds)


def test_operators_stay_in_unit_cube():
    rng = np.random.default_rng(0)
    u = reflect_unit(rng.normal(0.5, 2.0, size=(1000, 3)))
    assert u.min() >= 0 and u.max() <= 1
    a, b = rng.random((500, 2)), rng.random((500, 2))
    c1, c2 = sbx_crossover(a, b, 10.0, 1.0, rng)
    np.testing.assert_allclose(c1 + c2, a + b)  # SBX preserves the parents' mean
