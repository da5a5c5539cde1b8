"""Implicit time integration to the periodic steady state (the harmonic balance's reference).

Fixed-step Newmark average acceleration (trapezoidal rule, gamma = 1/2, beta = 1/4: second
order, unconditionally stable, no numerical damping) for

    M q'' + C q' + K q + f_nl(q, q') = Re(F e^{i Omega t}),

with ``steps`` equal steps per excitation period.  Every step solves its implicit equation by
Newton's method:

* **Jenkins / Iwan sliders** by the exact return mapping (elastic predictor
  f* = f_n + k (x_{n+1} - x_n), slip corrector f = clip(f*, -F_s, F_s)) with the consistent
  tangent (k while sticking, 0 while slipping).  Without smooth nonlinear elements the step
  equation is piecewise linear, so Newton (a semi-smooth Newton on the stick/slip pattern)
  ends exactly when the pattern it assumed is the pattern it finds.  The step map of each
  pattern (an affine map of (q, q', q'') with the load) is precomputed once and cached: a
  steady-state cycle revisits the same few patterns every period.
* **cubic springs** and **regularised Coulomb friction** f = F_s tanh(x'/v_eps) by full Newton
  with their analytic tangents (dx'/dq = 2/h for the trapezoidal rule).

**Hysteretic damping** D has no exact time-domain form.  It is applied as the equivalent
viscous damping C_eq = D(Omega)/Omega at the excitation frequency, which is exact for the
fundamental of a linear system; harmonic k then sees k D(Omega) instead of D(k Omega).  A
harmonic-balance solution to be compared with this integrator on the *same* system must use
the same C_eq (see :func:`equivalent_viscous_system`).

Steady state: the system is integrated period by period; the fundamental of every DOF is
taken by a DFT over each period (the trapezoidal rule on the ``steps`` samples, exact for the
harmonics below ``steps/2`` of the sampled signal) and the run stops when its change between
consecutive periods, relative to its largest entry, stays below ``rtol_steady`` for
``settle_periods`` periods in a row.  A transient decaying by a factor rho per period then
leaves an error of about change * rho / (1 - rho).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .system import CoulombFriction, CubicSpring, Jenkins, System, direction_vector

__all__ = [
    "TimeHistory",
    "PeriodicState",
    "equivalent_viscous_system",
    "stuck_linear_response",
    "periodic_steady_state",
]


@dataclass(frozen=True)
class TimeHistory:
    """Samples of the last integrated period.

    Attributes
    ----------
    t : ndarray (N+1,)
        Times [s] from the start to the end of the period (both ends included).
    q, v : ndarray (N+1, n)
        Displacements [m] and velocities [m/s].
    jenkins_force : ndarray (N+1, m)
        Force [N] of every Jenkins element.
    jenkins_x : ndarray (N+1, m)
        Relative coordinate x = w @ q [m] of every Jenkins element.
    load : ndarray (N+1, n)
        External load Re(F e^{i Omega t}) [N].
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    jenkins_force: np.ndarray
    jenkins_x: np.ndarray
    load: np.ndarray


@dataclass(frozen=True)
class PeriodicState:
    """Result of :func:`periodic_steady_state`.

    Attributes
    ----------
    omega : float
        Excitation frequency [rad/s].
    steps : int
        Time steps per period.
    coefficients : ndarray (2H+1, n)
        Harmonic coefficients of the last period (ordering of :mod:`sbcore.hbm.aft`).
    periods : int
        Periods integrated.
    settled : bool
        The steady-state criterion was met within ``max_periods``.
    change : float
        Last relative change of the fundamental between consecutive periods.
    newton_iterations : int
        Newton iterations over the whole run (>= steps * periods).
    factorisations : int
        Step matrices built (one per distinct stick/slip pattern on the piecewise-linear
        path, one per Newton iteration otherwise).
    unresolved_steps : int
        Steps whose stick/slip pattern iteration cycled at a slip threshold and was ended by
        the return mapping (normally 0).
    history : TimeHistory or None
        The last period, if requested.
    """

    omega: float
    steps: int
    coefficients: np.ndarray
    periods: int
    settled: bool
    change: float
    newton_iterations: int
    factorisations: int
    unresolved_steps: int = 0
    history: TimeHistory | None = None

    def harmonic(self, k: int = 1) -> np.ndarray:
        """Complex amplitude (n,) of harmonic k (x = Re(X_k e^{i k Omega t}))."""
        return self.coefficients[2 * k - 1] - 1j * self.coefficients[2 * k]


def equivalent_viscous_system(system: System, omega: float) -> System:
    """``system`` with its hysteretic damping replaced by C + D(Omega)/Omega (D removed).

    Parameters
    ----------
    system : System
    omega : float
        Excitation frequency [rad/s], > 0.

    Returns
    -------
    System
        Same M, K, force and elements; viscous damping C + D(Omega)/Omega [N s/m].
    """
    if system.D is None:
        return system
    C = system.C + system.hysteretic(abs(float(omega))) / abs(float(omega))
    return System(system.M, system.K, C=C, D=None, force=system.force, elements=list(system.elements))


def stuck_linear_response(system: System, omega: float) -> np.ndarray:
    """Complex amplitude (n,) of the linear system with every Jenkins slider stuck.

    Cubic springs and Coulomb friction are left out.  The small-amplitude limit of a
    friction system, used as a cheap initial state for time integration.
    """
    K = system.K.copy()
    for e in system.elements:
        if isinstance(e, Jenkins):
            w = direction_vector(e, system.n)
            K += e.stiffness * np.outer(w, w)
    s = System(system.M, K, C=system.C, D=system.D, force=system.force)
    return s.linear_response(omega)


def _initial_state(initial, omega: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    if initial is None:
        return np.zeros(n), np.zeros(n)
    a = np.asarray(initial)
    if np.iscomplexobj(a) or a.ndim == 1:
        X = np.asarray(a, complex).reshape(n)  # x = Re(X e^{i Omega t}) at t = 0
        return X.real.copy(), (-omega * X.imag).copy()
    a = a.astype(float)
    Hs = (a.shape[0] - 1) // 2
    k = np.arange(1, Hs + 1)
    q0 = a[0] + a[1::2].sum(axis=0)
    v0 = omega * (k[:, None] * a[2::2]).sum(axis=0)
    return q0, v0


class _Integrator:
    """Newmark step machinery of one system at one frequency and step (internal)."""

    def __init__(self, system: System, omega: float, steps: int) -> None:
        n = system.n
        self.n = n
        self.h = h = 2 * np.pi / omega / steps
        self.a0, self.a1, self.a2 = 4.0 / h**2, 4.0 / h, 2.0 / h
        M, C, K = system.M, system.C, system.K
        self.M, self.C, self.K = M, C, K
        self.A = self.a0 * M + self.a2 * C + K
        # r(z) = -K q + (a1 M + C) v + M a, z = [q, v, a]
        self.B = np.hstack([-K, self.a1 * M + C, M])

        def pack(cls, fields, exact=None):
            els = [e for e in system.elements if isinstance(e, cls)]
            if exact is not None:
                els = [e for e in els if e.exact == exact]
            W = np.array([direction_vector(e, n) for e in els]).reshape(-1, n)
            return (W,) + tuple(np.array([getattr(e, f) for e in els], float) for f in fields)

        self.Wj, self.kj, self.sj = pack(Jenkins, ("stiffness", "slip_force"))
        self.Wc, self.k3 = pack(CubicSpring, ("k3",))
        self.Wf, self.ff, self.vf = pack(CoulombFriction, ("slip_force", "velocity_scale"), exact=False)
        self.Wx, self.sx = pack(CoulombFriction, ("slip_force",), exact=True)
        self.m = len(self.kj)
        self.mc = len(self.sx)
        self.smooth = len(self.k3) + len(self.ff) > 0
        if self.smooth and self.mc:
            raise ValueError("exact Coulomb friction in the time integration needs a piecewise-linear "
                             "system (no cubic springs or regularised friction); give the friction "
                             "a velocity_scale instead")
        self.Fr, self.Fi = system.force.real.copy(), system.force.imag.copy()
        self.cache: dict[bytes, tuple[np.ndarray, ...]] = {}
        self.factorisations = 0
        self.iterations = 0
        self.scale = max(float(np.max(np.abs(system.force))), 1e-300)
        self.jtan = self.Wj.T * self.kj  # (n, m)

    # -- piecewise-linear path (linear + Jenkins only) ------------------------------------
    def pattern(self, key: bytes, state: np.ndarray, cos: np.ndarray,
                sin: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Step map of a stick/slip ``state`` (0 stick, +-1 slip in that direction).

        ``state`` holds the Jenkins sliders, then the exact Coulomb contacts.  With
        Z = [q, v, a, f] (3n + m) the step is Y = Phi Z + G[j],
        Y = [q', v', a', f*, c] (f* the sliders' elastic predictor; c per Coulomb contact its
        stick force (multiplier of the constraint x'_{n+1} = 0) while stuck, its new relative
        velocity while slipping), exact while every element keeps ``state``.
        Returns (Phi, G) with G (steps, 3n + m + mc) the load and slip-force part at each phase.
        """
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        n, m, mc = self.n, self.m, self.mc
        sj_state, sc_state = state[:m], state[m:]
        stuck = sj_state == 0
        Wst = self.Wj[stuck]
        A = self.A + (Wst.T * self.kj[stuck]) @ Wst
        cst = np.nonzero(sc_state == 0)[0]
        ns = len(cst)
        Wc = self.Wx[cst]
        aug = np.zeros((n + ns, n + ns))
        aug[:n, :n] = A
        aug[:n, n:] = Wc.T
        aug[n:, :n] = self.a2 * Wc
        inv = np.linalg.inv(aug)
        nz = 3 * n + m
        rz = np.zeros((n + ns, nz))
        rz[:n, :3 * n] = self.B
        rz[:n, 3 * n:] = -(self.Wj.T * stuck)
        rz[n:, n:2 * n] = Wc  # a2 Wc d = Wc v
        const = np.zeros(n + ns)
        const[:n] = -(self.Wj.T @ (sj_state * self.sj)) - self.Wx.T @ (sc_state * self.sx)
        rc = np.zeros(n + ns)
        rc[:n] = self.Fr
        rs = np.zeros(n + ns)
        rs[:n] = -self.Fi
        solz, solc, sols, sol0 = inv @ rz, inv @ rc, inv @ rs, inv @ const
        eye = np.eye(n)
        V = np.vstack([eye, self.a2 * eye, self.a0 * eye, self.kj[:, None] * self.Wj])
        T = np.zeros((nz, nz))
        T[:n, :n] = eye
        T[n:2 * n, n:2 * n] = -eye
        T[2 * n:3 * n, n:2 * n] = -self.a1 * eye
        T[2 * n:3 * n, 2 * n:3 * n] = -eye
        T[3 * n:, 3 * n:] = np.eye(m)
        Phi = np.zeros((nz + mc, nz))
        Phi[:nz] = T + V @ solz[:n]
        G = np.zeros((len(cos), nz + mc))
        G[:, :nz] = np.outer(cos, V @ solc[:n]) + np.outer(sin, V @ sols[:n]) + V @ sol0[:n]
        if mc:
            # c: stick force while stuck, new relative velocity a2 w.d - w.v while slipping
            Cz = self.a2 * (self.Wx @ solz[:n])
            Cz[:, n:2 * n] -= self.Wx
            Cc, Cs, C0 = (self.a2 * (self.Wx @ x[:n]) for x in (solc, sols, sol0))
            Cz[cst], Cc[cst], Cs[cst], C0[cst] = solz[n:], solc[n:], sols[n:], sol0[n:]
            Phi[nz:] = Cz
            G[:, nz:] = np.outer(cos, Cc) + np.outer(sin, Cs) + C0
        self.cache[key] = (Phi, G)
        self.factorisations += 1
        return Phi, G

    # -- general path (smooth nonlinear elements, full Newton) -----------------------------
    def step_newton(self, z: np.ndarray, f: np.ndarray, c: float, s: float, d0: np.ndarray,
                    tol: float = 1e-12, max_iter: int = 30) -> tuple[np.ndarray, np.ndarray]:
        n = self.n
        q, v = z[:n], z[n:2 * n]
        r = self.B @ z + c * self.Fr - s * self.Fi
        d = d0.copy()
        for _ in range(max_iter):
            self.iterations += 1
            R = self.A @ d - r
            J = self.A.copy()
            fj = f
            if self.m:
                trial = f + self.kj * (self.Wj @ d)
                fj = np.clip(trial, -self.sj, self.sj)
                st = np.abs(trial) < self.sj
                R += self.Wj.T @ fj
                J += (self.jtan[:, st]) @ self.Wj[st]
            if len(self.k3):
                x = self.Wc @ (q + d)
                R += self.Wc.T @ (self.k3 * x**3)
                J += (self.Wc.T * (3 * self.k3 * x * x)) @ self.Wc
            if len(self.ff):
                vf = self.Wf @ (self.a2 * d - v)
                t = np.tanh(vf / self.vf)
                R += self.Wf.T @ (self.ff * t)
                J += (self.Wf.T * (self.a2 * self.ff * (1 - t * t) / self.vf)) @ self.Wf
            if np.max(np.abs(R)) <= tol * (self.scale + np.max(np.abs(r))):
                return d, fj
            self.factorisations += 1
            d = d - np.linalg.solve(J, R)
        raise RuntimeError("Newton did not converge in a time step")

    def advance(self, z: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Newmark update of z = [q, v, a] by the displacement increment d."""
        n = self.n
        q, v, a = z[:n], z[n:2 * n], z[2 * n:]
        a_new = self.a0 * d - self.a1 * v - a
        v_new = self.a2 * d - v
        return np.concatenate([q + d, v_new, a_new])



class _PiecewiseLinearPeriod:
    """One period of the linear + Jenkins system: semi-smooth Newton on the stick/slip pattern."""

    def __init__(self, it: _Integrator, cos: np.ndarray, sin: np.ndarray) -> None:
        self.it, self.cos, self.sin = it, cos, sin
        self.state = np.zeros(it.m + it.mc)
        self.key = self.state.tobytes()
        self.iterations = 0
        self.unresolved = 0

    def period(self, Z: np.ndarray, qs: np.ndarray, Zs: np.ndarray | None) -> np.ndarray:
        it = self.it
        n3, n, m = 3 * it.n, it.n, it.m
        nz = n3 + m
        lo, hi = -it.sj, it.sj
        sx = it.sx
        pattern = it.pattern
        cos, sin = self.cos, self.sin
        key, state = self.key, self.state
        Phi, G = pattern(key, state, cos, sin)
        limit = 2 * (m + it.mc) + 4
        iterations = 0
        for j in range(len(cos)):
            for _ in range(limit):
                iterations += 1
                Y = Phi @ Z
                Y += G[j]
                trial = Y[n3:nz]
                fc = np.minimum(np.maximum(trial, lo), hi)
                new = np.sign(trial - fc)
                if it.mc:
                    c, sc = Y[nz:], state[m:]
                    cn = np.where(sc == 0, np.where(np.abs(c) > sx, np.sign(c), 0.0),
                                  np.where(sc * c < 0, 0.0, sc))
                    new = np.concatenate([new, cn])
                nkey = new.tobytes()
                if nkey == key:
                    break
                key, state = nkey, new
                Phi, G = pattern(key, state, cos, sin)
            else:
                self.unresolved += 1  # cycling at a slip threshold: accept the return mapping
            Y[n3:nz] = fc
            Z = Y[:nz]
            qs[j] = Z[:n]
            if Zs is not None:
                Zs[j] = Z
        self.key, self.state = key, state
        self.iterations += iterations
        return Z


class _NewtonPeriod:
    """One period with smooth nonlinear elements: full Newton per step."""

    def __init__(self, it: _Integrator, cos: np.ndarray, sin: np.ndarray) -> None:
        self.it, self.cos, self.sin = it, cos, sin
        self.d = np.zeros(it.n)
        self.iterations = 0
        self.unresolved = 0

    def period(self, Z: np.ndarray, qs: np.ndarray, Zs: np.ndarray | None) -> np.ndarray:
        it = self.it
        n, n3 = it.n, 3 * it.n
        d = self.d
        before = it.iterations
        for j in range(len(self.cos)):
            z, f = Z[:n3], Z[n3:]
            d, f = it.step_newton(z, f, self.cos[j], self.sin[j], d)
            Z = np.concatenate([it.advance(z, d), f])
            qs[j] = Z[:n]
            if Zs is not None:
                Zs[j] = Z
        self.d = d
        self.iterations += it.iterations - before
        return Z


def periodic_steady_state(system: System, omega: float, *, steps: int = 256, harmonics: int = 5,
                          initial=None, rtol_steady: float = 1e-7, settle_periods: int = 2,
                          max_periods: int = 5000, min_periods: int = 3,
                          history: bool = False) -> PeriodicState:
    """Integrate to the periodic steady state by Newmark's average-acceleration rule.

    Parameters
    ----------
    system : System
        Hysteretic damping D is applied as C + D(Omega)/Omega (see the module notes).
        Coulomb friction with an automatic velocity scale is resolved at ``omega``.
    omega : float
        Excitation frequency Omega [rad/s], > 0.
    steps : int
        Time steps per period (h = 2 pi / (Omega steps)); the fundamental converges as
        steps^-2.
    harmonics : int
        Harmonics extracted from the last period (< steps / 2).
    initial : None, complex ndarray (n,) or real ndarray (2H'+1, n)
        Initial state: rest; the complex amplitudes X of x = Re(X e^{i Omega t}); or
        harmonic coefficients (e.g. a harmonic-balance solution).  Jenkins sliders start
        unstressed.
    rtol_steady : float
        Steady when the fundamental changes by less than this, relative to its largest
        entry, between consecutive periods ...
    settle_periods : int
        ... for this many periods in a row.
    max_periods, min_periods : int
        Limits on the number of periods.
    history : bool
        Also return the samples of the last period.

    Returns
    -------
    PeriodicState
    """
    omega = float(omega)
    if not omega > 0:
        raise ValueError("omega must be > 0")
    steps = int(steps)
    if harmonics < 1 or 2 * harmonics + 2 > steps:
        raise ValueError("need 1 <= harmonics and 2 harmonics + 2 <= steps")
    system = equivalent_viscous_system(system, omega)
    it = _Integrator(system, omega, steps)
    n, m = it.n, it.m
    q0, v0 = _initial_state(initial, omega, n)
    f = np.zeros(m)
    # consistent initial acceleration
    load0 = it.Fr - (it.K @ q0 + it.C @ v0)
    if len(it.k3):
        load0 -= it.Wc.T @ (it.k3 * (it.Wc @ q0) ** 3)
    if len(it.ff):
        load0 -= it.Wf.T @ (it.ff * np.tanh((it.Wf @ v0) / it.vf))
    z = np.concatenate([q0, v0, np.linalg.solve(it.M, load0)])
    tau = 2 * np.pi * np.arange(1, steps + 1) / steps  # end-of-step phases
    cos, sin = np.cos(tau), np.sin(tau)
    k = np.arange(1, harmonics + 1)
    Ec = np.cos(np.outer(tau, k)) * (2.0 / steps)
    Es = np.sin(np.outer(tau, k)) * (2.0 / steps)
    Z = np.concatenate([z, f])
    qs = np.empty((steps, n))
    Zs = np.empty((steps, 3 * n + m)) if history else None
    runner = _PiecewiseLinearPeriod(it, cos, sin) if not it.smooth else _NewtonPeriod(it, cos, sin)
    prev = None
    quiet, periods, change, settled = 0, 0, np.inf, False
    Z0 = Z.copy()
    while periods < max_periods:
        Z0 = Z.copy()
        Z = runner.period(Z, qs, Zs)
        periods += 1
        fund = (cos @ qs - 1j * (sin @ qs)) * (2.0 / steps)
        if prev is not None:
            change = float(np.max(np.abs(fund - prev)) / max(np.max(np.abs(fund)), 1e-300))
            quiet = quiet + 1 if change < rtol_steady else 0
            if quiet >= settle_periods and periods >= min_periods:
                settled = True
                break
        prev = fund
    coeffs = np.empty((2 * harmonics + 1, n))
    coeffs[0] = qs.mean(axis=0)
    coeffs[1::2] = Ec.T @ qs
    coeffs[2::2] = Es.T @ qs
    hist = None
    if history:
        T = 2 * np.pi / omega
        t = T * np.arange(steps + 1) / steps
        Zh = np.vstack([Z0, Zs])
        ph = np.concatenate([[0.0], tau])
        load = np.outer(np.cos(ph), it.Fr) - np.outer(np.sin(ph), it.Fi)
        fh = Zh[:, 3 * n:]
        hist = TimeHistory(t, Zh[:, :n], Zh[:, n:2 * n], fh, Zh[:, :n] @ it.Wj.T, load)
    return PeriodicState(omega, steps, coeffs, periods, settled, change, runner.iterations,
                         it.factorisations, runner.unresolved, hist)
