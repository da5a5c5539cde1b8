"""Nonlinear elements carried by the model: file round trip, validation, prediction."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from sbcore.errors import ModelError
from sbcore.hbm.damper import nonlinear_frequency_response
from sbcore.model import half_model
from sbcore.modelfile import damper_to_dict, load_damper, save_damper
from sbcore.nonlinear import CubicStiffness, FrictionDamping, StrandFriction
from sbcore.prediction import predict
from sbcore.response import frequency_response
from sbcore.testing import CamTest, Noise, Truth, simulate

from .models import asymmetric

ELEMENTS = (
    StrandFriction("large", 0.4, (0.1, 0.3, 0.9)),
    StrandFriction("small", 0.2, 0.5),
    CubicStiffness("large", -2e6),
    CubicStiffness("small", 3.0, node=2, rotation=True),
    FrictionDamping("large", 0.05, node=4),
)


def test_round_trip_with_nonlinear_elements(tmp_path):
    from dataclasses import replace

    d = replace(asymmetric(), nonlinear=ELEMENTS)
    p = tmp_path / "nl.json"
    save_damper(d, p)
    assert load_damper(p) == d
    data = json.loads(p.read_text())
    assert data["nonlinear"][3] == {"type": "cubic_stiffness", "arm": "small", "node": 2,
                                    "rotation": True, "k3_Nm_per_rad3": 3.0}
    # a linear model keeps the plain format: no "nonlinear" key at all
    assert "nonlinear" not in damper_to_dict(asymmetric())
    assert half_model(d, "small").nonlinear == (ELEMENTS[1], ELEMENTS[3])


BAD = [
    ({"type": "glue", "arm": "large"}, "nonlinear[0].type", "unknown nonlinear element"),
    ({"type": "strand_friction", "arm": "middle", "slip_fraction": 0.3, "slip_curvature_per_m": 1},
     "nonlinear[0].arm", "unknown arm"),
    ({"type": "strand_friction", "arm": "large", "slip_fraction": 1.3, "slip_curvature_per_m": 1},
     "nonlinear[0].slip_fraction", "[0, 1]"),
    ({"type": "strand_friction", "arm": "large", "slip_fraction": 0.3, "slip_curvature_per_m": [1, -2]},
     "nonlinear[0].slip_curvature_per_m[1]", ">= 0"),
    ({"type": "cubic_stiffness", "arm": "large", "k3_Nm_per_rad3": 2.0},
     "nonlinear[0].k3_Nm_per_rad3", "rotation=false"),
    ({"type": "cubic_stiffness", "arm": "large", "k3_N_per_m3": 2.0, "node": 99},
     "nonlinear[0].node", "nodes 1..8"),
    ({"type": "friction_damping", "arm": "large", "slip_force_N": -1.0},
     "nonlinear[0].slip_force_N", "negative"),
]


@pytest.mark.parametrize(("entry", "field", "words"), BAD, ids=[b[1] + ":" + b[2] for b in BAD])
def test_bad_nonlinear_entries_name_the_field(tmp_path, entry, field, words):
    data = copy.deepcopy(damper_to_dict(asymmetric()))
    data["nonlinear"] = [entry]
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(data))
    with pytest.raises(ModelError) as info:
        load_damper(p)
    assert info.value.field == field and words in info.value.message


def test_prediction_is_linear_without_elements_and_harmonic_balance_with_them():
    from dataclasses import replace

    d = asymmetric(pitching=None)
    rec = simulate(Truth(d), CamTest(1.0, direction="down"), rng=1, noise=Noise(0, 0, 0, 0))
    lin = predict(d, rec)
    ref = frequency_response(d, rec.frequency_hz)
    np.testing.assert_allclose(lin.acceleration["acc2"], ref.acceleration["acc2"])
    friction = (StrandFriction("large", 0.4, (0.1, 0.3, 0.9)),)
    nl_model = replace(d, nonlinear=friction)
    got = predict(nl_model, rec)
    expected = nonlinear_frequency_response(d, rec.frequency_hz, rec.base_acc_amp_m_s2, friction)
    assert np.all(got.converged)
    np.testing.assert_allclose(got.acceleration["acc2"], expected.acceleration["acc2"], rtol=1e-10)
    # and it is a different response: friction softens and damps the resonance
    assert np.max(np.abs(got.acceleration["acc2"] / lin.acceleration["acc2"] - 1)) > 0.05
    # the synthetic truth of the same damper equals the model's prediction
    rec_nl = simulate(Truth(d, friction, harmonics=1), CamTest(1.0, direction="down"), rng=1,
                      noise=Noise(0, 0, 0, 0))
    np.testing.assert_allclose(rec_nl.transmissibility("acc2"), got.acceleration["acc2"], rtol=1e-8)
