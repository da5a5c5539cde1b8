"""Harmonic-balance model evaluator: fitting nonlinear damper coefficients.

:class:`HarmonicBalanceEvaluator` is a :class:`~sbcore.fitting.objective.ModelEvaluator`
(and a layout evaluator) that computes each population member's response by
:func:`sbcore.hbm.damper.nonlinear_frequency_response`, one sweep per member and
recording, at the recording's *measured* base acceleration (cam or shaker) and in its
sweep order (each step starts from the previous step's solution).

Nonlinear parameters (per arm, :data:`sbcore.fitting.spec.NONLINEAR_KEYS`):

``<arm>.cubic_k3_N_m3``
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
Newton did not converge are returned as NaN, which the objective penalises, and are
counted in :attr:`HarmonicBalanceEvaluator.last_nonconverged`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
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

__all__ = [
    "HarmonicBalanceEvaluator",
    "default_nonlinear_free",
    "nonlinear_elements",
    "population_nonlinear_response",
    "EvaluationCancelled",
]

FORCE = "force"


def nonlinear_elements(damper: Damper, values: Mapping[str, float]) -> tuple[Nonlinearity, ...]:
    """The :mod:`sbcore.hbm.damper` elements of nonlinear parameter ``values``.

    Parameters
    ----------
    damper : Damper
        The model (its arm names).
    values : mapping str -> float
        Nonlinear parameter name -> value; unlisted ones are 0.

    Returns
    -------
    tuple
        Per arm, in order: :class:`CubicStiffness` when ``cubic_k3_N_m3 != 0``,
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

        k3, fs = get("cubic_k3_N_m3"), get("friction_slip_force_N")
        alpha, kappa = get("strand_slip_fraction"), get("strand_slip_curvature_per_m")
        if fs < 0 or kappa < 0 or not 0 <= alpha <= 1:
            raise InputError(f"arm {a.name!r}: slip force and curvature must be >= 0 and the "
                             "slip fraction in 0..1")
        if k3 != 0:
            out.append(CubicStiffness(a.name, k3))
        if fs > 0:
            out.append(FrictionDamping(a.name, fs))
        if alpha > 0:
            out.append(StrandFriction(a.name, alpha, kappa))
    return tuple(out)


def default_nonlinear_free(damper: Damper) -> list[FitParameter]:
    """The paper's nonlinear parameters of every arm with default bounds.

    ``<arm>.cubic_k3_N_m3`` (beta) within +/- ``k_tip / (0.75 (1 mm)^2)``, the cubic
    coefficient that doubles the arm's cantilever tip stiffness ``k_tip = 3 EI / L^3`` at
    1 mm deflection, and ``<arm>.friction_slip_force_N`` (gamma) within 0..1 N.
    """
    out = []
    for a in damper.arms:
        k_tip = 3 * a.cable.bending_stiffness_Nm2 / a.cable.length_m**3
        b = k_tip / (0.75 * 1e-6)
        out.append(FitParameter(f"{a.name}.cubic_k3_N_m3", -b, b, value=0.0))
        out.append(FitParameter(f"{a.name}.friction_slip_force_N", 0.0, 1.0, value=0.0))
    return out


class EvaluationCancelled(Exception):
    """A population evaluation stopped early because its job was cancelled (the fitter
    catches it and keeps the best parameters so far)."""


@dataclass(frozen=True)
class HarmonicBalanceEvaluator:
    """Damper response by harmonic balance, with nonlinear coefficients as parameters.

    Parameters
    ----------
    harmonics : int
        Harmonics of the balance; 1 (default) is the describing function of the paper.
    tol : float
        Newton tolerance on the relative residual ``||R|| / ||F||``.
    max_iter : int
        Newton iterations per step.
    nonlinear : mapping str -> float
        Nonlinear parameter values used when called through the plain
        :class:`~sbcore.fitting.objective.ModelEvaluator` protocol (dampers only) and as
        defaults under :meth:`evaluate_layout`.
    samples : int or None
        AFT time samples per period (engine default: 64 for H = 1); fewer make strand
        friction (a time march) faster at a small loss of accuracy.
    name : str
        Reported as the fit's model kind.
    """

    harmonics: int = 1
    tol: float = 1e-8
    max_iter: int = 30
    nonlinear: Mapping[str, float] = field(default_factory=dict)
    samples: int | None = None
    name: str = "harmonic_balance"
    _stats: dict[str, object] = field(default_factory=dict, repr=False, compare=False)
    #: polled before each member's sweep; true raises :class:`EvaluationCancelled`
    cancel: Callable[[], bool] | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if int(self.harmonics) < 1:
            raise InputError("harmonics must be >= 1")

    # -- bookkeeping ---------------------------------------------------------------
    @property
    def last_nonconverged(self) -> np.ndarray:
        """(P,) number of non-converged steps of each member in the last evaluation."""
        return np.asarray(self._stats.get("nonconverged", np.zeros(0, int)))

    @property
    def sweeps(self) -> int:
        """Nonlinear sweeps solved so far (one per member, recording and evaluation)."""
        return int(self._stats.get("sweeps", 0))  # type: ignore[call-overload]

    # -- evaluation ----------------------------------------------------------------
    def _solve(
        self,
        dampers: Sequence[Damper],
        elements: Sequence[tuple[Nonlinearity, ...]],
        rec: SteppedSine,
        rows: np.ndarray | None,
        bad: np.ndarray,
    ) -> dict[str, np.ndarray]:
        ch, nonconverged, sweeps = population_nonlinear_response(
            dampers, elements, rec, rows, harmonics=self.harmonics, tol=self.tol,
            max_iter=self.max_iter, samples=self.samples, cancel=self.cancel)
        self._stats["sweeps"] = self.sweeps + sweeps
        bad += nonconverged
        return ch

    def __call__(
        self, dampers: Sequence[Sequence[Damper]], recordings: Sequence[SteppedSine]
    ) -> list[dict[str, np.ndarray]]:
        """Per recording, channel -> (P, n), with the nonlinear values of ``nonlinear``."""
        out = []
        P = len(dampers[0]) if dampers else 0
        bad = np.zeros(P, dtype=int)
        for pop, rec in zip(dampers, recordings, strict=True):
            els = [nonlinear_elements(d, self.nonlinear) for d in pop]
            out.append(self._solve(pop, els, rec, None, bad))
        self._stats["nonconverged"] = bad
        return out

    def evaluate_layout(
        self,
        layout: ParameterLayout,
        X: np.ndarray,
        recordings: Sequence[SteppedSine],
        rows: Sequence[np.ndarray | None] = (),
    ) -> list[dict[str, np.ndarray]]:
        """Per recording, channel -> (P, n) for physical parameter vectors ``X`` (P, k).

        Steps outside ``rows`` (per recording; ``None`` or missing: all) and steps that
        did not converge are NaN.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        P = X.shape[0]
        bad = np.zeros(P, dtype=int)
        out = []
        shared: list[Damper] | None = None
        for r, rec in enumerate(recordings):
            if shared is None or layout.has_per_recording:
                pop = _dampers(layout, X, r)
                if not layout.has_per_recording:
                    shared = pop
            else:
                pop = shared
            els = []
            for x in X:
                values = dict(self.nonlinear)
                values.update(layout.nonlinear_values(x, r))
                els.append(nonlinear_elements(layout.damper, values))
            rr = rows[r] if r < len(rows) else None
            if rr is None and r < len(rows):
                rr = np.zeros(0, dtype=int)  # the objective uses no step of this recording
            out.append(self._solve(pop, els, rec, rr, bad))
        self._stats["nonconverged"] = bad
        return out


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
        Polled before each member's sweep (0.05-0.5 s each); true raises
        :class:`EvaluationCancelled`, so a cancelled job ends within one sweep.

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
