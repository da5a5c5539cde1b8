"""A ninth held-out suite (issue 10): the catalogue's effects by other laws, read by an
FFT analyser.

Written at the start of a session (2026-12-22, sixth of that day), before any rule of the
diagnosis was changed in it, and run once; see docs/diagnosis.md for its result.  Every
suite before it made a catalogue effect by the catalogue's own law (a point mass, a
lossless spring, the two damping laws, the Iwan law with equally spaced or few
thresholds, a cubic spring).  Here **the truth's physics is another law of the same
effect**, as a lab's damper has it:

* a cable's loss factor that is a **power of the frequency** (``eta ~ f**-0.6`` or
  ``f**-0.35``), neither constant nor inverse in frequency (:class:`PowerLawDamping`);
* a **rubber-lined clamp**: a rotational spring with its own loss factor
  (:class:`.exact_beam.ClampLoss`);
* a sensor's mass **spread over its housing** (two point masses either side of the
  sensor, which itself weighs nothing in the truth);
* strand friction whose slip thresholds follow a **power-law density** (many small
  thresholds and few large ones, as a microslip law has them: :func:`power_law_thresholds`).

And the readings are **an FFT analyser's H1 estimates** (:class:`Analyser`), a way of
reading no suite had:

* each step averages several records; the reference and every channel carry complex
  noise relative to their range, so the H1 estimate ``sum(y x*) / sum(|x|^2)`` is
  **biased low where the reference is small** (a cam's low frequencies) and the
  reported base acceleration (the autospectrum's) biased high;
* the frequency is reported as the **analyser's nearest line**, not the drive's
  (the rig's clock is off the line grid: the error is a sawtooth in frequency);
* every transducer has its **AC coupling** (first-order high-pass, its own corner)
  and a constant calibration error; the stated eccentricity is biased.

Artefacts new to the suites: a channel whose **input range is set too low** (its
signal clips near the resonance; the analyser reads the clipped signal's fundamental) and
a **faulty coupler** (a high-pass at 2.5 Hz on one channel).  Linear truths come from
the exact continuous beam (:mod:`.exact_beam`), friction from time integration and the
cubic spring from harmonic balance with five harmonics
(:func:`.ladder_suite.truth_response`), on two geometries no other suite has.  Run it
with ``benchmarks/ladder_diagnosis.py --suite ladder_holdout9``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from sbcore.model import Clamp, ConstantDamping, Damper, InverseFrequencyDamping, Sensor
from sbcore.nonlinear import CubicStiffness, StrandFriction
from sbcore.parameters import with_parameters
from sbcore.recordings import SteppedSine

from . import ladder_suite as L
from .exact_beam import ClampLoss, exact_response
from .ladder_holdout4 import _arm, _law, score
from .qa_suite import _only

__all__ = ["CASES", "Analyser", "PowerLawDamping", "power_law_thresholds", "score",
           "simulate", "slender", "stubby"]


@dataclass(frozen=True)
class PowerLawDamping:
    """A cable's loss factor ``eta_ref (f / f_ref) ** exponent`` (truths only)."""

    eta_ref: float
    f_ref_hz: float
    exponent: float

    def loss_factor(self, omega_rad_s: np.ndarray | float) -> np.ndarray:
        f = np.asarray(omega_rad_s, dtype=float) / (2 * np.pi)
        return self.eta_ref * (f / self.f_ref_hz) ** self.exponent


def power_law_thresholds(low: float, high: float, n: int, exponent: float = -0.5
                         ) -> tuple[float, ...]:
    """``n`` slip curvatures [1/m] at the mid-quantiles of a density ``~ k**exponent`` on
    ``[low, high]`` (each slider an equal share, so the density is in their spacing)."""
    a = exponent + 1.0
    u = (np.arange(n) + 0.5) / n
    k = (low ** a + u * (high ** a - low ** a)) ** (1.0 / a)
    return tuple(float(x) for x in np.round(k, 5))


@dataclass(frozen=True)
class Analyser:
    """How an FFT analyser reads a step (H1 estimate over ``averages`` records).

    Parameters
    ----------
    averages : int
        Records averaged per step.
    noise_of_range, reference_noise_of_range : float
        Std of each record's complex noise at the line, relative to the channel's range.
    range_margin : float
        A channel's range is this times its largest signal in the recording.
    line_hz : float
        The analyser's line spacing [Hz]: the reported frequency is the nearest line.
    clock_error : float
        The drive runs at the rig's frequency x (1 + clock_error) (off the line grid).
    coupling_hz : (float, float)
        Each transducer's AC-coupling corner, drawn uniformly in this range [Hz].
    calibration : float
        Std of each transducer's constant gain error.
    eccentricity_bias : float
        The true eccentricity is the stated one x (1 + bias).
    """

    averages: int = 8
    noise_of_range: float = 3e-3
    reference_noise_of_range: float = 3e-3
    range_margin: float = 1.4
    line_hz: float = 0.0625
    clock_error: float = 3.7e-3
    coupling_hz: tuple[float, float] = (0.05, 0.15)
    calibration: float = 0.006
    eccentricity_bias: float = 0.035


@dataclass(frozen=True)
class Clipping:
    """A channel whose input range is ``fraction`` of its largest signal: above it the
    signal clips, and the analyser reads the clipped sine's fundamental."""

    channel: str
    fraction: float


def clipped_fundamental(amplitude: np.ndarray, level: float) -> np.ndarray:
    """The fundamental's amplitude of a sine of ``amplitude`` clipped at ``level``."""
    a = np.asarray(amplitude, dtype=float)
    c = np.clip(level / np.maximum(a, 1e-300), 0.0, 1.0)
    return np.where(c >= 1.0, a, a * (2 / np.pi) * (np.arcsin(c) + c * np.sqrt(1 - c * c)))


def simulate(truth: L.LadderTruth, rig: L.Rig, analyser: Analyser,
             artefacts: tuple[L.ChannelArtefact, ...], clipping: tuple[Clipping, ...],
             rng: np.random.Generator, sensors: tuple[str, ...]) -> SteppedSine:
    """One recording of ``truth`` on ``rig`` as :class:`Analyser` reads it."""
    f_set = rig.frequencies()
    f_true = f_set * (1.0 + analyser.clock_error)
    ecc = 1.0 + analyser.eccentricity_bias if rig.test == "cam" else 1.0
    a0 = rig.base_acceleration(f_true, ecc)
    if truth.nonlinearities:
        acc, force = L.truth_response(truth, f_true, a0)
    else:
        acc, force = exact_response(truth.damper, f_true, truth.extras)
    names = list(sensors) + (["force"] if rig.force else [])
    unit = {**acc, "force": force}
    # the signals at the line, each through its transducer and coupler
    lo, hi = analyser.coupling_hz
    signals: dict[str, np.ndarray] = {}
    for n in ["reference", *names]:
        gain = 1.0 + analyser.calibration * rng.standard_normal()
        s = 1j * f_true / rng.uniform(lo, hi)
        chain = gain * s / (1 + s)
        for a in artefacts:
            if a.channel == n:
                chain = chain * a.factor(f_true)
        y = a0 * chain * (1.0 if n == "reference" else unit[n])
        for c in clipping:
            if c.channel == n:
                level = c.fraction * float(np.max(np.abs(y)))
                y = y * clipped_fundamental(np.abs(y), level) / np.abs(y)
        signals[n] = y
    # averaged records: each with its own noise at the line, relative to the range
    k = analyser.averages
    noisy: dict[str, np.ndarray] = {}
    for n, y in signals.items():
        rel = analyser.reference_noise_of_range if n == "reference" else analyser.noise_of_range
        sigma = rel * analyser.range_margin * float(np.max(np.abs(y))) / np.sqrt(2)
        noise = sigma * (rng.standard_normal((k, y.size)) + 1j * rng.standard_normal((k, y.size)))
        noisy[n] = y[None, :] + noise
    x = noisy["reference"]
    gxx = np.mean(np.abs(x) ** 2, axis=0)
    base = np.sqrt(gxx)
    read = {n: np.mean(noisy[n] * np.conj(x), axis=0) / gxx * base for n in names}
    f_rep = np.round(f_true / analyser.line_hz) * analyser.line_hz
    return SteppedSine(frequency_hz=f_rep, base_acc_amp_m_s2=base,
                       channels={n: read[n] for n in sensors},
                       force=read["force"] if rig.force else None, test=rig.test,
                       eccentricity_mm=rig.eccentricity_mm if rig.test == "cam" else None,
                       metadata={"generated_by": "tests/diagnosis/ladder_holdout9.py"})


@dataclass(frozen=True)
class Holdout9Case(L.LadderCase):
    """A ladder case whose readings :func:`simulate` takes with an FFT analyser."""

    analyser: Analyser = field(default_factory=Analyser)
    clipping: tuple[Clipping, ...] = ()

    def defining(self) -> tuple[Any, ...]:
        return (self.truth, self.rigs, self.analyser, self.artefacts, self.clipping,
                self.seed, self.sensors, self.model.sensor_names, "fft analyser")

    def simulate(self, rng: np.random.Generator, sensors: tuple[str, ...]
                 ) -> list[SteppedSine]:
        assert self.truth is not None
        return [simulate(self.truth, r, self.analyser, self.artefacts, self.clipping, rng,
                         sensors) for r in self.rigs]


# -- geometries ------------------------------------------------------------------------

def slender() -> Damper:
    """A pair of long, soft cables with weights of different size, constant loss factor,
    sensors on both weights and on the longer cable."""
    law = ConstantDamping(0.05)
    return Damper("H9 slender", Clamp(mass_kg=0.4),
                  (_arm("p", "right", 0.16, 7.0, 0.45, 1.4, 0.028, 4.5e-3, law),
                   _arm("q", "left", 0.13, 4.5, 0.45, 0.8, 0.02, 2e-3, law)),
                  (Sensor("p_wt", "p", 0.19), Sensor("q_wt", "q", 0.15),
                   Sensor("p_cab", "p", 0.07)))


def stubby() -> Damper:
    """A near-symmetric pair of short cables (the weights' centres of gravity differ),
    inverse-frequency damping, a sensor on each weight and on one cable."""
    law = InverseFrequencyDamping(6.0)
    return Damper("H9 stubby", Clamp(mass_kg=0.3),
                  (_arm("a", "right", 0.085, 3.5, 0.4, 0.9, 0.02, 1.9e-3, law),
                   _arm("b", "left", 0.085, 3.5, 0.4, 0.85, 0.026, 1.7e-3, law)),
                  (Sensor("a_wt", "a", 0.105), Sensor("b_wt", "b", 0.11),
                   Sensor("a_cab", "a", 0.04)))


def spread_mass(d: Damper, sensor: str, mass_kg: float, half_width_m: float) -> Damper:
    """``d`` with ``mass_kg`` spread over a housing either side of ``sensor`` (two
    unrecorded point masses of half each; the sensor itself weighs nothing)."""
    s = next(x for x in d.sensors if x.name == sensor)
    parts = tuple(Sensor(f"{sensor}_housing{i}", s.arm, s.position_m + dx, mass_kg / 2)
                  for i, dx in enumerate((-half_width_m, half_width_m)))
    return replace(d, sensors=tuple(d.sensors) + parts)


def cam9(e_mm: float, *, nonlinear: bool = False) -> L.Rig:
    """A cam recording from 4.5 to 20 Hz."""
    return L.Rig("cam", e_mm, (4.5, 20.0, 0.35 if nonlinear else 0.25), force=False)


def shaker9(points: int = 150) -> L.Rig:
    """A shaker recording from 5 to 100 Hz, with the clamp force."""
    return L.Rig("shaker", grid=(5.0, 100.0, float(points)), velocity_m_s=0.08)


def _cases() -> tuple[L.LadderCase, ...]:
    sl, st = slender(), stubby()
    k = "clamp.rotational_stiffness_Nm_per_rad"
    rubber = (ClampLoss(0.15),)
    lin = (cam9(0.7), cam9(1.4), shaker9())
    nl = tuple(cam9(e, nonlinear=True) for e in (0.3, 0.7, 1.1, 1.6)) + (shaker9(80),)
    an = Analyser()
    coarse = Analyser(line_hz=0.125, reference_noise_of_range=6e-3, averages=6,
                      clock_error=-5.1e-3, coupling_hz=(0.1, 0.3), eccentricity_bias=-0.05)
    few = Analyser(averages=3, noise_of_range=6e-3, calibration=0.012, clock_error=2.3e-3)
    microslip = power_law_thresholds(0.04, 1.5, 6)
    det = L.detuned
    C = Holdout9Case
    E = L.Expectation
    T = L.LadderTruth
    cases: list[L.LadderCase] = [
        # -- one effect, by another law --
        C("h9_mass_spread_slender_p_cab_28g", "single",
          T(spread_mass(sl, "p_cab", 0.028, 0.015)), det(sl), lin, L.QUIET,
          E(("sensor_mass",)), seed=1701, analyser=an),
        C("h9_clamp_rubber_stubby_900", "single",
          T(with_parameters(st, {k: 900.0}), extras=rubber), det(st, 0.92), lin, L.QUIET,
          E(("clamp_compliance",)), seed=1702, analyser=an),
        C("h9_law_power_slender", "single",
          T(_law(sl, PowerLawDamping(0.05, 10.0, -0.6))), det(sl, 1.08), lin, L.QUIET,
          E(("damping_law",)), seed=1703, analyser=an),
        C("h9_law_power_stubby", "single",
          T(_law(st, PowerLawDamping(0.07, 12.0, -0.35))), det(st), lin, L.QUIET,
          E(("damping_law",)), seed=1704, analyser=an),
        C("h9_friction_microslip_stubby_a", "single",
          T(st, (StrandFriction("a", 0.35, microslip),)), det(st), nl, L.QUIET,
          E(("friction_hysteresis",)), seed=1705, analyser=an),
        C("h9_cubic_slender_p", "single", T(sl, (CubicStiffness("p", 4e6),)), det(sl), nl,
          L.QUIET, E(("cubic_stiffness",)), seed=1706, analyser=an),
        # -- several at once --
        C("h9_pair_mass_spread+law_power_stubby", "pair",
          T(_law(spread_mass(st, "b_wt", 0.03, 0.01), PowerLawDamping(0.05, 10.0, -0.5))),
          det(st, 0.92), lin, L.QUIET, E(("sensor_mass", "damping_law")), seed=1711,
          analyser=an),
        C("h9_pair_arm+clamp_rubber_slender", "pair",
          T(with_parameters(sl, {k: 1300.0}), extras=rubber), det(_only(sl, "p")), lin,
          L.QUIET, E(("missing_arm", "clamp_compliance")), seed=1712, analyser=an,
          sensors=("p_wt", "p_cab")),
        C("h9_pair_friction_microslip+clamp_rubber_slender", "pair",
          T(with_parameters(sl, {k: 1500.0}), (StrandFriction("p", 0.3, microslip),)),
          det(sl), nl, L.QUIET, E(("friction_hysteresis", "clamp_compliance")), seed=1713,
          analyser=an),
        C("h9_pair_cubic+mass_spread_stubby", "pair",
          T(spread_mass(st, "a_cab", 0.025, 0.012), (CubicStiffness("b", 5e6),)), det(st),
          nl, L.QUIET, E(("cubic_stiffness", "sensor_mass")), seed=1714, analyser=an),
        C("h9_two_masses_slender", "second_instance",
          T(spread_mass(with_parameters(sl, {"q_wt.mass_kg": 0.03}), "p_cab", 0.025, 0.012)),
          det(sl), lin, L.QUIET, E(("sensor_mass", "sensor_mass")), seed=1715, analyser=an),
        C("h9_triple_arm+friction_microslip+mass_stubby", "triple",
          T(spread_mass(st, "a_cab", 0.03, 0.01), (StrandFriction("a", 0.35, microslip),)),
          det(_only(st, "a")), nl, L.QUIET,
          E(("missing_arm", "friction_hysteresis", "sensor_mass")), seed=1716,
          analyser=an, sensors=("a_wt", "a_cab")),
        # -- outside the catalogue --
        C("h9_outside_part_slender_q_cable_28hz", "outside",
          T(sl, extras=(L.ResonantPart("q", 0.08, 0.035, 28.0),)), det(sl), lin, L.QUIET,
          E(unexplained=True, band_hz=(22.0, 36.0)), seed=1721, analyser=an),
        C("h9_outside_rocking_stubby", "outside", T(st, extras=(L.BaseRocking(0.5),)),
          det(st, 1.08), lin, L.QUIET, E(unexplained=True), seed=1722, analyser=an),
        C("h9_outside_air_slender_both", "outside",
          T(sl, extras=(L.AirDamping("p", 1.2), L.AirDamping("q", 0.8))), det(sl, 0.92),
          lin, L.QUIET, E(unexplained=True), seed=1723, analyser=an),
        # -- the measurement chain --
        C("h9_artefact_clipping_stubby_a_wt", "artefact", T(st), det(st), lin, L.QUIET,
          E(unexplained=True, channel="a_wt"), seed=1724, analyser=an,
          clipping=(Clipping("a_wt", 0.6),)),
        C("h9_artefact_coupler_slender_q_wt", "artefact", T(sl), det(sl), lin, L.QUIET,
          E(unexplained=True, channel="q_wt", band_hz=(4.5, 12.0)), seed=1725, analyser=an,
          artefacts=(L.ChannelArtefact("q_wt", "high_pass", 2.5),)),
        # -- nulls under the analyser --
        C("h9_null_slender", "null", T(sl), det(sl, 1.08), lin, L.QUIET, E(), seed=1731,
          analyser=an),
        # the shaker's steps no finer than the coarse lines (150 points put two steps
        # on one line at 5 Hz)
        C("h9_null_stubby_coarse", "null", T(st), det(st, 0.92),
          (cam9(0.7), cam9(1.4), shaker9(100)), L.QUIET, E(), seed=1732, analyser=coarse),
        C("h9_null_slender_few_averages", "null", T(sl), det(sl, 0.92), lin, L.QUIET, E(),
          seed=1733, analyser=few),
    ]
    return tuple(cases)


CASES: tuple[L.LadderCase, ...] = _cases()
