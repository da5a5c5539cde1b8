"""Qt-free state of the "On the line" page: the project's conductor library.

The library starts as a copy of the bundled conductors (``resources/conductors``); the
engineer edits, adds and removes entries, and the project file keeps them (key ``"span"``
of ``sbgui-project/1``: ``{"conductors": [sbcore-conductor/1 objects], "selected": i,
"positions_m": [start, stop, step]}``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from sbcore.span import ConductorError, SpanCase, conductor_library, span_from_dict, span_to_dict

__all__ = ["SpanState", "DEFAULT_SWEEP_M"]

#: default damper-distance sweep (start, stop, step) [m]
DEFAULT_SWEEP_M = (0.5, 3.0, 0.05)


@dataclass(frozen=True)
class SpanState:
    """The conductor library, the selected entry and the position sweep.

    Attributes
    ----------
    cases : tuple of SpanCase
    selected : int
        Index into ``cases``.
    positions_m : (start, stop, step)
        Damper distances of the sweep [m].
    """

    cases: tuple[SpanCase, ...]
    selected: int = 0
    positions_m: tuple[float, float, float] = DEFAULT_SWEEP_M

    @classmethod
    def bundled(cls) -> SpanState:
        """The bundled conductor library, first entry selected."""
        return cls(conductor_library())

    @property
    def case(self) -> SpanCase | None:
        return self.cases[self.selected] if self.cases else None

    def with_case(self, case: SpanCase, index: int | None = None) -> SpanState:
        """Replace entry ``index`` (default: the selected one)."""
        i = self.selected if index is None else index
        cases = list(self.cases)
        cases[i] = case
        return replace(self, cases=tuple(cases))

    def with_added(self, case: SpanCase) -> SpanState:
        """Append ``case`` and select it."""
        return replace(self, cases=(*self.cases, case), selected=len(self.cases))

    def without_selected(self) -> SpanState:
        if not self.cases:
            return self
        cases = self.cases[: self.selected] + self.cases[self.selected + 1:]
        return replace(self, cases=cases, selected=max(0, min(self.selected, len(cases) - 1)))

    def to_dict(self) -> dict[str, Any]:
        return {"conductors": [span_to_dict(c) for c in self.cases], "selected": self.selected,
                "positions_m": list(self.positions_m)}

    @classmethod
    def from_dict(cls, data: Any, source: str | None = None) -> SpanState:
        """Read the project's ``"span"`` entry (None/absent: the bundled library)."""
        if data is None:
            return cls.bundled()
        if not isinstance(data, dict) or not isinstance(data.get("conductors", []), list):
            raise ConductorError("must be an object with a list 'conductors'", file=source, field="span")
        cases = []
        for i, raw in enumerate(data.get("conductors", [])):
            try:
                cases.append(span_from_dict(raw, source))
            except ConductorError as err:
                raise ConductorError(err.message, file=source,
                                     field=f"span.conductors[{i}].{err.field}" if err.field
                                     else f"span.conductors[{i}]") from None
        selected = data.get("selected", 0)
        if not isinstance(selected, int) or not 0 <= selected < max(1, len(cases)):
            selected = 0
        pos = data.get("positions_m", list(DEFAULT_SWEEP_M))
        if (not isinstance(pos, list) or len(pos) != 3
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in pos)
                or not 0 < pos[0] <= pos[1] or pos[2] <= 0):
            raise ConductorError("must be [start, stop, step] with 0 < start <= stop, step > 0",
                                 file=source, field="span.positions_m")
        return cls(tuple(cases), selected, (float(pos[0]), float(pos[1]), float(pos[2])))
