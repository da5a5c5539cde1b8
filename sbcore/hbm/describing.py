"""Closed-form describing functions: the exact single-harmonic (H = 1) nonlinear forces.

With one harmonic the coefficients of an element's coordinate are ``a = [a0, c, s]``
(ordering of :mod:`sbcore.hbm.aft`), x(tau) = a0 + c cos tau + s sin tau, whose complex first
harmonic is x1 = c - i s, of amplitude X = |x1|.  The Galerkin projection of an odd law on
(1, cos, sin) is

    f1 = nu(X) x1,      i.e.   F_c = Re(nu) c + Im(nu) s,   F_s = Re(nu) s - Im(nu) c,

the same convention as the linear part of the residual (nu = A + i B acts as the dynamic
stiffness A + i B).  The Jacobian follows from dX/dc = c / X, dX/ds = s / X:

    dF_c/dc = Re nu + (Re mu c + Im mu s) c,    dF_c/ds = Im nu + (Re mu c + Im mu s) s,
    dF_s/dc = -Im nu + (Re mu s - Im mu c) c,   dF_s/ds = Re nu + (Re mu s - Im mu c) s,

with mu = (d nu / dX) / X, which every law here keeps finite at X = 0.  These are the limits of
the AFT forces of :mod:`sbcore.hbm.aft` as the number of time samples grows (tested to 1e-6),
without the time march or its sampling error, and vectorised over the elements of a group.

* Jenkins (spring k, slider F_s, X_s = F_s / k): nu = k for X <= X_s; else, with
  beta = arccos(1 - 2 X_s / X), Re nu = (k / pi)(beta - sin(2 beta) / 2),
  Im nu = (4 F_s / (pi X))(1 - X_s / X).  Like the AFT march (which starts the slider at the
  mean), the force does not depend on the mean a0 and has no mean.
* cubic spring k3 x^3, exactly including the mean (only harmonics 0..3 occur):
  F_0 = k3 (a0^3 + 3/2 a0 X^2),  f1 = k3 (3 a0^2 + 3/4 X^2) x1.
* tanh-regularised Coulomb friction F_s tanh(x' / v_eps): nu = i (2 F_s / (pi X)) I(r),
  r = Omega X / v_eps, I(r) = int_0^pi tanh(r sin t) sin t dt (-> 2 as r -> inf, the classical
  i 4 F_s / (pi X); -> pi r / 2 as r -> 0, the viscous limit i Omega F_s / v_eps).  I(r) has no
  elementary closed form; it is evaluated by 64-point Gauss--Legendre quadrature on
  [0, t_c], t_c = arcsin(min(1, 25 / r)), beyond which tanh = 1 to 1e-21 (the tail
  contributes cos t_c exactly).  The integrand is analytic with its nearest poles at
  r sin t = +- i pi / 2, so the rule is accurate to round-off for every r; for r < 1e-3 the
  Taylor series is used where the quadrature would cancel.
"""

from __future__ import annotations

import numpy as np

from .aft import GroupForces

__all__ = [
    "first_harmonic_forces",
    "jenkins_describing",
    "cubic_describing",
    "tanh_friction_describing",
    "tanh_friction_integral",
]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(64)
_TANH_CUTOFF = 25.0  # tanh(25) = 1 - 4e-22
_SMALL_R = 1e-3


def _amplitude(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if a.shape[0] != 3:
        raise ValueError("closed-form describing functions need harmonics = 1 (3 coefficients)")
    c, s = a[1], a[2]
    return c, s, np.hypot(c, s)


def first_harmonic_forces(c: np.ndarray, s: np.ndarray, nu: np.ndarray, mu: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray]:
    """First-harmonic force coefficients and their derivatives from nu(X) and mu = nu'(X) / X.

    Parameters
    ----------
    c, s : ndarray (m,)
        Cosine and sine coefficients of the elements' coordinates (x1 = c - i s).
    nu, mu : complex ndarray (m,)
        Describing function nu(X) [N/m] and (d nu / dX) / X [N/m^3] at X = |x1|.

    Returns
    -------
    F : ndarray (2, m)
        (F_c, F_s).
    dF : ndarray (m, 2, 2)
        d(F_c, F_s) / d(c, s).
    """
    nr, ni, mr, mi = nu.real, nu.imag, mu.real, mu.imag
    F = np.stack([nr * c + ni * s, nr * s - ni * c])
    gc = mr * c + mi * s
    gs = mr * s - mi * c
    dF = np.empty((c.shape[0], 2, 2))
    dF[:, 0, 0] = nr + gc * c
    dF[:, 0, 1] = ni + gc * s
    dF[:, 1, 0] = -ni + gs * c
    dF[:, 1, 1] = nr + gs * s
    return F, dF


def jenkins_describing(X: np.ndarray, stiffness: np.ndarray, slip: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Jenkins describing function nu(X) [N/m] and mu = nu'(X) / X [N/m^3].

    Parameters
    ----------
    X : ndarray (m,)
        Amplitude of the coordinate [m], >= 0.
    stiffness, slip : ndarray (m,)
        Spring stiffness k [N/m] and slip force F_s [N].
    """
    X = np.asarray(X, float)
    k = np.asarray(stiffness, float)
    Fs = np.asarray(slip, float)
    Xs = Fs / k
    slipping = (X > Xs) | (Fs <= 0)
    Xp = np.where(X > 0, X, np.inf)  # X = 0 only matters when stuck, or for F_s = 0 (nu = 0)
    u = np.minimum(Xs / Xp, 1.0)
    q = np.sqrt(u * (1.0 - u))  # sin(beta) / 2
    beta = np.arccos(1.0 - 2.0 * u)
    re = k / np.pi * (beta - 2.0 * q * (1.0 - 2.0 * u))  # sin(2 beta) / 2 = 2 q (1 - 2u)
    im = 4.0 * Fs / (np.pi * Xp) * (1.0 - u)
    # d Re/dX = -(8 k X_s / (pi X^2)) q,  d Im/dX = (4 F_s / (pi X^2)) (2u - 1); mu = (..) / X
    c = 4.0 * Fs / (np.pi * Xp**3)
    nu = np.where(slipping, re + 1j * im, k)
    mu = np.where(slipping, c * (-2.0 * q + 1j * (2.0 * u - 1.0)), 0.0)
    return nu, mu


def cubic_describing(a: np.ndarray, k3: np.ndarray) -> GroupForces:
    """H = 1 forces of cubic springs f = k3 x^3 (exact, including the mean) from ``a`` (3, m)."""
    a0 = a[0]
    c, s, X = _amplitude(a)
    X2 = X * X
    nu = k3 * (3.0 * a0 * a0 + 0.75 * X2) + 0j
    mu = 1.5 * k3 + 0j
    F1, dF1 = first_harmonic_forces(c, s, nu, mu)
    m = a.shape[1]
    F = np.empty((3, m))
    F[0] = k3 * (a0**3 + 1.5 * a0 * X2)
    F[1:] = F1
    dF = np.empty((m, 3, 3))
    dF[:, 0, 0] = k3 * (3.0 * a0 * a0 + 1.5 * X2)
    dF[:, 0, 1] = 3.0 * k3 * a0 * c
    dF[:, 0, 2] = 3.0 * k3 * a0 * s
    dF[:, 1, 0] = 6.0 * k3 * a0 * c
    dF[:, 2, 0] = 6.0 * k3 * a0 * s
    dF[:, 1:, 1:] = dF1
    return GroupForces(F, dF, None, None)


def _jenkins_group(a: np.ndarray, stiffness: np.ndarray, slip: np.ndarray) -> GroupForces:
    c, s, X = _amplitude(a)
    nu, mu = jenkins_describing(X, stiffness, slip)
    F1, dF1 = first_harmonic_forces(c, s, nu, mu)
    m = a.shape[1]
    F = np.zeros((3, m))
    F[1:] = F1
    dF = np.zeros((m, 3, 3))
    dF[:, 1:, 1:] = dF1
    return GroupForces(F, dF, None, None)


def tanh_friction_integral(r: np.ndarray, moments: bool = False):
    """I(r) = int_0^pi tanh(r sin t) sin t dt and I'(r) (dimensionless), r >= 0, vectorised.

    With ``moments=True`` also the mean m0 and the cos 2t coefficient m2 of sech^2(r sin t)
    over a period (used for the velocity Jacobian).
    """
    r = np.asarray(r, float)
    big = r > _SMALL_R
    rb = np.where(big, r, 1.0)
    tc = np.arcsin(np.minimum(1.0, _TANH_CUTOFF / rb))
    t = 0.5 * tc[..., None] * (_GL_X + 1.0)  # (m, 64)
    w = 0.5 * tc[..., None] * _GL_W
    st = np.sin(t)
    th = np.tanh(rb[..., None] * st)
    sech2 = 1.0 - th * th
    I_q = 2.0 * (np.sum(w * th * st, axis=-1) + np.cos(tc))
    dI_q = 2.0 * np.sum(w * sech2 * st * st, axis=-1)
    r2 = r * r
    Ir = np.where(big, I_q, np.pi * r * (0.5 - r2 / 8.0 + r2 * r2 / 24.0))
    dI = np.where(big, dI_q, np.pi * (0.5 - 3.0 * r2 / 8.0 + 5.0 * r2 * r2 / 24.0))
    if not moments:
        return Ir, dI
    # sech^2(r sin t) = m0 + m2 cos 2t + ...: m0 = (2/pi) int_0^{pi/2}, m2 = (4/pi) int cos 2t
    m0_q = 2.0 / np.pi * np.sum(w * sech2, axis=-1)
    m2_q = 4.0 / np.pi * np.sum(w * sech2 * np.cos(2.0 * t), axis=-1)
    m0 = np.where(big, m0_q, 1.0 - r2 / 2.0)
    m2 = np.where(big, m2_q, r2 / 2.0)
    return Ir, dI, m0, m2


def tanh_friction_describing(X: np.ndarray, omega: float, slip: np.ndarray, v_eps: np.ndarray
                             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Regularised Coulomb describing function: nu [N/m], mu = nu'/X [N/m^3], d nu/d Omega.

    Parameters
    ----------
    X : ndarray (m,)
        Displacement amplitude [m].
    omega : float
        Excitation frequency Omega [rad/s].
    slip, v_eps : ndarray (m,)
        Slip force F_s [N] and regularisation velocity [m/s].
    """
    kap = omega / v_eps  # [1/m]
    r = kap * X
    Ir, dI = tanh_friction_integral(r)
    big = r > _SMALL_R
    rb = np.where(big, r, 1.0)
    r2 = r * r
    I_over_r = np.where(big, Ir / rb, np.pi * (0.5 - r2 / 8.0 + r2 * r2 / 24.0))
    # (r I' - I) / r^3, by its series where the difference cancels
    d3 = np.where(big, (rb * dI - Ir) / rb**3, np.pi * (-0.25 + r2 / 6.0))
    c0 = 2.0 * slip / np.pi
    nu = 1j * c0 * kap * I_over_r
    mu = 1j * c0 * kap**3 * d3
    dnu_dw = 1j * c0 * dI / v_eps
    return nu, mu, dnu_dw


def _friction_group(a: np.ndarray, omega: float, slip: np.ndarray, v_eps: np.ndarray) -> GroupForces:
    c, s, X = _amplitude(a)
    nu, mu, dnu = tanh_friction_describing(X, omega, slip, v_eps)
    F1, dF1 = first_harmonic_forces(c, s, nu, mu)
    m = a.shape[1]
    F = np.zeros((3, m))
    F[1:] = F1
    dF = np.zeros((m, 3, 3))
    dF[:, 1:, 1:] = dF1
    dW = np.zeros((3, m))
    dW[1] = dnu.real * c + dnu.imag * s
    dW[2] = dnu.real * s - dnu.imag * c
    # velocity Jacobian P diag(df/dv) E: df/dv = (F_s / v_eps) sech^2(r sin(tau + phi)),
    # x1 = X e^{i phi}; = m0 + m2 (cos 2phi cos 2tau - sin 2phi sin 2tau) + higher harmonics
    _, _, m0, m2 = tanh_friction_integral(omega / v_eps * X, moments=True)
    Xp = np.where(X > 0, X, 1.0)
    cos2 = np.where(X > 0, (c * c - s * s) / Xp**2, 0.0)
    sin2 = np.where(X > 0, -2.0 * c * s / Xp**2, 0.0)
    g = slip / v_eps
    dv = np.zeros((m, 3, 3))
    dv[:, 0, 0] = g * m0
    dv[:, 1, 1] = g * (m0 + 0.5 * m2 * cos2)
    dv[:, 2, 2] = g * (m0 - 0.5 * m2 * cos2)
    dv[:, 1, 2] = dv[:, 2, 1] = -0.5 * g * m2 * sin2
    return GroupForces(F, dF, dv, dW)


def describing_group_forces(kind: str, a: np.ndarray, omega: float, p1: np.ndarray,
                            p2: np.ndarray) -> GroupForces:
    """Closed-form H = 1 forces of an element group (``kind`` as in the residual's groups)."""
    if kind == "cubic":
        return cubic_describing(a, p1)
    if kind == "friction":
        return _friction_group(a, omega, p1, p2)
    if kind == "jenkins":
        return _jenkins_group(a, p1, p2)
    raise ValueError(f"unknown element kind {kind!r}")
