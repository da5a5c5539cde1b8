"""A third held-out suite (issue 10): physics outside the catalogue that an added mass can
imitate, and real sensor masses beside it.

Written at the start of a session, before the rules were changed to answer the second
holdout's false alarms (a resonant part on a weight and base rocking, each taken for a
sensor's mass), and run once on that session's final code.  Its resonant parts sit at other
points (weights, mid-cable, near and away from a sensor) with their own resonances low, in
the middle and high in the band; base rocking at other sizes; real masses of 12-45 g alone,
in pairs, beside a clamp spring, a missing arm and strand friction — so that a rule that
refuses the imitations but also refuses real masses shows here.  The QA suite's geometries,
the tuning suite's simulator and error models in other combinations.
"""

from __future__ import annotations

from sbcore.hbm.damper import StrandFriction
from sbcore.parameters import with_parameters

from . import ladder_suite as L
from .qa_suite import _detuned, _only, long_left, short_right, soft_pair, stiff_pair

score = L.score

__all__ = ["CASES", "score"]


def _cases() -> tuple[L.LadderCase, ...]:
    ll, sp, sr, so = long_left(), stiff_pair(), short_right(), soft_pair()
    k = "clamp.rotational_stiffness_Nm_per_rad"
    lin = (L.cam(0.5), L.cam(1.2), L.shaker(120))
    lin2 = (L.cam(0.7), L.shaker(120))
    nl_rigs = tuple(L.cam(e, 0.375) for e in (0.3, 0.7, 1.1, 1.5)) + (L.shaker(70),)
    em = L.ERROR_MODELS
    mixed = L.ErrorModel(relative=0.008, floor=0.006, delay_s=6e-5, gain_slope=0.006)
    part, rock = L.ResonantPart, L.BaseRocking
    c = [
        # -- outside the catalogue: parts with their own resonance, rocking, air --
        L.LadderCase("hold3_outside_part_stiff_weight_18hz", "outside",
                     L.LadderTruth(sp, extras=(part("heavy", 0.15, 0.04, 18.0),)),
                     _detuned(sp), lin, em["floor"],
                     L.Expectation(unexplained=True, band_hz=(14.0, 23.0)), seed=1101),
        L.LadderCase("hold3_outside_part_short_cable_28hz", "outside",
                     L.LadderTruth(sr, extras=(part("main", 0.05, 0.02, 28.0),)),
                     _detuned(sr, 0.92), lin, em["delay"],
                     L.Expectation(unexplained=True, band_hz=(22.0, 35.0)), seed=1102),
        L.LadderCase("hold3_outside_part_soft_weight_45hz", "outside",
                     L.LadderTruth(so, extras=(part("big", 0.17, 0.06, 45.0),)),
                     _detuned(so), lin, em["gain_slope"],
                     L.Expectation(unexplained=True, band_hz=(36.0, 56.0)), seed=1103),
        L.LadderCase("hold3_outside_part_long_midcable_12hz", "outside",
                     L.LadderTruth(ll, extras=(part("arm", 0.09, 0.025, 12.0, 0.06),)),
                     _detuned(ll, 1.08), lin, em["reference"],
                     L.Expectation(unexplained=True, band_hz=(9.0, 15.0)), seed=1104),
        L.LadderCase("hold3_outside_part_long_weight_60hz", "outside",
                     L.LadderTruth(ll, extras=(part("arm", 0.18, 0.05, 60.0),)),
                     _detuned(ll), lin2, mixed,
                     L.Expectation(unexplained=True, band_hz=(48.0, 75.0)), seed=1105),
        L.LadderCase("hold3_outside_rocking_stiff", "outside",
                     L.LadderTruth(sp, extras=(rock(0.6),)), _detuned(sp, 0.9), lin,
                     em["floor"], L.Expectation(unexplained=True), seed=1106),
        L.LadderCase("hold3_outside_rocking_long", "outside",
                     L.LadderTruth(ll, extras=(rock(1.4),)), _detuned(ll), lin,
                     em["delay"], L.Expectation(unexplained=True), seed=1107),
        L.LadderCase("hold3_outside_air_soft", "outside",
                     L.LadderTruth(so, extras=(L.AirDamping("big", 1.8),)), _detuned(so),
                     lin, em["reference"], L.Expectation(unexplained=True), seed=1108),
        # -- real masses: alone, two, beside other effects --
        L.LadderCase("hold3_mass_stiff_h1_12g", "single",
                     L.LadderTruth(with_parameters(sp, {"h1.mass_kg": 0.012})),
                     _detuned(sp), lin, em["delay"], L.Expectation(("sensor_mass",)),
                     seed=1111),
        L.LadderCase("hold3_mass_short_w_45g", "single",
                     L.LadderTruth(with_parameters(sr, {"w.mass_kg": 0.045})),
                     _detuned(sr, 1.08), lin, em["floor"], L.Expectation(("sensor_mass",)),
                     seed=1112),
        L.LadderCase("hold3_mass_long_tip_20g", "single",
                     L.LadderTruth(with_parameters(ll, {"s_tip.mass_kg": 0.02})),
                     _detuned(ll, 0.92), lin2, em["gain_slope"],
                     L.Expectation(("sensor_mass",)), seed=1113),
        L.LadderCase("hold3_mass_soft_b2_30g", "single",
                     L.LadderTruth(with_parameters(so, {"b2.mass_kg": 0.03})),
                     _detuned(so), lin, em["all"], L.Expectation(("sensor_mass",)),
                     seed=1114),
        L.LadderCase("hold3_two_masses_stiff", "second_instance",
                     L.LadderTruth(with_parameters(sp, {"h1.mass_kg": 0.02,
                                                        "h2.mass_kg": 0.035})),
                     _detuned(sp, 1.08), lin, mixed,
                     L.Expectation(("sensor_mass", "sensor_mass")), seed=1115),
        L.LadderCase("hold3_pair_mass+clamp_soft", "pair",
                     L.LadderTruth(with_parameters(so, {"b2.mass_kg": 0.025, k: 700.0})),
                     _detuned(so, 0.92), lin, em["reference"],
                     L.Expectation(("sensor_mass", "clamp_compliance")), seed=1116),
        L.LadderCase("hold3_pair_arm+mass_soft", "pair",
                     L.LadderTruth(with_parameters(so, {"b1.mass_kg": 0.02})),
                     _detuned(_only(so, "big")), lin, em["delay"],
                     L.Expectation(("missing_arm", "sensor_mass")), seed=1117),
        L.LadderCase("hold3_pair_friction+mass_short", "pair",
                     L.LadderTruth(with_parameters(sr, {"w.mass_kg": 0.025}),
                                   (StrandFriction("main", 0.25, (0.12, 0.35, 1.0)),)),
                     _detuned(sr), nl_rigs, em["gain_slope"],
                     L.Expectation(("friction_hysteresis", "sensor_mass")), seed=1118),
        # -- nulls --
        L.LadderCase("hold3_null_short_all", "null", L.LadderTruth(sr), _detuned(sr, 1.08),
                     lin, em["all"], L.Expectation(), seed=1121),
        L.LadderCase("hold3_null_long_mixed", "null", L.LadderTruth(ll), _detuned(ll, 0.92),
                     lin2, mixed, L.Expectation(), seed=1122),
    ]
    return tuple(c)


CASES: tuple[L.LadderCase, ...] = _cases()
