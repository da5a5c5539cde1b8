"""Two things the fourth held-out suite (tests/diagnosis/ladder_holdout4.py) found
wanting, which it tunes now:

* An added arm on a rigid clamp changes only the clamp force, and only the shaker
  recording has that channel: leaving one recording out can never test it there
  (:func:`sbcore.diagnosis.decide.folds_see_gain`), so the held-out check leaves out
  frequency bands of every recording instead — for such an arm only (a sensor mass that
  gained in that force alone was a false alarm with bands; first holdout).  The light pair's missing arm, clamp
  spring and sensor mass (one campaign) ended ``unexplained`` with nothing adopted.
* A cubic spring on one arm of a damper whose sensors see both arms was never found: the
  hypothesis tied both cables to one stiffness ratio.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import replace

import numpy as np
import pytest

from sbcore.diagnosis import diagnose
from sbcore.diagnosis.campaign import make_campaign
from sbcore.diagnosis.decide import BANDS_OF_EVERY_RECORDING, folds_see_gain
from sbcore.diagnosis.effects.base import baseline_parameters
from sbcore.diagnosis.effects.cubic_stiffness import hypotheses
from sbcore.nonlinear import CubicStiffness
from sbcore.parameters import with_parameters

from . import ladder_holdout4 as H4
from . import ladder_suite as L
from .qa_suite import stiff_pair


class _Blocks:
    """A stand-in for a fitted model: its damper and weighted residual blocks only."""

    def __init__(self, damper, blocks):
        self.damper = damper
        self._blocks = blocks

    def blocks(self, campaign):
        return self._blocks


def test_only_an_arm_on_a_rigid_clamp_gaining_in_the_lone_force_is_unseen() -> None:
    sp = stiff_pair()                                     # two arms, rigid clamp
    one = replace(sp, arms=sp.arms[:1])
    rng = np.random.default_rng(5)
    recs = [L.simulate_rig(L.LadderTruth(one), rig, L.QUIET, (), rng, one.sensor_names)
            for rig in (L.cam(0.5), L.cam(1.2), L.shaker(120))]
    campaign = make_campaign(one, recs)                   # the force in the shaker only
    base = [np.full(c.size, 3.0) for c in campaign.channels]
    force_only = [np.where(c.channel == "force", 1.0, 3.0) * np.ones(c.size)
                  for c in campaign.channels]
    sensors = [np.where(c.channel == "force", 3.0, 1.0) * np.ones(c.size)
               for c in campaign.channels]
    b = _Blocks(one, base)
    assert not folds_see_gain(campaign, b, _Blocks(sp, force_only))
    assert folds_see_gain(campaign, b, _Blocks(sp, sensors))
    assert folds_see_gain(campaign, b, _Blocks(sp, base))           # no gain at all
    pitching = with_parameters(sp, {"clamp.rotational_stiffness_Nm_per_rad": 500.0})
    assert folds_see_gain(campaign, b, _Blocks(pitching, force_only))  # moves the sensors
    assert folds_see_gain(campaign, b, _Blocks(one, force_only))    # not an added arm


def _case(name: str) -> L.LadderCase:
    return next(c for c in H4.CASES if c.name == name)


def test_an_added_arm_on_a_rigid_clamp_then_its_spring_and_a_mass() -> None:
    case = _case("h4_triple_arm+clamp+mass_light")
    d = diagnose(case.model, case.recordings(), seed=1)
    assert Counter(d.effects) == Counter(("missing_arm", "clamp_compliance", "sensor_mass"))
    assert d.steps[0].candidate.generalisation.scheme == BANDS_OF_EVERY_RECORDING
    v = d.final.fitted_values
    assert v["clamp.rotational_stiffness_Nm_per_rad"] == pytest.approx(800.0, rel=0.15)
    assert v["q_wt.mass_kg"] == pytest.approx(0.03, rel=0.3)
    assert d.final_error < 0.03


def test_a_cubic_hypothesis_has_a_ratio_per_measured_cable() -> None:
    tw = H4.twin()
    rng = np.random.default_rng(1)
    recs = [H4.simulate(L.LadderTruth(tw), H4.cam4(0.6), H4.LabErrors(), (), rng,
                        tw.sensor_names)]
    (h,) = hypotheses(tw, baseline_parameters(tw), make_campaign(tw, recs))
    own = [p for p in h.free if p.name in h.own]
    assert {p.name for p in own} == {"r.cubic_k3_N_per_m3", "l.cubic_k3_N_per_m3"}
    assert all(p.tied_to is None for p in h.free)


def test_a_cubic_spring_on_one_arm_of_two_is_found() -> None:
    base = _case("h4_pair_cubic+mass_twin")
    case = replace(base, name="h4_cubic_r_only",
                   truth=L.LadderTruth(H4.twin(), (CubicStiffness("r", 1e7),)))
    d = diagnose(case.model, case.recordings(), seed=1)
    assert d.effects == ("cubic_stiffness",), d.explanation[-600:]
    v = d.final.fitted_values
    assert v["r.cubic_k3_N_per_m3"] == pytest.approx(1e7, rel=0.15)
    assert abs(v["l.cubic_k3_N_per_m3"]) < 0.05e7
