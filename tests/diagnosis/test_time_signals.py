"""The sixth holdout's acquisition: readings made from sampled time signals.

With every error switched off, the sine fits must return the exact response; each error
switched on alone must act as the physics of a data acquisition says it does.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from . import ladder_suite as L
from .exact_beam import exact_response
from .ladder_holdout6 import Acquisition, GainDrift, broad, cam6, shaker6, simulate

CLEAN = Acquisition(bits=32, floor_of_range=0.0, hum_of_range=0.0, crosstalk=0.0,
                    clock_error=0.0, harmonic=0.0, calibration=0.0, eccentricity_bias=0.0,
                    eccentricity_spread=0.0)
SENSORS = ("west_wt", "east_wt", "west_cab")


def _relative_errors(acq: Acquisition, rig: L.Rig, drift=()) -> dict[str, np.ndarray]:
    d = broad()
    rec = simulate(L.LadderTruth(d), rig, acq, (), drift, np.random.default_rng(5), SENSORS)
    acc, force = exact_response(d, rec.frequency_hz * (1 + acq.clock_error))
    out = {n: rec.channels[n] / (acc[n] * rec.base_acc_amp_m_s2) - 1 for n in SENSORS}
    if rec.force is not None:
        out["force"] = rec.force / (force * rec.base_acc_amp_m_s2) - 1
    return out


@pytest.mark.parametrize("rig", [cam6(1.0), shaker6(60)], ids=["cam", "shaker"])
def test_without_errors_the_readings_are_the_exact_response(rig):
    for n, e in _relative_errors(CLEAN, rig).items():
        assert np.max(np.abs(e)) < 1e-6, n


def test_a_second_harmonic_of_the_excitation_leaks_little_into_the_sine_fit():
    e = _relative_errors(replace(CLEAN, harmonic=0.03), shaker6(60))
    worst = max(float(np.max(np.abs(v))) for v in e.values())
    assert 1e-6 < worst < 0.05  # records of whole-ish cycles: a small, nonzero leak


def test_additive_noise_makes_small_readings_the_least_accurate():
    e = _relative_errors(replace(CLEAN, floor_of_range=3e-3), cam6(1.0))["west_wt"]
    acc, _ = exact_response(broad(), cam6(1.0).frequencies())
    small = np.abs(acc["west_wt"]) < np.quantile(np.abs(acc["west_wt"]), 0.2)
    assert np.median(np.abs(e[small])) > 3 * np.median(np.abs(e[~small]))


def test_a_gain_drift_grows_over_the_recording():
    e = _relative_errors(CLEAN, cam6(1.0), (GainDrift("east_wt", 0.05),))
    assert abs(e["east_wt"][0]) < 1e-6 and e["east_wt"][-1] == pytest.approx(0.05, rel=1e-4)
    assert np.max(np.abs(e["west_wt"])) < 1e-6


def test_a_biased_eccentricity_scales_only_what_the_rig_states():
    """The readings are relative to the measured reference: a wrong stated eccentricity
    does not change them for a linear damper (it changes the level a nonlinear one sees)."""
    e = _relative_errors(replace(CLEAN, eccentricity_bias=0.05), cam6(1.0))
    assert max(float(np.max(np.abs(v))) for v in e.values()) < 1e-6
