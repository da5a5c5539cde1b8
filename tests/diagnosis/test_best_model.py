"""The diagnosis' best model carries the physics it found, nonlinear elements included."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sbcore.compare import model_residuals
from sbcore.diagnosis import diagnose
from sbcore.modelfile import damper_from_dict, damper_to_dict, load_damper
from sbcore.nonlinear import StrandFriction
from sbcore.recordings import load_recording

SAMPLES = Path(__file__).resolve().parents[2] / "sample_data"


def _rms_db(residuals) -> float:
    return float(np.sqrt(np.mean(np.concatenate([r.magnitude_db for r in residuals]) ** 2)))


@pytest.mark.slow
def test_friction_found_in_the_sample_campaign_is_adopted_with_the_model():
    half = load_damper(SAMPLES / "sample_half_model.json")
    recs = [load_recording(p) for p in sorted(SAMPLES.glob("cam_*.csv"))]
    d = diagnose(half, recs, seed=1)
    assert d.verdict == "friction_hysteresis"
    best = d.best_model
    assert best.nonlinear and all(isinstance(e, StrandFriction) for e in best.nonlinear)
    assert damper_from_dict(damper_to_dict(best)) == best  # it can be saved as a model file
    # adopted, it predicts every amplitude level far better than the model it started from
    for rec in recs:
        assert _rms_db(model_residuals(rec, best)) < 0.5 * _rms_db(model_residuals(rec, half))
