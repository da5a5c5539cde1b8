"""The held-out check predicts a held-out recording only where the others cover it
(decide.within_training_band): the channels some training recording has, inside the
training steps' frequency range.

Made to answer the third holdout (tests/diagnosis/ladder_holdout3.py), which it tunes:
real sensor masses on the two-arm stiff damper, recorded by two cam levels (5-17 Hz, no
force) and a shaker (5-80 Hz, with force), were refused because the fold that held the
shaker out predicted its clamp force and upper modes from data that never saw them.
"""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.diagnosis import diagnose
from sbcore.diagnosis.campaign import make_campaign
from sbcore.diagnosis.decide import folds, within_training_band

from . import ladder_holdout3
from . import ladder_suite as L
from .qa_suite import stiff_pair


def _campaign():
    sp = stiff_pair()
    rng = np.random.default_rng(5)
    recs = [L.simulate_rig(L.LadderTruth(sp), rig, L.QUIET, (), rng, sp.sensor_names)
            for rig in (L.cam(0.5), L.cam(1.2), L.shaker(120))]
    return make_campaign(sp, recs)


def test_a_held_out_shaker_is_predicted_where_the_cams_cover_it() -> None:
    campaign = _campaign()
    scheme, fs = folds(campaign)
    assert scheme == "leave one recording out" and len(fs) == 3
    shaker = fs[2]
    kept = within_training_band(campaign, shaker)
    for c, m, k in zip(campaign.channels, shaker, kept, strict=True):
        assert not (k & ~m).any()                       # never a training step
        if c.recording != 2:
            assert not k.any()
        elif c.channel == "force":                      # no cam recording has the force
            assert m.any() and not k.any()
        else:                                           # the cams' 5-17 Hz only
            f = c.frequency_hz
            assert k.any() and f[k].max() <= 17.0 + 1e-9 and (f[m] > 17.0).any()
            np.testing.assert_array_equal(k, m & (f <= 17.0 + 1e-9))


def test_a_held_out_cam_inside_the_shakers_band_is_predicted_whole() -> None:
    campaign = _campaign()
    _, fs = folds(campaign)
    for fold in fs[:2]:
        kept = within_training_band(campaign, fold)
        for m, k in zip(fold, kept, strict=True):
            np.testing.assert_array_equal(k, m)


@pytest.mark.slow
def test_a_real_mass_on_the_stiff_pair_is_found() -> None:
    case = next(c for c in ladder_holdout3.CASES if c.name == "hold3_mass_stiff_h1_12g")
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.effects == ("sensor_mass",), d.explanation[-500:]
    assert d.final is not None
    assert d.final.fitted_values["h1.mass_kg"] == pytest.approx(0.012, rel=0.3)
