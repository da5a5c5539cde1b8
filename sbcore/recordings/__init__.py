"""Recordings: stepped-sine files, derived quantities, resonance estimates, time-history
reduction and UFF 58 exchange.

``SteppedSine``, ``load_steppedsine`` and ``save_steppedsine`` are the contract names
(docs/dev/contracts.md); the rest is documented in docs/recordings.md.
"""

from __future__ import annotations

from .anyfile import load_recording, load_recording_with_quality
from .csvfile import (
    check_against,
    format_steppedsine,
    load_steppedsine,
    parse_steppedsine,
    save_steppedsine,
)
from .resonance import ResonanceEstimate, estimate_resonances
from .steppedsine import FORMAT, SteppedSine
from .timefiles import (
    load_timehistory,
    read_timehistory_csv,
    read_timehistory_tdms,
    read_timehistory_uff,
)
from .timehistory import StepQuality, StepRecord, TimeHistorySet, reduce_steps
from .uff import (
    TransmissibilitySet,
    load_steppedsine_uff,
    read_uff_transmissibility,
    save_steppedsine_uff,
    write_uff_transmissibility,
)

__all__ = [
    "load_recording",
    "load_recording_with_quality",
    "FORMAT",
    "ResonanceEstimate",
    "StepQuality",
    "StepRecord",
    "SteppedSine",
    "TimeHistorySet",
    "TransmissibilitySet",
    "check_against",
    "estimate_resonances",
    "format_steppedsine",
    "load_steppedsine",
    "load_steppedsine_uff",
    "load_timehistory",
    "parse_steppedsine",
    "read_timehistory_csv",
    "read_timehistory_tdms",
    "read_timehistory_uff",
    "read_uff_transmissibility",
    "reduce_steps",
    "save_steppedsine",
    "save_steppedsine_uff",
    "write_uff_transmissibility",
]
