"""An independent proof suite for the step-by-step diagnosis (issue 10).

It is kept independent of the diagnosis' assumptions on purpose:

* **Another simulator.**  Linear truths are solved by a direct complex solve of the
  assembled matrices (:func:`sbcore.fe.assemble`), extended here with physics the
  repository's model does not have (a resonant part, viscous air damping of the weights,
  base rocking of the exciter); the diagnosis uses the modal solver of
  :mod:`sbcore.response`.  Nonlinear truths (strand friction, cubic stiffness) are
  integrated in time to their periodic steady state (:mod:`sbcore.hbm.timeint`,
  Newmark) instead of solved by harmonic balance, which is what the diagnosis' nonlinear
  candidates use; smooth (cubic) truths, seconds a step in time, by harmonic balance
  with 5 harmonics (the candidates use one).
* **Other measurement errors** than the diagnosis assumes (it assumes Gaussian relative
  noise and a small constant calibration factor per channel): an additive noise floor
  (relative noise grows where the response is small), small channel delays (phase that
  grows with frequency), a frequency-dependent gain, noise on the reference
  accelerometer (common to every channel of a step), and a stated cam eccentricity
  that is off.  Measurement-chain artefacts on one channel (a mounting resonance, an
  AC-coupling high-pass) are larger than "small" and must be reported as unexplained.
* **Several effects at once**: every co-occurring pair of the catalogue on the sample
  damper's geometry, three at once (the bundled demo's truth, and another), a second
  instance of one effect (two sensor masses), physics outside the catalogue, and nulls
  under each error model.

Every case states what a correct diagnosis says (:class:`Expectation`); :func:`score`
checks a ``sbcore-diagnosis`` report dict (format /1 or /2) against it.  The runner is
``benchmarks/ladder_diagnosis.py``.  This suite was NOT used to tune the diagnosis'
thresholds (see docs/diagnosis.md).
"""

from __future__ import annotations

import hashlib
import importlib.util
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np

from sbcore.fe import Assembly, assemble
from sbcore.hbm.damper import (
    CubicStiffness,
    StrandFriction,
    damper_system,
    nonlinear_frequency_response,
)
from sbcore.hbm.system import System
from sbcore.hbm.timeint import periodic_steady_state
from sbcore.model import ConstantDamping, Damper
from sbcore.modelfile import load_damper
from sbcore.parameters import with_parameters
from sbcore.recordings import SteppedSine, load_steppedsine, save_steppedsine

from .suite import detuned, half

__all__ = [
    "AirDamping", "BaseRocking", "ChannelArtefact", "ErrorModel", "Expectation", "LadderCase",
    "LadderTruth", "Rig", "ResonantPart", "CASES", "CaseScore", "score", "simulate_rig",
    "truth_response",
]

SAMPLES = Path(__file__).resolve().parents[2] / "sample_data"
STRUCTURAL = ("friction_hysteresis", "cubic_stiffness", "damping_law", "sensor_mass",
              "clamp_compliance", "missing_arm")


# -- physics outside the catalogue -------------------------------------------------------

@dataclass(frozen=True)
class ResonantPart:
    """A part the model lacks: a mass on a spring attached to one point of an arm.

    Parameters
    ----------
    arm : str
    position_m : float
        Attachment point along the arm [m] (beyond the cable length: on the weight).
    mass_kg : float
    frequency_hz : float
        Its own natural frequency with the attachment held [Hz].
    loss_factor : float
        Hysteretic loss factor of its spring.
    """

    arm: str
    position_m: float
    mass_kg: float
    frequency_hz: float
    loss_factor: float = 0.04


@dataclass(frozen=True)
class AirDamping:
    """Viscous damping of a weight by the air: a dashpot from the weight's centre of mass
    to the ground (absolute velocity) [N s/m]."""

    arm: str
    coefficient_Ns_m: float


@dataclass(frozen=True)
class BaseRocking:
    """The exciter's table rocks: base rotation = ``rad_per_m`` x base displacement, about
    the cable attachment point (the reference accelerometer sees only the translation)."""

    rad_per_m: float


Extra = ResonantPart | AirDamping | BaseRocking


@dataclass(frozen=True)
class LadderTruth:
    """The physical damper behind a campaign.

    Parameters
    ----------
    damper : Damper
    nonlinearities : tuple
        :class:`StrandFriction` / :class:`CubicStiffness` (integrated in time).
    extras : tuple
        Physics outside the catalogue (linear truths only).
    """

    damper: Damper
    nonlinearities: tuple[StrandFriction | CubicStiffness, ...] = ()
    extras: tuple[Extra, ...] = ()


# -- measurement errors ------------------------------------------------------------------

@dataclass(frozen=True)
class ErrorModel:
    """Measurement errors of a rig, other than the diagnosis' assumed model.

    Parameters
    ----------
    relative : float
        Std of the random relative magnitude error of each reading.
    phase_deg : float
        Std of the random phase error of each reading [deg].
    calibration : float
        Std of each channel's constant gain error (and 0.6 x that in radians of phase).
    floor : float
        Additive complex noise, std relative to the channel's median magnitude over the
        recording: relative noise grows where the response is small.
    delay_s : float
        Each channel lags the reference by a delay drawn uniformly from [0, delay_s] [s].
    gain_slope : float
        Each channel's gain varies as ``1 + s log(f / 10 Hz)``, s uniform in
        [-gain_slope, gain_slope].
    reference_relative, reference_phase_deg : float
        Noise of the reference accelerometer (common to every channel of a step).
    eccentricity_error : float
        The cam's true eccentricity is the stated one x (1 + eccentricity_error).
    """

    relative: float = 0.01
    phase_deg: float = 0.5
    calibration: float = 0.005
    floor: float = 0.0
    delay_s: float = 0.0
    gain_slope: float = 0.0
    reference_relative: float = 0.0
    reference_phase_deg: float = 0.0
    eccentricity_error: float = 0.0


@dataclass(frozen=True)
class ChannelArtefact:
    """A measurement-chain artefact on one channel (not physics of the damper).

    ``kind``: ``"mounting_resonance"`` (the transducer on a compliant mount: an SDOF
    transmissibility at ``frequency_hz`` with damping ratio ``damping``),
    ``"high_pass"`` (AC coupling: first-order high-pass with corner ``frequency_hz``), or
    ``"delay"`` (``frequency_hz`` is then the delay in milliseconds).
    """

    channel: str
    kind: Literal["mounting_resonance", "high_pass", "delay"]
    frequency_hz: float
    damping: float = 0.05

    def factor(self, f_hz: np.ndarray) -> np.ndarray:
        f = np.asarray(f_hz, dtype=float)
        if self.kind == "mounting_resonance":
            r = f / self.frequency_hz
            z = 2j * self.damping * r
            return (1 + z) / (1 - r * r + z)
        if self.kind == "high_pass":
            s = 1j * f / self.frequency_hz
            return s / (1 + s)
        return np.exp(-2j * np.pi * f * self.frequency_hz * 1e-3)


# -- rigs ------------------------------------------------------------------------------

@dataclass(frozen=True)
class Rig:
    """One recording: a cam test (constant base displacement) or a shaker test
    (constant clamp velocity with a smooth ripple).

    ``grid`` is ``(f_start, f_stop, step_hz)`` for a cam, ``(f_start, f_stop, points)``
    (log spaced) for a shaker.
    """

    test: Literal["cam", "shaker"]
    eccentricity_mm: float = 0.0
    grid: tuple[float, float, float] = (5.0, 17.0, 0.25)
    velocity_m_s: float = 0.1
    force: bool = True

    def frequencies(self) -> np.ndarray:
        a, b, s = self.grid
        if self.test == "cam":
            return a + s * np.arange(int(round((b - a) / s)) + 1)
        return np.geomspace(a, b, int(s))

    def base_acceleration(self, f: np.ndarray, eccentricity_factor: float = 1.0) -> np.ndarray:
        w = 2 * np.pi * f
        if self.test == "cam":
            return w * w * self.eccentricity_mm * 1e-3 * eccentricity_factor
        ripple = 1 + 0.03 * np.sin(2.1 * np.log(f)) - 0.015 * np.cos(4.4 * np.log(f))
        return w * self.velocity_m_s * ripple


def cam(e_mm: float, step: float = 0.25, *, force: bool = False) -> Rig:
    return Rig("cam", e_mm, (5.0, 17.0, step), force=force)


def shaker(points: int = 120, velocity: float = 0.1, f_stop: float = 80.0) -> Rig:
    return Rig("shaker", grid=(5.0, f_stop, float(points)), velocity_m_s=velocity)


# -- the simulator ---------------------------------------------------------------------

def _weight_position(damper: Damper, arm: str) -> float:
    a = next(x for x in damper.arms if x.name == arm)
    return a.cable.length_m + a.weight.cg_offset_m


def _linear_response(truth: LadderTruth, f: np.ndarray) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Sensor accelerations and clamp force per unit base acceleration (direct solve)."""
    d = truth.damper
    rocking = [x for x in truth.extras if isinstance(x, BaseRocking)]
    rigid_clamp = not d.clamp.pitching
    if rocking and rigid_clamp:
        # a clamp DOF to prescribe the rocking on; its spring never enters (prescribed)
        d = with_parameters(d, {"clamp.rotational_stiffness_Nm_per_rad": 1.0})
    asm: Assembly = assemble(d)
    n = asm.size
    parts = [x for x in truth.extras if isinstance(x, ResonantPart)]
    N = n + len(parts)
    omega = 2 * np.pi * f
    Z = np.zeros((f.size, N, N), dtype=complex)
    Z[:, :n, :n] = asm.stiffness(omega) - omega[:, None, None] ** 2 * asm.M
    load = np.zeros((f.size, N), dtype=complex)
    load[:, :n] = asm.base_load()
    force_extra = np.zeros(f.size, dtype=complex)
    for j, p in enumerate(parts):
        row = asm.interpolation_row(p.arm, p.position_m)
        k = p.mass_kg * (2 * np.pi * p.frequency_hz) ** 2 * (1 + 1j * p.loss_factor)
        u = n + j
        Z[:, :n, :n] += k * np.outer(row, row)
        Z[:, :n, u] -= k * row
        Z[:, u, :n] -= k * row
        Z[:, u, u] = k - omega**2 * p.mass_kg
        load[:, u] = -p.mass_kg
        force_extra += p.mass_kg
    air = [x for x in truth.extras if isinstance(x, AirDamping)]
    air_rows = []
    for a in air:
        row = asm.interpolation_row(a.arm, _weight_position(d, a.arm))
        Z[:, :n, :n] += (1j * omega * a.coefficient_Ns_m)[:, None, None] * np.outer(row, row)
        load[:, :n] += (1j * a.coefficient_Ns_m / omega)[:, None] * row
        air_rows.append((a.coefficient_Ns_m, row))
    free = np.arange(N)
    q = np.zeros((f.size, N), dtype=complex)
    if rocking:
        c = asm.clamp_dof
        assert c is not None
        theta = -sum(r.rad_per_m for r in rocking) / omega**2  # per unit base acceleration
        if rigid_clamp:
            free = free[free != c]
            rhs = load[:, free] - Z[:, free, c] * theta[:, None]
            q[:, free] = np.linalg.solve(Z[:, free][:, :, free], rhs[..., None])[..., 0]
            q[:, c] = theta
        else:  # a pitching clamp on a rocking base: the spring acts on the difference
            load[:, c] += asm.damper.clamp.rotational_stiffness_Nm_per_rad * theta
            q = np.linalg.solve(Z, load[..., None])[..., 0]
    else:
        q = np.linalg.solve(Z, load[..., None])[..., 0]
    acc = {name: 1.0 - omega**2 * (q[:, :n] @ row) for name, row in asm.sensor_rows.items()}
    force = asm.rigid_mass_kg + asm.clamp_mass_kg + force_extra \
        + omega**2 * (q[:, :n] @ asm.load + sum(-p.mass_kg * q[:, n + j] for j, p in enumerate(parts)))
    for cf, row in air_rows:  # the air's force on the weight is not the clamp's
        force = force + cf * (1j * omega * (q[:, :n] @ row) - 1j / omega)
    return acc, force


def _timeint_response(truth: LadderTruth, f: np.ndarray, a0: np.ndarray, *, steps: int = 128
                      ) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Fundamentals per unit base acceleration of the nonlinear truth, by time integration
    to the periodic steady state at each step of the sweep (started from the previous
    step's state, as the rig sweeps)."""
    if truth.extras:
        raise ValueError("extras are simulated for linear truths only")
    system, asm = damper_system(truth.damper, truth.nonlinearities)
    rows = asm.sensor_rows
    acc = {name: np.zeros(f.size, complex) for name in rows}
    force = np.zeros(f.size, complex)
    prev = None
    for j, (fj, aj) in enumerate(zip(f, a0, strict=True)):
        w = 2 * np.pi * fj
        s = System(system.M, system.K, system.C, system.D, system.force * aj, system.elements)
        st = periodic_steady_state(s, w, steps=steps, harmonics=3, initial=prev)
        x = st.harmonic(1)
        prev = x
        q = x / aj
        for name, row in rows.items():
            acc[name][j] = 1.0 - w * w * (q @ row)
        force[j] = asm.clamp_force(q, np.asarray(w))
    return acc, force


def truth_response(truth: LadderTruth, f: np.ndarray, a0: np.ndarray
                   ) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Sensor accelerations and clamp force per unit base acceleration at ``f`` [Hz] for
    true base accelerations ``a0`` [m/s^2] (used only by a nonlinear truth)."""
    if not truth.nonlinearities:
        return _linear_response(truth, f)
    if all(isinstance(n, StrandFriction) for n in truth.nonlinearities):
        return _timeint_response(truth, f, a0)
    # smooth (cubic) elements: time integration costs seconds a step; harmonic balance
    # with 5 harmonics by AFT instead (the diagnosis' candidates use the describing
    # function, one harmonic)
    r = nonlinear_frequency_response(truth.damper, f, a0, truth.nonlinearities, harmonics=5)
    return dict(r.acceleration), r.force


def simulate_rig(truth: LadderTruth, rig: Rig, errors: ErrorModel,
                 artefacts: Sequence[ChannelArtefact], rng: np.random.Generator,
                 sensors: Sequence[str]) -> SteppedSine:
    """One recording of ``truth`` on ``rig`` as the acquisition reports it."""
    f = rig.frequencies()
    ecc_factor = 1.0 + errors.eccentricity_error if rig.test == "cam" else 1.0
    a0 = rig.base_acceleration(f, ecc_factor)
    acc, force_unit = truth_response(truth, f, a0)
    # the reference accelerometer: its own noise is common to every channel of a step
    ref = a0 * (1 + errors.reference_relative * rng.standard_normal(f.size)) * np.exp(
        1j * np.deg2rad(errors.reference_phase_deg) * rng.standard_normal(f.size))
    measured_a0 = np.abs(ref)
    ref_phase = np.exp(-1j * np.angle(ref))

    def measure(name: str, true: np.ndarray) -> np.ndarray:
        gain = (1 + errors.calibration * rng.standard_normal()) * np.exp(
            1j * 0.6 * errors.calibration * rng.standard_normal())
        slope = errors.gain_slope * rng.uniform(-1, 1)
        delay = errors.delay_s * rng.uniform(0, 1)
        chain = gain * (1 + slope * np.log(f / 10.0)) * np.exp(-2j * np.pi * f * delay)
        for a in artefacts:
            if a.channel == name:
                chain = chain * a.factor(f)
        v = true * chain * (1 + errors.relative * rng.standard_normal(f.size)) * np.exp(
            1j * np.deg2rad(errors.phase_deg) * rng.standard_normal(f.size))
        if errors.floor:
            scale = errors.floor * float(np.median(np.abs(true))) / np.sqrt(2)
            v = v + scale * (rng.standard_normal(f.size) + 1j * rng.standard_normal(f.size))
        return v * ref_phase

    channels = {n: measure(n, acc[n] * a0) for n in sensors}
    force = measure("force", force_unit * a0) if rig.force else None
    return SteppedSine(frequency_hz=f, base_acc_amp_m_s2=measured_a0, channels=channels,
                       force=force, test=rig.test,
                       eccentricity_mm=rig.eccentricity_mm if rig.test == "cam" else None,
                       metadata={"generated_by": "tests/diagnosis/ladder_suite.py"})


# -- expectations and scoring --------------------------------------------------------

@dataclass(frozen=True)
class Expectation:
    """What a correct diagnosis of a case says.

    Attributes
    ----------
    effects : tuple of str
        The catalogue effects to be adopted (a multiset: an id twice for two instances);
        empty for a null or an out-of-catalogue case.
    unexplained : bool
        The verdict must be ``"unexplained"`` (nothing structural claimed) with a region
        on ``channel`` (``None``: any channel, e.g. a resonance in every channel)
        overlapping ``band_hz``.
    channel : str or None
    band_hz : (float, float) or None
    """

    effects: tuple[str, ...] = ()
    unexplained: bool = False
    channel: str | None = None
    band_hz: tuple[float, float] | None = None

    @property
    def verdict_kind(self) -> str:
        if self.unexplained:
            return "unexplained"
        return "none" if not self.effects else "effects"


@dataclass(frozen=True)
class LadderCase:
    """One campaign of the ladder suite.

    Attributes
    ----------
    name : str
    kind : str
        ``"pair"``, ``"triple"``, ``"second_instance"``, ``"outside"``, ``"artefact"``,
        ``"null"``, ``"demo"``.
    truth : LadderTruth
    model : Damper
        The engineer's model (truth minus the hidden effects, cable values detuned).
    rigs : tuple of Rig
    errors : ErrorModel
    expect : Expectation
    artefacts : tuple of ChannelArtefact
    seed : int
    sensors : tuple of str or None
        Channels recorded (default: the model's sensors).
    files : tuple of str
        Recordings read from these files instead (the bundled demo).
    """

    name: str
    kind: str
    truth: LadderTruth | None
    model: Damper
    rigs: tuple[Rig, ...]
    errors: ErrorModel
    expect: Expectation
    artefacts: tuple[ChannelArtefact, ...] = ()
    seed: int = 1
    sensors: tuple[str, ...] | None = None
    files: tuple[str, ...] = ()

    @property
    def slow_to_simulate(self) -> bool:
        return bool(self.truth is not None and self.truth.nonlinearities)

    def defining(self) -> tuple[Any, ...]:
        """Everything that defines the recordings."""
        return (self.truth, self.rigs, self.errors, self.artefacts, self.seed, self.sensors,
                self.files, self.model.sensor_names)

    def key(self) -> str:
        """A digest of :meth:`defining` (cache key)."""
        return hashlib.sha1(repr(self.defining()).encode()).hexdigest()[:12]

    def simulate(self, rng: np.random.Generator, sensors: tuple[str, ...]
                 ) -> list[SteppedSine]:
        """Every rig's recording of the truth (:func:`simulate_rig`)."""
        assert self.truth is not None
        return [simulate_rig(self.truth, r, self.errors, self.artefacts, rng, sensors)
                for r in self.rigs]

    def recordings(self, cache: Path | None = None) -> list[SteppedSine]:
        """The campaign's recordings (deterministic); cached in ``cache`` if given."""
        if self.files:
            return [load_steppedsine(SAMPLES / name) for name in self.files]
        folder = None if cache is None else cache / f"{self.name}-{self.key()}"
        if folder is not None and folder.is_dir():
            files = sorted(folder.glob("rec*.csv"))
            if len(files) == len(self.rigs):
                return [load_steppedsine(p) for p in files]
        rng = np.random.default_rng(self.seed)
        names = self.sensors if self.sensors is not None else self.model.sensor_names
        recs = self.simulate(rng, tuple(names))
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)
            for i, r in enumerate(recs):
                save_steppedsine(r, folder / f"rec{i:02d}_{r.test}.csv")
            recs = [load_steppedsine(p) for p in sorted(folder.glob("rec*.csv"))]
        return recs


@dataclass(frozen=True)
class CaseScore:
    """A report checked against a case's expectation.

    Attributes
    ----------
    correct : bool
    named : tuple of str
        Effects the report adopted.
    false_alarms : int
        Named effects not in the truth (for a null or out-of-catalogue case: all).
    missed : tuple of str
    region_ok : bool or None
        An unexplained region on the right channel and band (``None`` if not asked).
    error_before, error_after : float
    verdict : str
    """

    correct: bool
    named: tuple[str, ...]
    false_alarms: int
    missed: tuple[str, ...]
    region_ok: bool | None
    error_before: float
    error_after: float
    verdict: str
    detail: Mapping[str, Any] = field(default_factory=dict)


def _named(report: Mapping[str, Any]) -> tuple[str, ...]:
    if "effects" in report:
        return tuple(e["effect"] for e in report["effects"])
    v = report["verdict"]
    return () if v in ("none", "unexplained") else (v,)


def _multiset_diff(a: Sequence[str], b: Sequence[str]) -> list[str]:
    rest = list(b)
    out = []
    for x in a:
        if x in rest:
            rest.remove(x)
        else:
            out.append(x)
    return out


def score(case: LadderCase, report: Mapping[str, Any]) -> CaseScore:
    """Check a ``sbcore-diagnosis`` report dict (format /1 or /2) against ``case``."""
    named = _named(report)
    exp = case.expect
    extra = _multiset_diff(named, exp.effects)
    missed = tuple(_multiset_diff(exp.effects, named))
    region_ok: bool | None = None
    if exp.unexplained:
        regions = report.get("unexplained", [])
        lo, hi = exp.band_hz if exp.band_hz is not None else (0.0, np.inf)
        region_ok = any((exp.channel is None or r["channel"] == exp.channel)
                        and r["f_low_hz"] <= hi and r["f_high_hz"] >= lo for r in regions)
        correct = not named and report["verdict"] == "unexplained" and region_ok
    elif not exp.effects:
        correct = not named and report["verdict"] == "none"
    else:
        correct = not extra and not missed
    before = float(report["baseline"]["error"])
    best = report.get("best")
    after = float(best["error"]) if best else before
    return CaseScore(bool(correct), named, len(extra), missed, region_ok, before, after,
                     str(report["verdict"]))


# -- the cases -------------------------------------------------------------------------

def _demo_truth_module():
    path = SAMPLES / "make_sample_campaign.py"
    spec = importlib.util.spec_from_file_location("ladder_make_sample_campaign", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def full_damper() -> Damper:
    return load_damper(SAMPLES / "sample_damper.json")


def _constant_law(d: Damper, eta: float) -> Damper:
    for a in d.arms:
        d = d.replace_arm(a.name, cable=replace(a.cable, damping=ConstantDamping(eta)))
    return d


FOUR = (0.3, 0.7, 1.1, 1.5)
QUIET = ErrorModel()
#: the error models of the nulls (and of the effect cases, in turn)
ERROR_MODELS: dict[str, ErrorModel] = {
    "floor": ErrorModel(relative=0.005, floor=0.02),
    "delay": ErrorModel(delay_s=1e-4),
    "gain_slope": ErrorModel(gain_slope=0.01),
    "reference": ErrorModel(reference_relative=0.015, reference_phase_deg=0.8),
    "eccentricity": ErrorModel(eccentricity_error=0.05),
    "all": ErrorModel(relative=0.008, floor=0.01, delay_s=5e-5, gain_slope=0.006,
                      reference_relative=0.01, reference_phase_deg=0.5,
                      eccentricity_error=0.04),
}

_EFFECT_TRUTH = {
    # effect id -> (truth transformation of the full damper, model kept half?)
    "sensor_mass": lambda d: with_parameters(d, {"acc2.mass_kg": 0.025}),
    "clamp_compliance": lambda d: with_parameters(d, {"clamp.rotational_stiffness_Nm_per_rad": 250.0}),
    "damping_law": lambda d: _constant_law(d, 0.085),
}


def _pair_case(a: str, b: str, k: int) -> LadderCase:
    """The sample damper's large half as the model; the truth adds effects ``a`` and ``b``."""
    full = with_parameters(full_damper(), {"large.bending_stiffness_Nm2": 2.0,
                                           "small.bending_stiffness_Nm2": 2.0})
    effects = (a, b)
    truth_d = full if "missing_arm" in effects else half(full)
    for e in effects:
        if e in _EFFECT_TRUTH:
            truth_d = _EFFECT_TRUTH[e](truth_d)
    nl: list[StrandFriction | CubicStiffness] = []
    if "friction_hysteresis" in effects:
        nl.append(StrandFriction("large", 0.35, (0.08, 0.25, 0.7)))
    if "cubic_stiffness" in effects:
        nl.append(CubicStiffness("large", 4e7))
    model = detuned(half(full), 1.1 if k % 2 else 0.92)
    if "damping_law" not in effects and k % 3 == 0:
        model = detuned(half(full), 1.08)
    nonlinear = bool(nl)
    step = 0.375 if nonlinear else 0.25
    rigs = tuple(cam(e, step) for e in (FOUR if nonlinear else (0.5, 1.2))) + (
        shaker(70 if nonlinear else 120),)
    err_name = list(ERROR_MODELS)[k % len(ERROR_MODELS)]
    return LadderCase(f"pair_{a}+{b}", "pair", LadderTruth(truth_d, tuple(nl)), model, rigs,
                      ERROR_MODELS[err_name], Expectation(effects), seed=300 + k)


def _cases() -> tuple[LadderCase, ...]:
    cases: list[LadderCase] = []
    # -- every pair of catalogue effects --
    k = 0
    for i, a in enumerate(STRUCTURAL):
        for b in STRUCTURAL[i + 1:]:
            cases.append(_pair_case(a, b, k))
            k += 1
    full = full_damper()
    hm = half(full)
    # -- three at once: the demo's truth re-simulated (time integration, other errors) --
    demo = _demo_truth_module().truth()
    demo_model = load_damper(SAMPLES / "sample_half_model.json")
    cases.append(LadderCase(
        "triple_demo_truth_timeint", "triple",
        LadderTruth(demo.damper, tuple(demo.nonlinearities)), demo_model,
        tuple(cam(e, 0.375) for e in (0.25, 0.75, 1.5)) + (shaker(70),),
        ERROR_MODELS["all"], Expectation(("missing_arm", "friction_hysteresis", "sensor_mass")),
        seed=401))
    t3 = with_parameters(_constant_law(hm, 0.08), {"acc1.mass_kg": 0.03,
                                                   "clamp.rotational_stiffness_Nm_per_rad": 400.0})
    cases.append(LadderCase(
        "triple_law_mass_clamp", "triple", LadderTruth(t3), detuned(hm, 1.1),
        (cam(0.5), cam(1.2), shaker(120)), ERROR_MODELS["reference"],
        Expectation(("damping_law", "sensor_mass", "clamp_compliance")), seed=402))
    # -- the bundled demo itself (files as shipped) --
    cases.append(LadderCase(
        "demo_sample_files", "demo", None, demo_model, (), QUIET,
        Expectation(("missing_arm", "friction_hysteresis", "sensor_mass")),
        files=("cam_0p25mm.csv", "cam_0p5mm.csv", "cam_0p75mm.csv", "cam_1p25mm.csv",
               "cam_1p5mm.csv", "shaker_0p1ms.csv")))
    # -- a second instance of one effect: masses on both sensors --
    cases.append(LadderCase(
        "second_sensor_mass", "second_instance",
        LadderTruth(with_parameters(hm, {"acc1.mass_kg": 0.03, "acc2.mass_kg": 0.02})),
        detuned(hm, 0.9), (cam(0.6), shaker(120)), ERROR_MODELS["gain_slope"],
        Expectation(("sensor_mass", "sensor_mass")), seed=403))
    # -- physics outside the catalogue --
    L = hm.arms[0].cable.length_m
    cases += [
        LadderCase("outside_resonant_part_on_weight", "outside",
                   LadderTruth(hm, extras=(ResonantPart("large", L + 0.02, 0.03, 42.0),)),
                   detuned(hm), (cam(0.6), shaker(120)), QUIET,
                   Expectation(unexplained=True, band_hz=(36.0, 48.0)), seed=501),
        LadderCase("outside_resonant_part_on_cable_cam", "outside",
                   LadderTruth(hm, extras=(ResonantPart("large", 0.5 * L, 0.03, 13.5, 0.03),)),
                   detuned(hm, 0.92), tuple(cam(e) for e in (0.5, 1.0, 1.5)), QUIET,
                   Expectation(unexplained=True, band_hz=(12.0, 15.0)), seed=502),
        LadderCase("outside_base_rocking", "outside",
                   LadderTruth(hm, extras=(BaseRocking(1.0),)), detuned(hm),
                   (cam(0.5), cam(1.2), shaker(120)), QUIET,
                   Expectation(unexplained=True), seed=503),
        LadderCase("outside_air_damping", "outside",
                   LadderTruth(hm, extras=(AirDamping("large", 1.5),)), detuned(hm),
                   (cam(0.5), cam(1.2), shaker(120)), QUIET,
                   Expectation(unexplained=True), seed=504),
    ]
    # -- measurement-chain artefacts on one channel --
    cases += [
        LadderCase("artefact_mounting_resonance_acc2", "artefact", LadderTruth(hm),
                   detuned(hm), (cam(0.8), shaker(120)), QUIET,
                   Expectation(unexplained=True, channel="acc2", band_hz=(50.0, 80.0)),
                   artefacts=(ChannelArtefact("acc2", "mounting_resonance", 68.0, 0.06),),
                   seed=601),
        LadderCase("artefact_high_pass_acc1_cam", "artefact", LadderTruth(hm), detuned(hm, 0.9),
                   tuple(cam(e) for e in (0.5, 1.0, 1.5)), QUIET,
                   Expectation(unexplained=True, channel="acc1", band_hz=(5.0, 9.0)),
                   artefacts=(ChannelArtefact("acc1", "high_pass", 0.8),), seed=602),
        LadderCase("artefact_delay_force", "artefact", LadderTruth(full), detuned(full),
                   (shaker(120),), QUIET,
                   Expectation(unexplained=True, channel="force", band_hz=(40.0, 80.0)),
                   artefacts=(ChannelArtefact("force", "delay", 0.6),), seed=603),
    ]
    # -- nulls under each error model --
    for j, (name, em) in enumerate(ERROR_MODELS.items()):
        d = full if j % 2 else hm
        rigs = (cam(0.5), cam(1.2), shaker(120)) if j % 3 != 2 else \
            tuple(cam(e) for e in (0.4, 0.9, 1.5))
        cases.append(LadderCase(f"null_{name}", "null", LadderTruth(d),
                                detuned(d, 1.1 if j % 2 else 0.9), rigs, em, Expectation(),
                                seed=700 + j))
    cases.append(LadderCase(
        "null_friction_model_knows_it", "null",
        LadderTruth(hm, (StrandFriction("large", 0.35, (0.08, 0.25, 0.7)),)),
        detuned(replace(hm, nonlinear=(StrandFriction("large", 0.35, (0.08, 0.25, 0.7)),)), 1.0),
        tuple(cam(e, 0.375) for e in FOUR), ERROR_MODELS["floor"], Expectation(), seed=710))
    return tuple(cases)


CASES: tuple[LadderCase, ...] = _cases()

#: a short selection the test runs (the others only in ``benchmarks/ladder_diagnosis.py``)
TEST_SELECTION = ("null_reference", "artefact_mounting_resonance_acc2",
                  "pair_sensor_mass+clamp_compliance", "second_sensor_mass",
                  # a hardening overhang: unexplained before early jumps (fitting.branches)
                  "pair_cubic_stiffness+sensor_mass",
                  # ... and a spurious 1 g sensor mass after an unconverged confirmation
                  # (ladder.RELINEARISATION_RTOL)
                  "pair_cubic_stiffness+clamp_compliance",
                  # one cam level + a shaker: friction claimed before the amplitude test
                  # across recordings (decide.recording_level_test)
                  "outside_resonant_part_on_weight",
                  # the bundled demo: three effects and the noise floor (fitted friction
                  # spread, per-channel stop rule)
                  "demo_sample_files",
                  # two effects that hide each other: each alone under half the misfit
                  # (provisional steps, ladder.kept_steps)
                  "pair_friction_hysteresis+missing_arm",
                  # the cubic missed while friction's law was of fixed spread
                  "pair_friction_hysteresis+cubic_stiffness")
