"""Real-coded genetic algorithm evaluated one whole population at a time.

The solver works in a box of *search coordinates* (the caller maps them to physical
parameters, e.g. through a log transform) and calls the cost function once per
generation with the whole population, ``cost(pop: (P, d)) -> (P,)``, so that an FE
engine can evaluate every individual in one batched solve.

It is an iterator in the style of :class:`scipy.optimize.differential_evolution`'s
``callback`` but inverted: ``for progress in solver: ...`` runs one generation per
step; :meth:`GeneticSolver.stop` (or a callback returning ``True``) ends it after the
current generation, and :attr:`GeneticSolver.result` always holds the best individual
found so far.

Operators: Latin-hypercube initial population (optionally seeded with a start
point), binary tournament selection, simulated binary crossover (SBX), Gaussian
mutation with a step that shrinks geometrically over the generations, reflection
into the bounds, and elitism (the best ``elitism`` individuals survive unchanged).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..limits import check_count

__all__ = ["GAProgress", "GAResult", "GeneticSolver", "PopulationCost"]

PopulationCost = Callable[[np.ndarray], np.ndarray]
"""``cost(pop)`` with ``pop`` of shape (P, d) in search coordinates -> (P,) costs."""


@dataclass(frozen=True)
class GAProgress:
    """State after one generation.

    Attributes
    ----------
    generation : int
        0 for the evaluated initial population, then 1, 2, ...
    best_cost : float
        Lowest cost found so far.
    best_x : numpy.ndarray
        (d,) search coordinates of the best individual so far.
    mean_cost : float
        Mean of the finite costs of the current population.
    evaluations : int
        Cost evaluations so far (individuals, not calls).
    converged : bool
        True when the convergence test of this generation passed.
    """

    generation: int
    best_cost: float
    best_x: np.ndarray
    mean_cost: float
    evaluations: int
    converged: bool


@dataclass(frozen=True)
class GAResult:
    """Outcome of a genetic search.

    Attributes
    ----------
    x : numpy.ndarray
        (d,) best search coordinates.
    cost : float
        Its cost.
    evaluations : int
        Total cost evaluations (individuals).
    generations : int
        Generations run after the initial population.
    stopped : bool
        True when stopped early by :meth:`GeneticSolver.stop` or the callback.
    converged : bool
        True when the convergence test ended the search.
    population : numpy.ndarray
        (P, d) final population.
    population_cost : numpy.ndarray
        (P,) its costs.
    """

    x: np.ndarray
    cost: float
    evaluations: int
    generations: int
    stopped: bool
    converged: bool
    population: np.ndarray
    population_cost: np.ndarray


def _as_bounds(bounds: object) -> tuple[np.ndarray, np.ndarray]:
    b = np.asarray(bounds, dtype=float)
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] == 0:
        raise InputError(f"bounds must be a (d, 2) array of (low, high) pairs, got shape {b.shape}")
    lo, hi = b[:, 0].copy(), b[:, 1].copy()
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise InputError("bounds must be finite")
    bad = np.flatnonzero(lo >= hi)
    if bad.size:
        i = int(bad[0])
        raise InputError(f"bound {i}: low {lo[i]!r} must be below high {hi[i]!r}")
    return lo, hi


def latin_hypercube(n: int, d: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` points of a Latin hypercube in the unit cube, shape (n, d)."""
    u = rng.random((n, d))
    perms = np.argsort(rng.random((n, d)), axis=0)
    return (perms + u) / n


def reflect_unit(u: np.ndarray) -> np.ndarray:
    """Fold coordinates back into [0, 1] by reflection at the faces."""
    u = np.mod(u, 2.0)
    return np.where(u > 1.0, 2.0 - u, u)


def tournament(cost: np.ndarray, n: int, rng: np.random.Generator, size: int = 2) -> np.ndarray:
    """Indices of ``n`` tournament winners (lowest cost among ``size`` random picks)."""
    picks = rng.integers(0, cost.size, size=(n, size))
    return picks[np.arange(n), np.argmin(cost[picks], axis=1)]


def sbx_crossover(
    a: np.ndarray, b: np.ndarray, eta: float, probability: float, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Simulated binary crossover (Deb & Agrawal 1995) of parent rows ``a`` and ``b``.

    Each gene crosses with probability 0.5 within a pair that crosses with
    ``probability``; ``eta`` is the distribution index (large: children near parents).
    """
    u = rng.random(a.shape)
    beta = np.where(u <= 0.5, (2.0 * u) ** (1.0 / (eta + 1.0)),
                    (0.5 / (1.0 - u)) ** (1.0 / (eta + 1.0)))
    gene = rng.random(a.shape) < 0.5
    pair = np.asarray(rng.random(a.shape[0]) < probability)[:, None]
    beta = np.where(gene & pair, beta, 1.0)
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    return mid - beta * half, mid + beta * half


def gaussian_mutation(
    x: np.ndarray, sigma: float | np.ndarray, probability: float, rng: np.random.Generator
) -> np.ndarray:
    """Add N(0, sigma^2) to each gene with ``probability``; ``sigma`` scalar or (d,)."""
    n, d = x.shape
    mask = rng.random((n, d)) < probability
    return x + mask * rng.normal(0.0, 1.0, size=(n, d)) * sigma


class GeneticSolver:
    """Iterable real-coded genetic algorithm over a box.

    Parameters
    ----------
    cost : callable
        ``cost(pop) -> (P,)`` for ``pop`` of shape (P, d) in search coordinates; called
        once per generation with all new individuals. Non-finite costs count as +inf.
    bounds : array_like
        (d, 2) low / high search coordinates.
    population : int
        Population size P (>= 4).
    generations : int
        Maximum number of generations after the initial population.
    elitism : int
        Number of best individuals copied unchanged into the next generation.
    crossover_probability : float
        Probability that a pair of parents is crossed (SBX).
    crossover_eta : float
        SBX distribution index.
    mutation_probability : float or None
        Per-gene mutation probability; default ``max(1/d, 0.2)``.
    mutation_sigma : tuple of float
        (initial, final) standard deviation of the Gaussian mutation as a fraction of
        each bound's width; decays geometrically over ``generations``.
    tol : float
        Converged when the population's cost spread ``std <= atol + tol * |mean|``, or
        when the best cost improved by less than ``tol`` (relative) over ``patience``
        generations.
    atol : float
        Absolute part of the spread test.
    patience : int
        Generations without relative improvement > ``tol`` before stopping.
    x0 : array_like, optional
        (d,) or (k, d) start points placed into the initial population.
    rng : int, numpy.random.Generator or None
        Seed or generator; the same seed gives the same search.
    callback : callable, optional
        ``callback(progress)``; a true return value stops after this generation.

    Examples
    --------
    >>> solver = GeneticSolver(lambda p: (p**2).sum(1), [(-5, 5)] * 3, rng=1)
    >>> for progress in solver:
    ...     if progress.best_cost < 1e-3:
    ...         solver.stop()
    >>> solver.result.cost < 1e-3
    True
    """

    def __init__(
        self,
        cost: PopulationCost,
        bounds: object,
        *,
        population: int = 40,
        generations: int = 100,
        elitism: int = 2,
        crossover_probability: float = 0.9,
        crossover_eta: float = 10.0,
        mutation_probability: float | None = None,
        mutation_sigma: tuple[float, float] = (0.15, 0.005),
        tol: float = 1e-6,
        atol: float = 0.0,
        patience: int = 25,
        x0: object | None = None,
        rng: int | np.random.Generator | None = None,
        callback: Callable[[GAProgress], object] | None = None,
    ) -> None:
        self._lo, self._hi = _as_bounds(bounds)
        d = self._lo.size
        if int(population) < 4:
            raise InputError(f"population must be at least 4, got {population}")
        if int(generations) < 0:
            raise InputError(f"generations must be >= 0, got {generations}")
        # checked before the population is allocated, for every caller (not only the CLI)
        check_count(int(population), "population", "population", field="population")
        check_count(int(generations), "generations", "generations", field="generations")
        if not 0 <= int(elitism) < int(population):
            raise InputError(f"elitism must be in [0, population), got {elitism}")
        self._cost = cost
        self.population_size = int(population)
        self.max_generations = int(generations)
        self.elitism = int(elitism)
        self.crossover_probability = float(crossover_probability)
        self.crossover_eta = float(crossover_eta)
        self.mutation_probability = (
            max(1.0 / d, 0.2) if mutation_probability is None else float(mutation_probability)
        )
        self.mutation_sigma = (float(mutation_sigma[0]), float(mutation_sigma[1]))
        self.tol, self.atol, self.patience = float(tol), float(atol), int(patience)
        self._rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self._callback = callback
        self._x0 = None if x0 is None else np.atleast_2d(np.asarray(x0, dtype=float))
        if self._x0 is not None and self._x0.shape[1] != d:
            raise InputError(f"x0 has {self._x0.shape[1]} coordinates, bounds have {d}")
        self._stop = False
        self._evaluations = 0
        self._generation = 0
        self._converged = False
        self._pop_u: np.ndarray | None = None  # unit-cube population
        self._pop_cost: np.ndarray | None = None
        self._best_u: np.ndarray | None = None
        self._best_cost = np.inf
        self._started = False

    # -- coordinates ---------------------------------------------------------------
    @property
    def dimension(self) -> int:
        return int(self._lo.size)

    def _to_x(self, u: np.ndarray) -> np.ndarray:
        return self._lo + u * (self._hi - self._lo)

    def _to_u(self, x: np.ndarray) -> np.ndarray:
        return (x - self._lo) / (self._hi - self._lo)

    def _evaluate(self, u: np.ndarray) -> np.ndarray:
        c = np.asarray(self._cost(self._to_x(u)), dtype=float).reshape(-1)
        if c.shape != (u.shape[0],):
            raise ValueError(f"cost returned shape {c.shape}, expected ({u.shape[0]},)")
        self._evaluations += u.shape[0]
        return np.where(np.isfinite(c), c, np.inf)

    # -- control -------------------------------------------------------------------
    def stop(self) -> None:
        """Ask the search to end after the current generation (keeps the best so far)."""
        self._stop = True

    @property
    def evaluations(self) -> int:
        return self._evaluations

    @property
    def result(self) -> GAResult:
        """Best individual so far (valid after at least the initial population)."""
        if self._best_u is None or self._pop_u is None or self._pop_cost is None:
            raise RuntimeError("the solver has not evaluated any population yet")
        return GAResult(
            x=self._to_x(self._best_u),
            cost=float(self._best_cost),
            evaluations=self._evaluations,
            generations=self._generation,
            stopped=self._stop,
            converged=self._converged,
            population=self._to_x(self._pop_u),
            population_cost=self._pop_cost.copy(),
        )

    def solve(self) -> GAResult:
        """Run to the end (or until stopped) and return :attr:`result`."""
        for _ in self:
            pass
        return self.result

    # -- the algorithm -------------------------------------------------------------
    def _sigma(self) -> float:
        s0, s1 = self.mutation_sigma
        g, G = self._generation, max(self.max_generations, 1)
        return s0 * (s1 / s0) ** min(g / G, 1.0) if s0 > 0 and s1 > 0 else s0

    def _initial(self) -> np.ndarray:
        u = latin_hypercube(self.population_size, self.dimension, self._rng)
        if self._x0 is not None:
            k = min(self._x0.shape[0], self.population_size)
            u[:k] = np.clip(self._to_u(self._x0[:k]), 0.0, 1.0)
        return u

    def _offspring(self, n: int) -> np.ndarray:
        assert self._pop_u is not None and self._pop_cost is not None
        m = n + (n % 2)
        i = tournament(self._pop_cost, m, self._rng)
        a, b = self._pop_u[i[: m // 2]], self._pop_u[i[m // 2 :]]
        c1, c2 = sbx_crossover(a, b, self.crossover_eta, self.crossover_probability, self._rng)
        kids = np.concatenate([c1, c2])[:n]
        kids = gaussian_mutation(kids, self._sigma(), self.mutation_probability, self._rng)
        return reflect_unit(kids)

    def _update_best(self) -> None:
        assert self._pop_u is not None and self._pop_cost is not None
        j = int(np.argmin(self._pop_cost))
        if self._best_u is None or self._pop_cost[j] < self._best_cost:
            self._best_cost = float(self._pop_cost[j])
            self._best_u = self._pop_u[j].copy()

    def _progress(self) -> GAProgress:
        assert self._pop_cost is not None and self._best_u is not None
        finite = self._pop_cost[np.isfinite(self._pop_cost)]
        return GAProgress(
            generation=self._generation,
            best_cost=float(self._best_cost),
            best_x=self._to_x(self._best_u),
            mean_cost=float(finite.mean()) if finite.size else float("inf"),
            evaluations=self._evaluations,
            converged=self._converged,
        )

    def _spread_converged(self) -> bool:
        assert self._pop_cost is not None
        c = self._pop_cost
        if not np.all(np.isfinite(c)):
            return False
        return bool(np.std(c) <= self.atol + self.tol * abs(np.mean(c)))

    def __iter__(self) -> Iterator[GAProgress]:
        if self._started:
            raise RuntimeError("a GeneticSolver can be iterated only once")
        self._started = True
        self._pop_u = self._initial()
        self._pop_cost = self._evaluate(self._pop_u)
        self._update_best()
        history = [self._best_cost]
        yield from self._report()
        while not self._stop and not self._converged and self._generation < self.max_generations:
            order = np.argsort(self._pop_cost, kind="stable")
            elite = order[: self.elitism]
            kids = self._offspring(self.population_size - self.elitism)
            kid_cost = self._evaluate(kids)
            self._pop_u = np.concatenate([self._pop_u[elite], kids])
            self._pop_cost = np.concatenate([self._pop_cost[elite], kid_cost])
            self._generation += 1
            self._update_best()
            history.append(self._best_cost)
            stalled = (
                len(history) > self.patience
                and np.isfinite(history[-1 - self.patience])
                and history[-1 - self.patience] - history[-1]
                <= self.tol * abs(history[-1 - self.patience]) + self.atol
            )
            self._converged = self._spread_converged() or bool(stalled)
            yield from self._report()

    def _report(self) -> Iterator[GAProgress]:
        progress = self._progress()
        if self._callback is not None and self._callback(progress):
            self._stop = True
        yield progress
