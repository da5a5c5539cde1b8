"""SHA-256 checksums of input files: the one implementation behind every provenance record.

Reports, import notes, batch resume and GUI exports all name their input files with the
same digest, so a file can be matched across them.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

__all__ = ["file_sha256"]

_BLOCK = 1 << 20  # read in 1 MiB blocks: memory stays bounded for any file size


def file_sha256(path: str | os.PathLike[str]) -> str:
    """SHA-256 hex digest of a file's bytes, or of a folder's files (names and contents, sorted).

    Parameters
    ----------
    path : str or path-like
        A file, or a folder (e.g. a time-history folder): then every file below it, in sorted
        order, each preceded by its relative name, enters the digest.

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    p = Path(path)
    h = hashlib.sha256()
    files = sorted(q for q in p.rglob("*") if q.is_file()) if p.is_dir() else [p]
    for q in files:
        if p.is_dir():
            h.update(q.relative_to(p).as_posix().encode("utf-8") + b"\0")
        with open(q, "rb") as fh:
            while block := fh.read(_BLOCK):
                h.update(block)
    return h.hexdigest()
