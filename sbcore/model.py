"""Frozen dataclasses describing a Stockbridge damper (``sbcore-damper/1``).

Attribute names follow the JSON keys of the model file, units included, so that the
parameter names of ``docs/formats.md`` (``large.bending_stiffness_Nm2``) address an
attribute directly.  Variants are made with :func:`dataclasses.replace` or
:func:`sbcore.parameters.with_parameters`.

Coordinates: ``position_m`` and ``cg_offset_m`` are measured outward along the arm from
the clamp (right arm: +x, left arm: -x).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal, Union

import numpy as np

from .nonlinear import Nonlinearity

__all__ = [
    "ConstantDamping",
    "InverseFrequencyDamping",
    "DampingLaw",
    "Cable",
    "Weight",
    "Arm",
    "Clamp",
    "Sensor",
    "Damper",
    "DEFAULT_CLAMP_INERTIA_KG_M2",
    "make_arm",
    "make_damper",
    "half_model",
    "mirrored",
]

DEFAULT_CLAMP_INERTIA_KG_M2 = 2e-4


@dataclass(frozen=True)
class ConstantDamping:
    """Hysteretic damping with a constant loss factor: EI* = EI (1 + i eta).

    Parameters
    ----------
    eta : float
        Loss factor, dimensionless.
    """

    eta: float
    law: Literal["constant"] = field(default="constant", init=False)

    @property
    def coefficient_name(self) -> str:
        return "eta"

    @property
    def coefficient(self) -> float:
        return self.eta

    def loss_factor(self, omega_rad_s: np.ndarray | float) -> np.ndarray:
        """Loss factor at circular frequencies ``omega_rad_s`` [rad/s]."""
        return np.full(np.shape(omega_rad_s), float(self.eta))


@dataclass(frozen=True)
class InverseFrequencyDamping:
    """The seed paper's law: eta = eta_i / omega, omega in rad/s.

    Parameters
    ----------
    eta_i_rad_s : float
        Coefficient eta_i [rad/s]; the paper's Table 1 gives 2.5--11.5.
    """

    eta_i_rad_s: float
    law: Literal["inverse_frequency"] = field(default="inverse_frequency", init=False)

    @property
    def coefficient_name(self) -> str:
        return "eta_i_rad_s"

    @property
    def coefficient(self) -> float:
        return self.eta_i_rad_s

    def loss_factor(self, omega_rad_s: np.ndarray | float) -> np.ndarray:
        """Loss factor at circular frequencies ``omega_rad_s`` [rad/s] (> 0)."""
        return float(self.eta_i_rad_s) / np.asarray(omega_rad_s, dtype=float)


DampingLaw = Union[ConstantDamping, InverseFrequencyDamping]


@dataclass(frozen=True)
class Cable:
    """Euler--Bernoulli messenger cable clamped in the clamp.

    Parameters
    ----------
    length_m : float
        Free length from the clamp to the weight's attachment node [m].
    bending_stiffness_Nm2 : float
        Bending stiffness EI [N m^2].
    mass_per_length_kg_m : float
        Mass per unit length rho A [kg/m].
    elements : int
        Number of equal Hermite beam elements.
    damping : DampingLaw
        Loss-factor law of the complex bending stiffness.
    """

    length_m: float
    bending_stiffness_Nm2: float
    mass_per_length_kg_m: float
    elements: int = 8
    damping: DampingLaw = field(default_factory=lambda: InverseFrequencyDamping(6.0))


@dataclass(frozen=True)
class Weight:
    """Rigid weight fixed to the cable's outer end node.

    Parameters
    ----------
    mass_kg : float
        Mass [kg].
    cg_offset_m : float
        Centre-of-mass offset from the attachment node, outward along the arm [m].
    inertia_cg_kg_m2 : float
        Rotary inertia about the centre of mass [kg m^2].
    """

    mass_kg: float
    cg_offset_m: float
    inertia_cg_kg_m2: float

    @property
    def inertia_node_kg_m2(self) -> float:
        """Rotary inertia about the attachment node, I_cg + m x^2 [kg m^2]."""
        return self.inertia_cg_kg_m2 + self.mass_kg * self.cg_offset_m**2


@dataclass(frozen=True)
class Arm:
    """One side of the damper: a cable and the weight at its end.

    Parameters
    ----------
    name : str
        Unique name, used in parameter names (``<arm>.bending_stiffness_Nm2``).
    side : {"right", "left"}
        ``"right"`` extends along +x from the clamp, ``"left"`` along -x.
    """

    name: str
    side: Literal["right", "left"]
    cable: Cable
    weight: Weight

    @property
    def direction(self) -> int:
        """+1 for a right arm, -1 for a left arm."""
        return 1 if self.side == "right" else -1


@dataclass(frozen=True)
class Clamp:
    """The block driven by the exciter in vertical translation.

    Parameters
    ----------
    mass_kg : float
        Mass [kg]; enters only the clamp force.
    rotational_stiffness_Nm_per_rad : float or None
        ``None``: the clamp cannot rotate (rigid).  A number: the clamp pitches on this
        spring [N m/rad], which couples the arms.
    rotational_inertia_kg_m2 : float
        Pitch inertia about the cable attachment point [kg m^2]; used only when pitching.
    """

    mass_kg: float = 0.0
    rotational_stiffness_Nm_per_rad: float | None = None
    rotational_inertia_kg_m2: float = DEFAULT_CLAMP_INERTIA_KG_M2

    @property
    def pitching(self) -> bool:
        return self.rotational_stiffness_Nm_per_rad is not None


@dataclass(frozen=True)
class Sensor:
    """An accelerometer measuring absolute vertical acceleration.

    Parameters
    ----------
    name : str
        Unique name; the recording's column prefix.
    arm : str
        Name of the arm it sits on.
    position_m : float
        Distance from the clamp along the arm [m]; beyond the cable length it lies on
        the rigid weight at ``position_m - length_m`` from the cable end.
    mass_kg : float
        The sensor's own mass [kg].
    """

    name: str
    arm: str
    position_m: float
    mass_kg: float = 0.0


@dataclass(frozen=True)
class Damper:
    """A complete damper model.

    Parameters
    ----------
    name : str
        Free text.
    clamp : Clamp
    arms : tuple of Arm
        One (the paper's "half model") or two.
    sensors : tuple of Sensor
    nonlinear : tuple of StrandFriction, CubicStiffness or FrictionDamping
        Nonlinear elements (:mod:`sbcore.nonlinear`), solved by harmonic balance
        (:func:`sbcore.prediction.predict`); the linear engine uses the damper without them.
    """

    name: str
    clamp: Clamp
    arms: tuple[Arm, ...]
    sensors: tuple[Sensor, ...] = ()
    nonlinear: tuple[Nonlinearity, ...] = ()

    def __post_init__(self) -> None:
        # Accept lists from scripts but keep the dataclass hashable.
        object.__setattr__(self, "arms", tuple(self.arms))
        object.__setattr__(self, "sensors", tuple(self.sensors))
        object.__setattr__(self, "nonlinear", tuple(self.nonlinear))

    @property
    def linear_part(self) -> Damper:
        """The same damper without its nonlinear elements."""
        return replace(self, nonlinear=()) if self.nonlinear else self

    def arm(self, name: str) -> Arm:
        """The arm called ``name`` (KeyError if absent)."""
        for a in self.arms:
            if a.name == name:
                return a
        raise KeyError(f"no arm named {name!r}")

    def sensor(self, name: str) -> Sensor:
        """The sensor called ``name`` (KeyError if absent)."""
        for s in self.sensors:
            if s.name == name:
                return s
        raise KeyError(f"no sensor named {name!r}")

    @property
    def sensor_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.sensors)

    @property
    def total_mass_kg(self) -> float:
        """Clamp, cables, weights and sensors [kg]: the static clamp force per unit base acceleration."""
        m = self.clamp.mass_kg
        for a in self.arms:
            m += a.cable.length_m * a.cable.mass_per_length_kg_m + a.weight.mass_kg
        return m + sum(s.mass_kg for s in self.sensors)

    def replace_arm(self, name: str, **changes: object) -> Damper:
        """A copy with arm ``name`` changed by :func:`dataclasses.replace`."""
        arms = tuple(replace(a, **changes) if a.name == name else a for a in self.arms)
        return replace(self, arms=arms)

    def replace_sensor(self, name: str, **changes: object) -> Damper:
        """A copy with sensor ``name`` changed by :func:`dataclasses.replace`."""
        sensors = tuple(replace(s, **changes) if s.name == name else s for s in self.sensors)
        return replace(self, sensors=sensors)


# --- convenience constructors for scripts -------------------------------------------------


def make_arm(
    name: str,
    side: Literal["right", "left"] = "right",
    *,
    length_m: float,
    bending_stiffness_Nm2: float,
    weight_mass_kg: float,
    cg_offset_m: float = 0.0,
    inertia_cg_kg_m2: float = 0.0,
    mass_per_length_kg_m: float = 0.42,
    elements: int = 8,
    eta: float | None = None,
    eta_i_rad_s: float | None = None,
) -> Arm:
    """An arm from flat keyword arguments.

    Give exactly one of ``eta`` (constant loss factor) or ``eta_i_rad_s`` (the paper's
    inverse-frequency law); neither gives ``eta_i_rad_s = 6``.

    Examples
    --------
    >>> make_arm("large", length_m=0.095, bending_stiffness_Nm2=1.9, weight_mass_kg=0.8,
    ...          cg_offset_m=0.02, inertia_cg_kg_m2=0.0035, eta_i_rad_s=6.0).cable.elements
    8
    """
    if eta is not None and eta_i_rad_s is not None:
        raise ValueError("give eta or eta_i_rad_s, not both")
    law: DampingLaw = (
        ConstantDamping(eta) if eta is not None
        else InverseFrequencyDamping(6.0 if eta_i_rad_s is None else eta_i_rad_s)
    )
    cable = Cable(length_m, bending_stiffness_Nm2, mass_per_length_kg_m, elements, law)
    return Arm(name, side, cable, Weight(weight_mass_kg, cg_offset_m, inertia_cg_kg_m2))


def make_damper(
    *arms: Arm,
    sensors: tuple[Sensor, ...] | list[Sensor] = (),
    clamp_mass_kg: float = 0.35,
    rotational_stiffness_Nm_per_rad: float | None = None,
    rotational_inertia_kg_m2: float = DEFAULT_CLAMP_INERTIA_KG_M2,
    name: str = "",
) -> Damper:
    """A damper from one or two arms; sensors default to none.

    Examples
    --------
    >>> a = make_arm("large", length_m=0.095, bending_stiffness_Nm2=1.9, weight_mass_kg=0.8)
    >>> make_damper(a, sensors=[Sensor("acc2", "large", 0.095)]).sensor_names
    ('acc2',)
    """
    clamp = Clamp(clamp_mass_kg, rotational_stiffness_Nm_per_rad, rotational_inertia_kg_m2)
    return Damper(name, clamp, tuple(arms), tuple(sensors))


def half_model(damper: Damper, arm: str) -> Damper:
    """The paper's "half model": only ``arm`` and its sensors, the clamp unchanged."""
    kept = damper.arm(arm)
    sensors = tuple(s for s in damper.sensors if s.arm == arm)
    nonlinear = tuple(e for e in damper.nonlinear if e.arm == arm)
    return replace(damper, arms=(kept,), sensors=sensors, nonlinear=nonlinear)


def mirrored(damper: Damper) -> Damper:
    """The mirror image: every arm moves to the other side (the response is unchanged)."""
    flip = {"right": "left", "left": "right"}
    return replace(damper, arms=tuple(replace(a, side=flip[a.side]) for a in damper.arms))
