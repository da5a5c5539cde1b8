"""Model evaluator of a damper with nonlinear elements, by the harmonic-balance engine.

Each population member gets its own nonlinear elements; every recording is solved at
its own measured base acceleration, in its sweep order, with
:func:`sbcore.hbm.damper.nonlinear_frequency_response` (one harmonic: the describing
function).  Steps not requested are returned as NaN (never used by the residuals).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...hbm.damper import Nonlinearity, nonlinear_frequency_response
from ...model import Damper
from ...recordings import SteppedSine

__all__ = ["HarmonicBalanceEvaluator"]

FORCE = "force"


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
            n = rec.frequency_hz.size
            names = list(pop[0].sensor_names) + [FORCE]
            ch = {k: np.full((len(pop), n), np.nan, dtype=complex) for k in names}
            rows = self.rows[r] if r < len(self.rows) else None
            if rows is not None and rows.size:
                f = np.asarray(rec.frequency_hz, dtype=float)[rows]
                a0 = np.asarray(rec.base_acc_amp_m_s2, dtype=float)[rows]
                for p, d in enumerate(pop):
                    res = nonlinear_frequency_response(d, f, a0, self.nonlinearities[p],
                                                       harmonics=self.harmonics)
                    for k, v in res.acceleration.items():
                        ch[k][p, rows] = v
                    ch[FORCE][p, rows] = res.force
            out.append(ch)
        return out
