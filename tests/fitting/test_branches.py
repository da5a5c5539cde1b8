"""Two stable states at one step: a hardening resonance's overhang, the data choose.

The case is the one that made the cubic pairs of the ladder suite fail (issue 10): a
cubic spring on the sample damper's large arm, swept up through the arm's second mode on
a shaker (constant velocity).  Swept up, the harmonic balance (and time integration
started from the previous step's state, checked once: 19.06 against 19.05 at 42.06 Hz)
stays on the upper branch one step past the point where a sweep down (time integration
from above: 6.30 against 6.38) is on the lower one.  Both are stable steady states.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sbcore.fitting.branches import early_jump_channels, jump_choice
from sbcore.fitting.linearised import freeze
from sbcore.fitting.nonlinear import population_nonlinear_response
from sbcore.fitting.problem import HarmonicBalance, NoiseModel, Problem, build_channels
from sbcore.fitting.spec import FitParameter, resolve_parameters
from sbcore.hbm.damper import CubicStiffness
from sbcore.modelfile import load_damper
from sbcore.parameters import with_parameters
from sbcore.recordings import SteppedSine

SAMPLES = Path(__file__).resolve().parents[2] / "sample_data"
K3 = 5.18e7  # N/m^3


def _model():
    d = load_damper(SAMPLES / "sample_damper.json")
    half = replace(d, arms=d.arms[:1], sensors=tuple(s for s in d.sensors
                                                     if s.arm == d.arms[0].name))
    return with_parameters(half, {"large.bending_stiffness_Nm2": 1.79,
                                  "large.eta_i_rad_s": 5.73})


def _steps() -> tuple[np.ndarray, np.ndarray]:
    f = np.geomspace(5.0, 80.0, 70)[46:58]  # 31-51 Hz: the second mode
    return f, 2 * np.pi * f * 0.1  # a shaker at 0.1 m/s


def _sweep(model, f, a0, reverse: bool) -> dict[str, np.ndarray]:
    rec = SteppedSine(frequency_hz=f, base_acc_amp_m_s2=a0,
                      channels={s.name: np.ones(f.size, complex) for s in model.sensors},
                      force=None, test="shaker")
    rows = np.arange(f.size)[::-1] if reverse else None
    ch, bad, _ = population_nonlinear_response(
        [model], [(CubicStiffness("large", K3),)], rec, rows)
    assert not bad.any()
    return {k: v[0] for k, v in ch.items()}


def _problem(model, f, a0, data: dict[str, np.ndarray], early: bool) -> Problem:
    rec = SteppedSine(frequency_hz=f, base_acc_amp_m_s2=a0,
                      channels={k: v * a0 for k, v in data.items() if k != "force"},
                      force=None, test="shaker")
    free = [FitParameter("large.cubic_k3_N_per_m3", 0.0, 2 * K3, value=K3),
            FitParameter("large.bending_stiffness_Nm2", 1.0, 3.0)]
    layout = resolve_parameters(model, free, ("shaker",))
    channels = build_channels(model, [rec], noise=NoiseModel(0.01, 0.5))
    return Problem(layout, (rec,), channels, "log", HarmonicBalance(early_jumps=early), False)


@pytest.fixture(scope="module")
def overhang():
    model = _model()
    f, a0 = _steps()
    up, down = _sweep(model, f, a0, False), _sweep(model, f, a0, True)
    differ = np.abs(up["acc1"] - down["acc1"]) > 1e-3 * np.abs(up["acc1"])
    return model, f, a0, up, down, np.flatnonzero(differ)


def test_swept_up_and_down_the_model_has_two_states_in_the_overhang(overhang):
    _, f, _, up, down, window = overhang
    assert window.size >= 1 and np.all(np.diff(window) == 1)  # one contiguous overhang
    j = window[0]
    assert 35 < f[j] < 48  # the second mode of the arm
    assert abs(up["acc1"][j]) > 2 * abs(down["acc1"][j])  # upper and lower branch


def test_a_reading_in_the_other_state_is_the_model_with_an_early_jump(overhang):
    """Data taken in the lower state from the overhang's first step on (the sweep left
    the upper branch early): the recorded sweep's state misses them by far more than
    the noise; with early jumps the model at its true parameters is the data exactly."""
    model, f, a0, up, down, window = overhang
    data = {k: np.where(np.isin(np.arange(f.size), window), down[k], v) for k, v in up.items()}
    x = np.array([K3, 1.79])
    sweep = _problem(model, f, a0, data, early=False).residuals(x[None]).values[0]
    early = _problem(model, f, a0, data, early=True).residuals(x[None]).values[0]
    assert np.sum(sweep**2) > 1e3
    assert np.sum(early**2) < 1e-12


def test_data_in_the_swept_state_are_evaluated_as_before(overhang):
    model, f, a0, up, _, _ = overhang
    x = np.array([[K3, 1.79], [0.6 * K3, 1.85]])  # the second member has no overhang here
    a = _problem(model, f, a0, up, early=False).residuals(x).values
    b = _problem(model, f, a0, up, early=True).residuals(x).values
    np.testing.assert_array_equal(a, b)


def test_the_screening_model_is_frozen_in_the_state_chosen(overhang):
    """The equivalent linearisation of an early-jump problem, at its frozen point, is
    the early-jump harmonic balance (the state the data chose), to Newton's tolerance."""
    model, f, a0, up, down, window = overhang
    data = {k: np.where(np.isin(np.arange(f.size), window), down[k], v) for k, v in up.items()}
    p = _problem(model, f, a0, data, early=True)
    x = np.array([K3, 1.79])
    q = replace(p, harmonic_balance=freeze(p, x))
    np.testing.assert_allclose(q.residuals(x[None]).values[0], p.residuals(x[None]).values[0],
                               atol=1e-4)


def test_one_jump_per_window_at_the_best_step():
    """Synthetic states: the choice is one switch per window, where the data fit best;
    a window without readings keeps the recorded sweep's state; agreeing states are never switched."""
    from sbcore.fitting.problem import ChannelData

    n = 8
    primary = {"a": np.ones((1, n), complex)}
    alternate = {"a": np.ones((1, n), complex)}
    alternate["a"][0, 2:6] = 2.0  # a window of four steps
    data = np.ones(n, complex)
    data[4:6] = 2.0  # the reading jumped at step 4
    ch = ChannelData(0, "a", np.arange(n), np.arange(n, dtype=float), data, 0.01, 0.01,
                     np.ones(n, bool))
    choice = jump_choice(primary, alternate, np.arange(n), [ch])
    assert list(np.flatnonzero(choice[0])) == [4, 5]
    outside = np.array([0, 1, 6, 7])  # no reading in the window: nothing to choose by
    blind = ChannelData(0, "a", outside, outside.astype(float), data[outside], 0.01, 0.01,
                        np.ones(4, bool))
    assert not jump_choice(primary, alternate, np.arange(n), [blind]).any()
    assert not jump_choice(primary, primary, np.arange(n), [ch]).any()


def test_early_jump_channels_count_what_did_not_converge(overhang):
    model, f, a0, up, _, _ = overhang
    p = _problem(model, f, a0, up, early=True)
    chans, bad, choice = early_jump_channels(p.layout, np.array([[K3, 1.79]]), p.recordings,
                                             p.rows_used, p.harmonic_balance, p.channels)
    assert bad.tolist() == [0] and not choice[0].any()
    np.testing.assert_allclose(chans[0]["acc1"][0], up["acc1"], rtol=1e-9)
