"""The batch manifest: what a good one becomes, and every malformed one refused with its
row (line) and column — exit 2 on the command line, before any job runs."""

from __future__ import annotations

import json

import pytest

from sbcore.batch import ManifestError, load_manifest, manifest_from_folders
from sbcore.batch.kinds import parse_job_args
from sbcore.cli import main

from .campaign import SAMPLE, make_lot

HEADER = "job,kind,model,recordings,options\n"


def _write(tmp_path, text, name="m.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_a_good_manifest_resolves_paths_and_options(tmp_path):
    manifest = load_manifest(make_lot(tmp_path))
    assert len(manifest.jobs) == 16
    assert manifest.job("c_shaker").model is None
    j = manifest.job("f_table")
    assert j.kind == "fit" and j.model == tmp_path / "models" / "sample_half_model.json"
    assert j.recordings == (str(tmp_path / "lot2" / "*.csv"),)
    assert j.options["free"] == ["large.bending_stiffness_Nm2=1:3"] and j.options["table"]
    assert manifest.job("d_slow").recordings == (str(tmp_path / "lot1/*.csv"),
                                                 str(tmp_path / "lot2/*.csv"))
    assert manifest.job("r_half").options == {} and manifest.job("r_half").recordings == ()
    args = parse_job_args("fit", j.options, "M.json", ["a.csv"], "OUT")
    assert args.seed == 2 and args.population == 6 and args.table == "OUT/TABLE.csv"
    assert args.free == ["large.bending_stiffness_Nm2=1:3"] and args.out == "OUT/RESULT.json"


def test_comments_blank_lines_and_json_manifests(tmp_path):
    csv = _write(tmp_path, "# a lot\n\n" + HEADER + "# first\nr1,response,m.json,,\n")
    assert [j.name for j in load_manifest(csv).jobs] == ["r1"]
    js = _write(tmp_path, json.dumps({"format": "sbcore-batch/1", "jobs": [
        {"job": "a", "kind": "fit", "model": "m.json", "recordings": ["x/*.csv", "y.csv"],
         "options": {"seed": 3, "per-recording": "large.eta_i_rad_s"}},
        {"job": "b", "kind": "response", "model": "m.json"}]}), "m.json")
    m = load_manifest(js)
    assert m.job("a").recordings == (str(tmp_path / "x/*.csv"), str(tmp_path / "y.csv"))
    args = parse_job_args("fit", m.job("a").options, "M", ["r"], "O")
    assert args.per_recording == ["large.eta_i_rad_s"]
    # NAME=VALUE options as objects; null is the command's default
    args = parse_job_args("fit", {"free": {"large.bending_stiffness_Nm2": [1, 3],
                                           "large.eta_i_rad_s": None},
                                  "fix": {"large.mass_kg": 0.8}, "seed": None}, "M", ["r"], "O")
    assert args.free == ["large.bending_stiffness_Nm2=1:3", "large.eta_i_rad_s"]
    assert args.fix == ["large.mass_kg=0.8"] and args.seed is None


@pytest.mark.parametrize("text, line, column, fragment", [
    ("job,kind,model\n", None, None, "no jobs"),
    ("job,model,recordings\na,m.json,x.csv\n", 1, None, "missing column 'kind'"),
    (HEADER + "a,fit,m.json,x.csv,\na,fit,m.json,y.csv,\n", 3, "job", "used twice"),
    (HEADER + "a b,fit,m.json,x.csv,\n", 2, "job", "letters, digits"),
    (HEADER + ",fit,m.json,x.csv,\n", 2, "job", "job is empty"),
    (HEADER + "a,fitt,m.json,x.csv,\n", 2, "kind", "unknown kind 'fitt'"),
    (HEADER + "a,fit,,x.csv,\n", 2, "model", "model is empty"),
    (HEADER + "a,characteristic,,,\n", 2, "recordings", "needs recordings"),
    (HEADER + 'a,characteristic,,x.csv,"{""model"": ""m.json""}"\n', 2, "options",
     "not an option"),
    (HEADER + "a,fit,m.json,,\n", 2, "recordings", "needs recordings"),
    (HEADER + "a,response,m.json,x.csv,\n", 2, "recordings", "takes no recordings"),
    (HEADER + "a,fit,m.json,x.csv;;y.csv,\n", 2, "recordings", "empty entry"),
    (HEADER + 'a,fit,m.json,x.csv,"{seed: 1}"\n', 2, "options", "not valid JSON"),
    (HEADER + 'a,fit,m.json,x.csv,"[1]"\n', 2, "options", "JSON object"),
    (HEADER + 'a,fit,m.json,x.csv,"{""sed"": 1}"\n', 2, "options", "not an option of 'fit'"),
    (HEADER + 'a,fit,m.json,x.csv,"{""seed"": ""one""}"\n', 2, "options", "invalid int"),
    (HEADER + 'a,fit,m.json,x.csv,"{""out"": ""r.json""}"\n', 2, "options", "the batch writes"),
    (HEADER + 'a,fit,m.json,x.csv,"{""nonlinear"": 1}"\n', 2, "options", "is a flag"),
    (HEADER + 'a,fit,m.json,x.csv,"{""objective"": ""cubic""}"\n', 2, "options", "invalid choice"),
    (HEADER + "r,response,m.json,,\na,fit,m.json,x.csv,{,}\n", 3, None, "6 cells"),
])
def test_malformed_manifests_name_line_and_column(tmp_path, capsys, text, line, column,
                                                  fragment):
    path = _write(tmp_path, text)
    with pytest.raises(ManifestError) as err:
        load_manifest(path)
    assert err.value.file == str(path) and err.value.line == line
    assert err.value.column == column
    assert fragment in str(err.value)
    assert main(["batch", str(path), "--out", str(tmp_path / "out")]) == 2
    message = capsys.readouterr().err
    assert (line is None or f"line {line}" in message) and fragment in message and "Traceback" not in message
    assert not (tmp_path / "out").exists()  # nothing ran


def test_malformed_json_manifest_names_the_job_and_field(tmp_path):
    path = _write(tmp_path, json.dumps({"jobs": [{"job": "a", "kind": "fit", "model": "m",
                                                  "recordings": "x", "options": {"seed": -1.5}}]}),
                  "m.json")
    with pytest.raises(ManifestError) as err:
        load_manifest(path)
    assert err.value.field == "jobs[0].options" and "invalid int" in str(err.value)
    with pytest.raises(ManifestError, match="format"):
        load_manifest(_write(tmp_path, '{"format": "sbcore-batch/9", "jobs": []}', "n.json"))
    with pytest.raises(ManifestError, match="not found"):
        load_manifest(tmp_path / "absent.csv")


def test_manifest_from_folders_round_trips_through_csv(tmp_path):
    make_lot(tmp_path)
    m = manifest_from_folders(tmp_path / "models" / "sample_half_model.json",
                              [tmp_path / "lot1", tmp_path / "lot2", tmp_path / "models"],
                              kind="diagnose", options={"seed": 4})
    assert [j.name for j in m.jobs] == ["lot1", "lot2"]  # models/ has no CSV
    m.to_csv(tmp_path / "built.csv")
    back = load_manifest(tmp_path / "built.csv")
    assert [(j.name, j.kind, j.model, j.recordings, dict(j.options)) for j in back.jobs] == \
        [(j.name, j.kind, j.model, j.recordings, dict(j.options)) for j in m.jobs]
    assert "lot1/*.csv" in (tmp_path / "built.csv").read_text()  # relative paths
    assert SAMPLE.is_dir()
