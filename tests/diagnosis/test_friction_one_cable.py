"""Friction in one of two equal cables: the friction candidate must be able to leave the
other cable linear (its own slip fraction down to none).  With a floor of 0.02 on it the
fit kept the other cable slipping, and in the eighth holdout's friction single (five
recordings, on error-free stepped-sine readings too) a cubic spring was adopted on top to
stiffen it back.  This smaller campaign (three cam levels) keeps to friction on the old
bound as well, but there its fit pins cable ``b`` at the 0.02 floor: the assertion on
``b`` fails on it."""

from __future__ import annotations

from sbcore.diagnosis import diagnose
from sbcore.nonlinear import StrandFriction

from . import ladder_suite as L
from .ladder_holdout8 import compact


def test_friction_in_one_of_two_equal_cables_is_friction_alone() -> None:
    cp = compact()
    truth = L.LadderTruth(cp, (StrandFriction("a", 0.3, (0.1, 0.3, 0.9)),))
    rigs = tuple(L.Rig("cam", e, (4.5, 20.0, 0.5), force=False) for e in (0.3, 0.8, 1.6))
    case = L.LadderCase("friction_one_of_two_equal_cables", "single", truth, L.detuned(cp),
                        rigs, L.QUIET, L.Expectation(("friction_hysteresis",)), seed=1604)
    d = diagnose(case.model, case.recordings(), seed=1)
    assert [st.effect for st in d.steps] == ["friction_hysteresis"]
    values = d.steps[0].candidate.fit.fitted_values
    assert values["b.strand_slip_fraction"] < 0.01  # cable b left linear
    assert abs(values["a.strand_slip_fraction"] - 0.3) < 0.03
