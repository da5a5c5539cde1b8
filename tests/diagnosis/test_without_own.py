"""The reference of a later step's gains (``Diagnoser._without_own``).

The first holdout's triple on the two-arm stiff damper (the other arm, three-slider
friction, a 25 g mass on h2) once named a fourth effect, a 3 g mass on h1: its polish moved
the added arm's geometry on, and the gain was credited to the mass.  A regression campaign
now (tuned on); its recordings (exact time integration, minutes to simulate) are checked in
as the suite's cache writes them.
"""

from __future__ import annotations

import pytest

from sbcore.diagnosis import diagnose

from . import ladder_holdout
from .test_ladder import _recordings


@pytest.mark.slow
def test_a_later_step_is_not_credited_with_the_earlier_ones_convergence() -> None:
    case = next(c for c in ladder_holdout.CASES
                if c.name == "hold_triple_arm+friction+mass_stiff")
    d = diagnose(case.model, _recordings(case), seed=1)
    assert sorted(d.effects) == sorted(case.expect.effects), d.explanation[-600:]
    assert d.final is not None
    v = d.final.fitted_values
    assert v["h2.mass_kg"] == pytest.approx(0.025, rel=0.3)
    assert "h1.mass_kg" not in v or v["h1.mass_kg"] == 0.0
    assert d.final_error < 0.1 * d.baseline_error
