"""Parameter identification: genetic algorithm, objectives, local polish, results.

>>> result = sbcore.fit(damper, recordings, seed=1)          # doctest: +SKIP
>>> result.parameters["large.bending_stiffness_Nm2"]         # doctest: +SKIP
"""

from __future__ import annotations

from .driver import FitOptions, Fitter, fit, fit_iter, make_evaluator
from .ga import GAProgress, GAResult, GeneticSolver
from .objective import LinearEvaluator, ModelEvaluator, NoiseModel, Objective, build_channels
from .result import FitProgress, FitResult
from .spec import (
    FitParameter,
    ParameterError,
    ParameterLayout,
    parse_free_option,
    resolve_parameters,
)

__all__ = [
    "FitOptions",
    "FitParameter",
    "FitProgress",
    "FitResult",
    "Fitter",
    "GAProgress",
    "GAResult",
    "GeneticSolver",
    "LinearEvaluator",
    "ModelEvaluator",
    "NoiseModel",
    "Objective",
    "ParameterError",
    "ParameterLayout",
    "build_channels",
    "fit",
    "fit_iter",
    "make_evaluator",
    "parse_free_option",
    "resolve_parameters",
]
