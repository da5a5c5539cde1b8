"""An independent QA suite of synthetic campaigns for the missing-physics diagnosis.

It differs from :mod:`suite` on purpose: four other geometries (cables 0.06--0.15 m, EI
1.6--12 N m^2, weights 0.4--1.4 kg, one- and two-arm dampers on either side, sensors on
the cable and on the weight), other noise (1--3 % magnitude, 0.5--2 degrees phase,
calibration 0--1.5 %), effects from barely detectable to strong, cam campaigns of 2, 3
or 5 levels (0.25--1.5 mm, 5--17 Hz, swept up and down), single 150-point shaker
recordings (5--80 Hz, about 0.1 m/s, with force) and mixed campaigns, and null
campaigns of each kind.  Where an effect is nonlinear, the truth's law differs from the
diagnosis' candidate: strand friction with five or two sliders at other thresholds (the
candidate has three at 0.5/1/2 x), cubic springs on the end node's rotation or on a
middle node (the candidate acts on the end node's deflection).

The engineer's model is the truth minus the effect, with the cable values a real
engineer would not know (bending stiffness, damping coefficient) off by 8--12 %.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

from sbcore.hbm.damper import CubicStiffness, StrandFriction
from sbcore.model import (
    Arm,
    Cable,
    Clamp,
    ConstantDamping,
    Damper,
    InverseFrequencyDamping,
    Sensor,
    Weight,
    half_model,
)
from sbcore.parameters import with_parameters
from sbcore.recordings import SteppedSine
from sbcore.testing import CamTest, Noise, ShakerTest, Truth, simulate_campaign

from .suite import detuned as _detuned

__all__ = ["QA_CASES", "QACase", "TEST_SELECTION"]


@dataclass(frozen=True)
class QACase:
    """One QA campaign and the verdict it must produce.

    Attributes
    ----------
    name : str
    expected : str
        Effect id, or ``"none"``.
    truth : Truth
    model : Damper
        The engineer's model.
    tests : tuple
        CamTest / ShakerTest items.
    noise : Noise
    seed : int
    recover : tuple of (str, float)
        Report keys of the best model and their true values (checked within 35 %).
    rig : str
        ``"cam"``, ``"shaker"`` or ``"mixed"``.
    """

    name: str
    expected: str
    truth: Truth
    model: Damper
    tests: tuple[CamTest | ShakerTest, ...]
    noise: Noise
    seed: int
    recover: tuple[tuple[str, float], ...] = ()

    @property
    def rig(self) -> str:
        kinds = {type(t).__name__ for t in self.tests}
        if kinds == {"CamTest"}:
            return "cam"
        return "shaker" if kinds == {"ShakerTest"} else "mixed"

    def recordings(self) -> list[SteppedSine]:
        """The campaign's recordings (deterministic for the case's seed)."""
        return simulate_campaign(self.truth, self.tests, rng=self.seed, noise=self.noise)


def _arm(name: str, side: str, length: float, ei: float, mass: float, inertia: float,
         cg: float, law) -> Arm:
    return Arm(name, side, Cable(length, ei, 0.45, 8, law), Weight(mass, cg, inertia))  # type: ignore[arg-type]


def long_left() -> Damper:
    """One long soft arm on the left, constant loss factor; sensors on cable, tip and weight
    (first mode 7.0 Hz, second 37 Hz)."""
    arm = _arm("arm", "left", 0.14, 4.5, 1.3, 4.5e-3, 0.025, ConstantDamping(0.05))
    return Damper("QA long left", Clamp(mass_kg=0.4), (arm,),
                  (Sensor("s_mid", "arm", 0.07), Sensor("s_tip", "arm", 0.14),
                   Sensor("s_wt", "arm", 0.17)))


def stiff_pair() -> Damper:
    """Two stiff arms (12.2 and 16.6 Hz alone), inverse-frequency damping; sensors on the
    heavy arm's cable and tip."""
    law = InverseFrequencyDamping(5.0)
    return Damper("QA stiff pair", Clamp(mass_kg=0.6),
                  (_arm("heavy", "right", 0.13, 12.0, 1.4, 4e-3, 0.022, law),
                   _arm("light", "left", 0.10, 4.0, 0.45, 1.2e-3, 0.012, law)),
                  (Sensor("h1", "heavy", 0.06), Sensor("h2", "heavy", 0.13)))


def short_right() -> Damper:
    """One short soft arm on the right (8.3 and 44 Hz); one sensor on the cable, one on
    the weight."""
    arm = _arm("main", "right", 0.10, 1.6, 0.7, 2e-3, 0.018, InverseFrequencyDamping(7.0))
    return Damper("QA short right", Clamp(mass_kg=0.3), (arm,),
                  (Sensor("c", "main", 0.05), Sensor("w", "main", 0.118)))


def soft_pair() -> Damper:
    """A soft long arm (7.0 Hz) and a short stiff one (25 Hz alone: outside the cam band),
    constant loss factor; sensors on the long arm."""
    law = ConstantDamping(0.08)
    return Damper("QA soft pair", Clamp(mass_kg=0.45),
                  (_arm("big", "right", 0.15, 4.0, 1.0, 3e-3, 0.02, law),
                   _arm("stub", "left", 0.06, 3.0, 0.4, 1e-3, 0.01, law)),
                  (Sensor("b1", "big", 0.08), Sensor("b2", "big", 0.15)))


def _only(damper: Damper, arm: str) -> Damper:
    """One arm of ``damper`` with its sensors (the other arm is the missing one)."""
    return replace(half_model(damper, arm), name=f"{damper.name} ({arm} only)")


def _cams(levels: Sequence[float], direction: str = "up") -> tuple[CamTest, ...]:
    return tuple(CamTest(e, direction=direction) for e in levels)  # type: ignore[arg-type]


FIVE = (0.25, 0.5, 0.8, 1.1, 1.5)
THREE = (0.3, 0.9, 1.5)
TWO = (0.5, 1.5)
SHAKER = (ShakerTest(points=150, clamp_velocity_m_s=0.1),)
SHAKER_DOWN = (ShakerTest(points=150, clamp_velocity_m_s=0.09, direction="down"),)
MIXED = _cams(THREE) + (ShakerTest(points=150, clamp_velocity_m_s=0.11),)


def _cases() -> tuple[QACase, ...]:
    ll, sp, sr, so = long_left(), stiff_pair(), short_right(), soft_pair()
    n1 = Noise(0.01, 0.5, 0.0, 0.0)
    n2 = Noise(0.02, 1.0, 0.01, 0.5)
    n3 = Noise(0.03, 2.0, 0.015, 0.8)
    n15 = Noise(0.015, 0.7, 0.005, 0.3)
    k = "clamp.rotational_stiffness_Nm_per_rad"
    c = []
    # -- nulls, every rig --
    c += [
        QACase("qa_null_long_cam5", "none", Truth(ll), _detuned(ll), _cams(FIVE), n2, 101),
        QACase("qa_null_pair_shaker", "none", Truth(sp), _detuned(sp, 0.9), SHAKER, n1, 102),
        QACase("qa_null_short_cam2", "none", Truth(sr), _detuned(sr), _cams(TWO), n3, 103),
        QACase("qa_null_soft_mixed", "none", Truth(so), _detuned(so, 1.08), MIXED, n15, 104),
        QACase("qa_null_long_shaker_down", "none", Truth(ll), _detuned(ll, 0.92), SHAKER_DOWN,
               n3, 105),
        QACase("qa_null_pair_cam5_down", "none", Truth(sp), _detuned(sp), _cams(FIVE, "down"),
               n3, 106),
        QACase("qa_null_short_shaker", "none", Truth(sr), _detuned(sr, 1.12), SHAKER, n2, 107),
    ]
    # -- sensor mass: barely to strong, on the cable and on the weight --
    c += [
        QACase("qa_mass_long_cam5_tip15g", "sensor_mass",
               Truth(with_parameters(ll, {"s_tip.mass_kg": 0.015})), _detuned(ll), _cams(FIVE),
               n1, 111, (("mass_kg", 0.015),)),
        QACase("qa_mass_pair_shaker_25g", "sensor_mass",
               Truth(with_parameters(sp, {"h2.mass_kg": 0.025})), _detuned(sp), SHAKER, n2, 112,
               (("mass_kg", 0.025),)),
        QACase("qa_mass_short_cam3_weight50g", "sensor_mass",
               Truth(with_parameters(sr, {"w.mass_kg": 0.05})), _detuned(sr), _cams(THREE), n3,
               113, (("mass_kg", 0.05),)),
        QACase("qa_mass_soft_mixed_cable20g", "sensor_mass",
               Truth(with_parameters(so, {"b1.mass_kg": 0.02})), _detuned(so), MIXED, n15, 114,
               (("mass_kg", 0.02),)),
    ]
    # -- clamp compliance: two-arm (the other arm shows) and one-arm (vs sensor mass) --
    c += [
        QACase("qa_clamp_pair_cam5_2000", "clamp_compliance",
               Truth(with_parameters(sp, {k: 2000.0})), _detuned(sp), _cams(FIVE), n2, 121,
               (("rotational_stiffness_Nm_per_rad", 2000.0),)),
        QACase("qa_clamp_long_shaker_400", "clamp_compliance",
               Truth(with_parameters(ll, {k: 400.0})), _detuned(ll), SHAKER, n2, 122,
               (("rotational_stiffness_Nm_per_rad", 400.0),)),
        QACase("qa_clamp_short_cam5_120", "clamp_compliance",
               Truth(with_parameters(sr, {k: 120.0})), _detuned(sr, 0.9), _cams(FIVE), n3, 123,
               (("rotational_stiffness_Nm_per_rad", 120.0),)),
        QACase("qa_clamp_soft_shaker_5000", "clamp_compliance",
               Truth(with_parameters(so, {k: 5000.0})), _detuned(so), SHAKER, n1, 124,
               (("rotational_stiffness_Nm_per_rad", 5000.0),)),
    ]
    # -- damping law: shaker (several modes), cam (one mode), mixed --
    c += [
        QACase("qa_law_long_shaker", "damping_law",
               Truth(ll.replace_arm("arm", cable=replace(ll.arms[0].cable,
                                                         damping=InverseFrequencyDamping(1.8)))),
               _detuned(ll), SHAKER, n2, 131),
        QACase("qa_law_pair_cam5", "damping_law", Truth(sp),
               _detuned(with_parameters(sp, {})).replace_arm(
                   "heavy", cable=replace(sp.arms[0].cable, damping=ConstantDamping(0.066)))
               .replace_arm("light", cable=replace(sp.arms[1].cable,
                                                   damping=ConstantDamping(0.066))),
               _cams(FIVE), n15, 132),
        QACase("qa_law_short_mixed", "damping_law",
               Truth(sr.replace_arm("main", cable=replace(sr.arms[0].cable,
                                                          damping=ConstantDamping(0.13)))),
               _detuned(sr), MIXED, n2, 133),
    ]
    # -- missing arm: resonances in band, out of the cam band, shaker --
    sp_light = replace(sp, sensors=(Sensor("l1", "light", 0.05), Sensor("l2", "light", 0.10)))
    c += [
        QACase("qa_arm_soft_cam5_stub_out_of_band", "missing_arm", Truth(so),
               _detuned(_only(so, "big")), _cams(FIVE), n2, 141),
        QACase("qa_arm_pair_shaker", "missing_arm", Truth(sp), _detuned(_only(sp, "heavy")),
               SHAKER, n3, 142),
        QACase("qa_arm_pair_cam3_heavy_missing", "missing_arm", Truth(sp_light),
               _detuned(_only(sp_light, "light"), 0.9), _cams(THREE, "down"), n15, 143),
        QACase("qa_arm_soft_shaker", "missing_arm", Truth(so), _detuned(_only(so, "big")),
               SHAKER_DOWN, n2, 144),
    ]
    # -- strand friction: other slider laws than the candidate's --
    c += [
        QACase("qa_friction_long_cam5_5sliders", "friction_hysteresis",
               Truth(ll, (StrandFriction("arm", 0.2, (0.1, 0.2, 0.4, 0.8, 1.6)),)),
               _detuned(ll), _cams(FIVE), n2, 151),
        QACase("qa_friction_short_cam5_strong", "friction_hysteresis",
               Truth(sr, (StrandFriction("main", 0.6, (0.1, 0.5)),)), _detuned(sr, 0.92),
               _cams(FIVE, "down"), n15, 152),
        QACase("qa_friction_pair_cam2", "friction_hysteresis",
               Truth(sp, (StrandFriction("heavy", 0.25, (0.1, 0.4)),
                          StrandFriction("light", 0.25, (0.1, 0.4)))),
               _detuned(sp), _cams(TWO), n2, 153),
        QACase("qa_friction_short_shaker", "friction_hysteresis",
               Truth(sr, (StrandFriction("main", 0.3, (0.3, 1.0, 3.0)),)), _detuned(sr),
               SHAKER, n2, 154),
    ]
    # -- cubic stiffness: on the end rotation, on a middle node, softening --
    c += [
        QACase("qa_cubic_short_cam5_rotation", "cubic_stiffness",
               Truth(sr, (CubicStiffness("main", 1.5e2, rotation=True),)), _detuned(sr),
               _cams(FIVE), n15, 161),
        QACase("qa_cubic_long_cam3_midnode_soft", "cubic_stiffness",
               Truth(ll, (CubicStiffness("arm", -1e8, node=5),)), _detuned(ll),
               _cams(THREE), n2, 162),
        QACase("qa_cubic_pair_cam5_down", "cubic_stiffness",
               Truth(sp, (CubicStiffness("heavy", 2e8),)), _detuned(sp), _cams(FIVE, "down"),
               n2, 163),
        QACase("qa_cubic_short_shaker", "cubic_stiffness",
               Truth(sr, (CubicStiffness("main", 2e7),)), _detuned(sr), SHAKER, n2, 164),
    ]
    return tuple(c)


QA_CASES: tuple[QACase, ...] = _cases()

#: the campaigns the test runs (the others only in ``benchmarks/qa_diagnosis.py``)
TEST_SELECTION = (
    "qa_null_pair_shaker", "qa_null_short_cam2", "qa_null_soft_mixed",
    "qa_mass_pair_shaker_25g", "qa_mass_short_cam3_weight50g",
    "qa_clamp_pair_cam5_2000", "qa_clamp_short_cam5_120",
    "qa_law_long_shaker", "qa_arm_soft_cam5_stub_out_of_band", "qa_arm_pair_shaker",
    "qa_friction_long_cam5_5sliders", "qa_friction_pair_cam2", "qa_cubic_short_cam5_rotation",
    "qa_cubic_short_shaker",
    # a spurious 1 g sensor mass after a cubic spring left unconverged by its short search
    # (now every adopted nonlinear effect is converged, sbcore.diagnosis.ladder)
    "qa_cubic_long_cam3_midnode_soft",
)
