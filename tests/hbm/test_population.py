"""Side-by-side population sweeps (:mod:`sbcore.hbm.population`) equal member-by-member sweeps.

The reference is :func:`sbcore.hbm.damper.nonlinear_frequency_response` called once per
member.  The batched solver follows each member's own Newton iteration and sweep rule, so the
results must agree bit for bit -- including the steps where Newton fails (NaN in a fit) and
the steps retried from the linear response -- for the describing function with cubic springs
and exact Coulomb friction (condensed form), for strand friction by AFT with several
harmonics (full form), and for a population mixing structures.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sbcore.hbm.damper import (
    CubicStiffness,
    FrictionDamping,
    StrandFriction,
    nonlinear_frequency_response,
    nonlinear_frequency_responses,
)
from sbcore.hbm.population import SweepCancelled
from sbcore.modelfile import load_damper
from sbcore.parameters import with_parameters
from sbcore.recordings import load_recording

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


def _members(n: int, seed: int = 0):
    base = load_damper(SAMPLE / "sample_half_model.json")
    rng = np.random.default_rng(seed)
    dampers = [with_parameters(base, {"large.bending_stiffness_Nm2": float(rng.uniform(1.2, 3.0)),
                                      "large.eta_i_rad_s": float(rng.uniform(1.0, 10.0))})
               for _ in range(n)]
    elements = [(CubicStiffness("large", float(rng.uniform(-3e8, 3e8))),
                 FrictionDamping("large", float(rng.uniform(0.01, 0.5)))) for _ in range(n)]
    return base, dampers, elements


def _assert_identical(got, ref):
    assert len(got) == len(ref)
    for g, r in zip(got, ref, strict=True):
        assert np.array_equal(g.converged, r.converged)
        assert np.array_equal(g.residual, r.residual)
        assert np.array_equal(g.force, r.force, equal_nan=True)
        for k in r.acceleration:
            assert np.array_equal(g.acceleration[k], r.acceleration[k], equal_nan=True)


def test_cubic_and_exact_coulomb_population_is_bit_identical():
    _, dampers, elements = _members(16)
    rec = load_recording(SAMPLE / "cam_1p5mm.csv")
    f, a0 = rec.frequency_hz, rec.base_acc_amp_m_s2
    ref = [nonlinear_frequency_response(d, f, a0, e, tol=1e-8, max_iter=30)
           for d, e in zip(dampers, elements, strict=True)]
    got = nonlinear_frequency_responses(dampers, f, a0, elements, tol=1e-8, max_iter=30)
    _assert_identical(got, ref)
    # the case is not trivial: some steps fail and some converge only after many iterations
    assert sum(int((~r.converged).sum()) for r in ref) > 0
    assert sum(int(r.converged.sum()) for r in ref) > 0.9 * 16 * f.size


def test_strand_friction_by_aft_is_bit_identical():
    base = load_damper(SAMPLE / "sample_half_model.json")
    rec = load_recording(SAMPLE / "cam_1p5mm.csv")
    rows = np.arange(10, 30, 4)
    f, a0 = rec.frequency_hz[rows], rec.base_acc_amp_m_s2[rows]
    dampers = [with_parameters(base, {"large.bending_stiffness_Nm2": ei}) for ei in (1.8, 2.1, 2.4)]
    elements = [(StrandFriction("large", alpha, (0.1, 0.3)),) for alpha in (0.1, 0.25, 0.4)]
    ref = [nonlinear_frequency_response(d, f, a0, e, 3, tol=1e-8, max_iter=30)
           for d, e in zip(dampers, elements, strict=True)]
    got = nonlinear_frequency_responses(dampers, f, a0, elements, 3, tol=1e-8, max_iter=30)
    _assert_identical(got, ref)
    assert all(r.converged.all() for r in ref)


def test_mixed_structures_are_grouped_and_kept_in_order():
    base, dampers, elements = _members(4, seed=2)
    rec = load_recording(SAMPLE / "cam_0p5mm.csv")
    f, a0 = rec.frequency_hz[::3], rec.base_acc_amp_m_s2[::3]
    elements = [elements[0], (elements[1][0],), (), (elements[3][1],)]  # 3 structures + linear
    ref = [nonlinear_frequency_response(d, f, a0, e, tol=1e-8, max_iter=30)
           for d, e in zip(dampers, elements, strict=True)]
    got = nonlinear_frequency_responses(dampers, f, a0, elements, tol=1e-8, max_iter=30)
    _assert_identical(got, ref)


def test_cancel_is_polled_at_every_frequency():
    _, dampers, elements = _members(3)
    rec = load_recording(SAMPLE / "cam_1p5mm.csv")
    polls = []

    def cancel() -> bool:
        polls.append(1)
        return len(polls) > 5

    with pytest.raises(SweepCancelled):
        nonlinear_frequency_responses(dampers, rec.frequency_hz, rec.base_acc_amp_m_s2,
                                      elements, cancel=cancel)
    assert len(polls) == 6  # five frequencies solved, the sixth not started


def test_exact_coulomb_by_aft_agrees_to_round_off():
    """At H > 1 the batch marches all members' contacts by the prefix scan where a member
    alone is marched sample by sample (equal to round-off, :func:`sbcore.hbm.aft.jenkins_forces`)."""
    _, dampers, elements = _members(6)
    rec = load_recording(SAMPLE / "cam_1p5mm.csv")
    f, a0 = rec.frequency_hz[::3], rec.base_acc_amp_m_s2[::3]
    ref = [nonlinear_frequency_response(d, f, a0, e, 3, tol=1e-8, max_iter=30)
           for d, e in zip(dampers, elements, strict=True)]
    got = nonlinear_frequency_responses(dampers, f, a0, elements, 3, tol=1e-8, max_iter=30)
    for g, r in zip(got, ref, strict=True):
        assert np.array_equal(g.converged, r.converged) and r.converged.all()
        for k in r.acceleration:
            np.testing.assert_allclose(g.acceleration[k], r.acceleration[k], rtol=1e-10)


def test_problems_with_contact_harmonics_are_refused():
    """The batch mirrors the residual of the harmonics asked for only; a problem that also
    solves contact harmonics above H is refused, not solved wrongly."""
    from sbcore.hbm.damper import damper_system
    from sbcore.hbm.population import solve_sweeps
    from sbcore.hbm.residual import HarmonicProblem

    _, dampers, elements = _members(2)
    problems = [HarmonicProblem(damper_system(d, e)[0], 1, contact_harmonics=7)
                for d, e in zip(dampers, elements, strict=True)]
    assert problems[0].solver_harmonics > 1
    with pytest.raises(ValueError, match="contact_harmonics"):
        solve_sweeps(problems, np.array([40.0]), np.array([1.0]), tol=1e-8, max_iter=30)
