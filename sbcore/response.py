"""Linear steady-state response of a damper to harmonic base acceleration.

The response is exact and vectorised over frequencies and over populations of models.
Each arm on its own (clamp held) has one cable, hence one loss factor, so its dynamic
stiffness ``EI (1 + i eta(w)) Khat - w^2 M`` is diagonalised at every frequency by the
undamped modes of ``(Khat, M)``: the receptance is exact modal superposition whatever the
damping law.  A pitching clamp couples the arms through one DOF, eliminated by a scalar
Schur complement per frequency.  ``method="direct"`` solves the assembled complex system
(one batched ``numpy.linalg.solve``) instead, as an independent check.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.linalg

from .fe import ArmBlock, Assembly, arm_block, assemble
from .model import ConstantDamping, Damper, InverseFrequencyDamping

__all__ = [
    "FrequencyResponse",
    "PopulationResponse",
    "ModeSet",
    "natural_frequencies",
    "modes",
    "frequency_response",
    "population_response",
    "population_response_for",
    "fast_parameter_names",
    "acceleration_ratio",
    "impedance",
    "dissipated_power",
]


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """Linear response per unit base acceleration.

    Attributes
    ----------
    frequency_hz : ndarray (n,)
    acceleration : dict
        Sensor name -> (n,) complex absolute acceleration / base acceleration
        (the transmissibility, sensor over reference).
    force : ndarray (n,) complex
        Clamp force / base acceleration [N per m/s^2].
    clamp_rotation : ndarray (n,) complex
        Clamp pitch / base acceleration [rad per m/s^2]; zero for a rigid clamp.
    """

    frequency_hz: np.ndarray
    acceleration: dict[str, np.ndarray]
    force: np.ndarray
    clamp_rotation: np.ndarray

    @property
    def omega_rad_s(self) -> np.ndarray:
        return 2 * np.pi * self.frequency_hz


@dataclass(frozen=True, eq=False)
class PopulationResponse:
    """:class:`FrequencyResponse` of P models at once: arrays have shape (P, n)."""

    frequency_hz: np.ndarray
    acceleration: dict[str, np.ndarray]
    force: np.ndarray
    clamp_rotation: np.ndarray

    def member(self, i: int) -> FrequencyResponse:
        """The response of model ``i``."""
        return FrequencyResponse(
            self.frequency_hz,
            {k: v[i] for k, v in self.acceleration.items()},
            self.force[i],
            self.clamp_rotation[i],
        )


@dataclass(frozen=True, eq=False)
class ModeSet:
    """Undamped modes of a damper.

    Attributes
    ----------
    frequency_hz : ndarray (k,)
        Natural frequencies, ascending.
    shapes : ndarray (n, k)
        Mass-normalised mode shapes (relative deflections and rotations).
    assembly : Assembly
    """

    frequency_hz: np.ndarray
    shapes: np.ndarray
    assembly: Assembly

    def deflection(self, arm: str, positions_m: np.ndarray) -> np.ndarray:
        """Relative deflection of every mode at ``positions_m`` along ``arm``; (npos, k)."""
        rows = np.array([self.assembly.interpolation_row(arm, float(s)) for s in positions_m])
        return rows @ self.shapes

    def clamp_rotation(self) -> np.ndarray:
        """Clamp pitch of every mode (zeros for a rigid clamp); (k,)."""
        c = self.assembly.clamp_dof
        return np.zeros(self.shapes.shape[1]) if c is None else self.shapes[c]


def modes(damper: Damper) -> ModeSet:
    """Undamped natural frequencies and mass-normalised mode shapes of ``damper``."""
    asm = assemble(damper)
    eig, shapes = scipy.linalg.eigh(asm.K, asm.M)
    return ModeSet(np.sqrt(np.clip(eig, 0.0, None)) / (2 * np.pi), shapes, asm)


def natural_frequencies(damper: Damper) -> np.ndarray:
    """Undamped natural frequencies of ``damper`` [Hz], ascending."""
    asm = assemble(damper)
    eig = scipy.linalg.eigh(asm.K, asm.M, eigvals_only=True)
    return np.sqrt(np.clip(eig, 0.0, None)) / (2 * np.pi)


def _as_frequencies(freqs_hz: np.ndarray | Sequence[float]) -> np.ndarray:
    f = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    if f.ndim != 1 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("frequencies must be a 1-D array of positive finite values [Hz]")
    return f


def _check_same_structure(dampers: Sequence[Damper]) -> None:
    first = dampers[0]
    shape = (
        tuple((a.name, a.side, a.cable.elements) for a in first.arms),
        first.sensor_names,
        first.clamp.pitching,
    )
    for d in dampers[1:]:
        other = (
            tuple((a.name, a.side, a.cable.elements) for a in d.arms),
            d.sensor_names,
            d.clamp.pitching,
        )
        if other != shape:
            raise ValueError("population members must share arms, sensors and clamp type")


def _stack(blocks: list[ArmBlock], attr: str) -> np.ndarray:
    """Per-member arrays (P, ...), or a broadcastable (1, ...) when all share one block."""
    if all(b is blocks[0] for b in blocks):
        return np.asarray(getattr(blocks[0], attr))[None]
    return np.stack([np.asarray(getattr(b, attr)) for b in blocks])


def _stack_rows(blocks: list[ArmBlock], attr: str, name: str) -> np.ndarray:
    if all(b is blocks[0] for b in blocks):
        return np.asarray(getattr(blocks[0], attr)[name])[None]
    return np.stack([np.asarray(getattr(b, attr)[name]) for b in blocks])


def _modal_population(dampers: Sequence[Damper], f: np.ndarray) -> PopulationResponse:
    first = dampers[0]
    omega = 2 * np.pi * f
    arms = []
    for i in range(len(first.arms)):
        blocks = [arm_block(d, i) for d in dampers]
        EI = np.array([d.arms[i].cable.bending_stiffness_Nm2 for d in dampers])  # (P,)
        eta = np.stack([d.arms[i].cable.damping.loss_factor(omega) for d in dampers])  # (P, nf)
        arms.append((blocks, EI, eta))
    clamp = None
    if first.clamp.pitching:
        clamp = (np.array([d.clamp.rotational_stiffness_Nm_per_rad for d in dampers]),
                 np.array([d.clamp.rotational_inertia_kg_m2 for d in dampers]))
    masses = np.array([d.clamp.mass_kg for d in dampers], dtype=float)
    return _modal_solve_chunked(first, arms, clamp, masses, f)


# Largest intermediate array of one solve, in complex numbers (64 MiB): the frequencies are
# split into chunks so that memory stays bounded whatever their number.
CHUNK_ELEMENTS = 1 << 22


def _frequency_chunks(n_freq: int, per_frequency: int) -> list[slice]:
    step = max(1, CHUNK_ELEMENTS // max(1, per_frequency))
    return [slice(i, min(i + step, n_freq)) for i in range(0, n_freq, step)]


def _concatenate(parts: list[PopulationResponse], f: np.ndarray) -> PopulationResponse:
    if len(parts) == 1:
        return parts[0]
    return PopulationResponse(
        f, {k: np.concatenate([p.acceleration[k] for p in parts], axis=1)
            for k in parts[0].acceleration},
        np.concatenate([p.force for p in parts], axis=1),
        np.concatenate([p.clamp_rotation for p in parts], axis=1))


def _modal_solve_chunked(
    first: Damper,
    arms: list[tuple[list[ArmBlock], np.ndarray, np.ndarray]],
    clamp: tuple[np.ndarray, np.ndarray] | None,
    clamp_mass_kg: np.ndarray,
    f: np.ndarray,
) -> PopulationResponse:
    """:func:`_modal_solve` over chunks of frequencies (bounded memory, same numbers)."""
    modes_per_arm = max(np.asarray(blocks[0].eig_unit).size for blocks, _, _ in arms)
    chunks = _frequency_chunks(f.size, clamp_mass_kg.size * modes_per_arm)
    if len(chunks) == 1:
        return _modal_solve(first, arms, clamp, clamp_mass_kg, f)
    return _concatenate([
        _modal_solve(first, [(blocks, EI, eta[:, c]) for blocks, EI, eta in arms], clamp,
                     clamp_mass_kg, f[c]) for c in chunks], f)


def _modal_solve(
    first: Damper,
    arms: list[tuple[list[ArmBlock], np.ndarray, np.ndarray]],
    clamp: tuple[np.ndarray, np.ndarray] | None,
    clamp_mass_kg: np.ndarray,
    f: np.ndarray,
) -> PopulationResponse:
    """Modal solution of P members given per arm (blocks, EI (P,), eta (P, nf))."""
    P = clamp_mass_kg.size
    omega = 2 * np.pi * f  # (nf,)
    w2 = omega**2
    pitching = clamp is not None

    per_arm = []
    for i, (blocks, EI, eta) in enumerate(arms):
        kappa = EI[:, None] * (1 + 1j * eta)  # (P, nf)
        lam = _stack(blocks, "eig_unit")  # (P|1, k)
        d_modal = 1.0 / (kappa[..., None] * lam[:, None, :] - w2[None, :, None])  # (P, nf, k)
        g = _stack(blocks, "modal_load")[:, None, :]  # (P|1, 1, k)
        per_arm.append((i, blocks, kappa, d_modal, g))

    theta = np.zeros((P, f.size), dtype=complex)
    if clamp is not None:
        k_c = clamp[0][:, None]
        J_c = clamp[1][:, None]
        z_cc = k_c - w2[None] * J_c + 0j
        rhs = np.zeros((P, f.size), dtype=complex)
        hs = []
        for _i, blocks, kappa, d_modal, g in per_arm:
            kcc = np.array([b.stiffness_unit_cc for b in blocks])[:, None]
            mcc = np.array([b.mass_cc for b in blocks])[:, None]
            z_cc = z_cc + kappa * kcc - w2[None] * mcc
            h = (kappa[..., None] * _stack(blocks, "modal_stiffness_unit_c")[:, None, :]
                 - w2[None, :, None] * _stack(blocks, "modal_mass_c")[:, None, :])
            hs.append(h)
            z_cc = z_cc - np.sum(h * h * d_modal, axis=-1)
            rhs = rhs + np.array([b.load_c for b in blocks])[:, None] - np.sum(h * g * d_modal, axis=-1)
        theta = rhs / z_cc

    acc: dict[str, np.ndarray] = {}
    generalised = np.zeros((P, f.size), dtype=complex)  # (M r)^T q
    rigid = clamp_mass_kg[:, None] + 0j
    for a_idx, (i, blocks, _kappa, d_modal, g) in enumerate(per_arm):
        rhs_modal = g - hs[a_idx] * theta[..., None] if pitching else g
        q_modal = d_modal * rhs_modal  # (P, nf, k)
        generalised = generalised - np.sum(g * q_modal, axis=-1)
        if pitching:
            generalised = generalised - np.array([b.load_c for b in blocks])[:, None] * theta
        rigid = rigid + np.array([b.rigid_mass_kg for b in blocks])[:, None]
        arm_name = first.arms[i].name
        for s in first.sensors:
            if s.arm != arm_name:
                continue
            row = _stack_rows(blocks, "modal_sensor_rows", s.name)[:, None, :]
            disp = np.sum(row * q_modal, axis=-1)
            if pitching:
                rc = np.array([b.sensor_rows_c[s.name] for b in blocks])[:, None]
                disp = disp + rc * theta
            acc[s.name] = 1.0 - w2[None] * disp
    force = rigid - w2[None] * generalised
    acc = {s.name: acc[s.name] for s in first.sensors}
    return PopulationResponse(f, acc, force, theta)


def _direct(damper: Damper, f: np.ndarray) -> FrequencyResponse:
    asm = assemble(damper)
    omega = 2 * np.pi * f
    q = np.empty((f.size, asm.size), dtype=complex)  # (nf, n), solved in chunks of frequency
    base_load = asm.base_load()  # the same for every frequency: built once
    for c in _frequency_chunks(f.size, asm.size * asm.size):
        Z = asm.stiffness(omega[c]) - omega[c, None, None] ** 2 * asm.M
        load = np.broadcast_to(base_load, (Z.shape[0], asm.size))[..., None]
        q[c] = np.linalg.solve(Z, load)[..., 0]
    acc = {name: 1.0 - omega**2 * (q @ row) for name, row in asm.sensor_rows.items()}
    theta = q[:, asm.clamp_dof] if asm.clamp_dof is not None else np.zeros(f.size, complex)
    return FrequencyResponse(f, acc, asm.clamp_force(q, omega), theta)


def frequency_response(
    damper: Damper,
    freqs_hz: np.ndarray | Sequence[float],
    *,
    method: Literal["modal", "direct"] = "modal",
) -> FrequencyResponse:
    """Linear steady-state response per unit base acceleration.

    Parameters
    ----------
    damper : Damper
    freqs_hz : array_like (n,)
        Excitation frequencies [Hz], positive.
    method : {"modal", "direct"}
        ``"modal"`` (default): exact per-arm modal superposition with the clamp DOF
        condensed.  ``"direct"``: batched solve of the assembled complex system.

    Returns
    -------
    FrequencyResponse
        Absolute sensor accelerations / base acceleration, clamp force / base
        acceleration [N s^2/m], clamp rotation / base acceleration [rad s^2/m].
    """
    f = _as_frequencies(freqs_hz)
    if method == "direct":
        return _direct(damper, f)
    if method != "modal":
        raise ValueError(f"unknown method {method!r}")
    return _modal_population([damper], f).member(0)


def population_response(
    dampers: Sequence[Damper], freqs_hz: np.ndarray | Sequence[float]
) -> PopulationResponse:
    """:func:`frequency_response` of many variants of one model in one vectorised call.

    The members must share arms (names, sides, element counts), sensors and clamp type.
    Variants that differ only in bending stiffness and damping share their modal data,
    so the cost is a few array operations of size P x n_freq x n_modes.
    """
    if len(dampers) == 0:
        raise ValueError("empty population")
    _check_same_structure(dampers)
    return _modal_population(list(dampers), _as_frequencies(freqs_hz))


def fast_parameter_names(damper: Damper) -> tuple[str, ...]:
    """Parameter names :func:`population_response_for` handles without building dampers.

    Every arm's ``bending_stiffness_Nm2`` and damping coefficient (``eta`` or
    ``eta_i_rad_s``, whichever its law has), ``clamp.mass_kg`` and, for a pitching clamp,
    ``clamp.rotational_stiffness_Nm_per_rad`` and ``clamp.rotational_inertia_kg_m2``.
    """
    names: list[str] = []
    for a in damper.arms:
        names += [f"{a.name}.bending_stiffness_Nm2", f"{a.name}.{a.cable.damping.coefficient_name}"]
    names.append("clamp.mass_kg")
    if damper.clamp.pitching:
        names += ["clamp.rotational_stiffness_Nm_per_rad", "clamp.rotational_inertia_kg_m2"]
    return tuple(names)


def population_response_for(
    damper: Damper,
    names: Sequence[str],
    values: np.ndarray,
    freqs_hz: np.ndarray | Sequence[float],
) -> PopulationResponse:
    """:func:`population_response` of the P variants of ``damper`` with ``names`` set.

    Member ``p`` is ``sbcore.parameters.with_parameters(damper, dict(zip(names,
    values[p])))``.  When every name is one of :func:`fast_parameter_names` (bending
    stiffness, damping coefficient, clamp values) no variant is built: the members share
    the arm blocks of ``damper`` and only the stiffness and loss-factor arrays differ,
    with the same arithmetic as :func:`population_response` (identical results).  Any
    other name falls back to building the dampers.

    Parameters
    ----------
    damper : Damper
        The base model.
    names : sequence of str
        k parameter names (``docs/formats.md``).
    values : array_like (P, k)
        Their values per member, in the units of the names.
    freqs_hz : array_like (n,)
        Excitation frequencies [Hz].

    Returns
    -------
    PopulationResponse
        Arrays of shape (P, n), per unit base acceleration.
    """
    V = np.asarray(values, dtype=float)
    if V.ndim != 2 or V.shape[1] != len(names):
        raise ValueError(f"values must have shape (P, {len(names)}), got {V.shape}")
    if V.shape[0] == 0:
        raise ValueError("empty population")
    names = list(names)
    f = _as_frequencies(freqs_hz)
    if len(set(names)) != len(names) or not set(names) <= set(fast_parameter_names(damper)):
        from .parameters import with_parameters

        return population_response(
            [with_parameters(damper, dict(zip(names, row, strict=True))) for row in V], f)
    P = V.shape[0]
    col = {n: V[:, j] for j, n in enumerate(names)}
    omega = 2 * np.pi * f
    arms = []
    for i, a in enumerate(damper.arms):
        blocks = [arm_block(damper, i)] * P
        EI = col.get(f"{a.name}.bending_stiffness_Nm2",
                     np.full(P, float(a.cable.bending_stiffness_Nm2)))
        law = a.cable.damping
        key = f"{a.name}.{law.coefficient_name}"
        if key not in col:
            eta = np.broadcast_to(law.loss_factor(omega), (P, f.size))
        elif isinstance(law, InverseFrequencyDamping):
            eta = col[key][:, None] / omega[None]
        elif isinstance(law, ConstantDamping):
            eta = col[key][:, None] * np.ones(f.size)
        else:
            from dataclasses import replace

            eta = np.stack([replace(law, **{law.coefficient_name: float(v)}).loss_factor(omega)
                            for v in col[key]])
        arms.append((blocks, np.ascontiguousarray(EI, dtype=float), eta))
    clamp = None
    if damper.clamp.pitching:
        k_c = col.get("clamp.rotational_stiffness_Nm_per_rad",
                      np.full(P, float(damper.clamp.rotational_stiffness_Nm_per_rad)))
        if not np.all(np.isfinite(k_c)):  # inf makes the clamp rigid: another structure
            from .parameters import with_parameters

            return population_response(
                [with_parameters(damper, dict(zip(names, row, strict=True))) for row in V], f)
        J_c = col.get("clamp.rotational_inertia_kg_m2",
                      np.full(P, float(damper.clamp.rotational_inertia_kg_m2)))
        clamp = (k_c, J_c)
    masses = col.get("clamp.mass_kg", np.full(P, float(damper.clamp.mass_kg)))
    return _modal_solve_chunked(damper, arms, clamp, np.asarray(masses, dtype=float), f)


def acceleration_ratio(response: FrequencyResponse, sensor: str) -> np.ndarray:
    """The paper's P_aa, defined here as sensor / reference (transmissibility), complex."""
    return response.acceleration[sensor]


def impedance(response: FrequencyResponse) -> np.ndarray:
    """Mechanical impedance Z = F / v0 at the clamp [N s/m], complex.

    With v0 = a0 / (i w), Z = i w F/a0.
    """
    return 1j * response.omega_rad_s * response.force


def dissipated_power(response: FrequencyResponse, base_acc_amp_m_s2: np.ndarray | float) -> np.ndarray:
    """Mean power the exciter puts into the damper, P = 1/2 Re(F v0*) [W].

    Parameters
    ----------
    base_acc_amp_m_s2 : float or ndarray (n,)
        Peak amplitude of the base acceleration [m/s^2].
    """
    a0 = np.asarray(base_acc_amp_m_s2, dtype=float)
    # F = F_unit a0, v0 = a0 / (i w)  ->  1/2 Re(F_unit a0^2 (i / w)) = -a0^2 Im(F_unit) / (2 w)
    return -0.5 * a0**2 * np.imag(response.force) / response.omega_rad_s
