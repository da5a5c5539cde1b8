"""The screening model of a problem: harmonic balance linearised at frozen amplitudes."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sbcore.fitting.linearised import EquivalentLinear, freeze
from sbcore.fitting.problem import HarmonicBalance, NoiseModel, Problem, build_channels
from sbcore.fitting.spec import FitParameter, resolve_parameters
from sbcore.modelfile import load_damper
from sbcore.recordings import load_recording

SAMPLES = Path(__file__).resolve().parents[2] / "sample_data"


def _problem() -> Problem:
    d = load_damper(SAMPLES / "sample_damper.json")
    recs = [load_recording(SAMPLES / n) for n in ("cam_0p25mm.csv", "cam_1p5mm.csv")]
    free = [FitParameter("large.strand_slip_fraction", 0.02, 0.95, value=0.45),
            FitParameter("large.strand_slip_curvature_per_m", 1e-3, 3.0, value=0.2),
            FitParameter("small.strand_slip_fraction", tied_to="large.strand_slip_fraction"),
            FitParameter("small.strand_slip_curvature_per_m",
                         tied_to="large.strand_slip_curvature_per_m"),
            FitParameter("acc2.mass_kg", 1e-3, 0.3, value=0.01),
            FitParameter("large.bending_stiffness_Nm2", 1.0, 4.0)]
    layout = resolve_parameters(d, free, ("a", "b"))
    channels = build_channels(d, recs, noise=NoiseModel(0.02, 1.0))
    return Problem(layout, tuple(recs), channels, "log",
                   HarmonicBalance(strand_spread=(0.5, 1.0, 2.0)), True)


def test_at_the_frozen_point_the_screening_model_is_the_harmonic_balance():
    p = _problem()
    x = p.layout.to_physical(p.layout.start())
    screen = freeze(p, x)
    assert isinstance(screen, EquivalentLinear)
    q = replace(p, harmonic_balance=screen)
    assert q.model_name == "equivalent_linear"
    r_hb = p.residuals(x[None]).values[0]
    r_eq = q.residuals(x[None]).values[0]
    # weighted residuals (noise 2 %, 1 deg): the difference is the Newton tolerance
    np.testing.assert_allclose(r_eq, r_hb, atol=1e-4)


def test_near_the_frozen_point_it_ranks_like_the_harmonic_balance():
    """Parameter vectors 3 % around the frozen point: the screening chi-squares are
    within 10 % of the harmonic balance's and order the members alike."""
    p = _problem()
    x = p.layout.to_physical(p.layout.start())
    q = replace(p, harmonic_balance=freeze(p, x))
    rng = np.random.default_rng(4)
    X = x * (1 + 0.03 * rng.standard_normal((5, x.size)))
    hb = np.sum(p.residuals(X).values ** 2, axis=1)
    eq = np.sum(q.residuals(X).values ** 2, axis=1)
    np.testing.assert_allclose(eq, hb, rtol=0.1)
    assert list(np.argsort(eq)) == list(np.argsort(hb))


def test_a_member_with_other_nonlinear_elements_has_no_value():
    p = _problem()
    x = p.layout.to_physical(p.layout.start())
    q = replace(p, harmonic_balance=freeze(p, x))
    other = replace(q, layout=resolve_parameters(
        p.layout.damper, [FitParameter("acc2.mass_kg", 1e-3, 0.3)], ("a", "b")))
    r = other.residuals(np.array([[0.01]]))
    assert r.nonconverged[0] > 0


def test_freeze_needs_a_harmonic_balance_problem():
    p = _problem()
    with pytest.raises(ValueError, match="harmonic-balance"):
        freeze(replace(p, harmonic_balance=None, layout=resolve_parameters(
            p.layout.damper, [FitParameter("acc2.mass_kg", 1e-3, 0.3)], ("a", "b"))),
            np.array([0.01]))


def test_a_screening_population_on_two_workers_equals_it_in_this_process():
    """The distinct members are shared out to the worker pool (this process solves the
    first share): bit-identical residuals, members in their order; cancel stops it."""
    from sbcore.fitting.linearised import PARALLEL_MEMBERS, frozen_responses
    from sbcore.fitting.nonlinear import EvaluationCancelled, using_population_workers

    p = _problem()
    x = p.layout.to_physical(p.layout.start())
    q = replace(p, harmonic_balance=freeze(p, x))
    rng = np.random.default_rng(5)
    X = x * (1 + 0.03 * rng.standard_normal((PARALLEL_MEMBERS + 3, x.size)))
    X[2] = X[0]  # a repeated member is solved once and appears twice
    here = q.residuals(X).values
    with using_population_workers(2):
        there = q.residuals(X).values
    np.testing.assert_array_equal(there, here)
    assert np.array_equal(here[2], here[0]) and not np.array_equal(here[1], here[0])
    d = q.layout.damper_for(x, 0)
    with pytest.raises(EvaluationCancelled):
        frozen_responses([d] * PARALLEL_MEMBERS, np.ones(1), np.ones((1, 0)),
                         cancel=lambda: True, workers=2)
