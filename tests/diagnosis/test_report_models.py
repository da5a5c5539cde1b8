"""A diagnosis report carries the models to adopt: report -> file -> report, and bad files.

The report written by ``sbcore diagnose`` holds the engineer's model, the model after each
step and the final model (``sbcore.diagnosis.report``), so that a report opened later
(in sbgui) can be applied exactly as the run that made it.  Read back, every model equals
the live one; every hostile entry is a typed error naming the file and the field.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from sbcore.diagnosis import diagnose
from sbcore.diagnosis.report import read_report_models, report_models
from sbcore.errors import InputError

from .ladder_suite import CASES


@pytest.fixture(scope="module")
def two_steps():
    """A sensor mass and a clamp spring left out of the model (the ladder suite's
    campaign, also in tests/diagnosis/test_ladder.py): two steps."""
    case = next(c for c in CASES if c.name == "pair_sensor_mass+clamp_compliance")
    return case.model, diagnose(case.model, case.recordings(), seed=1)


def test_the_report_carries_every_steps_model_exactly(two_steps, tmp_path: Path) -> None:
    model, d = two_steps
    assert len(d.steps) >= 2, d.effects
    path = tmp_path / "REPORT.json"
    d.write(path)
    saved = read_report_models(path)
    assert saved.effects == d.effects
    assert saved.start_model == model == d.start_model
    assert saved.step_models == d.step_models  # exact: floats round-trip through JSON
    assert saved.best_model == d.best_model == d.steps[-1].model
    assert saved.model_after(1) == d.steps[0].model != d.best_model
    assert saved.model_after(len(d.steps)) == d.best_model
    # the spec's keys are kept; the models are extra keys
    rep = json.loads(path.read_text())
    assert rep["format"] == "sbcore-diagnosis/2"
    assert [e["effect"] for e in rep["effects"]] == list(d.effects)
    assert all(e["model_after"]["format"] == "sbcore-damper/1" for e in rep["effects"])


def test_a_report_without_models_has_none(two_steps) -> None:
    _, d = two_steps
    rep = d.to_dict()
    for e in rep["effects"]:
        del e["model_after"]
    del rep["best_model"], rep["start_model"]
    saved = report_models(rep, "old.json")
    assert saved.effects == d.effects
    assert saved.step_models == () and saved.best_model is None and saved.start_model is None
    assert saved.model_after(1) is None


def _set(rep: dict, path: tuple, value) -> dict:
    out = copy.deepcopy(rep)
    node = out
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return out


@pytest.mark.parametrize(("path", "value", "field"), [
    (("effects",), {"effect": "x"}, "effects"),
    (("effects", 0), "missing_arm", "effects[0]"),
    (("effects", 1, "effect"), KeyError, "effects[1].effect"),
    (("effects", 0, "effect"), 3, "effects[0].effect"),
    (("effects", 0, "model_after"), [], "effects[0].model_after"),
    (("effects", 1, "model_after"), KeyError, "effects"),
    (("effects", 0, "model_after", "arms", 0, "cable", "length_m"), float("nan"),
     "effects[0].model_after.arms[0].cable.length_m"),
    (("effects", 0, "model_after", "arms", 0, "cable", "length_m"), float("inf"),
     "effects[0].model_after.arms[0].cable.length_m"),
    (("best_model", "clamp"), KeyError, "best_model.clamp"),
    (("start_model",), "half.json", "start_model"),
    (("format",), "sbcore-diagnosis/9", "format"),
])
def test_a_hostile_report_is_a_typed_error_naming_file_and_field(two_steps, tmp_path, path,
                                                                  value, field) -> None:
    _, d = two_steps
    bad = _set(d.to_dict(), path, value)
    file = tmp_path / "bad.json"
    file.write_text(json.dumps(bad))  # NaN / Infinity literals as Python writes them
    with pytest.raises(InputError) as err:
        read_report_models(file)
    assert err.value.field is not None and err.value.field.startswith(field), err.value
    assert "bad.json" in str(err.value)


def test_a_file_that_is_not_a_report_is_a_typed_error(tmp_path) -> None:
    for text in ("{", "[1, 2]", '"report"'):
        file = tmp_path / "junk.json"
        file.write_text(text)
        with pytest.raises(InputError, match="junk.json"):
            read_report_models(file)
