"""Models and seeded recordings of the fitting tests (recordings by :mod:`sbcore.testing`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sbcore.model import Arm, Cable, Clamp, Damper, InverseFrequencyDamping, Sensor, Weight
from sbcore.recordings import SteppedSine
from sbcore.testing import CamTest, Noise, ShakerTest, Truth, simulate

CAM_FREQS_HZ = np.arange(5.0, 17.0 + 1e-9, 0.25)  # the paper's 49 steps
ECCENTRICITIES_MM = (0.25, 0.5, 0.75, 1.25, 1.5)


def half_model(ei: float = 1.9, eta_i: float = 6.0, elements: int = 6) -> Damper:
    """The paper's half model (large arm, sensors at mid-cable and cable end)."""
    cable = Cable(0.095, ei, 0.42, elements, InverseFrequencyDamping(eta_i))
    arm = Arm("large", "right", cable, Weight(0.8, 0.02, 0.0035))
    return Damper("half", Clamp(0.35), (arm,),
                  (Sensor("acc1", "large", 0.0475), Sensor("acc2", "large", 0.095)))


def two_arm_model(ei=(1.9, 2.6), eta_i=(6.0, 8.0), elements: int = 6) -> Damper:
    """An asymmetric two-arm damper with a sensor at each cable end."""
    large = Arm("large", "right", Cable(0.095, ei[0], 0.42, elements,
                                        InverseFrequencyDamping(eta_i[0])),
                Weight(0.8, 0.02, 0.0035))
    small = Arm("small", "left", Cable(0.07, ei[1], 0.42, elements,
                                       InverseFrequencyDamping(eta_i[1])),
                Weight(0.55, 0.016, 0.0016))
    return Damper("two-arm", Clamp(0.35), (large, small),
                  (Sensor("acc1", "large", 0.095), Sensor("acc2", "small", 0.07)))


def synthetic_recording(
    damper: Damper,
    rng: np.random.Generator,
    *,
    freqs_hz: Sequence[float] = CAM_FREQS_HZ,
    eccentricity_mm: float | None = 0.5,
    magnitude_noise: float = 0.02,
    phase_noise_deg: float = 1.0,
    force: bool = False,
    source: str | None = None,
) -> SteppedSine:
    """A noisy recording of ``damper`` by :func:`sbcore.testing.simulate`: cam (constant
    displacement) or shaker test (clamp velocity held at 0.1 m/s), no calibration error."""
    f = tuple(float(v) for v in freqs_hz)
    test = CamTest(eccentricity_mm, frequencies_hz=f) if eccentricity_mm is not None else \
        ShakerTest(frequencies_hz=f, clamp_velocity_m_s=0.1, ripple=False)
    noise = Noise(magnitude_noise, phase_noise_deg, 0.0, 0.0)
    return simulate(Truth(damper), test, rng=rng, noise=noise, force=force, source=source)


def cam_campaign(damper: Damper, seed: int, **kwargs) -> list[SteppedSine]:
    """One recording per paper eccentricity."""
    rng = np.random.default_rng(seed)
    return [synthetic_recording(damper, rng, eccentricity_mm=e,
                                source=f"cam_{str(e).replace('.', 'p')}mm.csv", **kwargs)
            for e in ECCENTRICITIES_MM]
