"""Equivalent linearisation of a nonlinear damper at frozen element amplitudes.

With one harmonic, every nonlinear element of :func:`sbcore.hbm.damper.damper_system`
acts on its coordinate ``x = w^T q`` as the complex stiffness ``nu(X)`` of its describing
function (:mod:`sbcore.hbm.describing`) at the amplitude ``X`` of ``x``.  With the
amplitudes *frozen* at every excitation step, the damper is linear at that step:

    (K - Omega^2 M + i D(Omega) + sum_e nu_e(X_e, Omega) w_e w_e^T) q1 = F,

a direct complex solve per step.  At the harmonic-balance solution the amplitudes were
taken from, this is that solution again (an H = 1 harmonic-balance solution is a fixed
point of its own linearisation; tested to the Newton tolerance).  Near it — when a small
linear change of the model (a sensor's mass, a clamp spring, another damping law) moves
the amplitudes a little — it is the first-order model a screening fit needs: the
elements' parameters (stiffness, slip force, cubic coefficient) still enter through
``nu``, only the amplitudes stay fixed.

The describing functions, for an element of amplitude X:

* :class:`~sbcore.hbm.system.Jenkins` (spring k, slider F_s): :func:`~sbcore.hbm.describing.jenkins_describing`;
* :class:`~sbcore.hbm.system.CubicSpring` ``k3 x^3`` (no mean): ``nu = 3/4 k3 X^2``;
* :class:`~sbcore.hbm.system.CoulombFriction`: the regularised ``tanh`` law by
  :func:`~sbcore.hbm.describing.tanh_friction_describing` (exact at H = 1); the exact law
  by its pure-slip describing function ``i 4 F_s / (pi X)`` — an approximation, because
  the harmonic balance's dynamic Lagrangian (:mod:`sbcore.hbm.coulomb`) also sticks.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..model import Damper
from .aft import to_complex
from .damper import damper_system, nonlinear_frequency_response
from .describing import jenkins_describing, tanh_friction_describing
from .system import CoulombFriction, CubicSpring, Element, Jenkins, System, direction_vector

__all__ = ["FrozenResponse", "element_amplitudes", "element_describing", "frozen_response"]


@dataclass(frozen=True, eq=False)
class FrozenResponse:
    """Response of a damper linearised at frozen element amplitudes (per unit base
    acceleration, fundamental harmonic).

    Attributes
    ----------
    frequency_hz : ndarray (n,)
    acceleration : dict name -> complex ndarray (n,)
        Absolute sensor acceleration / base acceleration.
    force : complex ndarray (n,)
        Clamp force / base acceleration [N per m/s^2].
    """

    frequency_hz: np.ndarray
    acceleration: dict[str, np.ndarray]
    force: np.ndarray


def element_describing(element: Element, amplitude: np.ndarray, omega_rad_s: np.ndarray
                       ) -> np.ndarray:
    """Describing function nu [N/m] of ``element`` at amplitudes ``amplitude`` (n,) of its
    coordinate and frequencies ``omega_rad_s`` (n,)."""
    X = np.asarray(amplitude, dtype=float)
    if isinstance(element, Jenkins):
        nu, _ = jenkins_describing(X, np.full(X.shape, element.stiffness),
                                   np.full(X.shape, element.slip_force))
        return nu
    if isinstance(element, CubicSpring):
        return 0.75 * element.k3 * X * X + 0j
    if isinstance(element, CoulombFriction):
        Xp = np.where(X > 0, X, np.inf)
        if element.velocity_scale is None:
            return 1j * 4.0 * element.slip_force / (np.pi * Xp)
        # elementwise in X and Omega (only Omega / v_eps enters): one call for every step
        nu, _, _ = tanh_friction_describing(X, np.asarray(omega_rad_s, float),  # type: ignore[arg-type]
                                            np.full(X.shape, element.slip_force),
                                            np.full(X.shape, element.velocity_scale))
        return nu
    raise TypeError(f"unknown element {element!r}")


def _describing_all(elements: Sequence[Element], X: np.ndarray, w: np.ndarray) -> np.ndarray:
    """nu (n, m) of every element at amplitudes X (n, m); the Jenkins ones in one call."""
    nu = np.empty(X.shape, dtype=complex)
    jk = [k for k, e in enumerate(elements) if isinstance(e, Jenkins)]
    if jk:
        k_s = np.array([elements[k].stiffness for k in jk])  # type: ignore[union-attr]
        f_s = np.array([elements[k].slip_force for k in jk])  # type: ignore[union-attr]
        Xj = X[:, jk]
        shape = Xj.shape
        v, _ = jenkins_describing(Xj.ravel(), np.broadcast_to(k_s, shape).ravel(),
                                  np.broadcast_to(f_s, shape).ravel())
        nu[:, jk] = v.reshape(shape)
    for k, e in enumerate(elements):
        if not isinstance(e, Jenkins):
            nu[:, k] = element_describing(e, X[:, k], w)
    return nu


#: structures whose scatter pattern / uncoupled parts are remembered (a fit solves the
#: same structure with other values thousands of times)
_CACHE_SIZE = 64
_SCATTER: dict[tuple, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
_BLOCKS: dict[tuple, list[np.ndarray]] = {}


def _remember(cache: dict, key: tuple, value):  # type: ignore[no-untyped-def]
    if len(cache) >= _CACHE_SIZE:
        cache.clear()
    cache[key] = value
    return value


def _scatter(system: System) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where every element's ``nu w w^T`` lands in the (n x n) matrix: row, column,
    element of each entry and its coefficient (each ``w`` has at most two entries).

    It depends on the elements' DOFs and gains only: remembered per structure."""
    key = (system.n, tuple((e.dof, e.dof2, e.gains) for e in system.elements))
    got = _SCATTER.get(key)
    if got is None:
        got = _remember(_SCATTER, key, _scatter_of(system))
    return got


def _scatter_of(system: System) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    rows, cols, owner, coef = [], [], [], []
    for k, e in enumerate(system.elements):
        w = direction_vector(e, system.n)
        nz = np.flatnonzero(w)
        for i in nz:
            for j in nz:
                rows.append(i)
                cols.append(j)
                owner.append(k)
                coef.append(w[i] * w[j])
    out = (np.array(rows, dtype=int), np.array(cols, dtype=int),
           np.array(owner, dtype=int), np.array(coef))
    for a in out:
        a.setflags(write=False)  # remembered and shared
    return out


def _blocks(system: System, cable_K: Sequence[np.ndarray], rows: np.ndarray,
            cols: np.ndarray) -> list[np.ndarray]:
    """The DOFs of each uncoupled part (the arms of a rigid clamp are solved apart)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    pattern = (system.M != 0) | (system.K != 0)
    for Kc in cable_K:
        pattern |= Kc != 0
    pattern[rows, cols] = True
    key = (pattern.shape, np.packbits(pattern).tobytes())
    got = _BLOCKS.get(key)
    if got is None:
        count, label = connected_components(coo_matrix(pattern), directed=False)
        got = _remember(_BLOCKS, key, [np.flatnonzero(label == k) for k in range(count)])
    return got


def element_amplitudes(system: System, coefficients: np.ndarray) -> np.ndarray:
    """Amplitudes (n, m) of the first harmonic of every element's coordinate from
    harmonic-balance coefficients (n, 2H+1, dofs) (:func:`nonlinear_frequency_response`
    with ``keep_coefficients=True``)."""
    q1 = to_complex(np.moveaxis(np.asarray(coefficients, float), 1, 0))[1]  # (n, dofs)
    if not system.elements:
        return np.zeros((q1.shape[0], 0))
    W = np.stack([direction_vector(e, system.n) for e in system.elements], axis=1)
    return np.abs(q1 @ W)


def amplitudes_of(damper: Damper, freqs_hz: np.ndarray, base_acc_amp_m_s2: np.ndarray, *,
                  harmonics: int = 1, samples: int | None = None, tol: float = 1e-8,
                  max_iter: int = 30) -> tuple[np.ndarray, np.ndarray]:
    """The harmonic-balance sweep of ``damper`` (its own nonlinear elements) and the
    amplitudes (n, m) of its elements' coordinates; NaN rows where Newton did not
    converge.  Returns (amplitudes, converged)."""
    res = nonlinear_frequency_response(damper, freqs_hz, base_acc_amp_m_s2, (),
                                       harmonics=harmonics, samples=samples, tol=tol,
                                       max_iter=max_iter, keep_coefficients=True)
    system, _ = damper_system(damper)
    assert res.coefficients is not None
    X = element_amplitudes(system, res.coefficients)
    X[~np.asarray(res.converged, bool)] = np.nan
    return X, np.asarray(res.converged, bool)


def frozen_response(damper: Damper, freqs_hz: np.ndarray, amplitudes: np.ndarray
                    ) -> FrozenResponse:
    """The response of ``damper`` (with its nonlinear elements) linearised at the element
    amplitudes ``amplitudes`` (n, m) [m, rad]: one complex solve per step.

    Raises
    ------
    ValueError
        ``amplitudes`` has another number of columns than the damper has elements.
    """
    f = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    system, asm = damper_system(damper)
    X = np.asarray(amplitudes, dtype=float).reshape(f.size, -1)
    m = len(system.elements)
    if X.shape[1] != m:
        raise ValueError(f"{X.shape[1]} frozen amplitudes for {m} nonlinear elements")
    w = 2 * np.pi * f
    rows, cols, owner, coef = _scatter(system)
    nu = _describing_all(system.elements, X, w) if m else np.zeros((f.size, 0), complex)
    etas = [np.asarray(a.cable.damping.loss_factor(np.maximum(w, 1e-12)), dtype=float)
            for a in damper.arms]
    ok = np.all(np.isfinite(X), axis=1) if m else np.ones(f.size, bool)
    q = np.full((f.size, system.n), np.nan, dtype=complex)
    if np.any(ok):
        wk, nuk = w[ok], nu[ok]
        local = np.full(system.n, -1)
        for b in _blocks(system, asm.cable_K, rows, cols):
            ix = np.ix_(b, b)
            # K - w^2 M + i sum(eta K_cable), built in place: the same numbers as the
            # complex expression, without its complex temporaries
            Zr = system.K[ix][None] - wk[:, None, None] ** 2 * system.M[ix][None]
            Z = np.empty(Zr.shape, dtype=complex)
            Z.real = Zr
            Z.imag = 0.0
            for eta, Kc in zip(etas, asm.cable_K, strict=True):
                Kb = Kc[ix]
                if Kb.any():
                    Z.imag += eta[ok][:, None, None] * Kb[None]
            local[b] = np.arange(b.size)
            mine = local[rows] >= 0
            if mine.any():
                np.add.at(Z, (slice(None), local[rows[mine]], local[cols[mine]]),
                          nuk[:, owner[mine]] * coef[mine][None])
            local[b] = -1
            load = np.broadcast_to(asm.load[b].astype(complex), (wk.size, b.size))
            q[np.ix_(ok, b)] = np.linalg.solve(Z, load[..., None])[..., 0]
    # small products without BLAS (a threaded BLAS costs milliseconds per call on a
    # loaded machine here)
    acc = {name: 1.0 - w**2 * np.einsum("ij,j->i", q, row)
           for name, row in asm.sensor_rows.items()}
    force = asm.rigid_mass_kg + asm.clamp_mass_kg + w**2 * np.einsum("ij,j->i", q, asm.load)
    return FrozenResponse(f, acc, force)


def population_frozen_response(dampers: Sequence[Damper], freqs_hz: np.ndarray,
                               amplitudes: np.ndarray) -> list[FrozenResponse]:
    """:func:`frozen_response` of several dampers (members sharing one damper object are
    solved once)."""
    done: dict[int, FrozenResponse] = {}
    out = []
    for d in dampers:
        if id(d) not in done:
            done[id(d)] = frozen_response(d, freqs_hz, amplitudes)
        out.append(done[id(d)])
    return out
