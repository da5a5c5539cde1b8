"""Provisional steps and the per-channel stop rule of the model building (issue 10).

Two effects can hide each other: with the other arm and strand friction both missing,
each alone explains 46-49 % of the misfit beyond the noise, under the half the first
step must explain.  Such a step is adopted provisionally and kept only if the steps
after it carry the share (:func:`sbcore.diagnosis.ladder.kept_steps`).  And a model
can fit the campaign on average (reduced chi-square 1.25) while it misses one sensor at
one level: the ladder goes on while any channel is beyond its noise
(:func:`sbcore.diagnosis.decide.channels_explained`).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from sbcore.diagnosis.decide import (
    CHI2_EXPLAINED,
    EXCESS_GAIN,
    channels_explained,
    decide,
    excess_share,
)
from sbcore.diagnosis.ladder import kept_steps


def _model(chi2: float, n: int = 2000, p: int = 3):
    return SimpleNamespace(reduced_chi2=chi2, n=n, p=p, rss=chi2 * n, bic=chi2 * n)


def _cand(effect: str, chi2: float, delta_bic: float, region_gain: float = 0.8):
    return SimpleNamespace(effect=effect, fit=_model(chi2), delta_bic=delta_bic,
                           region_gain=region_gain, generalisation=None, screening=False,
                           hypothesis=SimpleNamespace(label=effect), bic=delta_bic)


def _step(chi2: float, provisional: bool):
    return SimpleNamespace(candidate=_cand("x", chi2, -100.0),
                           decision=SimpleNamespace(provisional=provisional))


def test_a_candidate_short_of_the_share_is_provisional_only_when_asked() -> None:
    base = _model(500.0)
    cands = [_cand("missing_arm", 257.0, -612.0), _cand("friction_hysteresis", 270.0, -584.0)]
    plain = decide(base, cands)
    assert plain.verdict == "none" and plain.best is None and not plain.provisional
    assert "explains only 49 %" in plain.reason
    prov = decide(base, cands, provisional=True)
    assert prov.verdict == "missing_arm" and prov.best == 0 and prov.provisional
    assert "provisionally" in prov.reason
    # a candidate that explains half outright is not provisional
    full = decide(base, [_cand("missing_arm", 120.0, -1500.0)], provisional=True)
    assert full.best == 0 and not full.provisional
    # the other rules still refuse outright (BIC, region gain)
    weak = decide(base, [_cand("missing_arm", 257.0, -5.0)], provisional=True)
    assert weak.best is None
    local = decide(base, [_cand("missing_arm", 257.0, -612.0, region_gain=0.1)],
                   provisional=True)
    assert local.best is None


def test_explained_overrides_the_campaign_chi_square() -> None:
    cands = [_cand("sensor_mass", 0.95, -300.0)]
    assert decide(_model(1.24), cands).best is None  # within the noise on average
    assert decide(_model(1.24), cands, explained=False).best == 0
    assert decide(_model(3.0), cands, explained=True).best is None


@pytest.mark.parametrize(("chi2s", "provisional", "kept"), [
    ((257.0, 1.0), (True, False), 2),      # the second step carries the share
    ((257.0, 255.0), (True, True), 0),     # neither does: both dropped
    ((257.0, 255.0, 1.0), (True, True, False), 3),  # the third carries both
    ((120.0, 100.0), (False, False), 2),
    ((120.0, 9.0, 1.0), (False, False, False), 3),
    ((), (), 0),
])
def test_kept_steps(chi2s, provisional, kept) -> None:
    steps = [_step(c, p) for c, p in zip(chi2s, provisional, strict=True)]
    assert kept_steps(steps, 500.0) == kept
    if steps:
        share = excess_share(500.0, steps[0].candidate.fit.reduced_chi2)
        assert share == pytest.approx((500.0 - chi2s[0]) / 499.0)
        assert (share >= EXCESS_GAIN) == (chi2s[0] < 250.5)


def test_channels_explained_flags_one_channel_beyond_its_noise() -> None:
    rng = np.random.default_rng(5)
    channels = [SimpleNamespace(size=49) for _ in range(12)]

    def blocks(scale_last: float) -> list[np.ndarray]:
        out = [(rng.normal(size=49) + 1j * rng.normal(size=49)) for _ in channels]
        out[-1] = out[-1] * scale_last
        return out

    campaign = SimpleNamespace(channels=channels)
    assert channels_explained(campaign, blocks(1.0))
    # 2.4 times the noise variance on 98 residuals: beyond it (the demo's acc2 at 0.25 mm)
    b = blocks(np.sqrt(2.4))
    total = sum(float(np.sum(np.abs(x) ** 2)) for x in b) / (2 * 49 * 12)
    assert total <= CHI2_EXPLAINED  # the campaign as a whole looks explained
    assert not channels_explained(campaign, b)
    # 1.3 times: within FLAG_SIGMA standard deviations of the point count
    assert channels_explained(campaign, blocks(np.sqrt(1.3)))
