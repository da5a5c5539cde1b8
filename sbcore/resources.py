"""Where the project's bundled resources live (icons, style sheet, conductor library, templates).

The top-level ``resources/`` folder of the source tree is the one place for them.  In an
installed wheel they are shipped as ``sbcore/_resources`` (see ``pyproject.toml``); in a
source checkout or an editable install the folder beside the packages is used.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["resource_dir", "resource_path"]


def resource_dir() -> Path:
    """The folder holding the bundled resources.

    Returns
    -------
    Path
        ``<checkout>/resources`` in a source tree, else the copy installed with the package.
    """
    here = Path(__file__).resolve().parent
    for candidate in (here.parent / "resources", here / "_resources"):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"the bundled resources are missing (looked in {here.parent / 'resources'})")


def resource_path(*parts: str) -> Path:
    """A path inside the bundled resources, e.g. ``resource_path("conductors", "aster570.json")``."""
    return resource_dir().joinpath(*parts)
