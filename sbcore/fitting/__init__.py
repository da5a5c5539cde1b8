"""Parameter identification: one problem, one solver.

:mod:`.spec` names the parameters (a :class:`ParameterLayout`), :mod:`.problem` holds the
data, their weights, the model and the one residual function (a :class:`Problem`), and
:func:`solve` (:mod:`.solve`) is the only fitting engine: genetic search, least-squares
polish, covariance.  :func:`fit` / :class:`Fitter` build the problem from a model,
recordings and a parameter specification and solve it.

>>> result = sbcore.fit(damper, recordings, seed=1)          # doctest: +SKIP
>>> result.parameters["large.bending_stiffness_Nm2"]         # doctest: +SKIP
"""

from __future__ import annotations

from .driver import Fitter, fit, fit_iter, make_problem
from .ga import GAProgress, GAResult, GeneticSolver
from .problem import HarmonicBalance, NoiseModel, Problem, build_channels
from .result import FitProgress, FitResult
from .solve import FitOptions, Solve, solve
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
    "HarmonicBalance",
    "NoiseModel",
    "ParameterError",
    "ParameterLayout",
    "Problem",
    "Solve",
    "build_channels",
    "fit",
    "fit_iter",
    "make_problem",
    "parse_free_option",
    "resolve_parameters",
    "solve",
]
