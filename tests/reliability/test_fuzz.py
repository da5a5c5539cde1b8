"""Hypothesis fuzz tests, one per entry point: only the typed errors escape.

Models (JSON values of every kind in every field, and raw text), stepped-sine CSV,
time-history CSV, TDMS properties, UFF bytes, and the command-line values of ``response``
and ``fit``.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from sbcore.cli import main
from sbcore.errors import InputError, ModelError, RecordingError
from sbcore.modelfile import damper_from_dict, damper_to_dict, load_damper
from sbcore.recordings import load_recording, parse_steppedsine

from .corpus import (
    _set,
    small_recording,
    small_steps,
    write_tdms,
    write_timehistory_csv,
    write_uff_timehistory,
)

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / "sample_data" / "sample_half_model.json"
BASE = damper_to_dict(load_damper(SAMPLE))
FIELDS = ["name", "clamp", "clamp.mass_kg", "clamp.rotational_stiffness_Nm_per_rad",
          "clamp.rotational_inertia_kg_m2", "arms", "arms[0]", "arms[0].name", "arms[0].side",
          "arms[0].cable", "arms[0].cable.length_m", "arms[0].cable.bending_stiffness_Nm2",
          "arms[0].cable.mass_per_length_kg_m", "arms[0].cable.elements",
          "arms[0].cable.damping", "arms[0].cable.damping.law",
          "arms[0].cable.damping.eta_i_rad_s", "arms[0].weight", "arms[0].weight.mass_kg",
          "arms[0].weight.cg_offset_m", "arms[0].weight.inertia_cg_kg_m2", "sensors",
          "sensors[0]", "sensors[0].name", "sensors[0].arm", "sensors[0].position_m",
          "sensors[0].mass_kg", "format"]
# SBCORE_FUZZ_EXAMPLES=2000 for a long run; the suite keeps to a few seconds
EXAMPLES = int(os.environ.get("SBCORE_FUZZ_EXAMPLES", "60"))
FUZZ = settings(max_examples=EXAMPLES, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(),
    st.integers(min_value=10**300, max_value=10**420), st.sampled_from([0, -0.0, 1e308, 1e-308,
                                                                       5e-324, 2**63, 10**400]))
json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), numbers, st.text(max_size=20)),
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=12)


@FUZZ
@given(field=st.sampled_from(FIELDS), value=json_values)
def test_model_fields_raise_only_model_error(field, value):
    data = _set(BASE, field, value)
    try:
        damper = damper_from_dict(data, source="fuzz.json")
    except ModelError:
        return
    # accepted: then it is a model the engine can use
    from sbcore.response import natural_frequencies

    assert np.all(np.isfinite(natural_frequencies(damper)))


@FUZZ
@given(text=st.one_of(
    st.text(max_size=300),
    st.builds(lambda s, i, t: s[:i] + t + s[i:], st.just(json.dumps(BASE)),
              st.integers(0, 1500), st.text(max_size=30)),
    st.builds(lambda d: "[" * d + "]" * d, st.integers(1, 200_000))))
def test_model_text_raises_only_model_error(text, tmp_path):
    path = tmp_path / "m.json"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        load_damper(path)
    except ModelError:
        pass


_GOOD_CSV = None


def _good_csv() -> str:
    global _GOOD_CSV
    if _GOOD_CSV is None:
        from sbcore.recordings import format_steppedsine

        _GOOD_CSV = format_steppedsine(small_recording())
    return _GOOD_CSV


cells = st.one_of(st.floats().map(repr), st.integers().map(str), st.text(max_size=12),
                  st.sampled_from(["1e308", "-1e308", "9" * 400, "1e-320", "nan", "inf", "",
                                   "1,5", "0x10", "1e", "--1"]))


@FUZZ
@given(row=st.integers(0, 20), column=st.integers(0, 8), cell=cells,
       separator=st.sampled_from([",", ";", "\t"]))
def test_steppedsine_cells_raise_only_recording_error(row, column, cell, separator):
    lines = _good_csv().split("\n")
    data_rows = [i for i, line in enumerate(lines) if line and not line.startswith("#")][1:]
    i = data_rows[row % len(data_rows)]
    parts = lines[i].split(",")
    parts[column % len(parts)] = cell
    lines[i] = ",".join(parts)
    text = "\n".join(lines).replace(",", separator) if separator != "," else "\n".join(lines)
    try:
        rec = parse_steppedsine(text, "fuzz.csv")
    except RecordingError:
        return
    assert np.all(np.isfinite(rec.frequency_hz))


@FUZZ
@given(text=st.text(max_size=400))
def test_steppedsine_text_raises_only_recording_error(text):
    try:
        parse_steppedsine(text, "fuzz.csv")
    except RecordingError:
        pass


@FUZZ
@given(column=st.sampled_from(["time_s", "reference_m_s2", "acc1_m_s2", "frequency_hz"]),
       cell=cells)
def test_timehistory_csv_cells_raise_only_recording_error(column, cell, tmp_path):
    path = tmp_path / "th.csv"
    write_timehistory_csv(small_steps(samples=16), path, cell=cell, column=column)
    try:
        load_recording(path)
    except RecordingError:
        pass


properties = st.one_of(st.floats(), st.integers(-(2**63), 2**63 - 1), st.text(max_size=10),
                       st.booleans())


@settings(max_examples=max(EXAMPLES // 2, 1), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(frequency=properties, increment=properties,
       root=st.dictionaries(st.sampled_from(["test", "eccentricity_mm", "name"]), properties,
                            max_size=3))
def test_tdms_properties_raise_only_recording_error(frequency, increment, root, tmp_path):
    path = tmp_path / "run.tdms"
    write_tdms(small_steps(samples=16), path, frequency=frequency, increment=increment,
               root=root)
    try:
        load_recording(path)
    except RecordingError:
        pass


_UFF: dict[str, bytes] = {}


def _uff_bytes(kind: str, tmp_path: Path) -> bytes:
    if kind not in _UFF:
        path = tmp_path / f"src_{kind}.uff"
        if kind == "time":
            write_uff_timehistory(small_steps(count=1, samples=12), path)
        else:
            from sbcore.recordings import save_steppedsine_uff

            save_steppedsine_uff(small_recording(n=3), path)
        _UFF[kind] = path.read_bytes()
    return _UFF[kind]


@FUZZ
@given(kind=st.sampled_from(["time", "frf"]), position=st.integers(0, 10**6),
       junk=st.one_of(st.binary(max_size=20), st.sampled_from(
           [b"five", b"    -1\n", b"eccentricity_mm=five;", b"\n", b"9" * 30, b"nan"])),
       replace=st.booleans())
# found by this test in CI: a data set with more frequencies than values (IndexError)
@example(kind="frf", position=557414, junk=b"9" * 30, replace=False)
def test_uff_bytes_raise_only_recording_error(kind, position, junk, replace, tmp_path):
    data = _uff_bytes(kind, tmp_path)
    i = position % len(data)
    damaged = data[:i] + junk + data[i + (len(junk) if replace else 0):]
    path = tmp_path / "d.uff"
    path.write_bytes(damaged)
    try:
        load_recording(path)
    except RecordingError:
        pass


def _run(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else 2
    return code, err.getvalue()


values = st.one_of(st.floats().map(repr), st.integers().map(str), st.text(max_size=8),
                   st.sampled_from(["inf", "-inf", "nan", "1e308", "9" * 400, "1e-320", "0",
                                    "-1"]))


@FUZZ
@given(option=st.sampled_from(["--f-min", "--f-max", "--points"]), value=values)
def test_response_values_exit_0_or_2_without_traceback(option, value, tmp_path):
    argv = ["response", str(SAMPLE), "--points", "11", option, value,
            "--out", str(tmp_path / "r.csv")]
    code, err = _run(argv)
    assert code in (0, 2), err
    assert "Traceback" not in err
    if code == 2:
        assert len([line for line in err.splitlines() if "error" in line or
                    line.startswith("sbcore:")]) == 1, err


@settings(max_examples=max(EXAMPLES // 2, 1), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(option=st.sampled_from(["--fix", "--free", "--population", "--band", "--seed"]),
       value=values, other=values)
def test_fit_values_exit_0_or_2_without_traceback(option, value, other, tmp_path):
    data = tmp_path / "rec.csv"
    if not data.exists():
        from sbcore.recordings import save_steppedsine

        save_steppedsine(small_recording(), data)
    ei = "large.bending_stiffness_Nm2"
    text = {"--fix": f"{ei}={value}", "--free": f"{ei}={value}:{other}",
            "--band": f"{value}:{other}"}.get(option, value)
    argv = ["fit", str(SAMPLE), str(data), "--out", str(tmp_path / "r.json"), "--quiet",
            "--generations", "0", "--population", "8", option, text]
    code, err = _run(argv)
    assert code in (0, 2), err
    assert "Traceback" not in err


def test_typed_errors_are_input_errors():
    assert issubclass(ModelError, InputError) and issubclass(RecordingError, InputError)
