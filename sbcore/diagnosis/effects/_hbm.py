"""Model evaluator of a damper with nonlinear elements, by the harmonic-balance engine.

Each population member gets its own nonlinear elements; every recording is solved at
its own measured base acceleration, in its sweep order, with
:func:`sbcore.hbm.damper.nonlinear_frequency_response` (one harmonic: the describing
function).  Steps not requested, and steps that did not converge, are NaN (the objective
penalises them).  The sweeps are those of :func:`sbcore.fitting.nonlinear.population_nonlinear_response`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...fitting.nonlinear import population_nonlinear_response
from ...hbm.damper import Nonlinearity
from ...model import Damper
from ...recordings import SteppedSine

__all__ = ["HarmonicBalanceEvaluator"]


@dataclass(frozen=True)
class HarmonicBalanceEvaluator:
    """Evaluate populations of dampers with per-member nonlinear elements.

    Parameters
    ----------
    nonlinearities : tuple of tuple
        Per population member, its elements of :mod:`sbcore.hbm.damper`.
    rows : tuple
        Per recording, the step indices to compute (in sweep order), or ``None`` to skip.
    harmonics : int
        Harmonics of the balance (1 = describing function).
    """

    nonlinearities: tuple[tuple[Nonlinearity, ...], ...]
    rows: tuple[np.ndarray | None, ...]
    harmonics: int = 1
    name: str = "harmonic_balance"

    def __call__(self, dampers: Sequence[Sequence[Damper]], recordings: Sequence[SteppedSine]
                 ) -> list[dict[str, np.ndarray]]:
        out = []
        for r, (pop, rec) in enumerate(zip(dampers, recordings, strict=True)):
            rows = self.rows[r] if r < len(self.rows) else None
            if rows is None:
                rows = np.zeros(0, dtype=int)  # this recording is not used
            elements = [self.nonlinearities[p] for p in range(len(pop))]
            ch, _, _ = population_nonlinear_response(pop, elements, rec, rows,
                                                     harmonics=self.harmonics)
            out.append(ch)
        return out
