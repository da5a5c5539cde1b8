"""The eighth holdout's continuous-sweep simulator (:mod:`.ladder_holdout8`) against what a
sweep must do: converge on the stationary response as the sweep slows (first order in
the rate), read the tachometer's lag as a frequency shift in the sweep's direction, and
give the gain ripple it states."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from . import ladder_suite as L
from .exact_beam import exact_response
from .ladder_holdout8 import Sweep, cam8, compact, ripple, simulate

CLEAN = Sweep(noise_of_range=0.0, reference_noise_of_range=0.0, calibration=0.0,
              ripple_rms=0.0, tachometer_lag_s=0.0, eccentricity_bias=0.0, bits=30)


def _peak_error(sweep: Sweep) -> float:
    d = compact()
    names = tuple(s.name for s in d.sensors)
    rec = simulate(L.LadderTruth(d), cam8(1.0), sweep, (), np.random.default_rng(3), names)
    acc, _ = exact_response(d, rec.frequency_hz, ())
    worst = 0.0
    for n in names:
        exact = acc[n] * rec.base_acc_amp_m_s2
        worst = max(worst, float(np.max(np.abs(rec.channels[n] - exact))
                                 / np.max(np.abs(exact))))
    return worst


def test_a_slower_sweep_converges_on_the_stationary_response_at_first_order() -> None:
    fast = _peak_error(replace(CLEAN, cam_octaves_per_minute=0.4))
    slow = _peak_error(replace(CLEAN, cam_octaves_per_minute=0.1))
    assert fast > 0.03  # the sweep's transient is in the data
    assert slow < 0.02
    assert 2.8 < fast / slow < 5.2  # four times slower, four times smaller


def test_the_tachometer_lag_shifts_the_frequency_in_the_sweep_direction() -> None:
    lag, rate = 1.5, 0.5
    sweep = replace(CLEAN, tachometer_lag_s=lag, cam_octaves_per_minute=rate)
    d = compact()
    names = tuple(s.name for s in d.sensors)
    for direction, sign in (("up", 1.0), ("down", -1.0)):
        rig = cam8(1.0, direction=direction)
        rec = simulate(L.LadderTruth(d), rig, sweep, (), np.random.default_rng(4), names)
        f = rec.frequency_hz
        assert (np.diff(f) > 0).all() if direction == "up" else (np.diff(f) < 0).all()
        # the cam's base acceleration grows as f^2: read at f 2^(sign rate lag)
        ratio = rec.base_acc_amp_m_s2 / rig.base_acceleration(f)
        expected = 2.0 ** (2 * sign * rate / 60.0 * lag)
        np.testing.assert_allclose(ratio, expected, rtol=2e-3)


def test_the_gain_ripple_has_its_stated_size_and_is_smooth() -> None:
    rng = np.random.default_rng(5)
    f = np.geomspace(4.0, 120.0, 400)
    draws = np.array([ripple(rng, 0.01, 0.5)(f) - 1.0 for _ in range(300)])
    assert 0.007 < float(np.std(draws)) < 0.013
    # neighbours 0.012 octave apart move together; 3 octaves apart they do not
    near = np.corrcoef(draws[:, 100], draws[:, 101])[0, 1]
    far = np.corrcoef(draws[:, 100], draws[:, 100 + 245])[0, 1]
    assert near > 0.95
    assert abs(far) < 0.25


def test_a_null_swept_too_fast_for_its_sharp_resonances_is_none() -> None:
    """The eighth holdout's null swept up and down, at 0.5 octave/min and without the
    gain ripple: the chains alone leave a reduced chi-square of 7; with each recording's
    sweep fitted it is ``none``, the sweep named, each rate as run (up, down, up)."""
    from sbcore.diagnosis import diagnose
    from sbcore.diagnosis.chain import chain_allowance
    from sbcore.diagnosis.decide import CHI2_EXPLAINED, FLAG_SIGMA
    from sbcore.diagnosis.sweep import model_derivatives
    from sbcore.diagnosis.unexplained import residual_channels

    from .ladder_holdout8 import CASES

    case = next(c for c in CASES if c.name == "h8_null_compact_updown")
    case = replace(case, sweep=replace(case.sweep, ripple_rms=0.0,
                                       cam_octaves_per_minute=0.5,
                                       shaker_octaves_per_minute=0.5))
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.verdict == "none"
    assert not d.steps
    assert "continuous sweep" in d.headline and "octave/min" in d.explanation
    # the two allowances the diagnosis asked, recomputed on its baseline
    channels = residual_channels(d.campaign, d.baseline_curves)
    chains = chain_allowance(channels, d.baseline.p, CHI2_EXPLAINED, FLAG_SIGMA)
    assert not chains.explains and chains.reduced_chi2 > 3.0  # the chains alone
    swept = chain_allowance(channels, d.baseline.p, CHI2_EXPLAINED, FLAG_SIGMA,
                            derivatives=model_derivatives(d.baseline, d.campaign,
                                                          d.baseline_curves))
    assert swept.explains
    rates = [w.rate_oct_per_min for w in swept.sweeps]
    assert len(rates) == 3
    for rate, run in zip(rates, (0.5, -0.5, 0.5), strict=True):
        assert abs(rate - run) < 0.1
