"""Physics outside the catalogue that imitates a sensor's mass or a clamp spring
(sbcore.diagnosis.imitation).

The two campaigns of the second held-out suite (tests/diagnosis/ladder_holdout2.py) that
the diagnosis once took for a sensor mass — a resonant part on the long arm's weight, base
rocking of the exciter under the soft pair — and the third holdout's part taken for a
clamp spring are now regression campaigns: the rules were made to answer them, so they
tune, they do not prove.  A real
mass must stay, and fit both halves of the band alike.
"""

from __future__ import annotations

import re
import threading

import numpy as np
import pytest

from sbcore.diagnosis import diagnose
from sbcore.diagnosis.imitation import (
    BAND_REL,
    MISSES_CHI2,
    BandConsistency,
    BandEstimate,
    band_consistency,
    lacked_part,
    split_frequency,
)
from sbcore.diagnosis.unexplained import UnexplainedRegion
from sbcore.parameters import with_parameters

from . import ladder_holdout2, ladder_holdout3, ladder_holdout5
from . import ladder_suite as L
from .qa_suite import _detuned, short_right


def _region(pattern: str, resonance: float | None, excess: float) -> UnexplainedRegion:
    return UnexplainedRegion("rec0", "acc", 10.0, 30.0, excess, 40, pattern, resonance,
                             0.1, 3.0, None, "")


def test_lacked_part_is_the_largest_resonance_seen_in_several_channels() -> None:
    regions = [_region("every_channel", None, 900.0),         # no resonance of its own
               _region("one_channel", 22.0, 800.0),           # the measurement chain's
               _region("some_channels", 24.0, 300.0),
               _region("every_channel", 41.0, 500.0)]
    part = lacked_part(regions)
    assert part is not None and part.resonance_hz == 41.0
    assert lacked_part(regions[:2]) is None
    assert lacked_part([]) is None


def _estimate(value: float, se: float) -> BandEstimate:
    return BandEstimate((5.0, 20.0), value, se, 1.0)


def test_band_consistency_needs_a_large_difference_beyond_its_errors() -> None:
    def bc(lo: float, slo: float, hi: float, shi: float) -> BandConsistency:
        return BandConsistency("m", 20.0, _estimate(lo, slo), _estimate(hi, shi))

    assert bc(0.025, 0.001, 0.024, 0.002).consistent
    assert bc(0.030, 0.001, 0.020, 0.001).consistent           # 33 %: a mass still
    assert not bc(0.109, 0.002, 0.001, np.nan).consistent       # one half needs none
    assert bc(0.072, 0.001, 0.030, 0.02).consistent            # the other half cannot tell
    assert bc(0.0, np.nan, 0.0, np.nan).consistent
    d = bc(0.1, 0.001, 0.1 * (1 - BAND_REL) - 1e-3, 0.001)
    assert d.relative_difference > BAND_REL and not d.consistent


_CASES = {c.name: c for c in ladder_holdout2.CASES + ladder_holdout3.CASES}


@pytest.mark.slow
@pytest.mark.parametrize(("name", "label"), [
    ("hold2_outside_resonant_part_long_weight", "mass of sensor"),
    ("hold2_outside_base_rocking_soft", "mass of sensor"),
    # a part at 18 Hz on the stiff pair's heavy weight, once a 4300 N m/rad clamp spring
    ("hold3_outside_part_stiff_weight_18hz", "rotational clamp spring"),
])
def test_an_imitated_sensor_mass_or_clamp_spring_is_withdrawn(name: str, label: str) -> None:
    case = _CASES[name]
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.verdict == "unexplained" and not d.effects, d.explanation[-400:]
    assert re.search(f"{label}( [a-z0-9_]+)? withdrawn", d.explanation)
    assert d.unexplained
    if case.expect.band_hz is not None:
        assert any(u.overlaps(*case.expect.band_hz) for u in d.unexplained)


@pytest.mark.slow
def test_a_real_mass_fits_both_halves_of_the_band_alike() -> None:
    sr = short_right()
    case = L.LadderCase("short_right_c_15g", "single",
                        L.LadderTruth(with_parameters(sr, {"c.mass_kg": 0.015})),
                        _detuned(sr), (L.cam(0.5), L.cam(1.2), L.shaker(120)),
                        L.ERROR_MODELS["eccentricity"], L.Expectation(("sensor_mass",)),
                        seed=77)
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.effects == ("sensor_mass",)
    assert d.final is not None
    assert d.final.fitted_values["c.mass_kg"] == pytest.approx(0.015, rel=0.15)
    bc = band_consistency(d.campaign, d.final, "c.mass_kg", threading.Event())
    assert bc.consistent and bc.relative_difference < 0.25
    assert bc.split_hz == pytest.approx(split_frequency(d.campaign)) == pytest.approx(20.0)
    assert bc.low.band_hz[1] < bc.split_hz <= bc.high.band_hz[0]


@pytest.mark.slow
def test_a_real_mass_beside_other_effects_is_kept_when_free_halves_trade_it() -> None:
    """The fifth holdout's triple (a 30 g mass beside the damping law and a clamp spring;
    a regression campaign now: this rule answers it).  Refitted with every parameter free,
    the halves trade the mass against the others (29 g and 10 g); held, the rest of a
    model that fits needs the same mass in both (30 g and 29 g)."""
    case = next(c for c in ladder_holdout5.CASES if c.name == "h5_triple_law+mass+clamp_asym")
    d = diagnose(case.model, case.recordings(), seed=1)
    assert sorted(d.effects) == ["clamp_compliance", "damping_law", "sensor_mass"], \
        d.explanation[-600:]
    assert d.final is not None and d.final.reduced_chi2 <= MISSES_CHI2
    assert d.final.fitted_values["long_wt.mass_kg"] == pytest.approx(0.03, rel=0.1)
    free = band_consistency(d.campaign, d.final, "long_wt.mass_kg", threading.Event())
    held = band_consistency(d.campaign, d.final, "long_wt.mass_kg", threading.Event(),
                            alone=True)
    assert not free.consistent and held.consistent and held.relative_difference < 0.1


def test_only_free_holds_every_other_parameter_at_its_value() -> None:
    from sbcore.diagnosis.campaign import make_campaign
    from sbcore.diagnosis.fits import fit
    from sbcore.fitting import FitOptions, FitParameter

    case = next(c for c in ladder_holdout2.CASES if not c.slow_to_simulate)
    arm = case.model.arms[0]
    free = [FitParameter(f"{arm.name}.bending_stiffness_Nm2"),
            FitParameter(f"{arm.name}.{arm.cable.damping.coefficient_name}")]
    campaign = make_campaign(case.model, case.recordings())
    m = fit(case.model, free, campaign, options=FitOptions(generations=2, population=8),
            cancel=threading.Event())
    held = m.only_free({free[0].name})
    assert held.problem.layout.labels == (free[0].name,)
    assert held.values[free[0].name] == pytest.approx(m.values[free[0].name])
    other = held.problem.layout.damper.arms[0].cable.damping.coefficient
    assert other == pytest.approx(m.values[free[1].name])
    # the same model: the held values are the fitted ones
    for a, b in zip(held.blocks(campaign), m.blocks(campaign), strict=True):
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12)
