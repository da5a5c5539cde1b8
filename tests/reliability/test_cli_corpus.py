"""The hostile command-line corpus (tests/reliability/corpus.py) under a 4 GiB address-space
limit and a per-case timeout: every case ends with exit 2 and one message, no traceback."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
ULIMIT_KIB = 4 * 1024 * 1024  # ulimit -v 4194304


def _env(**extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra)
    return env


def test_every_hostile_case_exits_2_with_one_message(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "tests.reliability.run_cases", str(tmp_path / "corpus"),
         "--address-space-mib", str(ULIMIT_KIB // 1024), "--timeout", "20"],
        cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=300)
    results = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    failed = [f"{r['name']}: {r['problem']}" for r in results if not r["ok"]]
    assert len(results) > 550, proc.stderr[-2000:]
    assert not failed, "\n".join(failed[:30])
    assert proc.returncode == 0


def _start_limited(args: list[str], **env: str) -> subprocess.Popen[str]:
    """Start ``ulimit -v 4194304; python -m sbcore ARGS`` in a fresh process."""
    command = f"ulimit -v {ULIMIT_KIB} && exec \"$0\" -m sbcore \"$@\""
    return subprocess.Popen(["bash", "-c", command, sys.executable, *args], cwd=ROOT,
                            env=_env(**env), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)


def test_real_processes_under_ulimit(tmp_path):
    """Fresh ``sbcore`` processes (started together, they take seconds to import) under
    ``ulimit -v 4194304`` and a timeout: the cases that once hung or exhausted memory."""
    model = json.loads((ROOT / "sample_data" / "sample_half_model.json").read_text())
    model["arms"][0]["cable"]["elements"] = 10000
    (tmp_path / "big.json").write_text(json.dumps(model))
    os.mkfifo(tmp_path / "pipe.csv")
    sample = str(ROOT / "sample_data" / "sample_half_model.json")
    data = str(ROOT / "sample_data" / "cam_0p5mm.csv")
    hostile = {
        "elements": ["response", str(tmp_path / "big.json")],
        "fifo": ["info", str(tmp_path / "pipe.csv")],
        "dev_zero": ["info", "/dev/zero"],
        "points": ["response", sample, "--points", "10000000", "--out",
                   str(tmp_path / "r.csv")],
    }
    running = {name: _start_limited(args) for name, args in hostile.items()}
    running["ascii"] = _start_limited(["info", data], PYTHONIOENCODING="ascii")
    done = {}
    for name, proc in running.items():
        try:
            out, err = proc.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
            err = "TIMEOUT " + err
        done[name] = (proc.returncode, out, err)
    for name in hostile:
        code, _, err = done[name]
        assert code == 2, (name, err)
        assert "Traceback" not in err, (name, err)
        assert len(err.strip().splitlines()) == 1 and err.startswith("sbcore: "), (name, err)
    code, out, err = done["ascii"]  # a terminal that cannot print "–": replaced, no crash
    assert code == 0 and "Traceback" not in err, err
    assert "?" in out
