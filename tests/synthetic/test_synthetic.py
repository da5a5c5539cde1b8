"""The truth simulator: noise-free recordings equal the model; errors have the stated size."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.modelfile import load_damper
from sbcore.response import frequency_response
from sbcore.testing import CamTest, Noise, ShakerTest, Truth, base_excitation, simulate

from ..core.models import asymmetric

QUIET = Noise(0.0, 0.0, 0.0, 0.0)


def test_noise_free_cam_recording_is_the_linear_response_times_omega_squared_e():
    d = asymmetric()
    rec = simulate(Truth(d), CamTest(0.75), rng=0, noise=QUIET)
    f = np.arange(5.0, 17.0001, 0.25)
    np.testing.assert_allclose(rec.frequency_hz, f)
    np.testing.assert_allclose(rec.base_acc_amp_m_s2, (2 * np.pi * f) ** 2 * 0.75e-3)
    r = frequency_response(d, f)
    for name in d.sensor_names:
        np.testing.assert_allclose(rec.transmissibility(name), r.acceleration[name], rtol=1e-12)
    np.testing.assert_allclose(rec.force_per_base_acceleration(), r.force, rtol=1e-12)
    assert rec.test == "cam" and rec.eccentricity_mm == 0.75


def test_sweep_down_keeps_its_direction():
    rec = simulate(Truth(asymmetric()), CamTest(0.5, direction="down"), rng=0)
    assert rec.sweep_direction == "down" and rec.frequency_hz[0] == pytest.approx(17.0)


def test_shaker_holds_clamp_velocity_near_target():
    test = ShakerTest(clamp_velocity_m_s=0.1)
    rec = simulate(Truth(load_damper("sample_data/sample_damper.json")), test, rng=0, noise=QUIET)
    v = rec.base_acc_amp_m_s2 / (2 * np.pi * rec.frequency_hz)
    assert rec.frequency_hz.size == 150
    assert np.all(np.abs(v / 0.1 - 1) < 0.07) and np.std(v / 0.1 - 1) > 0.005
    np.testing.assert_allclose(base_excitation(test, rec.frequency_hz), rec.base_acc_amp_m_s2)


def test_measurement_errors_have_the_stated_size():
    d = asymmetric()
    noise = Noise(magnitude_rel=0.02, phase_deg=1.0, calibration_rel=0.0, calibration_phase_deg=0.0)
    test = ShakerTest(points=2000)
    rec = simulate(Truth(d), test, rng=7, noise=noise)
    clean = simulate(Truth(d), test, rng=7, noise=QUIET)
    ratio = rec.channels["acc1"] / clean.channels["acc1"]
    assert np.std(np.abs(ratio)) == pytest.approx(0.02, rel=0.1)
    assert np.degrees(np.std(np.angle(ratio))) == pytest.approx(1.0, rel=0.1)


def test_same_seed_same_recording_and_different_seed_differs():
    d = asymmetric()
    a = simulate(Truth(d), CamTest(0.5), rng=3)
    b = simulate(Truth(d), CamTest(0.5), rng=3)
    c = simulate(Truth(d), CamTest(0.5), rng=4)
    assert a == b
    assert not np.allclose(a.channels["acc1"], c.channels["acc1"])
