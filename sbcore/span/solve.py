"""The span with and without the damper(s): balance, clamp bending, strain, margin.

:func:`solve_span` solves the balance of the bare span and of the span with the damper
model at the case's positions; for a nonlinear damper the impedance is re-solved at the
clamp amplitude the balance gives until the two agree (a fixed point in log u, accelerated by
secant steps).  :func:`position_sweep` moves the damper(s) along a range of distances and
reports the worst strain over the frequency range at each.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..model import Damper
from .balance import Balance, solve_balance
from .bending import bending_amplitude_pkpk, clamp_strain
from .conductor import SpanCase
from .impedance import ImpedanceTable, linear_impedance, nonlinear_impedance
from .wind import wind_domain_max, wind_speed_m_s

__all__ = [
    "SpanResult",
    "Exceedance",
    "PositionSweep",
    "SweepProgress",
    "solve_span",
    "position_sweep",
    "iter_position_sweep",
    "strain_pkpk_microstrain",
    "sweep_positions",
    "DEFAULT_TOLERANCE",
]

#: relative agreement of the clamp amplitude between two nonlinear iterations
DEFAULT_TOLERANCE = 1e-5
#: the sweep's impedance table covers these multiples of the bare span's amplitude
TABLE_RANGE = (1e-3, 2.0)
_ImpedanceOf = Callable[[np.ndarray], "tuple[np.ndarray, np.ndarray]"]


@dataclass(frozen=True)
class Exceedance:
    """A band of frequencies where the strain exceeds the limit."""

    f_low_hz: float
    f_high_hz: float
    worst_strain_pkpk_microstrain: float


@dataclass(frozen=True, eq=False)
class SpanResult:
    """Everything the span study reports, per frequency (arrays (n,), NaN = no balance).

    Attributes
    ----------
    case : SpanCase
    frequency_hz, wind_speed_m_s : ndarray (n,)
    amplitude_bare_m, amplitude_m : ndarray (n,)
        Antinode amplitude Y (zero-to-peak) without / with the damper(s) [m].
    balanced_bare, balanced : bool ndarray (n,)
    damper_power_W : ndarray (n_dampers, n)
        Each damper's power at the balance [W].
    clamp_amplitude_m : ndarray (n_dampers, n)
        Displacement amplitude at each damper's clamp [m].
    impedance_N_s_m : complex ndarray (n_dampers, n)
        Each damper's impedance at the balance [N s/m].
    yb_pkpk_bare_m, yb_pkpk_m : ndarray (n,)
        Bending amplitude Y_b at 89 mm from the suspension clamp, peak-to-peak [m].
    strain_pkpk_bare, strain_pkpk : ndarray (n,)
        Outer-wire strain at the suspension clamp (EI_min), peak-to-peak [µε].
    converged : bool ndarray (n,)
        The nonlinear iteration agreed (always True for a linear damper / bare span).
    iterations : int
        Nonlinear iterations used (0 for a linear damper).
    """

    case: SpanCase
    frequency_hz: np.ndarray
    wind_speed_m_s: np.ndarray
    amplitude_bare_m: np.ndarray
    balanced_bare: np.ndarray
    amplitude_m: np.ndarray
    balanced: np.ndarray
    damper_power_W: np.ndarray
    clamp_amplitude_m: np.ndarray
    impedance_N_s_m: np.ndarray
    yb_pkpk_bare_m: np.ndarray
    yb_pkpk_m: np.ndarray
    strain_pkpk_bare: np.ndarray
    strain_pkpk: np.ndarray
    converged: np.ndarray
    iterations: int = 0

    @property
    def y_over_d_bare(self) -> np.ndarray:
        return self.amplitude_bare_m / self.case.conductor.diameter_m

    @property
    def y_over_d(self) -> np.ndarray:
        return self.amplitude_m / self.case.conductor.diameter_m

    @property
    def total_damper_power_W(self) -> np.ndarray:
        return np.where(self.balanced, self.damper_power_W.sum(axis=0), np.nan)

    @property
    def margin(self) -> np.ndarray:
        """limit / strain (or limit / Y_b) with the damper(s); NaN without a limit."""
        lim = self.case.limit
        if lim.strain_pkpk_microstrain is not None:
            return lim.strain_pkpk_microstrain / self.strain_pkpk
        if lim.yb_pkpk_m is not None:
            return lim.yb_pkpk_m / self.yb_pkpk_m
        return np.full(self.frequency_hz.shape, np.nan)

    def exceedances(self, *, bare: bool = False) -> tuple[Exceedance, ...]:
        """Frequency bands where the limit is exceeded (with the dampers, or bare)."""
        lim = self.case.limit
        strain = self.strain_pkpk_bare if bare else self.strain_pkpk
        if lim.strain_pkpk_microstrain is not None:
            over = strain > lim.strain_pkpk_microstrain
        elif lim.yb_pkpk_m is not None:
            over = (self.yb_pkpk_bare_m if bare else self.yb_pkpk_m) > lim.yb_pkpk_m
        else:
            return ()
        out = []
        i, f = 0, self.frequency_hz
        while i < len(f):
            if over[i]:
                j = i
                while j + 1 < len(f) and over[j + 1]:
                    j += 1
                out.append(Exceedance(float(f[i]), float(f[j]), float(np.nanmax(strain[i:j + 1]))))
                i = j + 1
            else:
                i += 1
        return tuple(out)


def strain_pkpk_microstrain(case: SpanCase, amplitude_m: np.ndarray, frequency_hz: np.ndarray) -> np.ndarray:
    """Peak-to-peak outer-wire strain at the suspension clamp (EI_min) [µε]."""
    c = case.conductor
    return 2e6 * clamp_strain(amplitude_m, frequency_hz, tension_N=case.tension_N,
                              mass_per_length_kg_m=c.mass_per_length_kg_m,
                              bending_stiffness_Nm2=c.bending_stiffness_min_Nm2,
                              outer_wire_diameter_m=c.outer_wire_diameter_m)


def _yb(case: SpanCase, amplitude_m: np.ndarray, frequency_hz: np.ndarray) -> np.ndarray:
    c = case.conductor
    return bending_amplitude_pkpk(amplitude_m, frequency_hz, tension_N=case.tension_N,
                                  mass_per_length_kg_m=c.mass_per_length_kg_m,
                                  bending_stiffness_Nm2=c.bending_stiffness_min_Nm2)


def _iterate(case: SpanCase, f: np.ndarray, x: np.ndarray, impedance_of: _ImpedanceOf,
             start: Balance, *, tol: float, max_iter: int) -> tuple[Balance, np.ndarray, np.ndarray, int]:
    """Solve h(u) = log u'(Z(u)) - log u = 0 per element: u -> Z(u) -> balance -> u'.

    Secant steps on h from fixed-point starts until h changes sign; from then on the root
    is kept in that bracket and found by the Illinois variant of false position, so an
    oscillating fixed point (a stiff or jumping damper) still converges.  Returns the
    balance, the impedance, whether each element agreed to ``tol`` with a converged harmonic
    balance, and the iterations used.
    """
    D = case.conductor.diameter_m
    u = np.where(np.isfinite(start.clamp_amplitude_m) & (start.clamp_amplitude_m > 0),
                 start.clamp_amplitude_m, 1e-3 * D)
    xs = np.log(u)
    nan = np.full(xs.shape, np.nan)
    x_lo, h_lo, x_hi, h_hi = nan.copy(), nan.copy(), nan.copy(), nan.copy()  # h > 0 / h < 0
    last_side = np.zeros(xs.shape, dtype=int)  # +1: lo replaced last, -1: hi replaced last
    prev_x = prev_g = None
    done = np.zeros(xs.shape, dtype=bool)
    balance, Z = start, np.zeros(xs.shape, dtype=complex)
    for it in range(1, max_iter + 1):
        Z, solved = impedance_of(np.exp(xs))
        balance = solve_balance(case, f, Z, x)
        new = balance.clamp_amplitude_m
        ok = np.isfinite(new) & (new > 0)
        g = np.where(ok, np.log(np.where(ok, new, 1.0)) - xs, np.nan)
        agreed = np.abs(g) < tol
        done = agreed & solved
        active = ~agreed & ok
        if not active.any():
            return balance, Z, done, it
        # the bracket, with Illinois' halving of the end kept twice in a row
        up, down = active & (g > 0), active & (g < 0)
        h_hi = np.where(up & (last_side == 1), 0.5 * h_hi, h_hi)
        h_lo = np.where(down & (last_side == -1), 0.5 * h_lo, h_lo)
        x_lo, h_lo = np.where(up, xs, x_lo), np.where(up, g, h_lo)
        x_hi, h_hi = np.where(down, xs, x_hi), np.where(down, g, h_hi)
        last_side = np.where(up, 1, np.where(down, -1, last_side))
        bracketed = np.isfinite(x_lo) & np.isfinite(x_hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            falsi = x_lo - h_lo * (x_hi - x_lo) / (h_hi - h_lo)
            step = g.copy()  # plain fixed-point step
            if prev_g is not None:
                denom = g - prev_g
                secant = -g * (xs - prev_x) / denom
                good = np.isfinite(secant) & (np.abs(secant) < 2.0) & (np.abs(denom) > 1e-14)
                step = np.where(good, secant, g)
        guess = xs + step
        inside = (guess - x_lo) * (guess - x_hi) < 0
        nxt = np.where(bracketed, np.where(inside & ~np.isfinite(falsi), guess, falsi), guess)
        nxt = np.where(bracketed & ~np.isfinite(nxt), 0.5 * (x_lo + x_hi), nxt)
        prev_x, prev_g = xs, g
        xs = np.where(active, nxt, xs)
    return balance, Z, done, max_iter


def solve_span(case: SpanCase, damper: Damper | None, *, positions_m: tuple[float, ...] | None = None,
               harmonics: int = 1, tol: float = DEFAULT_TOLERANCE, max_iter: int = 40) -> SpanResult:
    """Solve the span without and with the damper model at every frequency of ``case``.

    Parameters
    ----------
    case : SpanCase
    damper : Damper or None
        The damper model (None: the bare span only).  With nonlinear elements its impedance is
        solved by harmonic balance at the clamp amplitude of the balance, iterated to agreement.
    positions_m : tuple of float, optional
        Damper distances from the span ends [m] (default: the case's).
    harmonics : int
        Harmonics of the nonlinear damper's balance.
    tol, max_iter : float, int
        Relative agreement of the clamp amplitude and iteration limit of the nonlinear loop.

    Returns
    -------
    SpanResult
    """
    f = case.frequency_hz
    c = case.conductor
    positions = case.damper_positions_m if positions_m is None else tuple(positions_m)
    if damper is None:
        positions = ()
    bare = solve_balance(case, f)
    x = np.array(positions, dtype=float).reshape(-1, 1) * np.ones_like(f)
    iterations = 0
    converged = np.ones(f.shape, dtype=bool)
    if not positions:
        withd, Z = bare, np.zeros((0, len(f)), dtype=complex)
    else:
        assert damper is not None
        Zlin = np.broadcast_to(linear_impedance(damper, f), x.shape)
        withd, Z = solve_balance(case, f, Zlin, x), Zlin
        if damper.nonlinear:
            def impedance_of(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
                out = [nonlinear_impedance(damper, f, uj, harmonics=harmonics) for uj in u]
                return np.array([z for z, _ in out]), np.array([ok for _, ok in out])

            withd, Z, done, iterations = _iterate(case, f, x, impedance_of, withd, tol=tol,
                                                  max_iter=max_iter)
            converged = done.all(axis=0) | ~withd.balanced
    return SpanResult(
        case=case,
        frequency_hz=f,
        wind_speed_m_s=wind_speed_m_s(f, c.diameter_m, case.wind.strouhal),
        amplitude_bare_m=bare.amplitude_m,
        balanced_bare=bare.balanced,
        amplitude_m=withd.amplitude_m,
        balanced=withd.balanced,
        damper_power_W=withd.damper_power_W,
        clamp_amplitude_m=withd.clamp_amplitude_m,
        impedance_N_s_m=np.asarray(Z),
        yb_pkpk_bare_m=_yb(case, bare.amplitude_m, f),
        yb_pkpk_m=_yb(case, withd.amplitude_m, f),
        strain_pkpk_bare=strain_pkpk_microstrain(case, bare.amplitude_m, f),
        strain_pkpk=strain_pkpk_microstrain(case, withd.amplitude_m, f),
        converged=converged,
        iterations=iterations,
    )


@dataclass(frozen=True, eq=False)
class PositionSweep:
    """Worst case over the frequency range for each damper distance.

    Attributes
    ----------
    position_m : ndarray (p,)
        Distance of the damper(s) from the span-end clamp [m].
    worst_strain_pkpk : ndarray (p,)
        Largest peak-to-peak clamp strain over the frequencies [µε].
    worst_frequency_hz : ndarray (p,)
        Where it occurs.
    strain_pkpk : ndarray (p, n)
        The strain at every position and frequency [µε].
    bare_worst_strain_pkpk : float
        The bare span's worst strain [µε].
    dampers : int
        Number of dampers moved together (one per span end).
    """

    position_m: np.ndarray
    frequency_hz: np.ndarray
    worst_strain_pkpk: np.ndarray
    worst_frequency_hz: np.ndarray
    strain_pkpk: np.ndarray
    bare_worst_strain_pkpk: float
    dampers: int

    @property
    def best_position_m(self) -> float:
        """The distance with the smallest worst-case strain [m]."""
        return float(self.position_m[np.nanargmin(self.worst_strain_pkpk)])


@dataclass(frozen=True)
class SweepProgress:
    """Progress of :func:`iter_position_sweep` (``done`` of ``total`` steps)."""

    done: int
    total: int
    message: str


MAX_SWEEP_POSITIONS = 10_000  # distances in one damper-position sweep


def sweep_positions(start: float, stop: float, step: float) -> np.ndarray:
    """start..stop inclusive in steps [m].

    Raises
    ------
    InputError
        Unless finite 0 < start <= stop and step > 0, or when the sweep would hold more than
        :data:`MAX_SWEEP_POSITIONS` distances (checked before anything is allocated; every
        caller — command line, GUI, scripts — gets the same limit).
    """
    if not (np.isfinite([start, stop, step]).all() and 0 < start <= stop and step > 0):
        raise InputError("the sweep needs finite 0 < from <= to and step > 0", field="positions")
    if (stop - start) / step > MAX_SWEEP_POSITIONS:
        raise InputError(f"the sweep gives more than {MAX_SWEEP_POSITIONS} distances",
                         field="positions")
    n = int(np.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(n)


def iter_position_sweep(case: SpanCase, damper: Damper, positions_m: np.ndarray, *,
                        harmonics: int = 1, tol: float = DEFAULT_TOLERANCE, max_iter: int = 40,
                        table_points: int = 24) -> Iterator[SweepProgress | PositionSweep]:
    """:func:`position_sweep` as a generator: progress, then the :class:`PositionSweep`.

    A nonlinear damper's impedance is tabulated once per frequency on ``table_points`` clamp
    amplitudes (a log ladder from 1e-3 to 2 times the bare span's antinode amplitude) and
    interpolated (cubic) in log u during the iteration (:class:`ImpedanceTable`).
    """
    f = case.frequency_hz
    pos = np.asarray(positions_m, dtype=float)
    n_d = max(1, len(case.damper_positions_m))
    D = case.conductor.diameter_m
    total = (table_points if damper.nonlinear else 0) + 2
    yield SweepProgress(0, total, "bare span")
    bare = solve_balance(case, f)
    bare_strain = strain_pkpk_microstrain(case, bare.amplitude_m, f)
    grid_f = np.broadcast_to(f, (len(pos), len(f)))
    x = np.broadcast_to(pos[:, None], grid_f.shape)
    x = np.broadcast_to(x, (n_d, *grid_f.shape))
    Zlin = np.broadcast_to(linear_impedance(damper, f), x.shape)
    balance = solve_balance(case, grid_f, Zlin, x)
    yield SweepProgress(1, total, "linear damper")
    if damper.nonlinear:
        # the ladder of clamp amplitudes, scaled at each frequency to the bare amplitude
        reference = np.where(bare.balanced, bare.amplitude_m, wind_domain_max(case.wind.model) * D)
        factors = np.geomspace(TABLE_RANGE[0], TABLE_RANGE[1], table_points)
        Z = np.empty((table_points, len(f)), dtype=complex)
        ok = np.empty(Z.shape, dtype=bool)
        for j, g in enumerate(factors):
            Z[j], ok[j] = nonlinear_impedance(damper, f, g * reference, harmonics=harmonics)
            yield SweepProgress(2 + j, total, f"damper impedance at {g:.3g} x the bare amplitude")
        table = ImpedanceTable(f, reference, factors, Z, ok)

        def impedance_of(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return table.at(u), np.ones(u.shape, dtype=bool)

        balance, _, _, _ = _iterate(case, grid_f, x, impedance_of, balance, tol=tol, max_iter=max_iter)
    strain = strain_pkpk_microstrain(case, balance.amplitude_m, grid_f)
    finite = np.where(np.isfinite(strain), strain, -np.inf)
    k = np.argmax(finite, axis=1)
    worst = np.where(np.isfinite(strain).any(axis=1), finite[np.arange(len(pos)), k], np.nan)
    yield SweepProgress(total, total, "done")
    yield PositionSweep(pos, f, worst, f[k], strain, float(np.nanmax(bare_strain))
                        if np.isfinite(bare_strain).any() else float("nan"), n_d)


def position_sweep(case: SpanCase, damper: Damper, positions_m: np.ndarray, **options) -> PositionSweep:
    """The worst clamp strain over the frequency range for each damper distance.

    Every damper of the case (one per span end; one if the case lists none) is moved to each
    distance of ``positions_m`` [m].  Options as :func:`iter_position_sweep`.
    """
    result = None
    for item in iter_position_sweep(case, damper, positions_m, **options):
        result = item
    assert isinstance(result, PositionSweep)
    return result

