"""Missing-physics diagnosis: where simulation and recordings differ, why, what to add.

>>> d = sbcore.diagnose(damper, recordings, seed=1)     # doctest: +SKIP
>>> d.verdict, d.best.fit.values                         # doctest: +SKIP

Stages: noise estimated from the recordings (:mod:`.noise`); the baseline fit (every
cable's bending stiffness and damping coefficient, shared by all recordings); the
localisation of the mismatch (:mod:`.localise`); one model extension per catalogue effect
(:mod:`.effects`), fitted with the GA fitting engine on top of the baseline; the decision
by BIC, held-out prediction and false-alarm guards (:mod:`.select`); the explanation
(:mod:`.explain`) and the report files (:mod:`.report`).  See ``docs/diagnosis.md``.
"""

from __future__ import annotations

from .effects.base import EFFECT_IDS, Hypothesis
from .localise import Localisation, Mismatch
from .run import (
    Diagnoser,
    Diagnosis,
    DiagnosisOptions,
    DiagnosisProgress,
    diagnose,
    diagnose_iter,
    fit_error,
)
from .select import CandidateResult, Decision, Generalisation

__all__ = [
    "EFFECT_IDS",
    "CandidateResult",
    "Decision",
    "Diagnoser",
    "Diagnosis",
    "DiagnosisOptions",
    "DiagnosisProgress",
    "Generalisation",
    "Hypothesis",
    "Localisation",
    "Mismatch",
    "diagnose",
    "diagnose_iter",
    "fit_error",
]
