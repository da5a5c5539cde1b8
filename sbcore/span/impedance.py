"""The damper's impedance Z = F/v at its clamp, from the damper model.

A linear model's Z(f) comes from :func:`sbcore.response.impedance` of its frequency
response.  A model with nonlinear elements (strand friction, cubic stiffness, friction
damping) has a Z that depends on how hard the conductor shakes the clamp: it is solved by
harmonic balance (:func:`sbcore.hbm.damper.nonlinear_frequency_response`) at the base
acceleration omega^2 u of the clamp displacement amplitude u the span imposes -- the same
route :func:`sbcore.prediction.predict` takes for a recording.  :class:`ImpedanceTable`
tabulates Z(f, u) on a logarithmic grid of u for the damper-position sweep.

"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..model import Damper
from ..response import frequency_response, impedance

__all__ = ["linear_impedance", "nonlinear_impedance", "ImpedanceTable", "impedance_table"]


def linear_impedance(damper: Damper, frequency_hz: np.ndarray) -> np.ndarray:
    """Z(f) of the linear part of ``damper`` [N s/m], complex (n,)."""
    f = np.asarray(frequency_hz, dtype=float)
    return impedance(frequency_response(damper.linear_part, f.ravel())).reshape(f.shape)


def nonlinear_impedance(damper: Damper, frequency_hz: np.ndarray, clamp_amplitude_m: np.ndarray, *,
                        harmonics: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Z of a nonlinear damper whose clamp moves with amplitude u at f, by harmonic balance.

    Parameters
    ----------
    damper : Damper
        A model with ``nonlinear`` elements (for a linear one Z does not depend on u).
    frequency_hz : ndarray (...)
        f [Hz]; solved in ascending order (each step starts from the last solution).
    clamp_amplitude_m : ndarray (...)
        u, clamp displacement amplitude [m] (> 0), same shape.
    harmonics : int
        Harmonics of the balance (1 = describing function).

    Returns
    -------
    Z : complex ndarray (...)
        Fundamental-harmonic impedance [N s/m].
    converged : bool ndarray (...)
    """
    f = np.asarray(frequency_hz, dtype=float)
    u = np.broadcast_to(np.asarray(clamp_amplitude_m, dtype=float), f.shape)
    if not damper.nonlinear:
        return linear_impedance(damper, f), np.ones(f.shape, dtype=bool)
    from ..hbm.damper import nonlinear_frequency_response

    flat_f, flat_u = f.ravel(), u.ravel()
    order = np.argsort(flat_f, kind="stable")
    w = 2 * np.pi * flat_f[order]
    r = nonlinear_frequency_response(damper, flat_f[order], w * w * flat_u[order], harmonics=harmonics)
    Z = np.empty(flat_f.shape, dtype=complex)
    ok = np.empty(flat_f.shape, dtype=bool)
    Z[order] = impedance(r)
    ok[order] = r.converged
    return Z.reshape(f.shape), ok.reshape(f.shape)


@dataclass(frozen=True, eq=False)
class ImpedanceTable:
    """Z(f, u) of a nonlinear damper on a logarithmic grid of clamp amplitudes per frequency.

    The grid at frequency f_i is u = factor_j * reference_i: one geometric ladder of factors
    (uniform in log u), scaled to each frequency's own amplitude (e.g. the bare span's antinode
    amplitude).

    Attributes
    ----------
    frequency_hz : ndarray (n,)
    reference_amplitude_m : ndarray (n,)
        Amplitude the ladder is scaled to at each frequency [m].
    factors : ndarray (k,)
        Ascending ladder of factors.
    impedance_N_s_m : complex ndarray (k, n)
    converged : bool ndarray (k, n)
    """

    frequency_hz: np.ndarray
    reference_amplitude_m: np.ndarray
    factors: np.ndarray
    impedance_N_s_m: np.ndarray
    converged: np.ndarray

    def at(self, clamp_amplitude_m: np.ndarray) -> np.ndarray:
        """Z at amplitudes u (..., n) -- last axis the table's frequencies -- by cubic
        (Catmull--Rom) interpolation in log u on the ladder, clipped to its ends."""
        u = np.asarray(clamp_amplitude_m, dtype=float)
        logs = np.log(self.factors)
        k = len(logs)
        ratio = np.where(u > 0, u, self.factors[0] * self.reference_amplitude_m) / self.reference_amplitude_m
        lu = np.clip(np.log(ratio), logs[0], logs[-1])
        i = np.clip(np.searchsorted(logs, lu) - 1, 0, k - 2)
        h = logs[i + 1] - logs[i]
        t = (lu - logs[i]) / h
        cols = np.broadcast_to(np.arange(len(self.frequency_hz)), u.shape)
        z = self.impedance_N_s_m
        p0, p1, p2, p3 = (z[np.clip(i + d, 0, k - 1), cols] for d in (-1, 0, 1, 2))
        # one-sided tangents at the ladder's ends (the ladder is uniform in log u)
        m1 = np.where(i > 0, (p2 - p0) / 2, p2 - p1)
        m2 = np.where(i < k - 2, (p3 - p1) / 2, p2 - p1)
        t2, t3 = t * t, t * t * t
        return ((2 * t3 - 3 * t2 + 1) * p1 + (t3 - 2 * t2 + t) * m1
                + (-2 * t3 + 3 * t2) * p2 + (t3 - t2) * m2)


def impedance_table(damper: Damper, frequency_hz: np.ndarray, reference_amplitude_m: np.ndarray,
                    factors: np.ndarray, *, harmonics: int = 1,
                    progress: Callable[[int, int], None] | None = None) -> ImpedanceTable:
    """Tabulate Z(f, u) by one harmonic-balance sweep per factor of the ladder.

    Parameters
    ----------
    damper : Damper
    frequency_hz : ndarray (n,)
    reference_amplitude_m : ndarray (n,)
        Amplitude at each frequency that the factors scale [m].
    factors : ndarray (k,)
        Ladder of factors (sorted here).
    progress : callable (done, total), optional
        Called after every sweep.
    """
    f = np.asarray(frequency_hz, dtype=float)
    ref = np.broadcast_to(np.asarray(reference_amplitude_m, dtype=float), f.shape)
    ladder = np.sort(np.asarray(factors, dtype=float))
    Z = np.empty((len(ladder), len(f)), dtype=complex)
    ok = np.empty(Z.shape, dtype=bool)
    for j, g in enumerate(ladder):
        Z[j], ok[j] = nonlinear_impedance(damper, f, g * ref, harmonics=harmonics)
        if progress is not None:
            progress(j + 1, len(ladder))
    return ImpedanceTable(f, np.array(ref), ladder, Z, ok)
