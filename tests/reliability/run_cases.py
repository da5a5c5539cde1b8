"""Run the hostile command-line corpus in one process under an address-space limit.

Usage::

    python -m tests.reliability.run_cases FOLDER [--address-space-mib 4096] [--timeout 20]

Each case runs ``sbcore.cli.main(argv)`` with stdout and stderr on an ASCII-only stream
(like ``PYTHONIOENCODING=ascii``), a per-case timer, and ``RLIMIT_AS`` set before the
first case (``ulimit -v``).  A case passes when it ends with one of its exit codes, prints
no traceback and says what is wrong in one line.  One JSON object per case goes to stdout;
the exit code is the number of failed cases (capped at 100).
"""

from __future__ import annotations

import argparse
import io
import json
import resource
import signal
import sys
import time
from pathlib import Path

from .corpus import Case, build


class CaseTimeout(BaseException):
    """The case ran past its time (a BaseException: nothing in sbcore catches it)."""


def _alarm(signum: int, frame: object) -> None:
    raise CaseTimeout


def _message_lines(err: str) -> list[str]:
    lines = [line for line in err.splitlines() if line.strip()]
    # argparse prints its usage (which may wrap) before the one error line
    if any(": error: " in line for line in lines):
        return [line for line in lines if ": error: " in line]
    return lines


def run_case(case: Case, timeout_s: float) -> dict:
    """Run one case in this process; return what happened."""
    from sbcore.cli import main

    out = io.TextIOWrapper(io.BytesIO(), encoding="ascii", errors="strict")
    err = io.TextIOWrapper(io.BytesIO(), encoding="ascii", errors="strict")
    saved = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = out, err
    signal.setitimer(signal.ITIMER_REAL, timeout_s)
    start = time.perf_counter()
    problem = None
    try:
        code = main(list(case.argv))
    except SystemExit as exc:  # argparse
        code = exc.code if isinstance(exc.code, int) else 2
    except CaseTimeout:
        code, problem = -1, f"no answer after {timeout_s:g} s"
    except BaseException as exc:  # noqa: BLE001 - everything that escapes main is a failure
        code, problem = -2, f"{type(exc).__name__} escaped main: {exc}"[:300]
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        sys.stdout, sys.stderr = saved
    elapsed = time.perf_counter() - start
    texts = []
    for stream in (out, err):
        try:
            stream.flush()
            texts.append(stream.buffer.getvalue().decode("ascii", "replace"))
        except (ValueError, UnicodeEncodeError) as exc:  # closed or unencodable
            texts.append(f"<stream failed: {type(exc).__name__}>")
    stdout, stderr = texts
    if problem is None and "Traceback" in stderr:
        problem = "traceback: " + stderr.strip().splitlines()[-1][:200]
    if problem is None and code not in case.codes:
        problem = f"exit {code}, expected {case.codes}: {stderr.strip()[-200:]}"
    if problem is None and code == 2 and len(_message_lines(stderr)) != 1:
        problem = f"exit 2 with {len(_message_lines(stderr))} message lines: {stderr[:200]!r}"
    if problem is None and "<stream failed" in stdout + stderr:
        problem = "output stream failed (encoding)"
    return {"name": case.name, "code": code, "seconds": round(elapsed, 3), "ok": problem is None,
            "problem": problem, "message": _message_lines(stderr)[-1:] if stderr else []}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--address-space-mib", type=int, default=4096)
    parser.add_argument("--timeout", type=float, default=20.0)
    parser.add_argument("--only", default=None, help="run only cases whose name contains this")
    args = parser.parse_args(argv)
    cases = build(args.folder)
    if args.only:
        cases = [c for c in cases if args.only in c.name]
    limit = args.address_space_mib << 20
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    signal.signal(signal.SIGALRM, _alarm)
    failed = 0
    for case in cases:
        result = run_case(case, args.timeout)
        failed += not result["ok"]
        print(json.dumps(result), flush=True)
    return min(failed, 100)


if __name__ == "__main__":
    sys.exit(main())
