"""Model files: exact round trip, and one clear message for each kind of bad input."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest

from sbcore.cli import main
from sbcore.errors import ModelError
from sbcore.modelfile import damper_to_dict, load_damper, save_damper
from sbcore.parameters import (
    default_free_parameters,
    get_parameter,
    parameter_names,
    with_parameters,
)

from ..sentinels import DELETED as _DELETE
from .models import asymmetric

ROOT = Path(__file__).resolve().parents[2]
SAMPLES = sorted((ROOT / "sample_data").glob("sample_*model*.json")) + sorted(
    (ROOT / "sample_data").glob("sample_damper.json")
)


def test_round_trip_is_exact(tmp_path):
    d = asymmetric(pitching=42.5)
    p = tmp_path / "m.json"
    save_damper(d, p)
    back = load_damper(p)
    assert back == d
    save_damper(back, tmp_path / "m2.json")
    assert (tmp_path / "m2.json").read_text() == p.read_text()


@pytest.mark.parametrize("path", SAMPLES, ids=lambda p: p.name)
def test_bundled_samples_load(path):
    d = load_damper(path)
    assert d.arms and d.sensors


def _good() -> dict:
    return damper_to_dict(asymmetric(pitching=None))


def _set(d: dict, path: str, value):
    keys = path.replace("]", "").replace("[", ".").split(".")
    for k in keys[:-1]:
        d = d[int(k)] if k.isdigit() else d[k]
    last = keys[-1]
    if value is _DELETE:
        del d[int(last) if last.isdigit() else last]
    else:
        d[int(last) if last.isdigit() else last] = value




BAD = [
    ("format", "sbcore-damper/2", "format", "unknown format"),
    ("format", _DELETE, "format", "missing"),
    ("clamp.mass_kg", -1.0, "clamp.mass_kg", "negative"),
    ("clamp.mass_kg", "heavy", "clamp.mass_kg", "must be a number"),
    ("clamp.rotational_stiffness_Nm_per_rad", 0.0, "clamp.rotational_stiffness_Nm_per_rad", "positive"),
    ("arms", [], "arms", "one or two"),
    ("arms[0].side", "up", "arms[0].side", "'right' or 'left'"),
    ("arms[1].side", "right", "arms[1].side", "both arms"),
    ("arms[0].cable.length_m", -0.1, "arms[0].cable.length_m", "positive"),
    ("arms[0].cable.length_m", _DELETE, "arms[0].cable.length_m", "missing"),
    ("arms[0].cable.bending_stiffness_Nm2", True, "arms[0].cable.bending_stiffness_Nm2", "number"),
    ("arms[0].cable.elements", 2.5, "arms[0].cable.elements", "whole number"),
    ("arms[0].cable.elements", 0, "arms[0].cable.elements", "at least 1"),
    ("arms[0].cable.damping.law", "viscous", "arms[0].cable.damping.law", "unknown damping law"),
    ("arms[0].cable.damping", {"law": "constant"}, "arms[0].cable.damping.eta", "missing"),
    ("arms[0].weight.mass_kg", -0.5, "arms[0].weight.mass_kg", "negative"),
    ("arms[0].weight", 3, "arms[0].weight", "JSON object"),
    ("arms[1].name", "large", "arms[1].name", "already used"),
    ("sensors[0].arm", "middle", "sensors[0].arm", "unknown arm"),
    ("sensors[0].position_m", 0.5, "sensors[0].position_m", "off arm"),
    ("sensors[1].name", "acc1", "sensors[1].name", "already used"),
    ("sensors[0].mass_kg", -0.01, "sensors[0].mass_kg", "negative"),
    ("sensors", {"a": 1}, "sensors", "list"),
]


@pytest.mark.parametrize(("path", "value", "field", "words"), BAD, ids=[f"{b[0]}={b[1]!r}"[:40] for b in BAD])
def test_bad_model_is_refused_naming_file_and_field(tmp_path, capsys, path, value, field, words):
    data = copy.deepcopy(_good())
    _set(data, path, value)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(data))
    with pytest.raises(ModelError) as info:
        load_damper(p)
    err = info.value
    assert err.file == str(p) and err.field == field
    assert words in err.message
    assert main(["response", str(p)]) == 2
    out = capsys.readouterr().err
    assert str(p) in out and field in out and "Traceback" not in out


def test_unreadable_and_non_json_files(tmp_path, capsys):
    missing = tmp_path / "nope.json"
    with pytest.raises(ModelError, match="cannot read"):
        load_damper(missing)
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "sbcore-damper/1",\n  "clamp": }')
    with pytest.raises(ModelError) as info:
        load_damper(broken)
    assert info.value.line == 2 and "not valid JSON" in str(info.value)


def test_command_line_exit_codes_and_no_traceback(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("[]")
    proc = subprocess.run(
        [sys.executable, "-m", "sbcore", "response", str(bad)], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "bad.json" in proc.stderr and "Traceback" not in proc.stderr
    good = tmp_path / "good.json"
    save_damper(asymmetric(), good)
    out = tmp_path / "r.csv"
    proc = subprocess.run(
        [sys.executable, "-m", "sbcore", "response", str(good), "--out", str(out)],
        capture_output=True, text=True,
    )
    assert proc.returncode == 0, proc.stderr
    assert "natural frequencies" in proc.stdout
    assert out.read_text().startswith("frequency_hz,acc1_transmissibility")


def test_parameters_address_the_model():
    d = asymmetric(pitching=None)
    names = parameter_names(d)
    assert "large.bending_stiffness_Nm2" in names and "large.eta" in names
    assert "small.eta_i_rad_s" in names and "acc1.mass_kg" in names
    assert default_free_parameters(d) == (
        "large.bending_stiffness_Nm2", "large.eta", "small.bending_stiffness_Nm2", "small.eta_i_rad_s",
    )
    assert get_parameter(d, "clamp.rotational_stiffness_Nm_per_rad") == float("inf")
    v = with_parameters(d, {"large.length_m": 0.1, "clamp.rotational_stiffness_Nm_per_rad": 30.0,
                            "acc2.mass_kg": 0.05, "small.eta_i_rad_s": 7.0})
    assert v.arm("large").cable.length_m == 0.1 and v.clamp.pitching
    assert get_parameter(v, "acc2.mass_kg") == 0.05 and get_parameter(v, "small.eta_i_rad_s") == 7.0
    assert d.arm("large").cable.length_m == 0.095  # the original is untouched
    with pytest.raises(ModelError, match="unknown parameter 'large.eta_i_rad_s'"):
        with_parameters(d, {"large.eta_i_rad_s": 3.0})
    with pytest.raises(ModelError, match="unknown parameter"):
        get_parameter(d, "nothing.mass_kg")


def test_import_sbcore_loads_no_qt():
    code = (
        "import sys, sbcore; sbcore.frequency_response; sbcore.load_damper; "
        "print(sorted(m for m in sys.modules if m.split('.')[0] in "
        "('PySide6', 'PyQt5', 'PyQt6', 'pyqtgraph', 'superqt', 'shiboken6')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
