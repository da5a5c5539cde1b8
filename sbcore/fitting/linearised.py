"""The screening model of a fitting problem: harmonic balance linearised at frozen amplitudes.

A fit on top of a nonlinear model (the diagnosis, once strand friction or a cubic spring
has been adopted) costs a set of harmonic-balance sweeps per model evaluation.  To *rank*
several linear extensions of such a model, each can be fitted against the model's
equivalent linearisation instead: every nonlinear element is replaced, at every recorded
step, by its describing function at the amplitude it has in the harmonic-balance solution
of the model so far (:mod:`sbcore.hbm.linearised`).  The result is a linear model per step
— one complex solve per step and member, no Newton iteration.  At the frozen solution it
equals the harmonic balance (to the Newton tolerance); for parameter changes that move
the amplitudes it is a first-order approximation, so its fits are **screening** fits: a
decision (BIC, held-out prediction) is made only on harmonic-balance fits.

:class:`EquivalentLinear` is the model kind (``Problem(harmonic_balance=EquivalentLinear(...))``),
:func:`freeze` makes one from a harmonic-balance problem at a parameter vector, and
:func:`equivalent_linear_channels` is its batch evaluation.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from ..hbm.linearised import amplitudes_of, frozen_response
from ..model import Damper
from .nonlinear import nonlinear_elements
from .spec import ParameterLayout

if TYPE_CHECKING:
    from ..recordings import SteppedSine
    from .problem import Problem

__all__ = ["EquivalentLinear", "equivalent_linear_channels", "freeze"]

FORCE = "force"


@dataclass(frozen=True, eq=False)
class EquivalentLinear:
    """The harmonic-balance model linearised at frozen element amplitudes.

    Parameters
    ----------
    amplitudes : tuple of numpy.ndarray
        Per recording, (n_steps, m) amplitude of each nonlinear element's coordinate
        [m or rad] at every step of the recording; NaN where the frozen solution has no
        value (a step not solved, or not converged): the model is NaN there.
    strand_spread : tuple of float
        As :class:`~sbcore.fitting.problem.HarmonicBalance` (which sliders strand friction
        parameters make).
    """

    amplitudes: tuple[np.ndarray, ...]
    strand_spread: tuple[float, ...] = (1.0,)

    name = "equivalent_linear"


def freeze(problem: Problem, x: np.ndarray) -> EquivalentLinear:
    """The equivalent linearisation of harmonic-balance ``problem`` at physical
    parameters ``x`` (k,): one sweep per recording at the steps the problem uses."""
    hb = problem.harmonic_balance
    if hb is None or isinstance(hb, EquivalentLinear):
        raise ValueError("freeze needs a harmonic-balance problem")
    out = []
    m = None
    for r, rec in enumerate(problem.recordings):
        rows = problem.rows_used[r]
        d = problem.model_for(np.asarray(x, dtype=float), r)
        if m is None:
            m = _element_count(d)
        amps = np.full((rec.frequency_hz.size, m), np.nan)
        if rows is not None and rows.size:
            f = np.asarray(rec.frequency_hz, dtype=float)[rows]
            a0 = np.asarray(rec.base_acc_amp_m_s2, dtype=float)[rows]
            X, _ = amplitudes_of(d, f, a0, harmonics=hb.harmonics, samples=hb.samples,
                                 tol=hb.tol, max_iter=hb.max_iter)
            amps[rows] = X
        out.append(amps)
    return EquivalentLinear(tuple(out), tuple(hb.strand_spread))


def _element_count(damper: Damper) -> int:
    from ..hbm.damper import damper_system

    return len(damper_system(damper)[0].elements)


def _member_damper(layout: ParameterLayout, x: np.ndarray, recording: int,
                   spread: Sequence[float]) -> Damper:
    d = layout.damper_for(x, recording)
    els = nonlinear_elements(layout.damper, layout.nonlinear_values(x, recording),
                             strand_spread=spread)
    return replace(d, nonlinear=tuple(d.nonlinear) + els) if els else d


def equivalent_linear_channels(
    layout: ParameterLayout,
    X: np.ndarray,
    recordings: Sequence[SteppedSine],
    rows: Sequence[np.ndarray | None],
    settings: EquivalentLinear,
) -> tuple[list[dict[str, np.ndarray]], np.ndarray]:
    """The screening model of a population: per recording, channel -> (P, n), and (P,)
    steps without a value (NaN: no frozen amplitude there, or a member whose nonlinear
    elements differ in number from the frozen ones).

    Without per-recording parameters each distinct member is solved once over the steps
    of every recording together.
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    P = X.shape[0]
    names = None
    out: list[dict[str, np.ndarray]] = [{} for _ in recordings]
    bad = np.zeros(P, dtype=int)
    groups = [list(range(len(recordings)))] if not layout.has_per_recording else \
        [[r] for r in range(len(recordings))]
    for members in groups:
        used: list[tuple[int, np.ndarray]] = []
        for r in members:
            rr = rows[r] if r < len(rows) else None
            if rr is not None and rr.size:
                used.append((r, rr))
        if not used:
            continue
        f = np.concatenate([np.asarray(recordings[r].frequency_hz, float)[rr] for r, rr in used])
        A = np.concatenate([settings.amplitudes[r][rr] for r, rr in used])
        cache: dict[tuple[tuple[str, float], ...], object] = {}
        results = []
        for x in X:
            key = tuple(sorted(layout.values(x, members[0]).items()))
            if key not in cache:
                d = _member_damper(layout, x, members[0], settings.strand_spread)
                try:
                    cache[key] = frozen_response(d, f, A)
                except ValueError:  # another set of nonlinear elements: no value
                    cache[key] = None
            results.append(cache[key])
        if names is None:
            names = list(_member_damper(layout, X[0], members[0],
                                        settings.strand_spread).sensor_names) + [FORCE]
        start = 0
        for r, rr in used:
            n = recordings[r].frequency_hz.size
            chans = {k: np.full((P, n), np.nan, dtype=complex) for k in names}
            for p, res in enumerate(results):
                if res is None:
                    bad[p] += rr.size
                    continue
                for k in names:
                    v = res.force if k == FORCE else res.acceleration[k]  # type: ignore[attr-defined]
                    chans[k][p, rr] = v[start:start + rr.size]
            out[r] = chans
            start += rr.size
    if names is None:
        names = list(layout.damper.sensor_names) + [FORCE]
    for r, rec in enumerate(recordings):
        if not out[r]:
            n = rec.frequency_hz.size
            out[r] = {k: np.full((P, n), np.nan, dtype=complex) for k in names}
    return out, bad
