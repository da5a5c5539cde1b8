"""The one file checksum: equal to hashlib's digest of the bytes; folders by names and contents."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from sbcore.checksum import file_sha256


def test_file_digest_is_sha256_of_its_bytes(tmp_path: Path) -> None:
    data = bytes(range(256)) * 9000  # > 2 MiB: several read blocks
    path = tmp_path / "a.bin"
    path.write_bytes(data)
    assert file_sha256(path) == hashlib.sha256(data).hexdigest()
    assert file_sha256(str(path)) == hashlib.sha256(data).hexdigest()


def test_folder_digest_depends_on_names_and_contents(tmp_path: Path) -> None:
    folder = tmp_path / "steps"
    folder.mkdir()
    (folder / "s1.csv").write_text("1\n")
    (folder / "s2.csv").write_text("2\n")
    expected = hashlib.sha256(b"s1.csv\x00" + b"1\n" + b"s2.csv\x00" + b"2\n").hexdigest()
    assert file_sha256(folder) == expected
    (folder / "s2.csv").rename(folder / "s3.csv")
    assert file_sha256(folder) != expected


def test_a_changed_file_is_read_again(tmp_path: Path) -> None:
    """The memo of unchanged files never hides a change of the bytes."""
    path = tmp_path / "r.csv"
    path.write_bytes(b"abc")
    first = file_sha256(path)
    assert file_sha256(path) == first
    path.write_bytes(b"abd")  # same size, new bytes (and a new modification time)
    os.utime(path, ns=(1, 1))
    assert file_sha256(path) == hashlib.sha256(b"abd").hexdigest()
    replacement = tmp_path / "new"
    replacement.write_bytes(b"xyz")
    os.utime(replacement, ns=(1, 1))
    replacement.replace(path)  # same size and time, another inode
    assert file_sha256(path) == hashlib.sha256(b"xyz").hexdigest()
