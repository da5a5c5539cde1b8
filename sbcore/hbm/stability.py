"""Stability of periodic solutions by Hill's method.

A perturbation p(t) = e^{lambda t} sum_k (...) of the periodic solution obeys, in the
coefficient space of :mod:`sbcore.hbm.aft` (d/dt -> Omega nabla + lambda),

    (Delta2 lambda^2 + Delta1 lambda + J) v = 0,
    Delta2 = I (x) M,   Delta1 = 2 Omega nabla (x) M + I (x) C + J_v,

with J = dR/dQ the HB Jacobian and J_v the velocity part of the nonlinear forces.  Of the
2 n (2H+1) eigenvalues the 2 n with the smallest |Im lambda| approximate the Floquet exponents
(Lazarus & Thomas 2010); the solution is asymptotically stable when all have Re lambda < 0.
Hysteretic damping D has no time-domain counterpart and enters only through J (its
frequency-domain value), which is the usual approximation.
"""

from __future__ import annotations

import numpy as np

from .residual import HarmonicProblem

__all__ = ["floquet_exponents", "hill_stable"]


def floquet_exponents(problem: HarmonicProblem, X: np.ndarray, omega: float) -> np.ndarray:
    """The 2n Hill eigenvalues with smallest |Im| (approximate Floquet exponents) [1/s]."""
    n, nc = problem.n, problem.nc
    sysm = problem.system
    _, J, _ = problem.evaluate(X, omega)
    eye = np.eye(nc)
    D2 = np.kron(eye, sysm.M)
    D1 = 2.0 * omega * np.kron(problem.basis.nabla, sysm.M) + np.kron(eye, sysm.C)
    if problem.groups:
        D1 = D1 + problem.velocity_jacobian(X, omega)
    size = problem.size
    try:
        inv = np.linalg.inv(D2)
        A = np.block([[np.zeros((size, size)), np.eye(size)], [-inv @ J, -inv @ D1]])
        lam = np.linalg.eigvals(A)
    except np.linalg.LinAlgError:
        import scipy.linalg as sla

        A = np.block([[np.zeros((size, size)), np.eye(size)], [-J, -D1]])
        B = np.block([[np.eye(size), np.zeros((size, size))], [np.zeros((size, size)), D2]])
        lam = sla.eigvals(A, B)
        lam = lam[np.isfinite(lam)]
    order = np.argsort(np.abs(lam.imag), kind="stable")
    return lam[order[: 2 * n]]


def hill_stable(problem: HarmonicProblem, X: np.ndarray, omega: float, tol: float = 1e-9) -> bool:
    """True when every selected Floquet exponent has Re lambda <= tol * Omega."""
    lam = floquet_exponents(problem, X, omega)
    return bool(np.all(lam.real <= tol * abs(omega)))
