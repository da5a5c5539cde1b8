"""Residuals measured / model per channel."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import sbcore
from sbcore import testing as synthetic
from sbcore.compare import model_residuals, residuals
from sbcore.model import Sensor
from sbcore.response import frequency_response

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


@pytest.fixture(scope="module")
def damper() -> sbcore.Damper:
    return sbcore.load_damper(SAMPLE / "sample_half_model.json")


def _exact(damper):
    noise = synthetic.Noise(0.0, 0.0, 0.0, 0.0)
    return synthetic.simulate(synthetic.Truth(damper), synthetic.ShakerTest(points=40), rng=0,
                              noise=noise)


def test_zero_for_the_true_model(damper):
    rec = _exact(damper)
    res = model_residuals(rec, damper)
    assert [r.channel for r in res] == ["acc1", "acc2", "force"]
    for r in res:
        np.testing.assert_allclose(r.magnitude_db, 0.0, atol=1e-9)
        np.testing.assert_allclose(r.phase_deg, 0.0, atol=1e-7)
        np.testing.assert_array_equal(r.frequency_hz, rec.frequency_hz)
        assert r.rms_db == pytest.approx(0.0, abs=1e-9)


def test_known_gain_and_phase(damper):
    rec = _exact(damper)
    gain = 2.0 * np.exp(1j * np.deg2rad(170.0))
    scaled = type(rec)(rec.frequency_hz, rec.base_acc_amp_m_s2,
                       {k: v * gain for k, v in rec.channels.items()}, force=rec.force / gain,
                       test=rec.test)
    res = {r.channel: r for r in residuals(scaled, frequency_response(damper,
                                                                        rec.frequency_hz))}
    np.testing.assert_allclose(res["acc1"].magnitude_db, 20 * np.log10(2.0), rtol=1e-9)
    np.testing.assert_allclose(res["acc2"].phase_deg, 170.0, atol=1e-7)
    np.testing.assert_allclose(res["force"].magnitude_db, -20 * np.log10(2.0), rtol=1e-9)
    np.testing.assert_allclose(res["force"].phase_deg, -170.0, atol=1e-7)


def test_phase_wrapped(damper):
    rec = _exact(damper)
    flipped = type(rec)(rec.frequency_hz, rec.base_acc_amp_m_s2,
                        {k: -v for k, v in rec.channels.items()}, test=rec.test)
    for r in model_residuals(flipped, damper):
        assert np.all((r.phase_deg > -180.0) & (r.phase_deg <= 180.0))
        np.testing.assert_allclose(np.abs(r.phase_deg), 180.0, atol=1e-7)


def test_sensor_unknown_to_model_skipped_and_wrong_grid_refused(damper):
    rec = _exact(damper)
    smaller = sbcore.Damper(damper.name, damper.clamp, damper.arms,
                            (Sensor("acc1", damper.arms[0].name, 0.03),))
    assert [r.channel for r in model_residuals(rec, smaller)] == ["acc1", "force"]
    with pytest.raises(ValueError, match="frequencies"):
        residuals(rec, frequency_response(damper, rec.frequency_hz[:-1]))
