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
