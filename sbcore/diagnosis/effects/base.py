"""What every catalogue effect provides, and the hypothesis it hands to the fit.

An effect is a model transformation.  Each effect module defines an :class:`Effect`:
``hypotheses(model, evidence)`` returns the concrete candidates to fit on top of the
fitted baseline (which sensor gets a mass, which law replaces the damping, ...) and
``extend(model, values)`` applies the effect with named parameter values
(:mod:`sbcore.fitting.spec` names, nonlinear ones included) to a model.

A :class:`Hypothesis` is plain data — the transformed model at its start values, the
parameters the fit varies (their bounds, ties and start points), and the model kind
(linear, or harmonic balance for a nonlinear effect) — so that it pickles and can be
sent to another process; the diagnosis fits it with the one fitting engine
(:func:`sbcore.fitting.solve.solve`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

from ...fitting.problem import HarmonicBalance
from ...fitting.spec import FitParameter
from ...model import Damper

if TYPE_CHECKING:
    from ..campaign import Campaign
    from ..evidence import Localisation

__all__ = ["EFFECT_IDS", "Effect", "Evidence", "Hypothesis", "baseline_parameters"]

#: the catalogue of docs/formats.md ("Diagnosis report"), in the order it describes them
EFFECT_IDS = ("friction_hysteresis", "cubic_stiffness", "damping_law", "sensor_mass",
              "clamp_compliance", "missing_arm")


@dataclass(frozen=True, eq=False)
class Evidence:
    """What the effects may look at to propose hypotheses.

    Attributes
    ----------
    campaign : Campaign
        The recordings, their channels and noise.
    localisation : Localisation or None
        Where and how the baseline misses the data.
    """

    campaign: Campaign
    localisation: Localisation | None = None

    @property
    def has_force(self) -> bool:
        return self.campaign.has_force


@dataclass(frozen=True, eq=False)
class Hypothesis:
    """One candidate extension of the baseline model (plain, picklable data).

    Attributes
    ----------
    effect : str
        Catalogue id (:data:`EFFECT_IDS`).
    label : str
        Short words for this variant, e.g. ``"mass of sensor acc2"``.
    damper : Damper
        The extended model at its start values.
    free : tuple of FitParameter
        The baseline's free parameters plus the effect's own (and ties); nonlinear
        parameters by their names (``<arm>.strand_slip_fraction``, ...).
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
    harmonic_balance : HarmonicBalance or None
        The harmonic-balance model a nonlinear effect needs; ``None``: linear.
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
    harmonic_balance: HarmonicBalance | None = None

    @property
    def nonlinear(self) -> bool:
        """Needs the harmonic-balance model (expensive)."""
        return self.harmonic_balance is not None


class Effect(Protocol):
    """A catalogue effect: a model transformation and the hypotheses it proposes."""

    id: str

    def hypotheses(self, model: Damper, evidence: Evidence) -> tuple[Hypothesis, ...]:
        """The candidates of this effect on top of the fitted baseline ``model``."""
        ...

    def extend(self, model: Damper, values: Mapping[str, float]) -> Damper:
        """``model`` with the effect applied at named parameter ``values``."""
        ...


def baseline_parameters(damper: Damper) -> tuple[FitParameter, ...]:
    """The baseline's free set: every cable's bending stiffness and damping coefficient."""
    from ...parameters import default_free_parameters

    return tuple(FitParameter(n) for n in default_free_parameters(damper))
