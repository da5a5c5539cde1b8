"""Exact Coulomb friction in the harmonic balance: the dynamic Lagrangian (DLFT).

For a friction element on the coordinate x = w @ q with slip force F_s, the law is
set-valued: |lambda| <= F_s, and lambda = F_s sign(x') while x slips.  Following Nacivet,
Pierre, Thouverez & Jezequel (2003, J. Sound Vib. 265), the contact force is not a function
of x alone but is *predicted* from the rest of the equations and corrected where the
prediction violates the law:

* the prediction Lambda_u = B (b - L x - F_other) is the force (harmonics) that the linear
  part and the other nonlinear elements demand from the contact (B = pinv(W^T) projects
  onto the friction coordinates; Lambda_u is exact once the residual vanishes);
* in the time domain the dynamic Lagrangian lambda = lambda_u + eps (x - x_hat) is formed
  with an admissible contact displacement x_hat that obeys the law: it stays put while
  |lambda| <= F_s and moves so that |lambda| = F_s otherwise.  With y = x + lambda_u / eps
  this is exactly the play operator x_hat = play(y, F_s / eps) and lambda = eps (y - x_hat):
  a Jenkins element of stiffness eps driven by y, evaluated by the vectorised march of
  :func:`sbcore.hbm.aft.jenkins_forces` (closed form at H = 1), Jacobian included;
* the residual R = L x + F_other + P[lambda] - b then equals eps (X - X_hat) on the friction
  coordinates: at a solution the harmonics of x are those of an admissible x_hat and the
  force harmonics are those demanded by the structure.

eps is a numerical parameter, not a contact stiffness: it only couples the harmonics above
H_c of lambda and x_hat (which the Galerkin projection does not see), so the answer depends on
it only through the truncation.  The default (:func:`default_penalties`) is the stiffness of
the structure at the contact coordinate with all other DOFs held, w K w / |w|^2.

**Contact harmonics.**  The truncation is what makes a mostly sticking contact hard: NLvib's
beam at 0.2 N, peak of the tip fundamental against exact-Coulomb time integration, is +12.6 %
off with H = 7 harmonics, +3.3 % at 13, +1.7 % at 25, +0.6 % at 37 (erratically: the error
changes sign with H at fixed frequency), although the contact displacement's harmonics fall
as k^-3.  Condensed onto the contact DOFs (:mod:`sbcore.hbm.linear`), the Newton unknowns are
only the contact's harmonics, and the linear DOFs' receptance at any harmonic is one more
batched solve, so the contact can carry many more harmonics H_c than the H the caller wants:
by default (:func:`resolve_contact_harmonics`) H_c = :data:`CONVERGED_CONTACT_HARMONICS` = 127
for a condensed problem with exact friction, and the result reports the first H.  Above H only
the odd harmonics are unknowns when the system is odd-symmetric (:func:`odd_symmetric`; the
even ones of such a solution are zero -- a test checks the odd-only solution against the
all-harmonics one), which halves the unknowns (135 for H = 7).  Measured on the beam at
0.2 N, error of the tip fundamental in % of the response range against exact time
integration at 180...300 rad/s: H_c = 31 up to 2.1 %, 63 up to 0.9 %, 127 at most 0.35 %
(0.05 % at the peak), 255 at most 0.16 %.  The piecewise smooth residual has ever more
pieces as H_c grows, so a cold Newton start at H_c = 127 rarely converges:
:func:`sbcore.hbm.solve.refined_newton` climbs a ladder H, 2H+1, ... (a few iterations per
rung), and :func:`sbcore.hbm.iter_continuation` follows the path at
``PATH_CONTACT_HARMONICS`` = 15 contact harmonics (step control on the result's harmonics)
and refines every point at its frequency through one rung at 31.  The AFT samples at least
4 H_c points (512 at 127: +0.05 % against 2048; 256 gives +0.2 %).
Two other ideas were measured and dropped: sweeping eps (1e-3...100 x default) at H = 7/13
(+4...+33 %, erratic), and a tanh law with a velocity scale refined at fixed H (it converges
to a different H-truncated answer, not to the exact one).
"""

from __future__ import annotations

import numpy as np

from .system import CoulombFriction, CubicSpring, Jenkins, System

__all__ = ["default_penalties", "CONVERGED_CONTACT_HARMONICS", "resolve_contact_harmonics",
           "solver_rows", "odd_symmetric"]

#: Contact harmonics H_c at which the exact-Coulomb harmonic balance of NLvib's beam at 0.2 N
#: (mostly sticking) is within 0.5 % of the response range of exact time integration (see the
#: module notes).
CONVERGED_CONTACT_HARMONICS = 127


def resolve_contact_harmonics(system: System, harmonics: int, contact_harmonics: int | None, *,
                              condensed: bool = True) -> int:
    """H_c: the harmonics solved for, >= ``harmonics``.

    ``contact_harmonics=None`` (the default) is automatic: :data:`CONVERGED_CONTACT_HARMONICS`
    for a condensed problem with exact Coulomb friction (only the contact DOFs carry them, and
    the linear DOFs' receptance at every harmonic is one batched solve), ``harmonics``
    otherwise (no exact friction, or the full form, where every DOF would carry them).  An
    int asks for max(harmonics, contact_harmonics); ``contact_harmonics=0`` solves for
    ``harmonics`` only (the former behaviour: fast, but not converged for a mostly
    sticking contact).
    """
    H = int(harmonics)
    if contact_harmonics is None:
        exact = any(isinstance(e, CoulombFriction) and e.exact for e in system.elements)
        return max(H, CONVERGED_CONTACT_HARMONICS) if (exact and condensed) else H
    if int(contact_harmonics) != contact_harmonics or contact_harmonics < 0:
        raise ValueError(f"contact_harmonics must be a non-negative integer, got {contact_harmonics!r}")
    return max(H, int(contact_harmonics))


def odd_symmetric(system: System) -> bool:
    """Whether the equations are odd: every element force is an odd function of its coordinate
    (cubic springs, Coulomb friction, Jenkins elements) and the load is a pure fundamental, so
    the odd harmonics form an invariant subspace (the even ones of a solution started in it
    stay zero) and the refinement harmonics can be odd only."""
    return all(isinstance(e, (CubicSpring, CoulombFriction, Jenkins)) for e in system.elements)


def solver_rows(harmonics: int, solver_harmonics: int, *, odd_only: bool) -> np.ndarray:
    """Coefficient rows (ordering of :mod:`sbcore.hbm.aft`) that are unknowns: all of the
    first ``harmonics``, and the harmonics above them up to ``solver_harmonics`` (odd ones
    only with ``odd_only``)."""
    H, Hs = int(harmonics), int(solver_harmonics)
    extra = [k for k in range(H + 1, Hs + 1) if not odd_only or k % 2 == 1]
    rows = list(range(2 * H + 1)) + [r for k in extra for r in (2 * k - 1, 2 * k)]
    return np.array(rows, dtype=int)


def default_penalties(system: System, W: np.ndarray) -> np.ndarray:
    """Penalty eps_e [N/m] of every exact friction element: the structure's stiffness at its
    coordinate with all other DOFs held, ``w K w / |w|^2`` (positive for a positive-definite K).

    Parameters
    ----------
    system : System
    W : ndarray (m, n)
        Directions of the friction coordinates (x_e = W[e] @ q).

    Returns
    -------
    ndarray (m,)
    """
    diag = np.einsum("ei,ij,ej->e", W, system.K, W) / np.einsum("ei,ei->e", W, W)
    return np.where(diag > 0, diag, 1.0)
