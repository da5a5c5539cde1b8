"""The one way a batch or a study reaches Dask: a ``LocalCluster`` on this machine, or an
existing scheduler (``tcp://host:8786``, or a scheduler file as dask-jobqueue and dask-mpi
write) — after that the code path is the same.
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError

if TYPE_CHECKING:
    from distributed import Client

__all__ = ["connect", "default_workers"]


def default_workers() -> int:
    """Worker processes of a local cluster by default: one per core."""
    return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def connect(scheduler: str | None = None, workers: int | None = None) -> Iterator[Client]:
    """A ``distributed.Client``: to ``scheduler`` when given, else to a new local cluster.

    Parameters
    ----------
    scheduler : str, optional
        ``tcp://host:port`` (or any address ``distributed`` understands) of a running
        ``dask-scheduler``, or the path of a scheduler JSON file.
    workers : int, optional
        Worker processes of the local cluster (one thread each); only without
        ``scheduler``.  Default: one per core.

    Raises
    ------
    InputError
        Both given, a non-positive worker count, a scheduler that does not answer.
    """
    from distributed import Client, LocalCluster

    if scheduler is not None and workers is not None:
        raise InputError("--workers is for the local cluster; with --scheduler the "
                         "cluster's own workers run the jobs")
    if workers is not None and workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}")
    if scheduler is None:
        cluster = LocalCluster(n_workers=workers or default_workers(), threads_per_worker=1,
                               processes=True, dashboard_address=":0",
                               silence_logs=logging.ERROR)
        try:
            with Client(cluster) as client:
                yield client
        finally:
            cluster.close()
        return
    try:
        if Path(scheduler).suffix == ".json" and Path(scheduler).is_file():
            client = Client(scheduler_file=scheduler, timeout="20s")
        else:
            client = Client(scheduler, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"cannot reach the Dask scheduler {scheduler!r}: {exc}") from None
    with client:
        yield client
