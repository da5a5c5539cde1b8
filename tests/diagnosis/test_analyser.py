"""The ninth holdout's FFT-analyser simulator and truth laws (:mod:`.ladder_holdout9`)
against what they are meant to do."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from sbcore.model import ConstantDamping
from sbcore.parameters import with_parameters

from . import ladder_suite as L
from .exact_beam import ClampLoss, exact_response
from .ladder_holdout4 import _law
from .ladder_holdout9 import (
    Analyser,
    PowerLawDamping,
    clipped_fundamental,
    power_law_thresholds,
    simulate,
    slender,
    spread_mass,
    stubby,
)

#: an analyser without noise, calibration, coupling, bias or clock error
QUIET = Analyser(noise_of_range=0.0, reference_noise_of_range=0.0, calibration=0.0,
                 coupling_hz=(1e-6, 1e-6), eccentricity_bias=0.0, clock_error=0.0)


def test_h1_is_biased_low_by_the_reference_noise_as_theory_says():
    """E[sum(y x*) / sum(|x|^2)] -> H |a|^2 / (|a|^2 + s^2) for many averages, with s the
    reference noise's rms: a cam's low frequencies (small reference) read low."""
    truth = L.LadderTruth(slender())
    rig = L.Rig("cam", 0.7, (4.5, 20.0, 0.25), force=False)
    an = replace(QUIET, averages=4000, reference_noise_of_range=0.02, line_hz=1e-9)
    rec = simulate(truth, rig, an, (), (), np.random.default_rng(3), ("p_cab",))
    f = rig.frequencies()
    a0 = rig.base_acceleration(f)
    acc, _ = exact_response(truth.damper, f)
    got = np.abs(rec.channels["p_cab"] / rec.base_acc_amp_m_s2 / acc["p_cab"])
    s2 = (0.02 * an.range_margin * a0.max()) ** 2
    want = a0 ** 2 / (a0 ** 2 + s2)
    assert want[0] < 0.95  # the test has a bias to see
    np.testing.assert_allclose(got, want, atol=0.01)
    # the reported base acceleration (the autospectrum's) is biased high the same way
    np.testing.assert_allclose(rec.base_acc_amp_m_s2, np.sqrt(a0 ** 2 + s2), rtol=0.03)
    assert np.sqrt(a0[0] ** 2 + s2) > 1.1 * a0[0]


def test_the_frequency_is_the_nearest_line():
    truth = L.LadderTruth(stubby())
    rig = L.Rig("shaker", grid=(5.0, 100.0, 60.0), velocity_m_s=0.08)
    an = replace(QUIET, line_hz=0.125, clock_error=4e-3)
    rec = simulate(truth, rig, an, (), (), np.random.default_rng(1), ("a_wt",))
    true = rig.frequencies() * (1 + 4e-3)
    lines = rec.frequency_hz / 0.125
    np.testing.assert_allclose(lines, np.round(lines), atol=1e-9)
    assert np.all(np.abs(rec.frequency_hz - true) <= 0.0625 + 1e-12)
    assert np.max(np.abs(rec.frequency_hz - true)) > 0.04  # the sawtooth is there
    # without noise the reading is the truth at the true frequency
    acc, force = exact_response(truth.damper, true)
    np.testing.assert_allclose(rec.channels["a_wt"] / rec.base_acc_amp_m_s2, acc["a_wt"],
                               rtol=1e-9)
    assert rec.force is not None
    np.testing.assert_allclose(rec.force / rec.base_acc_amp_m_s2, force, rtol=1e-9)


def test_clipped_fundamental_matches_the_fft_of_a_clipped_sine():
    t = np.arange(4096) / 4096
    for c in (0.2, 0.6, 0.95, 1.5):
        x = np.clip(np.sin(2 * np.pi * t), -c, c)
        fund = 2 * np.abs(np.fft.rfft(x)[1]) / t.size
        np.testing.assert_allclose(clipped_fundamental(np.array([1.0]), c)[0], fund,
                                   rtol=1e-6)


def test_microslip_thresholds_sit_at_the_density_quantiles():
    k = np.array(power_law_thresholds(0.04, 1.5, 6, exponent=-0.5))
    cdf = (np.sqrt(k) - np.sqrt(0.04)) / (np.sqrt(1.5) - np.sqrt(0.04))
    np.testing.assert_allclose(cdf, (np.arange(6) + 0.5) / 6, atol=1e-4)
    assert np.all(np.diff(k) > 0) and np.diff(k)[0] < np.diff(k)[-1]


def test_power_law_damping_is_the_constant_law_where_their_loss_factors_meet():
    d = slender()
    law = PowerLawDamping(0.05, 10.0, -0.6)
    f = np.array([10.0])
    a, fa = exact_response(_law(d, law), f)
    b, fb = exact_response(_law(d, ConstantDamping(0.05)), f)
    np.testing.assert_allclose(a["p_wt"], b["p_wt"], rtol=1e-12)
    np.testing.assert_allclose(law.loss_factor(2 * np.pi * np.array([5.0, 20.0])),
                               0.05 * np.array([0.5, 2.0]) ** -0.6)


def test_a_lossy_clamp_spring_damps_the_pitching_mode():
    d = with_parameters(stubby(), {"clamp.rotational_stiffness_Nm_per_rad": 900.0})
    f = np.geomspace(5, 100, 2000)
    plain, _ = exact_response(d, f)
    same, _ = exact_response(d, f, (ClampLoss(0.0),))
    np.testing.assert_array_equal(plain["a_wt"], same["a_wt"])
    lossy, _ = exact_response(d, f, (ClampLoss(0.3),))
    assert np.abs(lossy["a_wt"]).max() < 0.9 * np.abs(plain["a_wt"]).max()


def test_a_spread_mass_acts_as_its_total_at_the_sensor_at_low_frequency():
    """Two half masses either side of a cable sensor shift the arm's second mode (the one
    a cable's mass moves) as the whole mass at the sensor would, to within what their
    spread adds."""
    d = slender()
    f = np.geomspace(30, 60, 4000)
    spread, _ = exact_response(spread_mass(d, "p_cab", 0.028, 0.015), f)
    point, _ = exact_response(with_parameters(d, {"p_cab.mass_kg": 0.028}), f)
    bare, _ = exact_response(d, f)

    def peak(a: dict[str, np.ndarray]) -> float:
        return float(f[np.argmax(np.abs(a["p_wt"]))])

    shift_point, shift_spread = peak(bare) - peak(point), peak(bare) - peak(spread)
    assert shift_point > 0.1  # a shift to see (0.16 Hz)
    assert abs(shift_spread - shift_point) < 0.15 * shift_point


def test_every_linear_case_of_the_suite_makes_valid_recordings():
    """Names unique; each linear case's recordings valid (strictly monotone frequencies on
    the analyser's lines: 150 shaker steps on 0.125 Hz lines put two steps on one line,
    which the coarse null's first run hit)."""
    from .ladder_holdout9 import CASES

    assert len({c.name for c in CASES}) == len(CASES)
    assert {c.kind for c in CASES} >= {"single", "pair", "second_instance", "triple",
                                       "outside", "artefact", "null"}
    for c in CASES:
        if c.slow_to_simulate:
            continue
        recs = c.recordings(None)
        assert len(recs) == len(c.rigs)
        for r in recs:
            assert np.all(np.isfinite(r.base_acc_amp_m_s2))
