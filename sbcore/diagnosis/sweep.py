"""What a continuous sweep does to the readings of a model that is right.

A recording taken while the frequency sweeps (not dwelling at each step) differs from the
steady state the model computes in two ways that belong to the test, not to the damper:

* **the sweep's transient**: to first order in the sweep rate, a linear system driven by
  ``exp(i phi(t))`` with ``omega = phi'`` answers ``H(omega) - (i / 2) omega' H''(omega)``
  (the response lags the drive, a resonance's peak is lowered and carried in the sweep's
  direction; the term grows as the rate and as the resonance's sharpness squared);
* **a frequency read off**: a tachometer that lags reports the frequency the drive had a
  moment before, so every reading sits at ``f (1 + shift)`` with the shift's sign the
  sweep's.

With ``u = ln f``, ``H_u`` and ``H_uu`` the model's derivatives in log-frequency and
``kappa = ln 2 rate / 60`` the sweep rate [1/s] for ``rate`` in octaves per minute
(negative downward), a recording reads ``H + shift H_u - (i kappa / (2 omega))
(H_uu - H_u)``.  Both are one number per recording, shared by all its channels: the
transient's form is fixed by the model's own resonances, so it cannot take the shape of a
part the model lacks (a new resonance) and it cannot be the same in recordings swept in
opposite directions.  :func:`sweep_fit` fits them, bounded (:data:`MAX_SHIFT`,
:data:`MAX_RATE_OCT_PER_MIN`), for :func:`~.chain.chain_allowance`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import lsq_linear

from .unexplained import ChannelResidual, log_ratio

if TYPE_CHECKING:  # the chains' allowance imports this module: no cycle at run time
    from .campaign import Campaign
    from .fits import FittedModel

__all__ = ["MAX_RATE_OCT_PER_MIN", "MAX_SHIFT", "STEP", "SWEEP_PARAMETERS", "RecordingSweep",
           "log_derivatives", "model_derivatives", "shifted", "sweep_fit"]

#: a recording's frequencies read off by at most this, relative (a tachometer's lag of
#: 0.5 s on a sweep of 1 octave/min is 0.6e-2 ... of a slow lab sweep, 0.1e-2)
MAX_SHIFT = 5e-3
#: a sweep's rate at most [octave/min] (IEC 60068-2-6's sweep is 1 octave/min)
MAX_RATE_OCT_PER_MIN = 1.0
#: relative frequency step of the model's derivatives
STEP = 2e-3
#: parameters of a recording's sweep (shift, rate)
SWEEP_PARAMETERS = 2


@dataclass(frozen=True)
class RecordingSweep:
    """The sweep fitted to one recording.

    Attributes
    ----------
    dataset : str
    shift : float
        Relative: the readings sit at ``f (1 + shift)``.
    rate_oct_per_min : float
        The sweep's rate [octave/min], positive upward.
    """

    dataset: str
    shift: float
    rate_oct_per_min: float


def shifted(campaign: Campaign, factor: float) -> Campaign:
    """``campaign`` with every recording's frequencies times ``factor`` (the channels'
    data and weights unchanged)."""
    recs = tuple(replace(r, frequency_hz=np.asarray(r.frequency_hz, float) * factor)
                 for r in campaign.recordings)
    return replace(campaign, recordings=recs)


def log_derivatives(minus: np.ndarray, centre: np.ndarray, plus: np.ndarray,
                    step: float = STEP) -> tuple[np.ndarray, np.ndarray]:
    """``H_u`` and ``H_uu`` (``u = ln f``) from ``H`` at ``f (1 - step)``, ``f`` and
    ``f (1 + step)`` (three-point formulas on the uneven steps in ``u``)."""
    a, b = -np.log1p(-step), np.log1p(step)  # the steps down and up in u
    d1 = (b * b * (centre - minus) + a * a * (plus - centre)) / (a * b * (a + b))
    d2 = 2.0 * (a * (plus - centre) - b * (centre - minus)) / (a * b * (a + b))
    return d1, d2


def model_derivatives(fit: FittedModel, campaign: Campaign,
                      curves: Sequence[Mapping[str, np.ndarray]]
                      ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per channel of ``campaign``, the derivatives in log-frequency of the fitted model
    ``fit`` (``curves``: its curves on ``campaign``)."""
    lo = fit.curves(shifted(campaign, 1.0 - STEP))
    hi = fit.curves(shifted(campaign, 1.0 + STEP))
    out = []
    for c in campaign.channels:
        r, n = c.recording, c.channel
        out.append(log_derivatives(lo[r][n][c.rows], curves[r][n][c.rows], hi[r][n][c.rows]))
    return out


def sweep_fit(channels: Sequence[ChannelResidual],
              derivatives: Sequence[tuple[np.ndarray, np.ndarray]]
              ) -> tuple[tuple[RecordingSweep, ...], list[ChannelResidual]]:
    """Each recording's bounded shift and sweep rate (module docstring), fitted to all its
    channels at once in log-ratio (the weights of :class:`ChannelResidual`), and the
    channels with their models seen through them."""
    by_set: dict[str, list[int]] = {}
    for i, ch in enumerate(channels):
        if np.size(ch.frequency_hz) >= 4:
            by_set.setdefault(ch.dataset, []).append(i)
    bounds = np.array([MAX_SHIFT, MAX_RATE_OCT_PER_MIN])
    out = list(channels)
    fitted = []
    for dataset, members in by_set.items():
        rows, rhs, terms = [], [], []
        for i in members:
            ch = channels[i]
            f = np.asarray(ch.frequency_hz, float)
            model = np.asarray(ch.model, complex)
            d1, d2 = derivatives[i]
            wm, wp = ch.weights()
            transient = -1j * np.log(2.0) / 60.0 / (2.0 * 2 * np.pi * f) * (d2 - d1)
            columns = np.column_stack([d1, transient])
            basis = columns / model[:, None]
            # log_ratio is 0 where it is not finite; a model of 0 leaves its row out too
            ok = np.all(np.isfinite(basis), axis=1)
            basis = np.where(ok[:, None], basis, 0.0)
            y = np.where(ok, log_ratio(ch.data, model), 0.0)
            rows += [basis.real * wm[:, None], basis.imag * wp[:, None]]
            rhs += [y.real * wm, y.imag * wp]
            terms.append((i, columns))
        A = np.vstack(rows) * bounds
        u = lsq_linear(A, np.concatenate(rhs), bounds=(-1.0, 1.0)).x
        shift, rate = (u * bounds).tolist()
        fitted.append(RecordingSweep(dataset, shift, rate))
        for i, t in terms:
            out[i] = replace(channels[i], model=np.asarray(channels[i].model, complex)
                             + t @ np.array([shift, rate]))
    return tuple(fitted), out
