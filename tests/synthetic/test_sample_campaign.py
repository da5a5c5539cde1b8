"""The bundled sample campaign: loads, matches the spec, and shows its concealed physics."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sbcore.modelfile import load_damper
from sbcore.recordings import estimate_resonances, load_recording, load_steppedsine
from sbcore.response import frequency_response

SAMPLES = Path(__file__).resolve().parents[2] / "sample_data"
ECC = (0.25, 0.5, 0.75, 1.25, 1.5)



def test_cam_tests_follow_the_paper_protocol():
    model = load_damper(SAMPLES / "sample_half_model.json")
    for e in ECC:
        rec = load_steppedsine(SAMPLES / f"cam_{str(e).replace('.', 'p')}mm.csv", model)
        assert rec.test == "cam" and rec.eccentricity_mm == e
        np.testing.assert_allclose(rec.frequency_hz, np.arange(5, 17.001, 0.25))
        assert set(rec.channel_names) == {"acc1", "acc2"}
        # the base displacement is the eccentricity, within the reference's noise
        disp = rec.base_displacement_amp_m() * 1e3
        assert np.median(np.abs(disp / e - 1)) < 0.03


def test_shaker_test_holds_about_0p1_m_s_and_records_force():
    rec = load_steppedsine(SAMPLES / "shaker_0p1ms.csv")
    assert rec.test == "shaker" and rec.force is not None and rec.n_steps == 150
    assert rec.frequency_hz[0] == pytest.approx(5) and rec.frequency_hz[-1] == pytest.approx(80)
    v = rec.base_velocity_m_s()
    assert np.all(np.abs(np.abs(v) / 0.1 - 1) < 0.1)


def test_resonance_falls_and_damping_changes_with_eccentricity():
    peaks = []
    for e in ECC:
        rec = load_steppedsine(SAMPLES / f"cam_{str(e).replace('.', 'p')}mm.csv")
        est = max(estimate_resonances(rec, "acc2"), key=lambda r: r.peak_magnitude)
        peaks.append((est.frequency_hz, est.damping_ratio))
    f = np.array([p[0] for p in peaks])
    zeta = np.array([p[1] for p in peaks])
    assert f[-1] < 0.95 * f[0]  # strand friction softens the cable
    assert np.all(np.diff(f) < 0.05)  # no rise beyond the noise
    assert abs(zeta[-1] / zeta[0] - 1) > 0.1


def test_force_shows_the_arm_the_half_model_lacks():
    rec = load_steppedsine(SAMPLES / "shaker_0p1ms.csv")
    half = load_damper(SAMPLES / "sample_half_model.json")
    full = load_damper(SAMPLES / "sample_damper.json")
    measured = np.abs(rec.force_per_base_acceleration())
    err_half = np.median(np.abs(np.abs(frequency_response(half, rec.frequency_hz).force) / measured - 1))
    err_full = np.median(np.abs(np.abs(frequency_response(full, rec.frequency_hz).force) / measured - 1))
    assert err_full < 0.5 * err_half


def test_raw_time_histories_reduce_to_the_stepped_sine_recording():
    raw = load_recording(SAMPLES / "raw" / "cam_0p5mm_timehistory.csv")
    rec = load_steppedsine(SAMPLES / "cam_0p5mm.csv")
    np.testing.assert_allclose(raw.frequency_hz, rec.frequency_hz, rtol=1e-5)
    for name in ("acc1", "acc2"):
        np.testing.assert_allclose(raw.channels[name], rec.channels[name], rtol=0.01)


def test_the_concealed_truth_is_kept_apart():
    truth = json.loads((SAMPLES / "concealed" / "truth.json").read_text())
    assert truth["truth_model"]["format"] == "sbcore-damper/1"
    assert len(truth["truth_model"]["arms"]) == 2
    # nothing in the recordings' metadata gives it away
    for path in SAMPLES.glob("*.csv"):
        text = path.read_text().lower()
        assert "friction" not in text and "truth" not in text
