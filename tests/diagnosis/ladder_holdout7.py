"""A seventh held-out suite (issue 10): readings from an auto-ranging, multiplexed meter.

Written at the start of a session (2026-12-22, fourth of that day), before any rule of
the diagnosis was changed in it, and run once; see docs/diagnosis.md for its result.
What differs from every suite before it is **how the instrument reads** (:class:`Meter`):

* every channel is **auto-ranged at each step** to the next range of a 1-2-5 series
  above its signal, and every range has its **own calibration error**: the gain jumps
  where a channel switches range within a sweep (not a slope, not a constant);
* the channels share one **multiplexed ADC**: channel ``k`` is sampled ``k`` slots of a
  scan after the reference (a delay that differs per channel and is not drawn at random);
* the magnitude is the **true RMS** of the record (noise and the excitation's harmonic
  included, so it is biased upward), the phase a lock-in's at the reported frequency;
* the noise is **pink plus white** relative to the range (the cable's low-frequency
  noise: largest at the cam's low frequencies);
* the conditioning amplifier **compresses** large signals (a cubic term of its range);
* the true frequency **jitters** from step to step about the reported one (the error is
  largest on the flanks of a sharp resonance);
* the reference accelerometer sits on the table, whose own mode adds a gain error that
  grows as the square of the frequency; the stated eccentricity is biased.

Linear truths come from the exact continuous beam (:mod:`.exact_beam`), friction from
time integration (:func:`.ladder_suite.truth_response`; its fundamental only), on two
geometries no other suite has.  Run it with
``benchmarks/ladder_diagnosis.py --suite ladder_holdout7``.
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
from .ladder_holdout4 import _arm, _law, score
from .ladder_holdout6 import _sine_fit, excited
from .qa_suite import _only

__all__ = ["CASES", "Meter", "heavy", "range_of", "simulate", "score", "tiny"]

#: the ranges of the 1-2-5 series, per decade
SERIES = (1.0, 2.0, 5.0)


@dataclass(frozen=True)
class Meter:
    """How the lab's meter turns the signals into readings.

    Parameters
    ----------
    sample_rate_hz : float
        Scan rate of the multiplexed ADC [Hz]; channel ``k`` (the reference is 0) is
        sampled ``k / (slots x sample_rate_hz)`` after the scan starts.
    slots : int
        Channels per scan.
    dwell_s, min_cycles : float
        Record length of a step [s]: at least ``min_cycles`` cycles, rounded up to a
        whole number of the reported period.
    bits : int
        ADC resolution over the range.
    headroom : float
        A channel's range is the smallest of the 1-2-5 series at least this times its
        signal's peak at the step.
    range_calibration : float
        Std of each range's own gain error (per channel and range).
    calibration : float
        Std of each channel's constant gain error.
    white_of_range, pink_of_range : float
        Std of the white and of the pink (1/f power) noise per sample, relative to the
        range.
    compression : float
        The amplifier outputs ``x (1 - compression (x / range)**2)``.
    jitter : float
        Relative std of the true frequency about the reported one, per step.
    harmonic : float
        Second harmonic of the excitation: of the cam's displacement, or of the
        shaker's acceleration (fraction of the fundamental).
    table_mode_hz : float
        The reference reads the base acceleration times ``1 + (f / table_mode_hz)**2``.
    eccentricity_bias, eccentricity_spread : float
        The true eccentricity is the stated one x (1 + bias + u), u uniform in
        [-spread, spread] per recording.
    """

    sample_rate_hz: float = 5120.0
    slots: int = 6
    dwell_s: float = 0.3
    min_cycles: float = 4.0
    bits: int = 16
    headroom: float = 1.2
    range_calibration: float = 0.0015
    calibration: float = 0.004
    white_of_range: float = 6e-3
    pink_of_range: float = 1.2e-2
    compression: float = 0.002
    jitter: float = 1.5e-4
    harmonic: float = 0.004
    table_mode_hz: float = 1500.0
    eccentricity_bias: float = 0.03
    eccentricity_spread: float = 0.01


def range_of(peak: float, headroom: float) -> float:
    """The smallest range of the 1-2-5 series at least ``headroom`` x ``peak``."""
    need = headroom * peak
    decade = 10.0 ** np.floor(np.log10(need))
    for s in (*SERIES, 10.0):
        if s * decade >= need * (1 - 1e-12):
            return float(s * decade)
    raise AssertionError("unreachable")


def _pink(rng: np.random.Generator, n: int, fs: float) -> np.ndarray:
    """Unit-std noise of power density 1/f above 0.5 Hz (shaped white noise)."""
    spec = np.fft.rfft(rng.standard_normal(n))
    f = np.fft.rfftfreq(n, 1.0 / fs)
    spec = spec / np.sqrt(np.maximum(f, 0.5))
    y = np.fft.irfft(spec, n)
    return y / np.std(y)


def simulate(truth: L.LadderTruth, rig: L.Rig, meter: Meter,
             artefacts: tuple[L.ChannelArtefact, ...], rng: np.random.Generator,
             sensors: tuple[str, ...]) -> SteppedSine:
    """One recording of ``truth`` on ``rig`` as :class:`Meter` reads it."""
    f_rep = rig.frequencies()
    f = f_rep * (1.0 + meter.jitter * rng.standard_normal(f_rep.size))
    ecc = 1.0
    if rig.test == "cam":
        ecc += meter.eccentricity_bias + meter.eccentricity_spread * rng.uniform(-1, 1)
    a0 = rig.base_acceleration(f, ecc)
    true1, true2, lag2 = excited(truth, rig, f, a0, meter.harmonic, rng, sensors)
    names = list(true1)
    table = 1.0 + (f / meter.table_mode_hz) ** 2
    true1["reference"] = a0 * table
    true2["reference"] = lag2 * (1.0 + (2 * f / meter.table_mode_hz) ** 2)
    order = ["reference", *names]
    gains = {n: 1.0 + meter.calibration * rng.standard_normal() for n in order}
    range_gain: dict[tuple[str, float], float] = {}
    factors = {n: np.ones(f.size, complex) for n in order}
    for a in artefacts:
        factors[a.channel] = factors[a.channel] * a.factor(f)
    slot = 1.0 / (meter.slots * meter.sample_rate_hz)
    read = {n: np.empty(f.size, complex) for n in order}
    for j in range(f.size):
        # a whole number of the reported period (the meter syncs to the reference)
        cycles = np.ceil(max(meter.dwell_s * f_rep[j], meter.min_cycles))
        n_samples = int(round(cycles / f_rep[j] * meter.sample_rate_hz))
        t_scan = np.arange(n_samples) / meter.sample_rate_hz
        w_true, w_rep = 2 * np.pi * f[j], 2 * np.pi * f_rep[j]
        phi = rng.uniform(0, 2 * np.pi)
        for k, n in enumerate(order):
            t = t_scan + k * slot
            a1 = gains[n] * factors[n][j] * true1[n][j]
            a2 = gains[n] * factors[n][j] * true2.get(n, np.zeros(f.size))[j]
            peak = abs(a1) + abs(a2)
            rg = range_of(peak, meter.headroom)
            key = (n, rg)
            if key not in range_gain:  # a range's calibration is drawn when first used
                range_gain[key] = 1.0 + meter.range_calibration * rng.standard_normal()
            y = np.real(a1 * np.exp(1j * (w_true * t + phi))
                        + a2 * np.exp(2j * (w_true * t + phi)))
            y = y * range_gain[key]
            y = y + rg * (meter.white_of_range * rng.standard_normal(n_samples)
                          + meter.pink_of_range * _pink(rng, n_samples, meter.sample_rate_hz))
            y = y * (1.0 - meter.compression * (y / rg) ** 2)
            q = 2.0 * rg / 2 ** meter.bits
            y = np.clip(np.round(y / q) * q, -rg, rg)
            # true RMS for the magnitude (the record's mean removed), lock-in for the
            # phase, referred to the scan's start
            rms = float(np.sqrt(np.mean((y - y.mean()) ** 2)))
            z = _sine_fit(t_scan, y, w_rep)
            read[n][j] = np.sqrt(2.0) * rms * np.exp(1j * np.angle(z))
    ref = read["reference"]
    phase = np.exp(-1j * np.angle(ref))
    channels = {n: read[n] * phase for n in sensors}
    force = read["force"] * phase if rig.force else None
    return SteppedSine(frequency_hz=f_rep, base_acc_amp_m_s2=np.abs(ref),
                       channels=channels, force=force, test=rig.test,
                       eccentricity_mm=rig.eccentricity_mm if rig.test == "cam" else None,
                       metadata={"generated_by": "tests/diagnosis/ladder_holdout7.py"})


@dataclass(frozen=True)
class Holdout7Case(L.LadderCase):
    """A ladder case whose readings :func:`simulate` makes with a :class:`Meter`."""

    meter: Meter = field(default_factory=Meter)

    def defining(self) -> tuple[Any, ...]:
        return (self.truth, self.rigs, self.meter, self.artefacts, self.seed,
                self.sensors, self.model.sensor_names, "auto-ranging meter")

    def simulate(self, rng: np.random.Generator, sensors: tuple[str, ...]
                 ) -> list[SteppedSine]:
        assert self.truth is not None
        return [simulate(self.truth, r, self.meter, self.artefacts, rng, sensors)
                for r in self.rigs]


# -- geometries ------------------------------------------------------------------------

def heavy() -> Damper:
    """Heavy weights on long cables (5.7 and 9.7 Hz; 38.6 and 56.9 Hz), constant loss
    factor, sensors on both weights and on the longer cable."""
    law = ConstantDamping(0.05)
    return Damper("H7 heavy", Clamp(mass_kg=0.6),
                  (_arm("n", "right", 0.18, 11.0, 0.6, 2.2, 0.035, 8e-3, law),
                   _arm("s", "left", 0.13, 7.0, 0.6, 1.2, 0.025, 3.5e-3, law)),
                  (Sensor("n_wt", "n", 0.21), Sensor("s_wt", "s", 0.15),
                   Sensor("n_cab", "n", 0.1)))


def tiny() -> Damper:
    """Light weights on short cables (15.2 and 20.4 Hz; 74.6 and 95.8 Hz),
    inverse-frequency damping, a sensor on each weight."""
    law = InverseFrequencyDamping(6.0)
    return Damper("H7 tiny", Clamp(mass_kg=0.25),
                  (_arm("u", "right", 0.07, 1.6, 0.3, 0.35, 0.01, 6e-4, law),
                   _arm("v", "left", 0.085, 2.0, 0.3, 0.5, 0.012, 9e-4, law)),
                  (Sensor("u_wt", "u", 0.08), Sensor("v_wt", "v", 0.097)))


def cam7(e_mm: float, *, nonlinear: bool = False) -> L.Rig:
    """A cam recording from 4 to 22 Hz."""
    return L.Rig("cam", e_mm, (4.0, 22.0, 0.4 if nonlinear else 0.25), force=False)


def shaker7(points: int = 160) -> L.Rig:
    """A shaker sweep from 4 to 120 Hz, with the clamp force."""
    return L.Rig("shaker", grid=(4.0, 120.0, float(points)), velocity_m_s=0.06)


def _cases() -> tuple[L.LadderCase, ...]:
    hv, tn = heavy(), tiny()
    k = "clamp.rotational_stiffness_Nm_per_rad"
    lin = (cam7(0.8), cam7(1.5), shaker7())
    nl = tuple(cam7(e, nonlinear=True) for e in (0.3, 0.7, 1.1, 1.6)) + (shaker7(80),)
    meter = Meter()
    rough = Meter(bits=14, white_of_range=1.2e-2, pink_of_range=2.5e-2, jitter=3e-4,
                  range_calibration=0.003, compression=0.004, harmonic=0.008,
                  eccentricity_bias=-0.05, dwell_s=0.25)
    friction = (0.1, 0.3, 0.9)
    det = L.detuned
    C = Holdout7Case
    E = L.Expectation
    T = L.LadderTruth
    cases: list[L.LadderCase] = [
        # -- one effect --
        C("h7_mass_heavy_n_cab_20g", "single",
          T(with_parameters(hv, {"n_cab.mass_kg": 0.02})), det(hv), lin, L.QUIET,
          E(("sensor_mass",)), seed=1501, meter=meter),
        C("h7_clamp_tiny_900", "single", T(with_parameters(tn, {k: 900.0})), det(tn, 0.92),
          lin, L.QUIET, E(("clamp_compliance",)), seed=1502, meter=meter),
        C("h7_law_tiny", "single", T(_law(tn, ConstantDamping(0.05))), det(tn, 1.08), lin,
          L.QUIET, E(("damping_law",)), seed=1503, meter=meter),
        C("h7_friction_tiny_u", "single", T(tn, (StrandFriction("u", 0.3, friction),)),
          det(tn), nl, L.QUIET, E(("friction_hysteresis",)), seed=1504, meter=meter),
        # -- several at once --
        C("h7_pair_law+clamp_heavy", "pair",
          T(with_parameters(_law(hv, InverseFrequencyDamping(5.0)), {k: 1500.0})),
          det(hv, 0.92), lin, L.QUIET, E(("damping_law", "clamp_compliance")), seed=1511,
          meter=meter),
        C("h7_pair_mass+clamp_tiny", "pair",
          T(with_parameters(tn, {"u_wt.mass_kg": 0.018, k: 800.0})), det(tn, 1.08), lin,
          L.QUIET, E(("sensor_mass", "clamp_compliance")), seed=1512, meter=meter),
        C("h7_pair_arm+mass_heavy", "pair", T(with_parameters(hv, {"n_cab.mass_kg": 0.025})),
          det(_only(hv, "n")), lin, L.QUIET, E(("missing_arm", "sensor_mass")), seed=1513,
          meter=meter, sensors=("n_wt", "n_cab")),
        C("h7_pair_friction+mass_heavy", "pair",
          T(with_parameters(hv, {"n_cab.mass_kg": 0.025}),
            (StrandFriction("n", 0.3, friction),)),
          det(hv), nl, L.QUIET, E(("friction_hysteresis", "sensor_mass")), seed=1514,
          meter=meter),
        C("h7_two_masses_tiny", "second_instance",
          T(with_parameters(tn, {"u_wt.mass_kg": 0.02, "v_wt.mass_kg": 0.014})), det(tn),
          lin, L.QUIET, E(("sensor_mass", "sensor_mass")), seed=1515, meter=meter),
        C("h7_triple_law+mass+clamp_heavy", "triple",
          T(with_parameters(_law(hv, InverseFrequencyDamping(5.0)),
                            {"n_cab.mass_kg": 0.025, k: 1500.0})),
          det(hv, 1.08), lin, L.QUIET, E(("damping_law", "sensor_mass", "clamp_compliance")),
          seed=1516, meter=meter),
        # -- outside the catalogue --
        C("h7_outside_part_tiny_v_weight_45hz", "outside",
          T(tn, extras=(L.ResonantPart("v", 0.1, 0.03, 45.0),)), det(tn), lin, L.QUIET,
          E(unexplained=True, band_hz=(37.0, 55.0)), seed=1521, meter=meter),
        C("h7_outside_rocking_heavy", "outside", T(hv, extras=(L.BaseRocking(0.8),)),
          det(hv, 0.92), lin, L.QUIET, E(unexplained=True), seed=1522, meter=meter),
        C("h7_outside_air_tiny", "outside", T(tn, extras=(L.AirDamping("u", 1.5),)),
          det(tn, 1.08), lin, L.QUIET, E(unexplained=True), seed=1523, meter=meter),
        # -- the measurement chain --
        C("h7_artefact_delay_heavy_s_wt", "artefact", T(hv), det(hv), lin, L.QUIET,
          E(unexplained=True, channel="s_wt", band_hz=(40.0, 120.0)), seed=1524,
          meter=meter, artefacts=(L.ChannelArtefact("s_wt", "delay", 0.6),)),
        C("h7_artefact_high_pass_tiny_u_wt", "artefact", T(tn), det(tn), lin, L.QUIET,
          E(unexplained=True, channel="u_wt", band_hz=(4.0, 12.0)), seed=1525,
          meter=meter, artefacts=(L.ChannelArtefact("u_wt", "high_pass", 2.0),)),
        # -- nulls under the meters --
        C("h7_null_heavy", "null", T(hv), det(hv, 1.08), lin, L.QUIET, E(), seed=1531,
          meter=meter),
        C("h7_null_tiny_rough", "null", T(tn), det(tn, 0.92), lin, L.QUIET, E(), seed=1532,
          meter=rough),
    ]
    return tuple(cases)


CASES: tuple[L.LadderCase, ...] = _cases()
