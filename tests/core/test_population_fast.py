"""The fast population path of sbcore.response: same results as building the dampers."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.model import (
    Arm,
    Cable,
    Clamp,
    ConstantDamping,
    Damper,
    InverseFrequencyDamping,
    Sensor,
    Weight,
)
from sbcore.parameters import with_parameters
from sbcore.response import fast_parameter_names, population_response, population_response_for

F = np.linspace(4.0, 40.0, 37)


def _damper(pitching: bool, law=None) -> Damper:
    law = InverseFrequencyDamping(6.0) if law is None else law
    large = Arm("large", "right", Cable(0.095, 1.9, 0.42, 6, law), Weight(0.8, 0.02, 0.0035))
    small = Arm("small", "left", Cable(0.07, 2.6, 0.42, 5, ConstantDamping(0.05)),
                Weight(0.55, 0.016, 0.0016))
    clamp = Clamp(0.35, 800.0 if pitching else None, 2e-4)
    return Damper("d", clamp, (large, small),
                  (Sensor("acc1", "large", 0.095, 0.01), Sensor("acc2", "small", 0.05)))


def _slow(d: Damper, names, V):
    return population_response([with_parameters(d, dict(zip(names, row, strict=True))) for row in V], F)


@pytest.mark.parametrize("pitching", [False, True])
def test_fast_path_equals_built_dampers(pitching):
    d = _damper(pitching)
    names = list(fast_parameter_names(d))
    rng = np.random.default_rng(3)
    base = np.array([1.9, 6.0, 2.6, 0.05, 0.35] + ([800.0, 2e-4] if pitching else []))
    V = base * rng.uniform(0.5, 2.0, (7, len(names)))
    fast, slow = population_response_for(d, names, V, F), _slow(d, names, V)
    for k in slow.acceleration:
        np.testing.assert_allclose(fast.acceleration[k], slow.acceleration[k], rtol=1e-13)
    np.testing.assert_allclose(fast.force, slow.force, rtol=1e-13)
    np.testing.assert_allclose(fast.clamp_rotation, slow.clamp_rotation, rtol=1e-13, atol=1e-300)


def test_subset_of_names_and_constant_law():
    d = _damper(False, ConstantDamping(0.08))
    names = ["small.bending_stiffness_Nm2", "large.eta"]
    V = np.array([[2.0, 0.05], [3.0, 0.2], [1.5, 0.01]])
    fast, slow = population_response_for(d, names, V, F), _slow(d, names, V)
    np.testing.assert_array_equal(fast.acceleration["acc1"], slow.acceleration["acc1"])
    np.testing.assert_array_equal(fast.force, slow.force)
    # a member differs from another: the values are really used
    assert not np.allclose(fast.force[0], fast.force[1])


def test_other_names_fall_back():
    d = _damper(False)
    names = ["large.mass_kg", "large.bending_stiffness_Nm2"]
    V = np.array([[0.8, 1.9], [1.0, 2.2]])
    fast, slow = population_response_for(d, names, V, F), _slow(d, names, V)
    np.testing.assert_array_equal(fast.acceleration["acc2"], slow.acceleration["acc2"])


def test_bad_shape():
    d = _damper(False)
    with pytest.raises(ValueError):
        population_response_for(d, ["large.bending_stiffness_Nm2"], np.ones((3, 2)), F)
