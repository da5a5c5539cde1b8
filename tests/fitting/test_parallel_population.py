"""A harmonic-balance population solved in worker processes equals the serial evaluation;
cancel is cooperative."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.fitting.nonlinear import EvaluationCancelled, population_nonlinear_response
from sbcore.hbm.damper import CubicStiffness, FrictionDamping

from .test_nonlinear_fit import _campaign, _start


def _population():
    recs = _campaign([FrictionDamping("large", 0.05)], eccentricities=(0.75,), f_stop=9.0)
    damper = _start()
    members = [(CubicStiffness("large", k3), FrictionDamping("large", fs))
               for k3, fs in ((-1e7, 0.02), (0.0, 0.1), (2e7, 0.05), (5e6, 0.2))]
    return [damper] * len(members), members, recs[0]


def test_parallel_population_equals_serial():
    dampers, members, rec = _population()
    serial, bad_s, n_s = population_nonlinear_response(dampers, members, rec, workers=1)
    par, bad_p, n_p = population_nonlinear_response(dampers, members, rec, workers=2)
    assert n_s == n_p == len(members)
    assert np.array_equal(bad_s, bad_p)
    for k in serial:
        assert np.allclose(serial[k], par[k], rtol=0, atol=0, equal_nan=True)


@pytest.mark.parametrize("workers", [1, 2])
def test_cancel_raises_before_any_sweep(workers):
    dampers, members, rec = _population()
    with pytest.raises(EvaluationCancelled):
        population_nonlinear_response(dampers, members, rec, workers=workers, cancel=lambda: True)


def test_recordings_dealt_to_workers_equal_the_evaluation_in_this_process():
    """Three recordings over two workers (whole recordings per worker, also for a single
    member) and one recording over two workers (members split) give what one process gives,
    bit for bit."""
    from sbcore.fitting import FitParameter, HarmonicBalance, make_problem

    recs = _campaign([FrictionDamping("large", 0.05)], eccentricities=(0.25, 0.75, 1.5),
                     f_stop=9.0)
    free = [FitParameter("large.bending_stiffness_Nm2"),
            FitParameter("large.cubic_k3_N_per_m3", -2e7, 2e7),
            FitParameter("large.friction_slip_force_N", 0.0, 0.3)]
    X = None
    for subset in (recs, recs[:1]):
        one = make_problem(_start(), subset, free, model=HarmonicBalance(workers=1))
        two = make_problem(_start(), subset, free, model=HarmonicBalance(workers=2))
        if X is None:
            X = one.layout.to_physical(np.random.default_rng(4).uniform(0, 1, (5, 3)))
        for members in (X, X[:1]):  # a population; one member (the polish) at 3 recordings
            a, b = one.evaluate(members), two.evaluate(members)
            assert np.array_equal(a.nonconverged, b.nonconverged)
            for ca, cb in zip(a.channels, b.channels, strict=True):
                for k in ca:
                    assert np.array_equal(ca[k], cb[k], equal_nan=True)


def test_cancel_while_workers_run_leaves_the_pool_usable():
    dampers, members, rec = _population()
    population_nonlinear_response(dampers, members, rec, workers=2)  # the pool is warm
    # a population that keeps two warm workers busy for about 1.3 s (quiet machine), 26
    # poll intervals: the small one above ends in 20 ms, before the first poll
    long_rec = _campaign([FrictionDamping("large", 0.05)], eccentricities=(0.75,),
                         f_stop=40.0)[0]
    long_members = [(CubicStiffness("large", k3), FrictionDamping("large", fs))
                    for k3 in (-1e7, 0.0, 2e7, 5e6) for fs in (0.02, 0.1, 0.05, 0.2)]
    polls = []

    def cancel() -> bool:
        polls.append(1)
        return len(polls) >= 2  # the first poll passes, the next one (workers busy) cancels

    with pytest.raises(EvaluationCancelled):
        population_nonlinear_response([_start()] * len(long_members), long_members, long_rec,
                                      harmonics=3, workers=2, cancel=cancel)
    serial = population_nonlinear_response(dampers, members, rec, workers=1)[0]
    again = population_nonlinear_response(dampers, members, rec, workers=2)[0]
    for k in serial:
        assert np.array_equal(serial[k], again[k], equal_nan=True)


def test_cancel_while_this_process_solves_its_own_share():
    """Three recordings on two workers: this process solves one share itself and polls
    cancel before each of its frequencies; cancelled there, the evaluation stops and the
    pool stays usable (the next evaluation equals the serial one)."""
    from sbcore.fitting import FitParameter, HarmonicBalance, make_problem

    recs = _campaign([FrictionDamping("large", 0.05)], eccentricities=(0.25, 0.75, 1.5),
                     f_stop=9.0)
    free = [FitParameter("large.bending_stiffness_Nm2"),
            FitParameter("large.friction_slip_force_N", 0.0, 0.3)]
    two = make_problem(_start(), recs, free, model=HarmonicBalance(workers=2))
    one = make_problem(_start(), recs, free, model=HarmonicBalance(workers=1))
    X = two.layout.to_physical(np.random.default_rng(5).uniform(0, 1, (3, 2)))
    polls = []

    def cancel() -> bool:
        polls.append(1)
        return len(polls) >= 3  # the check before sending passes, then its own steps

    with pytest.raises(EvaluationCancelled):
        two.evaluate(X, cancel)
    assert 3 <= len(polls) < sum(r.frequency_hz.size for r in recs)
    a, b = one.evaluate(X), two.evaluate(X)
    for ca, cb in zip(a.channels, b.channels, strict=True):
        for k in ca:
            assert np.array_equal(ca[k], cb[k], equal_nan=True)


def test_library_default_is_this_process_and_commands_restore_it():
    from sbcore.fitting.nonlinear import population_workers, using_population_workers

    assert population_workers() == 1
    with using_population_workers(3):
        assert population_workers() == 3
    assert population_workers() == 1
