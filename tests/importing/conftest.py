"""Known recordings for the import tests: the sample campaign's files."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sbcore.recordings import SteppedSine, load_steppedsine

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


@pytest.fixture(scope="session")
def cam() -> SteppedSine:
    return load_steppedsine(SAMPLE / "cam_0p5mm.csv")


@pytest.fixture(scope="session")
def shaker() -> SteppedSine:
    return load_steppedsine(SAMPLE / "shaker_0p1ms.csv")


def at_level(rec: SteppedSine, base: np.ndarray) -> SteppedSine:
    """The same transmissibilities and apparent mass at an exactly held base level."""
    scale = base / rec.base_acc_amp_m_s2
    return replace(rec, base_acc_amp_m_s2=base, polar=None, force_polar=None,
                   channels={n: v * scale for n, v in rec.channels.items()},
                   force=None if rec.force is None else rec.force * scale)
