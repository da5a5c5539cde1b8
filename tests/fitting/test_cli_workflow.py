"""``sbcore fit`` and the paper's per-eccentricity workflow."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from sbcore.cli import main
from sbcore.fitting.workflow import paper_table, parameter_curves
from sbcore.modelfile import save_damper
from sbcore.recordings import save_steppedsine

from .synthetic import ECCENTRICITIES_MM, half_model, synthetic_recording

EI, ETA = "large.bending_stiffness_Nm2", "large.eta_i_rad_s"
# the paper's Table 1, linear rows: EI and eta_i per eccentricity
PAPER_EI = (1.90, 1.74, 1.65, 1.52, 1.43)
PAPER_ETA = (9.82, 6.21, 4.40, 2.94, 2.56)


@pytest.fixture(scope="module")
def amplitude_dependent_campaign():
    """Each eccentricity recorded on a model with the paper's fitted values."""
    rng = np.random.default_rng(17)
    return [synthetic_recording(half_model(ei, eta, elements=8), rng, eccentricity_mm=e,
                                source=f"cam_{i}.csv")
            for i, (e, ei, eta) in enumerate(zip(ECCENTRICITIES_MM, PAPER_EI, PAPER_ETA,
                                                 strict=True))]


@pytest.fixture
def files(tmp_path, amplitude_dependent_campaign):
    model = tmp_path / "model.json"
    save_damper(half_model(elements=8), model)
    data = []
    for rec in amplitude_dependent_campaign:
        path = tmp_path / rec.source
        save_steppedsine(rec, path)
        data.append(str(path))
    return str(model), data


def test_paper_table_recovers_each_level(amplitude_dependent_campaign):
    table = paper_table(half_model(elements=8), amplitude_dependent_campaign, seed=1)
    assert [r.eccentricity_mm for r in table.rows] == list(ECCENTRICITIES_MM)
    for row, ei, eta in zip(table.rows, PAPER_EI, PAPER_ETA, strict=True):
        assert row.model == "linear"
        assert row.parameters[EI] == pytest.approx(ei, rel=0.02)
        assert row.parameters[ETA] == pytest.approx(eta, rel=0.05)
        assert 0 < row.absolute_error < 0.2
    curves = {c.name: c for c in parameter_curves(table)}
    # both fall with the base displacement (paper Fig. 7)
    assert curves[EI].exponent < 0 and curves[ETA].exponent < 0
    np.testing.assert_allclose(curves[EI].evaluate(np.array(ECCENTRICITIES_MM)), PAPER_EI,
                               rtol=0.06)
    text = table.to_csv_text().splitlines()
    assert text[0].startswith("recording,test,eccentricity_mm,model,absolute_error,cost,")
    assert len(text) == 6


def test_cli_fit_writes_result(files, tmp_path, capsys):
    model, data = files
    out = tmp_path / "result.json"
    table = tmp_path / "table.csv"
    rc = main(["fit", model, *data, "--out", str(out), "--seed", "2",
               "--per-recording", EI, "--per-recording", ETA, "--table", str(table)])
    assert rc == 0
    err = capsys.readouterr().err
    assert "gen" in err and "cost" in err  # progress on stderr
    res = json.loads(out.read_text())
    assert res["format"] == "sbcore-fit/1" and res["seed"] == 2
    for i, (ei, eta) in enumerate(zip(PAPER_EI, PAPER_ETA, strict=True)):
        assert res["parameters"][f"{EI}[cam_{i}]"] == pytest.approx(ei, rel=0.02)
        assert res["parameters"][f"{ETA}[cam_{i}]"] == pytest.approx(eta, rel=0.05)
    rows = list(csv.DictReader(table.open()))
    assert [float(r["eccentricity_mm"]) for r in rows] == list(ECCENTRICITIES_MM)
    assert float(rows[0][EI]) == pytest.approx(PAPER_EI[0], rel=0.02)


def test_cli_free_option_and_same_seed(files, tmp_path):
    model, data = files
    outs = [tmp_path / "a.json", tmp_path / "b.json"]
    for out in outs:
        assert main(["fit", model, data[1], "--out", str(out), "--seed", "7", "--quiet",
                     "--free", f"{EI}=1.0:3.0", "--free", f"{ETA}=1:20"]) == 0
    a, b = (json.loads(o.read_text()) for o in outs)
    assert a["parameters"] == b["parameters"]
    assert a["parameters"][EI] == pytest.approx(PAPER_EI[1], rel=0.02)


def test_cli_per_eccentricity_table_and_curves(files, tmp_path):
    model, data = files
    table, curves = tmp_path / "t1.csv", tmp_path / "fig7.csv"
    assert main(["fit", model, *data, "--out", str(tmp_path / "r.json"), "--seed", "1",
                 "--quiet", "--per-eccentricity", "--table", str(table),
                 "--curves", str(curves)]) == 0
    rows = list(csv.DictReader(table.open()))
    assert len(rows) == 5 and {r["model"] for r in rows} == {"linear"}
    crows = list(csv.DictReader(curves.open()))
    assert {r["parameter"] for r in crows} == {EI, ETA}
    assert {r["kind"] for r in crows} == {"fitted", "curve"}


@pytest.mark.parametrize(
    "extra",
    [
        ["--free", f"{EI}=3:1"],
        ["--free", "large.nothing=1:2"],
        ["--free", f"{EI}=a:b"],
        ["--fix", f"{ETA}=x"],
        ["--band", "9:5"],
        ["--per-recording", "large.mass_kg"],
    ],
)
def test_cli_bad_input_exits_2(files, tmp_path, capsys, extra):
    model, data = files
    rc = main(["fit", model, data[0], "--out", str(tmp_path / "r.json"), "--quiet", *extra])
    assert rc == 2
    err = capsys.readouterr().err
    assert err.startswith("sbcore:") and "Traceback" not in err
    assert not (tmp_path / "r.json").exists()


def test_cli_reads_every_recording_kind_the_gui_opens(tmp_path):
    """UFF, a time-history CSV and a folder of them: the same fit as their stepped-sine CSV."""
    from sbcore.recordings import save_steppedsine_uff
    from sbcore.recordings.timewriter import write_timehistory_csv
    from sbcore.testing import time_histories

    truth = half_model(1.7, 5.0)
    rng = np.random.default_rng(4)
    recs = [synthetic_recording(truth, rng, eccentricity_mm=e, source=f"e{i}.csv")
            for i, e in enumerate((0.5, 1.5))]
    model = tmp_path / "model.json"
    save_damper(half_model(), model)
    uff = tmp_path / "e0.uff"
    save_steppedsine_uff(recs[0], uff)
    folder = tmp_path / "th"
    folder.mkdir()
    write_timehistory_csv(time_histories(recs[1], rng=5), str(folder / "e1_th.csv"),
                          test="cam", eccentricity_mm=1.5)
    out = tmp_path / "r.json"
    assert main(["fit", str(model), str(uff), str(folder), "--out", str(out), "--seed", "1",
                 "--quiet"]) == 0
    r = json.loads(out.read_text())
    assert r["recordings"] == ["e0", "th"]
    assert r["parameters"][EI] == pytest.approx(1.7, rel=0.02)
    assert r["parameters"][ETA] == pytest.approx(5.0, rel=0.05)
    report = tmp_path / "REPORT.json"
    assert main(["diagnose", str(model), str(uff), "--report", str(report), "--seed", "1",
                 "--quiet"]) == 0
    assert json.loads(report.read_text())["verdict"] == "none"
    assert (report.stat().st_mode & 0o777) == 0o666 & ~_umask()
    bad = tmp_path / "model.xyz"
    bad.write_text("x")
    assert main(["fit", str(model), str(bad), "--out", str(out)]) == 2


def _umask() -> int:
    import os

    mask = os.umask(0)
    os.umask(mask)
    return mask
