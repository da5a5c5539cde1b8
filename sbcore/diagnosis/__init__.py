"""Missing-physics diagnosis: where simulation and recordings differ, why, what to add.

>>> d = sbcore.diagnose(damper, recordings, seed=1)     # doctest: +SKIP
>>> d.verdict, d.effects, d.unexplained                  # doctest: +SKIP

Stages (:mod:`.ladder`): noise estimated from the recordings (:mod:`.campaign`); the
baseline fit (every cable's bending stiffness and damping coefficient, shared by all
recordings); the localisation of the mismatch (:mod:`.evidence`); one model extension per
catalogue effect (:mod:`.effects`), fitted on top of the model so far by the one fitting
engine (:mod:`.fits` -> :func:`sbcore.fitting.solve`); the decision by BIC, held-out
prediction and false-alarm guards, every threshold named in one place (:mod:`.decide`) —
repeated step by step (:class:`Step`) until the model explains the data or nothing more
is significant; what is left (:mod:`.unexplained`); the explanation (:mod:`.explain`) and
the report files (:mod:`.report`, ``sbcore-diagnosis/2``).  See ``docs/diagnosis.md``.
"""

from __future__ import annotations

from .decide import CandidateResult, Decision, Generalisation
from .effects.base import EFFECT_IDS, Effect, Evidence, Hypothesis
from .evidence import Localisation, Mismatch, fit_error
from .fits import FittedModel
from .ladder import Diagnoser, DiagnosisOptions, DiagnosisProgress, diagnose, diagnose_iter
from .result import Diagnosis, Step
from .unexplained import UnexplainedRegion

__all__ = [
    "EFFECT_IDS",
    "CandidateResult",
    "Decision",
    "Diagnoser",
    "Diagnosis",
    "DiagnosisOptions",
    "DiagnosisProgress",
    "Effect",
    "Evidence",
    "FittedModel",
    "Generalisation",
    "Hypothesis",
    "Localisation",
    "Mismatch",
    "Step",
    "UnexplainedRegion",
    "diagnose",
    "diagnose_iter",
    "fit_error",
]
