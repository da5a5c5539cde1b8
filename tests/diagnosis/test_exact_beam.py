"""The exact continuous-beam simulator of the fourth holdout against the finite elements.

Two independent formulations (absolute displacements and exact beam stretches here,
relative displacements and Hermite elements in :mod:`sbcore.fe` and the ladder suite's
direct solve) must agree, and the elements must converge to the exact beam at the rate
of cubic Hermite elements, h^4.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sbcore.model import Damper
from sbcore.parameters import with_parameters

from . import ladder_suite as L
from .exact_beam import beam_dynamic_stiffness, exact_response
from .qa_suite import long_left, short_right, soft_pair, stiff_pair

F = np.geomspace(5.0, 100.0, 200)


def _refined(d: Damper, elements: int) -> Damper:
    return replace(d, arms=tuple(replace(a, cable=replace(a.cable, elements=elements))
                                 for a in d.arms))


def _misfit(d: Damper, elements: int, extras=()) -> float:
    acc, force = exact_response(d, F, extras)
    a, fo = L._linear_response(L.LadderTruth(_refined(d, elements), extras=tuple(extras)), F)
    rel = [np.max(np.abs(a[k] - acc[k]) / np.abs(acc[k])) for k in acc]
    return float(max(*rel, np.max(np.abs(fo - force) / np.abs(force))))


def test_static_limit_of_the_dynamic_stiffness_is_the_element_stiffness():
    from sbcore.fe import beam_stiffness
    D = beam_dynamic_stiffness(0.1, np.array([3.0 + 0j]), 0.4, np.array([1e-3]))[0]
    np.testing.assert_allclose(D.real, 3.0 * beam_stiffness(0.1), rtol=1e-6, atol=1e-6)


def test_rigid_damper_moves_with_the_base():
    d = stiff_pair()
    acc, force = exact_response(d, np.array([0.05]))
    for v in acc.values():
        assert abs(v[0] - 1) < 1e-5
    assert abs(force[0] - d.total_mass_kg) < 1e-4 * d.total_mass_kg


@pytest.mark.parametrize("make", [stiff_pair, long_left, short_right])
def test_elements_converge_to_the_exact_beam_at_rate_h4(make):
    d = make()
    n = np.array([4, 8, 16])
    err = np.array([_misfit(d, int(k)) for k in n])
    rate = -np.polyfit(np.log(n), np.log(err), 1)[0]
    assert err[1] < 2e-4
    assert 3.3 < rate < 5.5  # cubic Hermite elements: h^4


@pytest.mark.parametrize("extra", [L.BaseRocking(0.8), L.AirDamping("heavy", 1.5)])
def test_physics_outside_the_catalogue_agrees(extra):
    assert _misfit(stiff_pair(), 32, (extra,)) < 1e-6


def test_pitching_clamp_sensor_mass_and_a_resonant_part_agree():
    d = with_parameters(soft_pair(), {"b1.mass_kg": 0.02,
                                      "clamp.rotational_stiffness_Nm_per_rad": 700.0})
    # both sit inside an element of the mesh: slower convergence, still small
    assert _misfit(d, 32, (L.ResonantPart("big", 0.05, 0.03, 28.0),)) < 1e-5
    assert _misfit(d, 8) > 10 * _misfit(d, 64)
