"""Two stable states at one step: the one the data are on (a jump that comes early).

A hardening (or softening) resonance overhangs: over a band of frequencies the damper has
two stable steady states, and a stepped-sine sweep follows one of them up to its fold,
where it jumps to the other.  The jump can come early: near the fold the followed state's
basin of attraction shrinks, and a small disturbance of the rig (the step change of the
frequency, a transient of the exciter) sends the damper to the other state.  Which of the
two states a reading was taken in is therefore not fixed by the model alone; the data
show it.  (The harmonic-balance sweep itself is no arbiter either: how far it follows a
branch between two recorded steps depends on its continuation — an engine change of
the step control, ``41e8c52``, moved one shaker step of a cubic candidate from one state
to the other and a third of the candidate's chi-square with it.)

:func:`early_jump_channels` solves every recording twice, in the recorded order (the
*primary* state) and in the opposite order (where a model has two stable states, the
opposite sweep follows the other one); where the two differ the steps form a window.  In
each window the readings follow the primary state up to some step and the other state
from there on — one jump, as a sweep makes it — and the step is chosen where the data fit
best (noise-weighted log residuals of every fitted channel of the recording; on a tie the
recorded sweep's own state, and a window without data keeps it).  Where the two sweeps
agree, nothing changes, so a model without an overhang in the recorded band (a linear or
a mildly nonlinear one) is evaluated exactly as before, at twice the sweeps.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from .nonlinear import harmonic_balance_channels

if TYPE_CHECKING:
    from ..recordings import SteppedSine
    from .problem import ChannelData, HarmonicBalance
    from .spec import ParameterLayout

__all__ = ["SAME_STATE_REL", "early_jump_channels", "jump_choice"]

#: two solutions of one step are the same state when every channel agrees to this
#: relative difference (Newton converges to ~1e-8; distinct states differ by far more)
SAME_STATE_REL = 1e-4
#: cost of a reading whose model value is not finite (a step that did not converge)
_NONFINITE_COST = 1e12


def _windows(differ: np.ndarray) -> list[tuple[int, int]]:
    """Runs ``[lo, hi)`` of consecutive True in ``differ`` (1-d bool)."""
    d = np.concatenate([[False], np.asarray(differ, bool), [False]]).astype(int)
    edges = np.diff(d)
    return [(int(lo), int(hi)) for lo, hi in zip(np.flatnonzero(edges == 1),
                                                 np.flatnonzero(edges == -1), strict=True)]


def _step_costs(model: dict[str, np.ndarray], rows: np.ndarray,
                channels: Sequence[ChannelData]) -> np.ndarray:
    """(P, len(rows)) noise-weighted squared log residual of each member at each step."""
    P = next(iter(model.values())).shape[0]
    cost = np.zeros((P, rows.size))
    pos = {int(r): j for j, r in enumerate(rows)}
    with np.errstate(divide="ignore", invalid="ignore"):
        for c in channels:
            j = np.array([pos[int(r)] for r in c.rows], dtype=int)
            z = np.log(model[c.channel][:, c.rows] / c.data[None])
            e = (z.real / c.sigma_magnitude) ** 2 + (z.imag / c.sigma_phase_rad) ** 2
            cost[:, j] += np.where(np.isfinite(e), e, _NONFINITE_COST)  # rows are unique
    return cost


def jump_choice(primary: dict[str, np.ndarray], alternate: dict[str, np.ndarray],
                rows: np.ndarray | None, channels: Sequence[ChannelData]) -> np.ndarray:
    """Where one recording's readings are taken in the other state.

    Parameters
    ----------
    primary, alternate : dict
        Channel -> (P, n) model response of the sweep in the recorded order and of the
        sweep in the opposite order.
    rows : ndarray of int or None
        The steps solved (sorted); ``None``: none.
    channels : sequence of ChannelData
        The fitted channels of this recording (data and weights).

    Returns
    -------
    numpy.ndarray
        (P, n) bool, True at the steps whose reading is in the alternate state.
    """
    P, n = next(iter(primary.values())).shape
    choice = np.zeros((P, n), dtype=bool)
    if rows is None or not rows.size:
        return choice
    rows = np.asarray(rows, dtype=int)
    differ = np.zeros((P, rows.size), dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        for k, v in primary.items():
            u, w = v[:, rows], alternate[k][:, rows]
            scale = np.maximum(np.abs(u), np.abs(w))
            both = np.isfinite(u) & np.isfinite(w)
            differ |= np.where(both, np.abs(u - w) > SAME_STATE_REL * scale,
                               np.isfinite(u) != np.isfinite(w))
    if not differ.any():
        return choice
    cp = _step_costs(primary, rows, channels)
    ca = _step_costs(alternate, rows, channels)
    for p in np.flatnonzero(differ.any(axis=1)):
        for lo, hi in _windows(differ[p]):
            # the jump before window step i (i = hi - lo: no jump inside the window)
            up = np.concatenate([[0.0], np.cumsum(cp[p, lo:hi])])
            down = np.concatenate([np.cumsum(ca[p, lo:hi][::-1])[::-1], [0.0]])
            total = up + down
            i = int(hi - lo) if total[-1] <= total.min() else int(np.argmin(total))
            choice[p, rows[lo + i:hi]] = True
    return choice


def early_jump_channels(layout: ParameterLayout, X: np.ndarray,
                        recordings: Sequence[SteppedSine], rows: Sequence[np.ndarray | None],
                        settings: HarmonicBalance, channels: Sequence[ChannelData],
                        cancel: Callable[[], bool] | None = None
                        ) -> tuple[list[dict[str, np.ndarray]], np.ndarray,
                                   list[np.ndarray]]:
    """The harmonic-balance model of a population with early jumps (module docstring).

    Parameters
    ----------
    layout, X, recordings, rows, settings, cancel
        As :func:`sbcore.fitting.nonlinear.harmonic_balance_channels`.
    channels : sequence of ChannelData
        The problem's fitted channels (the data that choose the state).

    Returns
    -------
    channels : list of dict
        Per recording, channel -> (P, n); NaN at steps not solved or not converged in
        the state chosen.
    nonconverged : numpy.ndarray
        (P,) steps without a converged value in the state chosen.
    choice : list of numpy.ndarray
        Per recording, (P, n) bool: True where the alternate state was chosen.
    """
    primary, _ = harmonic_balance_channels(layout, X, recordings, rows, settings, cancel)
    reverse = [None if r is None else np.asarray(r)[::-1] for r in rows]
    alternate, _ = harmonic_balance_channels(layout, X, recordings, reverse, settings, cancel)
    out, choices = [], []
    bad = np.zeros(np.atleast_2d(X).shape[0], dtype=int)
    for r, (pri, alt) in enumerate(zip(primary, alternate, strict=True)):
        rr = rows[r] if r < len(rows) else None
        choice = jump_choice(pri, alt, rr, [c for c in channels if c.recording == r])
        merged = {k: np.where(choice, alt[k], v) for k, v in pri.items()}
        if rr is not None and len(rr):
            first = next(iter(merged.values()))
            bad += np.count_nonzero(~np.isfinite(first[:, rr]), axis=1)
        out.append(merged)
        choices.append(choice)
    return out, bad, choices
