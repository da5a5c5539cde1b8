"""Alternating frequency--time (AFT) evaluation of nonlinear forces.

Harmonic coefficients of a scalar periodic signal are stored in the real order
``a = [a0, c1, s1, c2, s2, ..., cH, sH]``:

    x(tau) = a0 + sum_k (c_k cos k tau + s_k sin k tau),   tau = Omega t,

so the complex amplitude of harmonic k (x = Re(X_k e^{i k tau})) is X_k = c_k - i s_k.
The nonlinear force is sampled at ``N`` equidistant instants, evaluated in the time domain and
projected back on the same ``2H + 1`` functions (a discrete Fourier transform written as
small dense matrices, which is faster than FFT calls for the few harmonics used here).
Derivatives of the force coefficients with respect to the coefficients of x are formed from
the analytic derivatives of the time-domain law (``P diag(df/dx) E``), so the Jacobian is exact
for the discretised problem.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

__all__ = [
    "FourierBasis",
    "default_time_samples",
    "GroupForces",
    "cubic_forces",
    "tanh_friction_forces",
    "jenkins_forces",
    "jenkins_play",
    "jenkins_jacobian",
    "jenkins_forces_sequential",
    "to_complex",
    "from_complex",
]


def default_time_samples(harmonics: int) -> int:
    """Default number of time samples per period: a power of two >= max(128, 16 H).

    The Jenkins sliders' force has kinks at the slip onsets, so its sampled Fourier
    coefficients converge only as 1/N^2 (two-arm damper benchmark, H = 5: 2.1e-3 relative to
    N = 4096 at N = 64, 4.5e-4 at 128, 1.2e-4 at 256, at +12 % / +40 % of the sweep time with
    the vectorised march); 128 is the compromise.
    """
    return int(2 ** np.ceil(np.log2(max(128, 16 * harmonics))))


@dataclass(frozen=True)
class FourierBasis:
    """Synthesis and analysis matrices for ``H`` harmonics and ``N`` samples per period.

    Attributes
    ----------
    E : ndarray (N, 2H+1)
        Synthesis: x(tau_j) = E @ a.
    Ed : ndarray (N, 2H+1)
        Derivative with respect to tau: dx/dtau (tau_j) = Ed @ a (velocity = Omega Ed @ a).
    P : ndarray (2H+1, N)
        Analysis (least squares = discrete Fourier transform): a = P @ x.
    nabla : ndarray (2H+1, 2H+1)
        d/dtau in coefficient space: Ed = E @ nabla.
    """

    harmonics: int
    samples: int
    E: np.ndarray
    Ed: np.ndarray
    P: np.ndarray
    nabla: np.ndarray
    rows: np.ndarray | None = None  # coefficient indices of the columns of E (None: 0..2H)

    @property
    def coefficient_rows(self) -> np.ndarray:
        """Coefficient index (0 = mean, 2k-1 / 2k = cos / sin of harmonic k) of every column."""
        return np.arange(self.E.shape[1]) if self.rows is None else self.rows

    @classmethod
    def create(cls, harmonics: int, samples: int | None = None) -> FourierBasis:
        H = int(harmonics)
        if H < 1:
            raise ValueError("harmonics must be >= 1")
        N = default_time_samples(H) if samples is None else int(samples)
        if N < 2 * H + 2:
            raise ValueError(f"need at least 2H + 2 = {2 * H + 2} time samples, got {N}")
        tau = 2.0 * np.pi * np.arange(N) / N
        k = np.arange(1, H + 1)
        E = np.ones((N, 2 * H + 1))
        E[:, 1::2] = np.cos(np.outer(tau, k))
        E[:, 2::2] = np.sin(np.outer(tau, k))
        P = E.T * (2.0 / N)
        P[0] *= 0.5
        nabla = np.zeros((2 * H + 1, 2 * H + 1))
        for kk in range(1, H + 1):
            c, s = 2 * kk - 1, 2 * kk
            nabla[c, s] = kk  # d/dtau (s sin k tau) = k s cos k tau
            nabla[s, c] = -kk  # d/dtau (c cos k tau) = -k c sin k tau
        return cls(H, N, E, E @ nabla, P, nabla)

    def restricted(self, rows: np.ndarray) -> FourierBasis:
        """The basis on a subset of the coefficients (e.g. the odd harmonics above some H).

        ``rows`` are coefficient indices (0 = mean, 2k-1 / 2k = cos / sin of harmonic k), sorted
        and containing both rows of every harmonic they touch, so that d/dtau maps the subset
        onto itself.  Synthesis, analysis and the AFT Jacobians of the subset are the
        corresponding rows/columns of the full matrices (the subset is orthogonal on the
        samples).
        """
        r = np.asarray(rows, int)
        return FourierBasis(self.harmonics, self.samples, self.E[:, r], self.Ed[:, r],
                            self.P[r], self.nabla[np.ix_(r, r)], self.coefficient_rows[r])


def to_complex(a: np.ndarray) -> np.ndarray:
    """Complex harmonic amplitudes (H+1, ...) from real coefficients (2H+1, ...).

    Row 0 is the mean, row k the amplitude X_k = c_k - i s_k of x = Re(X_k e^{i k tau}).
    """
    a = np.asarray(a)
    out = np.empty((1 + (a.shape[0] - 1) // 2,) + a.shape[1:], dtype=complex)
    out[0] = a[0]
    out[1:] = a[1::2] - 1j * a[2::2]
    return out


def from_complex(X: np.ndarray) -> np.ndarray:
    """Real coefficients (2H+1, ...) from complex amplitudes (H+1, ...) (inverse of to_complex)."""
    X = np.asarray(X, dtype=complex)
    out = np.empty((2 * X.shape[0] - 1,) + X.shape[1:])
    out[0] = X[0].real
    out[1::2] = X[1:].real
    out[2::2] = -X[1:].imag
    return out


@dataclass(frozen=True)
class GroupForces:
    """Force coefficients of a group of m scalar elements and their derivatives.

    Attributes
    ----------
    F : ndarray (2H+1, m)
        Harmonic coefficients of each element's force.
    dF_da : ndarray (m, 2H+1, 2H+1)
        Derivative of F[:, e] with respect to the coefficients of that element's coordinate.
    dF_dv : ndarray (m, 2H+1, 2H+1) or None
        P diag(df/dv) E: the part due to the velocity (None if the law is rate-independent);
        used by Hill's stability method.
    dF_dOmega : ndarray (2H+1, m) or None
        Derivative with respect to the excitation frequency at fixed coefficients.
    """

    F: np.ndarray
    dF_da: np.ndarray
    dF_dv: np.ndarray | None
    dF_dOmega: np.ndarray | None


def _weighted_projection(basis: FourierBasis, weights: np.ndarray) -> np.ndarray:
    """P diag(weights[:, e]) E for every element e: (m, 2H+1, 2H+1) from weights (N, m)."""
    return (basis.P[None, :, :] * weights.T[:, None, :]) @ basis.E


def cubic_forces(basis: FourierBasis, a: np.ndarray, k3: np.ndarray) -> GroupForces:
    """Cubic springs f = k3 x^3; ``a`` (2H+1, m) coefficients of x, ``k3`` (m,)."""
    x = basis.E @ a
    f = k3 * x**3
    dfdx = 3.0 * k3 * x**2
    dF = _weighted_projection(basis, dfdx)
    return GroupForces(basis.P @ f, dF, None, None)


def tanh_friction_forces(
    basis: FourierBasis, a: np.ndarray, omega: float, slip: np.ndarray, v_eps: np.ndarray
) -> GroupForces:
    """Regularised Coulomb friction f = F_s tanh(x' / v_eps), x' = Omega dx/dtau."""
    xd_tau = basis.Ed @ a
    v = omega * xd_tau
    t = np.tanh(v / v_eps)
    f = slip * t
    dfdv = slip * (1.0 - t * t) / v_eps
    dF_dv = _weighted_projection(basis, dfdv)
    dF_da = omega * (dF_dv @ basis.nabla)
    dF_dOmega = basis.P @ (dfdv * xd_tau)
    return GroupForces(basis.P @ f, dF_da, dF_dv, dF_dOmega)


def _clamp(v, vi, lo, loi, hi, hii):
    """clamp(v, lo, hi) and the index of the value it returns (bounds win ties)."""
    below = v <= lo
    above = ~below & (v >= hi)
    out = np.where(below, lo, np.where(above, hi, v))
    idx = np.where(below, loi, np.where(above, hii, vi))
    return out, idx


def jenkins_forces(
    basis: FourierBasis, a: np.ndarray, stiffness: np.ndarray, slip: np.ndarray
) -> GroupForces:
    """Jenkins elements (spring k in series with a slider of force F_s) over one period.

    In terms of the slider position z = x - f / k the element is the play operator
    z_j = clamp(z_{j-1}, x_j - X_s, x_j + X_s), X_s = F_s / k.  The slider starts at the mean
    of x (z = a0, clamped at the first sample) and the march runs over two periods, of which
    the second is kept: the periodic state once the element has slipped, the centred stuck
    state otherwise.  A composition of clamps is a clamp, so the march is evaluated as a
    prefix scan of clamp intervals (log2 N vectorised steps instead of 2N sequential ones;
    for one or two elements a plain march on Python floats is cheaper and is used) with, for
    every sample, the sample r(j) whose bound the slider last sat on: the force is
    k (x_j - z_j) and its derivative k (E_j - E_r(j)) (k (E_j - e_0) while stuck since the
    start).  Identical to the sequential march (:func:`jenkins_forces_sequential`) to
    round-off.
    """
    F, idx = jenkins_play(basis, a, stiffness, slip)
    return GroupForces(F, jenkins_jacobian(basis, idx, stiffness), None, None)


def jenkins_play(basis: FourierBasis, a: np.ndarray, stiffness: np.ndarray, slip: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The force half of :func:`jenkins_forces`: force coefficients F (2H+1, m) and the
    last-bound sample indices (N, m) (-1: stuck at the mean since the start) from which
    :func:`jenkins_jacobian` assembles dF/da.  A residual-only evaluation needs only F."""
    m = a.shape[1]
    k = np.asarray(stiffness, float)
    Xs = np.asarray(slip, float) / k
    x = basis.E @ a  # (N, m)
    if m <= _SEQUENTIAL_ELEMENTS:
        z, idx = _play_sequential(x, a[0], Xs)
    else:
        z, idx = _play_scan(x, a[0], Xs)
    return basis.P @ (k * (x - z)), idx


def jenkins_jacobian(basis: FourierBasis, idx: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """dF/da (m, 2H+1, 2H+1) of Jenkins elements, P [k (E_j - E_r(j))], from the last-bound
    sample indices ``idx`` (N, m) of :func:`jenkins_play`."""
    E = basis.E
    nc = E.shape[1]
    k = np.asarray(stiffness, float)
    if nc >= _GRAM_COLUMNS:
        return _stick_jacobian(basis, idx, k)
    Eext = np.vstack([E, np.eye(nc)[:1]])  # row -1: the mean (slider still at a0)
    gs = k[None, :, None] * (E[:, None, :] - Eext[idx])  # (N, m, nc)
    return np.tensordot(basis.P, gs, axes=(1, 0)).transpose(1, 0, 2)


#: From this many coefficients on, the Jenkins Jacobian is assembled from the stick mask's
#: FFT (O(nc^2 + N log N)) instead of the product P @ [k (E_j - E_r(j))] (O(nc^2 N)).
_GRAM_COLUMNS = 48


@functools.lru_cache(maxsize=32)
def _gram_tables(samples: int, rows: bytes) -> tuple[np.ndarray, ...]:
    """Index and sign tables of :func:`_masked_gram` for a basis (cached per basis)."""
    r = np.frombuffer(rows, dtype=np.int64)
    k = (r + 1) // 2
    sin = (r > 0) & (r % 2 == 0)
    d = (k[:, None] - k[None, :]) % samples
    p = (k[:, None] + k[None, :]) % samples
    sa, sb = sin[:, None], sin[None, :]
    cc, ss, cs, sc = ~sa & ~sb, sa & sb, ~sa & sb, sa & ~sb
    a1 = (cc | ss).astype(float)
    a2 = cc.astype(float) - ss.astype(float)
    b1 = sc.astype(float) - cs.astype(float)
    b2 = (cs | sc).astype(float)
    w = np.where(r == 0, 1.0, 2.0) / samples * 0.5
    return d, p, a1 * w[:, None], a2 * w[:, None], b1 * w[:, None], b2 * w[:, None]


def _masked_gram(basis: FourierBasis, mask: np.ndarray) -> np.ndarray:
    """P diag(mask) E (nc, nc) from the DFT of the sample mask (products of cosines and sines
    are cosines and sines of the sum and difference harmonics, aliasing included)."""
    rows = np.ascontiguousarray(basis.coefficient_rows, dtype=np.int64).tobytes()
    M = np.fft.fft(mask.astype(float))
    pairs = _pair_tables(basis.samples, rows)
    if pairs is not None:
        return _masked_gram_pairs(M, *pairs, basis.samples)
    d, p, a1, a2, b1, b2 = _gram_tables(basis.samples, rows)
    C, S = M.real, -M.imag
    return a1 * C[d] + a2 * C[p] + b1 * S[d] + b2 * S[p]


@functools.lru_cache(maxsize=32)
def _pair_tables(samples: int, rows: bytes) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """For rows that are the mean and then whole cos/sin pairs (2k-1, 2k) -- the layout of
    every basis in use --: the pairs' harmonics k and the DFT indices (k - l) mod N and
    (k + l) mod N of :func:`_masked_gram_pairs`; None for another layout."""
    r = np.frombuffer(rows, dtype=np.int64)
    if len(r) % 2 == 0 or r[0] != 0:
        return None
    k = (r[1::2] + 1) // 2
    if not (np.array_equal(r[1::2], 2 * k - 1) and np.array_equal(r[2::2], 2 * k)):
        return None
    return k % samples, (k[:, None] - k[None, :]) % samples, (k[:, None] + k[None, :]) % samples


def _masked_gram_pairs(M: np.ndarray, k: np.ndarray, d: np.ndarray, p: np.ndarray,
                       N: int) -> np.ndarray:
    """:func:`_masked_gram` for the mean-then-pairs layout, by 2 x 2 blocks per pair of
    harmonics (k, l): with C_q + i S_q = conj(DFT of the mask)_q, the blocks are
    [[C_{k-l} + C_{k+l}, S_{k+l} - S_{k-l}], [S_{k+l} + S_{k-l}, C_{k-l} - C_{k+l}]] / N,
    the mean row (C_l, S_l) / N and the mean column (C_k, S_k) 2 / N."""
    nc = 2 * len(k) + 1
    Md, Mp = M[d], M[p]
    Cd, Sd, Cp, Sp = Md.real, -Md.imag, Mp.real, -Mp.imag
    G = np.empty((nc, nc))
    inv = 1.0 / N
    G[1::2, 1::2] = (Cd + Cp) * inv
    G[1::2, 2::2] = (Sp - Sd) * inv
    G[2::2, 1::2] = (Sp + Sd) * inv
    G[2::2, 2::2] = (Cd - Cp) * inv
    Mk = M[k]
    G[0, 0] = M[0].real * inv
    G[0, 1::2] = Mk.real * inv
    G[0, 2::2] = -Mk.imag * inv
    G[1::2, 0] = Mk.real * (2.0 * inv)
    G[2::2, 0] = -Mk.imag * (2.0 * inv)
    return G


def _stick_jacobian(basis: FourierBasis, idx: np.ndarray, k: np.ndarray) -> np.ndarray:
    """dF/da (m, nc, nc) of Jenkins elements from the last-bound sample indices ``idx`` (N, m).

    P [k (E_j - E_r(j))] = k (P diag(stuck) E - sum over stick intervals of p_I e_r^T): the
    slipping samples (r(j) = j) contribute nothing, the stuck ones a masked Gram matrix and one
    rank-one term per stick interval I (consecutive samples stuck at the same sample r; r = -1:
    the mean, e_0), p_I the sum of P's columns over I (a difference of running sums).
    """
    E = basis.E
    N, nc = E.shape
    m = idx.shape[1]
    j = np.arange(N)
    e0 = np.zeros(nc)
    e0[0] = 1.0
    cum = _running_sums(basis)
    out = np.empty((m, nc, nc))
    for e in range(m):
        r = idx[:, e]
        stuck = r != j
        G = _masked_gram(basis, stuck)
        if stuck.any():
            # stick intervals: stuck samples whose predecessor is not stuck at the same r
            prev_same = np.r_[False, stuck[1:] & stuck[:-1] & (r[1:] == r[:-1])]
            next_same = np.r_[prev_same[1:], False]
            starts = np.nonzero(stuck & ~prev_same)[0]
            ends = np.nonzero(stuck & ~next_same)[0]
            Pg = cum[:, ends + 1] - cum[:, starts]  # (nc, intervals)
            g = r[starts]
            Eg = np.where(g[:, None] < 0, e0[None, :], E[np.maximum(g, 0)])
            G -= Pg @ Eg
        out[e] = k[e] * G
    return out


_RUNNING_SUMS: dict[int, tuple[FourierBasis, np.ndarray]] = {}


def _running_sums(basis: FourierBasis) -> np.ndarray:
    """Running sums of the analysis matrix P over the samples, (nc, N+1): column j is the sum
    of P's first j columns (kept for the last few bases)."""
    hit = _RUNNING_SUMS.get(id(basis))
    if hit is not None and hit[0] is basis:
        return hit[1]
    out = np.zeros((basis.P.shape[0], basis.P.shape[1] + 1))
    np.cumsum(basis.P, axis=1, out=out[:, 1:])
    if len(_RUNNING_SUMS) >= 16:
        _RUNNING_SUMS.clear()
    _RUNNING_SUMS[id(basis)] = (basis, out)
    return out


#: Up to this many elements the play operator is marched sample by sample on Python floats
#: (cheaper than the vectorised scan's array overhead for one or a few contacts).
_SEQUENTIAL_ELEMENTS = 2


def _march(xs: list, w: float, z: float, r: int, order, zs: list | None = None,
           rs: list | None = None) -> tuple[float, int]:
    """The play operator's march over the samples ``order`` of ``xs`` (half width ``w``) from
    slider position ``z`` last bound at sample ``r``; records into ``zs``/``rs`` if given."""
    record = zs is not None and rs is not None
    for j in order:
        lo = xs[j] - w
        if z <= lo:
            z, r = lo, j
        else:
            hi = xs[j] + w
            if z >= hi:
                z, r = hi, j
        if record:
            zs[j], rs[j] = z, r  # type: ignore[index]
    return z, r


def _play_sequential(x: np.ndarray, start: np.ndarray, Xs: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Play operator over two periods, second kept: slider positions and last-bound indices."""
    N, m = x.shape
    z_out = np.empty((N, m))
    i_out = np.empty((N, m), dtype=int)
    for e in range(m):
        xs = x[:, e].tolist()
        w = float(Xs[e])
        top = int(np.argmax(x[:, e]))
        if xs[top] - min(xs) > 2.0 * w:
            # it slips: once x has passed its minimum and then its maximum, the slider sits
            # on its lower bound at the maximum whatever it started from, so one period
            # marched from there is the periodic state (the second period of the march below)
            zs, rs = [0.0] * N, [0] * N
            zs[top], rs[top] = xs[top] - w, top
            _march(xs, w, xs[top] - w, top, list(range(top + 1, N)) + list(range(top)), zs, rs)
            z_out[:, e] = zs
            i_out[:, e] = rs
            continue
        z, r = _march(xs, w, float(start[e]), -1, range(N))  # first period: settle
        zs, rs = [0.0] * N, [0] * N
        _march(xs, w, z, r, range(N), zs, rs)
        z_out[:, e] = zs
        i_out[:, e] = rs
    return z_out, i_out


def _play_scan(x: np.ndarray, start: np.ndarray, Xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The same as :func:`_play_sequential` by a prefix scan of clamp intervals."""
    N, m = x.shape
    lo, hi = x - Xs, x + Xs
    loi = np.broadcast_to(np.arange(N)[:, None], (N, m)).copy()
    hii = loi.copy()
    shift = 1
    while shift < N:  # inclusive Hillis--Steele scan: P_j = S_j o P_{j - shift}
        Al, Au, Ali, Aui = lo[:-shift], hi[:-shift], loi[:-shift], hii[:-shift]
        Bl, Bu, Bli, Bui = lo[shift:], hi[shift:], loi[shift:], hii[shift:]
        nl, nli = _clamp(Al, Ali, Bl, Bli, Bu, Bui)
        nu, nui = _clamp(Au, Aui, Bl, Bli, Bu, Bui)
        lo = np.concatenate([lo[:shift], nl])
        hi = np.concatenate([hi[:shift], nu])
        loi = np.concatenate([loi[:shift], nli])
        hii = np.concatenate([hii[:shift], nui])
        shift *= 2
    mean_idx = np.full(m, -1)
    z0, i0 = _clamp(start, mean_idx, lo[-1], loi[-1], hi[-1], hii[-1])  # after the first period
    return _clamp(z0[None, :], i0[None, :], lo, loi, hi, hii)


def jenkins_forces_sequential(
    basis: FourierBasis, a: np.ndarray, stiffness: np.ndarray, slip: np.ndarray
) -> GroupForces:
    """Jenkins elements marched sample by sample (reference for :func:`jenkins_forces`).

    The slider starts at the mean of x (force k (x(0) - a0), clipped to +-F_s); the march runs
    over two periods and the second is kept, which is the periodic state once the element has
    slipped (and the centred stuck state otherwise).  The derivative of the force with respect
    to the coefficients is propagated along the march: during stick df = k dx + df_prev, during
    slip df = 0.
    """
    E = basis.E
    N, nc = E.shape
    m = a.shape[1]
    x = E @ a  # (N, m)
    k = stiffness
    f = k * (x[0] - a[0])
    g = k[:, None] * (E[0] - np.eye(nc)[0])[None, :]  # (m, nc)
    over = np.abs(f) > slip
    f = np.where(over, np.sign(f) * slip, f)
    g[over] = 0.0
    dx = np.diff(x, axis=0, append=x[:1])  # dx[j] = x[j+1] - x[j] (cyclic)
    dE = np.diff(E, axis=0, append=E[:1])
    fs = np.empty((N, m))
    gs = np.empty((N, m, nc))
    kdE = k[:, None, None] * dE[None, :, :]  # (m, N, nc)
    for sweep in range(2):
        for j in range(N):
            # step from sample j-1 to j (cyclic)
            jp = j - 1
            if sweep == 0 and j == 0:
                trial_f = f
                trial_g = g
            else:
                trial_f = f + k * dx[jp]
                trial_g = g + kdE[:, jp, :]
            slipping = np.abs(trial_f) >= slip
            f = np.where(slipping, np.sign(trial_f) * slip, trial_f)
            g = np.where(slipping[:, None], 0.0, trial_g)
            if sweep == 1:
                fs[j] = f
                gs[j] = g
    F = basis.P @ fs
    dF = np.tensordot(basis.P, gs, axes=(1, 0)).transpose(1, 0, 2)
    return GroupForces(F, dF, None, None)
