"""``DIR/summary.csv`` and ``DIR/summary.parquet``: one row per job (``spec/formats.md`` §5).

Columns: ``job, kind, status, message, seconds, attempts, model, recordings, folder``, then
the key figures of every job (:func:`sbcore.batch.figures.job_figures`) — a column a job
kind lacks is empty for that job.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from ..atomic import atomic_path, write_text_atomic
from .jobs import JobOutcome
from .manifest import Manifest

__all__ = ["BASE_COLUMNS", "summary_table", "write_summary"]

BASE_COLUMNS = ("job", "kind", "status", "message", "seconds", "attempts", "model",
                "recordings", "folder")


def summary_table(outcomes: Sequence[JobOutcome], manifest: Manifest | None = None
                  ) -> pd.DataFrame:
    """The summary as a table, one row per outcome, in their order."""
    rows = []
    figure_columns: list[str] = []
    for o in outcomes:
        spec = manifest.job(o.job) if manifest is not None else None
        row = {"job": o.job, "kind": o.kind, "status": o.status, "message": o.message,
               "seconds": round(o.seconds, 3), "attempts": o.attempts,
               "model": str(spec.model) if spec and spec.model else "",
               "recordings": ";".join(spec.recordings) if spec else "",
               "folder": o.job}
        for k, v in o.figures.items():
            if k in BASE_COLUMNS:
                k = f"{o.kind}_{k}"
            if k not in figure_columns:
                figure_columns.append(k)
            row[k] = v
        rows.append(row)
    table = pd.DataFrame(rows, columns=[*BASE_COLUMNS, *figure_columns])
    for column in figure_columns:  # numbers stay numbers (None -> NaN); text stays text
        values = [r[column] for r in rows if r.get(column) is not None]
        if values and all(isinstance(v, int) and not isinstance(v, bool) for v in values):
            table[column] = table[column].astype("Int64")
        elif values and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                            for v in values):
            table[column] = pd.to_numeric(table[column]).astype(float)
        else:
            table[column] = table[column].astype("string")
    for column in ("job", "kind", "status", "message", "model", "recordings", "folder"):
        table[column] = table[column].astype("string")
    return table


def write_summary(outcomes: Sequence[JobOutcome], out_dir: str | Path,
                  manifest: Manifest | None = None) -> tuple[Path, Path]:
    """Write ``summary.csv`` and ``summary.parquet`` into ``out_dir`` (atomically)."""
    table = summary_table(outcomes, manifest)
    out = Path(out_dir)
    csv_path, parquet_path = out / "summary.csv", out / "summary.parquet"
    buf = io.StringIO()
    table.to_csv(buf, index=False)  # full precision: the CSV says what the outputs say
    write_text_atomic(csv_path, buf.getvalue())
    with atomic_path(parquet_path) as tmp:
        table.to_parquet(tmp, index=False, engine="pyarrow")
    return csv_path, parquet_path
