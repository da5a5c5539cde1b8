"""A lot of campaigns on a LocalCluster of 2 worker processes: good and broken jobs, a
worker killed while a job runs, resume, the summary against the jobs' own outputs, and
every good job against the same command run alone."""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import signal
import sys
import threading
import time

import pandas as pd
import pytest

from sbcore.batch import Manifest, load_manifest, run_batch
from sbcore.batch.manifest import expand_recordings
from sbcore.cli import main

from .campaign import BAD, FAST_DIAGNOSE, GOOD, make_lot


@pytest.fixture(scope="module")
def lot(tmp_path_factory, cluster):
    """The lot run once, with the worker running ``d_slow`` killed mid-job."""
    root = tmp_path_factory.mktemp("lot")
    manifest = make_lot(root)
    out = root / "out"
    marker = out / ".attempts" / "d_slow"
    killed: list[int] = []

    def killer() -> None:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            try:
                n, pid = marker.read_text().split()
            except (OSError, ValueError):
                time.sleep(0.005)
                continue
            os.kill(int(pid), signal.SIGKILL)
            killed.append(int(pid))
            return

    thread = threading.Thread(target=killer, daemon=True)
    thread.start()
    result = run_batch(load_manifest(manifest), out, scheduler=cluster.scheduler_address)
    thread.join(5)
    return root, manifest, out, result, killed


def test_every_job_ends_good_ok_bad_failed_with_reason(lot):
    root, manifest, out, result, killed = lot
    assert len(result.outcomes) == len(GOOD) + len(BAD) >= 12
    for job in GOOD:
        o = result.outcome(job)
        assert o.status == "ok", (job, o.message)
        assert o.message == ""
    for job, fragment in BAD.items():
        o = result.outcome(job)
        assert o.status == "failed"
        assert fragment in o.message, (job, o.message)
    # the messages name the file and, for recordings, the line and the column
    assert "ragged.csv, line" in result.outcome("bad_ragged").message
    assert "column" in result.outcome("bad_number").message


def test_a_killed_worker_is_survived_and_its_job_retried(lot):
    root, manifest, out, result, killed = lot
    assert len(killed) == 1, "the killer never saw d_slow start"
    o = result.outcome("d_slow")
    assert o.status == "ok"
    assert o.attempts == 2
    assert str(killed[0]) not in o.worker  # finished by another (or the restarted) process
    assert not list(out.glob(".d_slow.*"))  # the dead attempt's staging folder is gone


def test_summary_equals_the_jobs_own_outputs(lot):
    root, manifest, out, result, killed = lot
    table = pd.read_csv(out / "summary.csv").set_index("job")
    parquet = pd.read_parquet(out / "summary.parquet").set_index("job")
    assert list(table.index) == list(parquet.index) == [j.name for j in
                                                       load_manifest(manifest).jobs]
    for frame in (table, parquet):
        for job in ("d_lot1", "d_lot2", "d_slow"):
            report = json.loads((out / job / "REPORT.json").read_text())
            row = frame.loc[job]
            assert row["verdict"] == report["verdict"]
            assert row["error_before"] == report["baseline"]["error"]
            best = report["best"] or report["baseline"]
            assert row["error_after"] == best["error"]
        for job in ("f_lot1", "f_lot2", "f_table"):
            fit = json.loads((out / job / "RESULT.json").read_text())
            row = frame.loc[job]
            assert row["cost"] == fit["cost"]
            for name, value in fit["parameters"].items():
                assert row[name] == value
                assert row[f"{name}_se"] == fit["standard_errors"][name]
        f_table = json.loads((out / "f_table" / "RESULT.json").read_text())
        assert set(f_table["parameters"]) == {"large.bending_stiffness_Nm2"}
        assert math.isnan(frame.loc["f_table", "large.eta_i_rad_s"])
        resp = pd.read_csv(out / "r_full" / "RESPONSE.csv")
        k = resp["acc2_transmissibility"].idxmax()
        assert frame.loc["r_full", "acc2_peak_transmissibility"] == resp.loc[
            k, "acc2_transmissibility"]
        assert frame.loc["r_full", "acc2_peak_hz"] == resp.loc[k, "frequency_hz"]
        table_csv = (out / "c_shaker" / "TABLE.csv").read_text()
        assert f"# verdict: {frame.loc['c_shaker', 'verdict']}" in table_csv
        checks = pd.read_csv(out / "c_shaker" / "CHECKS.csv")
        assert frame.loc["c_shaker", "checks_failed"] == (checks["result"] == "FAIL").sum()
        assert f"impedance_peak_1_hz: {frame.loc['c_shaker', 'impedance_peak_1_hz']:.4f}" in \
            table_csv
        for job in BAD:
            assert frame.loc[job, "status"] == "failed"
            assert frame.loc[job, "message"] == result.outcome(job).message
        for job in GOOD:
            recorded = json.loads((out / job / "JOB.json").read_text())
            assert frame.loc[job, "status"] == recorded["status"] == "ok"
            assert frame.loc[job, "attempts"] == recorded["attempts"]
    assert (out / "f_table" / "TABLE.csv").is_file()


def _without_timings(obj):
    if isinstance(obj, dict):
        return {k: _without_timings(v) for k, v in obj.items()
                if k not in ("time_s", "timings_s")}
    if isinstance(obj, list):
        return [_without_timings(v) for v in obj]
    return obj


def _alone(argv: list[str]) -> None:
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(argv) == 0


def test_each_good_job_equals_the_command_run_alone(lot, tmp_path):
    root, manifest, out, result, killed = lot
    spec = load_manifest(manifest)
    for job in GOOD:
        j = spec.job(job)
        recs = [str(p) for p in expand_recordings(j.recordings)]
        o = dict(j.options)
        alone = tmp_path / job
        alone.mkdir()
        if j.kind == "diagnose":
            _alone(["diagnose", str(j.model), *recs, "--report", str(alone / "REPORT.json"),
                    "--curves", str(alone / "CURVES.csv"), "--seed", str(o["seed"]),
                    "--population", str(o["population"]), "--generations",
                    str(o["generations"]), "--linear-only", "--quiet"])
            for name in ("REPORT.json",):
                assert _without_timings(json.loads((alone / name).read_text())) == \
                    _without_timings(json.loads((out / job / name).read_text()))
            assert (alone / "CURVES.csv").read_text() == (out / job / "CURVES.csv").read_text()
        elif j.kind == "fit":
            argv = ["fit", str(j.model), *recs, "--out", str(alone / "RESULT.json"),
                    "--seed", str(o["seed"]), "--population", str(o["population"]),
                    "--generations", str(o["generations"]), "--quiet"]
            argv += [a for f in o.get("free", []) for a in ("--free", f)]
            if o.get("table"):
                argv += ["--table", str(alone / "TABLE.csv")]
            _alone(argv)
            assert _without_timings(json.loads((alone / "RESULT.json").read_text())) == \
                _without_timings(json.loads((out / job / "RESULT.json").read_text()))
        elif j.kind == "characteristic":
            _alone(["characteristic", *recs, "--declared", o["declared"], "--report",
                    str(alone / "REPORT.pdf"), "--table", str(alone / "TABLE.csv"),
                    "--checks", str(alone / "CHECKS.csv")])
            for name in ("TABLE.csv", "CHECKS.csv"):
                assert (alone / name).read_text() == (out / job / name).read_text()
        else:
            argv = ["response", str(j.model), "--out", str(alone / "RESPONSE.csv")]
            argv += ["--points", str(o["points"])] if "points" in o else []
            _alone(argv)
            assert (alone / "RESPONSE.csv").read_text() == \
                (out / job / "RESPONSE.csv").read_text()


def test_resume_skips_finished_jobs_and_reruns_changed_and_failed_ones(lot, cluster):
    root, manifest, out, first, killed = lot
    # change one input: lot2's recording gets a comment line (same data, new checksum)
    rec = root / "lot2" / "cam_0p25mm.csv"
    rec.write_text("# note: re-measured\n" + rec.read_text())
    before = {j: (out / j / "JOB.json").stat().st_mtime_ns for j in GOOD}
    second = run_batch(load_manifest(manifest), out, scheduler=cluster.scheduler_address)
    changed = {"d_lot2", "d_slow", "f_lot2", "f_table"}  # every job that reads that file
    for job in GOOD:
        o = second.outcome(job)
        if job in changed:
            assert o.status == "ok" and o.attempts == 1
            assert (out / job / "JOB.json").stat().st_mtime_ns != before[job]
        else:
            assert o.status == "skipped", job
            assert (out / job / "JOB.json").stat().st_mtime_ns == before[job]
            assert o.figures == first.outcome(job).figures
    for job in BAD:
        assert second.outcome(job).status == "failed"
    table = pd.read_csv(out / "summary.csv").set_index("job")
    assert table.loc["d_lot1", "status"] == "skipped"
    assert table.loc["d_lot1", "verdict"] == first.outcome("d_lot1").figures["verdict"]
    # options are part of the fingerprint too
    lines = manifest.read_text().splitlines()
    lines = [ln.replace("r_half,response,models/sample_half_model.json,,",
                        'r_half,response,models/sample_half_model.json,,"{""points"": 51}"')
             for ln in lines]
    manifest.write_text("\n".join(lines) + "\n")
    third = run_batch(load_manifest(manifest), out, scheduler=cluster.scheduler_address)
    assert third.outcome("r_half").status == "ok"
    assert third.outcome("r_full").status == "skipped"
    assert len(pd.read_csv(out / "r_half" / "RESPONSE.csv")) == 51


def test_command_line_batch_on_a_scheduler_exits_0_and_prints_failures(lot, cluster,
                                                                       capsys):
    root, manifest, out, first, killed = lot
    code = main(["batch", str(manifest), "--out", str(out), "--scheduler",
                 cluster.scheduler_address, "--quiet"])
    assert code == 0
    text = capsys.readouterr().out
    for job in BAD:
        assert f"{job}: failed:" in text
    assert f"{len(GOOD) + len(BAD)} jobs:" in text


def test_options_the_command_refuses_at_run_time_fail_that_job_only(tmp_path, cluster):
    root = tmp_path
    make_lot(root)
    m = root / "m.csv"
    opts = json.dumps({**FAST_DIAGNOSE, "population": 2}).replace('"', '""')
    m.write_text("job,kind,model,recordings,options\n"
                 f'small,diagnose,models/sample_half_model.json,lot1/*.csv,"{opts}"\n'
                 "ok,response,models/sample_half_model.json,,\n")
    result = run_batch(load_manifest(m), root / "out", scheduler=cluster.scheduler_address)
    assert result.outcome("small").status == "failed"
    assert "--population must be at least 4" in result.outcome("small").message
    assert result.outcome("ok").status == "ok"


def test_a_stopped_batch_cancels_the_rest_and_a_resume_finishes_it(tmp_path, cluster):
    lot = load_manifest(make_lot(tmp_path))
    few = ("r_half", "f_lot2", "d_lot1", "f_lot1", "r_full")
    subset = Manifest(tuple(j for j in lot.jobs if j.name in few), lot.source)
    out = tmp_path / "out"
    seen = []

    def stop() -> bool:
        return any(o is not None and o.status == "ok" for o in seen)

    result = run_batch(subset, out, scheduler=cluster.scheduler_address,
                       on_progress=lambda p: seen.append(p.outcome), stop=stop)
    statuses = [o.status for o in result.outcomes]
    assert "cancelled" in statuses and statuses.count("ok") >= 1
    table = pd.read_csv(out / "summary.csv")
    assert set(table["status"]) <= {"ok", "failed", "cancelled"}
    assert any(p is not None for p in seen)
    again = run_batch(subset, out, scheduler=cluster.scheduler_address)
    for job in few:
        before, after = result.outcome(job).status, again.outcome(job).status
        if before == "ok":
            assert after == "skipped", job
        else:  # a cancelled job runs again, unless it finished as the stop came (then kept)
            assert before == "cancelled" and after in ("ok", "skipped"), job


def test_jobs_in_threads_of_one_process_keep_their_logs_apart(tmp_path):
    from concurrent.futures import ThreadPoolExecutor

    from sbcore.batch.jobs import execute_job, job_inputs

    lot = load_manifest(make_lot(tmp_path))
    specs = [lot.job("r_full"), lot.job("r_half"), lot.job("bad_empty")]
    (tmp_path / "o").mkdir()
    with ThreadPoolExecutor(3) as pool:
        outcomes = list(pool.map(lambda s: execute_job(s, job_inputs(s), str(tmp_path / "o")),
                                 specs))
    assert [o.status for o in outcomes] == ["ok", "ok", "failed"]
    logs = {s.name: (tmp_path / "o" / s.name / "LOG.txt").read_text() for s in specs}
    assert "1 arm(s)" in logs["r_half"] and "2 arm(s)" not in logs["r_half"]
    assert "2 arm(s)" in logs["r_full"] and "empty" not in logs["r_full"]
    assert "the file is empty" in logs["bad_empty"]
    print("still printing", file=sys.stdout)  # nothing is left redirected to a job's log
    assert "still printing" not in "".join(logs.values())
