"""Acceptance: systems of NLvib (Krack & Gross) reproduced and checked against long time
integration, through the turning points, within 1 % of the response range."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore import hbm
from sbcore.hbm.reference import steady_state

from .systems import nlvib_beam, nlvib_two_dof_cubic


@pytest.fixture(scope="module")
def chain_branch():
    return hbm.continuation(nlvib_two_dof_cubic(), 0.8, 1.4, harmonics=7)


def test_two_dof_cubic_chain_has_turning_points_and_matches_time_integration(chain_branch):
    s, b = nlvib_two_dof_cubic(), chain_branch
    assert b.converged.all()
    tp = b.turning_points()
    assert len(tp) >= 2
    a = b.amplitude(1)
    span = a.max() - a.min()
    # NLvib reports Neimark-Sacker instability on the upper branch before the fold:
    # Hill's method must flag an unstable stretch there.
    assert (~b.stable).sum() >= 3
    picks = [5, int(np.argmax(a)), tp[0] - 1, tp[-1] + 1, len(b) - 5]
    for j in picks:
        assert b.stable[j]
        ref = steady_state(s, b.omega[j], harmonics=7, initial=b.coefficients[j] * 1.001,
                           rtol_steady=1e-6, rtol=1e-8, method="DOP853")  # smooth: 8th order
        assert ref.settled
        assert abs(abs(ref.harmonic(1)[1]) - a[j]) < 0.01 * span
        assert abs(abs(ref.harmonic(1)[1]) - a[j]) < 1e-5 * a[j]


def test_two_dof_chain_sweep_down_gives_same_turning_points(chain_branch):
    down = hbm.continuation(nlvib_two_dof_cubic(), 1.4, 0.8, harmonics=7, stability=False)
    assert down.converged.all()
    w_up = np.sort(chain_branch.omega[chain_branch.turning_points()])
    w_dn = np.sort(down.omega[down.turning_points()])
    assert len(w_up) == len(w_dn)
    assert np.allclose(w_up, w_dn, rtol=2e-3)


@pytest.mark.parametrize("fex, picks", [(0.2, ("peak", 0.25, 0.75)),
                                        pytest.param(1.0, ("peak", 0.3), marks=pytest.mark.slow)])
def test_beam_with_dry_friction_matches_time_integration(fex, picks):
    s, w0, w1, tip = nlvib_beam(fex)
    b = hbm.continuation(s, w0, w1, harmonics=7, stability=False)
    assert b.converged.all()
    assert b.omega[0] == w0 and b.omega[-1] == w1
    a = b.amplitude(tip)
    span = a.max() - a.min()
    for p in picks:
        j = int(np.argmax(a)) if p == "peak" else int(p * (len(b) - 1))
        ref = steady_state(s, b.omega[j], harmonics=7, initial=b.coefficients[j],
                           rtol_steady=1e-5, rtol=1e-7, method="LSODA")
        assert ref.settled
        assert abs(abs(ref.harmonic(1)[tip]) - a[j]) < 0.01 * span


def test_beam_friction_amplitude_dependence():
    """More force -> the contact slips more: the peak moves from the stuck towards the
    free-sliding first resonance."""
    peaks = []
    for fex in (0.2, 1.0):
        s, w0, w1, tip = nlvib_beam(fex)
        b = hbm.continuation(s, w0, w1, harmonics=3, stability=False)
        peaks.append(b.omega[np.argmax(b.amplitude(tip) / fex)])
    assert peaks[1] < peaks[0]
