"""Local polish with :func:`scipy.optimize.least_squares` and the covariance of the fit.

The Jacobian is computed by central differences; each point the polish tries is evaluated
in one vectorised residual call with its Jacobian's 2k perturbed points, so a step costs
one population evaluation, not two.

Covariance: with J the Jacobian of the weighted residuals at the optimum (N residuals,
k parameters) and ``s^2 = RSS / (N - k)``, ``cov = s^2 (J^T J)^-1`` (pseudo-inverse by
SVD).  Scaling by the residual variance makes the standard errors independent of the
absolute noise weights.  The covariance is computed in search coordinates (log of
positive parameters) and mapped to physical units by the delta method.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

__all__ = ["Covariance", "PolishResult", "covariance", "jacobian", "polish"]

Residuals = Callable[[np.ndarray], np.ndarray]
"""``residuals(Z: (P, k)) -> (P, N)`` in search coordinates."""


@dataclass(frozen=True)
class Covariance:
    """Parameter covariance from the Jacobian.

    Attributes
    ----------
    covariance : numpy.ndarray
        (k, k) covariance in search coordinates.
    standard_errors : numpy.ndarray
        (k,) standard errors in search coordinates.
    correlations : numpy.ndarray
        (k, k) correlation matrix.
    residual_variance : float
        ``s^2 = RSS / (N - k)``.
    dof : int
        ``N - k``.
    rank : int
        Numerical rank of J (< k: some parameters are not identifiable; their standard
        errors are ``inf``).
    """

    covariance: np.ndarray
    standard_errors: np.ndarray
    correlations: np.ndarray
    residual_variance: float
    dof: int
    rank: int


@dataclass(frozen=True)
class PolishResult:
    """Outcome of :func:`polish`.

    Attributes
    ----------
    z : numpy.ndarray
        (k,) optimum in search coordinates.
    rss : float
        Sum of squared residuals there.
    evaluations : int
        Residual evaluations (points, including the Jacobian's).
    success : bool
        :func:`scipy.optimize.least_squares` reported convergence.
    message : str
    """

    z: np.ndarray
    rss: float
    evaluations: int
    success: bool
    message: str


#: relative step of the central differences (times max(1, |z|) in search coordinates)
STEP = 1e-5


def _jacobian_points(z: np.ndarray, bounds: np.ndarray, step: float
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 2k points of :func:`jacobian` at ``z`` and their upper and lower coordinates."""
    z = np.asarray(z, dtype=float)
    k = z.size
    h = step * np.maximum(1.0, np.abs(z))
    lo, hi = bounds[:, 0], bounds[:, 1]
    plus = np.minimum(z + h, hi)
    minus = np.maximum(z - h, lo)
    pts = np.repeat(z[None], 2 * k, axis=0)
    pts[np.arange(k), np.arange(k)] = plus
    pts[k + np.arange(k), np.arange(k)] = minus
    return pts, plus, minus


def _central(r: np.ndarray, plus: np.ndarray, minus: np.ndarray) -> np.ndarray:
    k = plus.size
    return ((r[:k] - r[k:]) / (plus - minus)[:, None]).T


def jacobian(residuals: Residuals, z: np.ndarray, bounds: np.ndarray, step: float = STEP) -> np.ndarray:
    """(N, k) central-difference Jacobian at ``z``; one call with 2k points.

    Steps are mirrored to one side where ``z`` sits on a bound.
    """
    pts, plus, minus = _jacobian_points(z, bounds, step)
    return _central(residuals(pts), plus, minus)


def polish(
    residuals: Residuals,
    z0: np.ndarray,
    bounds: np.ndarray,
    *,
    max_evaluations: int = 200,
    xtol: float = 1e-10,
    ftol: float = 1e-10,
) -> PolishResult:
    """Minimise ``sum(residuals(z)**2)`` from ``z0`` within ``bounds`` (k, 2).

    Uses the trust-region-reflective method; the Jacobian is :func:`jacobian`'s, computed
    in the same residual call as the point it belongs to.
    """
    count = [0]
    # the point and its Jacobian's 2k points in one call: a population's cost is nearly
    # that of its slowest member (harmonic-balance sweeps are solved side by side), so the
    # Jacobian of an accepted step comes almost free; a rejected step wastes 2k members
    last: list[tuple[np.ndarray, np.ndarray]] = []

    def fun(z: np.ndarray) -> np.ndarray:
        pts, plus, minus = _jacobian_points(z, bounds, STEP)
        r = residuals(np.concatenate([z[None], pts]))
        count[0] += 1 + 2 * z.size
        last[:] = [(z.copy(), _central(r[1:], plus, minus))]
        return r[0]

    def jac(z: np.ndarray) -> np.ndarray:
        if last and np.array_equal(last[0][0], z):
            return last[0][1]
        count[0] += 2 * z.size
        return jacobian(residuals, z, bounds)

    lo, hi = bounds[:, 0], bounds[:, 1]
    z0 = np.clip(np.asarray(z0, dtype=float), lo, hi)
    # least_squares needs a strictly feasible start
    span = hi - lo
    z0 = np.clip(z0, lo + 1e-12 * span, hi - 1e-12 * span)
    sol = least_squares(fun, z0, jac=jac, bounds=(lo, hi), method="trf", x_scale="jac",
                        xtol=xtol, ftol=ftol, gtol=1e-12, max_nfev=max_evaluations)
    return PolishResult(sol.x, float(2 * sol.cost), count[0], bool(sol.success),
                        str(sol.message))


def covariance(J: np.ndarray, rss: float, *, rcond: float = 1e-10) -> Covariance:
    """Covariance ``s^2 (J^T J)^-1`` with ``s^2 = rss / (N - k)`` (module docstring)."""
    N, k = J.shape
    dof = max(N - k, 1)
    s2 = rss / dof
    _, sv, vt = np.linalg.svd(J, full_matrices=False)
    keep = sv > rcond * (sv[0] if sv.size else 0.0)
    inv = np.where(keep, 1.0 / np.where(keep, sv, 1.0) ** 2, 0.0)
    cov = (vt.T * inv) @ vt * s2
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    rank = int(np.count_nonzero(keep))
    if rank < k:
        # a direction with no information: the parameters that load on it are unknown
        null = vt[~keep]
        unidentified = np.any(np.abs(null) > 1e-6, axis=0)
        se = np.where(unidentified, np.inf, se)
    with np.errstate(divide="ignore", invalid="ignore"):
        corr = cov / np.outer(se, se)
    corr = np.where(np.isfinite(corr), corr, 0.0)
    np.fill_diagonal(corr, 1.0)
    return Covariance(cov, se, np.clip(corr, -1.0, 1.0), float(s2), int(N - k), rank)
