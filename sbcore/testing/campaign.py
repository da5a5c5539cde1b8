"""The repository's truth simulator: synthetic cam and shaker recordings of a damper.

A :class:`Truth` is what the laboratory damper really is — possibly richer than the
engineer's model: sensor masses, a compliant clamp, the other arm, another damping law,
and nonlinear elements (strand friction, cubic stiffness) that :mod:`sbcore.hbm.damper`
simulates by harmonic balance.  :func:`simulate` turns it into a
:class:`~sbcore.recordings.SteppedSine` as a rig would record it: a reference
accelerometer on the clamp, sensor accelerometers and a force transducer, each with a
small calibration error and random noise (1--3 % in magnitude, about 1 degree in phase).

The one synthetic-campaign generator of the repository: used by the tests, the
benchmarks and ``sample_data/make_sample_campaign.py``, never by production code.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..model import Damper
from ..recordings import SteppedSine
from ..response import frequency_response

if TYPE_CHECKING:
    from ..recordings.timehistory import StepRecord

__all__ = [
    "Truth", "CamTest", "ShakerTest", "Noise", "simulate", "simulate_campaign", "base_excitation",
    "time_histories",
]


@dataclass(frozen=True)
class Truth:
    """The physical damper behind a campaign.

    Parameters
    ----------
    damper : Damper
        Linear part of the real damper (all arms, real sensor masses, real clamp).
    nonlinearities : tuple
        Elements of :mod:`sbcore.hbm.damper` (e.g. strand friction, cubic stiffness);
        empty for a linear truth.
    harmonics : int
        Harmonics of the balance used for a nonlinear truth.
    """

    damper: Damper
    nonlinearities: tuple[Any, ...] = ()
    harmonics: int = 3


@dataclass(frozen=True)
class CamTest:
    """Cam machine: constant base displacement amplitude (the eccentricity).

    Parameters
    ----------
    eccentricity_mm : float
        Base displacement amplitude [mm].
    f_start_hz, f_stop_hz, step_hz : float
        Frequency steps [Hz] (the paper: 5--17 Hz in 0.25 Hz steps).
    direction : {"up", "down"}
        Sweep direction; rows follow it.
    frequencies_hz : tuple of float, optional
        Explicit steps [Hz] in sweep order (then the range and step are not used).
    """

    eccentricity_mm: float
    f_start_hz: float = 5.0
    f_stop_hz: float = 17.0
    step_hz: float = 0.25
    direction: Literal["up", "down"] = "up"
    frequencies_hz: tuple[float, ...] | None = None


@dataclass(frozen=True)
class ShakerTest:
    """Electromechanical shaker held near a constant clamp velocity (IEEE 664 style).

    Parameters
    ----------
    f_start_hz, f_stop_hz : float
        Frequency range [Hz].
    points : int
        Logarithmically spaced steps.
    clamp_velocity_m_s : float
        Target clamp velocity amplitude [m/s]; the controller holds it within a few
        per cent (a smooth ripple is simulated; ``ripple=False``: held exactly).
    direction : {"up", "down"}
    frequencies_hz : tuple of float, optional
        Explicit steps [Hz] in sweep order (then the range and count are not used).
    ripple : bool
        Simulate the controller's few-per-cent velocity ripple.
    """

    f_start_hz: float = 5.0
    f_stop_hz: float = 80.0
    points: int = 150
    clamp_velocity_m_s: float = 0.1
    direction: Literal["up", "down"] = "up"
    frequencies_hz: tuple[float, ...] | None = None
    ripple: bool = True


@dataclass(frozen=True)
class Noise:
    """Measurement errors.

    Parameters
    ----------
    magnitude_rel : float
        Standard deviation of the random relative magnitude error of each reading.
    phase_deg : float
        Standard deviation of the random phase error [deg].
    calibration_rel : float
        Standard deviation of each channel's constant gain error.
    calibration_phase_deg : float
        Standard deviation of each channel's constant phase error [deg].
    """

    magnitude_rel: float = 0.02
    phase_deg: float = 1.0
    calibration_rel: float = 0.01
    calibration_phase_deg: float = 0.5


DEFAULT_NOISE = Noise()


def _frequencies(test: CamTest | ShakerTest) -> np.ndarray:
    if test.frequencies_hz is not None:
        return np.asarray(test.frequencies_hz, dtype=float)
    if isinstance(test, CamTest):
        n = int(round((test.f_stop_hz - test.f_start_hz) / test.step_hz)) + 1
        f = test.f_start_hz + test.step_hz * np.arange(n)
    else:
        f = np.geomspace(test.f_start_hz, test.f_stop_hz, test.points)
    return f[::-1] if test.direction == "down" else f


def base_excitation(test: CamTest | ShakerTest, frequency_hz: np.ndarray) -> np.ndarray:
    """True base (clamp) acceleration amplitude of a test at ``frequency_hz`` [m/s^2]."""
    omega = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    if isinstance(test, CamTest):
        return omega**2 * test.eccentricity_mm * 1e-3
    if not test.ripple:
        return omega * test.clamp_velocity_m_s
    # the shaker controller holds the velocity to within a smooth few-per-cent ripple
    ripple = 1 + 0.04 * np.sin(1.7 * np.log(frequency_hz)) + 0.02 * np.cos(5.3 * np.log(frequency_hz))
    return omega * test.clamp_velocity_m_s * ripple


def _response(truth: Truth, f: np.ndarray, base_acc: np.ndarray):
    """Complex sensor accelerations and clamp force per unit base acceleration."""
    if not truth.nonlinearities:
        r = frequency_response(truth.damper, f)
        return r.acceleration, r.force
    from ..hbm import damper as hbm_damper

    nl = hbm_damper.nonlinear_frequency_response(
        truth.damper, f, base_acc, truth.nonlinearities, harmonics=truth.harmonics
    )
    return nl.acceleration, nl.force


@dataclass(frozen=True)
class _Errors:
    gain: complex
    sigma_mag: float
    sigma_phase_rad: float

    def apply(self, values: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        n = values.shape
        noise = (1 + self.sigma_mag * rng.standard_normal(n)) * np.exp(
            1j * self.sigma_phase_rad * rng.standard_normal(n)
        )
        return values * self.gain * noise


def _channel_errors(noise: Noise, rng: np.random.Generator) -> _Errors:
    gain = (1 + noise.calibration_rel * rng.standard_normal()) * np.exp(
        1j * np.deg2rad(noise.calibration_phase_deg) * rng.standard_normal()
    )
    return _Errors(complex(gain), noise.magnitude_rel, float(np.deg2rad(noise.phase_deg)))


def simulate(
    truth: Truth,
    test: CamTest | ShakerTest,
    sensors: Sequence[str] | None = None,
    *,
    rng: np.random.Generator | int | None = None,
    noise: Noise = DEFAULT_NOISE,
    force: bool = True,
    metadata: dict[str, str] | None = None,
    source: str | None = None,
) -> SteppedSine:
    """Simulate one stepped-sine recording of ``truth`` on a rig.

    Parameters
    ----------
    truth : Truth
    test : CamTest or ShakerTest
    sensors : sequence of str, optional
        Sensors to record (default: all of ``truth.damper``).
    rng : Generator or int, optional
        Random source (seed) of the measurement errors.
    noise : Noise
    force : bool
        Record the clamp force too.
    metadata : dict, optional
        Extra ``key: value`` comments for the file.
    source : str, optional
        File name the recording reports as its source (its label in fits).

    Returns
    -------
    SteppedSine
        Amplitudes and phases of the fundamentals as the acquisition would report them.
    """
    rng = np.random.default_rng(rng)
    names = list(truth.damper.sensor_names if sensors is None else sensors)
    f = _frequencies(test)
    a0 = base_excitation(test, f)
    acc, f_unit = _response(truth, f, a0)
    reference = _channel_errors(noise, rng)
    measured_a0 = np.abs(reference.apply(a0.astype(complex), rng))  # the reference defines phase 0
    channels = {name: _channel_errors(noise, rng).apply(acc[name] * a0, rng) for name in names}
    force_values = _channel_errors(noise, rng).apply(f_unit * a0, rng) if force else None
    eccentricity = test.eccentricity_mm if isinstance(test, CamTest) else None
    return SteppedSine(
        frequency_hz=f,
        base_acc_amp_m_s2=measured_a0,
        channels=channels,
        force=force_values,
        test="cam" if isinstance(test, CamTest) else "shaker",
        eccentricity_mm=eccentricity,
        metadata=dict(metadata or {}),
        source=source,
    )


def simulate_campaign(
    truth: Truth,
    tests: Sequence[CamTest | ShakerTest],
    sensors: Sequence[str] | None = None,
    *,
    rng: np.random.Generator | int | None = None,
    noise: Noise = DEFAULT_NOISE,
    force: bool = True,
) -> list[SteppedSine]:
    """:func:`simulate` for each test in turn, drawing errors from one random stream."""
    rng = np.random.default_rng(rng)
    return [simulate(truth, t, sensors, rng=rng, noise=noise, force=force) for t in tests]


def time_histories(
    rec: SteppedSine,
    *,
    rng: np.random.Generator | int | None = None,
    sample_rate_hz: float = 500.0,
    cycles: float = 12.0,
    distortion: tuple[float, ...] = (0.03, 0.01),
    snr_db: float = 40.0,
    settle_s: float = 0.0,
) -> list[StepRecord]:
    """Raw time histories of a stepped-sine recording, as the acquisition would sample them.

    Each step holds ``cycles`` periods of every signal: the recorded fundamental
    ``A cos(w t + phi)`` (phase 0 for the reference), harmonics 2, 3, ... of relative
    amplitudes ``distortion`` with random phases (the cam rig's profile errors), a slow
    drift and white noise at ``snr_db`` below the fundamental's RMS.

    Parameters
    ----------
    rec : SteppedSine
    rng : Generator or int, optional
    sample_rate_hz : float
        Sampling rate [Hz]; must exceed twice the highest harmonic.
    cycles : float
        Periods per step.
    distortion : tuple of float
        Relative amplitudes of harmonics 2, 3, ...
    snr_db : float
        Signal-to-noise ratio of every channel [dB].
    settle_s : float
        Start time of each step's record [s].

    Returns
    -------
    list of StepRecord
        In the sweep's order; reducing them gives back ``rec`` within the noise.
    """
    from ..recordings.timehistory import StepRecord

    rng = np.random.default_rng(rng)
    steps = []
    noise_rel = 10 ** (-snr_db / 20) / np.sqrt(2)  # noise std relative to the amplitude
    for k, f in enumerate(rec.frequency_hz):
        n = int(np.ceil(cycles * sample_rate_hz / f))
        t = settle_s + np.arange(n) / sample_rate_hz
        w = 2 * np.pi * f

        def signal(value: complex, t=t, w=w) -> np.ndarray:
            return _sampled(value, t, w, distortion, noise_rel, rng)

        steps.append(
            StepRecord(
                time_s=t,
                reference_m_s2=signal(complex(rec.base_acc_amp_m_s2[k])),
                channels={name: signal(v[k]) for name, v in rec.channels.items()},
                force_N=None if rec.force is None else signal(rec.force[k]),
                frequency_hz=float(f),
                label=f"step {k + 1}",
            )
        )
    return steps


def _sampled(
    value: complex,
    t: np.ndarray,
    w: float,
    distortion: tuple[float, ...],
    noise_rel: float,
    rng: np.random.Generator,
) -> np.ndarray:
    amp, phi = abs(value), np.angle(value)
    y = amp * np.cos(w * t + phi)
    for h, d in enumerate(distortion, start=2):
        y += d * amp * np.cos(h * w * t + rng.uniform(0, 2 * np.pi))
    y += 0.002 * amp * (t - t[0]) / (t[-1] - t[0])  # slow drift
    return y + noise_rel * amp * rng.standard_normal(t.size)
