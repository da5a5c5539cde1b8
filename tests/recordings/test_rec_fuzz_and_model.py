"""Property-based fuzzing of the CSV loader, and the check of sensor columns against a model."""

from __future__ import annotations

import json

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sbcore.cli import main
from sbcore.errors import RecordingError
from sbcore.model import Arm, Cable, Clamp, Damper, Sensor, Weight
from sbcore.recordings import (
    SteppedSine,
    check_against,
    format_steppedsine,
    load_steppedsine,
    parse_steppedsine,
)

from .conftest import GOOD

_CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-10, 10).map(str),
    st.sampled_from(["", " ", "nan", "inf", "-0", "1e999", "1,5", "0x10", "1_0", "--1", '"5"',
                     "５", "٣", "1e", ".", "-", "frequency_hz", "# x: y", ";", "\t"]),
    st.text(max_size=6),
)
_COLUMNS = st.sampled_from(["frequency_hz", "base_acc_amp_m_s2", "acc1_amp_m_s2",
                            "acc1_phase_deg", "force_amp_N", "force_phase_deg", "x", "",
                            "acc2_amp_m_s2", "_amp_m_s2"])
_META = st.sampled_from(["# format: sbcore-steppedsine/1", "# format: sbcore-steppedsine/9",
                         "# test: cam", "# test: shaker", "# test: other",
                         "# eccentricity_mm: 0.5", "# eccentricity_mm: -1",
                         "# eccentricity_mm: x", "# free text", "#", ""])


@st.composite
def csv_texts(draw: st.DrawFn) -> str:
    meta = draw(st.lists(_META, max_size=4))
    header = draw(st.lists(_COLUMNS, min_size=0, max_size=7))
    sep = draw(st.sampled_from([",", ";", "\t"]))
    rows = draw(st.lists(st.lists(_CELLS, min_size=0, max_size=8), max_size=6))
    newline = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    lines = meta + [sep.join(header)] + [sep.join(r) for r in rows]
    return newline.join(lines)


@st.composite
def near_valid(draw: st.DrawFn) -> str:
    """The good file with one random cell or line replaced."""
    lines = GOOD.splitlines()
    i = draw(st.integers(0, len(lines) - 1))
    if i >= 5 and draw(st.booleans()):
        cells = lines[i].split(",")
        j = draw(st.integers(0, len(cells) - 1))
        cells[j] = draw(_CELLS)
        lines[i] = ",".join(cells)
    else:
        lines[i] = draw(st.one_of(st.text(max_size=30), _META))
    return "\n".join(lines)


def _only_own_error(text: str) -> None:
    try:
        rec = parse_steppedsine(text, "fuzz.csv")
    except RecordingError as error:
        assert error.file == "fuzz.csv"
        assert str(error).startswith("fuzz.csv")
        return
    assert isinstance(rec, SteppedSine)
    assert np.all(np.isfinite(rec.frequency_hz)) and np.all(rec.base_acc_amp_m_s2 > 0)
    assert parse_steppedsine(format_steppedsine(rec)) == rec


@settings(max_examples=400, deadline=None)
@given(csv_texts())
def test_fuzz_structured_csv_only_raises_recording_error(text):
    _only_own_error(text)


@settings(max_examples=300, deadline=None)
@given(near_valid())
def test_fuzz_near_valid_csv_only_raises_recording_error(text):
    _only_own_error(text)


@settings(max_examples=200, deadline=None)
@given(st.text())
def test_fuzz_arbitrary_text_only_raises_recording_error(text):
    _only_own_error(text)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=200))
def test_fuzz_arbitrary_bytes_file(write, data):
    try:
        load_steppedsine(write(data))
    except RecordingError as error:
        assert error.file is not None


def _damper() -> Damper:
    cable = Cable(length_m=0.095, bending_stiffness_Nm2=1.8, mass_per_length_kg_m=0.42)
    arm = Arm("large", "right", cable, Weight(0.8, 0.02, 0.004))
    return Damper("test damper", Clamp(0.35), (arm,),
                  (Sensor("acc1", "large", 0.0475), Sensor("acc2", "large", 0.095)))


def test_sensor_columns_checked_against_model(write):
    damper = _damper()
    assert load_steppedsine(write(GOOD), damper).channel_names == ("acc1", "acc2")
    bad = GOOD.replace("acc2_amp", "tip_amp").replace("acc2_phase", "tip_phase")
    path = write(bad)
    try:
        load_steppedsine(path, damper)
    except RecordingError as error:
        assert error.column == "tip_amp_m_s2" and error.line == 5
        assert "sensor 'tip' is not in the model" in error.message
        assert error.file == str(path)
    else:
        raise AssertionError("unknown sensor accepted")
    rec = load_steppedsine(path)
    try:
        check_against(rec, damper)
    except RecordingError as error:
        assert error.column == "tip_amp_m_s2" and error.line == 5 and error.file == str(path)
    else:
        raise AssertionError("unknown sensor accepted")


def test_info_with_model(write, tmp_path, capsys):
    from sbcore.modelfile import damper_to_dict

    model = tmp_path / "model.json"
    model.write_text(json.dumps(damper_to_dict(_damper())))
    assert main(["info", str(write(GOOD)), "--model", str(model)]) == 0
    bad = write(GOOD.replace("acc2_amp", "tip_amp").replace("acc2_phase", "tip_phase"), "b.csv")
    assert main(["info", str(bad), "--model", str(model)]) == 2
    err = capsys.readouterr().err
    assert "column 'tip_amp_m_s2'" in err and "line 5" in err and "Traceback" not in err
