"""Synthetic campaigns for tests, benchmarks and sample data (never production code).

:mod:`.campaign` is the repository's one truth simulator: a :class:`Truth` (what the
laboratory damper really is) recorded on a cam or shaker rig with calibration errors and
noise (:func:`simulate`, :func:`simulate_campaign`), and the raw time histories a rig
would sample (:func:`time_histories`; written by
:func:`sbcore.recordings.timewriter.write_timehistory_csv`).
"""

from __future__ import annotations

from .campaign import (
    DEFAULT_NOISE,
    CamTest,
    Noise,
    ShakerTest,
    Truth,
    base_excitation,
    simulate,
    simulate_campaign,
    time_histories,
)

__all__ = [
    "DEFAULT_NOISE",
    "CamTest",
    "Noise",
    "ShakerTest",
    "Truth",
    "base_excitation",
    "simulate",
    "simulate_campaign",
    "time_histories",
]
