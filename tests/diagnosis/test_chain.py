"""The measurement chains' small errors (sbcore.diagnosis.chain): a right model seen through
a delayed, drifting chain is explained; beyond the bounds, or a resonance, it is not.

Exact figures: the residual is built as ``data = model x chain x noise`` with a seeded rng,
so the fitted delay and slope are known and the chi-square after them is the noise's.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sbcore.diagnosis.chain import (
    MAX_CROSSTALK,
    MAX_DELAY_S,
    MAX_GAIN_SLOPE,
    WHITE_SMOOTH,
    chain_allowance,
    smooth_excess,
)
from sbcore.diagnosis.decide import CHI2_EXPLAINED, FLAG_SIGMA
from sbcore.diagnosis.unexplained import ChannelResidual, residual_channels, unexplained_regions

F = np.linspace(5.0, 80.0, 150)
SIG_MAG, SIG_PH = 0.01, np.deg2rad(0.5)


def _model() -> np.ndarray:
    w, wn, z = 2 * np.pi * F, 2 * np.pi * 20.0, 0.03
    return wn**2 / (wn**2 - w**2 + 2j * z * wn * w)


def _channel(rng: np.random.Generator, *, delay: float = 0.0, slope: float = 0.0,
             extra: np.ndarray | None = None, name: str = "acc") -> ChannelResidual:
    m = _model()
    chain = (1 + slope * np.log(F / 20.0)) * np.exp(-2j * np.pi * F * delay)
    noise = np.exp(SIG_MAG * rng.standard_normal(F.size) + 1j * SIG_PH * rng.standard_normal(F.size))
    data = m * chain * noise * (1.0 if extra is None else extra)
    return ChannelResidual("rec0", name, F, data, m, SIG_MAG, SIG_PH)


def _allow(chs: list[ChannelResidual]):
    return chain_allowance(chs, 2, CHI2_EXPLAINED, FLAG_SIGMA)


def test_a_delay_and_a_gain_drift_within_bounds_are_the_chain() -> None:
    rng = np.random.default_rng(3)
    raw = _channel(rng, delay=1e-4, slope=0.01)
    assert (raw.chi2_terms().sum() / (2 * F.size)) > 5  # far beyond the noise as it is
    a = _allow([raw, _channel(rng, delay=5e-5, name="force")])
    assert a.explains and a.reduced_chi2 < 1.2
    c = a.channels[0]
    assert c.delay_s == pytest.approx(1e-4, abs=1e-5)
    assert c.gain_slope == pytest.approx(0.01, abs=2e-3)
    assert "0.10 ms" in a.words() and "nothing of the damper is missing" in a.words()


def test_beyond_the_bounds_it_is_not_the_chain() -> None:
    rng = np.random.default_rng(4)
    a = _allow([_channel(rng, delay=5e-4), _channel(rng, name="b")])
    assert not a.explains
    assert a.channels[0].delay_s == pytest.approx(MAX_DELAY_S)   # clipped at the bound
    b = _allow([_channel(rng, slope=0.08)])
    assert not b.explains and b.channels[0].gain_slope == pytest.approx(MAX_GAIN_SLOPE)


def test_cross_talk_of_the_reference_within_its_bound_is_the_chain() -> None:
    """The reference leaking into a channel adds a real constant to its transmissibility:
    large where the response is small (here 25 % at 80 Hz)."""
    rng = np.random.default_rng(8)
    m = _model()
    x = 0.5 * MAX_CROSSTALK * float(np.max(np.abs(m)))
    leak = _channel(rng, delay=5e-5)
    leak = replace(leak, data=leak.data + x)
    assert leak.chi2_terms().sum() / (2 * F.size) > 20
    a = _allow([leak, _channel(rng, name="b")])
    assert a.explains and a.reduced_chi2 < 1.2
    assert a.channels[0].crosstalk == pytest.approx(0.5 * MAX_CROSSTALK, rel=0.1)
    assert a.channels[1].crosstalk == pytest.approx(0.0, abs=0.05 * MAX_CROSSTALK)
    assert "cross-talk of the reference of up to 0.1" in a.figures()
    assert "% of the largest reading, on acc in rec0" in a.figures()
    far = replace(leak, data=leak.data + 6 * x)  # beyond the bound
    b = _allow([far])
    assert not b.explains and b.channels[0].crosstalk == pytest.approx(MAX_CROSSTALK)


def test_a_resonance_is_not_absorbed() -> None:
    rng = np.random.default_rng(5)
    w, wr = 2 * np.pi * F, 2 * np.pi * 40.0
    part = 1 + 0.05 * wr**2 / (wr**2 - w**2 + 2j * 0.03 * wr * w) - 0.05  # a 5 % bump at 40 Hz
    a = _allow([_channel(rng, extra=part)])
    assert not a.explains


def test_one_channel_beyond_its_noise_is_enough_to_refuse() -> None:
    rng = np.random.default_rng(6)
    good = [_channel(rng, name=f"s{i}") for i in range(12)]
    bad = _channel(rng, delay=4e-4, name="late")
    a = _allow(good + [bad])
    assert a.reduced_chi2 < CHI2_EXPLAINED * 1.5 and not a.explains
    assert _allow(good).explains


@pytest.mark.parametrize("name", ["hold2_null_stiff_delay", "hold2_null_long_floor"])
def test_nulls_through_imperfect_chains_are_none(name: str) -> None:
    """Two nulls of the second holdout that ended ``unexplained`` (baseline reduced
    chi-square 1.46 and 1.26; regression campaigns now, tuned on)."""
    from sbcore.diagnosis import diagnose

    from . import ladder_holdout2

    case = next(c for c in ladder_holdout2.CASES if c.name == name)
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.baseline.reduced_chi2 > CHI2_EXPLAINED
    assert d.verdict == "none" and not d.unexplained and not d.effects
    assert "measurement chain" in d.headline
    assert "nothing of the damper is missing" in d.explanation


# -- noise larger than estimated: white, not a misfit (smooth_excess) -------------------

def test_smooth_excess_keeps_a_smooth_misfit_and_drops_white_noise() -> None:
    rng = np.random.default_rng(11)
    n = 4000
    white = 1.7 * rng.standard_normal(n)  # noise 1.7 x the estimate: chi2 2.9 per point
    assert smooth_excess(white) / n == pytest.approx(0.0, abs=0.03)
    misfit = 0.6 * np.sin(np.linspace(0, 6 * np.pi, n))  # power 0.18 per point
    assert smooth_excess(white + misfit) / n == pytest.approx(0.18, abs=0.03)
    spikes = np.zeros(n)
    spikes[rng.choice(n, 20, replace=False)] = 8.0  # outliers, 8 sigma
    assert smooth_excess(spikes + rng.standard_normal(n)) / n < 0.03
    assert smooth_excess(np.ones(6)) == pytest.approx(6.0)  # too short to tell: all counts


def _heavy(rng: np.random.Generator, name: str, extra: np.ndarray | None = None
           ) -> ChannelResidual:
    """A right model seen with Student-t (3) noise of the estimate's std x 1.35."""
    m = _model()
    t = rng.standard_t(3, (2, F.size)) / np.sqrt(3.0) * 1.35
    data = m * np.exp(SIG_MAG * t[0] + 1j * SIG_PH * t[1]) * (1.0 if extra is None else extra)
    return ChannelResidual("rec0", name, F, data, m, SIG_MAG, SIG_PH)


def test_heavy_tailed_noise_is_noise_but_a_small_resonance_is_not() -> None:
    rng = np.random.default_rng(12)
    chs = [_heavy(rng, f"s{i}") for i in range(4)]
    a = _allow(chs)
    assert a.reduced_chi2 > CHI2_EXPLAINED  # beyond the noise as estimated ...
    assert a.white and a.explains and a.smooth_per_point < WHITE_SMOOTH  # ... but white
    assert "noise somewhat larger than estimated" in a.words()
    w, wr = 2 * np.pi * F, 2 * np.pi * 40.0
    part = 1 + 0.02 * wr**2 / (wr**2 - w**2 + 2j * 0.03 * wr * w) - 0.02  # a 2 % bump
    b = _allow(chs[:3] + [_heavy(rng, "bump", part)])
    assert not b.white and not b.explains


@pytest.mark.parametrize("suite, name", [
    ("ladder_holdout", "hold_null_soft_mixed"),
    ("ladder_holdout4", "h4_null_twin_heavy_tail"),
])
def test_nulls_with_more_noise_than_estimated_are_none(suite: str, name: str) -> None:
    """Two nulls that ended ``unexplained``: a noise floor with delays and a gain slope
    (first holdout), Student-t noise with outliers (fourth holdout, its one held-out
    run); baseline reduced chi-square 1.5-1.6, white after the chain (regression
    campaigns now, tuned on)."""
    import importlib

    from sbcore.diagnosis import diagnose

    module = importlib.import_module(f"{__package__}.{suite}")
    case = next(c for c in module.CASES if c.name == name)
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.baseline.reduced_chi2 > 1.4
    assert d.verdict == "none" and not d.unexplained and not d.effects
    assert "noise somewhat larger than estimated" in d.explanation


# -- what a model with the effects found leaves: the chain's or the damper's ------------

def test_corrected_channels_lose_the_chains_errors_and_keep_the_rest() -> None:
    rng = np.random.default_rng(21)
    late = _channel(rng, delay=1.5e-4, slope=-0.015, name="late")  # within the bounds
    w, wr = 2 * np.pi * F, 2 * np.pi * 40.0
    part = 1 + 0.05 * wr**2 / (wr**2 - w**2 + 2j * 0.03 * wr * w) - 0.05
    bump = _channel(rng, extra=part, name="bump")
    far = _channel(rng, delay=5e-4, name="far")  # beyond the delay bound
    raw = unexplained_regions([late, bump, far])
    assert {u.channel for u in raw} == {"late", "bump", "far"}
    fixed = _allow([late, bump, far]).corrected
    assert fixed[0].chi2_terms().sum() / (2 * F.size) < 1.3  # the noise's
    left = unexplained_regions(fixed)
    assert "late" not in {u.channel for u in left}
    assert {"bump", "far"} <= {u.channel for u in left}
    assert any(u.channel == "bump" and u.overlaps(35.0, 45.0) for u in left)
    assert np.all(fixed[1].data == bump.data)  # the data are never touched


def test_leftover_filter_phase_beside_a_right_model_is_the_chains() -> None:
    """The fifth holdout's 20 g mass on the pitching damper (a regression campaign: the
    rule was made while watching it): the final model's misfit at 63-90 Hz, every
    channel's anti-aliasing phase, is no longer an unexplained region."""
    from sbcore.diagnosis import diagnose

    from . import ladder_holdout5

    case = next(c for c in ladder_holdout5.CASES if c.name == "h5_mass_pitching_small_wt_20g")
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.effects == ("sensor_mass",)
    assert not any(u.f_low_hz > 50.0 for u in d.unexplained), d.unexplained
    assert "measurement chain's, not the damper's" in d.headline


def test_null_read_through_a_leaking_acquisition_is_none() -> None:
    """The sixth holdout's null (a regression campaign since its one held-out run, where
    it was ``unexplained``): readings made from time signals with the reference leaking
    into every channel at -60 dB of its range; 1.7 % error, reduced chi-square 4.3."""
    from sbcore.diagnosis import diagnose

    from . import ladder_holdout6

    case = next(c for c in ladder_holdout6.CASES if c.name == "h6_null_broad")
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.baseline.reduced_chi2 > 3.0
    assert d.verdict == "none" and not d.unexplained and not d.effects
    assert "cross-talk of the reference" in d.headline


def test_null_behind_slow_anti_aliasing_filters_is_none() -> None:
    """The fourth holdout's filters null (a regression campaign since the delay bound was
    raised on it, where it was ``unexplained``): every channel behind its own
    second-order anti-aliasing filter with a corner at 800-2500 Hz (a group delay of
    0.09-0.28 ms, beyond the old 0.2 ms bound) and AC coupling at 0.1-0.3 Hz."""
    from sbcore.diagnosis import diagnose

    from . import ladder_holdout4

    case = next(c for c in ladder_holdout4.CASES if c.name == "h4_null_long_filters")
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.baseline.reduced_chi2 > 5.0
    assert d.verdict == "none" and not d.unexplained and not d.effects
    assert max(abs(c.delay_s) for c in chain_allowance(
        residual_channels(d.campaign, d.baseline_curves), d.baseline.p, CHI2_EXPLAINED,
        FLAG_SIGMA).channels) > 2e-4
