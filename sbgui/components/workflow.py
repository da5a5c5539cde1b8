"""The lab workflow model → recordings → fit → diagnose, and where a project stands in it
(Qt-free; the first-start guidance shows it)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["WorkflowStep", "workflow_steps", "next_hint"]


@dataclass(frozen=True)
class WorkflowStep:
    number: int
    name: str
    done: bool
    how: str


def workflow_steps(project: object) -> tuple[WorkflowStep, ...]:
    """The four steps and whether ``project`` has done each."""
    p = project
    n = len(p.recordings)  # type: ignore[attr-defined]
    return (
        WorkflowStep(1, "model", True, "Model page: the damper's clamp, arms, sensors"),
        WorkflowStep(2, f"recordings ({n})" if n else "recordings", n > 0,
                     "File → Open recordings… (Ctrl+R) or drop files on the window"),
        WorkflowStep(3, "fit", p.latest_fit is not None,  # type: ignore[attr-defined]
                     "Fit page: tick parameters, Start (Ctrl+Enter), then Apply"),
        WorkflowStep(4, "diagnose", p.diagnosis is not None,  # type: ignore[attr-defined]
                     "Diagnosis page: Run (Ctrl+Enter) to find the missing physics"),
    )


def next_hint(project: object) -> str:
    """One line: the steps with ✓ and what to do next."""
    steps = workflow_steps(project)
    marks = "  →  ".join(f"{s.number}. {s.name} {'✓' if s.done else '·'}" for s in steps)
    todo = next((s for s in steps if not s.done), None)
    tail = f"Next: {todo.how}." if todo else "All done: export a report (File → Export)."
    return f"{marks}      {tail}"
