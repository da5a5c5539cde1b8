"""A small lot of damper campaigns for the batch tests: good ones from the sample project
and broken ones (bad recordings, bad model, a glob that matches nothing)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"

FAST_DIAGNOSE = {"seed": 1, "population": 6, "generations": 1, "linear_only": True}
FAST_FIT = {"seed": 2, "population": 6, "generations": 2}

GOOD = ("d_lot1", "d_lot2", "d_slow", "f_lot1", "f_lot2", "f_table", "r_full", "r_half",
        "c_shaker")
BAD = {  # job -> a fragment of its failure message
    "bad_ragged": "ragged row",
    "bad_number": "not a number",
    "bad_model": "length_m",
    "bad_glob": "matches no file",
    "bad_sensor": "acc9",
    "bad_empty": "empty.csv",
    "bad_two": "takes one recording, got 2",
}


def _corrupt(src: Path, dst: Path, line: int, edit) -> None:
    lines = src.read_text().splitlines()
    data_lines = [i for i, t in enumerate(lines) if t and not t.startswith("#")]
    k = data_lines[line]
    lines[k] = edit(lines[k])
    dst.write_text("\n".join(lines) + "\n")


def make_lot(root: Path) -> Path:
    """Write models/, lot1/, lot2/, broken/ under ``root`` and the manifest; return it."""
    (root / "models").mkdir()
    for name in ("sample_half_model.json", "sample_damper.json"):
        shutil.copy(SAMPLE / name, root / "models" / name)
    for lot, files in (("lot1", ("cam_0p5mm.csv", "cam_1p5mm.csv")),
                       ("lot2", ("cam_0p25mm.csv", "cam_1p25mm.csv"))):
        (root / lot).mkdir()
        for f in files:
            shutil.copy(SAMPLE / f, root / lot / f)
    (root / "shaker").mkdir()
    shutil.copy(SAMPLE / "shaker_0p1ms.csv", root / "shaker" / "shaker_0p1ms.csv")
    broken = root / "broken"
    broken.mkdir()
    src = SAMPLE / "cam_0p75mm.csv"
    _corrupt(src, broken / "ragged.csv", 5, lambda t: t + ",1.0")
    _corrupt(src, broken / "number.csv", 7, lambda t: ",".join(
        ["abc" if i == 1 else c for i, c in enumerate(t.split(","))]))
    _corrupt(src, broken / "sensor.csv", 0, lambda t: t)
    text = (broken / "sensor.csv").read_text().replace("acc2_amp", "acc9_amp").replace(
        "acc2_phase", "acc9_phase")
    (broken / "sensor.csv").write_text(text)
    (broken / "empty.csv").write_text("")
    model = json.loads((SAMPLE / "sample_half_model.json").read_text())
    model["arms"][0]["cable"]["length_m"] = -0.095
    (broken / "model.json").write_text(json.dumps(model))
    opts = lambda d: json.dumps(d).replace('"', '""')  # noqa: E731
    rows = [
        ("d_lot1", "diagnose", "models/sample_half_model.json", "lot1/cam_*.csv", FAST_DIAGNOSE),
        ("d_lot2", "diagnose", "models/sample_half_model.json", "lot2/*.csv", FAST_DIAGNOSE),
        ("d_slow", "diagnose", "models/sample_half_model.json", "lot1/*.csv;lot2/*.csv",
         {**FAST_DIAGNOSE, "population": 10, "generations": 8}),
        ("f_lot1", "fit", "models/sample_half_model.json", "lot1/*.csv", FAST_FIT),
        ("f_lot2", "fit", "models/sample_half_model.json", "lot2/cam_0p25mm.csv", FAST_FIT),
        ("f_table", "fit", "models/sample_half_model.json", "lot2/*.csv",
         {**FAST_FIT, "table": True, "free": ["large.bending_stiffness_Nm2=1:3"]}),
        ("r_full", "response", "models/sample_damper.json", "", {"points": 101}),
        ("r_half", "response", "models/sample_half_model.json", "", {}),
        ("bad_ragged", "fit", "models/sample_half_model.json", "broken/ragged.csv", FAST_FIT),
        ("bad_number", "diagnose", "models/sample_half_model.json", "broken/number.csv",
         FAST_DIAGNOSE),
        ("bad_model", "diagnose", "broken/model.json", "lot1/*.csv", FAST_DIAGNOSE),
        ("bad_glob", "fit", "models/sample_half_model.json", "lot3/*.csv", FAST_FIT),
        ("bad_sensor", "fit", "models/sample_half_model.json", "broken/sensor.csv", FAST_FIT),
        ("bad_empty", "fit", "models/sample_half_model.json", "broken/empty.csv", FAST_FIT),
        ("c_shaker", "characteristic", "", "shaker/shaker_0p1ms.csv", {"declared": "8.2"}),
        ("bad_two", "characteristic", "models/sample_damper.json", "lot1/*.csv", {}),
    ]
    lines = ["job,kind,model,recordings,options"]
    lines += [f'{j},{k},{m},{r},"{opts(o)}"' if o else f"{j},{k},{m},{r}," for j, k, m, r, o in rows]
    manifest = root / "manifest.csv"
    manifest.write_text("\n".join(lines) + "\n")
    return manifest
