"""sbcore-conductor/1: round trip, the library, typed errors naming file and field."""

from __future__ import annotations

import json

import pytest

from sbcore.resources import resource_path
from sbcore.span import (
    ConductorError,
    conductor_library,
    load_span,
    save_span,
    span_from_dict,
    span_to_dict,
)


def _aster_dict():
    return json.loads(resource_path("conductors", "aster570.json").read_text())


def test_round_trip(tmp_path, aster):
    path = tmp_path / "c.json"
    save_span(aster, path)
    again = load_span(path)
    assert again == aster
    assert span_from_dict(span_to_dict(aster)) == aster


def test_tension_in_percent_rts():
    d = _aster_dict()
    del d["tension_N"]
    d["tension_percent_rts"] = 15.0
    case = span_from_dict(d)
    assert case.tension_N == pytest.approx(0.15 * 185300.0)
    assert span_to_dict(case)["tension_percent_rts"] == 15.0


def test_library_is_documented_and_loads():
    lib = conductor_library()
    assert len(lib) >= 3
    names = [c.name for c in lib]
    assert any("Aster 570" in n for n in names)
    for case in lib:
        assert len(case.conductor.notes) > 40  # every entry says where its numbers come from
        assert case.conductor.bending_stiffness_max_Nm2 > case.conductor.bending_stiffness_min_Nm2


@pytest.mark.parametrize(("edit", "field", "words"), [
    (lambda d: d.pop("diameter_m"), "diameter_m", "missing"),
    (lambda d: d.update(format="sbcore-conductor/9"), "format", "unknown format"),
    (lambda d: d.update(rts_N="lots"), "rts_N", "must be a number"),
    (lambda d: d.update(mass_per_length_kg_m=-1.0), "mass_per_length_kg_m", "positive"),
    (lambda d: d.update(self_damping={"model": "magic"}), "self_damping.model", "unknown self-damping"),
    (lambda d: d["self_damping"].pop("alpha_per_m"), "self_damping.alpha_per_m", "missing"),
    (lambda d: d.update(tension_percent_rts=10.0), "tension_N", "either"),
    (lambda d: d.update(damper_positions_m=[1.3, 400.0]), "damper_positions_m[1]", "half the span"),
    (lambda d: d.update(wind={"model": "storm"}), "wind.model", "unknown wind model"),
    (lambda d: d.update(bending_stiffness_max_Nm2=1.0), "bending_stiffness_max_Nm2", "at least"),
    (lambda d: d.update(frequency_hz={"start": 50, "stop": 5, "step": 1}), "frequency_hz.stop", "at least"),
])
def test_bad_fields_are_named(tmp_path, edit, field, words):
    d = _aster_dict()
    edit(d)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(d))
    with pytest.raises(ConductorError) as info:
        load_span(path)
    msg = str(info.value)
    assert str(path) in msg and f"field '{field}'" in msg and words in msg


def test_bad_json_names_the_line(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{\n "format": "sbcore-conductor/1",\n "name": oops\n}')
    with pytest.raises(ConductorError, match="line 3"):
        load_span(path)
