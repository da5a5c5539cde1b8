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
_MEMO_SIZE = 512
# digests of files seen unchanged (same inode, size and modification time in ns): an export
# that names twenty recordings does not read them all again in the GUI thread
_memo: dict[tuple[str, int, int, int], str] = {}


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
    if not p.is_dir():
        return _one_file(p)
    h = hashlib.sha256()
    for q in sorted(q for q in p.rglob("*") if q.is_file()):
        h.update(q.relative_to(p).as_posix().encode("utf-8") + b"\0")
        _feed(h, q)
    return h.hexdigest()


def _feed(h: hashlib._Hash, path: Path) -> None:
    with open(path, "rb") as fh:
        while block := fh.read(_BLOCK):
            h.update(block)


def _one_file(path: Path) -> str:
    st = os.stat(path)
    key = (str(path.resolve()), st.st_ino, st.st_size, st.st_mtime_ns)
    digest = _memo.get(key)
    if digest is None:
        h = hashlib.sha256()
        _feed(h, path)
        digest = h.hexdigest()
        if len(_memo) >= _MEMO_SIZE:
            _memo.clear()
        _memo[key] = digest
    return digest
