"""The seventh holdout's meter: auto-ranged, multiplexed, true-RMS readings.

With every error switched off, the readings must be the exact response; each error
switched on alone must act as the instrument's physics says it does.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from . import ladder_suite as L
from .exact_beam import exact_response
from .ladder_holdout7 import Meter, cam7, heavy, range_of, shaker7, simulate

CLEAN = Meter(slots=10**9, bits=40, range_calibration=0.0, calibration=0.0,
              white_of_range=0.0, pink_of_range=0.0, compression=0.0, jitter=0.0,
              harmonic=0.0, table_mode_hz=1e12, eccentricity_bias=0.0,
              eccentricity_spread=0.0)
SENSORS = ("n_wt", "s_wt", "n_cab")


def _relative_errors(meter: Meter, rig: L.Rig, seed: int = 5) -> dict[str, np.ndarray]:
    d = heavy()
    rec = simulate(L.LadderTruth(d), rig, meter, (), np.random.default_rng(seed), SENSORS)
    acc, force = exact_response(d, rec.frequency_hz)
    out = {n: rec.channels[n] / (acc[n] * rec.base_acc_amp_m_s2) - 1 for n in SENSORS}
    if rec.force is not None:
        out["force"] = rec.force / (force * rec.base_acc_amp_m_s2) - 1
    return out


def test_the_ranges_are_the_1_2_5_series():
    assert range_of(0.9, 1.2) == 2.0 and range_of(1.7, 1.2) == 5.0
    assert range_of(4.5, 1.2) == 10.0 and range_of(0.0012, 1.0) == pytest.approx(0.002)


@pytest.mark.parametrize("rig", [cam7(1.0), shaker7(60)], ids=["cam", "shaker"])
def test_without_errors_the_readings_are_the_exact_response(rig):
    for n, e in _relative_errors(CLEAN, rig).items():
        assert np.max(np.abs(e)) < 1e-3, n


def test_the_multiplexed_adc_shifts_each_channel_by_its_slots():
    """Channel ``k`` is sampled ``k`` slots after the reference: its samples are of a
    later time, so it reads a phase lead growing with frequency."""
    m = replace(CLEAN, slots=6)
    rig = shaker7(60)
    e = _relative_errors(m, rig)
    f = rig.frequencies()
    slot = 1.0 / (6 * m.sample_rate_hz)
    for k, n in enumerate(("n_wt", "s_wt", "n_cab", "force"), start=1):
        lead = np.angle(1 + e[n])
        np.testing.assert_allclose(lead, 2 * np.pi * f * k * slot, atol=2e-4)


def test_each_range_has_its_own_gain():
    """The gain error is constant while the channel and the reference stay on their
    ranges and jumps where either switches: steps, not a slope."""
    m = replace(CLEAN, range_calibration=0.01)
    rig = cam7(1.0)
    f = rig.frequencies()
    e = _relative_errors(m, rig)["n_wt"].real
    acc, _ = exact_response(heavy(), f)
    a0 = rig.base_acceleration(f)
    own = np.array([range_of(p, m.headroom) for p in np.abs(acc["n_wt"]) * a0])
    ref = np.array([range_of(p, m.headroom) for p in a0])
    segment = np.concatenate([[0], np.cumsum((np.diff(own) != 0) | (np.diff(ref) != 0))])
    assert segment[-1] >= 3
    for s in set(segment):
        assert np.ptp(e[segment == s]) < 1e-3
    assert np.max(np.abs(np.diff(e))) > 3e-3


def _low_to_high(meter: Meter) -> float:
    rig = shaker7(120)
    e = np.concatenate([np.abs(_relative_errors(meter, rig, seed=s)["n_wt"])
                        for s in range(3)])
    f = np.tile(rig.frequencies(), 3)
    return float(np.median(e[f < 8]) / np.median(e[f > 40]))


def test_pink_noise_is_worst_at_the_low_frequencies():
    """Against white noise of the same std: the pink noise's error falls with
    frequency."""
    pink = _low_to_high(replace(CLEAN, pink_of_range=2e-2))
    white = _low_to_high(replace(CLEAN, white_of_range=2e-2))
    assert pink > 1.5 * white


def test_compression_changes_the_readings_by_at_most_its_size():
    e = _relative_errors(replace(CLEAN, compression=0.01), cam7(1.0))
    for v in e.values():
        assert -0.02 < np.min(v.real) and np.max(np.abs(v)) < 0.02
        assert np.max(np.abs(v)) > 1e-4  # the readings change (channel and reference)


def test_true_rms_reads_the_excitation_harmonic_as_signal():
    """The magnitude of a true-RMS reading includes the response to the second
    harmonic; the phase, a lock-in's over whole periods, does not."""
    e = _relative_errors(replace(CLEAN, harmonic=0.01), cam7(1.0))
    assert max(float(np.max(np.abs(v))) for v in e.values()) > 1e-3
    assert max(float(np.max(np.abs(np.abs(1 + v) - 1))) for v in e.values()) > 1e-2
    assert max(float(np.max(np.abs(np.angle(1 + v)))) for v in e.values()) < 1e-3


@pytest.mark.parametrize("name, effects", [
    ("h7_triple_law+mass+clamp_heavy", ("clamp_compliance", "damping_law", "sensor_mass")),
    ("h7_null_tiny_rough", ()),
])
def test_the_meters_errors_are_not_read_as_physics(name, effects):
    """Two campaigns of the seventh holdout (regression campaigns since its one held-out
    run, where both were right): the triple is named effect for effect, the rough
    meter's null is ``none``."""
    from sbcore.diagnosis import diagnose

    from .ladder_holdout7 import CASES

    case = next(c for c in CASES if c.name == name)
    d = diagnose(case.model, case.recordings(), seed=1)
    assert tuple(sorted(d.effects)) == effects
    assert d.verdict == ("none" if not effects else d.steps[0].effect)
    if effects:
        assert d.final_error < 0.05 < d.baseline_error
