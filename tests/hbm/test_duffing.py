"""Duffing oscillator: closed-form single-term solution, turning points, stability,
time integration through the jump region, convergence in the harmonic count."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore import hbm
from sbcore.hbm.reference import steady_state

from .systems import duffing, duffing_closed_form_omega

PAR = dict(m=1.0, c=0.02, k=1.0, k3=1.0, F=0.1)


@pytest.fixture(scope="module")
def branch_h1():
    return hbm.continuation(duffing(**PAR), 0.5, 2.5, harmonics=1)


def _closed_form_residual(w, A, m, c, k, k3, F):
    return ((k - m * w**2 + 0.75 * k3 * A**2) ** 2 + (c * w) ** 2) * A**2 - F**2


def test_h1_points_satisfy_closed_form(branch_h1):
    b = branch_h1
    assert b.converged.all()
    r = _closed_form_residual(b.omega, b.amplitude(0), **PAR)
    assert np.max(np.abs(r)) < 1e-9 * PAR["F"] ** 2 * 1e3


def _closed_form_turning_points():
    """Frequencies where omega(A) of the closed form is stationary (upper-root extrema)."""
    A = np.linspace(0.01, 3.0, 300001)
    hi = duffing_closed_form_omega(A, **PAR)[1]
    hi = hi[np.isfinite(hi)]
    d = np.diff(hi)
    i = np.nonzero(d[:-1] * d[1:] < 0)[0] + 1
    return np.sort(hi[i])


def _refine_turning(b, j):
    # parabola omega(s) through the three points around the turning point
    s = np.arange(-1, 2)
    c = np.polyfit(s, b.omega[j - 1:j + 2], 2)
    return c[2] - c[1] ** 2 / (4 * c[0])


def test_turning_points_where_closed_form_puts_them(branch_h1):
    b = branch_h1
    tp = b.turning_points()
    assert len(tp) == 2
    expected = _closed_form_turning_points()
    assert len(expected) == 2
    got = sorted(_refine_turning(b, j) for j in tp)
    assert got == pytest.approx(expected, rel=2e-3)


def test_stability_changes_exactly_at_turning_points(branch_h1):
    b = branch_h1
    tp = b.turning_points()
    st = b.stable
    i0, i1 = sorted(tp)
    assert st[: i0 - 1].all() and st[i1 + 2:].all()
    assert not st[i0 + 1: i1 - 1].any()  # the middle branch is unstable


def test_downward_sweep_follows_same_curve(branch_h1):
    b = hbm.continuation(duffing(**PAR), 2.5, 0.5, harmonics=1)
    assert b.converged.all()
    assert b.omega[0] == 2.5 and b.omega[-1] == 0.5
    assert len(b.turning_points()) == 2
    r = _closed_form_residual(b.omega, b.amplitude(0), **PAR)
    assert np.max(np.abs(r)) < 1e-8


def test_continuation_is_a_generator_that_can_be_stopped():
    it = hbm.iter_continuation(duffing(**PAR), 0.5, 2.5, harmonics=1, stability=False)
    first = [next(it) for _ in range(5)]
    it.close()
    assert all(p.converged for p in first)
    assert first[0].omega == 0.5 and first[-1].omega > 0.5
    assert all(p.stable is None for p in first)


def test_multi_harmonic_against_time_integration_in_jump_region():
    """H = 7 at frequencies including the three-solution region: the stable upper and
    lower branches at the same frequency each match long time integration started on them."""
    s = duffing(**PAR)
    b = hbm.continuation(s, 0.5, 2.5, harmonics=7)
    tp = sorted(b.turning_points())
    assert len(tp) == 2
    w_test = [0.8, 1.6, 2.0]
    upper = np.arange(0, tp[0])
    lower = np.arange(tp[1], len(b))
    checked = 0
    for w in w_test:
        for part in (upper, lower):
            om = b.omega[part]
            if not (om.min() < w < om.max()):
                continue
            j = part[np.argmin(np.abs(om - w))]
            sol = hbm.solve(s, w, harmonics=7, initial=b.coefficients[j])
            assert sol.converged
            ref = steady_state(s, w, harmonics=7, initial=sol.coefficients * 1.002,
                               rtol_steady=1e-6, rtol=1e-8, method="DOP853")  # smooth: 8th order
            assert ref.settled
            err = abs(sol.harmonic(1)[0] - ref.harmonic(1)[0]) / abs(ref.harmonic(1)[0])
            assert err < 1e-4
            checked += 1
    assert checked >= 4  # both branches at 1.6 and 2.0, one at 0.8


def test_convergence_with_harmonic_count():
    """Strongly nonlinear point on the upper branch (k3 A^2 ~ 4 k): the fundamental
    converges fast and monotonically as H grows."""
    s = duffing(m=1.0, c=0.05, k=1.0, k3=1.0, F=0.3)
    b = hbm.continuation(s, 0.5, 2.0, harmonics=1, stability=False)
    assert b.amplitude(0)[-1] > 2.0  # still on the upper branch
    x1 = b.coefficients[-1]
    sols = {}
    for H in (1, 3, 5, 7, 9, 15):
        init = np.zeros((2 * H + 1, 1))
        init[:3] = x1
        sols[H] = hbm.solve(s, 2.0, harmonics=H, initial=init)
        assert sols[H].converged
    ref = sols[15].harmonic(1)[0]
    errs = np.array([abs(sols[H].harmonic(1)[0] - ref) / abs(ref) for H in (1, 3, 5, 7, 9)])
    assert np.all(np.diff(errs) < 0)
    assert errs[0] > 1e-3 and errs[2] < 1e-5 and errs[-1] < 1e-8
