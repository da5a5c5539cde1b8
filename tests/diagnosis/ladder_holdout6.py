"""A sixth held-out suite (issue 10): readings made from simulated time signals.

Written at the start of a session (2026-12-22, third of that day), before any rule of the
diagnosis was changed in it, and run once; see docs/diagnosis.md for its result.  What
differs from every suite before it is **how a reading is made** (:class:`Acquisition`):

* every channel and the reference are **sampled time signals**, one record per step of a
  fixed duration (not a whole number of cycles), and each reading is the least-squares
  sine fit at the frequency the rig *reports*;
* the noise is **additive in time**: white noise and mains hum at 50 Hz relative to each
  channel's input range, and the range's quantisation (ADC bits); no relative noise at
  all, so the relative error of a reading is large where the response is small;
* the excitation is **not a pure sine**: the cam's profile and the shaker carry a second
  harmonic, which the structure answers at twice the frequency;
* the reference leaks into every channel (**cross-talk**), the rig's clock is off (the
  true frequency is the reported one times ``1 + clock_error``), the stated eccentricity
  is biased by one amount for the whole campaign plus a small spread per recording;
* one channel's gain **drifts in time** over a recording (kind ``"no_claim"``).

Linear truths come from the exact continuous beam (:mod:`.exact_beam`), friction from
time integration (:func:`.ladder_suite.truth_response`; its fundamental only), on two new
geometries.  Run it with ``benchmarks/ladder_diagnosis.py --suite ladder_holdout6``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sbcore.model import Clamp, ConstantDamping, Damper, InverseFrequencyDamping, Sensor
from sbcore.nonlinear import StrandFriction
from sbcore.parameters import with_parameters
from sbcore.recordings import SteppedSine

from . import ladder_suite as L
from .exact_beam import exact_response
from .ladder_holdout4 import _arm, _law, score
from .qa_suite import _only

__all__ = ["CASES", "Acquisition", "GainDrift", "excited", "score", "simulate"]


@dataclass(frozen=True)
class Acquisition:
    """How the lab's data acquisition turns time signals into readings.

    Parameters
    ----------
    sample_rate_hz : float
    dwell_s : float
        Record length of a step [s] (at least ``min_cycles`` cycles).
    min_cycles : float
    bits : int
        ADC resolution over each channel's range.
    range_margin : float
        Each channel's range is this times its largest true signal in the recording.
    floor_of_range : float
        Std of white noise per sample, relative to the channel's range.
    hum_of_range : float
        Amplitude of mains hum at ``hum_hz``, relative to the range (random phase per
        channel and step).
    hum_hz : float
    crosstalk : float
        Fraction of the reference's signal that leaks into every channel (sign drawn per
        channel).
    clock_error : float
        True frequency = reported x (1 + clock_error).
    harmonic : float
        Second harmonic of the excitation: of the cam's displacement, or of the shaker's
        acceleration (fraction of the fundamental).
    calibration : float
        Std of each channel's constant gain error.
    eccentricity_bias, eccentricity_spread : float
        The true eccentricity is the stated one x (1 + bias + u), u uniform in
        [-spread, spread] per recording.
    """

    sample_rate_hz: float = 2048.0
    dwell_s: float = 0.8
    min_cycles: float = 6.0
    bits: int = 16
    range_margin: float = 1.4
    floor_of_range: float = 2e-3
    hum_of_range: float = 3e-4
    hum_hz: float = 50.0
    crosstalk: float = 1e-3
    clock_error: float = 2e-4
    harmonic: float = 0.015
    calibration: float = 0.004
    eccentricity_bias: float = 0.025
    eccentricity_spread: float = 0.01


@dataclass(frozen=True)
class GainDrift:
    """One channel's gain drifting in time over each recording: from 1 at its first step
    to ``1 + total`` at its last."""

    channel: str
    total: float


def _sine_fit(t: np.ndarray, y: np.ndarray, omega: float) -> complex:
    """Complex amplitude ``A`` of ``Re(A exp(i omega t))`` fitted with an offset."""
    basis = np.column_stack([np.cos(omega * t), -np.sin(omega * t), np.ones_like(t)])
    c, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return complex(c[0], c[1])


def _truth(truth: L.LadderTruth, f: np.ndarray, a0: np.ndarray
           ) -> tuple[dict[str, np.ndarray], np.ndarray, bool]:
    """Per unit base acceleration at ``f``: accelerations, force; linear or not."""
    if truth.nonlinearities:
        acc, force = L.truth_response(truth, f, a0)
        return acc, force, False
    acc, force = exact_response(truth.damper, f, truth.extras)
    return acc, force, True


def excited(truth: L.LadderTruth, rig: L.Rig, f: np.ndarray, a0: np.ndarray,
            harmonic: float, rng: np.random.Generator, sensors: tuple[str, ...]
            ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray], np.ndarray]:
    """The true signals at ``f`` and at ``2 f`` of every sensor (and the clamp force on a
    rig that records it), driven by base acceleration ``a0`` with a second harmonic of
    ``harmonic`` (of the cam's displacement, so x4 in acceleration; of the shaker's
    acceleration) at a random phase; the harmonic's base acceleration.  A nonlinear
    truth gives its fundamental only."""
    h2 = harmonic * (4.0 if rig.test == "cam" else 1.0)
    psi = rng.uniform(0, 2 * np.pi)
    acc, force_unit, linear = _truth(truth, f, a0)
    true1 = {n: acc[n] * a0 for n in sensors}
    lag2 = h2 * a0 * np.exp(1j * psi)
    true2: dict[str, np.ndarray] = {}
    if linear:
        acc2, force2, _ = _truth(truth, 2 * f, h2 * a0)
        true2 = {n: acc2[n] * lag2 for n in sensors}
    if rig.force:
        true1["force"] = force_unit * a0
        if linear:
            true2["force"] = force2 * lag2
    return true1, true2, lag2


def simulate(truth: L.LadderTruth, rig: L.Rig, acq: Acquisition,
             artefacts: tuple[L.ChannelArtefact, ...], drift: tuple[GainDrift, ...],
             rng: np.random.Generator, sensors: tuple[str, ...]) -> SteppedSine:
    """One recording of ``truth`` on ``rig`` made as :class:`Acquisition` makes it."""
    f_rep = rig.frequencies()
    f = f_rep * (1.0 + acq.clock_error)
    ecc = 1.0
    if rig.test == "cam":
        ecc += acq.eccentricity_bias + acq.eccentricity_spread * rng.uniform(-1, 1)
    a0 = rig.base_acceleration(f, ecc)
    true1, true2, lag2 = excited(truth, rig, f, a0, acq.harmonic, rng, sensors)
    names = list(true1)
    ref1, ref2 = a0.astype(complex), lag2

    def chain(n: str) -> tuple[float, np.ndarray, float]:
        gain = 1.0 + acq.calibration * rng.standard_normal()
        factor = np.ones(f.size, complex)
        for a in artefacts:
            if a.channel == n:
                factor = factor * a.factor(f)
        for d in drift:
            if d.channel == n:
                factor = factor * (1.0 + d.total * np.linspace(0.0, 1.0, f.size))
        # the range set from the largest signal of the recording (auto-range once)
        peak = float(np.max(np.abs(true1[n]) + np.abs(true2.get(n, 0.0))))
        return gain, factor, acq.range_margin * peak

    chains = {n: chain(n) for n in names}
    ref_range = acq.range_margin * float(np.max(np.abs(ref1) + np.abs(ref2)))
    leak = {n: acq.crosstalk * rng.choice([-1.0, 1.0]) for n in names}
    out = {n: np.empty(f.size, complex) for n in names}
    ref_read = np.empty(f.size, complex)

    def adc(y: np.ndarray, rng_: float) -> np.ndarray:
        noisy = y + acq.floor_of_range * rng_ * rng.standard_normal(y.size)
        q = 2.0 * rng_ / 2 ** acq.bits
        return np.clip(np.round(noisy / q) * q, -rng_, rng_)

    for j in range(f.size):
        n_samples = int(round(max(acq.dwell_s, acq.min_cycles / f_rep[j]) * acq.sample_rate_hz))
        t = np.arange(n_samples) / acq.sample_rate_hz
        w_true, w_rep = 2 * np.pi * f[j], 2 * np.pi * f_rep[j]
        phi = rng.uniform(0, 2 * np.pi)
        e1 = np.exp(1j * (w_true * t + phi))
        e2 = np.exp(1j * (2 * (w_true * t + phi)))
        ref_t = np.real(ref1[j] * e1 + ref2[j] * e2)
        hum_ref = acq.hum_of_range * ref_range * np.cos(
            2 * np.pi * acq.hum_hz * t + rng.uniform(0, 2 * np.pi))
        r = _sine_fit(t, adc(ref_t + hum_ref, ref_range), w_rep)
        ref_read[j] = r
        for n in names:
            gain, factor, rng_n = chains[n]
            y1 = true1[n][j] * e1
            if n in true2:
                y1 = y1 + true2[n][j] * e2
            y = np.real(gain * factor[j] * y1)
            y = y + leak[n] * ref_t * (rng_n / ref_range)
            y = y + acq.hum_of_range * rng_n * np.cos(
                2 * np.pi * acq.hum_hz * t + rng.uniform(0, 2 * np.pi))
            out[n][j] = _sine_fit(t, adc(y, rng_n), w_rep)
    # the readings relative to the reference's phase, as the rig software reports them
    phase = np.exp(-1j * np.angle(ref_read))
    channels = {n: out[n] * phase for n in sensors}
    force = out["force"] * phase if rig.force else None
    return SteppedSine(frequency_hz=f_rep, base_acc_amp_m_s2=np.abs(ref_read),
                       channels=channels, force=force, test=rig.test,
                       eccentricity_mm=rig.eccentricity_mm if rig.test == "cam" else None,
                       metadata={"generated_by": "tests/diagnosis/ladder_holdout6.py"})


@dataclass(frozen=True)
class Holdout6Case(L.LadderCase):
    """A ladder case whose readings :func:`simulate` makes from time signals."""

    acq: Acquisition = field(default_factory=Acquisition)
    drift: tuple[GainDrift, ...] = ()

    def defining(self) -> tuple[Any, ...]:
        return (self.truth, self.rigs, self.acq, self.artefacts, self.drift, self.seed,
                self.sensors, self.model.sensor_names, "time-signals")

    def simulate(self, rng: np.random.Generator, sensors: tuple[str, ...]
                 ) -> list[SteppedSine]:
        assert self.truth is not None
        return [simulate(self.truth, r, self.acq, self.artefacts, self.drift, rng, sensors)
                for r in self.rigs]


# -- geometries ------------------------------------------------------------------------

def broad() -> Damper:
    """An asymmetric pair with long arms, constant loss factor, sensors on both weights
    and on the long cable."""
    law = ConstantDamping(0.055)
    return Damper("H6 broad", Clamp(mass_kg=0.45),
                  (_arm("west", "left", 0.16, 7.5, 0.5, 1.35, 0.028, 4.8e-3, law),
                   _arm("east", "right", 0.11, 4.0, 0.5, 0.7, 0.016, 2.0e-3, law)),
                  (Sensor("west_wt", "west", 0.19), Sensor("east_wt", "east", 0.127),
                   Sensor("west_cab", "west", 0.08)))


def compact() -> Damper:
    """A short pair, inverse-frequency damping, a sensor on each weight."""
    law = InverseFrequencyDamping(5.0)
    return Damper("H6 compact", Clamp(mass_kg=0.5),
                  (_arm("a", "right", 0.09, 2.4, 0.4, 0.9, 0.014, 1.6e-3, law),
                   _arm("b", "left", 0.075, 1.9, 0.4, 0.55, 0.011, 9e-4, law)),
                  (Sensor("a_wt", "a", 0.105), Sensor("b_wt", "b", 0.087)))


def cam6(e_mm: float, *, nonlinear: bool = False) -> L.Rig:
    """A cam recording from 4 to 20 Hz."""
    return L.Rig("cam", e_mm, (4.0, 20.0, 0.4 if nonlinear else 0.25), force=False)


def shaker6(points: int = 170) -> L.Rig:
    """A shaker sweep from 4 to 110 Hz."""
    return L.Rig("shaker", grid=(4.0, 110.0, float(points)), velocity_m_s=0.07)


def _cases() -> tuple[L.LadderCase, ...]:
    br, st = broad(), compact()
    k = "clamp.rotational_stiffness_Nm_per_rad"
    lin = (cam6(0.7), cam6(1.4), shaker6())
    nl = tuple(cam6(e, nonlinear=True) for e in (0.3, 0.7, 1.1, 1.6)) + (shaker6(80),)
    acq = Acquisition()
    rough = Acquisition(bits=12, floor_of_range=4e-3, hum_of_range=1e-3, crosstalk=3e-3,
                        clock_error=5e-4, harmonic=0.03, eccentricity_bias=-0.04,
                        dwell_s=0.5)
    det = L.detuned
    C = Holdout6Case
    E = L.Expectation
    T = L.LadderTruth
    cases: list[L.LadderCase] = [
        # -- one effect --
        C("h6_mass_broad_west_cab_18g", "single",
          T(with_parameters(br, {"west_cab.mass_kg": 0.018})), det(br), lin, L.QUIET,
          E(("sensor_mass",)), seed=1401, acq=acq),
        C("h6_clamp_compact_700", "single", T(with_parameters(st, {k: 700.0})), det(st, 0.92),
          lin, L.QUIET, E(("clamp_compliance",)), seed=1402, acq=acq),
        C("h6_law_broad", "single", T(_law(br, InverseFrequencyDamping(5.0))), det(br, 1.08),
          lin, L.QUIET, E(("damping_law",)), seed=1403, acq=acq),
        C("h6_friction_compact_a", "single",
          T(st, (StrandFriction("a", 0.3, (0.1, 0.3, 0.9)),)), det(st), nl, L.QUIET,
          E(("friction_hysteresis",)), seed=1404, acq=acq),
        # -- several at once --
        C("h6_pair_mass+clamp_broad", "pair",
          T(with_parameters(br, {"east_wt.mass_kg": 0.025, k: 900.0})), det(br, 0.92), lin,
          L.QUIET, E(("sensor_mass", "clamp_compliance")), seed=1411, acq=acq),
        C("h6_pair_law+mass_compact", "pair",
          T(with_parameters(_law(st, ConstantDamping(0.06)), {"b_wt.mass_kg": 0.02})),
          det(st, 1.08), lin, L.QUIET, E(("damping_law", "sensor_mass")), seed=1412, acq=acq),
        C("h6_pair_arm+mass_broad", "pair", T(with_parameters(br, {"west_wt.mass_kg": 0.03})),
          det(_only(br, "west")), lin, L.QUIET, E(("missing_arm", "sensor_mass")),
          seed=1413, acq=acq, sensors=("west_wt", "west_cab")),
        C("h6_two_masses_compact", "second_instance",
          T(with_parameters(st, {"a_wt.mass_kg": 0.015, "b_wt.mass_kg": 0.025})), det(st),
          lin, L.QUIET, E(("sensor_mass", "sensor_mass")), seed=1414, acq=acq),
        C("h6_triple_law+mass+clamp_compact", "triple",
          T(with_parameters(_law(st, ConstantDamping(0.06)), {"a_wt.mass_kg": 0.03, k: 650.0})),
          det(st), lin, L.QUIET, E(("damping_law", "sensor_mass", "clamp_compliance")),
          seed=1415, acq=acq),
        C("h6_triple_arm+friction+mass_broad", "triple",
          T(with_parameters(br, {"east_wt.mass_kg": 0.02}),
            (StrandFriction("east", 0.3, (0.1, 0.3, 0.9)),)),
          det(_only(br, "east")), nl, L.QUIET,
          E(("missing_arm", "friction_hysteresis", "sensor_mass")), seed=1416, acq=acq,
          sensors=("east_wt",)),
        # -- outside the catalogue --
        C("h6_outside_part_broad_east_weight_30hz", "outside",
          T(br, extras=(L.ResonantPart("east", 0.12, 0.035, 30.0),)), det(br), lin, L.QUIET,
          E(unexplained=True, band_hz=(24.0, 37.0)), seed=1421, acq=acq),
        C("h6_outside_rocking_compact", "outside", T(st, extras=(L.BaseRocking(1.0),)),
          det(st, 0.92), lin, L.QUIET, E(unexplained=True), seed=1422, acq=acq),
        C("h6_outside_air_broad", "outside", T(br, extras=(L.AirDamping("west", 2.5),)),
          det(br, 1.08), lin, L.QUIET, E(unexplained=True), seed=1423, acq=acq),
        # -- the measurement chain --
        C("h6_artefact_mount_compact_b_wt_55hz", "artefact", T(st), det(st), lin, L.QUIET,
          E(unexplained=True, channel="b_wt", band_hz=(45.0, 70.0)), seed=1424, acq=acq,
          artefacts=(L.ChannelArtefact("b_wt", "mounting_resonance", 55.0, 0.08),)),
        C("h6_gain_drift_broad_east_wt", "no_claim", T(br), det(br), lin, L.QUIET, E(),
          seed=1425, acq=acq, drift=(GainDrift("east_wt", 0.05),)),
        # -- nulls under the acquisitions --
        C("h6_null_broad", "null", T(br), det(br, 0.92), lin, L.QUIET, E(), seed=1431,
          acq=acq),
        C("h6_null_compact_rough", "null", T(st), det(st, 1.08), lin, L.QUIET, E(), seed=1432,
          acq=rough),
    ]
    return tuple(cases)


CASES: tuple[L.LadderCase, ...] = _cases()
