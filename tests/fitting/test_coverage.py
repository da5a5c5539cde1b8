"""The standard errors cover the truth at the stated rate over repeated noise seeds."""

from __future__ import annotations

import numpy as np

from sbcore.fitting import fit
from sbcore.fitting.polish import covariance, jacobian, polish

from .synthetic import cam_campaign, half_model

Z95 = 1.959964


def test_covariance_matches_known_linear_least_squares():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(50, 3))
    sigma = 0.3
    y = A @ np.array([1.0, -2.0, 0.5]) + rng.normal(0, sigma, 50)
    theta, *_ = np.linalg.lstsq(A, y, rcond=None)
    r = y - A @ theta
    cov = covariance(A, float(r @ r))
    exact = (r @ r) / (50 - 3) * np.linalg.inv(A.T @ A)
    np.testing.assert_allclose(cov.covariance, exact, rtol=1e-10)
    np.testing.assert_allclose(cov.standard_errors, np.sqrt(np.diag(exact)), rtol=1e-10)
    assert cov.rank == 3 and cov.dof == 47


def test_unidentifiable_parameter_has_infinite_standard_error():
    J = np.c_[np.ones(10), np.arange(10.0), np.zeros(10)]
    cov = covariance(J, 1.0)
    assert cov.rank == 2 and np.isinf(cov.standard_errors[2])
    assert np.all(np.isfinite(cov.standard_errors[:2]))


def test_coverage_on_nonlinear_least_squares():
    """y = a exp(-b t) + c with Gaussian noise: 95 % intervals cover ~95 % of the time."""
    t = np.linspace(0, 4, 40)
    truth = np.array([2.0, 1.3, 0.4])
    bounds = np.array([[0.1, 10.0], [0.1, 10.0], [-5.0, 5.0]])
    hits, trials = np.zeros(3), 300
    for seed in range(trials):
        rng = np.random.default_rng(seed)
        y = truth[0] * np.exp(-truth[1] * t) + truth[2] + rng.normal(0, 0.05, t.size)

        def res(Z, y=y):
            return Z[:, :1] * np.exp(-Z[:, 1:2] * t) + Z[:, 2:3] - y

        p = polish(res, np.array([1.0, 1.0, 0.0]), bounds)
        J = jacobian(res, p.z, bounds)
        se = covariance(J, p.rss).standard_errors
        hits += np.abs(p.z - truth) <= Z95 * se
    rate = hits / trials
    assert np.all(rate > 0.92) and np.all(rate < 0.98), rate


def test_coverage_of_fitted_damper_parameters():
    """Fits of noisy cam campaigns: |estimate - truth| <= 1.96 SE about 95 % of the time."""
    truth = {"large.bending_stiffness_Nm2": 1.62, "large.eta_i_rad_s": 4.4}
    model = half_model(*truth.values())
    trials, hits, total = 60, 0, 0
    for seed in range(trials):
        recs = cam_campaign(model, seed=1000 + seed, magnitude_noise=0.03, phase_noise_deg=1.5)
        r = fit(half_model(), recs, seed=seed, generations=25)
        for name, value in truth.items():
            total += 1
            hits += abs(r.parameters[name] - value) <= Z95 * r.standard_errors[name]
    rate = hits / total
    assert 0.88 <= rate <= 0.995, rate
