"""A second held-out suite (issue 10): nulls, physics outside the catalogue and
measurement-chain artefacts on the QA geometries, under the error models in other
combinations and sizes.

Written after :mod:`ladder_holdout` had been run, before any change, and run once on the
final code of the session: a check of the verdicts the acceptance names for these kinds —
no false alarm on a null, ``unexplained`` with a region on the right channel and band for
an artefact, no structural effect for physics outside the catalogue.
"""

from __future__ import annotations

from . import ladder_suite as L
from .qa_suite import _detuned, long_left, short_right, soft_pair, stiff_pair

score = L.score

__all__ = ["CASES", "score"]


def _cases() -> tuple[L.LadderCase, ...]:
    ll, sp, sr, so = long_left(), stiff_pair(), short_right(), soft_pair()
    lin = (L.cam(0.5), L.cam(1.2), L.shaker(120))
    cams = tuple(L.cam(e) for e in (0.3, 0.8, 1.4))
    big = L.ErrorModel(relative=0.02, phase_deg=1.0, calibration=0.01, floor=0.015,
                       delay_s=1e-4, gain_slope=0.01, reference_relative=0.015,
                       reference_phase_deg=0.8, eccentricity_error=0.05)
    c: list[L.LadderCase] = []
    # -- nulls: every geometry, every error model in turn, and all at their largest --
    for j, (name, em) in enumerate(L.ERROR_MODELS.items()):
        d = (ll, sp, sr, so)[j % 4]
        rigs = lin if j % 2 else cams
        c.append(L.LadderCase(f"hold2_null_{d.name.split()[1]}_{name}", "null", L.LadderTruth(d),
                              _detuned(d, 0.9 if j % 2 else 1.1), rigs, em, L.Expectation(),
                              seed=1000 + j))
    c.append(L.LadderCase("hold2_null_pair_all_large", "null", L.LadderTruth(sp), _detuned(sp),
                          lin, big, L.Expectation(), seed=1010))
    # -- outside the catalogue --
    c += [
        L.LadderCase("hold2_outside_resonant_part_long_weight", "outside",
                     L.LadderTruth(ll, extras=(L.ResonantPart("arm", 0.16, 0.05, 24.0),)),
                     _detuned(ll), lin, L.ERROR_MODELS["delay"],
                     L.Expectation(unexplained=True, band_hz=(20.0, 30.0)), seed=1020),
        L.LadderCase("hold2_outside_air_damping_short", "outside",
                     L.LadderTruth(sr, extras=(L.AirDamping("main", 2.0),)), _detuned(sr), lin,
                     L.ERROR_MODELS["gain_slope"], L.Expectation(unexplained=True), seed=1021),
        L.LadderCase("hold2_outside_base_rocking_soft", "outside",
                     L.LadderTruth(so, extras=(L.BaseRocking(0.8),)), _detuned(so), lin,
                     L.ERROR_MODELS["reference"], L.Expectation(unexplained=True), seed=1022),
    ]
    # -- measurement chain, one channel --
    c += [
        L.LadderCase("hold2_artefact_high_pass_h2", "artefact", L.LadderTruth(sp), _detuned(sp),
                     cams, L.ERROR_MODELS["floor"],
                     L.Expectation(unexplained=True, channel="h2", band_hz=(5.0, 9.0)),
                     artefacts=(L.ChannelArtefact("h2", "high_pass", 0.9),), seed=1030),
        L.LadderCase("hold2_artefact_delay_w", "artefact", L.LadderTruth(sr), _detuned(sr, 0.9),
                     (L.shaker(120),), L.ERROR_MODELS["gain_slope"],
                     L.Expectation(unexplained=True, channel="w", band_hz=(40.0, 80.0)),
                     artefacts=(L.ChannelArtefact("w", "delay", 0.5),), seed=1031),
        L.LadderCase("hold2_artefact_mounting_resonance_b1", "artefact", L.LadderTruth(so),
                     _detuned(so), lin, L.ERROR_MODELS["delay"],
                     L.Expectation(unexplained=True, channel="b1", band_hz=(50.0, 80.0)),
                     artefacts=(L.ChannelArtefact("b1", "mounting_resonance", 62.0, 0.05),),
                     seed=1032),
    ]
    return tuple(c)


CASES: tuple[L.LadderCase, ...] = _cases()
