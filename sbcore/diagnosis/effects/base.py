"""What every catalogue effect provides: a hypothesis to fit on top of the baseline.

An effect is a model transformation (``extend(damper, ...) -> Damper`` in each effect
module).  A :class:`Hypothesis` is one concrete way of applying it to the fitted
baseline — which sensor gets a mass, which law replaces the damping — with the
parameters the fit may vary, their bounds and start points, and the model evaluator
(linear, or harmonic balance for a nonlinear effect).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from ...fitting.objective import ModelEvaluator
from ...fitting.spec import FitParameter
from ...model import Damper
from ...nonlinear import Nonlinearity

__all__ = ["EFFECT_IDS", "ExtraParameter", "Hypothesis"]

#: the catalogue of spec/formats.md section 3, in the order they are described
EFFECT_IDS = ("friction_hysteresis", "cubic_stiffness", "damping_law", "sensor_mass",
              "clamp_compliance", "missing_arm")


@dataclass(frozen=True)
class ExtraParameter:
    """A parameter of a nonlinear element (not a field of the damper model).

    Attributes
    ----------
    name : str
        Report name, e.g. ``"large.slip_fraction"``.
    lower, upper : float
        Search bounds (positive: searched in log coordinates).
    start : float
        Start value.
    """

    name: str
    lower: float
    upper: float
    start: float

    @property
    def log(self) -> bool:
        return self.lower > 0


@dataclass(frozen=True, eq=False)
class Hypothesis:
    """One candidate extension of the baseline model.

    Attributes
    ----------
    effect : str
        Catalogue id (:data:`EFFECT_IDS`).
    label : str
        Short words for this variant, e.g. ``"mass of sensor acc2"``.
    damper : Damper
        The extended model at its start values.
    free : tuple of FitParameter
        The baseline's free parameters plus the effect's own (and ties).
    own : tuple of str
        Names of the parameters the effect adds (reported with uncertainties).
    report_keys : mapping str -> str
        Required report key of the catalogue -> parameter name whose value it takes.
    words : mapping str -> str
        Required report keys whose value is a word (``sensor``, ``law``).
    starts : tuple of mapping
        Extra start points (parameter name -> value) for the GA population.
    extra_p : int
        Discrete structural choices counted as parameters in BIC.
    evaluator : ModelEvaluator or None
        Model evaluator; ``None`` is the linear model.
    nonlinear : bool
        Needs the harmonic-balance model (expensive).
    extra : tuple of ExtraParameter
        Parameters of the nonlinear elements, fitted with the damper's.
    make_evaluator : callable or None
        ``make_evaluator(E, rows)`` with ``E`` (P, len(extra)) physical values and ``rows``
        (per recording, the steps to compute, or None to skip it) -> the evaluator of
        that population.
    elements : callable or None
        ``elements(e)`` with ``e`` (len(extra),) physical values -> the nonlinear elements
        (:mod:`sbcore.nonlinear`) the extended model carries.
    """

    effect: str
    label: str
    damper: Damper
    free: tuple[FitParameter, ...]
    own: tuple[str, ...]
    report_keys: Mapping[str, str] = field(default_factory=dict)
    words: Mapping[str, str] = field(default_factory=dict)
    starts: tuple[Mapping[str, float], ...] = ()
    extra_p: int = 0
    evaluator: ModelEvaluator | None = None
    nonlinear: bool = False
    extra: tuple[ExtraParameter, ...] = ()
    make_evaluator: Callable[[np.ndarray, tuple[np.ndarray | None, ...]], ModelEvaluator] | None \
        = None
    elements: Callable[[np.ndarray], tuple[Nonlinearity, ...]] | None = None

    def extended_model(self, damper: Damper, values: Mapping[str, float]) -> Damper:
        """``damper`` with this hypothesis' nonlinear elements at the fitted ``values``."""
        if self.elements is None:
            return damper
        e = np.array([values[x.name] for x in self.extra], dtype=float)
        return replace(damper, nonlinear=tuple(damper.nonlinear) + tuple(self.elements(e)))
