"""The damper characteristic test (IEC 61897 / IEEE 664): impedance, dissipated power,
resonance frequencies against the declared ones and power against a specified minimum.

A shaker drives the clamp at a (nominally) constant velocity amplitude, e.g. 0.1 m/s, over
the frequency range; a force transducer between shaker and clamp gives the force.  From a
stepped-sine recording with force (``sbcore-steppedsine/1``) this module computes, per step:

- the velocity amplitude actually held, ``|v0| = |a0| / w`` [m/s], and its deviation from the
  nominal level;
- the mechanical impedance ``Z = F / v0`` [N s/m] (magnitude and phase);
- the dissipated power ``P = 1/2 Re(F conj(v0))`` [W] at the velocity held, and the power at
  the nominal velocity ``P_nom = 1/2 Re(Z) v_nom^2`` (the measured power corrected for the
  controller's ripple: ``P (v_nom / |v0|)^2``), which is what is compared with a minimum curve.

**Resonance frequencies** are the peaks of ``|Z|`` (and, separately, of the power). Each
peak is estimated by fitting the apparent mass ``M = F / a0`` around it with the
single-mode rational form of :func:`sbcore.recordings.resonance.fit_sdof_model` (exact
for one mode plus residual mass and stiffness) and locating the maximum of the fitted
``|i w M|`` (or ``Re(i w M)``) between the steps.  Its standard uncertainty combines

- the **noise**: the recording's own reading noise (magnitude and phase of ``M``, from
  :func:`sbcore.quality.estimate_noise`, or the fit's residuals when larger) propagated to
  the peak frequency through the fit by finite differences, and
- the **fit window**: half the spread of the peak when the window is one step narrower or
  wider on each side (what a single-mode fit of a multi-mode curve leaves uncertain);

the expanded uncertainty is ``U = 2 u`` (about 95 %).  When the fit fails, the parabola
through the three highest steps is used with ``U`` = the larger neighbouring step.

Pass/fail: a declared frequency passes when the nearest measured ``|Z|`` peak lies within
the tolerance (per cent of the declared value); the power passes when ``P_nom`` is at least
the minimum curve (interpolated log-log) at every step inside the curve's range; the
velocity passes when every step is within its tolerance of the nominal level.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.signal import find_peaks

from .errors import InputError, RecordingError
from .quality import estimate_noise
from .recordings._table import read_table
from .recordings.resonance import SdofFit, fit_sdof_model, fit_window, parabolic_peak
from .recordings.steppedsine import SteppedSine

if TYPE_CHECKING:
    from .model import Damper

__all__ = [
    "CharacteristicCurves",
    "CharacteristicResult",
    "Check",
    "MinimumPower",
    "ModelCurves",
    "PeakEstimate",
    "characteristic_curves",
    "evaluate_characteristic",
    "load_minimum_power",
    "model_curves",
    "parse_declared",
    "resonance_peaks",
]

Curve = Literal["impedance", "power"]
COVERAGE_FACTOR = 2.0
"""Expanded uncertainty ``U = k u`` with ``k = 2`` (about 95 % for a normal error)."""
DEFAULT_TOLERANCE_PERCENT = 10.0
DEFAULT_VELOCITY_TOLERANCE_PERCENT = 10.0
MIN_PROMINENCE_LOG = 0.1
"""A peak must stand out by 10 % (0.1 in the natural log of the curve)."""


@dataclass(frozen=True)
class CharacteristicCurves:
    """Per-step quantities of a characteristic test, in ascending frequency.

    Attributes
    ----------
    frequency_hz : ndarray (n,)
    velocity_amp_m_s : ndarray (n,)
        Clamp velocity amplitude held ``|a0| / w`` [m/s].
    impedance_N_s_m : ndarray of complex (n,)
        ``Z = F / v0`` [N s/m].
    apparent_mass_kg : ndarray of complex (n,)
        ``M = F / a0`` [kg].
    power_W : ndarray (n,)
        ``1/2 Re(F conj(v0))`` at the velocity held [W].
    nominal_velocity_m_s : float
        The level the test was meant to hold [m/s].
    force_amp_N : ndarray (n,)
    force_phase_deg : ndarray (n,)
        Force amplitude [N] and phase relative to the clamp **velocity** [deg] (= arg Z).
    """

    frequency_hz: np.ndarray
    velocity_amp_m_s: np.ndarray
    impedance_N_s_m: np.ndarray
    apparent_mass_kg: np.ndarray
    power_W: np.ndarray
    nominal_velocity_m_s: float
    force_amp_N: np.ndarray
    force_phase_deg: np.ndarray

    @property
    def impedance_magnitude_N_s_m(self) -> np.ndarray:
        """``|Z|`` [N s/m]."""
        return np.abs(self.impedance_N_s_m)

    @property
    def impedance_phase_deg(self) -> np.ndarray:
        """Phase of ``Z`` [deg]: force relative to velocity (0 = pure damping)."""
        return np.rad2deg(np.angle(self.impedance_N_s_m))

    @property
    def power_at_nominal_W(self) -> np.ndarray:
        """``1/2 Re(Z) v_nom^2`` [W]: the power at the nominal velocity."""
        return 0.5 * self.impedance_N_s_m.real * self.nominal_velocity_m_s**2

    @property
    def velocity_deviation_percent(self) -> np.ndarray:
        """``100 (|v0| / v_nom - 1)`` [%]."""
        return 100.0 * (self.velocity_amp_m_s / self.nominal_velocity_m_s - 1.0)


@dataclass(frozen=True)
class PeakEstimate:
    """One resonance peak of ``|Z|`` or of the power.

    Attributes
    ----------
    curve : {"impedance", "power"}
    frequency_hz : float
        Best estimate [Hz].
    uncertainty_hz : float
        Expanded uncertainty ``U = 2 u`` [Hz] (about 95 %).
    value : float
        Peak value: ``|Z|`` [N s/m] or the power at the nominal velocity [W].
    method : {"sdof-fit", "parabola"}
    noise_hz, window_hz : float
        Standard uncertainty contributions [Hz] (zero for the parabola).
    step_frequency_hz : float
        The step with the largest value.
    points : int
        Steps used by the fit.
    """

    curve: Curve
    frequency_hz: float
    uncertainty_hz: float
    value: float
    method: str
    noise_hz: float
    window_hz: float
    step_frequency_hz: float
    points: int


@dataclass(frozen=True)
class MinimumPower:
    """A specified minimum dissipated-power curve (at the nominal velocity)."""

    frequency_hz: np.ndarray
    power_W: np.ndarray
    source: str | None = None

    def at(self, frequency_hz: np.ndarray) -> np.ndarray:
        """Minimum [W] interpolated log-log; NaN outside the curve's range."""
        f = np.asarray(frequency_hz, dtype=float)
        out = np.exp(np.interp(np.log(f), np.log(self.frequency_hz), np.log(self.power_W)))
        out[(f < self.frequency_hz[0]) | (f > self.frequency_hz[-1])] = np.nan
        return out


@dataclass(frozen=True)
class ModelCurves:
    """A damper model's impedance and power beside the measured ones (linear response)."""

    name: str
    frequency_hz: np.ndarray
    impedance_N_s_m: np.ndarray
    power_at_nominal_W: np.ndarray
    peaks: tuple[PeakEstimate, ...]


@dataclass(frozen=True)
class Check:
    """One row of the pass/fail table.

    Attributes
    ----------
    item : str
        What is checked, e.g. ``"resonance 1"``, ``"power"``, ``"velocity"``.
    requirement : str
        The requirement in words with its unit.
    measured : str
        The measured value in words with its unit.
    passed : bool
    declared_hz, measured_hz, uncertainty_hz, deviation_percent : float or None
        For a declared resonance.
    """

    item: str
    requirement: str
    measured: str
    passed: bool
    declared_hz: float | None = None
    measured_hz: float | None = None
    uncertainty_hz: float | None = None
    deviation_percent: float | None = None


@dataclass(frozen=True)
class CharacteristicResult:
    """Everything the report shows."""

    curves: CharacteristicCurves
    impedance_peaks: tuple[PeakEstimate, ...]
    power_peaks: tuple[PeakEstimate, ...]
    checks: tuple[Check, ...]
    minimum_power: MinimumPower | None = None
    model: ModelCurves | None = None
    tolerance_percent: float = DEFAULT_TOLERANCE_PERCENT
    velocity_tolerance_percent: float = DEFAULT_VELOCITY_TOLERANCE_PERCENT
    notes: tuple[str, ...] = field(default=())
    declared_hz: tuple[float, ...] = ()

    @property
    def passed(self) -> bool:
        """True when every check passed (and there was at least one)."""
        return bool(self.checks) and all(c.passed for c in self.checks)


# --- per-step curves ---------------------------------------------------------------------
def characteristic_curves(rec: SteppedSine, nominal_velocity_m_s: float | None = None
                          ) -> tuple[CharacteristicCurves, tuple[str, ...]]:
    """Impedance, power and velocity held of a shaker recording with force.

    Parameters
    ----------
    rec : SteppedSine
        Must have the force channel.
    nominal_velocity_m_s : float, optional
        The level the test was to hold [m/s]; default the median of the velocity held
        (stated in the returned notes).

    Returns
    -------
    curves : CharacteristicCurves
    notes : tuple[str, ...]

    Raises
    ------
    RecordingError
        No force channel, or fewer than 5 steps.
    """
    if rec.force is None:
        raise RecordingError("a characteristic test needs the clamp force (force_amp_N, "
                             "force_phase_deg)", file=rec.source, column="force_amp_N")
    if rec.n_steps < 5:
        raise RecordingError(f"a characteristic test needs at least 5 steps, not "
                             f"{rec.n_steps}", file=rec.source)
    notes = []
    order = np.argsort(rec.frequency_hz)
    f = rec.frequency_hz[order]
    omega = 2 * np.pi * f
    velocity = rec.base_acc_amp_m_s2[order] / omega
    z = rec.impedance_N_s_m()[order]
    if nominal_velocity_m_s is None:
        nominal = float(f"{np.median(velocity):.3g}")
        notes.append(f"nominal velocity not given: {nominal:g} m/s, the median velocity held "
                     "(3 significant digits)")
    else:
        nominal = float(nominal_velocity_m_s)
        if not (math.isfinite(nominal) and nominal > 0):
            raise InputError(f"nominal velocity must be positive, not {nominal_velocity_m_s}",
                             field="velocity")
    if rec.test != "shaker":
        notes.append(f"the recording says test '{rec.test}'; evaluated as a characteristic "
                     "(shaker) test all the same")
    force = rec.force[order]
    curves = CharacteristicCurves(
        frequency_hz=f, velocity_amp_m_s=velocity, impedance_N_s_m=z,
        apparent_mass_kg=rec.force_per_base_acceleration()[order],
        power_W=rec.dissipated_power_W()[order], nominal_velocity_m_s=nominal,
        force_amp_N=np.abs(force), force_phase_deg=np.rad2deg(np.angle(z)))
    return curves, tuple(notes)


# --- resonance peaks ---------------------------------------------------------------------
def _curve_function(curve: Curve) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """Value of the curve from frequency [Hz] and apparent mass M: |i w M| or Re(i w M)."""
    if curve == "impedance":
        return lambda f, m: np.abs(2j * np.pi * f * m)
    return lambda f, m: np.real(2j * np.pi * f * m)


def _fitted_peak(fit: SdofFit, f_lo: float, f_hi: float, curve: Curve) -> float | None:
    value = _curve_function(curve)
    grid = np.linspace(f_lo, f_hi, 201)
    y = value(grid, fit.evaluate(grid))
    i = int(np.argmax(y))
    if i in (0, grid.size - 1):
        return None  # the fitted curve peaks at an edge of the window: no peak inside
    res = minimize_scalar(lambda x: -float(value(np.array([x]), fit.evaluate(np.array([x])))[0]),
                          bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                          options={"xatol": 1e-9 * grid[i]})
    return float(res.x)


def _peak_from(f: np.ndarray, m: np.ndarray, window: slice, curve: Curve) -> float | None:
    fit = fit_sdof_model(f[window], m[window])
    if fit is None:
        return None
    return _fitted_peak(fit, float(f[window][0]), float(f[window][-1]), curve)


def _widened(window: slice, by: int, n: int) -> slice | None:
    lo, hi = window.start - by, window.stop + by
    if lo < 0 or hi > n or hi - lo < 5:
        return None
    return slice(lo, hi)


def _significant_peaks(y: np.ndarray, z_abs: np.ndarray, sigma_mag: float, sigma_phase: float,
                       min_prominence_log: float) -> list[int]:
    """Indices of peaks of ``y`` that stand out by ``min_prominence_log`` in ln(y) **and** by
    five times the reading noise of ``y`` (``|Z| max(sigma_mag, sigma_phase)``: where the
    power is small, the phase noise of Z makes its real part noisy)."""
    floor = max(float(np.max(y)) * 1e-9, np.finfo(float).tiny)
    logy = np.log(np.maximum(y, floor))
    peaks, props = find_peaks(logy, prominence=min_prominence_log)
    out = []
    for i, base in zip(peaks, np.exp(logy[peaks] - props["prominences"]), strict=True):
        prominence = float(y[i] - base)
        if prominence >= 5.0 * float(z_abs[i]) * max(sigma_mag, sigma_phase):
            out.append(int(i))
    return out


def resonance_peaks(curves: CharacteristicCurves, curve: Curve = "impedance", *,
                    min_prominence_log: float = MIN_PROMINENCE_LOG
                    ) -> tuple[PeakEstimate, ...]:
    """Peaks of ``|Z|`` or of the power, with their expanded uncertainty.

    Parameters
    ----------
    curves : CharacteristicCurves
    curve : {"impedance", "power"}
    min_prominence_log : float
        A peak must stand out by this much in the natural log of the curve.

    Returns
    -------
    tuple of PeakEstimate
        In ascending frequency.
    """
    f = curves.frequency_hz
    m = curves.apparent_mass_kg
    value = _curve_function(curve)
    y = value(f, m)
    if f.size < 5:
        return ()
    noise = estimate_noise(f, m)
    out = []
    for i in _significant_peaks(y, np.abs(value(f, m) if curve == "impedance" else
                                          np.abs(2j * np.pi * f * m)),
                                noise.magnitude_rel, noise.phase_rad, min_prominence_log):
        window = fit_window(y, i, float(y[i]))
        centre = _peak_from(f, m, window, curve)
        if centre is not None and not (f[max(i - 1, 0)] <= centre <= f[min(i + 1, f.size - 1)]):
            centre = None  # the fit's maximum is not this peak
        if centre is None:
            fp, vp = parabolic_peak(f, y, i)
            step = max(f[min(i + 1, f.size - 1)] - f[i], f[i] - f[max(i - 1, 0)])
            out.append(PeakEstimate(curve, fp, float(step), float(vp), "parabola", 0.0, 0.0,
                                    float(f[i]), 3))
            continue
        # window sensitivity
        others = [p for p in (_peak_from(f, m, w, curve) for w in
                              (_widened(window, -1, f.size), _widened(window, 1, f.size))
                              if w is not None) if p is not None]
        spread = [centre, *others]
        u_window = 0.5 * (max(spread) - min(spread))
        # noise propagated through the fit (finite differences on ln|M| and arg M)
        fit = fit_sdof_model(f[window], m[window])
        assert fit is not None
        resid = m[window] / fit.evaluate(f[window])
        n_pts = window.stop - window.start
        half_dof = max((2 * n_pts - 5) / 2, 1.0)  # residual degrees of freedom per component
        sigma_mag = max(noise.magnitude_rel,
                        float(np.sqrt(np.sum(np.log(np.abs(resid)) ** 2) / half_dof)))
        sigma_ph = max(noise.phase_rad,
                       float(np.sqrt(np.sum(np.angle(resid) ** 2) / half_dof)))
        h = 1e-4
        variance = 0.0
        for k in range(n_pts):
            for sigma, dz in ((sigma_mag, h), (sigma_ph, 1j * h)):
                mm = m.copy()
                mm[window.start + k] *= np.exp(dz)
                p = _peak_from(f, mm, window, curve)
                if p is not None:
                    variance += (sigma * (p - centre) / h) ** 2
        u_noise = math.sqrt(variance)
        u = math.hypot(u_noise, u_window)
        peak_value = float(value(np.array([centre]), fit.evaluate(np.array([centre])))[0])
        if curve == "power":
            peak_value *= 0.5 * curves.nominal_velocity_m_s**2
        out.append(PeakEstimate(curve, centre, COVERAGE_FACTOR * u, peak_value, "sdof-fit",
                                u_noise, u_window, float(f[i]), n_pts))
    if curve == "power":
        return tuple(p if p.method == "sdof-fit" else PeakEstimate(
            p.curve, p.frequency_hz, p.uncertainty_hz,
            p.value * 0.5 * curves.nominal_velocity_m_s**2, p.method, p.noise_hz, p.window_hz,
            p.step_frequency_hz, p.points) for p in out)
    return tuple(out)


# --- model -------------------------------------------------------------------------------
def model_curves(damper: Damper, frequency_hz: np.ndarray, nominal_velocity_m_s: float
                 ) -> ModelCurves:
    """Linear impedance and power of a damper model, with its |Z| and power peaks.

    The peaks are located on a fine logarithmic grid (4000 points) and refined by a bounded
    scalar search; their uncertainty is the search tolerance (negligible).
    """
    from .response import frequency_response, impedance

    f = np.asarray(frequency_hz, dtype=float)
    r = frequency_response(damper, f)
    z = impedance(r)
    fine = np.geomspace(f.min(), f.max(), 4000)
    zf = impedance(frequency_response(damper, fine))
    peaks = []
    curves: tuple[tuple[Curve, np.ndarray], ...] = (("impedance", np.abs(zf)),
                                                    ("power", zf.real))
    for curve, y in curves:
        logy = np.log(np.maximum(y, max(float(y.max()) * 1e-9, np.finfo(float).tiny)))
        idx, _ = find_peaks(logy, prominence=MIN_PROMINENCE_LOG)
        for i in idx:
            def minus(x: float, curve: str = curve) -> float:
                zz = impedance(frequency_response(damper, np.array([x])))[0]
                return -(abs(zz) if curve == "impedance" else zz.real)

            res = minimize_scalar(minus, bounds=(fine[i - 1], fine[i + 1]), method="bounded",
                                  options={"xatol": 1e-10 * fine[i]})
            value = -float(res.fun)
            if curve == "power":
                value *= 0.5 * nominal_velocity_m_s**2
            peaks.append(PeakEstimate(curve, float(res.x), 0.0, value, "model", 0.0, 0.0,
                                      float(fine[i]), 0))
    return ModelCurves(damper.name, f, z, 0.5 * z.real * nominal_velocity_m_s**2,
                       tuple(sorted(peaks, key=lambda p: (p.curve, p.frequency_hz))))


# --- inputs ------------------------------------------------------------------------------
def parse_declared(text: str) -> tuple[float, ...]:
    """Declared resonance frequencies from ``"8.2,15,41"`` [Hz].

    Raises
    ------
    InputError
        An entry that is not a positive number, or a repeated one.
    """
    values = []
    for k, part in enumerate(text.split(","), start=1):
        part = part.strip()
        try:
            value = float(part)
        except ValueError:
            raise InputError(f"declared frequency {k} is not a number: '{part}'",
                             field="--declared") from None
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"declared frequency {k} must be positive, not {part}",
                             field="--declared")
        if value in values:
            raise InputError(f"declared frequency {part} Hz given twice", field="--declared")
        values.append(value)
    return tuple(sorted(values))


def load_minimum_power(path: str | Path) -> MinimumPower:
    """Read a minimum-power curve: CSV with ``frequency_hz`` and ``power_W`` (or
    ``min_power_W``) columns, frequencies strictly increasing, powers positive.

    Raises
    ------
    RecordingError
        Naming the file, line and column.
    """
    table = read_table(path)
    src = table.source
    fcol = "frequency_hz"
    pcol = next((c for c in ("min_power_W", "power_W") if c in table.header), None)
    if fcol not in table.header:
        raise RecordingError("missing required column", file=src, line=table.header_line,
                             column=fcol)
    if pcol is None:
        raise RecordingError("missing required column (or 'power_W')", file=src,
                             line=table.header_line, column="min_power_W")
    if len(table.rows) < 2:
        raise RecordingError("a minimum-power curve needs at least 2 rows", file=src,
                             line=table.header_line)
    fi, pi = table.header.index(fcol), table.header.index(pcol)
    f: list[float] = []
    p: list[float] = []
    for line, cells in table.rows:
        fv = table.number(line, fcol, cells[fi])
        pv = table.number(line, pcol, cells[pi])
        if fv <= 0:
            raise RecordingError(f"frequency must be positive, not {cells[fi]}", file=src,
                                 line=line, column=fcol)
        if pv <= 0:
            raise RecordingError(f"minimum power must be positive, not {cells[pi]}", file=src,
                                 line=line, column=pcol)
        if f and fv <= f[-1]:
            raise RecordingError(f"frequencies must increase: {cells[fi]} after {f[-1]:g}",
                                 file=src, line=line, column=fcol)
        f.append(fv)
        p.append(pv)
    return MinimumPower(np.array(f), np.array(p), src)


# --- evaluation --------------------------------------------------------------------------
def _declared_checks(declared: Sequence[float], peaks: Sequence[PeakEstimate],
                     tolerance: float) -> list[Check]:
    checks = []
    for k, fd in enumerate(declared, start=1):
        requirement = f"{fd:g} Hz ± {tolerance:g} %"
        if not peaks:
            checks.append(Check(f"resonance {k}", requirement, "no |Z| peak found", False,
                                declared_hz=fd))
            continue
        nearest = min(peaks, key=lambda p: abs(math.log(p.frequency_hz / fd)))
        dev = 100.0 * (nearest.frequency_hz / fd - 1.0)
        checks.append(Check(
            f"resonance {k}", requirement,
            f"{nearest.frequency_hz:.3f} ± {nearest.uncertainty_hz:.3f} Hz ({dev:+.1f} %)",
            abs(dev) <= tolerance, declared_hz=fd, measured_hz=nearest.frequency_hz,
            uncertainty_hz=nearest.uncertainty_hz, deviation_percent=dev))
    return checks


def _power_check(curves: CharacteristicCurves, minimum: MinimumPower) -> Check:
    need = minimum.at(curves.frequency_hz)
    inside = np.isfinite(need)
    if not np.any(inside):
        return Check("power", f"≥ minimum curve ({Path(minimum.source or '').name})",
                     "no step inside the curve's frequency range", False)
    have = curves.power_at_nominal_W
    ratio = np.where(inside, have / np.where(inside, need, 1.0), np.inf)
    worst = int(np.argmin(ratio))
    failing = int(np.count_nonzero(ratio < 1.0))
    return Check(
        "power", f"≥ minimum at {curves.nominal_velocity_m_s:g} m/s "
                 f"({minimum.frequency_hz[0]:g}–{minimum.frequency_hz[-1]:g} Hz)",
        f"worst {have[worst]:.3g} W vs {need[worst]:.3g} W at {curves.frequency_hz[worst]:.2f} "
        f"Hz ({100 * (ratio[worst] - 1):+.0f} %); {failing} of {int(inside.sum())} steps below",
        failing == 0)


def _velocity_check(curves: CharacteristicCurves, tolerance: float) -> Check:
    dev = curves.velocity_deviation_percent
    worst = int(np.argmax(np.abs(dev)))
    return Check("velocity", f"{curves.nominal_velocity_m_s:g} m/s ± {tolerance:g} % at "
                             "every step",
                 f"{curves.velocity_amp_m_s.min():.4g}–{curves.velocity_amp_m_s.max():.4g} m/s "
                 f"(worst {dev[worst]:+.1f} % at {curves.frequency_hz[worst]:.2f} Hz)",
                 bool(np.all(np.abs(dev) <= tolerance)))


def evaluate_characteristic(
    rec: SteppedSine,
    *,
    declared_hz: Sequence[float] = (),
    tolerance_percent: float = DEFAULT_TOLERANCE_PERCENT,
    minimum_power: MinimumPower | None = None,
    model: Damper | None = None,
    nominal_velocity_m_s: float | None = None,
    velocity_tolerance_percent: float = DEFAULT_VELOCITY_TOLERANCE_PERCENT,
) -> CharacteristicResult:
    """Evaluate a damper characteristic test.

    Parameters
    ----------
    rec : SteppedSine
        Shaker recording with the clamp force.
    declared_hz : sequence of float
        Declared resonance frequencies [Hz].
    tolerance_percent : float
        Allowed deviation of a measured resonance from the declared one [%].
    minimum_power : MinimumPower, optional
        Specified minimum power at the nominal velocity.
    model : Damper, optional
        Its linear impedance and power are shown beside the measured ones.
    nominal_velocity_m_s : float, optional
        Default: the median velocity held.
    velocity_tolerance_percent : float
        Allowed deviation of the velocity held from the nominal level [%].

    Returns
    -------
    CharacteristicResult
    """
    for name, value in (("tolerance", tolerance_percent),
                        ("velocity tolerance", velocity_tolerance_percent)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"{name} must be a positive percentage, not {value}",
                             field=name.replace(" ", "_"))
    curves, notes = characteristic_curves(rec, nominal_velocity_m_s)
    z_peaks = resonance_peaks(curves, "impedance")
    p_peaks = resonance_peaks(curves, "power")
    checks = _declared_checks(declared_hz, z_peaks, tolerance_percent)
    if minimum_power is not None:
        checks.append(_power_check(curves, minimum_power))
    checks.append(_velocity_check(curves, velocity_tolerance_percent))
    model_part = None
    if model is not None:
        model_part = model_curves(model, curves.frequency_hz, curves.nominal_velocity_m_s)
    return CharacteristicResult(curves, z_peaks, p_peaks, tuple(checks), minimum_power,
                                model_part, tolerance_percent, velocity_tolerance_percent,
                                tuple(notes), tuple(sorted(declared_hz)))
