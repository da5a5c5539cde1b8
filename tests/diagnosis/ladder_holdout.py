"""A held-out multi-effect suite for the step-by-step diagnosis (issue 10).

:mod:`ladder_suite` was used to develop the ladder's rules (the provisional steps, the
per-channel stop rule, when an adopted nonlinear effect is converged — see
docs/diagnosis.md), so it is a tuning suite.  These campaigns were written afterwards,
run once and not tuned on: the QA suite's four geometries (:mod:`qa_suite`: one- and
two-arm dampers of other sizes, other damping laws, sensors on the weight), strand
friction of five and of two sliders at other thresholds, a cubic spring, effects paired
differently from the tuning suite, and the tuning suite's simulator (exact time
integration of friction, harmonic balance with five harmonics for cubic springs, a
direct solve for the rest) and its error models in other combinations.
"""

from __future__ import annotations

from sbcore.hbm.damper import CubicStiffness, StrandFriction
from sbcore.parameters import with_parameters

from .ladder_suite import (
    ERROR_MODELS,
    ChannelArtefact,
    ErrorModel,
    Expectation,
    LadderCase,
    LadderTruth,
    ResonantPart,
    cam,
    score,
    shaker,
)
from .qa_suite import _detuned, _only, long_left, short_right, soft_pair, stiff_pair

__all__ = ["CASES", "score"]

FOUR = (0.3, 0.7, 1.1, 1.5)


def _cases() -> tuple[LadderCase, ...]:
    ll, sp, sr, so = long_left(), stiff_pair(), short_right(), soft_pair()
    k = "clamp.rotational_stiffness_Nm_per_rad"
    mixed = ErrorModel(relative=0.01, floor=0.008, delay_s=8e-5, gain_slope=0.008)
    nl_rigs = tuple(cam(e, 0.375) for e in FOUR) + (shaker(70),)
    lin_rigs = (cam(0.5), cam(1.2), shaker(120))
    five = StrandFriction("arm", 0.2, (0.1, 0.2, 0.4, 0.8, 1.6))
    c = [
        LadderCase("hold_pair_mass+clamp_long", "pair",
                   LadderTruth(with_parameters(ll, {"s_wt.mass_kg": 0.04, k: 400.0})),
                   _detuned(ll), lin_rigs, ERROR_MODELS["delay"],
                   Expectation(("sensor_mass", "clamp_compliance")), seed=901),
        LadderCase("hold_pair_friction5+mass_long", "pair",
                   LadderTruth(with_parameters(ll, {"s_tip.mass_kg": 0.02}), (five,)),
                   _detuned(ll), nl_rigs, ERROR_MODELS["floor"],
                   Expectation(("friction_hysteresis", "sensor_mass")), seed=902),
        LadderCase("hold_pair_arm+clamp_stiff", "pair",
                   LadderTruth(with_parameters(sp, {k: 1500.0})),
                   _detuned(_only(sp, "heavy"), 0.9), lin_rigs, ERROR_MODELS["gain_slope"],
                   Expectation(("missing_arm", "clamp_compliance")), seed=903),
        LadderCase("hold_pair_cubic+mass_short", "pair",
                   LadderTruth(with_parameters(sr, {"w.mass_kg": 0.03}),
                               (CubicStiffness("main", 2e7),)),
                   _detuned(sr), nl_rigs, ERROR_MODELS["reference"],
                   Expectation(("cubic_stiffness", "sensor_mass")), seed=904),
        LadderCase("hold_pair_friction2+arm_soft", "pair",
                   LadderTruth(so, (StrandFriction("big", 0.3, (0.15, 0.6)),
                                    StrandFriction("stub", 0.3, (0.15, 0.6)))),
                   _detuned(_only(so, "big")), nl_rigs, mixed,
                   Expectation(("missing_arm", "friction_hysteresis")), seed=905),
        LadderCase("hold_triple_arm+friction+mass_stiff", "triple",
                   LadderTruth(with_parameters(sp, {"h2.mass_kg": 0.025}),
                               (StrandFriction("heavy", 0.3, (0.1, 0.3, 0.9)),
                                StrandFriction("light", 0.3, (0.1, 0.3, 0.9)))),
                   _detuned(_only(sp, "heavy")), nl_rigs, ERROR_MODELS["all"],
                   Expectation(("missing_arm", "friction_hysteresis", "sensor_mass")),
                   seed=906),
        LadderCase("hold_outside_resonant_part_short", "outside",
                   LadderTruth(sr, extras=(ResonantPart("main", 0.118, 0.04, 33.0),)),
                   _detuned(sr), lin_rigs, ERROR_MODELS["gain_slope"],
                   Expectation(unexplained=True, band_hz=(28.0, 38.0)), seed=907),
        LadderCase("hold_artefact_mounting_resonance_s_mid", "artefact", LadderTruth(ll),
                   _detuned(ll, 0.92), (cam(0.8), shaker(120)), mixed,
                   Expectation(unexplained=True, channel="s_mid", band_hz=(45.0, 70.0)),
                   artefacts=(ChannelArtefact("s_mid", "mounting_resonance", 55.0, 0.05),),
                   seed=908),
        LadderCase("hold_null_stiff_all", "null", LadderTruth(sp), _detuned(sp, 1.1), lin_rigs,
                   ERROR_MODELS["all"], Expectation(), seed=909),
        LadderCase("hold_null_soft_mixed", "null", LadderTruth(so), _detuned(so, 0.9),
                   tuple(cam(e) for e in (0.4, 0.9, 1.5)), mixed, Expectation(), seed=910),
    ]
    return tuple(c)


CASES: tuple[LadderCase, ...] = _cases()
