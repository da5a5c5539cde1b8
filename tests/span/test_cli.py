"""``sbcore span``: the SPAN.csv contract, the position sweep, the PDF, exit 2."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from sbcore.cli import main
from sbcore.resources import resource_path

ROOT = Path(__file__).resolve().parents[2]
MODEL = str(ROOT / "sample_data" / "sample_damper.json")
ASTER = str(resource_path("conductors", "aster570.json"))
SPEC_COLUMNS = ["frequency_hz", "wind_speed_m_s", "y_over_d_bare", "y_over_d", "damper_power_W",
                "yb_pkpk_m", "strain_pkpk_microstrain_bare", "strain_pkpk_microstrain", "margin"]


def test_span_csv_sweep_and_report(tmp_path, aster, sample_damper):
    from sbcore.span import solve_span

    out = tmp_path / "SPAN.csv"
    pdf = tmp_path / "SPAN.pdf"
    assert main(["span", MODEL, ASTER, "--out", str(out), "--report", str(pdf),
                 "--positions", "0.5:2.5:0.5"]) == 0
    rows = list(csv.DictReader(out.open()))
    assert list(rows[0])[: len(SPEC_COLUMNS)] == SPEC_COLUMNS
    assert len(rows) == len(aster.frequency_hz)
    r = solve_span(aster, sample_damper)
    np.testing.assert_allclose([float(x["y_over_d"]) for x in rows], r.y_over_d, rtol=1e-5)
    np.testing.assert_allclose([float(x["strain_pkpk_microstrain"]) for x in rows], r.strain_pkpk, rtol=1e-5)
    sweep = list(csv.DictReader((tmp_path / "SPAN_positions.csv").open()))
    assert [float(x["position_m"]) for x in sweep] == [0.5, 1.0, 1.5, 2.0, 2.5]
    assert pdf.read_bytes().startswith(b"%PDF")


def test_no_balance_leaves_empty_cells(tmp_path):
    d = json.loads(Path(ASTER).read_text())
    d["wind"] = {"model": "diana_falco"}
    d["self_damping"] = {"model": "power_law", "k": 1e6, "l": 1.0, "m": 5.0, "n": 2.0}
    cond = tmp_path / "c.json"
    cond.write_text(json.dumps(d))
    out = tmp_path / "SPAN.csv"
    assert main(["span", MODEL, str(cond), "--out", str(out)]) == 0
    row = next(csv.DictReader(out.open()))
    assert row["y_over_d"] == "" and row["strain_pkpk_microstrain"] == "" and row["margin"] == ""
    assert row["wind_speed_m_s"] != ""


def test_bad_input_exits_2_with_the_file_and_field(tmp_path, capsys):
    d = json.loads(Path(ASTER).read_text())
    del d["span_m"]
    cond = tmp_path / "c.json"
    cond.write_text(json.dumps(d))
    assert main(["span", MODEL, str(cond), "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert str(cond) in err and "span_m" in err and "Traceback" not in err
    assert main(["span", MODEL, ASTER, "--out", str(tmp_path / "o.csv"), "--positions", "1:x"]) == 2
    assert main(["span", MODEL, ASTER, "--out", str(tmp_path / "nope" / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert "o.csv" in err and ".tmp" not in err


def test_the_report_never_loads_qt(tmp_path):
    """sbcore must never import Qt: the PDF is drawn by matplotlib's object API."""
    import os
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from sbcore.cli import main\n"
        f"assert main(['span', {MODEL!r}, {ASTER!r}, '--out', {str(tmp_path / 's.csv')!r}, "
        f"'--report', {str(tmp_path / 's.pdf')!r}]) == 0\n"
        "assert not [m for m in sys.modules if m.startswith(('PySide6', 'PyQt', 'matplotlib.pyplot'))]\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "QtAgg"}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "s.pdf").read_bytes().startswith(b"%PDF")
