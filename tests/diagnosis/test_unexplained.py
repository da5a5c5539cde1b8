"""Unexplained regions: where, how big, and what the pattern across channels says.

The data are simulated by the ladder suite's independent simulator; the model is the
true damper without the artefact or the part, so the regions found must be exactly the
artefact's / the part's (and none on pure noise).
"""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.diagnosis.unexplained import ChannelResidual, unexplained_regions
from sbcore.response import frequency_response

from . import ladder_suite as L

SIGMA_MAG, SIGMA_PHASE = 0.01, np.deg2rad(0.5)
NOISE = L.ErrorModel(relative=SIGMA_MAG, phase_deg=0.5, calibration=0.0)


def _channels(truth: L.LadderTruth, model, rigs, artefacts=(), seed=1, errors=NOISE):
    rng = np.random.default_rng(seed)
    out = []
    for k, rig in enumerate(rigs):
        rec = L.simulate_rig(truth, rig, errors, artefacts, rng, model.sensor_names)
        r = frequency_response(model, rec.frequency_hz)
        for name in rec.channels:
            out.append(ChannelResidual(f"rec{k}", name, rec.frequency_hz,
                                       rec.transmissibility(name), r.acceleration[name],
                                       SIGMA_MAG, SIGMA_PHASE))
        if rec.force is not None:
            out.append(ChannelResidual(f"rec{k}", "force", rec.frequency_hz,
                                       rec.force_per_base_acceleration(), r.force,
                                       SIGMA_MAG, SIGMA_PHASE))
    return out


def _hm():
    return L.half(L.full_damper())


@pytest.mark.parametrize("seed", range(8))
def test_no_region_on_noise(seed: int) -> None:
    hm = _hm()
    chans = _channels(L.LadderTruth(hm), hm, (L.cam(1.0), L.shaker(120)), seed=seed)
    assert unexplained_regions(chans) == ()


def test_mounting_resonance_is_one_channel_and_the_measurement_chain() -> None:
    hm = _hm()
    art = (L.ChannelArtefact("acc2", "mounting_resonance", 68.0, 0.06),)
    chans = _channels(L.LadderTruth(hm), hm, (L.shaker(120),), art)
    regions = unexplained_regions(chans)
    assert regions and {r.channel for r in regions} == {"acc2"}
    top = regions[0]
    assert top.pattern == "one_channel" and top.overlaps(55.0, 80.0)
    assert top.magnitude_rel > 0.3
    assert "measurement chain" in top.description and "acc2" in top.description


def test_channel_delay_is_named_with_its_size() -> None:
    hm = _hm()
    art = (L.ChannelArtefact("acc1", "delay", 0.5),)
    chans = _channels(L.LadderTruth(hm), hm, (L.shaker(120),), art)
    regions = unexplained_regions(chans)
    assert regions and {r.channel for r in regions} == {"acc1"}
    top = regions[0]
    assert top.pattern == "one_channel" and top.phase_deg < -5
    assert top.delay_ms == pytest.approx(0.5, rel=0.15)
    assert "lags" in top.description and "delay" in top.description


def test_resonant_part_is_a_resonance_in_every_channel() -> None:
    hm = _hm()
    part = L.ResonantPart("large", hm.arms[0].cable.length_m + 0.02, 0.03, 42.0)
    chans = _channels(L.LadderTruth(hm, extras=(part,)), hm, (L.shaker(120),))
    regions = [r for r in unexplained_regions(chans) if r.overlaps(36.0, 48.0)]
    assert {r.channel for r in regions} == {"acc1", "acc2", "force"}
    assert all(r.pattern == "every_channel" for r in regions)
    assert any(r.resonance_hz is not None and abs(r.resonance_hz - 42.0) < 4 for r in regions)
    assert any("part the model does not have" in r.description for r in regions)


def test_excess_is_the_chi_square_above_its_expectation() -> None:
    hm = _hm()
    art = (L.ChannelArtefact("acc2", "mounting_resonance", 68.0, 0.06),)
    chans = _channels(L.LadderTruth(hm), hm, (L.shaker(120),), art)
    top = unexplained_regions(chans)[0]
    ch = next(c for c in chans if c.channel == "acc2")
    m = (ch.frequency_hz >= top.f_low_hz) & (ch.frequency_hz <= top.f_high_hz)
    assert top.excess == pytest.approx(ch.chi2_terms()[m].sum() - 2 * m.sum())
