"""Column roles guessed from names, the maps they make, and export layouts guessed."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from sbcore.recordings.importer import import_recording
from sbcore.recordings.importguess import (
    ColumnRole,
    guess_file_layout,
    guess_layout,
    guess_roles,
    is_foreign_export,
    map_from_roles,
    roles_from_map,
)
from sbcore.recordings.importmap import ImportMapError, ReferenceLevel, load_import_map

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


@pytest.mark.parametrize("name,expected", [
    ("Frequency [Hz]", ("frequency", "", "", "Hz")),
    ("Freq (rad/s)", ("frequency", "", "", "rad/s")),
    ("Drive (g)", ("reference", "", "acceleration", "g")),
    ("Clamp velocity (mm/s)", ("reference", "", "velocity", "mm/s")),
    ("Point 1 [dB]", ("amplitude", "acc1", "transmissibility", "dB")),
    ("Point 1 phase [°]", ("phase", "acc1", "", "deg")),
    ("acc2 displacement (um)", ("amplitude", "acc2", "displacement", "um")),
    ("F re (kN)", ("real", "force", "force", "kN")),
    ("Force Im (lbf)", ("imag", "force", "force", "lbf")),
    ("Force phase (rad)", ("phase", "force", "", "rad")),
])
def test_role_guessed_from_the_name(name, expected):
    header = ["Frequency [Hz]", name] if not name.lower().startswith("freq") else [name]
    role = guess_roles(header)[-1]
    if expected[1] == "acc1" and name.startswith("Point 1 phase"):
        role = guess_roles(["Frequency [Hz]", "Point 1 [dB]", name])[-1]
    assert (role.role, role.target, role.quantity, role.unit) == expected


def test_guess_of_a_sample_export_is_its_map():
    imap = load_import_map(SAMPLE / "exports" / "spreadsheet_shaker_0p1ms.map.json")
    header = list(imap.columns)
    guessed = map_from_roles(guess_roles(header), base=imap)
    assert guessed.channels == imap.channels
    assert guessed.force == imap.force and guessed.reference == imap.reference


def test_roles_from_map_round_trip():
    imap = load_import_map(SAMPLE / "exports" / "testlab_cam_0p5mm.map.json")
    header = [*imap.columns, "Comment"]
    roles = roles_from_map(imap, header)
    assert roles[-1] == ColumnRole("Comment")
    assert map_from_roles(roles, base=imap).channels == imap.channels


@pytest.mark.parametrize("roles,field,words", [
    ([ColumnRole("a", "amplitude", "acc1", "acceleration", "g")], "frequency",
     "no column has the role 'frequency'"),
    ([ColumnRole("f", "frequency", unit="Hz"), ColumnRole("g", "frequency", unit="Hz")],
     "frequency", "two frequency columns"),
    ([ColumnRole("f", "frequency", unit="Hz"), ColumnRole("a", "amplitude", "", "velocity",
                                                          "m/s")],
     "channels.", "belongs to no sensor"),
    ([ColumnRole("f", "frequency", unit="Hz"),
      ColumnRole("a", "amplitude", "acc1", "velocity", "m/s"),
      ColumnRole("b", "amplitude", "acc1", "velocity", "m/s")], "channels.acc1.amplitude",
     "two amplitude columns"),
    ([ColumnRole("f", "frequency", unit="Hz"),
      ColumnRole("r", "real", "acc1", "velocity", "m/s"),
      ColumnRole("i", "imag", "acc1", "displacement", "mm")], "channels.acc1.unit",
     "disagree"),
])
def test_roles_that_make_no_map_are_refused(roles, field, words):
    with pytest.raises(ImportMapError) as info:
        map_from_roles(roles, reference_level=ReferenceLevel("velocity", "m/s", 0.1))
    assert info.value.field.startswith(field) and words in str(info.value)


def test_layout_guessed_from_the_first_lines():
    assert guess_file_layout(SAMPLE / "exports" / "testlab_cam_0p5mm.txt") == (4, 1)
    assert guess_file_layout(SAMPLE / "exports" / "spreadsheet_shaker_0p1ms.xlsx",
                             "Run 1") == (1, 0)
    assert guess_layout([["f", "a"], ["1", "2"], ["2", "3"], ["3", "4"]]) == (0, 0)
    assert guess_layout([["x"], ["f", "a"], ["Hz", "g"], ["1", "2"], ["2", "3"],
                         ["3", "4"]]) == (1, 1)
    assert guess_layout([["only text"]]) == (0, 0)


def test_foreign_exports_are_told_from_sbcore_files(tmp_path):
    assert is_foreign_export(SAMPLE / "exports" / "testlab_cam_0p5mm.txt")
    assert is_foreign_export(SAMPLE / "exports" / "spreadsheet_shaker_0p1ms.xlsx")
    assert not is_foreign_export(SAMPLE / "cam_0p5mm.csv")
    assert not is_foreign_export(SAMPLE / "sample_damper.json")
    plain = tmp_path / "plain.csv"
    plain.write_text("frequency_hz,base_acc_amp_m_s2\n5,1\n")
    assert not is_foreign_export(plain)


def test_a_guessed_map_imports_the_testlab_sample(tmp_path):
    imap = load_import_map(SAMPLE / "exports" / "testlab_cam_0p5mm.map.json")
    roles = guess_roles(list(imap.columns))
    guessed = map_from_roles(roles, base=imap)
    path = tmp_path / "m.json"
    from sbcore.recordings.importmap import save_import_map
    save_import_map(guessed, path)
    assert json.loads(path.read_text())["channels"]["acc2"]["unit"] == "dB"
    rec = import_recording(SAMPLE / "exports" / "testlab_cam_0p5mm.txt", path)
    assert rec.channel_names == ("acc1", "acc2") and rec.test == "cam"
