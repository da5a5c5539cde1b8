"""The polish evaluates each point with its Jacobian's points in one call: the same path
as a step-by-step least-squares run with central differences, in about half the calls."""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from sbcore.fitting.polish import jacobian, polish

_T = np.linspace(0.0, 2.0, 25)
BOUNDS = np.array([[0.1, 10.0], [0.01, 5.0], [-1.0, 1.0]])


_TARGET = 2.0 * np.exp(-0.7 * _T) + 0.3 + 0.01 * np.random.default_rng(2).normal(size=_T.size)


def _residuals(Z: np.ndarray) -> np.ndarray:
    """(P, 25) residuals of ``a exp(-b t) + c`` against a fixed noisy curve; row by row,
    so a row's values do not depend on the other rows of the call."""
    return np.stack([z[0] * np.exp(-z[1] * _T) + z[2] - _TARGET for z in np.atleast_2d(Z)])


class _Counted:
    def __init__(self) -> None:
        self.calls = 0
        self.points = 0

    def __call__(self, Z: np.ndarray) -> np.ndarray:
        self.calls += 1
        self.points += len(Z)
        return _residuals(Z)


def _reference(z0: np.ndarray, counted: _Counted) -> np.ndarray:
    """The straightforward polish: one call for the point, another for its Jacobian."""
    lo, hi = BOUNDS[:, 0], BOUNDS[:, 1]
    sol = least_squares(lambda z: counted(z[None])[0], z0,
                        jac=lambda z: jacobian(counted, z, BOUNDS), bounds=(lo, hi),
                        method="trf", x_scale="jac", xtol=1e-10, ftol=1e-10, gtol=1e-12,
                        max_nfev=200)
    return sol.x


def test_polish_takes_the_reference_path_in_about_half_the_calls() -> None:
    z0 = np.array([1.0, 2.0, 0.0])
    merged, reference = _Counted(), _Counted()
    result = polish(merged, z0, BOUNDS)
    z_reference = _reference(z0, reference)
    np.testing.assert_array_equal(result.z, z_reference)  # the same steps, bit for bit
    np.testing.assert_allclose(result.z, [2.0, 0.7, 0.3], rtol=0.05, atol=0.02)
    assert result.success
    assert merged.calls <= 0.6 * reference.calls  # one call per step, not two
    assert result.evaluations == merged.points


def test_a_start_on_a_bound_is_polished_inside_them() -> None:
    z0 = BOUNDS[:, 1].copy()  # every parameter on its upper bound
    seen: list[np.ndarray] = []

    def recorded(Z: np.ndarray) -> np.ndarray:
        seen.append(np.array(Z))
        return _residuals(Z)

    result = polish(recorded, z0, BOUNDS)
    every = np.concatenate(seen)
    assert np.all(every >= BOUNDS[:, 0]) and np.all(every <= BOUNDS[:, 1])
    np.testing.assert_allclose(result.z, [2.0, 0.7, 0.3], rtol=0.05, atol=0.02)
