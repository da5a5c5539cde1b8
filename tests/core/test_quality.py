"""The noise estimate from second differences recovers the known noise of synthetic data."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import sbcore
from sbcore import testing as synthetic
from sbcore.quality import noise_level, robust_sigma

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


@pytest.fixture(scope="module")
def truth() -> synthetic.Truth:
    return synthetic.Truth(sbcore.load_damper(SAMPLE / "sample_half_model.json"))


def test_white_noise_on_a_parabola():
    rng = np.random.default_rng(3)
    x = np.linspace(-1, 1, 5000) ** 2 + 0.05 * rng.standard_normal(5000)
    assert robust_sigma(x) == pytest.approx(0.05, rel=0.05)


def test_outliers_do_not_move_it():
    rng = np.random.default_rng(4)
    x = 0.01 * rng.standard_normal(2000)
    x[::50] += 10.0  # a few sharp features, like resonances
    assert robust_sigma(x) == pytest.approx(0.01, rel=0.15)


def test_too_short():
    assert math.isnan(robust_sigma([1.0, 2.0]))


@pytest.mark.parametrize("sigma", [0.01, 0.03])
def test_recovers_simulated_noise(truth, sigma):
    noise = synthetic.Noise(magnitude_rel=sigma, phase_deg=2.0, calibration_rel=0.0,
                            calibration_phase_deg=0.0)
    test = synthetic.ShakerTest(f_start_hz=5.0, f_stop_hz=80.0, points=600)
    rec = synthetic.simulate(truth, test, rng=11, noise=noise)
    estimates = {e.channel: e for e in noise_level(rec)}
    assert set(estimates) == {"acc1", "acc2", "force"}
    for e in estimates.values():
        assert e.steps == 600
        # transmissibility = sensor / reference: both readings carry the magnitude noise
        assert e.magnitude_rel == pytest.approx(math.sqrt(2) * sigma, rel=0.2)
        assert e.phase_deg == pytest.approx(2.0, rel=0.2)


def test_noise_free_is_far_below(truth):
    noise = synthetic.Noise(1e-6, 1e-6, 0.0, 0.0)
    rec = synthetic.simulate(truth, synthetic.CamTest(0.5, step_hz=0.05), rng=1, noise=noise,
                             force=False)
    for e in noise_level(rec):
        assert e.magnitude_rel < 2e-3
        assert e.channel != "force"
