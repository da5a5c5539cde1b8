"""Markers shared by the tests."""

from __future__ import annotations


class _Deleted:
    """Marks a field to delete from a file under test.  Its repr is stable: parametrize
    ids must not change between runs, or pytest-xdist's workers collect different tests."""

    def __repr__(self) -> str:
        return "<deleted>"


DELETED = _Deleted()
