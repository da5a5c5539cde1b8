"""Reference steady states by direct time integration (scipy ``solve_ivp``).

Used to validate the harmonic balance and as the benchmark's reference.  The system is
integrated period by period until the fundamental harmonic of every DOF changes by less than
``rtol_steady`` between successive blocks of periods; the harmonics of the last period are
returned.  Hysteretic damping D has no time-domain counterpart and is refused; use viscous C.

Jenkins elements are integrated with their force as a state, f' = k x' while sticking
(|f| < F_s or f x' <= 0) and f' = 0 while slipping; the adaptive step control of the
integrator resolves the stick--slip switches.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .aft import FourierBasis
from .system import CoulombFriction, CubicSpring, Jenkins, System, direction_vector

__all__ = ["SteadyState", "steady_state"]


@dataclass(frozen=True)
class SteadyState:
    """Result of :func:`steady_state`.

    Attributes
    ----------
    omega : float
        Excitation frequency [rad/s].
    coefficients : ndarray (2H+1, n)
        Harmonic coefficients of the last period (ordering of :mod:`sbcore.hbm.aft`).
    periods : int
        Periods integrated.
    settled : bool
        The steady-state criterion was met within ``max_periods``.
    """

    omega: float
    coefficients: np.ndarray
    periods: int
    settled: bool

    def harmonic(self, k: int = 1) -> np.ndarray:
        """Complex amplitude (n,) of harmonic k."""
        return self.coefficients[2 * k - 1] - 1j * self.coefficients[2 * k]


def _rhs_factory(system: System, omega: float):
    n = system.n
    Minv = np.linalg.inv(system.M)
    K, C, F = system.K, system.C, system.force
    cub = [e for e in system.elements if isinstance(e, CubicSpring)]
    fri = [e for e in system.elements if isinstance(e, CoulombFriction)]
    jen = [e for e in system.elements if isinstance(e, Jenkins)]
    Wc = np.array([direction_vector(e, n) for e in cub]).reshape(-1, n)
    k3 = np.array([e.k3 for e in cub])
    Wf = np.array([direction_vector(e, n) for e in fri]).reshape(-1, n)
    fs = np.array([e.slip_force for e in fri])
    ve = np.array([e.velocity_scale for e in fri], dtype=float)
    Wj = np.array([direction_vector(e, n) for e in jen]).reshape(-1, n)
    kj = np.array([e.stiffness for e in jen])
    sj = np.array([e.slip_force for e in jen])
    mj = len(jen)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        q, v, fj = y[:n], y[n:2 * n], y[2 * n:]
        load = F.real * np.cos(omega * t) - F.imag * np.sin(omega * t) - K @ q - C @ v
        if cub:
            load -= Wc.T @ (k3 * (Wc @ q) ** 3)
        if fri:
            load -= Wf.T @ (fs * np.tanh((Wf @ v) / ve))
        dfj = np.zeros(mj)
        if mj:
            fc = np.clip(fj, -sj, sj)
            load -= Wj.T @ fc
            xd = Wj @ v
            slipping = (np.abs(fj) >= sj) & (fj * xd > 0)
            dfj = np.where(slipping, 0.0, kj * xd)
        return np.concatenate([v, Minv @ load, dfj])

    return rhs, mj


def steady_state(system: System, omega: float, *, harmonics: int = 5, initial: np.ndarray | None = None,
                 block_periods: int = 20, max_periods: int = 2000, rtol_steady: float = 1e-6,
                 method: str = "RK45", rtol: float = 1e-9, atol: float | None = None,
                 samples: int = 256) -> SteadyState:
    """Integrate to the periodic steady state and return its harmonics.

    Parameters
    ----------
    system : System
        Must not have hysteretic damping D.
    omega : float
        Excitation frequency [rad/s].
    harmonics : int
        Harmonics to extract from the last period.
    initial : ndarray (2H'+1, n) or None
        Harmonic coefficients (e.g. a harmonic-balance solution) from which the initial state
        is taken; None starts at rest.  Selects the branch in a multi-valued region.
    block_periods : int
        Periods per convergence check.
    max_periods : int
        Upper limit on the periods integrated.
    rtol_steady : float
        Steady state when the fundamental changes by less than this (relative to its maximum).
    method, rtol, atol : str, float, float
        ``solve_ivp`` settings; atol defaults to 1e-10 times the linear response amplitude.
    samples : int
        Samples of the last period used for the Fourier analysis.
    """
    if system.D is not None and (callable(system.D) or np.any(system.D)):
        raise ValueError("time integration needs viscous damping; D has no time-domain form")
    if any(isinstance(e, CoulombFriction) and e.exact for e in system.elements):
        raise ValueError("steady_state needs a smooth law: give CoulombFriction a velocity_scale, "
                         "or use sbcore.hbm.timeint.periodic_steady_state for exact friction")
    n = system.n
    rhs, mj = _rhs_factory(system, omega)
    T = 2 * np.pi / omega
    if initial is None:
        y0 = np.zeros(2 * n + mj)
    else:
        a = np.asarray(initial, dtype=float)
        Hs = (a.shape[0] - 1) // 2
        k = np.arange(1, Hs + 1)
        q0 = a[0] + a[1::2].sum(axis=0)
        v0 = omega * (k[:, None] * a[2::2]).sum(axis=0)
        y0 = np.concatenate([q0, v0, np.zeros(mj)])
    if atol is None:
        amp = float(np.max(np.abs(system.linear_response(omega)))) or 1.0
        atol = 1e-10 * amp * max(1.0, omega)
    basis = FourierBasis.create(harmonics, samples)
    t0, periods = 0.0, 0
    prev = None
    coeffs = np.zeros((2 * harmonics + 1, n))
    settled = False
    while periods < max_periods:
        t1 = t0 + block_periods * T
        t_eval = t1 - T + T * np.arange(samples + 1) / samples
        sol = solve_ivp(rhs, (t0, t1), y0, method=method, rtol=rtol, atol=atol, t_eval=t_eval,
                        max_step=T / 16)
        if not sol.success:
            raise RuntimeError(f"time integration failed: {sol.message}")
        y0 = sol.y[:, -1]
        coeffs = basis.P @ sol.y[:n, :samples].T
        periods += block_periods
        t0 = t1
        fund = coeffs[1] - 1j * coeffs[2]
        if prev is not None:
            change = np.max(np.abs(fund - prev)) / max(np.max(np.abs(fund)), 1e-300)
            if change < rtol_steady:
                settled = True
                break
        prev = fund
    return SteadyState(float(omega), coeffs, periods, settled)
