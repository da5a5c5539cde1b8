"""Many jobs at once on Dask: batch manifests of fits, diagnoses and responses, and
tolerance (Monte Carlo) studies of a model.

``sbcore batch MANIFEST --out DIR`` and ``sbcore study MODEL --vary NAME=DIST …`` run here;
both reach ``dask.distributed`` through :func:`.cluster.connect` (a local cluster, or any
scheduler) and call the same functions as the single commands.
"""

from __future__ import annotations

from .jobs import JobOutcome
from .manifest import JobSpec, Manifest, ManifestError, load_manifest, manifest_from_folders
from .runner import BatchProgress, BatchResult, batch_iter, run_batch

__all__ = [
    "BatchProgress",
    "BatchResult",
    "JobOutcome",
    "JobSpec",
    "Manifest",
    "ManifestError",
    "batch_iter",
    "load_manifest",
    "manifest_from_folders",
    "run_batch",
]
