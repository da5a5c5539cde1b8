"""An eighth held-out suite (issue 10): readings taken on a continuous sweep.

Written at the start of a session (2026-12-22, fifth of that day), before any rule of the
diagnosis was changed in it, and run once; see docs/diagnosis.md for its result.  What
differs from every suite before it is that **the excitation never dwells** (:class:`Sweep`):

* every recording is one **continuous logarithmic sweep** (the cam recordings upward, the
  shaker downward unless a case says otherwise), and a linear truth's response to it is
  computed **exactly in time** (the exact continuous beam's frequency response applied to
  the whole sweep by FFT), so the sweep's own transient -- a peak lowered, smeared and
  pushed in the direction of the sweep -- is in the data;
* each reading is a **tracking filter**: a Hann-weighted demodulation with the drive's
  phase over a window of several cycles around the moment the **tachometer** reports the
  step's frequency; the tachometer lags, so the true frequency is ahead of the reported
  one in the sweep's direction;
* every transducer has a **gain ripple** smooth in log-frequency (a random function, not
  a slope), plus a constant calibration error;
* white noise relative to each channel's fixed range (set once per recording from its
  largest signal) and the range's quantisation; the reference has its own;
* the stated eccentricity is biased for the whole campaign.

A nonlinear truth (friction, cubic spring) is integrated in time at each step
(:func:`.ladder_suite.truth_response`) and swept quasi-statically (its steady state at the
instantaneous frequency), then read the same way.  Linear truths come from the exact beam
(:mod:`.exact_beam`), on two geometries no other suite has.  Run it with
``benchmarks/ladder_diagnosis.py --suite ladder_holdout8``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from scipy.interpolate import CubicSpline

from sbcore.model import Clamp, ConstantDamping, Damper, InverseFrequencyDamping, Sensor
from sbcore.nonlinear import CubicStiffness, StrandFriction
from sbcore.parameters import with_parameters
from sbcore.recordings import SteppedSine

from . import ladder_suite as L
from .exact_beam import exact_response
from .ladder_holdout4 import _arm, _law, score
from .qa_suite import _only

__all__ = ["CASES", "Sweep", "SweptRig", "broad", "compact", "ripple", "score", "simulate"]


@dataclass(frozen=True)
class Sweep:
    """How the sweep is run and read.

    Parameters
    ----------
    sample_rate_hz : float
        Sampling rate of every channel [Hz].
    cam_octaves_per_minute, shaker_octaves_per_minute : float
        Sweep rates [octave/min].
    tachometer_lag_s : float
        The reported frequency is the true one ``tachometer_lag_s`` earlier [s].
    window_cycles, window_min_s : float
        The tracking filter's window: at least this many cycles and this long [s].
    noise_of_range, reference_noise_of_range : float
        Std of the white noise per sample relative to the channel's range.
    range_margin : float
        A channel's range is this times its largest signal in the recording.
    bits : int
        ADC resolution over the range.
    calibration : float
        Std of each channel's constant gain error.
    ripple_rms, ripple_octaves : float
        Each transducer's gain ripple: rms (relative) and correlation length [octave].
    eccentricity_bias : float
        The true eccentricity is the stated one x (1 + bias).
    """

    sample_rate_hz: float = 1024.0
    cam_octaves_per_minute: float = 0.25
    shaker_octaves_per_minute: float = 0.2
    tachometer_lag_s: float = 0.25
    window_cycles: float = 8.0
    window_min_s: float = 0.5
    noise_of_range: float = 4e-3
    reference_noise_of_range: float = 4e-3
    range_margin: float = 1.3
    bits: int = 16
    calibration: float = 0.005
    ripple_rms: float = 0.008
    ripple_octaves: float = 0.5
    eccentricity_bias: float = -0.04


@dataclass(frozen=True)
class SweptRig(L.Rig):
    """A rig whose sweep runs in ``direction``."""

    direction: Literal["up", "down"] = "up"

    def frequencies(self) -> np.ndarray:
        f = super().frequencies()
        return f if self.direction == "up" else f[::-1].copy()


def ripple(rng: np.random.Generator, rms: float, octaves: float
           ) -> Callable[[np.ndarray], np.ndarray]:
    """A random gain ``1 + r(f)``, ``r`` smooth in log2 f (Gaussian correlation of
    ``octaves``), std ``rms``, defined from 0.5 to 1000 Hz."""
    knots = np.arange(-1.0, 10.01, octaves / 3.0)  # log2 f
    raw = rng.standard_normal(knots.size + 6)
    kernel = np.exp(-0.5 * (np.arange(-3, 4) / 1.5) ** 2)
    smooth = np.convolve(raw, kernel / np.sqrt(np.sum(kernel ** 2)), mode="valid")
    spline = CubicSpline(knots, rms * smooth[: knots.size])

    def gain(f: np.ndarray) -> np.ndarray:
        return 1.0 + spline(np.log2(np.clip(f, 0.5, 1000.0)))

    return gain


def _schedule(rig: SweptRig, sweep: Sweep) -> tuple[np.ndarray, np.ndarray, float, float, float]:
    """The sweep: time [s], instantaneous frequency [Hz] and phase [rad], the frequency
    it starts from [Hz] and its signed rate [octave/s]."""
    f_rep = rig.frequencies()
    lo, hi = float(f_rep.min()) / 1.12, float(f_rep.max()) * 1.12
    rate = (sweep.cam_octaves_per_minute if rig.test == "cam"
            else sweep.shaker_octaves_per_minute) / 60.0
    duration = np.log2(hi / lo) / rate
    fs = sweep.sample_rate_hz
    t = np.arange(int(duration * fs)) / fs
    if rig.direction == "up":
        f0, k = lo, rate
    else:
        f0, k = hi, -rate
    f_inst = f0 * 2.0 ** (k * t)
    phase = 2 * np.pi * f0 * (2.0 ** (k * t) - 1.0) / (k * np.log(2.0))
    return t, f_inst, phase, f0, k


def _window(t: np.ndarray, centre: float, f: float, sweep: Sweep) -> tuple[slice, np.ndarray]:
    half = 0.5 * max(sweep.window_cycles / f, sweep.window_min_s)
    fs = sweep.sample_rate_hz
    i0 = max(int((centre - half) * fs), 0)
    i1 = min(int((centre + half) * fs) + 1, t.size)
    n = i1 - i0
    return slice(i0, i1), np.hanning(n + 2)[1:-1]


def simulate(truth: L.LadderTruth, rig: SweptRig, sweep: Sweep,
             artefacts: tuple[L.ChannelArtefact, ...], rng: np.random.Generator,
             sensors: tuple[str, ...]) -> SteppedSine:
    """One recording of ``truth`` on a continuous sweep of ``rig``, read as
    :class:`Sweep` reads it."""
    f_rep = rig.frequencies()
    t, f_inst, phase, f0, k = _schedule(rig, sweep)
    ecc = 1.0 + sweep.eccentricity_bias if rig.test == "cam" else 1.0
    fade = np.clip(t / 3.0, 0.0, 1.0) * np.clip((t[-1] - t) / 3.0, 0.0, 1.0)
    a_amp = rig.base_acceleration(f_inst, ecc) * fade
    base = a_amp * np.cos(phase)
    names = list(sensors) + (["force"] if rig.force else [])
    order = ["reference", *names]
    gains = {n: (1.0 + sweep.calibration * rng.standard_normal(),
                 ripple(rng, sweep.ripple_rms, sweep.ripple_octaves)) for n in order}

    def chain(n: str, f: np.ndarray) -> np.ndarray:
        g0, rip = gains[n]
        out = g0 * rip(f) * np.ones(f.size, complex)
        for a in artefacts:
            if a.channel == n:
                out = out * a.factor(f)
        return out

    signals: dict[str, np.ndarray] = {"reference": base * chain("reference", f_inst).real}
    if truth.nonlinearities:
        # quasi-static: the steady state at the instantaneous frequency
        grid = np.concatenate([[f_rep.min() / 1.13], np.sort(f_rep), [f_rep.max() * 1.13]])
        acc, force = L.truth_response(truth, grid, rig.base_acceleration(grid, ecc))
        unit = {**acc, "force": force}
        for n in names:
            z = CubicSpline(grid, unit[n].real)(f_inst) + 1j * CubicSpline(grid, unit[n].imag)(f_inst)
            signals[n] = np.real(z * chain(n, f_inst) * a_amp * np.exp(1j * phase))
    else:
        # exact in time: the frequency response applied to the whole sweep, padded so
        # that the tail has died out before the record wraps round
        pad = int(20.0 * sweep.sample_rate_hz)
        x = np.concatenate([base, np.zeros(pad)])
        spec = np.fft.rfft(x)
        fk = np.fft.rfftfreq(x.size, 1.0 / sweep.sample_rate_hz)
        fk_eval = np.maximum(fk, 0.2)
        acc, force = exact_response(truth.damper, fk_eval, truth.extras)
        unit = {**acc, "force": force}
        for n in names:
            h = unit[n] * chain(n, fk_eval)
            h[0] = h[0].real
            signals[n] = np.fft.irfft(spec * h, x.size)[: t.size]
    for n in order:
        y = signals[n]
        rg = sweep.range_margin * float(np.max(np.abs(y)))
        rel = sweep.reference_noise_of_range if n == "reference" else sweep.noise_of_range
        y = y + rel * rg * rng.standard_normal(y.size)
        q = 2.0 * rg / 2 ** sweep.bits
        signals[n] = np.clip(np.round(y / q) * q, -rg, rg)
    # the tachometer reports f(t - lag): a step's reading is taken a lag after the drive
    # passed its reported frequency
    t_rep = np.log2(f_rep / f0) / k + sweep.tachometer_lag_s
    demod = np.exp(-1j * phase)
    read = {n: np.empty(f_rep.size, complex) for n in order}
    for j in range(f_rep.size):
        sl, w = _window(t, float(t_rep[j]), float(f_rep[j]), sweep)
        for n in order:
            read[n][j] = 2.0 * np.sum(w * signals[n][sl] * demod[sl]) / np.sum(w)
    ref = read["reference"]
    rot = np.exp(-1j * np.angle(ref))
    channels = {n: read[n] * rot for n in sensors}
    force_read = read["force"] * rot if rig.force else None
    return SteppedSine(frequency_hz=f_rep, base_acc_amp_m_s2=np.abs(ref),
                       channels=channels, force=force_read, test=rig.test,
                       eccentricity_mm=rig.eccentricity_mm if rig.test == "cam" else None,
                       metadata={"generated_by": "tests/diagnosis/ladder_holdout8.py"})


@dataclass(frozen=True)
class Holdout8Case(L.LadderCase):
    """A ladder case whose readings :func:`simulate` takes on continuous sweeps."""

    sweep: Sweep = field(default_factory=Sweep)

    def defining(self) -> tuple[Any, ...]:
        return (self.truth, self.rigs, self.sweep, self.artefacts, self.seed,
                self.sensors, self.model.sensor_names, "continuous sweep")

    def simulate(self, rng: np.random.Generator, sensors: tuple[str, ...]
                 ) -> list[SteppedSine]:
        assert self.truth is not None
        return [simulate(self.truth, r, self.sweep, self.artefacts, rng, sensors)  # type: ignore[arg-type]
                for r in self.rigs]


# -- geometries ------------------------------------------------------------------------

def broad() -> Damper:
    """An asymmetric pair, inverse-frequency damping, sensors on both weights and on the
    longer cable."""
    law = InverseFrequencyDamping(8.0)
    return Damper("H8 broad", Clamp(mass_kg=0.45),
                  (_arm("p", "right", 0.15, 10.0, 0.5, 1.8, 0.03, 6e-3, law),
                   _arm("q", "left", 0.11, 6.0, 0.5, 0.9, 0.02, 2.5e-3, law)),
                  (Sensor("p_wt", "p", 0.18), Sensor("q_wt", "q", 0.13),
                   Sensor("p_cab", "p", 0.08)))


def compact() -> Damper:
    """Two cables of one length with weights of different size, constant loss factor,
    a sensor on each weight and each cable."""
    law = ConstantDamping(0.06)
    return Damper("H8 compact", Clamp(mass_kg=0.35),
                  (_arm("a", "right", 0.1, 5.0, 0.4, 1.1, 0.022, 3e-3, law),
                   _arm("b", "left", 0.1, 5.0, 0.4, 0.6, 0.015, 1.4e-3, law)),
                  (Sensor("a_wt", "a", 0.12), Sensor("b_wt", "b", 0.115),
                   Sensor("a_cab", "a", 0.05), Sensor("b_cab", "b", 0.05)))


def cam8(e_mm: float, *, nonlinear: bool = False,
         direction: Literal["up", "down"] = "up") -> SweptRig:
    """A cam sweep from 4.5 to 20 Hz."""
    return SweptRig("cam", e_mm, (4.5, 20.0, 0.35 if nonlinear else 0.25), force=False,
                    direction=direction)


def shaker8(points: int = 150, *, direction: Literal["up", "down"] = "down") -> SweptRig:
    """A shaker sweep between 5 and 110 Hz, with the clamp force."""
    return SweptRig("shaker", grid=(5.0, 110.0, float(points)), velocity_m_s=0.07,
                    direction=direction)


def _cases() -> tuple[L.LadderCase, ...]:
    br, cp = broad(), compact()
    k = "clamp.rotational_stiffness_Nm_per_rad"
    lin = (cam8(0.8), cam8(1.5), shaker8())
    nl = tuple(cam8(e, nonlinear=True) for e in (0.3, 0.7, 1.1, 1.6)) + (shaker8(80),)
    updown = (cam8(0.8), cam8(1.5, direction="down"), shaker8(direction="up"))
    sweep = Sweep()
    rough = Sweep(cam_octaves_per_minute=0.4, shaker_octaves_per_minute=0.35,
                  tachometer_lag_s=0.5, noise_of_range=8e-3, reference_noise_of_range=8e-3,
                  bits=14, calibration=0.01, ripple_rms=0.015, ripple_octaves=0.3,
                  eccentricity_bias=0.05)
    friction = (0.1, 0.3, 0.9)
    det = L.detuned
    C = Holdout8Case
    E = L.Expectation
    T = L.LadderTruth
    cases: list[L.LadderCase] = [
        # -- one effect --
        C("h8_mass_broad_p_cab_22g", "single",
          T(with_parameters(br, {"p_cab.mass_kg": 0.022})), det(br), lin, L.QUIET,
          E(("sensor_mass",)), seed=1601, sweep=sweep),
        C("h8_clamp_compact_1000", "single", T(with_parameters(cp, {k: 1000.0})),
          det(cp, 0.92), lin, L.QUIET, E(("clamp_compliance",)), seed=1602, sweep=sweep),
        C("h8_law_broad", "single", T(_law(br, ConstantDamping(0.05))), det(br, 1.08), lin,
          L.QUIET, E(("damping_law",)), seed=1603, sweep=sweep),
        C("h8_friction_compact_a", "single", T(cp, (StrandFriction("a", 0.3, friction),)),
          det(cp), nl, L.QUIET, E(("friction_hysteresis",)), seed=1604, sweep=sweep),
        C("h8_cubic_broad_q", "single", T(br, (CubicStiffness("q", 6e6),)), det(br), nl,
          L.QUIET, E(("cubic_stiffness",)), seed=1605, sweep=sweep),
        # -- several at once --
        C("h8_pair_arm+clamp_compact", "pair", T(with_parameters(cp, {k: 1200.0})),
          det(_only(cp, "a")), lin, L.QUIET, E(("missing_arm", "clamp_compliance")),
          seed=1611, sweep=sweep, sensors=("a_wt", "a_cab")),
        C("h8_pair_mass+law_broad", "pair",
          T(with_parameters(_law(br, ConstantDamping(0.05)), {"q_wt.mass_kg": 0.02})),
          det(br, 0.92), lin, L.QUIET, E(("sensor_mass", "damping_law")), seed=1612,
          sweep=sweep),
        C("h8_pair_friction+clamp_broad", "pair",
          T(with_parameters(br, {k: 1400.0}), (StrandFriction("p", 0.3, friction),)),
          det(br), nl, L.QUIET, E(("friction_hysteresis", "clamp_compliance")), seed=1613,
          sweep=sweep),
        C("h8_pair_friction+mass_compact", "pair",
          T(with_parameters(cp, {"b_cab.mass_kg": 0.02}),
            (StrandFriction("a", 0.3, friction),)),
          det(cp), nl, L.QUIET, E(("friction_hysteresis", "sensor_mass")), seed=1614,
          sweep=sweep),
        C("h8_two_masses_broad", "second_instance",
          T(with_parameters(br, {"p_wt.mass_kg": 0.018, "q_wt.mass_kg": 0.015})), det(br),
          lin, L.QUIET, E(("sensor_mass", "sensor_mass")), seed=1615, sweep=sweep),
        C("h8_triple_arm+friction+mass_broad", "triple",
          T(with_parameters(br, {"p_cab.mass_kg": 0.025}),
            (StrandFriction("p", 0.3, friction),)),
          det(_only(br, "p")), nl, L.QUIET,
          E(("missing_arm", "friction_hysteresis", "sensor_mass")), seed=1616, sweep=sweep,
          sensors=("p_wt", "p_cab")),
        # -- outside the catalogue --
        C("h8_outside_part_compact_b_weight_40hz", "outside",
          T(cp, extras=(L.ResonantPart("b", 0.115, 0.03, 40.0),)), det(cp), lin, L.QUIET,
          E(unexplained=True, band_hz=(32.0, 50.0)), seed=1621, sweep=sweep),
        C("h8_outside_rocking_broad", "outside", T(br, extras=(L.BaseRocking(0.7),)),
          det(br, 0.92), lin, L.QUIET, E(unexplained=True), seed=1622, sweep=sweep),
        C("h8_outside_air_compact", "outside", T(cp, extras=(L.AirDamping("b", 1.5),)),
          det(cp, 1.08), lin, L.QUIET, E(unexplained=True), seed=1623, sweep=sweep),
        # -- the measurement chain --
        C("h8_artefact_mount_broad_q_wt_55hz", "artefact", T(br), det(br), lin, L.QUIET,
          E(unexplained=True, channel="q_wt", band_hz=(40.0, 75.0)), seed=1624,
          sweep=sweep, artefacts=(L.ChannelArtefact("q_wt", "mounting_resonance", 55.0,
                                                    0.08),)),
        C("h8_artefact_delay_compact_b_cab", "artefact", T(cp), det(cp), lin, L.QUIET,
          E(unexplained=True, channel="b_cab", band_hz=(40.0, 110.0)), seed=1625,
          sweep=sweep, artefacts=(L.ChannelArtefact("b_cab", "delay", 0.7),)),
        # -- nulls under the sweep --
        C("h8_null_broad", "null", T(br), det(br, 1.08), lin, L.QUIET, E(), seed=1631,
          sweep=sweep),
        C("h8_null_compact_updown", "null", T(cp), det(cp, 0.92), updown, L.QUIET, E(),
          seed=1632, sweep=sweep),
        C("h8_null_broad_rough", "null", T(br), det(br, 0.92), lin, L.QUIET, E(),
          seed=1633, sweep=rough),
    ]
    return tuple(cases)


CASES: tuple[L.LadderCase, ...] = _cases()
