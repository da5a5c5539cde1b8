"""Mechanical systems and point nonlinear elements for harmonic balance.

The equation of motion is

    M q'' + C q' + (K + i D) q + f_nl(q, q') = Re(F e^{i Omega t}),

with ``n`` degrees of freedom.  ``D`` is the hysteretic (structural) damping matrix; it acts
on harmonic ``k`` as ``i sign(k Omega) D``.  ``D`` may also be a callable
``omega_rad_s -> (n, n) ndarray`` that is evaluated at the harmonic's own frequency
``|k Omega|`` (for example the seed paper's inverse-frequency law eta = eta_i / omega).

Every nonlinear element acts on one relative coordinate ``x = q[dof] - q[dof2]`` (or
``x = q[dof]`` to ground, ``dof2=None``) and applies ``+f`` to ``dof`` and ``-f`` to ``dof2``.
The optional ``gains=(g1, g2)`` generalise this to ``x = g1 q[dof] - g2 q[dof2]`` (for DOFs
whose sign differs from the element's frame, e.g. rotations of a left damper arm).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Union

import numpy as np

__all__ = [
    "System",
    "CubicSpring",
    "CoulombFriction",
    "Jenkins",
    "Element",
    "DEFAULT_FRICTION_REGULARISATION",
]

#: Tanh regularisation of :func:`sbcore.hbm.regularised_system` (the former default), relative
#: to the velocity amplitude of the element's coordinate in the linear (free-sliding) response.
DEFAULT_FRICTION_REGULARISATION = 1e-2


def _check_dofs(dof: int, dof2: int | None) -> None:
    if int(dof) != dof or dof < 0:
        raise ValueError(f"dof must be a non-negative integer, got {dof!r}")
    if dof2 is not None and (int(dof2) != dof2 or dof2 < 0 or dof2 == dof):
        raise ValueError(f"dof2 must be None or a non-negative integer other than dof, got {dof2!r}")


@dataclass(frozen=True)
class CubicSpring:
    """Cubic spring, f = k3 x^3 with x = q[dof] - q[dof2].

    Parameters
    ----------
    k3 : float
        Cubic stiffness [N/m^3] (or the generalised unit of the coordinates); negative softens.
    dof, dof2 : int, int or None
        Degrees of freedom; ``dof2=None`` attaches the spring to ground.
    """

    k3: float
    dof: int
    dof2: int | None = None
    gains: tuple[float, float] = (1.0, 1.0)

    def __post_init__(self) -> None:
        _check_dofs(self.dof, self.dof2)


@dataclass(frozen=True)
class CoulombFriction:
    """Coulomb friction, f = slip_force sign(x') (set-valued at x' = 0: sticking).

    Without ``velocity_scale`` (the default) the law is exact: the harmonic balance evaluates
    it by the dynamic Lagrangian (:mod:`sbcore.hbm.coulomb`), so the element sticks and slips
    as dry friction does, and the time integration (:mod:`sbcore.hbm.timeint`) enforces
    stick (zero relative velocity) and slip (force +-slip_force) exactly.  With a
    ``velocity_scale`` v_eps the law is regularised to ``slip_force tanh(x' / v_eps)`` (a
    smooth, different law: close to sign(x') only where |x'| >> v_eps).

    Parameters
    ----------
    slip_force : float
        Slip (friction limit) force [N], >= 0.
    dof, dof2 : int, int or None
        Degrees of freedom; ``dof2=None``: friction against ground.
    velocity_scale : float or None
        Regularisation velocity v_eps [m/s]; ``None`` = exact Coulomb friction.
    penalty_stiffness : float or None
        The dynamic Lagrangian's numerical penalty eps [N/m] (exact law only); ``None`` = the
        static stiffness of the structure at the element
        (:func:`sbcore.hbm.coulomb.default_penalties`).
    """

    slip_force: float
    dof: int
    dof2: int | None = None
    velocity_scale: float | None = None
    gains: tuple[float, float] = (1.0, 1.0)
    penalty_stiffness: float | None = None

    def __post_init__(self) -> None:
        _check_dofs(self.dof, self.dof2)
        if self.slip_force < 0:
            raise ValueError("slip_force must be >= 0")
        if self.velocity_scale is not None and not self.velocity_scale > 0:
            raise ValueError("velocity_scale must be > 0")
        if self.penalty_stiffness is not None and not self.penalty_stiffness > 0:
            raise ValueError("penalty_stiffness must be > 0")

    @property
    def exact(self) -> bool:
        """True for the exact (set-valued) law, False for the tanh regularisation."""
        return self.velocity_scale is None


@dataclass(frozen=True)
class Jenkins:
    """Jenkins element: a spring of stiffness k in series with a Coulomb slider.

    The force follows f' = k x' while |f| < slip_force and stays at +-slip_force while the
    slider slips.  In the harmonic balance the hysteresis is marched over two periods; the
    march starts with the slider at the mean of x, so a sticking element carries no mean force.

    Parameters
    ----------
    stiffness : float
        Spring stiffness k [N/m], > 0.
    slip_force : float
        Slip force F_s [N], >= 0.  Slip starts at the displacement amplitude F_s / k.
    dof, dof2 : int, int or None
        Degrees of freedom; ``dof2=None``: to ground.
    """

    stiffness: float
    slip_force: float
    dof: int
    dof2: int | None = None
    gains: tuple[float, float] = (1.0, 1.0)

    def __post_init__(self) -> None:
        _check_dofs(self.dof, self.dof2)
        if not self.stiffness > 0:
            raise ValueError("stiffness must be > 0")
        if self.slip_force < 0:
            raise ValueError("slip_force must be >= 0")


Element = Union[CubicSpring, CoulombFriction, Jenkins]

HystereticMatrix = Union[np.ndarray, Callable[[float], np.ndarray]]


def direction_vector(element: Element, n: int) -> np.ndarray:
    """The force direction w (n,) of ``element``: x = w @ q and the force on q is w f."""
    w = np.zeros(n)
    if element.dof >= n or (element.dof2 is not None and element.dof2 >= n):
        raise ValueError(f"element {element!r} refers to a DOF beyond n = {n}")
    g1, g2 = element.gains
    w[element.dof] = g1
    if element.dof2 is not None:
        w[element.dof2] = -g2
    return w


@dataclass
class System:
    """A mechanical system M q'' + C q' + (K + i D) q + f_nl = Re(F e^{i Omega t}).

    Parameters
    ----------
    M, K : ndarray (n, n)
        Mass [kg] and stiffness [N/m] matrices (real).
    C : ndarray (n, n) or None
        Viscous damping [N s/m]; ``None`` = zero.
    D : ndarray (n, n), callable or None
        Hysteretic damping [N/m], applied to harmonic k as ``i sign(k Omega) D``.  A callable
        ``omega_rad_s -> ndarray (n, n)`` is evaluated at ``|k Omega|`` for each harmonic.
    force : ndarray (n,) complex
        Fundamental force amplitude F [N]: the load is Re(F e^{i Omega t}).
    elements : list of Element
        Nonlinear elements; add more with :meth:`add`.

    Notes
    -----
    ``System`` is the one mutable object of :mod:`sbcore.hbm` so that ``system.add(...)``
    reads naturally; the solvers never modify it.
    """

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray | None = None
    D: HystereticMatrix | None = None
    force: np.ndarray | None = None
    elements: list[Element] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.M = np.atleast_2d(np.asarray(self.M, dtype=float))
        self.K = np.atleast_2d(np.asarray(self.K, dtype=float))
        n = self.M.shape[0]
        if self.M.shape != (n, n) or self.K.shape != (n, n):
            raise ValueError("M and K must be square matrices of the same size")
        self.C = np.zeros((n, n)) if self.C is None else np.atleast_2d(np.asarray(self.C, dtype=float))
        if self.C.shape != (n, n):
            raise ValueError("C must be (n, n)")
        if self.D is not None and not callable(self.D):
            self.D = np.atleast_2d(np.asarray(self.D, dtype=float))
            if self.D.shape != (n, n):
                raise ValueError("D must be (n, n) or a callable")
        f = np.zeros(n, dtype=complex) if self.force is None else np.asarray(self.force, dtype=complex)
        self.force = np.atleast_1d(f).reshape(-1)
        if self.force.shape != (n,):
            raise ValueError("force must have n entries")
        self.elements = list(self.elements)
        for e in self.elements:
            direction_vector(e, n)

    @property
    def n(self) -> int:
        """Number of degrees of freedom."""
        return self.M.shape[0]

    def add(self, element: Element) -> System:
        """Append a nonlinear element (returns ``self`` so calls can be chained)."""
        direction_vector(element, self.n)
        self.elements.append(element)
        return self

    def hysteretic(self, omega_rad_s: float) -> np.ndarray:
        """The hysteretic matrix D at the (non-negative) frequency ``omega_rad_s`` [rad/s]."""
        if self.D is None:
            return np.zeros((self.n, self.n))
        if callable(self.D):
            return np.asarray(self.D(float(omega_rad_s)), dtype=float)
        return self.D

    def dynamic_stiffness(self, omega_rad_s: float) -> np.ndarray:
        """Linear dynamic stiffness K - w^2 M + i w C + i D(w) (n, n) complex, w > 0 [rad/s]."""
        w = float(omega_rad_s)
        return self.K - w * w * self.M + 1j * (w * self.C + np.sign(w) * self.hysteretic(abs(w)))

    def linear_response(self, omega_rad_s: float) -> np.ndarray:
        """Complex amplitude (n,) of the linear system without nonlinear elements."""
        return np.linalg.solve(self.dynamic_stiffness(omega_rad_s), self.force)
