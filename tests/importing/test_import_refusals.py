"""Every malformed export or map is refused with a typed error naming file, row and column
(or the map's field); a fuzz test checks that nothing else ever escapes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sbcore.errors import InputError
from sbcore.recordings.importer import ForeignTableError, import_recording
from sbcore.recordings.importmap import ImportMapError, import_map_from_dict

from ..sentinels import DELETED as DELETE

MAP = {
    "format": "sbcore-import/1",
    "header_row": 1,
    "skip_rows_after_header": 1,
    "decimal": ",",
    "test": "shaker",
    "frequency": {"column": "f (Hz)", "unit": "Hz"},
    "reference": {"column": "Ref (g)", "quantity": "acceleration", "unit": "g"},
    "channels": {"acc1": {"quantity": "transmissibility", "unit": "dB", "amplitude": "T1 (dB)",
                          "phase": "T1 (deg)", "phase_unit": "deg"}},
    "force": {"quantity": "force", "unit": "N", "real": "F re", "imag": "F im"},
}
HEADER = "f (Hz);Ref (g);T1 (dB);T1 (deg);F re;F im"
ROWS = ["5,0;0,10;1,5;-3,0;0,5;0,1", "5,5;0,11;2,5;-4,0;0,6;0,2", "6,0;0,12;3,5;-9,0;0,7;0,3"]
TEXT = "\n".join(["Testlab export", HEADER, "Hz;g;dB;deg;N;N"] + ROWS) + "\n"
HEADER_LINE = 2
FIRST_DATA_LINE = 4


def write(tmp_path: Path, text: str | bytes = TEXT, imap: dict | str = MAP,
          name: str = "export.csv") -> tuple[Path, Path]:
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8"))
    map_path = tmp_path / "map.json"
    map_path.write_text(imap if isinstance(imap, str) else json.dumps(imap), encoding="utf-8")
    return path, map_path


def with_cell(row: int, column: int, value: str) -> str:
    rows = [r.split(";") for r in ROWS]
    rows[row][column] = value
    return "\n".join(["Testlab export", HEADER, "Hz;g;dB;deg;N;N"]
                     + [";".join(r) for r in rows]) + "\n"


def changed(**updates) -> dict:
    data = json.loads(json.dumps(MAP))
    for dotted, value in updates.items():
        keys = dotted.split("__")
        target = data
        for key in keys[:-1]:
            target = target[key]
        if value is DELETE:
            target.pop(keys[-1])
        else:
            target[keys[-1]] = value
    return data




# (id, export text, map, expected error type, line, column, field, words in the message)
CASES = [
    ("not_a_number", with_cell(1, 2, "abc"), MAP, ForeignTableError, 5, "T1 (dB)", None,
     "not a number"),
    ("empty_cell", with_cell(0, 3, ""), MAP, ForeignTableError, 4, "T1 (deg)", None, "empty"),
    ("nan", with_cell(2, 4, "NaN"), MAP, ForeignTableError, 6, "F re", None, "NaN"),
    ("infinite", with_cell(2, 5, "-inf"), MAP, ForeignTableError, 6, "F im", None, "infinite"),
    ("zero_reference", with_cell(1, 1, "0"), MAP, ForeignTableError, 5, "Ref (g)", None,
     "zero reference"),
    ("negative_reference", with_cell(1, 1, "-0,1"), MAP, ForeignTableError, 5, "Ref (g)", None,
     "negative"),
    ("zero_frequency", with_cell(0, 0, "0"), MAP, ForeignTableError, 4, "f (Hz)", None,
     "positive"),
    ("duplicate_frequency", with_cell(1, 0, "5,0"), MAP, ForeignTableError, 5, "f (Hz)", None,
     "duplicate"),
    ("non_monotonic", with_cell(2, 0, "5,2"), MAP, ForeignTableError, 6, "f (Hz)", None,
     "not monotonic"),
    ("thousands_separator", with_cell(1, 2, "1.002,5"), MAP, ForeignTableError, 5, "T1 (dB)",
     None, "not a number"),
    ("decimal_point_when_map_says_comma", with_cell(1, 2, "2.5"), changed(decimal="."),
     ForeignTableError, 4, "f (Hz)", None, "decimal '.'"),
    ("ragged_extra_cell", TEXT.replace(ROWS[1], ROWS[1] + ";9"), MAP, ForeignTableError, 5,
     "F im", None, "ragged"),
    ("ragged_short_row", TEXT.replace(ROWS[1], ROWS[1].rsplit(";", 1)[0]), MAP,
     ForeignTableError, 5, "F im", None, "ragged"),
    ("column_missing", TEXT, changed(channels__acc1__phase="T1 phase"), ForeignTableError,
     HEADER_LINE, "T1 phase", "channels.acc1.phase", "no column"),
    ("column_case", TEXT, changed(frequency__column="F (HZ)"), ForeignTableError, HEADER_LINE,
     "F (HZ)", "frequency.column", "case-sensitive"),
    ("duplicate_header", TEXT.replace("F im", "F re"), MAP, ForeignTableError, HEADER_LINE,
     "F re", "force.real", "2 times"),
    ("header_row_past_end", TEXT, changed(header_row=40), ForeignTableError, None, None,
     "header_row", "no header"),
    ("no_data_rows", "\n".join(["x", HEADER, "units"]) + "\n", MAP, ForeignTableError,
     HEADER_LINE, None, None, "no data rows"),
    ("binary_file", b"\x00\x01PK", MAP, InputError, 1, None, None, "binary"),
    ("bad_utf16", b"\xff\xfe\x00\xd8", MAP, InputError, 1, None, None, "UTF-16"),
    ("empty_file", "  \n", MAP, InputError, None, None, None, "empty"),
    # the map
    ("map_not_json", TEXT, '{"format": "sbcore-import/1",\n "frequency": }', ImportMapError, 2,
     None, None, "not valid JSON"),
    ("map_wrong_format", TEXT, changed(format="sbcore-import/9"), ImportMapError, None, None,
     "format", "unknown format"),
    ("map_unknown_key", TEXT, changed(skip_rows=1), ImportMapError, None, None, "skip_rows",
     "unknown key"),
    ("map_unit_of_other_quantity", TEXT, changed(reference__unit="mm/s"), ImportMapError, None,
     None, "reference.unit", "unit of a acceleration"),
    ("map_unknown_quantity", TEXT, changed(channels__acc1__quantity="jerk"), ImportMapError,
     None, None, "channels.acc1.quantity", "must be one of"),
    ("map_db_with_real_imag", TEXT, changed(channels__acc1={
        "quantity": "transmissibility", "unit": "dB", "real": "T1 (dB)", "imag": "T1 (deg)"}),
     ImportMapError, None, None, "channels.acc1.unit", "no real and imaginary"),
    ("map_both_polar_and_cartesian", TEXT, changed(force__amplitude="T1 (dB)"), ImportMapError,
     None, None, "force", "not both"),
    ("map_amplitude_without_phase", TEXT, changed(channels__acc1__phase=DELETE),
     ImportMapError, None, None, "channels.acc1", "missing 'phase'"),
    ("map_both_references", TEXT, changed(reference_level={"quantity": "velocity",
                                                           "unit": "m/s", "value": 0.1}),
     ImportMapError, None, None, "reference_level", "not both"),
    ("map_no_reference", TEXT, changed(reference=DELETE), ImportMapError, None, None,
     "reference", "missing"),
    ("map_negative_level", TEXT, changed(reference=DELETE, reference_level={
        "quantity": "velocity", "unit": "m/s", "value": -0.1}), ImportMapError, None, None,
     "reference_level.value", "positive"),
    ("map_bad_phase_unit", TEXT, changed(channels__acc1__phase_unit="grad"), ImportMapError,
     None, None, "channels.acc1.phase_unit", "must be one of"),
    ("map_frequency_unit", TEXT, changed(frequency__unit="kHz"), ImportMapError, None, None,
     "frequency.unit", "must be one of"),
    ("map_column_twice", TEXT, changed(force__real="Ref (g)"), ImportMapError, None, None,
     "force.real", "already mapped"),
    ("map_negative_header_row", TEXT, changed(header_row=-1), ImportMapError, None, None,
     "header_row", "whole number"),
    ("map_decimal_comma_in_comma_file", TEXT.replace(";", ","), changed(delimiter=","),
     ImportMapError, None, None, "decimal", "cannot be told apart"),
    ("map_eccentricity_for_shaker", TEXT, changed(eccentricity_mm=0.5), ImportMapError, None,
     None, "eccentricity_mm", "cam tests"),
    ("map_bad_sensor_name", TEXT, changed(channels={"acc 1": MAP["channels"]["acc1"]}),
     ImportMapError, None, None, "channels.acc 1", "sensor name"),
    ("map_no_channels", TEXT, changed(channels={}, force=DELETE), ImportMapError, None, None,
     "channels", "nothing to import"),
    ("map_is_a_list", TEXT, "[1, 2]", ImportMapError, None, None, "", "JSON object"),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_refused_with_where(case, tmp_path):
    _, text, imap, kind, line, column, field, words = case
    path, map_path = write(tmp_path, text, imap)
    with pytest.raises(kind) as info:
        import_recording(path, map_path)
    err = info.value
    assert err.line == line, str(err)
    assert err.column == column, str(err)
    if field is not None:
        assert err.field == field, str(err)
    assert words in str(err), str(err)
    assert err.file == str(map_path if kind is ImportMapError else path), str(err)


def test_at_least_twenty_cases():
    assert len(CASES) >= 20


def test_xlsx_problems_name_sheet_and_row(tmp_path):
    import openpyxl

    book = openpyxl.Workbook()
    sheet = book.active
    sheet.title = "Run"
    sheet.append(["f (Hz)", "Ref (g)", "T1 (dB)", "T1 (deg)", "F re", "F im"])
    sheet.append([5.0, 0.1, 1.5, -3.0, 0.5, 0.1])
    sheet.append([5.5, 0.1, "n/a", -3.0, 0.5, 0.1])
    path = tmp_path / "run.xlsx"
    book.save(path)
    imap = changed(header_row=0, skip_rows_after_header=0, sheet="Run")
    map_path = tmp_path / "m.json"
    map_path.write_text(json.dumps(imap))
    with pytest.raises(ForeignTableError) as info:
        import_recording(path, map_path)
    assert (info.value.line, info.value.column, info.value.sheet) == (3, "T1 (dB)", "Run")
    assert "sheet 'Run', row 3" in str(info.value)
    imap["sheet"] = "Missing"
    map_path.write_text(json.dumps(imap))
    with pytest.raises(ImportMapError, match="no sheet 'Missing'.*Run"):
        import_recording(path, map_path)
    broken = tmp_path / "broken.xlsx"
    broken.write_bytes(b"PK\x03\x04 not really a zip")
    with pytest.raises(ForeignTableError, match="not a readable .xlsx"):
        import_recording(broken, map_path)


def test_defaults_are_stated_not_silent():
    imap = import_map_from_dict(changed(channels__acc1__phase_unit=DELETE))
    assert imap.channels["acc1"].phase_unit is None  # the notes say "read in degrees"


@settings(max_examples=150, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzz_only_typed_errors_escape(tmp_path_factory, data):
    folder = tmp_path_factory.mktemp("fuzz")
    lines = TEXT.splitlines()
    mode = data.draw(st.sampled_from(["cell", "line", "bytes", "map"]))
    imap: dict | str = MAP
    if mode == "cell":
        row = data.draw(st.integers(0, 2))
        col = data.draw(st.integers(0, 5))
        text = with_cell(row, col, data.draw(st.text(max_size=8)))
    elif mode == "line":
        k = data.draw(st.integers(0, len(lines) - 1))
        lines[k] = data.draw(st.text(max_size=40))
        text = "\n".join(lines)
    elif mode == "bytes":
        raw = bytearray(TEXT.encode("utf-8"))
        for _ in range(data.draw(st.integers(1, 5))):
            raw[data.draw(st.integers(0, len(raw) - 1))] = data.draw(st.integers(0, 255))
        text = bytes(raw)
    else:
        text = TEXT
        key = data.draw(st.sampled_from(["header_row", "decimal", "frequency", "channels",
                                         "reference", "force", "test", "sheet", "format"]))
        value = data.draw(st.one_of(st.none(), st.integers(-3, 50), st.text(max_size=6),
                                    st.floats(allow_nan=True), st.booleans(),
                                    st.lists(st.integers(), max_size=2),
                                    st.dictionaries(st.sampled_from(
                                        ["column", "unit", "quantity", "amplitude"]),
                                        st.text(max_size=6), max_size=3)))
        imap = changed(**{key: value})
    path, map_path = write(folder, text, imap)
    try:
        rec = import_recording(path, map_path)
    except InputError as exc:
        assert str(exc)
    else:
        assert rec.n_steps >= 1
