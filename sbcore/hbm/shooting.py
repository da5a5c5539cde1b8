"""Exact periodic response of a linear structure with one dry-friction contact (shooting).

For a linear structure M q'' + C q' + K q + w f = Re(F e^{i Omega t}) with a single exact
Coulomb contact on the coordinate x = w @ q (f = F_s sign(x') while slipping, |f| <= F_s
while stuck), both phases are linear:

* **slip** (sign s): the free structure under the constant force -w s F_s;
* **stick**: the structure constrained to x = x_s (q = N r + u x_s with N an orthonormal
  basis of w's complement and u = w / |w|^2), whose contact force f(t) is a linear function of
  the constrained state and the load.

Each phase is therefore integrated in closed form from the eigen-decomposition of its state
matrix (computed once per system), and the phase ends at an event found on the closed form:
the contact velocity returning to zero (slip -> stick when the force then needed to hold the
contact is within F_s, otherwise the slip reverses) or the holding force reaching +-F_s
(stick -> slip).  The periodic orbit is odd (x(t + T/2) = -x(t)) for a pure harmonic load, so
it is found by Newton's method on the half-period map, xi(t_0 + T/2) = -xi(t_0), at a section
t_0 placed in the middle of a phase; the Jacobian is propagated through the events exactly
(event-time sensitivities).  There is no harmonic truncation and no regularisation: the
orbit is the exact dry-friction steady state, and its Fourier coefficients are integrated in
closed form over every phase.  Stability comes with it: the orbit is stable when the
half-period map's Jacobian has spectral radius < 1.

This is how :func:`sbcore.hbm.continuation` and :func:`sbcore.hbm.solve` treat a system with
one exact :class:`~sbcore.hbm.system.CoulombFriction` and no other nonlinear element
(:func:`applicable`); anything else goes to the harmonic balance.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from .aft import from_complex
from .branch import Solution
from .system import CoulombFriction, System, direction_vector

__all__ = ["ContactModel", "Orbit", "METHODS", "applicable", "chosen_model", "contact_model", "periodic_orbit", "solve_orbit", "state_at",
           "orbit_harmonics", "iter_shooting_continuation"]

#: Samples per phase on which an event is first located (quadratic spacing: dense at the
#: phase's start, where a slip that began at zero velocity and acceleration is slowest).
_EVENT_SAMPLES = 96
_GRID = np.linspace(0.0, 1.0, _EVENT_SAMPLES + 1)[1:] ** 2
_STICK, _SLIP = 0, 1
#: Orbits through which the continuation's predictor extrapolates the section state.
_PREDICTOR_ORBITS = 3
#: A continuation step whose curve turns by more than this many times the target is redone
#: shorter.
_REJECT_TURN = 2.0
#: How far a new continuation point may leave the line through the two before it, relative
#: to the largest fundamental met so far.
_MAX_CHANGE = 0.04


@dataclass(frozen=True)
class _Mode:
    """Closed-form flow of one phase: xi(t) = Re(V e^{Lam tau} Vi) (xi_a - p(t_a)) + p(t)."""

    V: np.ndarray  # (d, d) complex eigenvectors
    Vi: np.ndarray  # (d, d) complex inverse
    lam: np.ndarray  # (d,) complex eigenvalues
    A: np.ndarray  # (d, d) real state matrix (with the fixed x_s row for stick)
    half: np.ndarray  # one eigenvalue of every complex-conjugate pair, and the real ones
    weight: np.ndarray  # 2 for a pair's representative, 1 for a real eigenvalue
    qV: np.ndarray  # (n, d) the displacements q of the eigenvectors


@dataclass(frozen=True)
class ContactModel:
    """Precomputed matrices of :mod:`sbcore.hbm.shooting` for one system (see :func:`contact_model`).

    Attributes
    ----------
    n : int
        Degrees of freedom.
    slip_force : float
        F_s [N].
    free, stuck : _Mode
        Closed-form flows of the slipping (state z = (q, q'), 2n) and the stuck structure
        (state xi = (r, r', x_s), 2n - 1).
    w, u, N : ndarray
        Contact direction, u = w / |w|^2, orthonormal basis (n, n-1) of w's complement.
    static_slip : ndarray (2n,)
        Static state under the friction force -w F_s (slip sign +1).
    force_row : ndarray (2n-1,)
        The holding force is f = Re(phi e^{i Omega t}) + force_row @ xi.
    """

    n: int
    slip_force: float
    free: _Mode
    stuck: _Mode
    w: np.ndarray
    u: np.ndarray
    N: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    F: np.ndarray
    static_slip: np.ndarray
    force_row: np.ndarray
    Mr: np.ndarray
    Cr: np.ndarray
    Kr: np.ndarray
    load_row: np.ndarray  # (n,) : phi = load_row @ F
    to_stick: np.ndarray  # (2n-1, 2n)
    to_slip: np.ndarray  # (2n, 2n-1)
    velocity_row: np.ndarray  # (2n,): x' = velocity_row @ z
    velocity_V: np.ndarray  # velocity_row @ free.V
    force_V: np.ndarray  # force_row @ stuck.V
    maps: dict = field(default_factory=dict, compare=False, repr=False)  # omega -> _Map

    def map(self, omega: float) -> _Map:
        """The half-period map at ``omega`` (the last few are kept: a continuation step
        revisits its neighbours' frequencies)."""
        key = float(omega)
        hm = self.maps.get(key)
        if hm is None:
            if len(self.maps) >= 8:
                self.maps.pop(next(iter(self.maps)))
            hm = self.maps[key] = _Map(self, key)
        return hm


def _model_or_none(system: System) -> ContactModel | None:
    """The contact model if the system is one this module solves exactly (see
    :func:`applicable`), else None."""
    if len(system.elements) != 1 or system.D is not None:
        return None
    e = system.elements[0]
    if not (isinstance(e, CoulombFriction) and e.exact):
        return None
    if not (np.all(np.isfinite(system.M)) and np.all(np.isfinite(system.K))
            and np.all(np.isfinite(system.C)) and np.all(np.isfinite(system.force))):
        return None
    try:
        return contact_model(system)
    except (np.linalg.LinAlgError, ValueError):
        return None


def applicable(system: System) -> bool:
    """Whether the system is one this module solves exactly: a single exact Coulomb contact,
    no other nonlinear element, viscous damping only, a pure harmonic load, and a structure
    that is statically determinate both slipping and stuck (K and N^T K N invertible)."""
    return _model_or_none(system) is not None


#: The ``method=`` choices of :func:`sbcore.hbm.solve` and :func:`sbcore.hbm.iter_continuation`.
METHODS = ("auto", "harmonic_balance", "shooting")


def chosen_model(system: System, method: str, *, default_options: bool) -> ContactModel | None:
    """The contact model when ``method`` chooses the shooting for ``system``, else None.

    ``"auto"`` chooses it for an :func:`applicable` system when the caller's options are the
    defaults (``default_options``: no initial guess, AFT samples, scale, full form or explicit
    contact harmonics asked for); ``"shooting"`` always, and raises ``ValueError`` for a system
    it cannot solve; ``"harmonic_balance"`` never.  The model is built once, here.
    """
    if method not in METHODS:
        raise ValueError(f"method must be 'auto', 'harmonic_balance' or 'shooting', got {method!r}")
    if method == "harmonic_balance" or (method == "auto" and not default_options):
        return None
    cm = _model_or_none(system)
    if cm is None and method == "shooting":
        raise ValueError("method='shooting' needs a single exact CoulombFriction in a linear, "
                         "viscously damped, statically determinate structure")
    return cm


def _mode(A: np.ndarray, to_q: np.ndarray) -> _Mode:
    lam, V = sla.eig(A)
    if not np.all(np.isfinite(lam)):
        raise ValueError("state matrix has non-finite eigenvalues")
    cond = np.linalg.cond(V)
    if not np.isfinite(cond) or cond > 1e12:
        raise ValueError("state matrix is not diagonalisable to working precision")
    # a real matrix: eigenvalues in conjugate pairs with conjugate eigenvectors, so a real
    # functional of the flow needs one of each pair (twice its real part)
    upper = np.nonzero(lam.imag > 0)[0]
    real = np.nonzero(lam.imag == 0)[0]
    lower = np.nonzero(lam.imag < 0)[0]
    if len(upper) != len(lower):
        raise ValueError("eigenvalues are not in conjugate pairs")
    half = np.r_[upper, real]
    weight = np.r_[np.full(len(upper), 2.0), np.ones(len(real))]
    return _Mode(V, np.linalg.inv(V), lam, A, half, weight, to_q @ V)


def contact_model(system: System) -> ContactModel:
    """Precompute the slip and stick flows of a system with one exact Coulomb contact."""
    e = system.elements[0]
    n = system.n
    M, C, K = system.M, system.C, system.K
    F = np.asarray(system.force, complex)
    w = direction_vector(e, n)
    u = w / (w @ w)
    # orthonormal complement of w
    Qf, _ = np.linalg.qr(np.column_stack([w, np.eye(n)]))
    N = Qf[:, 1:n]
    Mi = np.linalg.inv(M)
    Z, eye = np.zeros((n, n)), np.eye(n)
    free = _mode(np.block([[Z, eye], [-Mi @ K, -Mi @ C]]), np.eye(n, 2 * n))
    static_slip = np.r_[-np.linalg.solve(K, w) * e.slip_force, np.zeros(n)]
    Mr, Cr, Kr = N.T @ M @ N, N.T @ C @ N, N.T @ K @ N
    kx = N.T @ K @ u
    m = n - 1
    Mri = np.linalg.inv(Mr)
    Ar = np.zeros((2 * m + 1, 2 * m + 1))
    Ar[:m, m:2 * m] = np.eye(m)
    Ar[m:2 * m, :m] = -Mri @ Kr
    Ar[m:2 * m, m:2 * m] = -Mri @ Cr
    Ar[m:2 * m, 2 * m] = -Mri @ kx
    # the x_s row is zero: its eigenvalue 0 is the static deflection mode of x_s
    q_of_stuck = np.zeros((n, 2 * m + 1))
    q_of_stuck[:, :m], q_of_stuck[:, 2 * m] = N, u  # q = N r + u x_s
    stuck = _mode(Ar, q_of_stuck)
    uMN = u @ M @ N @ Mri
    force_row = np.r_[uMN @ Kr - u @ K @ N, uMN @ Cr - u @ C @ N, uMN @ kx - u @ K @ u]
    load_row = u - uMN @ N.T
    to_stick = np.zeros((2 * m + 1, 2 * n))
    to_stick[:m, :n] = N.T
    to_stick[m:2 * m, n:] = N.T
    to_stick[2 * m, :n] = w
    to_slip = np.zeros((2 * n, 2 * m + 1))
    to_slip[:n, :m] = N
    to_slip[:n, 2 * m] = u
    to_slip[n:, m:2 * m] = N
    velocity_row = np.r_[np.zeros(n), w]
    return ContactModel(n, float(e.slip_force), free, stuck, w, u, N, M, C, K, F, static_slip,
                        force_row, Mr, Cr, Kr, load_row, to_stick, to_slip,
                        velocity_row, velocity_row @ free.V, force_row @ stuck.V)


@dataclass(frozen=True)
class _Loads:
    """Particular solutions at one frequency: p(t) = Re(P e^{i Omega t}) + static part."""

    P_free: np.ndarray  # (2n,) complex
    P_stick: np.ndarray  # (2n-1,) complex (x_s row zero)
    phi: complex  # holding force's load part: Re(phi e^{i Omega t})


def _loads(cm: ContactModel, omega: float) -> _Loads:
    w = float(omega)
    Q = np.linalg.solve(cm.K - w * w * cm.M + 1j * w * cm.C, cm.F)
    R = np.linalg.solve(cm.Kr - w * w * cm.Mr + 1j * w * cm.Cr, cm.N.T @ cm.F)
    m = cm.n - 1
    Ps = np.zeros(2 * m + 1, complex)
    Ps[:m], Ps[m:2 * m] = R, 1j * w * R
    return _Loads(np.r_[Q, 1j * w * Q], Ps, complex(cm.load_row @ cm.F))


@dataclass
class _Phase:
    """One phase of an orbit: mode, slip sign, start time and start state, duration."""

    mode: int
    sign: float
    t0: float
    xi0: np.ndarray
    duration: float


@dataclass(frozen=True)
class Orbit:
    """A periodic orbit over half a period from the section time ``t0`` (the other half is
    its negative).

    Attributes
    ----------
    omega : float
        Excitation frequency [rad/s].
    phases : tuple of _Phase
        Phases in time order.
    converged : bool
    residual : float
        Relative mismatch of the half-period map.
    iterations : int
    map_jacobian : ndarray
        Jacobian of the half-period map at the section.
    """

    omega: float
    phases: tuple
    converged: bool
    residual: float
    iterations: int
    map_jacobian: np.ndarray

    @property
    def spectral_radius(self) -> float:
        """Of the half-period map's Jacobian: its square is the monodromy's (the orbit is odd)."""
        J = self.map_jacobian
        return float(np.max(np.abs(np.linalg.eigvals(J)))) if J.size else 0.0

    @property
    def stable(self) -> bool:
        """Floquet multipliers within the unit circle (a fully stuck orbit's neutral offset
        mode, multiplier 1, counts as stable)."""
        return bool(self.spectral_radius <= 1.0 + 1e-9)

    @property
    def section(self) -> tuple[int, float, float, np.ndarray]:
        p = self.phases[0]
        return p.mode, p.sign, p.t0, p.xi0


def _flow(mode: _Mode, d: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Re(V e^{Lam tau} Vi d) for an array of tau: (len(tau), dim)."""
    c = mode.Vi @ d
    E = np.exp(np.outer(tau, mode.lam)) * c[None, :]
    return (E @ mode.V.T).real


def _phi(mode: _Mode, tau: float) -> np.ndarray:
    return ((mode.V * np.exp(mode.lam * tau)[None, :]) @ mode.Vi).real


class _Map:
    """The half-period map at one frequency, with its Jacobian."""

    def __init__(self, cm: ContactModel, omega: float) -> None:
        self.cm, self.L = cm, _loads(cm, omega)
        self.omega = float(omega)
        self.T2 = np.pi / self.omega
        self.Fs = cm.slip_force

    # particular parts and rates
    def p(self, mode: int, sign: float, t: np.ndarray | float) -> np.ndarray:
        if np.ndim(t) == 0:
            e0 = np.exp(1j * self.omega * float(t))
            if mode == _SLIP:
                return (e0 * self.L.P_free).real + sign * self.cm.static_slip
            return (e0 * self.L.P_stick).real
        e = np.exp(1j * self.omega * np.asarray(t, float))
        if mode == _SLIP:
            return (np.multiply.outer(e, self.L.P_free)).real + sign * self.cm.static_slip
        return (np.multiply.outer(e, self.L.P_stick)).real

    def pdot(self, mode: int, t: float) -> np.ndarray:
        e = 1j * self.omega * np.exp(1j * self.omega * t)
        return (e * (self.L.P_free if mode == _SLIP else self.L.P_stick)).real

    def rate(self, mode: int, sign: float, t: float, xi: np.ndarray) -> np.ndarray:
        m = self.cm.free if mode == _SLIP else self.cm.stuck
        return m.A @ (xi - self.p(mode, sign, t)) + self.pdot(mode, t)

    def holding_force(self, t: np.ndarray | float, xi: np.ndarray) -> np.ndarray:
        t = np.asarray(t, float)
        return (self.L.phi * np.exp(1j * self.omega * t)).real + xi @ self.cm.force_row

    def contact_velocity(self, z: np.ndarray) -> np.ndarray:
        return z[..., self.cm.n:] @ self.cm.w

    # events
    def _event_function_derivs(self, mode: int, sign: float, t: float, xi: np.ndarray,
                               xidot: np.ndarray) -> tuple[np.ndarray, float]:
        """(dh/dxi, dh/dt along the flow) of the event function at its zero."""
        cm = self.cm
        if mode == _SLIP:
            g = sign * cm.velocity_row
            return g, float(g @ xidot)
        f = float(self.holding_force(t, xi))
        sg = np.sign(f) or 1.0
        g = -sg * cm.force_row
        ht = -sg * float((1j * self.omega * self.L.phi * np.exp(1j * self.omega * t)).real)
        return g, float(g @ xidot + ht)

    def _event_scalar(self, mode: int, md: _Mode, c: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, complex]:
        """The phase's event quantity (slip: contact velocity; stick: holding force) as
        Re(sum_k a_k e^{lam_k s}) + Re(b e^{i Omega t}): (a, lam, b), one eigenvalue per
        conjugate pair (its weight 2 folded into a); ``c`` are the phase's modal amplitudes."""
        cm, L = self.cm, self.L
        k = md.half
        if mode == _SLIP:
            return cm.velocity_V[k] * c[k] * md.weight, md.lam[k], complex(cm.velocity_row @ L.P_free)
        return (cm.force_V[k] * c[k] * md.weight, md.lam[k],
                complex(cm.force_row @ L.P_stick + L.phi))

    def _phase_end(self, mode: int, sign: float, t0: float, c: np.ndarray, t_stop: float
                   ) -> float | None:
        """Time at which the phase started at t0 with modal amplitudes ``c`` (of its
        homogeneous part, Vi (xi0 - p(t0))) ends, or None if it lasts to t_stop.

        The event function (> 0 while the phase lasts: s x' in slip, F_s - |f| in stick) is
        sampled on a grid dense at the phase's start, and its first zero is refined by a
        safeguarded Newton iteration on its closed form (a scalar sum of exponentials)."""
        md = self.cm.free if mode == _SLIP else self.cm.stuck
        span = t_stop - t0
        if span <= 0:
            return None
        a, lam, b = self._event_scalar(mode, md, c)
        w = self.omega
        slip = mode == _SLIP

        # the stiff modes die out within a fraction of the phase: their exponentials are taken
        # only where |a_k| e^{Re lam_k s} can still matter (1e-16 of the largest term)
        mag = np.abs(a)
        live = np.log(np.maximum(mag, 1e-300) / (1e-16 * max(float(mag.max()), 1e-300)))
        reach = np.where(live > 0, live / np.maximum(-lam.real, 1e-300), 0.0)  # [s]

        def h_of(s: np.ndarray) -> np.ndarray:
            if len(s) > 1:
                mask = s[:, None] <= reach[None, :]
                X = np.zeros(mask.shape, complex)
                X[mask] = np.exp((s[:, None] * lam[None, :])[mask])
            else:
                X = np.exp(np.outer(s, lam))
            q = (X @ a).real + (b * np.exp(1j * w * (t0 + s))).real
            return sign * q if slip else self.Fs - np.abs(q)

        s = _GRID * span
        h = h_of(s)
        # rounding at the phase's own start event must not end it
        neg = np.nonzero(h <= -1e-10 * float(np.max(np.abs(h))))[0]
        if not len(neg):
            return None
        j = int(neg[0])
        lo, hi = (0.0 if j == 0 else float(s[j - 1])), float(s[j])
        if j == 0:
            # the function may start at zero (the phase's own start event): a point just inside
            lo = hi * 1e-6
            flo = float(h_of(np.array([lo]))[0])
            if flo <= 0:
                return t0 + lo
        else:
            flo = float(h[j - 1])
        fhi = float(h[j])
        x = lo - flo * (hi - lo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
        for _ in range(40):
            if not lo < x < hi:
                x = 0.5 * (lo + hi)
            e = np.exp(lam * x) * a
            eb = b * np.exp(1j * w * (t0 + x))
            q = float(e.sum().real + eb.real)
            dq = float((lam * e).sum().real + (1j * w * eb).real)
            if slip:
                fx, dfx = sign * q, sign * dq
            else:
                fx, dfx = self.Fs - abs(q), -(1.0 if q >= 0 else -1.0) * dq
            if fx > 0:
                lo = x
            else:
                hi = x
            xn = x - fx / dfx if dfx != 0 else 0.5 * (lo + hi)
            if abs(xn - x) <= 1e-13 * span or hi - lo <= 1e-13 * span:
                x = min(max(xn, lo), hi)
                break
            x = xn
        return t0 + x

    def next_mode(self, mode: int, sign: float, t: float, xi: np.ndarray
                  ) -> tuple[int, float, np.ndarray]:
        """The phase that follows an event of (mode, sign) at (t, xi): (mode, sign, state)."""
        cm = self.cm
        if mode == _SLIP:
            y = cm.to_stick @ xi
            f = float(self.holding_force(t, y))
            if abs(f) <= self.Fs:
                return _STICK, 0.0, y
            return _SLIP, float(np.sign(f)), xi  # the slip reverses without sticking
        f = float(self.holding_force(t, xi))
        return _SLIP, float(np.sign(f)) or 1.0, cm.to_slip @ xi

    def run(self, mode: int, sign: float, t0: float, xi0: np.ndarray, *, jacobian: bool = True,
            max_events: int = 64
            ) -> tuple[np.ndarray, np.ndarray | None, list[_Phase], int, float]:
        """Propagate from (t0, xi0) in (mode, sign) to t0 + T/2.

        Returns (state at t0 + T/2 in the final mode's coordinates, its Jacobian with respect
        to xi0, phases, final mode, final slip sign)."""
        t_stop = t0 + self.T2
        t, xi = t0, np.asarray(xi0, float)
        J = np.eye(len(xi)) if jacobian else None
        dt = np.zeros(len(xi)) if jacobian else None  # dt_start / dxi0
        phases: list[_Phase] = []
        for _ in range(max_events + 1):
            md = self.cm.free if mode == _SLIP else self.cm.stuck
            c = md.Vi @ (xi - self.p(mode, sign, t))  # modal amplitudes of the homogeneous part
            te = self._phase_end(mode, sign, t, c, t_stop)
            end = t_stop if te is None else te
            tau = end - t
            xe = (md.V @ (np.exp(md.lam * tau) * c)).real + self.p(mode, sign, end)
            phases.append(_Phase(mode, sign, t, xi.copy(), tau))
            if jacobian:
                Phi = _phi(md, tau)
                rate0 = self.rate(mode, sign, t, xi)
                Jin = Phi @ (J - np.outer(rate0, dt))  # d xi(end) / d xi0 at fixed end time
            if te is None:
                if jacobian:
                    J = Jin
                return xe, J, phases, mode, sign
            # event: its time's sensitivity, then the next phase's coordinates
            if jacobian:
                rate1 = self.rate(mode, sign, end, xe)
                g, hdot = self._event_function_derivs(mode, sign, end, xe, rate1)
                dte = -(g @ Jin) / hdot if abs(hdot) > 1e-300 else np.zeros(len(xi0))
                Jend = Jin + np.outer(rate1, dte)
            nmode, nsign, nxi = self.next_mode(mode, sign, end, xe)
            if jacobian:
                if nmode != mode:
                    T = self.cm.to_stick if nmode == _STICK else self.cm.to_slip
                    J = T @ Jend
                else:
                    J = Jend
                dt = dte
            mode, sign, t, xi = nmode, nsign, end, nxi
        raise RuntimeError("too many stick-slip events in half a period")


def _state_weights(cm: ContactModel, omega: float, mode: int) -> np.ndarray:
    """Scale velocities by 1/Omega so that displacement and velocity entries compare."""
    n = cm.n
    if mode == _SLIP:
        return np.r_[np.ones(n), np.full(n, 1.0 / omega)]
    m = n - 1
    return np.r_[np.ones(m), np.full(m, 1.0 / omega), 1.0]


def periodic_orbit(cm: ContactModel, omega: float, mode: int, sign: float, t0: float,
                   xi0: np.ndarray, *, tol: float = 1e-10, max_iter: int = 30) -> Orbit:
    """Newton's method on the half-period map from the section (mode, sign, t0) and guess xi0.

    Convergence when the weighted mismatch |xi(t0 + T/2) + xi0| is below ``tol`` times the
    state's size (velocities weighted by 1/Omega).
    """
    hm = cm.map(omega)
    wts = _state_weights(cm, omega, mode)
    eye = np.eye(len(xi0))

    def evaluate(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[_Phase], float]:
        xe, Je, phases, endmode, _ = hm.run(mode, sign, t0, x)
        if endmode != mode:
            T = hm.cm.to_stick if mode == _STICK else hm.cm.to_slip
            xe, Je = T @ xe, T @ Je
        G = xe + x
        scale = max(float(np.linalg.norm(x * wts)), float(np.linalg.norm(xe * wts)), 1e-300)
        return G, Je, phases, float(np.linalg.norm(G * wts)) / scale

    xi = np.asarray(xi0, float).copy()
    G, Je, phases, r = evaluate(xi)
    for it in range(max_iter + 1):
        if r <= tol:
            return Orbit(float(omega), tuple(phases), True, r, it, Je)
        if it == max_iter:
            break
        try:
            dx = np.linalg.solve(Je + eye, -G)
        except np.linalg.LinAlgError:
            dx = np.linalg.lstsq(Je + eye, -G, rcond=None)[0]
        # damped step: the map is only piecewise smooth (events appear and vanish)
        step = 1.0
        for _ in range(6):
            xn = xi + step * dx
            Gn, Jn, pn, rn = evaluate(xn)
            if rn < r or step < 0.05:
                break
            step *= 0.5
        xi, G, Je, phases, r = xn, Gn, Jn, pn, rn
    return Orbit(float(omega), tuple(phases), False, r, max_iter, Je)


def _segment_integrals(lam: np.ndarray, t0: float, tau: float, k: np.ndarray, omega: float
                       ) -> np.ndarray:
    """int_0^tau e^{lam s} e^{-i k Omega (t0 + s)} ds for every (k, lam): (len(k), len(lam))."""
    mu = lam[None, :] - 1j * k[:, None] * omega
    small = np.abs(mu * tau) < 1e-8
    out = np.where(small, tau, (np.exp(mu * tau) - 1.0) / np.where(small, 1.0, mu))
    return out * np.exp(-1j * k * omega * t0)[:, None]


def orbit_harmonics(cm: ContactModel, orbit: Orbit, harmonics: int) -> np.ndarray:
    """Real coefficients (2H+1, n) [a0, c1, s1, ...] of q over the orbit, integrated in closed
    form over every phase (the even harmonics and the mean of an odd orbit vanish)."""
    H = int(harmonics)
    w = orbit.omega
    hm = cm.map(w)
    n = cm.n
    k = np.arange(1, H + 1, 2, dtype=float)  # odd harmonics only
    Qk = np.zeros((len(k), n), complex)
    for ph in orbit.phases:
        slip = ph.mode == _SLIP
        md = cm.free if slip else cm.stuck
        d = ph.xi0 - hm.p(ph.mode, ph.sign, ph.t0)
        ints = _segment_integrals(md.lam, ph.t0, ph.duration, k, w)  # (H, d)
        Qk += (ints * (md.Vi @ d)[None, :]) @ md.qV.T
        # particular part: Re(P e^{i w t}) (+ the static deflection while slipping)
        Pq = hm.L.P_free[:n] if slip else cm.to_slip[:n] @ hm.L.P_stick
        ta, tb = ph.t0, ph.t0 + ph.duration
        ea, eb = np.exp(-1j * k * w * ta), np.exp(-1j * k * w * tb)
        ipa, ipb = np.exp(1j * w * ta) * ea, np.exp(1j * w * tb) * eb
        with np.errstate(divide="ignore", invalid="ignore"):
            ip = np.where(k == 1, ph.duration, (ipb - ipa) / (1j * (1 - k) * w))
        im = (np.exp(-1j * w * tb) * eb - np.exp(-1j * w * ta) * ea) / (-1j * (1 + k) * w)
        Qk += 0.5 * (np.outer(ip, Pq) + np.outer(im, np.conj(Pq)))
        if slip:
            Qk += ph.sign * np.outer((eb - ea) / (-1j * k * w), cm.static_slip[:n])
    Qk *= 2.0 * w / np.pi  # 4 / T: an odd orbit's full period gives twice the half
    full = np.zeros((H + 1, n), complex)
    full[1::2] = Qk
    return from_complex(full)


def _stuck_guess(cm: ContactModel, omega: float) -> tuple[int, float, float, np.ndarray, bool]:
    """Section and state of the fully stuck orbit; True if it is admissible everywhere."""
    hm = cm.map(omega)
    ts = np.linspace(0.0, 2 * hm.T2, 257)[:-1]
    y = hm.p(_STICK, 0.0, ts)  # x_s = 0: the stuck contact sits at its static position
    f = hm.holding_force(ts, y)
    j = int(np.argmin(np.abs(f)))
    ok = bool(np.max(np.abs(f)) <= cm.slip_force)
    return _STICK, 0.0, float(ts[j]), y[j], ok


def _state_in(hm: _Map, ph: _Phase, s: float) -> np.ndarray:
    """The state ``s`` [s] after the start of phase ``ph``."""
    md = hm.cm.free if ph.mode == _SLIP else hm.cm.stuck
    d = ph.xi0 - hm.p(ph.mode, ph.sign, ph.t0)
    return _flow(md, d, np.array([s]))[0] + hm.p(ph.mode, ph.sign, ph.t0 + s)


def _section_from(hm: _Map, orbit: Orbit) -> tuple[int, float, float, np.ndarray]:
    """A section in the middle of the orbit's longest phase (far from its events)."""
    ph = max(orbit.phases, key=lambda p: p.duration)
    tm = 0.5 * ph.duration
    return ph.mode, ph.sign, ph.t0 + tm, _state_in(hm, ph, tm)


def state_at(cm: ContactModel, orbit: Orbit, t: float) -> tuple[int, float, np.ndarray]:
    """(mode, slip sign, state) of the orbit at time ``t`` [s] (any t: the orbit is periodic
    and odd, x(t + T/2) = -x(t))."""
    hm = cm.map(orbit.omega)
    start = orbit.phases[0].t0
    tau = (t - start) % (2 * hm.T2)
    flip = tau >= hm.T2
    if flip:
        tau -= hm.T2
    ph = orbit.phases[-1]
    for p in orbit.phases:
        if tau < (p.t0 - start) + p.duration:
            ph = p
            break
    xi = _state_in(hm, ph, start + tau - ph.t0)
    return (ph.mode, -ph.sign, -xi) if flip else (ph.mode, ph.sign, xi)


def solve_orbit(cm: ContactModel, omega: float, guess: Orbit | None = None,
                *before: Orbit, tol: float = 1e-10) -> Orbit:
    """The periodic orbit at ``omega``.

    From a neighbouring orbit ``guess`` if given (the section in the middle of its longest
    phase, at the same phase of the load), extrapolated by the polynomial through the earlier
    orbits ``before`` (most recent first) that are in the same phase there; else from the
    stuck linear response relaxed by half-period maps.
    """
    hm = cm.map(omega)
    if guess is not None:
        mode, sign, tg, xi0 = _section_from(cm.map(guess.omega), guess)
        theta = tg * guess.omega  # the section's phase of the load
        # polynomial extrapolation through the earlier orbits in the same phase there
        ws, xs = [guess.omega], [xi0]
        for b in before:
            mb, sb, xb = state_at(cm, b, theta / b.omega)
            if mb != mode or sb != sign or any(b.omega == v for v in ws):
                break
            ws.append(b.omega)
            xs.append(xb)
        if len(ws) > 1:
            pred = np.zeros_like(xi0)
            for i, (wi, xi) in enumerate(zip(ws, xs, strict=True)):
                li = np.prod([(omega - wj) / (wi - wj) for j, wj in enumerate(ws) if j != i])
                pred += li * xi
            xi0 = pred
        res = periodic_orbit(cm, omega, mode, sign, theta / omega, xi0, tol=tol)
        if res.converged and _consistent(hm, res):
            return res
    mode, sign, t0, xi0, ok = _stuck_guess(cm, omega)
    res = periodic_orbit(cm, omega, mode, sign, t0, xi0, tol=tol)
    if res.converged and _consistent(hm, res):
        return _recentre(cm, res, tol)
    # relax towards the attractor by half-period maps (the transient decays; the mirror image
    # -x(t + T/2) of a trajectory is one too), then Newton from a section mid-phase
    for _ in range(4):
        for _ in range(30):
            xe, _, _, mode, sign = hm.run(mode, sign, t0, xi0, jacobian=False)
            xi0, sign = -xe, -sign
        res = periodic_orbit(cm, omega, mode, sign, t0, xi0, tol=tol)
        if res.converged and _consistent(hm, res):
            return _recentre(cm, res, tol)
    return res


def _recentre(cm: ContactModel, orbit: Orbit, tol: float) -> Orbit:
    hm = cm.map(orbit.omega)
    mode, sign, t0, xi0 = _section_from(hm, orbit)
    res = periodic_orbit(cm, orbit.omega, mode, sign, t0, xi0, tol=tol)
    return res if res.converged and _consistent(hm, res) else orbit


def _consistent(hm: _Map, orbit: Orbit) -> bool:
    """The section's mode agrees with the law there (stuck: |f| <= F_s; slipping: moving
    in the slip direction), so the orbit is a solution of the set-valued law."""
    p = orbit.phases[0]
    if p.mode == _STICK:
        return bool(abs(float(hm.holding_force(p.t0, p.xi0))) <= hm.Fs * (1 + 1e-9))
    return bool(p.sign * float(hm.contact_velocity(p.xi0)) >= 0.0)


def iter_shooting_continuation(system: System, omega_start: float, omega_end: float,
                               harmonics: int, *, step: float = 0.02, max_step: float = 0.25,
                               min_step: float = 1e-3, max_points: int = 2000,
                               max_turn_deg: float = 8.0, stability: bool = True,
                               tol: float = 1e-8, model: ContactModel | None = None
                               ) -> Iterator[Solution]:
    """Forced response from omega_start to omega_end by exact shooting (see the module notes).

    The frequency is stepped with a predictor of the section state extrapolated through the
    last orbits; the step (along the curve of the fundamentals, scaled by the largest met so
    far, and the frequency, scaled by the sweep) adapts so that the curve turns by about
    ``max_turn_deg`` per step, and a step is redone shorter when the new point leaves the
    line through the two before it by more than ``_MAX_CHANGE`` of that scale.  ``model``:
    the system's :func:`contact_model` if already built.  Raises ``RuntimeError`` when an
    orbit cannot be found (the caller then falls back to the harmonic balance).
    """
    cm = contact_model(system) if model is None else model
    direction = 1.0 if omega_end >= omega_start else -1.0
    span = abs(omega_end - omega_start) or 1.0
    cos_max = np.cos(np.radians(_REJECT_TURN * max_turn_deg))
    xs = 0.0  # amplitude scale of the step control: the largest fundamental met so far

    def solution(orbit: Orbit) -> Solution:
        Q = orbit_harmonics(cm, orbit, harmonics)
        st = orbit.stable if stability else None
        return Solution(orbit.omega, Q, orbit.converged, orbit.residual, orbit.iterations, st)

    def raw(Q: np.ndarray, w: float) -> np.ndarray:
        # the fundamental of every DOF: the higher harmonics kink where a stick or slip phase
        # appears, which no step is short enough to smooth
        nonlocal xs
        xs = max(xs, float(np.max(np.abs(Q[1:3]))))
        return np.r_[Q[1:3].reshape(-1), w]

    def unit(d: np.ndarray) -> np.ndarray:
        """Scaled direction of a raw difference (with the current amplitude scale)."""
        v = np.r_[d[:-1] / (xs or 1.0), d[-1] / span]
        return v / max(float(np.linalg.norm(v)), 1e-300)

    orbit = solve_orbit(cm, omega_start, tol=tol)
    if not orbit.converged:
        raise RuntimeError(f"no periodic orbit found at {omega_start} rad/s")
    sol = solution(orbit)
    yield sol
    y = raw(sol.coefficients, omega_start)
    last_diff = None
    y_prev: np.ndarray | None = None
    history: list[Orbit] = []
    ds = step
    count = 1
    w = omega_start
    while count < max_points:
        # frequency step from the arc-length step along the last secant
        tan = None if last_diff is None else unit(last_diff)
        dw = direction * ds * span * (1.0 if tan is None else max(abs(tan[-1]), 0.05))
        w_new = w + dw
        last = direction * (w_new - omega_end) >= 0
        if last:
            w_new = omega_end
        new = solve_orbit(cm, w_new, orbit, *history, tol=tol)
        if not new.converged:
            if ds > min_step:
                ds *= 0.5
                continue
            raise RuntimeError(f"no periodic orbit found at {w_new} rad/s")
        s_new = solution(new)
        y_new = raw(s_new.coefficients, w_new)
        # the new point may leave the line through the last two by a fraction of the largest
        # response only: that bounds the error of interpolating between the points where a
        # resonance rises out of a small response (which looks straight to the turn control)
        if y_prev is not None and not last and ds > min_step:
            line = y[:-1] + (y[:-1] - y_prev[:-1]) * (w_new - w) / (w - y_prev[-1])
            off = float(np.linalg.norm(y_new[:-1] - line)) / max(xs * np.sqrt(len(y) - 1), 1e-300)
            if off > _MAX_CHANGE:
                ds *= 0.5
                continue
        if tan is not None and not last:
            tan = unit(last_diff)
            cos_t = float(np.clip(unit(y_new - y) @ tan, -1.0, 1.0))
            if cos_t < cos_max and ds > min_step:
                ds *= 0.5
                continue
            angle = float(np.degrees(np.arccos(cos_t)))
            ds = float(np.clip(ds * np.clip(max_turn_deg / max(angle, 1e-3), 0.5, 2.0), min_step, max_step))
        count += 1
        yield s_new
        if last:
            return
        last_diff = y_new - y
        y_prev = y
        history = [orbit, *history][:_PREDICTOR_ORBITS - 1]
        orbit, y, w = new, y_new, w_new
