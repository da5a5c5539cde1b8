"""Recordings: stepped-sine files, derived quantities, resonance estimates, time-history
reduction and UFF 58 exchange.

``SteppedSine``, ``load_steppedsine`` and ``save_steppedsine`` are the contract names
(docs/dev/contracts.md); the rest is documented in docs/recordings.md.
"""

from __future__ import annotations

from .csvfile import (
    check_against,
    format_steppedsine,
    load_steppedsine,
    parse_steppedsine,
    save_steppedsine,
)
from .steppedsine import FORMAT, SteppedSine

__all__ = [
    "FORMAT",
    "SteppedSine",
    "check_against",
    "format_steppedsine",
    "load_steppedsine",
    "parse_steppedsine",
    "save_steppedsine",
]
