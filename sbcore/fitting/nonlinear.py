"""The harmonic-balance model of a fitting problem: nonlinear damper coefficients.

:func:`harmonic_balance_channels` is the batch evaluation of a
:class:`~sbcore.fitting.problem.Problem` whose model is
:class:`~sbcore.fitting.problem.HarmonicBalance`: each population member's response by
:func:`sbcore.hbm.damper.nonlinear_frequency_response`, one sweep per distinct member and
recording, at the recording's *measured* base acceleration (cam or shaker) and in its
sweep order (each step starts from the previous step's solution).

Nonlinear parameters (per arm, :data:`sbcore.fitting.spec.NONLINEAR_KEYS`):

``<arm>.cubic_k3_N_per_m3``
    The paper's beta (eqs. 15/19): cubic spring ``f = k3 v^3`` on the deflection of the
    weight's attachment node relative to the clamp [N/m^3]
    (:class:`~sbcore.hbm.damper.CubicStiffness`).
``<arm>.friction_slip_force_N``
    The paper's gamma (eq. 21): Coulomb friction of slip force ``F_s`` [N] on the same
    node's deflection (:class:`~sbcore.hbm.damper.FrictionDamping`, tanh-regularised).
``<arm>.strand_slip_fraction``, ``<arm>.strand_slip_curvature_per_m``
    Strand friction (:class:`~sbcore.hbm.damper.StrandFriction`): the fraction alpha of
    EI carried by Jenkins sliders and their slip curvature kappa_s [1/m].

A coefficient of 0 leaves its element out; a member without any nonlinear element is
computed by the linear engine (equal to the harmonic balance to round-off), so a fit
whose nonlinear coefficients are all 0 is the linear fit.

Speed: one harmonic (describing function) by default; members whose damper parameters
coincide share one :class:`~sbcore.model.Damper` (and the FE blocks are cached by
:func:`sbcore.fe.arm_block`); only the steps the objective uses are solved.  Steps where
Newton did not converge are returned as NaN and counted; the problem's one rule for
non-finite values (:data:`sbcore.fitting.problem.NONFINITE_RESIDUAL`) penalises them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..hbm.damper import (
    CubicStiffness,
    FrictionDamping,
    Nonlinearity,
    StrandFriction,
    nonlinear_frequency_response,
)
from ..model import Damper
from .spec import NONLINEAR_KEYS, FitParameter, ParameterLayout, is_nonlinear_name

if TYPE_CHECKING:
    from ..recordings import SteppedSine
    from .problem import HarmonicBalance

__all__ = [
    "EvaluationCancelled",
    "harmonic_balance_channels",
    "default_nonlinear_free",
    "nonlinear_elements",
    "population_nonlinear_response",
]

FORCE = "force"


def nonlinear_elements(damper: Damper, values: Mapping[str, float], *,
                       strand_spread: Sequence[float] = (1.0,)) -> tuple[Nonlinearity, ...]:
    """The :mod:`sbcore.hbm.damper` elements of nonlinear parameter ``values``.

    Parameters
    ----------
    damper : Damper
        The model (its arm names).
    values : mapping str -> float
        Nonlinear parameter name -> value; unlisted ones are 0.
    strand_spread : sequence of float
        Slip-curvature thresholds of the strand friction's sliders relative to
        ``<arm>.strand_slip_curvature_per_m`` (:class:`~.problem.HarmonicBalance`).

    Returns
    -------
    tuple
        Per arm, in order: :class:`CubicStiffness` when ``cubic_k3_N_per_m3 != 0``,
        :class:`FrictionDamping` when ``friction_slip_force_N > 0``,
        :class:`StrandFriction` when ``strand_slip_fraction > 0``.

    Raises
    ------
    InputError
        An unknown name, a negative slip force or curvature, a slip fraction outside 0..1.
    """
    for name in values:
        if not is_nonlinear_name(damper, name):
            raise InputError(f"{name!r} is not a nonlinear parameter of this model "
                             f"(per arm: {', '.join(NONLINEAR_KEYS)})")
    out: list[Nonlinearity] = []
    for a in damper.arms:
        def get(key: str, arm: str = a.name) -> float:
            return float(values.get(f"{arm}.{key}", 0.0))

        k3, fs = get("cubic_k3_N_per_m3"), get("friction_slip_force_N")
        alpha, kappa = get("strand_slip_fraction"), get("strand_slip_curvature_per_m")
        if fs < 0 or kappa < 0 or not 0 <= alpha <= 1:
            raise InputError(f"arm {a.name!r}: slip force and curvature must be >= 0 and the "
                             "slip fraction in 0..1")
        if k3 != 0:
            out.append(CubicStiffness(a.name, k3))
        if fs > 0:
            out.append(FrictionDamping(a.name, fs))
        if alpha > 0:
            spread = tuple(float(f) for f in strand_spread)
            out.append(StrandFriction(a.name, alpha, kappa if spread == (1.0,)
                                      else tuple(kappa * f for f in spread)))
    return tuple(out)


def default_nonlinear_free(damper: Damper) -> list[FitParameter]:
    """The paper's nonlinear parameters of every arm with default bounds.

    ``<arm>.cubic_k3_N_per_m3`` (beta) within +/- ``k_tip / (0.75 (1 mm)^2)``, the cubic
    coefficient that doubles the arm's cantilever tip stiffness ``k_tip = 3 EI / L^3`` at
    1 mm deflection, and ``<arm>.friction_slip_force_N`` (gamma) within 0..1 N.
    """
    out = []
    for a in damper.arms:
        k_tip = 3 * a.cable.bending_stiffness_Nm2 / a.cable.length_m**3
        b = k_tip / (0.75 * 1e-6)
        out.append(FitParameter(f"{a.name}.cubic_k3_N_per_m3", -b, b, value=0.0))
        out.append(FitParameter(f"{a.name}.friction_slip_force_N", 0.0, 1.0, value=0.0))
    return out


class EvaluationCancelled(Exception):
    """A population evaluation stopped early because its job was cancelled (the solver
    catches it and keeps the best parameters so far)."""


def harmonic_balance_channels(
    layout: ParameterLayout,
    X: np.ndarray,
    recordings: Sequence[SteppedSine],
    rows: Sequence[np.ndarray | None],
    settings: HarmonicBalance,
    cancel: Callable[[], bool] | None = None,
) -> tuple[list[dict[str, np.ndarray]], np.ndarray]:
    """The harmonic-balance model of a population: the batch evaluation of a problem.

    Parameters
    ----------
    layout : ParameterLayout
    X : numpy.ndarray
        (P, k) physical parameter vectors of ``layout``.
    recordings : sequence of SteppedSine
    rows : sequence of ndarray or None
        Per recording, the steps to solve (in sweep order); ``None``: the recording is
        not used (nothing is solved).
    settings : HarmonicBalance
    cancel : callable, optional
        Polled before each member's sweep (0.05-0.5 s each); true raises
        :class:`EvaluationCancelled`, so a cancelled job ends within one sweep.

    Returns
    -------
    channels : list of dict
        Per recording, channel -> (P, n); NaN at steps not solved or not converged.
    nonconverged : numpy.ndarray
        (P,) non-converged steps of each member.
    """
    X = np.atleast_2d(np.asarray(X, dtype=float))
    bad = np.zeros(X.shape[0], dtype=int)
    out = []
    shared: list[Damper] | None = None
    for r, rec in enumerate(recordings):
        if shared is None or layout.has_per_recording:
            pop = _dampers(layout, X, r)
            if not layout.has_per_recording:
                shared = pop
        else:
            pop = shared
        els = [nonlinear_elements(layout.damper, layout.nonlinear_values(x, r),
                                  strand_spread=settings.strand_spread) for x in X]
        rr = rows[r] if r < len(rows) else None
        if rr is None:
            rr = np.zeros(0, dtype=int)  # no channel uses a step of this recording
        ch, nonconverged, _ = population_nonlinear_response(
            pop, els, rec, rr, harmonics=settings.harmonics, tol=settings.tol,
            max_iter=settings.max_iter, samples=settings.samples, cancel=cancel)
        bad += nonconverged
        out.append(ch)
    return out, bad


def _dampers(layout: ParameterLayout, X: np.ndarray, recording: int) -> list[Damper]:
    """The members' dampers; members with equal damper parameters share one object."""
    cache: dict[tuple[tuple[str, float], ...], Damper] = {}
    out = []
    for x in X:
        values = layout.linear_values(x, recording)
        key = tuple(sorted(values.items()))
        if key not in cache:
            cache[key] = layout.damper_for(x, recording)
        out.append(cache[key])
    return out


def population_nonlinear_response(
    dampers: Sequence[Damper],
    elements: Sequence[tuple[Nonlinearity, ...]],
    rec: SteppedSine,
    rows: np.ndarray | None = None,
    *,
    harmonics: int = 1,
    tol: float = 1e-8,
    max_iter: int = 30,
    samples: int | None = None,
    cancel: Callable[[], bool] | None = None,
) -> tuple[dict[str, np.ndarray], np.ndarray, int]:
    """Responses of P dampers, each with its own nonlinear elements, to one recording.

    Every member is solved at the recording's measured base acceleration, in its sweep
    order, by :func:`sbcore.hbm.damper.nonlinear_frequency_response`; members without
    nonlinear elements go through the linear engine in one call, and members sharing a
    damper object and elements share one sweep.

    Parameters
    ----------
    dampers : sequence of Damper (P,)
    elements : sequence of tuple (P,)
        Nonlinear elements of :mod:`sbcore.hbm.damper` of each member.
    rec : SteppedSine
    rows : ndarray of int, optional
        Steps to compute (default all); the others are NaN.
    harmonics, tol, max_iter, samples
        Harmonic-balance settings.
    cancel : callable, optional
        Polled before each member's sweep; true raises :class:`EvaluationCancelled`.

    Returns
    -------
    channels : dict
        Channel name (sensor or ``"force"``) -> (P, n) complex response per unit base
        acceleration; NaN at steps not computed or not converged (never silently used).
    nonconverged : ndarray (P,)
        Steps of each member whose Newton iteration did not converge.
    sweeps : int
        Nonlinear sweeps solved.
    """
    from ..response import population_response

    n = rec.frequency_hz.size
    P = len(dampers)
    names = list(dampers[0].sensor_names) + [FORCE]
    ch = {k: np.full((P, n), np.nan, dtype=complex) for k in names}
    bad = np.zeros(P, dtype=int)
    idx = np.arange(n) if rows is None else np.asarray(rows, dtype=int)
    if idx.size == 0:
        return ch, bad, 0
    f = np.asarray(rec.frequency_hz, dtype=float)[idx]
    a0 = np.asarray(rec.base_acc_amp_m_s2, dtype=float)[idx]
    linear = [p for p in range(P) if not elements[p] and not dampers[p].nonlinear]
    solved_linearly = set(linear)
    if linear:
        resp = population_response([dampers[p] for p in linear], f)
        for j, p in enumerate(linear):
            for k, v in resp.acceleration.items():
                ch[k][p, idx] = v[j]
            ch[FORCE][p, idx] = resp.force[j]
    cache: dict[tuple[int, tuple[Nonlinearity, ...]], tuple[dict[str, np.ndarray], int]] = {}
    for p in range(P):
        if p in solved_linearly:
            continue
        key = (id(dampers[p]), tuple(elements[p]))
        if key not in cache:
            if cancel is not None and cancel():
                raise EvaluationCancelled
            res = nonlinear_frequency_response(
                dampers[p], f, a0, tuple(elements[p]), harmonics=harmonics, tol=tol,
                max_iter=max_iter, samples=samples)
            ok = np.asarray(res.converged, dtype=bool)
            got = {k: np.where(ok, v, np.nan) for k, v in res.acceleration.items()}
            got[FORCE] = np.where(ok, res.force, np.nan)
            cache[key] = (got, int(np.count_nonzero(~ok)))
        got, nbad = cache[key]
        for k in names:
            ch[k][p, idx] = got[k]
        bad[p] += nbad
    return ch, bad, len(cache)
