"""Finite-element assembly of a damper: Hermite beam elements, rigid weights, clamp.

Degrees of freedom
------------------
Each arm contributes its free nodes 1..n (the root node 0 sits in the clamp), two DOFs a
node in the arm's own frame: the deflection ``v`` relative to the clamp and the rotation
``theta = dv/ds`` with ``s`` measured outward along the arm.  A pitching clamp adds one
DOF, its absolute rotation ``theta_c = dv/dx`` about the cable attachment point; the root
rotation of a right arm is ``+theta_c`` and of a left arm ``-theta_c`` (``s = -x``).

With the influence vector ``r`` (1 on deflections, 0 on rotations) the equations of
motion under base acceleration ``a0`` are ``M q'' + K* q = -M r a0`` (physics.md), and the
clamp force is ``F = r^T M (q'' + r a0) + m_clamp a0``.

Stiffness is affine in the bending stiffnesses: ``K = sum_c EI_c Khat_c + k_clamp``, which
the response and fitting code exploit.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg

from .model import Arm, Damper, Sensor

__all__ = [
    "beam_stiffness",
    "beam_mass",
    "hermite_shape",
    "hermite_curvature",
    "ElementDofs",
    "ArmBlock",
    "Assembly",
    "assemble",
    "arm_block",
]

FIXED = -1  # index used for a fixed DOF; its sign is 0


def beam_stiffness(h: float) -> np.ndarray:
    """Euler--Bernoulli element stiffness for unit EI, DOFs (v1, th1, v2, th2) [1/m^3 ...]."""
    return np.array(
        [
            [12.0, 6 * h, -12.0, 6 * h],
            [6 * h, 4 * h * h, -6 * h, 2 * h * h],
            [-12.0, -6 * h, 12.0, -6 * h],
            [6 * h, 2 * h * h, -6 * h, 4 * h * h],
        ]
    ) / h**3


def beam_mass(h: float) -> np.ndarray:
    """Consistent element mass for unit rho*A [m ...]."""
    return (
        np.array(
            [
                [156.0, 22 * h, 54.0, -13 * h],
                [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                [54.0, 13 * h, 156.0, -22 * h],
                [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
            ]
        )
        * h
        / 420.0
    )


def hermite_shape(xi: np.ndarray | float, h: float) -> np.ndarray:
    """Hermite shape functions at local coordinates ``xi`` in [0, 1]; shape (..., 4)."""
    xi = np.asarray(xi, dtype=float)
    return np.stack(
        [
            1 - 3 * xi**2 + 2 * xi**3,
            h * (xi - 2 * xi**2 + xi**3),
            3 * xi**2 - 2 * xi**3,
            h * (-(xi**2) + xi**3),
        ],
        axis=-1,
    )


def hermite_curvature(xi: np.ndarray | float, h: float) -> np.ndarray:
    """Second derivatives d^2N/ds^2 of the shape functions at ``xi``; shape (..., 4) [1/m^2]."""
    xi = np.asarray(xi, dtype=float)
    return np.stack(
        [(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2, (-2 + 6 * xi) / h],
        axis=-1,
    )


@dataclass(frozen=True)
class ElementDofs:
    """Where one beam element's local DOFs (v1, th1, v2, th2) live in the global vector.

    ``local = signs * q[dofs]``; a fixed DOF has index -1 and sign 0.
    """

    arm_index: int
    length_m: float
    dofs: np.ndarray
    signs: np.ndarray


@dataclass(frozen=True, eq=False)
class ArmBlock:
    """Matrices of one arm with unit bending stiffness, partitioned against the clamp DOF.

    All arrays are in the arm's own DOFs (2 per free node).  ``*_c`` arrays couple to the
    clamp rotation in the arm's frame (for a left arm the sign flip is already applied),
    so they are valid whether or not the clamp pitches.
    """

    mass: np.ndarray  # (n, n) cable + weight + sensor masses
    stiffness_unit: np.ndarray  # (n, n) cable stiffness for EI = 1
    mass_c: np.ndarray  # (n,) coupling to the clamp rotation
    stiffness_unit_c: np.ndarray  # (n,)
    mass_cc: float  # this arm's contribution to the clamp-rotation diagonal
    stiffness_unit_cc: float
    influence: np.ndarray  # (n,) r
    load: np.ndarray  # (n,) -(M r) including the root's rigid motion, per unit base acc.
    load_c: float  # this arm's part of -(M r) on the clamp rotation
    sensor_rows: dict[str, np.ndarray]  # name -> (n,) interpolation rows
    sensor_rows_c: dict[str, float]  # name -> coefficient of the clamp rotation
    rigid_mass_kg: float  # r^T M r of this arm with its root (cable + weight + sensors)
    # modal data of (stiffness_unit, mass) with the clamp held: mass-normalised shapes
    eig_unit: np.ndarray  # (modes,) eigenvalues for EI = 1 [1/(kg m^3) ...]
    shapes: np.ndarray  # (n, modes)
    modal_load: np.ndarray  # (modes,) shapes^T load
    modal_mass_c: np.ndarray  # (modes,) shapes^T mass_c
    modal_stiffness_unit_c: np.ndarray  # (modes,) shapes^T stiffness_unit_c
    modal_sensor_rows: dict[str, np.ndarray]  # name -> (modes,)


def _interpolation(arm: Arm, position_m: float) -> tuple[int, np.ndarray, float]:
    """(element, row over its 4 local DOFs, unused) for a point at ``position_m`` on the arm."""
    n = arm.cable.elements
    length = arm.cable.length_m
    h = length / n
    if position_m <= length:
        e = min(int(position_m / h), n - 1)
        xi = (position_m - e * h) / h
        return e, hermite_shape(xi, h), 0.0
    # on the rigid weight: v_n + d theta_n
    d = position_m - length
    return n - 1, np.array([0.0, 0.0, 1.0, d]), d


def _element_map(n_el: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """Arm-local DOF indices of each element; -1 marks the root (clamp) DOFs."""
    out = []
    for e in range(n_el):
        idx = np.array([2 * e - 2, 2 * e - 1, 2 * e, 2 * e + 1])
        out.append((idx, idx >= 0))
    return out


def _arm_block(arm: Arm, sensors: tuple[Sensor, ...]) -> ArmBlock:
    cable, weight = arm.cable, arm.weight
    n_el = cable.elements
    h = cable.length_m / n_el
    n = 2 * n_el
    ke, me = beam_stiffness(h), beam_mass(h) * cable.mass_per_length_kg_m
    # Extended arm matrices: index n holds the root rotation (arm frame) and n + 1 the
    # root deflection, which is zero relative to the clamp but moves with the base, so
    # it carries inertia into the base load and the clamp force.
    size = n + 2
    M = np.zeros((size, size))
    K = np.zeros((size, size))

    def ext(idx: np.ndarray) -> np.ndarray:
        out = idx.copy()
        out[idx == -1] = n  # root rotation
        out[idx == -2] = n + 1  # root deflection
        return out

    for idx, _ in _element_map(n_el):
        g = ext(idx)
        M[np.ix_(g, g)] += me
        K[np.ix_(g, g)] += ke

    # rigid weight on the last node (v_n, th_n) = (n-2, n-1)
    m, xbar = weight.mass_kg, weight.cg_offset_m
    M[np.ix_([n - 2, n - 1], [n - 2, n - 1])] += np.array(
        [[m, m * xbar], [m * xbar, weight.inertia_node_kg_m2]]
    )

    rows: dict[str, np.ndarray] = {}
    for s in sensors:
        e, local, _ = _interpolation(arm, s.position_m)
        g = ext(np.array([2 * e - 2, 2 * e - 1, 2 * e, 2 * e + 1]))
        row = np.zeros(size)
        row[g] += local
        if s.mass_kg:
            M += s.mass_kg * np.outer(row, row)
        row[n + 1] = 0.0  # relative deflection: the root does not move relative to the clamp
        rows[s.name] = row

    r = np.zeros(size)
    r[0:n:2] = 1.0
    r[n + 1] = 1.0
    Mr = M @ r
    Ma, Ka = M[:n, :n], K[:n, :n]
    eig, shapes = scipy.linalg.eigh(Ka, Ma)
    mass_c = M[:n, n] * arm.direction
    stiff_c = K[:n, n] * arm.direction
    return ArmBlock(
        eig_unit=eig,
        shapes=shapes,
        modal_load=shapes.T @ (-Mr[:n]),
        modal_mass_c=shapes.T @ mass_c,
        modal_stiffness_unit_c=shapes.T @ stiff_c,
        modal_sensor_rows={k: shapes.T @ v[:n] for k, v in rows.items()},
        mass=Ma.copy(),
        stiffness_unit=Ka.copy(),
        mass_c=mass_c,
        stiffness_unit_c=stiff_c,
        mass_cc=float(M[n, n]),
        stiffness_unit_cc=float(K[n, n]),
        influence=r[:n].copy(),
        load=-Mr[:n],
        load_c=float(-Mr[n]) * arm.direction,
        sensor_rows={k: v[:n].copy() for k, v in rows.items()},
        sensor_rows_c={k: float(v[n]) * arm.direction for k, v in rows.items()},
        rigid_mass_kg=float(r @ Mr),
    )


@lru_cache(maxsize=512)
def _arm_block_cached(arm: Arm, sensors: tuple[Sensor, ...]) -> ArmBlock:
    return _arm_block(arm, sensors)


def arm_block(damper: Damper, index: int) -> ArmBlock:
    """The unit-stiffness matrices of arm ``index`` (cached on its mass and geometry).

    Bending stiffness and damping do not enter, so every variant of a model that differs
    only in those shares one block.
    """
    arm = damper.arms[index]
    key_arm = Arm(
        name="", side=arm.side, weight=arm.weight,
        cable=type(arm.cable)(
            length_m=arm.cable.length_m, bending_stiffness_Nm2=1.0,
            mass_per_length_kg_m=arm.cable.mass_per_length_kg_m, elements=arm.cable.elements,
        ),
    )
    sensors = tuple(s for s in damper.sensors if s.arm == arm.name)
    return _arm_block_cached(key_arm, sensors)


@dataclass(frozen=True, eq=False)
class Assembly:
    """Global matrices of a damper (see the module docstring for the DOF layout).

    Attributes
    ----------
    M, K : ndarray (n, n)
        Mass [kg, kg m, kg m^2] and real stiffness [N/m, N, N m/rad].
    cable_K : tuple of ndarray (n, n)
        Each arm's cable stiffness alone, real EI; ``K = sum(cable_K) + clamp spring``.
    r : ndarray (n,)
        Influence vector (1 on deflections, 0 on rotations).
    load : ndarray (n,)
        Base load per unit base acceleration [N per m/s^2]: ``-M_ext r_ext`` where the
        extension includes each cable root, which moves with the base; equals ``-M @ r``
        plus the root nodes' consistent-mass coupling.  Use it (or :meth:`base_load`).
    rigid_mass_kg : float
        ``r_ext^T M_ext r_ext``: mass of cables, weights and sensors (clamp excluded).
    sensor_rows : dict
        Sensor name -> (n,) row; the sensor's relative deflection is ``row @ q``.
    elements : tuple of ElementDofs
    arm_dofs : tuple of ndarray
        Global indices of each arm's DOFs.
    clamp_dof : int or None
        Index of the clamp rotation when the clamp pitches.
    clamp_mass_kg : float
    """

    damper: Damper
    M: np.ndarray
    K: np.ndarray
    cable_K: tuple[np.ndarray, ...]
    r: np.ndarray
    load: np.ndarray
    rigid_mass_kg: float
    sensor_rows: dict[str, np.ndarray]
    elements: tuple[ElementDofs, ...]
    arm_dofs: tuple[np.ndarray, ...]
    clamp_dof: int | None
    clamp_mass_kg: float

    @property
    def size(self) -> int:
        return self.M.shape[0]

    def loss_factors(self, omega_rad_s: np.ndarray) -> np.ndarray:
        """Loss factor of each arm's cable at ``omega_rad_s``; shape (..., arms)."""
        omega = np.asarray(omega_rad_s, dtype=float)
        return np.stack([a.cable.damping.loss_factor(omega) for a in self.damper.arms], axis=-1)

    def stiffness(self, omega_rad_s: np.ndarray | float) -> np.ndarray:
        """Complex stiffness K + i sum_c eta_c(omega) K_c; shape (..., n, n)."""
        eta = self.loss_factors(omega_rad_s)
        out = self.K.astype(complex) + 0j * np.zeros(np.shape(omega_rad_s) + (1, 1))
        for c, Kc in enumerate(self.cable_K):
            out = out + 1j * eta[..., c, None, None] * Kc
        return out

    def base_load(self) -> np.ndarray:
        """Load vector per unit base acceleration [N per m/s^2] (see ``load``)."""
        return self.load

    def clamp_force(self, q: np.ndarray, omega_rad_s: np.ndarray) -> np.ndarray:
        """Clamp force per unit base acceleration for relative displacements ``q`` (..., n)."""
        omega = np.asarray(omega_rad_s, dtype=float)
        # F = sum of absolute inertia forces = rigid mass + (M_ext r_ext)^T q''
        return self.rigid_mass_kg + self.clamp_mass_kg + omega**2 * (q @ self.load)

    def interpolation_row(self, arm: str, position_m: float) -> np.ndarray:
        """Row giving the relative deflection at ``position_m`` along ``arm`` (cable or weight)."""
        i = next(k for k, a in enumerate(self.damper.arms) if a.name == arm)
        a = self.damper.arms[i]
        e, local, _ = _interpolation(a, position_m)
        el = self.elements[sum(x.cable.elements for x in self.damper.arms[:i]) + e]
        row = np.zeros(self.size)
        np.add.at(row, el.dofs, el.signs * local)
        return row


def assemble(damper: Damper) -> Assembly:
    """Assemble the global matrices of ``damper``.

    Parameters
    ----------
    damper : Damper

    Returns
    -------
    Assembly
    """
    blocks = [arm_block(damper, i) for i in range(len(damper.arms))]
    sizes = [b.mass.shape[0] for b in blocks]
    pitching = damper.clamp.pitching
    n = sum(sizes) + (1 if pitching else 0)
    c = n - 1 if pitching else None
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    r = np.zeros(n)
    load = np.zeros(n)
    cable_K = []
    arm_dofs = []
    rows: dict[str, np.ndarray] = {}
    elements: list[ElementDofs] = []
    start = 0
    for i, (arm, b, size) in enumerate(zip(damper.arms, blocks, sizes, strict=True)):
        idx = np.arange(start, start + size)
        arm_dofs.append(idx)
        EI = arm.cable.bending_stiffness_Nm2
        Kc = np.zeros((n, n))
        M[np.ix_(idx, idx)] += b.mass
        Kc[np.ix_(idx, idx)] += EI * b.stiffness_unit
        r[idx] = b.influence
        load[idx] = b.load
        if c is not None:
            M[idx, c] += b.mass_c
            M[c, idx] += b.mass_c
            M[c, c] += b.mass_cc
            load[c] += b.load_c
            Kc[idx, c] += EI * b.stiffness_unit_c
            Kc[c, idx] += EI * b.stiffness_unit_c
            Kc[c, c] += EI * b.stiffness_unit_cc
        cable_K.append(Kc)
        K += Kc
        for name, row in b.sensor_rows.items():
            full = np.zeros(n)
            full[idx] = row
            if c is not None:
                full[c] = b.sensor_rows_c[name]
            rows[name] = full
        for e, (local_idx, _) in enumerate(_element_map(arm.cable.elements)):
            dofs = np.where(local_idx >= 0, start + np.maximum(local_idx, 0), FIXED)
            signs = np.where(local_idx >= 0, 1.0, 0.0)
            if e == 0 and c is not None:
                dofs[1] = c
                signs[1] = float(arm.direction)
            elements.append(
                ElementDofs(arm_index=i, length_m=arm.cable.length_m / arm.cable.elements,
                            dofs=dofs, signs=signs)
            )
        start += size
    if c is not None:
        M[c, c] += damper.clamp.rotational_inertia_kg_m2
        K[c, c] += damper.clamp.rotational_stiffness_Nm_per_rad
    rows = {s.name: rows[s.name] for s in damper.sensors}
    return Assembly(
        damper=damper, M=M, K=K, cable_K=tuple(cable_K), r=r, load=load,
        rigid_mass_kg=sum(b.rigid_mass_kg for b in blocks), sensor_rows=rows,
        elements=tuple(elements), arm_dofs=tuple(arm_dofs), clamp_dof=c,
        clamp_mass_kg=damper.clamp.mass_kg,
    )
