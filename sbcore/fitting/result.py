"""The typed outcome of a fit and its ``sbcore-fit/1`` JSON form."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..atomic import write_json_atomic
from ..model import Damper

if TYPE_CHECKING:
    from .spec import ParameterLayout

__all__ = ["FitProgress", "FitResult"]

FORMAT = "sbcore-fit/1"


@dataclass(frozen=True)
class FitProgress:
    """Progress of a running fit (one per GA generation and per polish stage).

    Attributes
    ----------
    stage : {"ga", "polish", "done"}
    generation : int
        GA generation (0 = initial population); the last one during polish.
    best_cost : float
        Best objective value so far.
    best_parameters : mapping str -> float
        Result key -> value of the best individual so far.
    evaluations : int
        Model evaluations so far (one per parameter vector and all its recordings).
    elapsed_s : float
        Wall time since the start [s].
    """

    stage: str
    generation: int
    best_cost: float
    best_parameters: Mapping[str, float]
    evaluations: int
    elapsed_s: float


@dataclass(frozen=True, eq=False)
class FitResult:
    """Identified parameters with their uncertainty.

    Attributes
    ----------
    parameters : mapping str -> float
        Fitted values by name (``docs/formats.md``); a per-recording parameter
        appears once per recording as ``name[label]``; tied parameters are included.
    standard_errors : mapping str -> float
        One standard error per free coordinate (same keys, tied ones excluded), from
        the Jacobian and the residual variance; ``inf`` if not identifiable, NaN for a
        coordinate at a bound (:attr:`at_bound`) or without residual degrees of freedom.
    correlation_names : tuple of str
        Order of the rows of ``correlations``.
    correlations : numpy.ndarray
        (k, k) correlation matrix of the free coordinates.
    cost : float
        Objective value at the result, with the noise weights given to the fit.
    objective : str
        ``"log"`` or ``"paper"``.
    model : str
        The model, ``"linear"`` or ``"harmonic_balance"``.
    paper_error : float
        The paper's error (mean absolute transmissibility-magnitude difference within
        +/- 1 Hz of each measured resonance) at the result; NaN without accelerations.
    evaluations : int
        Model evaluations (parameter vectors) in total.
    generations : int
        GA generations run.
    time_s : float
        Wall time [s].
    seed : int
        Seed of the random generator; the same seed reproduces the fit.
    cancelled : bool
        Stopped before the end; the parameters are the best found so far.
    damper : Damper
        The fitted model (per-recording parameters at the first recording's values).
    recording_labels : tuple of str
    recording_dampers : tuple of Damper
        The fitted model of each recording.
    n_residuals : int
        Real residuals used for the standard errors.
    residual_variance : float
        ``s^2`` of the weighted log residuals (about 1 when the noise model is right).
    history : tuple of float
        Best cost per GA generation.
    nonconverged_points : int
        Harmonic-balance model: steps at the result where Newton did not converge
        (penalised in the objective; 0 for the linear model).
    nonfinite_residuals : int
        Residuals at the result whose model value was not finite (given the penalty of
        :data:`sbcore.fitting.problem.NONFINITE_RESIDUAL`).
    rss : float
        Sum of squared weighted log residuals at the result under the problem's own
        weights (a chi-square when the weights are the noise).
    at_bound : tuple of str
        Free coordinates that ended at a bound of their search range: not identified
        (their standard error is NaN).
    points_per_parameter : float
        Data points (complex steps of all channels) per free coordinate.
    warnings : tuple of str
        What limits the result, in words (too little data, parameters at bounds,
        non-converged steps).
    layout : ParameterLayout or None
        The search vector of the fit (to refit or extend it).
    z : numpy.ndarray or None
        (k,) the result in search coordinates.
    """

    parameters: Mapping[str, float]
    standard_errors: Mapping[str, float]
    correlation_names: tuple[str, ...]
    correlations: np.ndarray
    cost: float
    objective: str
    model: str
    paper_error: float
    evaluations: int
    generations: int
    time_s: float
    seed: int
    cancelled: bool
    damper: Damper
    recording_labels: tuple[str, ...] = ()
    recording_dampers: tuple[Damper, ...] = ()
    n_residuals: int = 0
    residual_variance: float = float("nan")
    history: tuple[float, ...] = field(default=(), repr=False)
    nonconverged_points: int = 0
    nonfinite_residuals: int = 0
    rss: float = float("nan")
    at_bound: tuple[str, ...] = ()
    points_per_parameter: float = float("nan")
    warnings: tuple[str, ...] = ()
    layout: ParameterLayout | None = field(default=None, repr=False)
    z: np.ndarray | None = field(default=None, repr=False)

    @property
    def values(self) -> Mapping[str, float]:
        """The fitted parameters (:attr:`parameters`)."""
        return self.parameters

    @property
    def n_free(self) -> int:
        """Free coordinates of the fit."""
        return len(self.correlation_names)

    def fitted_damper(self, recording: int | str | None = None) -> Damper:
        """The fitted model, or that of one recording (index or label)."""
        if recording is None:
            return self.damper
        if isinstance(recording, str):
            recording = self.recording_labels.index(recording)
        return self.recording_dampers[recording]

    def correlation(self, a: str, b: str) -> float:
        """Correlation coefficient of two fitted coordinates."""
        i, j = self.correlation_names.index(a), self.correlation_names.index(b)
        return float(self.correlations[i, j])

    def to_dict(self) -> dict[str, Any]:
        """The ``sbcore-fit/1`` JSON object (non-finite numbers become ``null``)."""
        from ..modelfile import damper_to_dict

        def num(v: float) -> float | None:
            return float(v) if math.isfinite(v) else None

        return {
            "format": FORMAT,
            "parameters": {k: num(v) for k, v in self.parameters.items()},
            "standard_errors": {k: num(v) for k, v in self.standard_errors.items()},
            "cost": num(self.cost),
            "evaluations": int(self.evaluations),
            "seed": int(self.seed),
            "model": damper_to_dict(self.damper),
            "objective": self.objective,
            "model_kind": self.model,
            "paper_error": num(self.paper_error),
            "correlations": {
                "names": list(self.correlation_names),
                "matrix": [[num(v) for v in row] for row in np.asarray(self.correlations)],
            },
            "generations": int(self.generations),
            "time_s": float(self.time_s),
            "cancelled": bool(self.cancelled),
            "residual_variance": num(self.residual_variance),
            "recordings": list(self.recording_labels),
            "nonconverged_points": int(self.nonconverged_points),
            "nonfinite_residuals": int(self.nonfinite_residuals),
            "at_bound": list(self.at_bound),
            "points_per_parameter": num(self.points_per_parameter),
            "warnings": list(self.warnings),
        }

    def to_json(self, path: str | os.PathLike[str]) -> None:
        """Write the ``sbcore-fit/1`` file atomically (temporary file + rename)."""
        write_json_atomic(path, self.to_dict())


