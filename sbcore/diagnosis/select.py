"""Deciding between the baseline and its extensions.

Each candidate is ranked by BIC = N ln(RSS/N) + p ln N (N real residuals, RSS the sum of
squared noise-weighted residuals).  The best is accepted only when all of these hold —
otherwise the verdict is ``none``:

1. the baseline does *not* explain the recordings within their noise: its reduced
   chi-square exceeds :data:`CHI2_EXPLAINED` (false alarms on recordings the model
   already explains are the worst failure, so this check overrides BIC);
2. it wins clearly: delta BIC below :data:`DELTA_BIC`;
3. it generalises: refitted without a recording (or a set of frequency bands, for a
   single recording), it predicts the held-out data better than the baseline refitted
   the same way, in total by more than :data:`HELDOUT_MARGIN` and in at least half of the
   folds;
4. it removes a real part of the baseline's excess chi-square (chi2 - N) in the flagged
   regions: at least :data:`REGION_GAIN`;
5. it explains most of the baseline's excess misfit overall: the reduced chi-square's
   excess over 1 falls by at least :data:`EXCESS_GAIN` (a model that only nibbles at a
   misfit of another origin, e.g. correlated noise, is not the missing physics).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .effects.base import Hypothesis
from .estimate import FitOutcome

__all__ = [
    "CHI2_EXPLAINED",
    "DELTA_BIC",
    "EXCESS_GAIN",
    "HELDOUT_MARGIN",
    "REGION_GAIN",
    "CandidateResult",
    "Decision",
    "Generalisation",
    "decide",
]

CHI2_EXPLAINED = 1.25
DELTA_BIC = -10.0
HELDOUT_MARGIN = 10.0
REGION_GAIN = 0.3
EXCESS_GAIN = 0.5


@dataclass(frozen=True)
class Generalisation:
    """Prediction of held-out data by a candidate and by the baseline.

    Attributes
    ----------
    scheme : str
        ``"leave one recording out"`` or ``"held-out frequency bands"``.
    folds : int
    baseline_chi2, candidate_chi2 : float
        Total chi-square of the held-out data, each model refitted without them.
    improved_folds : int
        Folds in which the candidate predicted better.
    """

    scheme: str
    folds: int
    baseline_chi2: float
    candidate_chi2: float
    improved_folds: int

    @property
    def passed(self) -> bool:
        return (self.candidate_chi2 < self.baseline_chi2 - HELDOUT_MARGIN
                and 2 * self.improved_folds >= self.folds)


@dataclass(frozen=True, eq=False)
class CandidateResult:
    """A fitted hypothesis and its statistics.

    Attributes
    ----------
    hypothesis : Hypothesis
    fit : FitOutcome
    delta_bic : float
        BIC minus the baseline's (negative = better).
    error : float
        Fit error (:func:`~.report.fit_error`).
    region_gain : float
        Fraction of the baseline's excess chi-square in the flagged regions removed.
    generalisation : Generalisation or None
        Held-out check (computed for the leading candidates only).
    """

    hypothesis: Hypothesis
    fit: FitOutcome
    delta_bic: float
    error: float
    region_gain: float
    generalisation: Generalisation | None = None

    @property
    def effect(self) -> str:
        return self.hypothesis.effect

    @property
    def bic(self) -> float:
        return self.fit.bic


@dataclass(frozen=True)
class Decision:
    """Outcome of the selection.

    Attributes
    ----------
    verdict : str
        Effect id, or ``"none"``.
    best : int or None
        Index of the accepted candidate.
    leader : int or None
        Index of the lowest-BIC candidate (accepted or not).
    runner_up : int or None
        Lowest-BIC candidate of another effect than the leader.
    reason : str
        Why, in words.
    """

    verdict: str
    best: int | None
    leader: int | None
    runner_up: int | None
    reason: str


def ranking(candidates: Sequence[CandidateResult]) -> list[int]:
    """Candidate indices by increasing BIC."""
    return sorted(range(len(candidates)), key=lambda i: candidates[i].bic)


def decide(baseline: FitOutcome, candidates: Sequence[CandidateResult]) -> Decision:
    """Apply the rules of the module docstring."""
    order = ranking(candidates)
    leader = order[0] if order else None
    runner = next((i for i in order[1:] if candidates[i].effect != candidates[order[0]].effect),
                  None) if order else None
    chi2 = baseline.reduced_chi2
    if chi2 <= CHI2_EXPLAINED:
        return Decision("none", None, leader, runner,
                        f"the baseline already explains the recordings within their noise "
                        f"(reduced chi-square {chi2:.2f} <= {CHI2_EXPLAINED})")
    if leader is None:
        return Decision("none", None, None, None, "no candidate could be tried")
    c = candidates[leader]
    if not c.delta_bic < DELTA_BIC:
        return Decision("none", None, leader, runner,
                        f"no extension wins clearly (best delta BIC {c.delta_bic:.1f} for "
                        f"{c.hypothesis.label}, needed below {DELTA_BIC:.0f})")
    g = c.generalisation
    if g is not None and not g.passed:
        return Decision("none", None, leader, runner,
                        f"{c.hypothesis.label} fits better but does not predict held-out data "
                        f"({g.scheme}: chi-square {g.candidate_chi2:.0f} vs the baseline's "
                        f"{g.baseline_chi2:.0f}, better in {g.improved_folds} of {g.folds})")
    if np.isfinite(c.region_gain) and c.region_gain < REGION_GAIN:
        return Decision("none", None, leader, runner,
                        f"{c.hypothesis.label} removes only {100 * c.region_gain:.0f} % of the "
                        f"excess misfit where the model disagrees with the data")
    gain = (chi2 - c.fit.reduced_chi2) / (chi2 - 1.0)
    if gain < EXCESS_GAIN:
        return Decision("none", None, leader, runner,
                        f"{c.hypothesis.label} explains only {100 * gain:.0f} % of the misfit "
                        f"beyond the noise (reduced chi-square {chi2:.2f} -> "
                        f"{c.fit.reduced_chi2:.2f})")
    return Decision(c.effect, leader, leader, runner,
                    f"{c.hypothesis.label} wins by delta BIC {c.delta_bic:.1f}")
