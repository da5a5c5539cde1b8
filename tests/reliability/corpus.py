"""A hostile-input corpus for the ``sbcore`` command line and the API loaders.

:func:`build` writes small valid files of every format into a folder, then damaged
variants of them (huge and non-finite numbers, deep JSON, wrong types, special files),
and returns the command-line cases that use them.  Each case says which exit codes are
acceptable: 2 (bad input, one message, no traceback) for every hostile case.  The
truncation corpus (:func:`truncations`) cuts small files of every format at every byte.
"""

from __future__ import annotations

import copy
import json
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sbcore.modelfile import damper_to_dict, load_damper
from sbcore.recordings import SteppedSine, save_steppedsine, save_steppedsine_uff
from sbcore.recordings.timehistory import StepRecord

__all__ = ["Case", "build", "small_recording", "small_steps", "truncations", "write_tdms",
           "write_uff_timehistory", "write_timehistory_csv"]


@dataclass(frozen=True)
class Case:
    """One command line and the exit codes it may end with."""

    name: str
    argv: tuple[str, ...]
    codes: tuple[int, ...] = (2,)


def small_recording(n: int = 6) -> SteppedSine:
    """A tiny cam recording of the sample model's sensors (acc1, acc2)."""
    f = np.linspace(6.0, 11.0, n)
    base = 0.5 * (2 * np.pi * f) ** 2 * 1e-3
    t1 = 1.0 + 0.5 / (1 + ((f - 8.2) / 0.6) ** 2) * np.exp(-1j * 0.1 * (f - 6))
    t2 = 1.0 + 2.0 / (1 + ((f - 8.2) / 0.6) ** 2) * np.exp(-1j * 0.2 * (f - 6))
    return SteppedSine(frequency_hz=f, base_acc_amp_m_s2=base,
                       channels={"acc1": t1 * base, "acc2": t2 * base}, test="cam",
                       eccentricity_mm=0.5)


def small_steps(count: int = 2, samples: int = 40) -> list[StepRecord]:
    """Tiny time-history steps (10 cycles of a sine each, channel acc1)."""
    steps = []
    for k in range(count):
        f = 6.0 + k
        t = np.arange(samples) * (10.0 / f) / samples
        ref = 2.0 * np.cos(2 * np.pi * f * t)
        steps.append(StepRecord(t, ref, {"acc1": 1.5 * np.cos(2 * np.pi * f * t - 0.3)}, None,
                                f, label=f"step {k + 1}"))
    return steps


def write_timehistory_csv(steps: list[StepRecord], path: Path, *, cell: str | None = None,
                          column: str = "acc1_m_s2") -> None:
    """Write a small ``sbcore-timehistory/1`` file; ``cell`` replaces one value of ``column``."""
    header = ["step", "frequency_hz", "time_s", "reference_m_s2", "acc1_m_s2"]
    lines = ["# format: sbcore-timehistory/1", "# test: shaker", ",".join(header)]
    for k, s in enumerate(steps, start=1):
        for j in range(s.time_s.size):
            row = [str(k), repr(s.frequency_hz), repr(float(s.time_s[j])),
                   repr(float(s.reference_m_s2[j])), repr(float(s.channels["acc1"][j]))]
            if cell is not None and k == 1 and j == 3:
                row[header.index(column)] = cell
            lines.append(",".join(row))
    path.write_text("\n".join(lines) + "\n")


def write_tdms(steps: list[StepRecord], path: Path, *, frequency: object = None,
               increment: object = None, root: dict | None = None) -> None:
    """Write steps as NI TDMS, one group per step; override the first group's frequency_hz
    or the reference channel's wf_increment with any property value."""
    from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

    with TdmsWriter(str(path)) as writer:
        writer.write_segment([RootObject(root if root is not None else {"test": "shaker"})])
        for i, s in enumerate(steps):
            dt = float(s.time_s[1] - s.time_s[0])
            group = {"frequency_hz": s.frequency_hz if (frequency is None or i) else frequency}
            props = {"wf_increment": dt if (increment is None or i) else increment}
            writer.write_segment([GroupObject(f"s{i}", group),
                                  ChannelObject(f"s{i}", "reference", s.reference_m_s2, props),
                                  ChannelObject(f"s{i}", "acc1", s.channels["acc1"])])


def write_uff_timehistory(steps: list[StepRecord], path: Path, *,
                          frequency: float | None = None) -> None:
    """Write steps as UFF 58 time responses (function type 1)."""
    from sbcore.recordings.uff import dataset_58, write_uff_sets

    sets = []
    for k, s in enumerate(steps, start=1):
        for name, y in (("reference", s.reference_m_s2), ("acc1", s.channels["acc1"])):
            sets.append(dataset_58(
                func_type=1, load_case_id=k, rsp_ent_name=name, id1=name, id2="test=shaker",
                z_axis_value=s.frequency_hz if (frequency is None or k > 1) else frequency,
                abscissa_spec_data_type=17, abscissa_axis_units_lab="s",
                ordinate_spec_data_type=12, orddenom_spec_data_type=0,
                x=s.time_s, data=y, abscissa_spacing=1, abscissa_min=float(s.time_s[0]),
                abscissa_inc=float(s.time_s[1] - s.time_s[0])))
    write_uff_sets(path, sets)


def _set(d: dict, dotted: str, value: object) -> dict:
    out = copy.deepcopy(d)
    node = out
    keys = dotted.replace("]", "").replace("[", ".").split(".")
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node[k]
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return out


def _models(folder: Path, base: dict) -> dict[str, Path]:
    """Damaged model files, by name."""
    out: dict[str, Path] = {}

    def put(name: str, text: str | bytes) -> None:
        p = folder / f"model_{name}.json"
        if isinstance(text, bytes):
            p.write_bytes(text)
        else:
            p.write_text(text)
        out[name] = p

    numbers = {
        "1e308": "1e308", "-1e308": "-1e308", "400digits": "1" + "0" * 400,
        "5000digits": "9" * 5000, "1e-308": "1e-308", "nan": "NaN", "inf": "Infinity",
        "neg": "-1", "zero": "0", "string": '"five"', "null": "null", "list": "[1]",
        "true": "true", "obj": "{}",
    }
    fields = ["arms[0].cable.length_m", "arms[0].cable.bending_stiffness_Nm2",
              "arms[0].cable.mass_per_length_kg_m", "arms[0].weight.mass_kg",
              "arms[0].weight.cg_offset_m", "arms[0].weight.inertia_cg_kg_m2",
              "arms[0].cable.damping.eta_i_rad_s", "clamp.mass_kg",
              "clamp.rotational_stiffness_Nm_per_rad", "clamp.rotational_inertia_kg_m2",
              "sensors[0].position_m", "sensors[0].mass_kg", "arms[0].cable.elements"]
    marker = "__VALUE__"
    for field in fields:
        template = json.dumps(_set(base, field, marker))
        for label, literal in numbers.items():
            put(f"{field}={label}", template.replace(f'"{marker}"', literal))
    for label, literal in {"10000": "10000", "1e6": "1000000", "1e308f": "1e308",
                           "2.5": "2.5"}.items():
        put(f"elements={label}", json.dumps(base).replace('"elements": 8',
                                                            f'"elements": {literal}'))
    put("deep_list", "[" * 100_000 + "]" * 100_000)
    put("deep_object", '{"a":' * 50_000 + "1" + "}" * 50_000)
    put("deep_in_field", json.dumps(base).replace('"name": "large"', '"name": ' + "[" * 30_000
                                                  + "]" * 30_000))
    put("latin1", json.dumps(base).replace("large half", "gro\u00dfe").encode("latin-1"))
    put("binary", bytes(range(256)) * 4)
    put("empty", "")
    put("top_list", "[]")
    put("top_string", '"sbcore-damper/1"')
    put("truncated", json.dumps(base)[:200])
    put("utf16", json.dumps(base).encode("utf-16"))
    put("surrogate", json.dumps(base).replace('"large"', '"\\ud800"'))
    put("name_long", json.dumps(_set(base, "name", "x" * 1_000_000)))
    put("sensors_many", json.dumps(_set(base, "sensors", [
        {"name": f"s{i}", "arm": "large", "position_m": 0.01} for i in range(20000)])))
    sparse = folder / "model_sparse_huge.json"
    with sparse.open("wb") as fh:
        fh.truncate(3 << 30)  # 3 GiB of holes: refused by size, never read
    out["sparse_huge"] = sparse
    return out


def _recordings(folder: Path, rec: SteppedSine) -> dict[str, Path]:
    """Damaged stepped-sine CSV files, by name."""
    out: dict[str, Path] = {}
    good = folder / "rec_good.csv"
    save_steppedsine(rec, good)
    lines = good.read_text().split("\n")
    header_at = next(i for i, line in enumerate(lines) if line.startswith("frequency_hz"))
    header = lines[header_at].split(",")
    for column in header:
        for label, cell in {"1e308": "1e308", "-1e308": "-1e308", "400digits": "9" * 400,
                            "1e309": "1e309", "1e-320": "1e-320", "nan": "nan",
                            "five": "five", "empty": "", "huge_text": "1" * 100_000}.items():
            bad = list(lines)
            cells = bad[header_at + 2].split(",")
            cells[header.index(column)] = cell
            bad[header_at + 2] = ",".join(cells)
            p = folder / f"rec_{column}={label}.csv"
            p.write_text("\n".join(bad))
            out[f"{column}={label}"] = p
    allbig = list(lines)
    for i in range(header_at + 1, len(allbig)):
        if allbig[i]:
            cells = allbig[i].split(",")
            allbig[i] = ",".join([cells[0]] + ["1e308"] * (len(cells) - 1))
    p = folder / "rec_all_1e308.csv"
    p.write_text("\n".join(allbig))
    out["all_1e308"] = p
    one = folder / "rec_one_row.csv"
    one.write_text("\n".join(lines[: header_at + 2]) + "\n")
    out["one_row"] = one
    wide = folder / "rec_wide.csv"
    wide.write_text(",".join(f"c{i}" for i in range(200_000)) + "\n" + ",".join(
        ["1"] * 200_000) + "\n")
    out["wide"] = wide
    for name, data in {"binary": bytes(range(256)) * 8, "nul": b"frequency_hz\x00\n",
                       "empty": b"", "only_comments": b"# a\n# b\n",
                       "long_line": b"frequency_hz," + b"9" * 5_000_000 + b"\n1,2\n"}.items():
        p = folder / f"rec_{name}.csv"
        p.write_bytes(data)
        out[name] = p
    sparse = folder / "rec_sparse_huge.csv"
    with sparse.open("wb") as fh:
        fh.truncate(3 << 30)
    out["sparse_huge"] = sparse
    return out


def _timehistories(folder: Path) -> dict[str, Path]:
    out: dict[str, Path] = {}
    steps = small_steps()
    for column in ("time_s", "reference_m_s2", "acc1_m_s2", "frequency_hz"):
        for label, cell in {"1e308": "1e308", "400digits": "9" * 400, "nan": "nan",
                            "-1e308": "-1e308"}.items():
            p = folder / f"th_{column}={label}.csv"
            write_timehistory_csv(steps, p, cell=cell, column=column)
            out[f"csv:{column}={label}"] = p
    for label, value in {"five": "five", "inf": float("inf"), "nan": float("nan"),
                         "-1": -1.0, "1e308": 1e308, "0": 0.0, "huge_int": 2 ** 62,
                         "bytes": "\xff\x00"}.items():
        p = folder / f"th_frequency={label}.tdms"
        write_tdms(steps, p, frequency=value)
        out[f"tdms:frequency_hz={label}"] = p
    for label, value in {"five": "five", "0": 0.0, "-1": -1.0, "nan": float("nan"),
                         "inf": float("inf"), "1e308": 1e308, "1e-320": 1e-320}.items():
        p = folder / f"th_increment={label}.tdms"
        write_tdms(steps, p, increment=value)
        out[f"tdms:wf_increment={label}"] = p
    for label, root in {"ecc_five": {"test": "cam", "eccentricity_mm": "five"},
                        "test_x": {"test": "x"}, "ecc_inf": {"eccentricity_mm": float("inf")}
                        }.items():
        p = folder / f"th_root_{label}.tdms"
        write_tdms(steps, p, root=root)
        out[f"tdms:{label}"] = p
    for label, value in {"1e308": 1e308, "-5": -5.0, "nan": float("nan")}.items():
        p = folder / f"th_frequency={label}.uff"
        write_uff_timehistory(steps, p, frequency=value)
        out[f"uff:z_axis_value={label}"] = p
    empty_dir = folder / "th_empty_folder"
    empty_dir.mkdir()
    out["empty_folder"] = empty_dir
    nested = folder / "th_folder_with_dir"
    (nested / "a.csv").mkdir(parents=True)
    out["folder_with_dir"] = nested
    fifo_dir = folder / "th_folder_with_fifo"
    fifo_dir.mkdir()
    write_timehistory_csv(steps, fifo_dir / "a.csv")
    os.mkfifo(fifo_dir / "b.csv")
    out["folder_with_fifo"] = fifo_dir
    return out


def _special(folder: Path) -> dict[str, str]:
    fifo = folder / "fifo.csv"
    os.mkfifo(fifo)
    fifo_json = folder / "fifo.json"
    os.mkfifo(fifo_json)
    fifo_tdms = folder / "fifo.tdms"
    os.mkfifo(fifo_tdms)
    fifo_uff = folder / "fifo.uff"
    os.mkfifo(fifo_uff)
    return {"fifo_csv": str(fifo), "fifo_json": str(fifo_json), "fifo_tdms": str(fifo_tdms),
            "fifo_uff": str(fifo_uff), "dev_zero": "/dev/zero", "dev_null": "/dev/null",
            "dev_urandom": "/dev/urandom", "missing": str(folder / "missing.csv"),
            "folder": str(folder)}


# model values that a real file may hold (zero masses, offsets, a rigid clamp, tiny values,
# odd names, many sensors): any exit but a traceback is fine for these
_PLAUSIBLE = ("=zero", "=neg", "=null", "=1e-308", "surrogate", "name_long", "sensors_many")
_MUST_REFUSE = ("length_m=", "bending_stiffness_Nm2=", "mass_per_length_kg_m=", "elements=")


def _plausible(name: str) -> bool:
    if any(name.startswith(f"arms[0].cable.{k}") for k in _MUST_REFUSE) and (
            name.endswith(("=zero", "=neg", "=null"))):
        return False
    return name.endswith(_PLAUSIBLE[:4]) or name in _PLAUSIBLE[4:]


def build(folder: Path) -> list[Case]:
    """Write the corpus into ``folder`` and return its command-line cases."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    model_path = Path(__file__).resolve().parents[2] / "sample_data" / "sample_half_model.json"
    base = damper_to_dict(load_damper(model_path))
    model = folder / "model_good.json"
    model.write_text(json.dumps(base))
    rec = small_recording()
    good = folder / "good.csv"
    save_steppedsine(rec, good)
    uff = folder / "good.uff"
    save_steppedsine_uff(rec, uff)
    out_dir = folder / "out"
    out_dir.mkdir()
    cases: list[Case] = []
    m, g = str(model), str(good)

    # models through every command that reads one
    for name, path in _models(folder, base).items():
        p = str(path)
        codes = (0, 2) if _plausible(name) else (2,)
        cases.append(Case(f"response model {name}", ("response", p), codes))
        cases.append(Case(f"info --model {name}", ("info", g, "--model", p), codes))
    for name in ("deep_list", "arms[0].cable.bending_stiffness_Nm2=1e308", "elements=10000",
                 "arms[0].cable.length_m=400digits", "sparse_huge"):
        p = str(folder / f"model_{name}.json")
        cases.append(Case(f"fit model {name}", ("fit", p, g, "--out", str(out_dir / "r.json"),
                                                 "--quiet")))
        cases.append(Case(f"diagnose model {name}",
                          ("diagnose", p, g, "--report", str(out_dir / "d.json"), "--quiet")))
    # recordings of every format through info, fit and diagnose
    recordings = {f"csv:{k}": str(v) for k, v in _recordings(folder, rec).items()}
    recordings.update({k: str(v) for k, v in _timehistories(folder).items()})
    recordings.update(_special(folder))
    for name, path in recordings.items():
        plausible = name in ("csv:one_row", "tdms:frequency_hz=0", "uff:z_axis_value=nan",
                             "csv:frequency_hz=1e-320") or name.endswith("=1e-320")
        cases.append(Case(f"info {name}", ("info", path), (0, 2) if plausible else (2,)))
    for name in ("csv:acc1_amp_m_s2=1e308", "csv:all_1e308", "csv:frequency_hz=1e308",
                 "csv:base_acc_amp_m_s2=1e-320", "csv:sparse_huge", "fifo_csv", "dev_zero",
                 "tdms:frequency_hz=five", "uff:z_axis_value=1e308", "csv:one_row"):
        path = recordings[name]
        codes = (0, 2) if name in ("csv:one_row",) else (2,)
        cases.append(Case(f"fit data {name}", ("fit", m, path, "--out", str(out_dir / "r.json"),
                                                "--quiet", "--generations", "0"), codes))
        cases.append(Case(f"diagnose data {name}",
                          ("diagnose", m, path, "--report", str(out_dir / "d.json"), "--quiet"),
                          codes))
    # command-line values
    r_out = str(out_dir / "r.csv")
    for label, extra in {
        "f-max inf": ("--f-max", "inf"), "f-max nan": ("--f-max", "nan"),
        "f-min nan": ("--f-min", "nan"), "f-min -inf": ("--f-min", "-inf"),
        "f-max 1e308": ("--f-max", "1e308", "--out", r_out),
        "f-min 1e-320": ("--f-min", "1e-320", "--out", r_out),
        "points 1e7": ("--points", "1e7"), "points 10000000": ("--points", "10000000", "--out",
                                                                r_out),
        "points 400 digits": ("--points", "9" * 400, "--out", r_out),
        "points -5": ("--points", "-5"), "points 1": ("--points", "1"),
        "out missing folder": ("--out", "/nonexistent/r.csv"),
        "out is a folder": ("--out", str(out_dir)),
        "out in a file": ("--out", str(good) + "/r.csv"),
        "out /dev/full": ("--out", "/dev/full"),
        "out empty": ("--out", ""),
    }.items():
        cases.append(Case(f"response {label}", ("response", m, *extra)))
    fit = ("fit", m, g, "--quiet", "--generations", "1")
    fit_out = ("--out", str(out_dir / "r.json"))
    ei = "large.bending_stiffness_Nm2"
    for label, extra in {
        "out missing folder": ("--out", "/nonexistent/r.json"),
        "out is a folder": ("--out", str(out_dir)),
        "table missing folder": (*fit_out, "--table", "/nonexistent/t.csv"),
        "curves missing folder": (*fit_out, "--per-eccentricity", "--curves",
                                  "/nonexistent/c.csv"),
        "population 1000000": (*fit_out, "--population", "1000000"),
        "population 400 digits": (*fit_out, "--population", "9" * 400),
        "population 2": (*fit_out, "--population", "2"),
        "generations 1e12": (*fit_out, "--generations", "1000000000000"),
        "fix nan": (*fit_out, "--fix", f"{ei}=nan"), "fix -1": (*fit_out, "--fix", f"{ei}=-1"),
        "fix inf": (*fit_out, "--fix", f"{ei}=inf"), "fix 0": (*fit_out, "--fix", f"{ei}=0"),
        "fix 1e308": (*fit_out, "--fix", f"{ei}=1e308"),
        "fix 400 digits": (*fit_out, "--fix", f"{ei}=" + "9" * 400),
        "fix unknown": (*fit_out, "--fix", "nothing=1"),
        "fix elements": (*fit_out, "--fix", "large.elements=100000"),
        "free nan": (*fit_out, "--free", f"{ei}=nan:2"),
        "free inf": (*fit_out, "--free", f"{ei}=1:inf"),
        "free reversed": (*fit_out, "--free", f"{ei}=5:1"),
        "free negative": (*fit_out, "--free", f"{ei}=-1:1"),
        "free huge": (*fit_out, "--free", f"{ei}=1:1e308"),
        "free unknown": (*fit_out, "--free", "nothing=1:2"),
        "tie unknown": (*fit_out, "--tie", f"{ei}=nothing"),
        "tie self": (*fit_out, "--tie", f"{ei}={ei}"),
        "band nan": (*fit_out, "--band", "nan:10"),
        "band empty": (*fit_out, "--band", "100:200"),
        "per-recording unknown": (*fit_out, "--per-recording", "nothing"),
        "seed -1": (*fit_out, "--seed", "-1"),
    }.items():
        cases.append(Case(f"fit {label}", (*fit, *extra)))
    # legitimate, if unusual: any exit but a traceback
    cases.append(Case("fit band 5:inf", (*fit, *fit_out, "--band", "5:inf"), (0, 2)))
    cases.append(Case("fit seed 400 digits", (*fit, *fit_out, "--seed", "9" * 400), (0, 2)))
    diag = ("diagnose", m, g, "--quiet")
    for label, extra in {
        "report missing folder": ("--report", "/nonexistent/d.json"),
        "report is a folder": ("--report", str(out_dir)),
        "curves missing folder": ("--report", str(out_dir / "d.json"), "--curves",
                                  "/nonexistent/c.csv"),
        "seed -1": ("--report", str(out_dir / "d.json"), "--seed", "-1"),
    }.items():
        cases.append(Case(f"diagnose {label}", (*diag, *extra)))
    cases.append(Case("diagnose seed 400 digits", (*diag, "--report", str(out_dir / "d.json"),
                                                   "--seed", "9" * 400), (0, 2)))
    cases += _newer_commands(folder, m, out_dir, recordings)
    cases += [Case("no command", ()), Case("unknown command", ("frobnicate",)),
              Case("info no files", ("info",)), Case("fit nothing", ("fit",))]
    return cases


def _newer_commands(folder: Path, model: str, out_dir: Path,
                    recordings: dict[str, str]) -> list[Case]:
    """Hostile cases of ``span``, ``import`` and ``characteristic``."""
    root = Path(__file__).resolve().parents[2]
    conductor = root / "resources" / "conductors" / "aster570.json"
    exports = root / "sample_data" / "exports"
    source, imap = exports / "testlab_cam_0p5mm.txt", exports / "testlab_cam_0p5mm.map.json"
    shaker = str(root / "sample_data" / "shaker_0p1ms.csv")
    base = json.loads(conductor.read_text())
    damaged = {"deep": "[" * 100_000 + "]" * 100_000, "digits": "9" * 5000,
               "truncated": json.dumps(base)[:60], "latin1": b"{\"name\": \"\xdf\"}"}
    for key, value in list(base.items())[:6]:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            damaged[f"{key}=1e308"] = json.dumps({**base, key: 1e308})
            damaged[f"{key}=nan"] = json.dumps({**base, key: float("nan")})
    files = {}
    for name, text in damaged.items():
        p = folder / f"conductor_{name}.json"
        p.write_bytes(text if isinstance(text, bytes) else text.encode())
        files[name] = str(p)
    span_out = str(out_dir / "span.csv")
    cases = [Case(f"span conductor {n}", ("span", model, p, "--out", span_out))
             for n, p in files.items()]
    for special in ("fifo_json", "dev_zero", "missing", "folder"):
        cases.append(Case(f"span conductor {special}",
                          ("span", model, recordings[special], "--out", span_out)))
        cases.append(Case(f"span model {special}",
                          ("span", recordings[special], str(conductor), "--out", span_out)))
        cases.append(Case(f"import source {special}",
                          ("import", recordings[special], "--map", str(imap), "--out",
                           str(out_dir / "i.csv"))))
        cases.append(Case(f"import map {special}",
                          ("import", str(source), "--map", recordings[special], "--out",
                           str(out_dir / "i.csv"))))
        cases.append(Case(f"characteristic recording {special}",
                          ("characteristic", recordings[special], "--report",
                           str(out_dir / "c.pdf"), "--table", str(out_dir / "c.csv"))))
    for name in ("deep", "digits", "truncated"):
        cases.append(Case(f"import map {name}", ("import", str(source), "--map", files[name],
                                                 "--out", str(out_dir / "i.csv"))))
    cases += [
        Case("span out missing folder", ("span", model, str(conductor), "--out",
                                         "/nonexistent/s.csv")),
        Case("span report missing folder", ("span", model, str(conductor), "--out", span_out,
                                            "--report", "/nonexistent/s.pdf")),
        Case("import out missing folder", ("import", str(source), "--map", str(imap), "--out",
                                           "/nonexistent/i.csv")),
        Case("characteristic report missing folder",
             ("characteristic", shaker, "--report", "/nonexistent/c.pdf", "--table",
              str(out_dir / "c.csv"))),
        Case("characteristic table is a folder",
             ("characteristic", shaker, "--report", str(out_dir / "c.pdf"), "--table",
              str(out_dir))),
    ]
    cases += _batch_and_study(folder, model, out_dir, recordings)
    return cases


def _batch_and_study(folder: Path, model: str, out_dir: Path,
                     recordings: dict[str, str]) -> list[Case]:
    """Hostile cases of ``batch`` and ``study`` (all refused before any cluster starts)."""
    deep = folder / "manifest_deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    digits = folder / "manifest_digits.json"
    digits.write_text('{"jobs": [' + "9" * 5000 + "]}")
    good = folder / "good.csv"
    cases = [Case(f"batch manifest {n}", ("batch", p, "--out", str(out_dir / "b"), "--quiet"))
             for n, p in {"deep": str(deep), "digits": str(digits),
                          "fifo": recordings["fifo_json"], "dev_zero": recordings["dev_zero"],
                          "missing": recordings["missing"]}.items()]
    cases += [
        Case("batch out is a file", ("batch", str(deep), "--out", str(good), "--quiet")),
        Case("batch out under a file", ("batch", str(deep), "--out", str(good) + "/b")),
        Case("batch workers 100000", ("batch", str(deep), "--out", str(out_dir / "b"),
                                      "--workers", "100000")),
        Case("batch workers 0", ("batch", str(deep), "--out", str(out_dir / "b"),
                                 "--workers", "0")),
    ]
    study = ("study", model, "--vary", "large.bending_stiffness_Nm2=normal(1.9,0.1)",
             "--out", str(out_dir / "s"), "--quiet", "--no-plots")
    for label, extra in {
        "samples 1e12": ("--samples", "1000000000000"), "samples 0": ("--samples", "0"),
        "samples -5": ("--samples", "-5"),
        "workers 100000": ("--samples", "10", "--workers", "100000"),
        "f-max inf": ("--samples", "10", "--f-max", "inf"),
        "f-min nan": ("--samples", "10", "--f-min", "nan"),
        "points 1e9": ("--samples", "10", "--points", "1000000000"),
        "chunk 0": ("--samples", "10", "--chunk", "0"),
        "velocity nan": ("--samples", "10", "--velocity", "nan"),
        "velocity -1": ("--samples", "10", "--velocity", "-1"),
        "out is a file": ("--samples", "10", "--out", str(good)),
    }.items():
        cases.append(Case(f"study {label}", (*study, *extra)))
    for special in ("fifo_json", "dev_zero", "missing", "folder"):
        cases.append(Case(f"study model {special}",
                          ("study", recordings[special], "--vary",
                           "large.bending_stiffness_Nm2=normal(1.9,0.1)", "--samples", "10",
                           "--out", str(out_dir / "s"), "--quiet")))
    return cases


def truncations(folder: Path) -> Iterator[tuple[str, Path, int, int]]:
    """Small files of every format cut at every byte: (format, path, cut, full size).

    Each cut file exists until the next one is yielded (the caller reads it in between).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    steps = small_steps(count=2, samples=12)
    sources = {}
    save_steppedsine(small_recording(n=3), folder / "src.csv")
    sources["steppedsine csv"] = folder / "src.csv"
    write_timehistory_csv(steps, folder / "src_th.csv")
    sources["time-history csv"] = folder / "src_th.csv"
    write_tdms(steps, folder / "src.tdms")
    sources["tdms"] = folder / "src.tdms"
    save_steppedsine_uff(small_recording(n=2), folder / "src.uff")
    sources["uff 58 frf"] = folder / "src.uff"
    write_uff_timehistory(small_steps(count=1, samples=12), folder / "src_th.uff")
    sources["uff 58 time"] = folder / "src_th.uff"
    for kind, src in sources.items():
        data = src.read_bytes()
        for n in range(len(data)):
            # a new file each time: truncating one in place is slow on some file systems
            cut = folder / f"cut{n}{'_th' if 'time' in kind else ''}{src.suffix}"
            cut.write_bytes(data[:n])
            yield kind, cut, n, len(data)
            cut.unlink()
