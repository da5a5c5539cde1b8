"""Nonlinear frequency response of a Stockbridge damper on its FE model.

Three nonlinearities (frozen dataclasses) can be put on a damper from :mod:`sbcore.model`:

* :class:`CubicStiffness` -- the seed paper's cubic spring (eqs. 15/19) on one node DOF of an
  arm, to the clamp (coordinates are relative to the clamp);
* :class:`FrictionDamping` -- the paper's Coulomb friction damping (eq. 21) on one node DOF,
  tanh-regularised (see :class:`sbcore.hbm.CoulombFriction`);
* :class:`StrandFriction` -- distributed dry friction between the cable strands: in every
  element of the arm a fraction ``slip_fraction`` of the bending stiffness acts through
  Jenkins sliders (an Iwan/Masing moment--curvature law) on the element's mean curvature
  kappa = (theta2 - theta1) / L.  A slider of curvature threshold kappa_s carries at most the
  moment alpha_s EI kappa_s; below the threshold the cable is linear with its full EI, above
  it the stiffness falls towards (1 - alpha) EI and the hysteresis dissipates energy.

The Hermite element stiffness splits exactly into a constant-curvature part
(EI / L) b b^T, b = (0, -1, 0, 1), and the linearly varying rest; only the constant part
slips.  The cable's hysteretic damping (its law eta(omega), evaluated at each harmonic's own
frequency) keeps acting on the full linear stiffness.

The load is the base excitation -M r a0 (``Assembly.load``), a0 = base acceleration
amplitude per frequency: measured (``SteppedSine.base_acc_amp_m_s2``) or from a cam of
eccentricity e, a0 = omega^2 e (:func:`cam_base_acceleration`).  Outputs are the fundamental
harmonic per unit base acceleration, in the shape of
:class:`sbcore.response.FrequencyResponse`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..fe import Assembly, assemble
from ..model import Damper
from ..nonlinear import CubicStiffness, FrictionDamping, Nonlinearity, StrandFriction
from .aft import to_complex
from .residual import HarmonicProblem
from .solve import DEFAULT_TOLERANCE, newton
from .system import CoulombFriction, CubicSpring, Element, Jenkins, System

__all__ = [
    "CubicStiffness",
    "FrictionDamping",
    "StrandFriction",
    "Nonlinearity",
    "NonlinearResponse",
    "damper_system",
    "nonlinear_frequency_response",
    "nonlinear_frequency_responses",
    "cam_base_acceleration",
]




@dataclass(frozen=True)
class NonlinearResponse:
    """Nonlinear steady-state response of a damper (fundamental harmonic).

    Attributes
    ----------
    frequency_hz : ndarray (n,)
    acceleration : dict name -> complex ndarray (n,)
        Absolute sensor acceleration / base acceleration.
    force : complex ndarray (n,)
        Clamp force / base acceleration [N per m/s^2].
    base_acc_amp_m_s2 : ndarray (n,)
        Base acceleration amplitude used at each frequency [m/s^2].
    converged : bool ndarray (n,)
        Newton met the tolerance at that frequency.
    residual : ndarray (n,)
        Relative residual ||R|| / ||F|| at that frequency.
    harmonics : int
    """

    frequency_hz: np.ndarray
    acceleration: dict[str, np.ndarray]
    force: np.ndarray
    base_acc_amp_m_s2: np.ndarray
    converged: np.ndarray
    residual: np.ndarray
    harmonics: int = 1
    coefficients: np.ndarray | None = field(default=None, repr=False)

    @property
    def omega_rad_s(self) -> np.ndarray:
        return 2 * np.pi * self.frequency_hz


def cam_base_acceleration(freqs_hz: np.ndarray | Sequence[float], eccentricity_m: float) -> np.ndarray:
    """Base acceleration amplitude of a cam machine, omega^2 e [m/s^2]."""
    w = 2 * np.pi * np.asarray(freqs_hz, float)
    return w * w * float(eccentricity_m)


def _arm_index(damper: Damper, name: str) -> int:
    for i, a in enumerate(damper.arms):
        if a.name == name:
            return i
    raise KeyError(f"no arm named {name!r}")


def _arm_elements(asm: Assembly, arm_index: int):
    return [e for e in asm.elements if e.arm_index == arm_index]


def _node_dof(asm: Assembly, damper: Damper, arm: str, node: int | None, rotation: bool) -> tuple[int, float]:
    i = _arm_index(damper, arm)
    els = _arm_elements(asm, i)
    j = len(els) if node is None else int(node)
    if not 1 <= j <= len(els):
        raise ValueError(f"node must be in 1..{len(els)} on arm {arm!r}")
    e = els[j - 1]
    k = 3 if rotation else 2
    return int(e.dofs[k]), float(e.signs[k])


def _pair(d1: int, s1: float, d2: int, s2: float):
    """dof/dof2/gains of x = s1 q[d1] - s2 q[d2] (a fixed DOF has index -1)."""
    if d1 < 0 and d2 < 0:
        return None
    if d1 < 0:
        return d2, None, (-s2, 1.0)
    if d2 < 0:
        return d1, None, (s1, 1.0)
    return d1, d2, (s1, s2)


def damper_system(damper: Damper, nonlinearity: Sequence[Nonlinearity] | Nonlinearity = (),
                  assembly: Assembly | None = None) -> tuple[System, Assembly]:
    """The hbm :class:`System` of a damper under unit base acceleration, and its assembly.

    ``force`` is the load per unit base acceleration (``Assembly.load``); ``D`` is the
    callable ``omega -> sum_c eta_c(omega) cable_K[c]``; strand friction moves part of the
    cable stiffness from ``K`` into Jenkins elements.  The elements the damper carries
    itself (``damper.nonlinear``) come first, then ``nonlinearity``.
    """
    asm = assemble(damper) if assembly is None else assembly
    nls = (nonlinearity,) if not isinstance(nonlinearity, (list, tuple)) else tuple(nonlinearity)
    nls = tuple(damper.nonlinear) + nls
    K = asm.K.copy()
    elements: list[Element] = []
    for nl in nls:
        if isinstance(nl, StrandFriction):
            i = _arm_index(damper, nl.arm)
            EI = damper.arms[i].cable.bending_stiffness_Nm2
            th = nl.thresholds
            for e in _arm_elements(asm, i):
                L = e.length_m
                b = np.zeros(asm.size)
                for k, s in ((1, -1.0), (3, 1.0)):
                    if e.dofs[k] >= 0:
                        b[e.dofs[k]] += s * e.signs[k]
                kslip = nl.slip_fraction * EI / L
                if kslip == 0:
                    continue
                K -= kslip * np.outer(b, b)
                p = _pair(int(e.dofs[3]), float(e.signs[3]), int(e.dofs[1]), float(e.signs[1]))
                if p is None:
                    continue
                for kap in th:
                    ks = kslip / len(th)
                    elements.append(Jenkins(ks, ks * kap * L, dof=p[0], dof2=p[1], gains=p[2]))
        elif isinstance(nl, (CubicStiffness, FrictionDamping)):
            d, s = _node_dof(asm, damper, nl.arm, nl.node, nl.rotation)
            if isinstance(nl, CubicStiffness):
                elements.append(CubicSpring(nl.k3, dof=d, gains=(s, 1.0)))
            else:
                elements.append(CoulombFriction(nl.slip_force, dof=d, velocity_scale=nl.velocity_scale,
                                                gains=(s, 1.0)))
        else:
            raise TypeError(f"unknown nonlinearity {nl!r}")
    cable_K = asm.cable_K
    laws = [a.cable.damping for a in damper.arms]

    def D(omega: float) -> np.ndarray:
        out = np.zeros_like(asm.K)
        for law, Kc in zip(laws, cable_K, strict=True):
            out = out + float(law.loss_factor(max(omega, 1e-12))) * Kc
        return out

    return System(asm.M, K, C=None, D=D, force=asm.load.astype(complex), elements=elements), asm


def nonlinear_frequency_response(
    damper: Damper,
    freqs_hz: np.ndarray | Sequence[float],
    base_acc_amp_m_s2: np.ndarray | Sequence[float] | float,
    nonlinearity: Sequence[Nonlinearity] | Nonlinearity = (),
    harmonics: int = 1,
    *,
    samples: int | None = None,
    tol: float = DEFAULT_TOLERANCE,
    max_iter: int = 30,
    keep_coefficients: bool = False,
    exact_describing_function: bool = True,
    contact_harmonics: int | None = 0,
) -> NonlinearResponse:
    """Nonlinear steady-state response of ``damper`` at ``freqs_hz`` in the sweep's order.

    Each frequency is solved by Newton from the previous frequency's solution (the sweep
    direction therefore selects the branch in a jump region, as on the test rig); a point
    that fails is retried from the linear response and reported in ``converged``.

    Parameters
    ----------
    damper : Damper
    freqs_hz : array (n,)
        Excitation frequencies [Hz] in sweep order (up or down).
    base_acc_amp_m_s2 : float or array (n,)
        Base acceleration amplitude [m/s^2] per frequency (a recording's
        ``base_acc_amp_m_s2``, or :func:`cam_base_acceleration`).
    nonlinearity : Nonlinearity or sequence
        :class:`StrandFriction`, :class:`CubicStiffness`, :class:`FrictionDamping`.
    harmonics : int
        1 = describing function (fast, closed form); more harmonics by AFT.
    samples : int or None
        AFT time samples per period (default :func:`sbcore.hbm.aft.default_time_samples`);
        unused at H = 1 with the closed form.
    tol, max_iter : float, int
        Newton tolerance on ||R|| / ||F|| and iteration limit per frequency.
    keep_coefficients : bool
        Also return the harmonic coefficients (n, 2H+1, dofs).
    exact_describing_function : bool
        At H = 1, the closed-form describing functions (default) rather than the AFT.
    contact_harmonics : int or None
        Harmonics solved for on the nonlinear DOFs (:class:`sbcore.hbm.HarmonicProblem`):
        0 (default) = ``harmonics``, the fast setting of fits and predictions; ``None`` =
        automatic (many for exact Coulomb friction: the converged stick--slip answer, about
        10x slower).

    Returns
    -------
    NonlinearResponse
        Fundamental sensor accelerations and clamp force per unit base acceleration.
    """
    f = np.atleast_1d(np.asarray(freqs_hz, float))
    acc = np.broadcast_to(np.asarray(base_acc_amp_m_s2, float), f.shape).astype(float)
    if np.any(acc <= 0) or np.any(f <= 0):
        raise ValueError("frequencies and base accelerations must be > 0")
    system, asm = damper_system(damper, nonlinearity)
    w = 2 * np.pi * f
    problem = HarmonicProblem(system, harmonics, samples,
                              exact_describing_function=exact_describing_function,
                              contact_harmonics=contact_harmonics)
    n, nc = problem.n, problem.nc
    q1 = np.zeros((len(f), n), dtype=complex)
    conv = np.zeros(len(f), dtype=bool)
    resid = np.zeros(len(f))
    coeffs = np.zeros((len(f), nc, n)) if keep_coefficients else None
    x = None
    for j in range(len(f)):
        problem.load_factor = acc[j]
        lin = problem.linear_guess(w[j])
        if not problem.has_nonlinear:
            res = newton(problem, w[j], lin, tol=tol, max_iter=max_iter)
        else:
            start = lin if x is None else x
            res = newton(problem, w[j], start, tol=tol, max_iter=max_iter)
            if not res.converged and x is not None:
                alt = newton(problem, w[j], lin, tol=tol, max_iter=max_iter)
                if alt.converged or alt.residual < res.residual:
                    res = alt
        x = res.x
        conv[j], resid[j] = res.converged, res.residual
        Q = problem.expand(res.x, w[j])
        q1[j] = to_complex(Q)[1] / acc[j]
        if coeffs is not None:
            coeffs[j] = Q
    return _response(asm, f, q1, acc, conv, resid, int(harmonics), coeffs)


def _response(asm: Assembly, f: np.ndarray, q1: np.ndarray, acc: np.ndarray, conv: np.ndarray,
              resid: np.ndarray, harmonics: int, coeffs: np.ndarray | None) -> NonlinearResponse:
    """The response of fundamental amplitudes ``q1`` (n, dofs) per unit base acceleration."""
    w = 2 * np.pi * f
    accel = {name: 1.0 - w**2 * (q1 @ row) for name, row in asm.sensor_rows.items()}
    force = asm.clamp_force(q1, w)
    return NonlinearResponse(f, accel, force, acc, conv, resid, harmonics, coeffs)


def nonlinear_frequency_responses(
    dampers: Sequence[Damper],
    freqs_hz: np.ndarray | Sequence[float],
    base_acc_amp_m_s2: np.ndarray | Sequence[float] | float,
    nonlinearities: Sequence[Sequence[Nonlinearity]],
    harmonics: int = 1,
    *,
    samples: int | None = None,
    tol: float = DEFAULT_TOLERANCE,
    max_iter: int = 30,
    cancel: Callable[[], bool] | None = None,
) -> list[NonlinearResponse]:
    """:func:`nonlinear_frequency_response` of many dampers over one sweep, solved together.

    Member p is ``dampers[p]`` with ``nonlinearities[p]``.  Members whose harmonic-balance
    problems have one structure (:func:`sbcore.hbm.population.structure_key`: same DOFs,
    nonlinear DOFs, element kinds and counts -- a GA population of one model) are solved
    side by side by :func:`sbcore.hbm.population.solve_sweeps`, which follows each member's
    own Newton iteration and sweep rule: the results equal member-by-member calls of
    :func:`nonlinear_frequency_response` to round-off, at a fraction of the time for a
    population.  Members without any nonlinear element are solved one by one.

    Parameters
    ----------
    dampers : sequence of Damper (P,)
    freqs_hz, base_acc_amp_m_s2, harmonics, samples, tol, max_iter
        As for :func:`nonlinear_frequency_response` (one sweep for all members).
    nonlinearities : sequence (P,) of sequences of Nonlinearity
    cancel : callable, optional
        Polled before each frequency of the side-by-side sweeps (and before each
        member solved alone); true raises :class:`sbcore.hbm.population.SweepCancelled`.

    Returns
    -------
    list of NonlinearResponse (P,)
    """
    from .population import SweepCancelled, solve_sweeps, structure_key

    if len(dampers) != len(nonlinearities):
        raise ValueError("one sequence of nonlinearities per damper")
    f = np.atleast_1d(np.asarray(freqs_hz, float))
    acc = np.broadcast_to(np.asarray(base_acc_amp_m_s2, float), f.shape).astype(float)
    if np.any(acc <= 0) or np.any(f <= 0):
        raise ValueError("frequencies and base accelerations must be > 0")
    w = 2 * np.pi * f
    out: list[NonlinearResponse | None] = [None] * len(dampers)
    groups: dict[tuple[object, ...], list[tuple[int, HarmonicProblem, Assembly]]] = {}
    for p, (d, nls) in enumerate(zip(dampers, nonlinearities, strict=True)):
        system, asm = damper_system(d, tuple(nls))
        # the H asked for only (as nonlinear_frequency_response's default, contact_harmonics=0)
        problem = HarmonicProblem(system, harmonics, samples, contact_harmonics=0)
        if not problem.has_nonlinear:
            if cancel is not None and cancel():
                raise SweepCancelled
            out[p] = nonlinear_frequency_response(d, f, acc, tuple(nls), harmonics,
                                                  samples=samples, tol=tol, max_iter=max_iter)
            continue
        groups.setdefault(structure_key(problem), []).append((p, problem, asm))
    for members in groups.values():
        sol = solve_sweeps([m[1] for m in members], w, acc, tol=tol, max_iter=max_iter,
                           cancel=cancel)
        for i, (p, _, asm) in enumerate(members):
            q1 = sol.fundamental[i] / acc[:, None]
            out[p] = _response(asm, f, q1, acc, sol.converged[i], sol.residual[i],
                               int(harmonics), None)
    return [r for r in out if r is not None]
