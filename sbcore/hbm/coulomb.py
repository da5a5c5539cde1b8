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
H of lambda and x_hat (which the Galerkin projection does not see), so the answer depends on
it only through the truncation and converges to the exact answer as H grows (NLvib's beam at
0.2 N, peak vs exact time integration: +12.6 % at H = 7, +3.3 % at 13, +1.7 % at 25, +0.6 %
at 37; at 1.0 N within 0.1 % from H = 7 for eps over three decades).  The default
(:func:`default_penalties`) is the stiffness of the structure at the contact coordinate with
all other DOFs held, w K w / |w|^2.
"""

from __future__ import annotations

import numpy as np

from .system import System

__all__ = ["default_penalties"]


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
