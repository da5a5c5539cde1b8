"""The amplitude test across recordings (one cam level and a shaker run).

Without two cam levels the per-level test cannot run, and the nonlinear candidates used
to be tried as a fallback on any misfit no linear effect removed: strand friction then
took a resonant part on the weight (ladder suite, ``outside_resonant_part_on_weight``)
for itself.  :func:`sbcore.diagnosis.decide.recording_level_test` compares the
recordings over the band they share, at their own drives: real friction shows there, a
linear misfit does not.
"""

from __future__ import annotations

import threading
from dataclasses import replace
from pathlib import Path

import pytest

from sbcore.diagnosis.campaign import make_campaign
from sbcore.diagnosis.decide import recording_level_test
from sbcore.diagnosis.effects.base import baseline_parameters
from sbcore.diagnosis.fits import fit
from sbcore.fitting.solve import FitOptions
from sbcore.hbm.damper import StrandFriction
from sbcore.modelfile import load_damper
from sbcore.parameters import with_parameters
from sbcore.testing import CamTest, Noise, ShakerTest, Truth, simulate_campaign

SAMPLES = Path(__file__).resolve().parents[2] / "sample_data"
RIGS = (CamTest(0.4, step_hz=0.5), ShakerTest(points=60))


def _half():
    d = load_damper(SAMPLES / "sample_damper.json")
    return replace(d, arms=d.arms[:1], sensors=tuple(s for s in d.sensors
                                                     if s.arm == d.arms[0].name))


def _baseline(model, recordings):
    campaign = make_campaign(model, recordings)
    base = fit(model, baseline_parameters(model), campaign, seed=1, cancel=threading.Event(),
               options=FitOptions(population=12, generations=8, reweight=False,
                                  max_polish_evaluations=40, paper_error=False))
    return campaign, base


def test_strand_friction_shows_between_a_cam_level_and_a_shaker_run():
    hm = _half()
    truth = Truth(hm, (StrandFriction("large", 0.35, (0.08, 0.25, 0.7)),), harmonics=1)
    recs = simulate_campaign(truth, RIGS, rng=5, noise=Noise(0.01, 0.5, 0.005, 0.3))
    out = recording_level_test(*_baseline(hm, recs), threading.Event())
    assert out is not None
    significant, drop = out
    assert significant and drop > 1000


@pytest.mark.parametrize("extra", ["none", "sensor_mass"])
def test_a_linear_misfit_is_no_amplitude_dependence(extra: str):
    """A linear truth — the model right, or missing 25 g on a sensor (a misfit the
    baseline cannot remove): the recordings agree over their common band."""
    hm = _half()
    d = hm if extra == "none" else with_parameters(hm, {"acc2.mass_kg": 0.025})
    recs = simulate_campaign(Truth(d), RIGS, rng=6, noise=Noise(0.01, 0.5, 0.005, 0.3))
    out = recording_level_test(*_baseline(hm, recs), threading.Event())
    assert out is not None and not out[0]


def test_one_recording_cannot_be_compared():
    hm = _half()
    recs = simulate_campaign(Truth(hm), RIGS[1:], rng=7)
    assert recording_level_test(*_baseline(hm, recs), threading.Event()) is None
