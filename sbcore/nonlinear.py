"""Nonlinear elements of a damper model: what the physics is, not how it is solved.

Frozen dataclasses that a :class:`~sbcore.model.Damper` may carry in its ``nonlinear``
field (and a ``sbcore-damper/1`` file in its optional ``"nonlinear"`` list).  The linear
engine (:mod:`sbcore.response`) uses the underlying linear model; the harmonic-balance
engine (:mod:`sbcore.hbm.damper`) solves them.

* :class:`StrandFriction` -- dry friction between the cable strands, an Iwan/Masing
  moment--curvature law per element;
* :class:`CubicStiffness` -- the seed paper's cubic spring (eqs. 15/19);
* :class:`FrictionDamping` -- the paper's Coulomb friction damping (eq. 21).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

import numpy as np

__all__ = ["CubicStiffness", "FrictionDamping", "StrandFriction", "Nonlinearity"]


@dataclass(frozen=True)
class CubicStiffness:
    """Cubic spring f = k3 x^3 on one DOF of an arm node, to the clamp.

    Parameters
    ----------
    arm : str
        Arm name.
    k3 : float
        Cubic coefficient [N/m^3] on a deflection, [N m/rad^3] on a rotation.
    node : int or None
        Node 1..elements counted outward from the clamp; None = the weight's attachment node.
    rotation : bool
        Act on the node's rotation instead of its deflection.
    """

    arm: str
    k3: float
    node: int | None = None
    rotation: bool = False


@dataclass(frozen=True)
class FrictionDamping:
    """Coulomb friction f = F_s sign(x') on one DOF of an arm node, to the clamp (eq. 21).

    Parameters
    ----------
    arm : str
    slip_force : float
        Slip force [N] (deflection) or slip moment [N m] (rotation).
    node : int or None
        Node 1..elements; None = the weight's attachment node.
    rotation : bool
    velocity_scale : float or None
        tanh regularisation velocity [m/s or rad/s]; None = exact Coulomb friction (see
        :class:`sbcore.hbm.CoulombFriction`).
    """

    arm: str
    slip_force: float
    node: int | None = None
    rotation: bool = False
    velocity_scale: float | None = None


@dataclass(frozen=True)
class StrandFriction:
    """Strand friction in the bending of an arm's cable (Iwan/Masing moment--curvature law).

    Parameters
    ----------
    arm : str
        Arm name.
    slip_fraction : float
        Fraction alpha (0..1) of the bending stiffness EI carried through friction; fully
        slipped, the cable keeps (1 - alpha) EI.
    slip_curvature_per_m : float or tuple of float
        Curvature thresholds kappa_s [1/m] of the sliders; each slider carries an equal share
        of ``slip_fraction``.  Several values make a parallel-series Iwan model whose
        softening sets in gradually.
    """

    arm: str
    slip_fraction: float
    slip_curvature_per_m: float | tuple[float, ...]

    def __post_init__(self) -> None:
        if not 0.0 <= self.slip_fraction <= 1.0:
            raise ValueError("slip_fraction must lie in [0, 1]")
        k = np.atleast_1d(np.asarray(self.slip_curvature_per_m, float))
        if np.any(k < 0):
            raise ValueError("slip curvatures must be >= 0")

    @property
    def thresholds(self) -> np.ndarray:
        return np.atleast_1d(np.asarray(self.slip_curvature_per_m, float))


Nonlinearity = Union[CubicStiffness, FrictionDamping, StrandFriction]
