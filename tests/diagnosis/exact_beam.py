"""A second, independent simulator of a linear damper: the exact continuous beam.

The repository's model (and the ladder suite's direct solve) discretise the messenger
cable into Hermite finite elements.  This simulator does not: each stretch of cable
between two points where something is attached (the clamp, a sensor on the cable, a part
the model lacks, the weight) is one exact Euler--Bernoulli element, whose dynamic
stiffness comes from the closed-form solution ``w = a1 cos bx + a2 sin bx + a3 cosh bx +
a4 sinh bx`` with the complex wavenumber ``b**4 = rho A omega**2 / (EI (1 + i eta))``.
Displacements are absolute (the clamp's translation is prescribed), not relative to the
clamp as in :mod:`sbcore.fe`, and the clamp force is the cables' root shear plus the
clamp's own inertia, not a sum of inertia forces.  A finite-element model converges to
it as the mesh is refined (tests/diagnosis/test_exact_beam.py).

Only linear truths; physics outside the catalogue as in :mod:`.ladder_suite`
(:class:`ResonantPart`, :class:`AirDamping`, :class:`BaseRocking`), and a clamp spring
with its own loss (:class:`ClampLoss`, a rubber-lined clamp).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sbcore.model import Arm, Damper

from .ladder_suite import AirDamping, BaseRocking, ResonantPart

__all__ = ["ClampLoss", "beam_dynamic_stiffness", "exact_response"]


@dataclass(frozen=True)
class ClampLoss:
    """The clamp's rotational spring with a loss factor (``k (1 + i loss_factor)``)."""

    loss_factor: float


Extra = ResonantPart | AirDamping | BaseRocking | ClampLoss


def beam_dynamic_stiffness(length_m: float, ei: np.ndarray, rho_a: float,
                           omega: np.ndarray) -> np.ndarray:
    """Exact dynamic stiffness of an Euler--Bernoulli beam, DOFs (w1, th1, w2, th2).

    Parameters
    ----------
    length_m : float
    ei : ndarray (nf,)
        Complex bending stiffness at each frequency [N m^2].
    rho_a : float
        Mass per length [kg/m].
    omega : ndarray (nf,)
        Circular frequencies [rad/s] (> 0).

    Returns
    -------
    ndarray (nf, 4, 4)
        End forces and moments applied to the beam, in the sign convention of
        :func:`sbcore.fe.beam_stiffness` (``[EI w'''(0), -EI w''(0), -EI w'''(h),
        EI w''(h)]``).
    """
    b = (rho_a * omega**2 / ei) ** 0.25
    h = length_m

    def basis(x: float, k: int) -> np.ndarray:
        # k-th derivative of (cos bx, sin bx, cosh bx, sinh bx); shape (nf, 4)
        bx = b * x
        c, s, ch, sh = np.cos(bx), np.sin(bx), np.cosh(bx), np.sinh(bx)
        trig = [(c, s), (-s, c), (-c, -s), (s, -c)][k]
        hyp = [(ch, sh), (sh, ch)][k % 2]
        return b[:, None] ** k * np.stack([trig[0], trig[1], hyp[0], hyp[1]], axis=-1)

    A = np.stack([basis(0.0, 0), basis(0.0, 1), basis(h, 0), basis(h, 1)], axis=1)
    e = ei[:, None]
    F = np.stack([e * basis(0.0, 3), -e * basis(0.0, 2), -e * basis(h, 3), e * basis(h, 2)],
                 axis=1)
    # D = F A^-1  <=>  D^T = A^-T F^T
    return np.swapaxes(np.linalg.solve(np.swapaxes(A, 1, 2), np.swapaxes(F, 1, 2)), 1, 2)


def _arm_nodes(arm: Arm, points: Sequence[float]) -> np.ndarray:
    """Node positions along the cable: root, attachment points on the cable, the end."""
    length = arm.cable.length_m
    inner = sorted({round(p, 12) for p in points if 0.0 < p < length - 1e-12})
    return np.array([0.0, *inner, length])


def exact_response(damper: Damper, f_hz: np.ndarray, extras: Sequence[Extra] = ()
                   ) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Sensor accelerations and clamp force per unit base acceleration.

    Parameters
    ----------
    damper : Damper
        Linear (its ``nonlinear`` elements are ignored).
    f_hz : ndarray
        Frequencies [Hz].
    extras : sequence
        Physics outside the catalogue.

    Returns
    -------
    acc : dict
        Sensor name -> complex absolute acceleration per unit base acceleration.
    force : ndarray
        Clamp force per unit base acceleration [N per m/s^2].
    """
    f = np.asarray(f_hz, dtype=float)
    omega = 2 * np.pi * f
    nf = f.size
    parts = [x for x in extras if isinstance(x, ResonantPart)]
    air = [x for x in extras if isinstance(x, AirDamping)]
    rocking = sum(x.rad_per_m for x in extras if isinstance(x, BaseRocking))

    # node layout: each arm's nodes 1.. get (w, th); node 0 is the clamp
    layout: list[tuple[Arm, np.ndarray, int]] = []
    start = 0
    for arm in damper.arms:
        pts = [s.position_m for s in damper.sensors if s.arm == arm.name]
        pts += [p.position_m for p in parts if p.arm == arm.name]
        nodes = _arm_nodes(arm, pts)
        layout.append((arm, nodes, start))
        start += 2 * (nodes.size - 1)
    pitching = damper.clamp.pitching
    clamp = start if pitching else None
    n_struct = start + (1 if pitching else 0)
    N = n_struct + len(parts)
    Z = np.zeros((nf, N, N), complex)
    rhs = np.zeros((nf, N), complex)
    u0 = -1.0 / omega**2  # clamp translation per unit base acceleration
    theta_base = -rocking / omega**2  # base rotation (rocking) per unit base acceleration
    root_rows: list[np.ndarray] = []  # each arm's root row of its first stretch's D

    def point(arm_i: int, position_m: float) -> np.ndarray:
        """Row giving the absolute deflection at a point (a node or on the weight)."""
        arm, nodes, s0 = layout[arm_i]
        row = np.zeros(N)
        if position_m >= arm.cable.length_m - 1e-12:
            j = nodes.size - 1
            row[s0 + 2 * (j - 1)] = 1.0
            row[s0 + 2 * (j - 1) + 1] = position_m - arm.cable.length_m
            return row
        j = int(np.argmin(np.abs(nodes - position_m)))
        assert abs(nodes[j] - position_m) < 1e-9 and j > 0
        row[s0 + 2 * (j - 1)] = 1.0
        return row

    for i, (arm, nodes, s0) in enumerate(layout):
        cable = arm.cable
        ei = cable.bending_stiffness_Nm2 * (1 + 1j * cable.damping.loss_factor(omega))
        for j in range(nodes.size - 1):
            D = beam_dynamic_stiffness(float(nodes[j + 1] - nodes[j]), ei,
                                       cable.mass_per_length_kg_m, omega)
            if j == 0:
                # root: w = u0 (prescribed), th = direction x clamp rotation
                Z[:, s0:s0 + 2, s0:s0 + 2] += D[:, 2:, 2:]
                rhs[:, s0:s0 + 2] -= D[:, 2:, 0] * u0[:, None]
                if clamp is not None:
                    Z[:, s0:s0 + 2, clamp] += D[:, 2:, 1] * arm.direction
                    Z[:, clamp, s0:s0 + 2] += arm.direction * D[:, 1, 2:]
                    Z[:, clamp, clamp] += D[:, 1, 1]
                    rhs[:, clamp] -= arm.direction * D[:, 1, 0] * u0
                elif rocking:
                    rhs[:, s0:s0 + 2] -= D[:, 2:, 1] * (arm.direction * theta_base)[:, None]
                root_rows.append(D[:, 0, :])
            else:
                g = np.arange(s0 + 2 * (j - 1), s0 + 2 * (j + 1))
                Z[:, g[:, None], g[None, :]] += D
        w = arm.weight
        end = s0 + 2 * (nodes.size - 2)
        Mw = np.array([[w.mass_kg, w.mass_kg * w.cg_offset_m],
                       [w.mass_kg * w.cg_offset_m, w.inertia_node_kg_m2]])
        Z[:, end:end + 2, end:end + 2] -= omega[:, None, None] ** 2 * Mw
        for s in damper.sensors:
            if s.arm == arm.name and s.mass_kg:
                r = point(i, s.position_m)
                Z -= omega[:, None, None] ** 2 * s.mass_kg * np.outer(r, r)
        for a in air:
            if a.arm == arm.name:
                r = point(i, arm.cable.length_m + w.cg_offset_m)
                Z += 1j * omega[:, None, None] * a.coefficient_Ns_m * np.outer(r, r)
    if clamp is not None:
        k: complex | float | None = damper.clamp.rotational_stiffness_Nm_per_rad
        assert k is not None
        loss = sum(x.loss_factor for x in extras if isinstance(x, ClampLoss))
        if loss:
            k = k * (1 + 1j * loss)
        Z[:, clamp, clamp] += k - omega**2 * damper.clamp.rotational_inertia_kg_m2
        rhs[:, clamp] += k * theta_base  # the spring acts on the clamp's rotation vs the base
    arm_index = {a.name: i for i, a in enumerate(damper.arms)}
    for j, p in enumerate(parts):
        r = point(arm_index[p.arm], p.position_m)
        kp = p.mass_kg * (2 * np.pi * p.frequency_hz) ** 2 * (1 + 1j * p.loss_factor)
        u = n_struct + j
        Z += kp * np.outer(r, r)
        Z[:, :, u] -= kp * r
        Z[:, u, :] -= kp * r
        Z[:, u, u] += kp - omega**2 * p.mass_kg
    x = np.linalg.solve(Z, rhs[..., None])[..., 0]
    acc = {s.name: -omega**2 * (x @ point(arm_index[s.arm], s.position_m))
           for s in damper.sensors}
    # the force transducer is under the clamp: the clamp's own inertia (its translation is
    # the base's) plus the shear each cable's root takes from it
    force = damper.clamp.mass_kg * np.ones(nf, complex)
    for (arm, _, s0), d0 in zip(layout, root_rows, strict=True):
        th0 = (arm.direction * x[:, clamp] if clamp is not None
               else arm.direction * theta_base if rocking else np.zeros(nf))
        force = force + d0[:, 0] * u0 + d0[:, 1] * th0 + d0[:, 2] * x[:, s0] \
            + d0[:, 3] * x[:, s0 + 1]
    return acc, force
