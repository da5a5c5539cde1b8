"""Every bad input of spec/formats.md §2 (and more) is refused with its own message naming the
file, the line and the column — by the loader, by ``sbcore.cli.main`` (exit 2) and by
``python -m sbcore info`` (message on stderr, no traceback)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from sbcore.cli import main
from sbcore.errors import RecordingError
from sbcore.recordings import load_steppedsine

HEAD = "# format: sbcore-steppedsine/1\n# test: shaker\n"
COLS = "frequency_hz,base_acc_amp_m_s2,acc1_amp_m_s2,acc1_phase_deg"


def body(*rows: str, head: str = HEAD, cols: str = COLS) -> str:
    return head + cols + "\n" + "".join(r + "\n" for r in rows)


# (id, content, expected message fragment, line, column)
BAD: list[tuple[str, str | bytes, str, int | None, str | None]] = [
    ("missing_frequency_column",
     body("1,0.6,-1", cols="base_acc_amp_m_s2,acc1_amp_m_s2,acc1_phase_deg"),
     "missing required column", 3, "frequency_hz"),
    ("missing_base_column",
     body("5,0.6,-1", cols="frequency_hz,acc1_amp_m_s2,acc1_phase_deg"),
     "missing required column", 3, "base_acc_amp_m_s2"),
    ("case_wrong_column", body("5,1,0.6,-1", cols="Frequency_Hz,base_acc_amp_m_s2,"
                                                    "acc1_amp_m_s2,acc1_phase_deg"),
     "case-sensitive", 3, "frequency_hz"),
    ("amplitude_without_phase", body("5,1,0.6", cols="frequency_hz,base_acc_amp_m_s2,"
                                                      "acc1_amp_m_s2"),
     "no phase column 'acc1_phase_deg'", 3, "acc1_amp_m_s2"),
    ("phase_without_amplitude", body("5,1,-1", cols="frequency_hz,base_acc_amp_m_s2,"
                                                     "acc1_phase_deg"),
     "phase column has no amplitude column", 3, "acc1_phase_deg"),
    ("force_amp_without_phase", body("5,1,0.6,-1,2", cols=COLS + ",force_amp_N"),
     "'force_amp_N' without 'force_phase_deg'", 3, "force_amp_N"),
    ("no_channels", body("5,1", cols="frequency_hz,base_acc_amp_m_s2"),
     "no channel columns", 3, None),
    ("duplicate_column", body("5,1,0.6,-1,0.7", cols=COLS + ",acc1_amp_m_s2"),
     "duplicate column name", 3, "acc1_amp_m_s2"),
    ("empty_column_name", body("5,1,0.6,-1,3", cols=COLS + ",,x"),
     "has no name", 3, None),
    ("non_numeric_cell", body("5,1,0.6,-1", "6,1,abc,-1"), "not a number: 'abc'", 5,
     "acc1_amp_m_s2"),
    ("empty_cell", body("5,1,,-1"), "empty cell", 4, "acc1_amp_m_s2"),
    ("nan_value", body("5,1,0.6,-1", "6,1,0.7,nan"), "NaN value", 5, "acc1_phase_deg"),
    ("infinite_value", body("5,inf,0.6,-1"), "infinite value", 4, "base_acc_amp_m_s2"),
    ("overflowing_value", body("5,1,1e999,-1"), "overflows to infinity", 4, "acc1_amp_m_s2"),
    ("duplicate_frequency", body("5,1,0.6,-1", "6,1,0.6,-1", "6,1,0.6,-1"),
     "duplicate frequency 6 Hz (also on line 5)", 6, "frequency_hz"),
    ("non_monotonic_frequency", body("5,1,0.6,-1", "6,1,0.6,-1", "5.5,1,0.6,-1"),
     "not monotonic: 5.5 Hz after 6 Hz", 6, "frequency_hz"),
    ("non_monotonic_sweep_down", body("7,1,0.6,-1", "6,1,0.6,-1", "6.5,1,0.6,-1"),
     "starts decreasing", 6, "frequency_hz"),
    ("zero_frequency", body("0,1,0.6,-1", "1,1,0.6,-1"), "frequency must be positive", 4,
     "frequency_hz"),
    ("negative_amplitude", body("5,1,0.6,-1", "6,1,-0.7,-1"), "negative amplitude -0.7", 5,
     "acc1_amp_m_s2"),
    ("negative_force_amplitude", body("5,1,0.6,-1,-2,3", cols=COLS + ",force_amp_N,"
                                                                 "force_phase_deg"),
     "negative amplitude -2", 4, "force_amp_N"),
    ("zero_base_acceleration", body("5,1,0.6,-1", "6,0,0.6,-1"), "zero base acceleration", 5,
     "base_acc_amp_m_s2"),
    ("ragged_row_short", body("5,1,0.6,-1", "6,1,0.6"), "ragged row: 3 cells", 5,
     "acc1_phase_deg"),
    ("ragged_row_long", body("5,1,0.6,-1,9"), "extra cell '9'", 4, "acc1_phase_deg"),
    ("unknown_format_version", body("5,1,0.6,-1", head="# format: sbcore-steppedsine/2\n"),
     "unknown format version 'sbcore-steppedsine/2'", 1, None),
    ("other_format", body("5,1,0.6,-1", head="# format: sbcore-damper/1\n"),
     "not a stepped-sine file", 1, None),
    ("bad_test_kind", body("5,1,0.6,-1", head="# test: drop-tower\n"),
     "test must be 'cam' or 'shaker'", 1, None),
    ("bad_eccentricity", body("5,1,0.6,-1", head="# test: cam\n# eccentricity_mm: half\n"),
     "eccentricity_mm must be a number", 2, None),
    ("negative_eccentricity", body("5,1,0.6,-1", head="# test: cam\n# eccentricity_mm: -1\n"),
     "eccentricity_mm must be positive", 2, None),
    ("conflicting_metadata", body("5,1,0.6,-1", head="# test: cam\n# test: shaker\n"),
     "given twice", 2, None),
    ("no_data_rows", body(), "no data rows", 3, None),
    ("only_comments", "# format: sbcore-steppedsine/1\n# just a note\n", "no header line",
     None, None),
    ("empty_file", "", "the file is empty", None, None),
    ("binary_file", b"PK\x03\x04\x00\x00binary", "binary data", 1, None),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_loader_refuses_with_file_line_column(write, case):
    _, content, fragment, line, column = case
    path = write(content)
    with pytest.raises(RecordingError) as info:
        load_steppedsine(path)
    error = info.value
    assert fragment in error.message
    assert error.file == str(path)
    assert error.line == line
    assert error.column == column
    text = str(error)
    assert text.startswith(str(path))
    if line is not None:
        assert f"line {line}" in text
    if column is not None:
        assert f"column '{column}'" in text


def test_at_least_fifteen_kinds():
    assert len({c[2] for c in BAD}) >= 15


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_cli_info_exit_2_with_message(write, capsys, case):
    _, content, fragment, line, _ = case
    path = write(content)
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err
    assert fragment in err and str(path) in err
    assert "Traceback" not in err


def test_missing_file_and_folder(tmp_path, capsys):
    assert main(["info", str(tmp_path / "nope.csv")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["info", str(tmp_path)]) == 2
    assert "folder holds no .csv" in capsys.readouterr().err


def _run_module(*args: str) -> subprocess.CompletedProcess:
    root = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONPATH": str(root) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, "-m", "sbcore", *args], capture_output=True,
                          text=True, env=env, cwd=root, check=False)


@pytest.mark.parametrize("name", ["non_numeric_cell", "ragged_row_short",
                                  "unknown_format_version", "binary_file"])
def test_subprocess_info_bad_file(write, name):
    _, content, fragment, _, _ = next(c for c in BAD if c[0] == name)
    path = write(content)
    result = _run_module("info", str(path))
    assert result.returncode == 2
    assert fragment in result.stderr and str(path) in result.stderr
    assert "Traceback" not in result.stderr


def test_subprocess_info_good_file(write):
    from .conftest import GOOD

    result = _run_module("info", str(write(GOOD)))
    assert result.returncode == 0, result.stderr
    assert "test: cam, eccentricity 0.5 mm" in result.stdout
    assert "sweep: up, 3 steps" in result.stdout
    assert "channels: acc1, acc2; force" in result.stdout
