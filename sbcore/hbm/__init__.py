"""Harmonic balance for mechanical systems with point nonlinearities (``sbcore.hbm``).

For systems  M q'' + C q' + (K + i D) q + f_nl(q, q') = Re(F e^{i Omega t}):

>>> from sbcore import hbm
>>> system = hbm.System(M, K, C=None, D=None, force=F)          # doctest: +SKIP
>>> system.add(hbm.CubicSpring(k3, dof=0))                      # doctest: +SKIP
>>> branch = hbm.continuation(system, 0.5, 2.0, harmonics=7)    # doctest: +SKIP
>>> branch.amplitude(0, harmonic=1)                             # doctest: +SKIP

``harmonics=1`` is the describing-function method of the seed paper; more harmonics use
alternating frequency--time evaluation of the nonlinear forces.  Damper nonlinearities on the
FE model live in :mod:`sbcore.hbm.damper`.  See ``docs/hbm.md``.
"""

from __future__ import annotations

from .aft import FourierBasis, from_complex, to_complex
from .branch import Branch, Solution
from .continuation import collect, continuation, iter_continuation
from .residual import HarmonicProblem, regularised_system, resolve_system
from .solve import solve
from .stability import floquet_exponents, hill_stable
from .system import CoulombFriction, CubicSpring, Element, Jenkins, System

__all__ = [
    "System",
    "CubicSpring",
    "CoulombFriction",
    "Jenkins",
    "Element",
    "Solution",
    "Branch",
    "solve",
    "continuation",
    "iter_continuation",
    "collect",
    "HarmonicProblem",
    "resolve_system",
    "regularised_system",
    "FourierBasis",
    "to_complex",
    "from_complex",
    "floquet_exponents",
    "hill_stable",
]
