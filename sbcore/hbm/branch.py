"""Result types of the harmonic balance: single solutions and solution branches."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .aft import to_complex

__all__ = ["Solution", "Branch"]


@dataclass(frozen=True)
class Solution:
    """A periodic solution at one excitation frequency.

    Attributes
    ----------
    omega : float
        Excitation frequency Omega [rad/s].
    coefficients : ndarray (2H+1, n)
        Real harmonic coefficients [a0, c1, s1, ..., cH, sH] of every DOF (see
        :mod:`sbcore.hbm.aft`).
    converged : bool
        Newton met the tolerance.
    residual : float
        Final residual norm relative to the force amplitude.
    iterations : int
        Newton iterations used.
    stable : bool or None
        Hill stability (None if not computed).
    """

    omega: float
    coefficients: np.ndarray
    converged: bool
    residual: float
    iterations: int
    stable: bool | None = None

    @property
    def harmonics(self) -> int:
        return (self.coefficients.shape[0] - 1) // 2

    def harmonic(self, k: int = 1) -> np.ndarray:
        """Complex amplitude (n,) of harmonic ``k``: q = Re(Q_k e^{i k Omega t})."""
        return to_complex(self.coefficients)[k]

    def amplitude(self, i: int, harmonic: int = 1) -> float:
        """Magnitude of harmonic ``harmonic`` of DOF ``i``."""
        return float(abs(self.harmonic(harmonic)[i]))

    def time_history(self, i: int, samples: int = 256) -> tuple[np.ndarray, np.ndarray]:
        """(tau, q_i(tau)) over one period, tau = Omega t in [0, 2 pi)."""
        tau = 2 * np.pi * np.arange(samples) / samples
        a = self.coefficients[:, i]
        x = np.full(samples, a[0])
        for k in range(1, self.harmonics + 1):
            x += a[2 * k - 1] * np.cos(k * tau) + a[2 * k] * np.sin(k * tau)
        return tau, x


@dataclass(frozen=True)
class Branch:
    """Points along a solution path of the forced response, in path order.

    Attributes
    ----------
    omega : ndarray (m,)
        Excitation frequency [rad/s] of each point (not monotonic through turning points).
    coefficients : ndarray (m, 2H+1, n)
        Real harmonic coefficients of each point.
    converged : ndarray (m,) bool
        Whether the corrector met the tolerance at that point.
    stable : ndarray (m,) bool
        Hill stability of each point (True where not computed).
    residual : ndarray (m,)
        Relative residual norm of each point.
    """

    omega: np.ndarray
    coefficients: np.ndarray
    converged: np.ndarray
    stable: np.ndarray
    residual: np.ndarray

    @property
    def harmonics(self) -> int:
        return (self.coefficients.shape[1] - 1) // 2

    def __len__(self) -> int:
        return len(self.omega)

    def harmonic(self, k: int = 1) -> np.ndarray:
        """Complex amplitudes (m, n) of harmonic ``k`` at every point."""
        return to_complex(np.moveaxis(self.coefficients, 1, 0))[k]

    def amplitude(self, i: int, harmonic: int = 1) -> np.ndarray:
        """(m,) magnitude of harmonic ``harmonic`` of DOF ``i``."""
        return np.abs(self.harmonic(harmonic)[:, i])

    def peak_to_peak(self, i: int, samples: int = 256) -> np.ndarray:
        """(m,) half the peak-to-peak excursion of DOF ``i`` (all harmonics)."""
        tau = 2 * np.pi * np.arange(samples) / samples
        H = self.harmonics
        E = np.ones((samples, 2 * H + 1))
        for k in range(1, H + 1):
            E[:, 2 * k - 1] = np.cos(k * tau)
            E[:, 2 * k] = np.sin(k * tau)
        x = self.coefficients[:, :, i] @ E.T
        return 0.5 * (x.max(axis=1) - x.min(axis=1))

    def solution(self, j: int) -> Solution:
        """Point ``j`` as a :class:`Solution`."""
        return Solution(float(self.omega[j]), self.coefficients[j], bool(self.converged[j]),
                        float(self.residual[j]), 0, bool(self.stable[j]))

    def turning_points(self) -> np.ndarray:
        """Indices j where the frequency reverses direction between points j-1, j, j+1."""
        d = np.diff(self.omega)
        return np.nonzero(d[:-1] * d[1:] < 0)[0] + 1
