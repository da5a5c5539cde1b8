"""Applying a fit or diagnosis result to the model as it is *now* (a three-way merge), Qt-free.

A fit starts from the model ``start``; while it runs the user may edit the model (now
``current``).  Applying the result changes only the fitted parameters:

- a fitted parameter the user left alone (``current == start``) takes the fitted value;
- one the user changed meanwhile is a :class:`Conflict` (the user chooses);
- a per-recording parameter (one value per recording, ``name[label]``) cannot be one
  model value: a :class:`PerRecordingChoice` (the user picks the recording, or keeps the
  model's value);
- every other edit made meanwhile stays.

A diagnosis proposes a whole model; its changes against ``start`` (parameters and the
nonlinear elements) are merged the same way.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

from sbcore.model import Damper
from sbcore.parameters import get_parameter, parameter_names, with_parameters

__all__ = ["Conflict", "PerRecordingChoice", "MergePlan", "plan_fit_merge",
           "plan_model_merge", "split_per_recording"]


def _same(a: float, b: float) -> bool:
    return a == b or (math.isfinite(a) and math.isfinite(b)
                      and abs(a - b) <= 1e-12 * max(abs(a), abs(b)))


@dataclass(frozen=True)
class Conflict:
    """A parameter the result changes and the user changed too, since the run started."""

    name: str
    start: float
    current: float
    proposed: float


@dataclass(frozen=True)
class PerRecordingChoice:
    """A per-recording result: one value per recording label; the model holds one."""

    name: str
    values: Mapping[str, float]
    current: float


@dataclass(frozen=True)
class MergePlan:
    """What applying a result does to the current model.

    Attributes
    ----------
    updates : mapping
        Parameters that take the result's value without asking.
    conflicts : tuple of Conflict
    per_recording : tuple of PerRecordingChoice
    nonlinear : tuple or None
        The result's nonlinear elements, when it changes them (None: unchanged).
    nonlinear_conflict : bool
        The user also changed the nonlinear elements since the start.
    structure : Damper or None
        The result changes the model's structure (arms, sensors): its whole model.
    structure_conflict : bool
        ... and the user edited the model since the start: taking it loses those edits
        (ask).
    """

    updates: Mapping[str, float]
    conflicts: tuple[Conflict, ...] = ()
    per_recording: tuple[PerRecordingChoice, ...] = ()
    nonlinear: tuple[Any, ...] | None = None
    nonlinear_conflict: bool = False
    structure: Damper | None = None
    structure_conflict: bool = False

    @property
    def needs_questions(self) -> bool:
        return bool(self.conflicts or self.per_recording or self.nonlinear_conflict
                    or self.structure_conflict)

    def apply(self, current: Damper, choices: Mapping[str, float] | None = None, *,
              take_nonlinear: bool = True) -> Damper:
        """``current`` with the updates and the user's ``choices`` (name -> value) applied.

        A conflict or per-recording parameter missing from ``choices`` keeps its current
        value; ``take_nonlinear`` says whether a conflicting nonlinear list is taken.
        """
        if self.structure is not None:
            return self.structure
        values = dict(self.updates)
        values.update(choices or {})
        model = with_parameters(current, values) if values else current
        if self.nonlinear is not None and (take_nonlinear or not self.nonlinear_conflict):
            model = replace(model, nonlinear=self.nonlinear)
        return model


def split_per_recording(parameters: Mapping[str, float]
                        ) -> tuple[dict[str, float], dict[str, dict[str, float]]]:
    """Shared parameters and per-recording ones (``name[label]`` -> name -> label -> value)."""
    shared: dict[str, float] = {}
    per: dict[str, dict[str, float]] = {}
    for key, value in parameters.items():
        if key.endswith("]") and "[" in key:
            name, _, label = key[:-1].partition("[")
            per.setdefault(name, {})[label] = float(value)
        else:
            shared[key] = float(value)
    return shared, per


def _value(damper: Damper, name: str) -> float:
    try:
        return float(get_parameter(damper, name))
    except (ValueError, KeyError):
        return math.nan


def plan_fit_merge(start: Damper, current: Damper, fitted: Mapping[str, float]) -> MergePlan:
    """The plan for applying fitted ``parameters`` (from a fit started at ``start``)."""
    shared, per = split_per_recording(fitted)
    updates: dict[str, float] = {}
    conflicts = []
    for name, value in shared.items():
        s, c = _value(start, name), _value(current, name)
        if math.isnan(c):
            continue  # the parameter no longer exists (its arm was removed)
        if _same(c, s) or _same(c, value):
            if not _same(c, value):
                updates[name] = value
        else:
            conflicts.append(Conflict(name, s, c, value))
    choices = tuple(PerRecordingChoice(name, values, _value(current, name))
                    for name, values in per.items() if not math.isnan(_value(current, name)))
    return MergePlan(updates, tuple(conflicts), choices)


def plan_model_merge(start: Damper, current: Damper, proposed: Damper) -> MergePlan:
    """The plan for applying a whole ``proposed`` model (a diagnosis) found from ``start``."""
    same_structure = (
        tuple((a.name, a.side, a.cable.damping.law) for a in start.arms)
        == tuple((a.name, a.side, a.cable.damping.law) for a in proposed.arms)
        and tuple((s.name, s.arm) for s in start.sensors)
        == tuple((s.name, s.arm) for s in proposed.sensors)
        and start.clamp.pitching == proposed.clamp.pitching)
    if not same_structure:  # arms or sensors differ: only the whole model can be taken
        return MergePlan({}, structure=proposed, structure_conflict=current != start)
    changed = {n: _value(proposed, n) for n in parameter_names(proposed)
               if not _same(_value(proposed, n), _value(start, n))}
    plan = plan_fit_merge(start, current, changed)
    nonlinear = None
    conflict = False
    if tuple(proposed.nonlinear) != tuple(start.nonlinear):
        nonlinear = tuple(proposed.nonlinear)
        conflict = tuple(current.nonlinear) != tuple(start.nonlinear)
    return replace(plan, nonlinear=nonlinear, nonlinear_conflict=conflict)
