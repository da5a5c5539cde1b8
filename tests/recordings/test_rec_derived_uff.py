"""Derived quantities, resonance estimates on synthetic SDOF data, UFF 58 transmissibility."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.errors import RecordingError
from sbcore.recordings import SteppedSine, parse_steppedsine
from sbcore.recordings.resonance import estimate_resonances, fit_sdof
from sbcore.recordings.uff import (
    load_steppedsine_uff,
    read_uff_sets,
    read_uff_transmissibility,
    save_steppedsine_uff,
    write_uff_transmissibility,
)

from .conftest import GOOD


def _sdof(f, fn, zeta):
    r = f / fn
    return (1 + 2j * zeta * r) / (1 - r**2 + 2j * zeta * r)


def test_derived_quantities_follow_the_stated_conventions():
    f = np.array([2.0, 4.0])
    base = np.array([3.0, 5.0])
    mass = 0.7  # a rigid mass: F = m a0, in phase with the base acceleration
    rec = SteppedSine(f, base, {"acc1": 2 * base * np.exp(1j * 0.1)}, force=mass * base)
    w = 2 * np.pi * f
    np.testing.assert_allclose(rec.transmissibility("acc1"), 2 * np.exp(1j * 0.1))
    np.testing.assert_allclose(rec.force_per_base_acceleration(), mass)
    np.testing.assert_allclose(rec.base_velocity_m_s(), base / (1j * w))
    np.testing.assert_allclose(rec.base_displacement_amp_m(), base / w**2)
    np.testing.assert_allclose(rec.impedance_N_s_m(), 1j * w * mass)  # Z = F / v0 = i w m
    np.testing.assert_allclose(rec.dissipated_power_W(), 0.0, atol=1e-15)  # a mass dissipates nothing
    damper_c = 4.0  # a dashpot to ground: F = c v0 -> P = 1/2 c |v0|^2
    v0 = rec.base_velocity_m_s()
    dashpot = SteppedSine(f, base, {}, force=damper_c * v0)
    np.testing.assert_allclose(dashpot.dissipated_power_W(), 0.5 * damper_c * np.abs(v0) ** 2)
    np.testing.assert_allclose(dashpot.impedance_N_s_m(), damper_c)
    with pytest.raises(RecordingError, match="no force channel"):
        SteppedSine(f, base, {"a": [1, 1]}).impedance_N_s_m()
    cam = parse_steppedsine(GOOD)
    np.testing.assert_allclose(cam.base_displacement_amp_m(), 0.5e-3, rtol=0.01)


@pytest.mark.parametrize("fn,zeta", [(8.0, 0.01), (10.0, 0.02), (13.0, 0.06)])
def test_resonance_estimates_on_sdof(fn, zeta):
    fine = np.arange(5.0, 17.0, 0.01)
    rec = SteppedSine(fine, np.ones(fine.size), {"acc1": _sdof(fine, fn, zeta)})
    (e,) = estimate_resonances(rec)
    assert e.channel == "acc1"
    assert e.fit_frequency_hz == pytest.approx(fn, rel=1e-6)
    assert e.fit_damping_ratio == pytest.approx(zeta, rel=1e-4)
    assert e.peak_frequency_hz == pytest.approx(fn, rel=2 * zeta**2 + 1e-3)
    assert e.half_power_damping_ratio == pytest.approx(zeta, rel=0.05)
    assert e.peak_magnitude == pytest.approx(np.sqrt(1 + 4 * zeta**2) / (2 * zeta), rel=0.02)


def test_resonance_fit_works_on_coarse_sweep_down_with_noise():
    f = np.arange(17.0, 4.99, -0.25)
    rng = np.random.default_rng(5)
    t = _sdof(f, 9.9, 0.03) * (1 + 0.002 * rng.normal(size=f.size))
    rec = SteppedSine(f, np.ones(f.size), {"tip": t})
    (e,) = estimate_resonances(rec)
    assert e.fit_frequency_hz == pytest.approx(9.9, rel=2e-3)
    assert e.fit_damping_ratio == pytest.approx(0.03, rel=0.05)
    assert e.frequency_hz == e.fit_frequency_hz and e.damping_ratio == e.fit_damping_ratio


def test_two_peaks_and_force_channel():
    f = np.arange(3.0, 40.0, 0.05)
    t = _sdof(f, 8.0, 0.02) + 0.5 * (_sdof(f, 25.0, 0.02) - 1)
    rec = SteppedSine(f, np.ones(f.size), {"acc1": t}, force=0.3 * t)
    estimates = estimate_resonances(rec)
    by_channel = {}
    for e in estimates:
        by_channel.setdefault(e.channel, []).append(e)
    assert set(by_channel) == {"acc1", "force"}
    assert [round(e.frequency_hz) for e in by_channel["acc1"]] == [8, 25]
    assert by_channel["acc1"][0].damping_ratio == pytest.approx(0.02, rel=0.1)


def test_fit_sdof_rejects_nonsense():
    assert fit_sdof(np.array([1.0, 2.0]), np.array([1, 2], dtype=complex)) is None
    assert fit_sdof(np.linspace(1, 2, 6), np.ones(6, dtype=complex)) is None


def test_no_peak_in_range():
    f = np.linspace(1, 3, 20)
    rec = SteppedSine(f, np.ones(20), {"acc1": _sdof(f, 10.0, 0.02)})
    assert estimate_resonances(rec) == ()


def test_uff_transmissibility_round_trip_sweep_down(tmp_path):
    f = np.arange(12.0, 4.99, -0.25)
    base = 0.5e-3 * (2 * np.pi * f) ** 2
    t1, t2 = _sdof(f, 9.0, 0.03), _sdof(f, 9.0, 0.03) * 1.3 * np.exp(-0.2j)
    rec = SteppedSine(f, base, {"acc1": t1 * base, "acc2": t2 * base}, force=(0.8 + 0.1j) * base,
                      test="cam", eccentricity_mm=0.5, source="cam_0p5mm.csv")
    path = tmp_path / "cam.uff"
    save_steppedsine_uff(rec, path)
    sets = read_uff_sets(path)
    assert {s["func_type"] for s in sets} == {4, 0}
    assert all(np.all(np.diff(s["x"]) > 0) for s in sets)  # ascending for other tools
    frf = [s for s in sets if s["func_type"] == 4 and s["rsp_ent_name"] == "acc1"][0]
    assert frf["ordinate_spec_data_type"] == 12 and frf["orddenom_spec_data_type"] == 12
    data = read_uff_transmissibility(path)
    np.testing.assert_allclose(data.frequency_hz, f, rtol=1e-12)
    np.testing.assert_allclose(data.transmissibility["acc1"], t1, rtol=1e-6)
    back = load_steppedsine_uff(path)
    assert back.sweep_direction == "down" and back.test == "cam"
    assert back.eccentricity_mm == 0.5
    np.testing.assert_allclose(back.channels["acc2"], rec.channels["acc2"], rtol=1e-6)
    np.testing.assert_allclose(back.force, rec.force, rtol=1e-6)


def test_uff_modelled_transmissibility_even_spacing(tmp_path):
    f = np.linspace(5, 17, 49)
    model = {"acc1": _sdof(f, 10.0, 0.05)}
    path = tmp_path / "model.uff"
    write_uff_transmissibility(path, f, model, description="model prediction")
    (s,) = read_uff_sets(path)
    assert s["abscissa_spacing"] == 1 and s["abscissa_inc"] == pytest.approx(0.25)
    data = read_uff_transmissibility(path)
    assert data.description == "model prediction" and data.base_acc_amp_m_s2 is None
    np.testing.assert_allclose(data.transmissibility["acc1"], model["acc1"], rtol=1e-6)
    with pytest.raises(RecordingError, match="no base acceleration"):
        load_steppedsine_uff(path)
    with pytest.raises(RecordingError, match="longer than the 10 characters"):
        write_uff_transmissibility(tmp_path / "x.uff", f, {"a_very_long_name": model["acc1"]})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.uff"]
