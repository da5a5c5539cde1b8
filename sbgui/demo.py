"""The bundled sample project that ``sbgui --demo`` opens."""

from __future__ import annotations

from pathlib import Path

from sbcore.errors import InputError

from .project import Project

__all__ = ["sample_data_dir", "demo_project"]


def sample_data_dir() -> Path:
    """``sample_data/`` of the source tree (next to the ``sbgui`` package)."""
    return Path(__file__).resolve().parent.parent / "sample_data"


def demo_project(folder: Path | None = None) -> tuple[Project, list[InputError]]:
    """``sample.sbproj`` (as an untitled copy) when present, else the half model plus every
    CSV that loads.

    Returns the project and the problems of files that were skipped.
    """
    folder = sample_data_dir() if folder is None else folder
    sbproj = folder / "sample.sbproj"
    if sbproj.is_file():
        project, problems = Project.open(sbproj)
        project.forget_path()  # Save asks for a new name: the sample stays as shipped
        return project, problems
    model = folder / "sample_half_model.json"
    if not model.is_file():
        model = folder / "sample_damper.json"
    project = Project.from_model_file(model)
    problems = project.add_recordings(sorted(folder.glob("*.csv")))
    project.mark_clean()
    return project, problems
