"""The batch manifest (``spec/formats.md`` section 5): one job a row, CSV or JSON.

CSV columns ``job,kind,model,recordings,options``; paths relative to the manifest's folder,
``recordings`` ``;``-separated paths or globs, ``options`` empty or a JSON object of the
command's options.  JSON: ``{"format": "sbcore-batch/1", "jobs": [{"job": …, "kind": …,
"model": …, "recordings": [...] or "a;b", "options": {…}}]}`` (or the bare list).

A malformed manifest raises :class:`ManifestError` naming the row and the column; a file
that a job names but that is missing or bad is not a manifest error: that job fails when it
runs and the others go on.
"""

from __future__ import annotations

import csv
import glob
import io
import json
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..atomic import write_text_atomic
from ..errors import InputError
from .kinds import KINDS, OptionError, command_arguments, command_parser, job_kind

__all__ = ["COLUMNS", "JobSpec", "Manifest", "ManifestError", "expand_recordings",
           "load_manifest", "manifest_from_folders", "parse_manifest_rows"]

COLUMNS = ("job", "kind", "model", "recordings", "options")
_REQUIRED = ("job", "kind")
_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.-]*$")


class ManifestError(InputError):
    """A malformed batch manifest (file, line/row and column named)."""


@dataclass(frozen=True)
class JobSpec:
    """One job of a batch.

    Attributes
    ----------
    name : str
        Unique job name, the folder ``DIR/<name>/`` of its outputs.
    kind : str
        ``fit``, ``diagnose``, ``response`` or ``characteristic``.
    model : Path or None
        The damper model (absolute); None only for a kind whose model is optional
        (``characteristic``).
    recordings : tuple of str
        Absolute paths or glob patterns, in manifest order.
    options : mapping
        The command's options (JSON values).
    row : int
        1-based line of the manifest (CSV) or 0-based index into ``jobs`` (JSON).
    """

    name: str
    kind: str
    model: Path | None
    recordings: tuple[str, ...] = ()
    options: Mapping[str, Any] = field(default_factory=dict)
    row: int = 0

    @property
    def options_json(self) -> str:
        """The options as canonical JSON (sorted keys), part of the job's fingerprint."""
        return json.dumps(dict(self.options), sort_keys=True, separators=(",", ":"))


@dataclass(frozen=True)
class Manifest:
    """The jobs of a batch, in manifest order, and the file they came from."""

    jobs: tuple[JobSpec, ...]
    source: Path | None = None

    def job(self, name: str) -> JobSpec:
        for j in self.jobs:
            if j.name == name:
                return j
        raise KeyError(name)

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write the manifest as CSV (atomically), paths relative to its folder when inside it."""
        folder = Path(path).resolve().parent

        def rel(p: str | Path) -> str:
            try:
                return Path(p).resolve().relative_to(folder).as_posix()
            except ValueError:
                return Path(p).as_posix()

        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(COLUMNS)
        for j in self.jobs:
            w.writerow([j.name, j.kind, "" if j.model is None else rel(j.model), ";".join(rel(r) for r in j.recordings),
                        j.options_json if j.options else ""])
        write_text_atomic(path, buf.getvalue())


def expand_recordings(patterns: Sequence[str]) -> list[Path]:
    """The files ``patterns`` name: each a path or a glob, expanded sorted, duplicates dropped.

    Raises
    ------
    InputError
        A pattern that matches no file.
    """
    out: list[Path] = []
    for pattern in patterns:
        if glob.has_magic(pattern):
            hits = sorted(Path(p) for p in glob.glob(pattern, recursive=True) if Path(p).is_file())
            if not hits:
                raise InputError(f"recordings: {pattern!r} matches no file")
        else:
            if not Path(pattern).is_file():
                raise InputError("recording not found", file=pattern)
            hits = [Path(pattern)]
        out += [h for h in hits if h not in out]
    return out


def _where(source: str, row: int, json_style: bool, column: str) -> dict[str, Any]:
    if json_style:
        return {"file": source, "field": f"jobs[{row}].{column}"}
    return {"file": source, "line": row, "column": column}


def _options(text: Any, where: dict[str, Any]) -> dict[str, Any]:
    if text is None or (isinstance(text, str) and not text.strip()):
        return {}
    if isinstance(text, str):
        try:
            value = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ManifestError(f"options is not valid JSON ({exc.msg} at character {exc.pos})",
                                **where) from None
    else:
        value = text
    if not isinstance(value, dict):
        raise ManifestError("options must be a JSON object such as {\"seed\": 1}", **where)
    return value


def _recording_patterns(value: Any, folder: Path, where: dict[str, Any]) -> tuple[str, ...]:
    if value is None:
        return ()
    if isinstance(value, str):
        items = [t.strip() for t in value.split(";")]
    elif isinstance(value, list) and all(isinstance(t, str) for t in value):
        items = [t.strip() for t in value]
    else:
        raise ManifestError("recordings must be ';'-separated paths or globs (or a list of them)",
                            **where)
    if any(not t for t in items) and len(items) > 1:
        raise ManifestError("recordings: an empty entry between ';'", **where)
    return tuple(str(folder / t) for t in items if t)


def parse_manifest_rows(rows: Sequence[tuple[int, Mapping[str, Any]]], source: str,
                        folder: Path, *, json_style: bool = False) -> Manifest:
    """Validate the rows of a manifest (row number, column -> value) into a :class:`Manifest`.

    Raises
    ------
    ManifestError
        The first problem found, naming the row (line) and the column.
    """
    jobs: list[JobSpec] = []
    seen: dict[str, int] = {}
    parsers: dict[str, Any] = {}
    for row, values in rows:
        def where(column: str, row: int = row) -> dict[str, Any]:
            return _where(source, row, json_style, column)

        for column in _REQUIRED:
            v = values.get(column)
            if v is None or (isinstance(v, str) and not v.strip()):
                raise ManifestError(f"{column} is empty", **where(column))
            if not isinstance(v, str):
                raise ManifestError(f"{column} must be text", **where(column))
        name = values["job"].strip()
        if not _NAME.match(name):
            raise ManifestError(f"job name {name!r}: use letters, digits and _-. only "
                                "(not starting with '.' or '-')", **where("job"))
        if name in seen:
            raise ManifestError(f"job name {name!r} is used twice (also "
                                f"{'jobs[' + str(seen[name]) + ']' if json_style else 'line ' + str(seen[name])})",
                                **where("job"))
        seen[name] = row
        kind_name = values["kind"].strip()
        try:
            kind = job_kind(kind_name)
        except OptionError as exc:
            raise ManifestError(exc.message, **where("kind")) from None
        model_text = values.get("model")
        if model_text is not None and not isinstance(model_text, str):
            raise ManifestError("model must be text", **where("model"))
        model = Path(folder / model_text.strip()) if model_text and model_text.strip() else None
        if model is None and kind.model_option is None:
            raise ManifestError("model is empty", **where("model"))
        recordings = _recording_patterns(values.get("recordings"), folder, where("recordings"))
        if kind.takes_recordings and not recordings:
            raise ManifestError(f"a '{kind.name}' job needs recordings", **where("recordings"))
        if not kind.takes_recordings and recordings:
            raise ManifestError(f"a '{kind.name}' job takes no recordings", **where("recordings"))
        options = _options(values.get("options"), where("options"))
        if kind.name not in parsers:
            parsers[kind.name] = command_parser(kind.name)
        parser = parsers[kind.name]
        if parser is not None:  # a kind this build lacks fails when it runs, not here
            try:
                argv = command_arguments(kind, parser, options,
                                         None if model is None else "MODEL.json",
                                         ["DATA.csv"] if kind.takes_recordings else [], "OUT")
                parser.parse_args(argv)
            except OptionError as exc:
                raise ManifestError(exc.message, **where("options")) from None
        jobs.append(JobSpec(name, kind.name, model, recordings, options, row))
    if not jobs:
        raise ManifestError("the manifest has no jobs", file=source)
    return Manifest(tuple(jobs), Path(source))


def _read_text(path: Path) -> str:
    from ..limits import check_input_file

    if path.exists():  # a FIFO or device is refused unopened; size within the limit
        check_input_file(path, model=True, error=ManifestError)
    try:
        return path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise ManifestError("manifest not found", file=path) from None
    except UnicodeDecodeError as exc:
        raise ManifestError(f"not UTF-8 text (byte {exc.start})", file=path) from None
    except OSError as exc:
        raise ManifestError(f"cannot read: {exc.strerror or exc}", file=path) from None


def _csv_rows(text: str, source: str) -> list[tuple[int, dict[str, Any]]]:
    lines = [(i + 1, t) for i, t in enumerate(text.splitlines())]
    body = [(n, t) for n, t in lines if t.strip() and not t.lstrip().startswith("#")]
    if not body:
        raise ManifestError("the manifest is empty", file=source)
    # the csv module keeps quoted fields (JSON options) together; line numbers follow it
    reader = csv.reader(io.StringIO("\n".join(t for _, t in body)))
    numbers = [n for n, _ in body]
    try:
        header = [h.strip() for h in next(reader)]
    except csv.Error as exc:
        raise ManifestError(f"unreadable header ({exc})", file=source, line=numbers[0]) from None
    for column in (*_REQUIRED, "model"):
        if column not in header:
            raise ManifestError(f"missing column '{column}'; the header must name "
                                + ",".join(COLUMNS), file=source, line=numbers[0])
    if len(set(header)) != len(header):
        raise ManifestError("a column is named twice in the header", file=source,
                            line=numbers[0])
    rows = []
    while True:
        start = reader.line_num
        try:
            cells = next(reader)
        except StopIteration:
            break
        except csv.Error as exc:
            raise ManifestError(f"unreadable row ({exc})", file=source,
                                line=numbers[min(start, len(numbers) - 1)]) from None
        line = numbers[start] if start < len(numbers) else numbers[-1]
        if len(cells) > len(header):
            raise ManifestError(f"{len(cells)} cells for {len(header)} columns (a ',' inside "
                                "options needs the cell in double quotes, with \"\" for \")",
                                file=source, line=line)
        cells += [""] * (len(header) - len(cells))
        rows.append((line, dict(zip(header, cells, strict=True))))
    return rows


def _json_rows(text: str, source: str) -> list[tuple[int, dict[str, Any]]]:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ManifestError(f"not valid JSON ({exc.msg})", file=source, line=exc.lineno) from None
    except RecursionError:
        raise ManifestError("not valid JSON here: nested too deeply", file=source) from None
    except ValueError as exc:  # an integer of more than 4300 digits
        raise ManifestError(f"not valid JSON here: {str(exc)[:120]}", file=source) from None
    if isinstance(data, dict):
        fmt = data.get("format", "sbcore-batch/1")
        if fmt != "sbcore-batch/1":
            raise ManifestError(f"unknown format {fmt!r}; expected 'sbcore-batch/1'",
                                file=source, field="format")
        data = data.get("jobs")
    if not isinstance(data, list):
        raise ManifestError("expected a list of jobs (or {\"jobs\": [...]})", file=source,
                            field="jobs")
    rows = []
    for i, item in enumerate(data):
        if not isinstance(item, dict):
            raise ManifestError("a job must be an object", file=source, field=f"jobs[{i}]")
        rows.append((i, item))
    return rows


def load_manifest(path: str | os.PathLike[str]) -> Manifest:
    """Read and validate a batch manifest (``.csv`` or ``.json``).

    Raises
    ------
    ManifestError
        Missing or unreadable file, missing column, empty or duplicate job name, unknown
        kind, invalid options — with the file, the row (line) and the column.
    """
    p = Path(path)
    text = _read_text(p)
    folder = p.resolve().parent
    if p.suffix.lower() == ".json" or text.lstrip().startswith(("{", "[")):
        return parse_manifest_rows(_json_rows(text, str(p)), str(p), folder, json_style=True)
    return parse_manifest_rows(_csv_rows(text, str(p)), str(p), folder)


def manifest_from_folders(model: str | os.PathLike[str],
                          folders: Sequence[str | os.PathLike[str]], *, kind: str = "diagnose",
                          pattern: str = "*.csv", options: Mapping[str, Any] | None = None
                          ) -> Manifest:
    """One job per folder: ``kind`` of ``model`` on the folder's files matching ``pattern``.

    The job is named after the folder (its parent's name prefixed when two folders share a
    name).  Folders without a matching file are left out.
    """
    if kind not in KINDS:
        raise InputError(f"unknown kind {kind!r}")
    names = [Path(f).name for f in folders]
    jobs = []
    for folder, name in zip(folders, names, strict=True):
        folder = Path(folder).resolve()
        if not any(p.is_file() for p in folder.glob(pattern)):
            continue
        if names.count(name) > 1:
            name = f"{folder.parent.name}_{name}"
        name = re.sub(r"[^A-Za-z0-9_.-]", "_", name).lstrip(".-") or "job"
        recordings = (str(folder / pattern),) if KINDS[kind].takes_recordings else ()
        jobs.append(JobSpec(name, kind, Path(model).resolve(), recordings, dict(options or {}),
                            len(jobs)))
    return Manifest(tuple(jobs))
