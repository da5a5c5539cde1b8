"""A fourth held-out suite (issue 10), built differently from the three before it.

Written at the start of a session (2026-12-22), before any rule of the diagnosis was
changed, and run once on that code; see docs/diagnosis.md for its result.  What differs:

* **Another simulator.**  Linear truths come from the exact continuous beam
  (:mod:`.exact_beam`: closed-form Euler--Bernoulli stretches, absolute displacements,
  the clamp force as root shear), not from finite elements.  Nonlinear truths are
  integrated in time as in the ladder suite.
* **Other damper geometries**: sensors on both arms, a sensor on each cable, a heavy long
  single arm, a light pair.
* **Another measurement-error model** (:class:`LabErrors`): heavy-tailed (Student t)
  reading noise, occasional outliers, a noise floor relative to each channel's largest
  reading, each channel's anti-aliasing filter (second-order Butterworth: a phase lag
  growing with frequency) and its AC coupling (first-order high-pass: a phase lead at low
  frequency), the reference accelerometer's own AC coupling, an eccentricity off by a
  different amount on each cam recording, and jitter of the reported frequency.
* **A drift between recordings**: the cable's bending stiffness changing from one
  recording to the next (the rig warming up), recorded in an order that is not the order
  of amplitude, so that no amplitude law explains it (kind ``"no_claim"``: any verdict
  that names no effect is right).

Run it with ``benchmarks/ladder_diagnosis.py --suite ladder_holdout4``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from sbcore.model import (
    Arm,
    Cable,
    Clamp,
    ConstantDamping,
    Damper,
    InverseFrequencyDamping,
    Sensor,
    Weight,
)
from sbcore.nonlinear import CubicStiffness, StrandFriction
from sbcore.parameters import with_parameters
from sbcore.recordings import SteppedSine

from . import ladder_suite as L
from .exact_beam import exact_response
from .qa_suite import _only

__all__ = ["CASES", "LabErrors", "score", "simulate"]


@dataclass(frozen=True)
class LabErrors:
    """Measurement errors of a lab's acquisition (not the diagnosis' assumed model).

    Parameters
    ----------
    relative, phase_deg : float
        Std of each reading's magnitude (relative) and phase [deg] error.
    t_dof : float
        Degrees of freedom of the Student t law of those errors (0: Gaussian).
    outlier_rate, outlier_sigma : float
        Fraction of readings hit by an outlier, and its size in units of ``relative``.
    calibration : float
        Std of each channel's constant gain error.
    floor_of_max : float
        Additive complex noise, std relative to the channel's largest true reading.
    lowpass_hz : (float, float)
        Each channel's anti-aliasing filter corner, drawn log-uniformly in this range
        (second-order Butterworth).
    highpass_hz : (float, float)
        Each channel's AC-coupling corner, drawn uniformly (first-order high-pass).
    reference_highpass_hz : float
        The reference accelerometer's own AC-coupling corner.
    reference_relative : float
        Noise of the reference reading (common to every channel of a step).
    eccentricity_spread : float
        Each cam recording's true eccentricity is the stated one times
        ``1 + u``, ``u`` uniform in [-spread, spread] (drawn per recording).
    frequency_error : float
        Relative std of the error of each reported frequency.
    """

    relative: float = 0.008
    phase_deg: float = 0.4
    t_dof: float = 5.0
    outlier_rate: float = 0.0
    outlier_sigma: float = 6.0
    calibration: float = 0.004
    floor_of_max: float = 0.0
    lowpass_hz: tuple[float, float] = (2000.0, 6000.0)
    highpass_hz: tuple[float, float] = (0.05, 0.12)
    reference_highpass_hz: float = 0.08
    reference_relative: float = 0.004
    eccentricity_spread: float = 0.02
    frequency_error: float = 1e-4


def _noise(rng: np.random.Generator, dof: float, size: int) -> np.ndarray:
    """Unit-variance noise, Gaussian or Student t."""
    if not dof:
        return rng.standard_normal(size)
    return rng.standard_t(dof, size) / np.sqrt(dof / (dof - 2.0))


def _butterworth2(f: np.ndarray, corner: float) -> np.ndarray:
    s = 1j * f / corner
    return 1.0 / (s * s + np.sqrt(2.0) * s + 1.0)


def _high_pass(f: np.ndarray, corner: float) -> np.ndarray:
    s = 1j * f / corner
    return s / (1.0 + s)


def _response(truth: L.LadderTruth, f: np.ndarray, a0: np.ndarray
              ) -> tuple[dict[str, np.ndarray], np.ndarray]:
    if truth.nonlinearities:
        return L.truth_response(truth, f, a0)
    return exact_response(truth.damper, f, truth.extras)


def simulate(truth: L.LadderTruth, rig: L.Rig, lab: LabErrors,
             artefacts: tuple[L.ChannelArtefact, ...], rng: np.random.Generator,
             sensors: tuple[str, ...]) -> SteppedSine:
    """One recording of ``truth`` on ``rig`` as the lab's acquisition reports it."""
    f = rig.frequencies()
    ecc = 1.0 + lab.eccentricity_spread * rng.uniform(-1, 1) if rig.test == "cam" else 1.0
    a0 = rig.base_acceleration(f, ecc)
    acc, force_unit = _response(truth, f, a0)
    ref_chain = _high_pass(f, lab.reference_highpass_hz)
    ref = a0 * ref_chain * (1 + lab.reference_relative * _noise(rng, lab.t_dof, f.size))
    measured_a0 = np.abs(ref)
    ref_phase = np.exp(-1j * np.angle(ref))

    def measure(name: str, true: np.ndarray) -> np.ndarray:
        lo, hi = lab.lowpass_hz
        chain = (1 + lab.calibration * rng.standard_normal()) \
            * _butterworth2(f, float(np.exp(rng.uniform(np.log(lo), np.log(hi))))) \
            * _high_pass(f, float(rng.uniform(*lab.highpass_hz)))
        for a in artefacts:
            if a.channel == name:
                chain = chain * a.factor(f)
        mag = lab.relative * _noise(rng, lab.t_dof, f.size)
        if lab.outlier_rate:
            hit = rng.uniform(size=f.size) < lab.outlier_rate
            mag = np.where(hit, lab.outlier_sigma * lab.relative * rng.choice([-1, 1], f.size),
                           mag)
        ph = np.deg2rad(lab.phase_deg) * _noise(rng, lab.t_dof, f.size)
        v = true * chain * (1 + mag) * np.exp(1j * ph)
        if lab.floor_of_max:
            scale = lab.floor_of_max * float(np.max(np.abs(true))) / np.sqrt(2)
            v = v + scale * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))
        return v * ref_phase

    channels = {n: measure(n, acc[n] * a0) for n in sensors}
    force = measure("force", force_unit * a0) if rig.force else None
    reported = f * (1 + lab.frequency_error * rng.standard_normal(f.size))
    return SteppedSine(frequency_hz=reported, base_acc_amp_m_s2=measured_a0,
                       channels=channels, force=force, test=rig.test,
                       eccentricity_mm=rig.eccentricity_mm if rig.test == "cam" else None,
                       metadata={"generated_by": "tests/diagnosis/ladder_holdout4.py"})


@dataclass(frozen=True)
class Holdout4Case(L.LadderCase):
    """A ladder case simulated by :func:`simulate` with :class:`LabErrors`.

    ``stiffness_drift`` (one factor per rig, or empty) multiplies every cable's bending
    stiffness of the truth for that recording.
    """

    lab: LabErrors = field(default_factory=LabErrors)
    stiffness_drift: tuple[float, ...] = ()

    def defining(self) -> tuple[Any, ...]:
        return (self.truth, self.rigs, self.lab, self.artefacts, self.seed, self.sensors,
                self.stiffness_drift, self.model.sensor_names, "exact")

    def _truth_for(self, i: int) -> L.LadderTruth:
        assert self.truth is not None
        if not self.stiffness_drift:
            return self.truth
        d = self.truth.damper
        values = {f"{a.name}.bending_stiffness_Nm2":
                  a.cable.bending_stiffness_Nm2 * self.stiffness_drift[i] for a in d.arms}
        return replace(self.truth, damper=with_parameters(d, values))

    def simulate(self, rng: np.random.Generator, sensors: tuple[str, ...]
                 ) -> list[SteppedSine]:
        return [simulate(self._truth_for(i), r, self.lab, self.artefacts, rng, sensors)
                for i, r in enumerate(self.rigs)]


def score(case: L.LadderCase, report: Any) -> L.CaseScore:
    """:func:`.ladder_suite.score`; a ``"no_claim"`` case is right when nothing is named."""
    s = L.score(case, report)
    if case.kind == "no_claim":
        return replace(s, correct=not s.named)
    return s


# -- geometries ------------------------------------------------------------------------

def _arm(name: str, side: str, length: float, ei: float, rho_a: float, mass: float,
         cg: float, inertia: float, law: Any) -> Arm:
    return Arm(name, side, Cable(length, ei, rho_a, 8, law),  # type: ignore[arg-type]
               Weight(mass, cg, inertia))


def twin() -> Damper:
    """Two arms (12.1 and 17.8 Hz), inverse-frequency damping, sensors on both arms and
    one on a cable."""
    law = InverseFrequencyDamping(4.5)
    return Damper("H4 twin", Clamp(mass_kg=0.5),
                  (_arm("r", "right", 0.12, 8.0, 0.42, 1.1, 0.02, 3.5e-3, law),
                   _arm("l", "left", 0.09, 5.0, 0.42, 0.65, 0.015, 1.8e-3, law)),
                  (Sensor("r_cab", "r", 0.065), Sensor("r_wt", "r", 0.15),
                   Sensor("l_wt", "l", 0.11)))


def long_heavy() -> Damper:
    """One long arm with a heavy weight, constant loss factor."""
    return Damper("H4 long heavy", Clamp(mass_kg=0.35),
                  (_arm("a", "right", 0.17, 9.0, 0.5, 1.6, 0.03, 5.5e-3, ConstantDamping(0.045)),),
                  (Sensor("a_cab", "a", 0.09), Sensor("a_wt", "a", 0.2)))


def light() -> Damper:
    """A light pair (10.7 and 18.6 Hz), constant loss factor, three sensors."""
    law = ConstantDamping(0.06)
    return Damper("H4 light", Clamp(mass_kg=0.3),
                  (_arm("p", "right", 0.08, 2.5, 0.42, 0.45, 0.012, 9e-4, law),
                   _arm("q", "left", 0.11, 3.5, 0.42, 0.8, 0.018, 2.2e-3, law)),
                  (Sensor("p_wt", "p", 0.095), Sensor("q_cab", "q", 0.05),
                   Sensor("q_wt", "q", 0.13)))


def _law(d: Damper, law: Any) -> Damper:
    for a in d.arms:
        d = d.replace_arm(a.name, cable=replace(a.cable, damping=law))
    return d


def cam4(e_mm: float, step: float = 0.2, *, nonlinear: bool = False) -> L.Rig:
    """A cam recording from 4.5 to 18 Hz."""
    return L.Rig("cam", e_mm, (4.5, 18.0, 0.3 if nonlinear else step), force=False)


def shaker4(points: int = 160, velocity: float = 0.08) -> L.Rig:
    """A shaker sweep from 4 to 100 Hz."""
    return L.Rig("shaker", grid=(4.0, 100.0, float(points)), velocity_m_s=velocity)


def _cases() -> tuple[L.LadderCase, ...]:
    tw, lh, li = twin(), long_heavy(), light()
    k = "clamp.rotational_stiffness_Nm_per_rad"
    lin = (cam4(0.6), cam4(1.3), shaker4())
    lin2 = (cam4(0.9), shaker4(200))
    nl_rigs = tuple(cam4(e, nonlinear=True) for e in (0.3, 0.75, 1.2, 1.6)) + (shaker4(80),)
    lab = LabErrors()
    heavy_tail = LabErrors(relative=0.01, t_dof=3.0, outlier_rate=0.005)
    filters = LabErrors(lowpass_hz=(800.0, 2500.0), highpass_hz=(0.1, 0.3),
                        reference_highpass_hz=0.2, eccentricity_spread=0.05)
    floor = LabErrors(relative=0.005, floor_of_max=0.004, frequency_error=3e-4)
    det = L.detuned
    C = Holdout4Case
    E = L.Expectation
    T = L.LadderTruth
    part, rock = L.ResonantPart, L.BaseRocking
    cases: list[L.LadderCase] = [
        # -- one effect --
        C("h4_mass_twin_cable_sensor_25g", "single",
          T(with_parameters(tw, {"r_cab.mass_kg": 0.025})), det(tw), lin, L.QUIET,
          E(("sensor_mass",)), seed=1201, lab=lab),
        C("h4_clamp_long_600", "single", T(with_parameters(lh, {k: 600.0})), det(lh, 0.92),
          lin, L.QUIET, E(("clamp_compliance",)), seed=1202, lab=lab),
        C("h4_arm_light", "single", T(li), det(_only(li, "q"), 1.08), lin, L.QUIET,
          E(("missing_arm",)), seed=1203, lab=lab, sensors=("q_cab", "q_wt")),
        C("h4_law_twin", "single", T(_law(tw, ConstantDamping(0.07))), det(tw), lin,
          L.QUIET, E(("damping_law",)), seed=1204, lab=lab),
        C("h4_friction_long", "single",
          T(lh, (StrandFriction("a", 0.3, (0.1, 0.3, 0.9)),)), det(lh), nl_rigs, L.QUIET,
          E(("friction_hysteresis",)), seed=1205, lab=lab),
        # -- several at once --
        C("h4_pair_mass+clamp_twin", "pair",
          T(with_parameters(tw, {"l_wt.mass_kg": 0.03, k: 900.0})), det(tw, 0.92), lin,
          L.QUIET, E(("sensor_mass", "clamp_compliance")), seed=1211, lab=lab),
        C("h4_pair_arm+mass_twin", "pair", T(with_parameters(tw, {"r_wt.mass_kg": 0.02})),
          det(_only(tw, "r")), lin, L.QUIET, E(("missing_arm", "sensor_mass")), seed=1212,
          lab=lab, sensors=("r_cab", "r_wt")),
        C("h4_pair_law+mass_long", "pair",
          T(with_parameters(_law(lh, InverseFrequencyDamping(3.5)), {"a_wt.mass_kg": 0.035})),
          det(lh, 1.08), lin2, L.QUIET, E(("damping_law", "sensor_mass")), seed=1213,
          lab=lab),
        C("h4_two_masses_light", "second_instance",
          T(with_parameters(li, {"p_wt.mass_kg": 0.02, "q_cab.mass_kg": 0.025})), det(li),
          lin, L.QUIET, E(("sensor_mass", "sensor_mass")), seed=1214, lab=lab),
        C("h4_pair_cubic+mass_twin", "pair",
          T(with_parameters(tw, {"r_wt.mass_kg": 0.025}), (CubicStiffness("r", 1e7),)),
          det(tw, 0.92), nl_rigs, L.QUIET, E(("cubic_stiffness", "sensor_mass")), seed=1215,
          lab=lab),
        C("h4_triple_arm+clamp+mass_light", "triple",
          T(with_parameters(li, {"q_wt.mass_kg": 0.03, k: 800.0})), det(_only(li, "q")),
          lin, L.QUIET, E(("missing_arm", "clamp_compliance", "sensor_mass")), seed=1216,
          lab=lab, sensors=("q_cab", "q_wt")),
        # -- outside the catalogue --
        C("h4_outside_part_twin_left_weight_35hz", "outside",
          T(tw, extras=(part("l", 0.105, 0.04, 35.0),)), det(tw), lin, L.QUIET,
          E(unexplained=True, band_hz=(28.0, 44.0)), seed=1221, lab=lab),
        C("h4_outside_part_long_cable_22hz", "outside",
          T(lh, extras=(part("a", 0.12, 0.03, 22.0, 0.05),)), det(lh, 0.92), lin, L.QUIET,
          E(unexplained=True, band_hz=(18.0, 27.0)), seed=1222, lab=lab),
        C("h4_outside_rocking_light", "outside", T(li, extras=(rock(1.0),)), det(li), lin,
          L.QUIET, E(unexplained=True), seed=1223, lab=lab),
        C("h4_outside_air_twin", "outside", T(tw, extras=(L.AirDamping("r", 2.0),)),
          det(tw, 1.08), lin, L.QUIET, E(unexplained=True), seed=1224, lab=lab),
        C("h4_artefact_mount_twin_r_wt_45hz", "artefact", T(tw), det(tw), lin, L.QUIET,
          E(unexplained=True, channel="r_wt", band_hz=(35.0, 60.0)), seed=1225, lab=lab,
          artefacts=(L.ChannelArtefact("r_wt", "mounting_resonance", 45.0, 0.08),)),
        C("h4_artefact_highpass_force_long", "artefact", T(lh), det(lh), lin, L.QUIET,
          E(unexplained=True, channel="force", band_hz=(4.0, 10.0)), seed=1226, lab=lab,
          artefacts=(L.ChannelArtefact("force", "high_pass", 2.5),)),
        C("h4_drift_shuffled_twin", "no_claim", T(tw), det(tw),
          (cam4(1.3), cam4(0.4), cam4(0.9), shaker4()), L.QUIET, E(), seed=1227, lab=lab,
          stiffness_drift=(1.0, 0.985, 0.97, 0.96)),
        # -- nulls under the lab's error models --
        C("h4_null_twin_heavy_tail", "null", T(tw), det(tw, 0.92), lin, L.QUIET, E(),
          seed=1231, lab=heavy_tail),
        C("h4_null_long_filters", "null", T(lh), det(lh, 1.08), lin, L.QUIET, E(),
          seed=1232, lab=filters),
        C("h4_null_light_floor", "null", T(li), det(li), lin, L.QUIET, E(), seed=1233,
          lab=floor),
    ]
    return tuple(cases)


CASES: tuple[L.LadderCase, ...] = _cases()
