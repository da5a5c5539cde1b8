"""A fifth held-out suite (issue 10), written after the fourth holdout's one run and
before the rules it prompted were tried on anything but that suite's campaigns.

It is run once, at the end of that session, on its final code; see docs/diagnosis.md.
The fourth holdout's simulator (the exact continuous beam, :mod:`.exact_beam`) and lab
error model (:class:`.ladder_holdout4.LabErrors`) in other settings, on two other
geometries: a damper whose engineer already models a pitching clamp, and an asymmetric
pair with a sensor on each weight.  Cam recordings sweep down here, the shaker from 5 to
90 Hz.  What the fourth holdout found wanting gets new data: a cubic spring on one arm
of a damper whose sensors see both arms, an added arm on a pitching clamp, nulls under
heavy-tailed noise and under filters.
"""

from __future__ import annotations

from sbcore.model import (
    Clamp,
    ConstantDamping,
    Damper,
    InverseFrequencyDamping,
    Sensor,
)
from sbcore.nonlinear import CubicStiffness
from sbcore.parameters import with_parameters

from . import ladder_suite as L
from .ladder_holdout4 import Holdout4Case, LabErrors, _arm, _law, score
from .qa_suite import _only

__all__ = ["CASES", "score"]


def pitching() -> Damper:
    """Two arms on a clamp the engineer models as pitching (1500 N m/rad)."""
    law = InverseFrequencyDamping(6.0)
    return Damper("H5 pitching", Clamp(mass_kg=0.55, rotational_stiffness_Nm_per_rad=1500.0),
                  (_arm("big", "right", 0.14, 7.0, 0.45, 1.25, 0.022, 4e-3, law),
                   _arm("small", "left", 0.1, 4.5, 0.45, 0.6, 0.014, 1.5e-3, law)),
                  (Sensor("big_wt", "big", 0.165), Sensor("small_wt", "small", 0.115),
                   Sensor("big_cab", "big", 0.07)))


def asym() -> Damper:
    """An asymmetric rigid-clamp pair, constant loss factor, a sensor on each weight."""
    law = ConstantDamping(0.05)
    return Damper("H5 asym", Clamp(mass_kg=0.4),
                  (_arm("long", "left", 0.15, 6.0, 0.48, 1.0, 0.025, 3.2e-3, law),
                   _arm("short", "right", 0.085, 2.6, 0.48, 0.55, 0.012, 1.1e-3, law)),
                  (Sensor("long_wt", "long", 0.175), Sensor("short_wt", "short", 0.097)))


def cam5(e_mm: float) -> L.Rig:
    """A cam recording from 5 to 17.5 Hz in 0.15 Hz steps (swept down by the rig; the
    file holds the steps in order)."""
    return L.Rig("cam", e_mm, (5.0, 17.5, 0.15), force=False)


def shaker5(points: int = 150) -> L.Rig:
    return L.Rig("shaker", grid=(5.0, 90.0, float(points)), velocity_m_s=0.09)


def _cases() -> tuple[L.LadderCase, ...]:
    pi, asy = pitching(), asym()
    k = "clamp.rotational_stiffness_Nm_per_rad"
    lin = (cam5(0.5), cam5(1.1), shaker5())
    nl = tuple(cam5(e) for e in (0.35, 0.8, 1.25, 1.7)) + (shaker5(90),)
    lab = LabErrors(relative=0.006, phase_deg=0.3, t_dof=6.0, lowpass_hz=(3000.0, 8000.0),
                    highpass_hz=(0.04, 0.1), reference_highpass_hz=0.06)
    heavy = LabErrors(relative=0.012, t_dof=3.0, outlier_rate=0.008, outlier_sigma=5.0)
    filters = LabErrors(lowpass_hz=(1000.0, 3000.0), highpass_hz=(0.08, 0.25),
                        reference_highpass_hz=0.15, eccentricity_spread=0.04,
                        frequency_error=2e-4)
    det = L.detuned
    C = Holdout4Case
    E = L.Expectation
    T = L.LadderTruth
    cases: list[L.LadderCase] = [
        C("h5_mass_pitching_small_wt_20g", "single",
          T(with_parameters(pi, {"small_wt.mass_kg": 0.02})), det(pi), lin, L.QUIET,
          E(("sensor_mass",)), seed=1301, lab=lab),
        C("h5_clamp_asym_500", "single", T(with_parameters(asy, {k: 500.0})), det(asy, 0.92),
          lin, L.QUIET, E(("clamp_compliance",)), seed=1302, lab=lab),
        C("h5_law_asym", "single", T(_law(asy, InverseFrequencyDamping(4.0))), det(asy, 1.08),
          lin, L.QUIET, E(("damping_law",)), seed=1303, lab=lab),
        C("h5_cubic_asym_short_arm", "single", T(asy, (CubicStiffness("short", 5e6),)),
          det(asy), nl, L.QUIET, E(("cubic_stiffness",)), seed=1304, lab=lab),
        C("h5_pair_arm+clamp_asym", "pair", T(with_parameters(asy, {k: 700.0})),
          det(_only(asy, "long")), lin, L.QUIET, E(("missing_arm", "clamp_compliance")),
          seed=1311, lab=lab, sensors=("long_wt",)),
        C("h5_two_masses_pitching", "second_instance",
          T(with_parameters(pi, {"big_wt.mass_kg": 0.03, "big_cab.mass_kg": 0.02})),
          det(pi, 1.08), lin, L.QUIET, E(("sensor_mass", "sensor_mass")), seed=1312, lab=lab),
        C("h5_triple_law+mass+clamp_asym", "triple",
          T(with_parameters(_law(asy, InverseFrequencyDamping(4.0)),
                            {"long_wt.mass_kg": 0.03, k: 600.0})), det(asy), lin, L.QUIET,
          E(("damping_law", "sensor_mass", "clamp_compliance")), seed=1313, lab=lab),
        C("h5_outside_part_pitching_big_cable_26hz", "outside",
          T(pi, extras=(L.ResonantPart("big", 0.1, 0.035, 26.0, 0.05),)), det(pi), lin,
          L.QUIET, E(unexplained=True, band_hz=(21.0, 32.0)), seed=1321, lab=lab),
        C("h5_outside_rocking_asym", "outside", T(asy, extras=(L.BaseRocking(1.2),)),
          det(asy, 0.92), lin, L.QUIET, E(unexplained=True), seed=1322, lab=lab),
        C("h5_artefact_delay_small_wt", "artefact", T(pi), det(pi), lin, L.QUIET,
          E(unexplained=True, channel="small_wt", band_hz=(40.0, 90.0)), seed=1323, lab=lab,
          artefacts=(L.ChannelArtefact("small_wt", "delay", 0.5),)),
        C("h5_null_pitching_heavy_tail", "null", T(pi), det(pi, 0.92), lin, L.QUIET, E(),
          seed=1331, lab=heavy),
        C("h5_null_asym_filters", "null", T(asy), det(asy, 1.08), lin, L.QUIET, E(),
          seed=1332, lab=filters),
    ]
    return tuple(cases)


CASES: tuple[L.LadderCase, ...] = _cases()
