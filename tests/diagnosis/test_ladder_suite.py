"""The ladder suite's own simulator and error models are right (tests/diagnosis/ladder_suite.py).

The suite is only a proof if its independent simulator is correct: checked against the
modal solver where both apply, against closed-form limits where only it applies (a
rigid resonant part is a point mass, quasi-static base rocking rotates the arm
rigidly, a rigid damper in air feels c v), and time integration against harmonic
balance.  The error models do what they say; the scoring rules judge reports right.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sbcore.hbm.damper import StrandFriction, nonlinear_frequency_response
from sbcore.model import Sensor
from sbcore.parameters import with_parameters
from sbcore.response import frequency_response

from . import ladder_suite as L

F = np.linspace(5.0, 80.0, 40)


def _hm():
    return L.half(L.full_damper())


@pytest.mark.parametrize("clamp", [None, 300.0])
def test_direct_solve_equals_modal_response(clamp: float | None) -> None:
    d = L.full_damper()
    if clamp is not None:
        d = with_parameters(d, {"clamp.rotational_stiffness_Nm_per_rad": clamp})
    acc, force = L.truth_response(L.LadderTruth(d), F, np.ones_like(F))
    r = frequency_response(d, F)
    for k in acc:
        np.testing.assert_allclose(acc[k], r.acceleration[k], rtol=1e-8)
    np.testing.assert_allclose(force, r.force, rtol=1e-8)


def test_rigid_resonant_part_is_a_point_mass() -> None:
    hm = _hm()
    pos = 0.06
    part = L.ResonantPart("large", pos, 0.02, 5000.0, 0.0)
    acc, force = L.truth_response(L.LadderTruth(hm, extras=(part,)), F, np.ones_like(F))
    ref = replace(hm, sensors=hm.sensors + (Sensor("extra", "large", pos, 0.02),))
    r = frequency_response(ref, F)
    for k in acc:
        np.testing.assert_allclose(acc[k], r.acceleration[k], rtol=2e-3)
    np.testing.assert_allclose(force, r.force, rtol=2e-3)


def test_resonant_part_shows_in_every_channel_near_its_frequency() -> None:
    hm = _hm()
    part = L.ResonantPart("large", hm.arms[0].cable.length_m + 0.02, 0.03, 42.0)
    acc, force = L.truth_response(L.LadderTruth(hm, extras=(part,)), F, np.ones_like(F))
    r = frequency_response(hm, F)
    near = np.abs(F - 42.0) < 6
    for k in acc:
        dev = np.abs(acc[k] / r.acceleration[k] - 1)
        assert dev[near].max() > 0.2 and dev[near].max() > 5 * dev[F < 20].max(), k
    assert np.abs(force / r.force - 1)[near].max() > 0.2


def test_quasi_static_base_rocking_rotates_the_arm_rigidly() -> None:
    hm = _hm()
    kappa = 1.0
    f = np.array([0.05])
    acc, _ = L.truth_response(L.LadderTruth(hm, extras=(L.BaseRocking(kappa),)), f, f)
    for s in hm.sensors:
        expected = 1.0 + kappa * s.position_m * hm.arms[0].direction
        np.testing.assert_allclose(acc[s.name], expected, rtol=1e-3)


def test_air_damping_on_a_rigid_damper_is_c_times_velocity() -> None:
    hm = with_parameters(_hm(), {"large.bending_stiffness_Nm2": 1e9})
    c = 2.0
    acc, force = L.truth_response(L.LadderTruth(hm, extras=(L.AirDamping("large", c),)),
                                  F[:5], np.ones(5))
    mass = frequency_response(hm, F[:5]).force.real
    # the clamp must also push the air: F = m a0 + c v0, v0 = a0 / (i w)
    np.testing.assert_allclose(force, mass + c / (2j * np.pi * F[:5]), rtol=1e-4)
    np.testing.assert_allclose(acc["acc2"], 1.0, atol=1e-4)


def test_vanishing_extras_change_nothing() -> None:
    hm = _hm()
    r = frequency_response(hm, F)
    for ex in (L.ResonantPart("large", 0.1, 1e-10, 40.0), L.AirDamping("large", 1e-10),
               L.BaseRocking(1e-10)):
        acc, force = L.truth_response(L.LadderTruth(hm, extras=(ex,)), F, np.ones_like(F))
        np.testing.assert_allclose(force, r.force, rtol=1e-6)
        for k in acc:
            np.testing.assert_allclose(acc[k], r.acceleration[k], rtol=1e-6)


def test_time_integration_agrees_with_harmonic_balance() -> None:
    hm = _hm()
    nl = (StrandFriction("large", 0.35, (0.08, 0.25, 0.7)),)
    f = np.array([8.0, 10.0, 12.0])
    a0 = (2 * np.pi * f) ** 2 * 1.2e-3
    acc, force = L.truth_response(L.LadderTruth(hm, nl), f, a0)
    hb = nonlinear_frequency_response(hm, f, a0, nl, harmonics=5)
    lin = frequency_response(hm, f)
    for k in acc:
        np.testing.assert_allclose(acc[k], hb.acceleration[k], rtol=0.02)
        assert np.max(np.abs(acc[k] / lin.acceleration[k] - 1)) > 0.05  # friction matters
    np.testing.assert_allclose(force, hb.force, rtol=0.02)


def _record(errors: L.ErrorModel, rig: L.Rig, seed: int = 3, artefacts=()):
    hm = _hm()
    return L.simulate_rig(L.LadderTruth(hm), rig, errors, artefacts,
                          np.random.default_rng(seed), hm.sensor_names)


def test_channel_delay_is_a_phase_growing_with_frequency() -> None:
    exact = L.ErrorModel(relative=0.0, phase_deg=0.0, calibration=0.0)
    rig = L.shaker(60)
    a = _record(exact, rig)
    b = _record(replace(exact, delay_s=2e-4), rig)
    for k in a.channels:
        dphi = np.unwrap(np.angle(b.channels[k] / a.channels[k]))
        slope = np.polyfit(2 * np.pi * a.frequency_hz, dphi, 1)[0]
        assert -2e-4 <= slope < 0 and np.allclose(dphi, slope * 2 * np.pi * a.frequency_hz)


def test_reference_noise_is_common_to_every_channel() -> None:
    exact = L.ErrorModel(relative=0.0, phase_deg=0.0, calibration=0.0)
    rig = L.cam(1.0)
    a = _record(exact, rig)
    b = _record(replace(exact, reference_relative=0.03, reference_phase_deg=1.0), rig)
    ta = a.channels["acc1"] / a.channels["acc2"]
    tb = b.channels["acc1"] / b.channels["acc2"]
    np.testing.assert_allclose(ta, tb, rtol=1e-12)  # the ratio of two channels is untouched
    dev = b.transmissibility("acc1") / a.transmissibility("acc1") - 1
    assert 0.01 < np.std(np.abs(dev)) < 0.06


def test_noise_floor_grows_where_the_response_is_small() -> None:
    exact = L.ErrorModel(relative=0.0, phase_deg=0.0, calibration=0.0)
    rig = L.shaker(150)
    a = _record(exact, rig)
    errs = []
    for seed in range(6):
        b = _record(replace(exact, floor=0.02), rig, seed=seed)
        errs.append(np.abs(b.channels["acc2"] / a.channels["acc2"] - 1))
    rel = np.mean(errs, axis=0)
    mag = np.abs(a.channels["acc2"])
    small, large = mag < np.quantile(mag, 0.2), mag > np.quantile(mag, 0.8)
    assert rel[small].mean() > 3 * rel[large].mean()


def test_stated_eccentricity_is_off_but_the_reference_is_right() -> None:
    exact = L.ErrorModel(relative=0.0, phase_deg=0.0, calibration=0.0)
    rig = L.cam(1.0)
    b = _record(replace(exact, eccentricity_error=0.05), rig)
    w = 2 * np.pi * b.frequency_hz
    assert b.eccentricity_mm == 1.0
    np.testing.assert_allclose(b.base_acc_amp_m_s2, w * w * 1.05e-3, rtol=1e-12)


def test_mounting_resonance_touches_one_channel() -> None:
    exact = L.ErrorModel(relative=0.0, phase_deg=0.0, calibration=0.0)
    rig = L.shaker(100)
    art = (L.ChannelArtefact("acc2", "mounting_resonance", 68.0, 0.06),)
    a, b = _record(exact, rig), _record(exact, rig, artefacts=art)
    np.testing.assert_allclose(b.channels["acc1"], a.channels["acc1"], rtol=1e-12)
    dev = np.abs(b.channels["acc2"] / a.channels["acc2"] - 1)
    assert dev[b.frequency_hz > 55].max() > 0.5 and dev[b.frequency_hz < 15].max() < 0.06


def _report(effects, verdict, unexplained=()):
    return {"format": "sbcore-diagnosis/2", "verdict": verdict,
            "effects": [{"effect": e} for e in effects], "unexplained": list(unexplained),
            "baseline": {"error": 0.3}, "best": {"error": 0.02} if effects else None}


def test_scoring_rules() -> None:
    by = {c.name: c for c in L.CASES}
    pair = by["pair_sensor_mass+clamp_compliance"]
    assert L.score(pair, _report(["clamp_compliance", "sensor_mass"], "clamp_compliance")).correct
    s = L.score(pair, _report(["clamp_compliance", "sensor_mass", "damping_law"], "x"))
    assert not s.correct and s.false_alarms == 1
    s = L.score(pair, _report(["sensor_mass"], "sensor_mass"))
    assert not s.correct and s.missed == ("clamp_compliance",)
    two = by["second_sensor_mass"]
    assert not L.score(two, _report(["sensor_mass"], "sensor_mass")).correct
    assert L.score(two, _report(["sensor_mass", "sensor_mass"], "sensor_mass")).correct
    art = by["artefact_mounting_resonance_acc2"]
    region = {"dataset": "x", "channel": "acc2", "f_low_hz": 60.0, "f_high_hz": 75.0}
    assert L.score(art, _report([], "unexplained", [region])).correct
    assert not L.score(art, _report([], "unexplained", [dict(region, channel="acc1")])).correct
    assert not L.score(art, _report([], "none")).correct
    null = by["null_floor"]
    assert L.score(null, _report([], "none")).correct
    assert L.score(null, _report(["sensor_mass"], "sensor_mass")).false_alarms == 1
    # a format /1 report: the verdict is the only effect named
    v1 = {"format": "sbcore-diagnosis/1", "verdict": "missing_arm",
          "baseline": {"error": 0.5}, "best": {"error": 0.4}}
    assert L.score(by["demo_sample_files"], v1).named == ("missing_arm",)


def test_the_suite_covers_what_issue_10_asks() -> None:
    pairs = {frozenset(c.expect.effects) for c in L.CASES if c.kind == "pair"}
    assert len(pairs) == 15  # every pair of the six catalogue effects
    kinds = {c.kind for c in L.CASES}
    assert {"triple", "demo", "second_instance", "outside", "artefact", "null"} <= kinds
    extras = {type(x).__name__ for c in L.CASES if c.truth for x in c.truth.extras}
    assert extras == {"ResonantPart", "AirDamping", "BaseRocking"}
    nulls = [c for c in L.CASES if c.kind == "null"]
    for name in L.ERROR_MODELS:
        assert any(c.errors == L.ERROR_MODELS[name] for c in nulls), name
    assert all(c.expect.channel in (None, *c.model.sensor_names, "force")
               for c in L.CASES if c.expect.unexplained)
