"""The :class:`SteppedSine` recording: one row per excitation frequency step.

Phase convention: ``a(t) = A cos(w t + phi)`` with ``phi`` relative to the base (clamp)
acceleration; a channel is stored as the complex amplitude ``A e^{i phi}``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..errors import RecordingError
from ..limits import MAX_MAGNITUDE, MIN_POSITIVE
from . import derived

__all__ = ["FORMAT", "RESERVED_METADATA", "SteppedSine", "TestKind", "polar_to_complex"]

FORMAT = "sbcore-steppedsine/1"
RESERVED_METADATA = ("format", "test", "eccentricity_mm")
TestKind = Literal["cam", "shaker"]

_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_.\-]*$")
_BAD_NAME_CHARS = set(",;\t\"'\n\r#") | {" "}

Polar = tuple[np.ndarray, np.ndarray]


def polar_to_complex(amplitude: np.ndarray, phase_deg: np.ndarray) -> np.ndarray:
    """Complex amplitude ``A e^{i phi}`` from amplitude and phase [deg]."""
    return np.asarray(amplitude, dtype=float) * np.exp(1j * np.deg2rad(np.asarray(phase_deg,
                                                                                 dtype=float)))


def _complex_to_polar(values: np.ndarray) -> Polar:
    return _frozen(np.abs(values), float), _frozen(np.rad2deg(np.angle(values)), float)


def _frozen(values: object, dtype: type) -> np.ndarray:
    array = np.array(values, dtype=dtype, copy=True)
    array.setflags(write=False)
    return array


def _checked_polar(name: str, values: np.ndarray, polar: Polar | None) -> Polar:
    """Keep the exact (amplitude, phase) pair when it still describes ``values``."""
    if polar is not None:
        amplitude, phase = (np.asarray(p, dtype=float) for p in polar)
        if amplitude.shape == values.shape == phase.shape and np.array_equal(
                polar_to_complex(amplitude, phase), values):
            return _frozen(amplitude, float), _frozen(phase, float)
    return _complex_to_polar(values)


@dataclass(frozen=True, eq=False)
class SteppedSine:
    """A stepped-sine recording (``sbcore-steppedsine/1``).

    Parameters
    ----------
    frequency_hz : ndarray, shape (n,)
        Excitation frequency of each step [Hz], in sweep order (strictly monotonic).
    base_acc_amp_m_s2 : ndarray, shape (n,)
        Peak amplitude of the fundamental of the clamp (reference) acceleration [m/s^2], > 0.
    channels : dict[str, ndarray of complex, shape (n,)]
        Sensor name -> complex amplitude ``A e^{i phi}`` of its absolute acceleration [m/s^2],
        phase relative to the base acceleration.
    force : ndarray of complex, shape (n,), optional
        Force the exciter applies to the clamp [N], same phase reference.
    test : {"cam", "shaker"}
        Cam rig (constant base displacement amplitude) or shaker.
    eccentricity_mm : float, optional
        Cam eccentricity = base displacement amplitude [mm].
    metadata : dict[str, str]
        Other ``# key: value`` comments of the file (not format, test, eccentricity_mm).
    source : str, optional
        File it was read from.
    notes : tuple[str, ...]
        What the reader had to assume (plain words), e.g. a derived eccentricity.
    polar : dict[str, (ndarray, ndarray)], optional
        Exact (amplitude, phase_deg) of each channel as read; kept so that writing the file
        back reproduces the numbers bit for bit.  Ignored (recomputed) when it no longer
        matches ``channels``.
    force_polar : (ndarray, ndarray), optional
        The same for ``force``.
    header_line : int, optional
        Line of the column header in ``source`` (for messages).

    Notes
    -----
    Equality (``==``) compares the data, the test, the eccentricity and the metadata
    exactly; ``source``, ``notes`` and ``header_line`` are not compared.
    """

    frequency_hz: np.ndarray
    base_acc_amp_m_s2: np.ndarray
    channels: dict[str, np.ndarray]
    force: np.ndarray | None = None
    test: TestKind = "shaker"
    eccentricity_mm: float | None = None
    metadata: dict[str, str] = field(default_factory=dict)
    source: str | None = None
    notes: tuple[str, ...] = ()
    polar: dict[str, Polar] | None = field(default=None, repr=False)
    force_polar: Polar | None = field(default=None, repr=False)
    header_line: int | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        where = {"file": self.source}
        freq = _frozen(self.frequency_hz, float)
        base = _frozen(self.base_acc_amp_m_s2, float)
        if freq.ndim != 1 or freq.size == 0:
            raise RecordingError("frequency_hz must be a non-empty 1-D array", **where)
        n = freq.size
        if base.shape != (n,):
            raise RecordingError(f"base_acc_amp_m_s2 has shape {base.shape}, expected ({n},)",
                                 **where)
        if not (np.all(np.isfinite(freq)) and np.all(freq > 0)):
            raise RecordingError("frequencies must be finite and positive", **where,
                                 column="frequency_hz")
        steps = np.diff(freq)
        if n > 1 and not (np.all(steps > 0) or np.all(steps < 0)):
            raise RecordingError("frequencies must be strictly increasing or strictly "
                                 "decreasing", **where, column="frequency_hz")
        if not (np.all(np.isfinite(base)) and np.all(base > 0)):
            raise RecordingError("base acceleration amplitudes must be finite and > 0", **where,
                                 column="base_acc_amp_m_s2")
        for column, values in (("frequency_hz", freq), ("base_acc_amp_m_s2", base)):
            if not (np.min(values) >= MIN_POSITIVE and np.max(values) <= MAX_MAGNITUDE):
                raise RecordingError(f"values out of range: at least {MIN_POSITIVE:g} and at "
                                     f"most {MAX_MAGNITUDE:g}", **where, column=column)
        channels: dict[str, np.ndarray] = {}
        polar_in = dict(self.polar or {})
        polar: dict[str, Polar] = {}
        for name, values in dict(self.channels).items():
            if not isinstance(name, str) or not name or set(name) & _BAD_NAME_CHARS:
                raise RecordingError(f"invalid channel name {name!r} (no spaces, quotes, "
                                     "separators or '#')", **where)
            array = _frozen(values, complex)
            if array.shape != (n,) or not np.all(np.isfinite(array)):
                raise RecordingError(f"channel '{name}' must be {n} finite complex values",
                                     **where)
            if np.max(np.abs(array)) > MAX_MAGNITUDE:
                raise RecordingError(f"channel '{name}' out of range (magnitude at most "
                                     f"{MAX_MAGNITUDE:g})", **where)
            channels[name] = array
            polar[name] = _checked_polar(name, array, polar_in.get(name))
        force = force_polar = None
        if self.force is not None:
            force = _frozen(self.force, complex)
            if force.shape != (n,) or not np.all(np.isfinite(force)):
                raise RecordingError(f"force must be {n} finite complex values", **where)
            if np.max(np.abs(force)) > MAX_MAGNITUDE:
                raise RecordingError(f"force out of range (magnitude at most "
                                     f"{MAX_MAGNITUDE:g})", **where)
            force_polar = _checked_polar("force", force, self.force_polar)
        if self.test not in ("cam", "shaker"):
            raise RecordingError(f"test must be 'cam' or 'shaker', not {self.test!r}", **where,
                                 field="test")
        ecc = self.eccentricity_mm
        if ecc is not None:
            ecc = float(ecc)
            if not (math.isfinite(ecc) and MIN_POSITIVE <= ecc <= MAX_MAGNITUDE):
                raise RecordingError(f"eccentricity_mm must be a positive number, not {ecc}",
                                     **where, field="eccentricity_mm")
        metadata: dict[str, str] = {}
        for key, value in dict(self.metadata).items():
            if not isinstance(key, str) or not _KEY.match(key) or key in RESERVED_METADATA:
                raise RecordingError(f"invalid metadata key {key!r}", **where)
            text = str(value).strip().rstrip(",;\t ")
            if "\n" in text or "\r" in text:
                raise RecordingError(f"metadata '{key}' must fit on one line", **where)
            metadata[key] = text
        for name, value in (("frequency_hz", freq), ("base_acc_amp_m_s2", base),
                            ("channels", channels), ("force", force), ("eccentricity_mm", ecc),
                            ("metadata", metadata), ("notes", tuple(self.notes)),
                            ("polar", polar), ("force_polar", force_polar)):
            object.__setattr__(self, name, value)

    # --- comparison -----------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        if not isinstance(other, SteppedSine):
            return NotImplemented

        def same(a: np.ndarray | None, b: np.ndarray | None) -> bool:
            return (a is None and b is None) or (
                a is not None and b is not None and np.array_equal(a, b))

        return (same(self.frequency_hz, other.frequency_hz)
                and same(self.base_acc_amp_m_s2, other.base_acc_amp_m_s2)
                and list(self.channels) == list(other.channels)
                and all(same(self.channels[k], other.channels[k]) for k in self.channels)
                and all(same(self.polar[k][i], other.polar[k][i])
                        for k in self.channels for i in (0, 1))
                and same(self.force, other.force)
                and self.test == other.test and self.eccentricity_mm == other.eccentricity_mm
                and self.metadata == other.metadata)

    __hash__ = None  # type: ignore[assignment]

    # --- basic views ----------------------------------------------------------------
    @property
    def n_steps(self) -> int:
        """Number of frequency steps."""
        return int(self.frequency_hz.size)

    def __len__(self) -> int:
        return self.n_steps

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Sensor names, in file order."""
        return tuple(self.channels)

    @property
    def sweep_direction(self) -> Literal["up", "down"]:
        """``"up"`` for increasing frequencies (or a single step), ``"down"`` otherwise."""
        return "down" if self.n_steps > 1 and self.frequency_hz[1] < self.frequency_hz[0] else "up"

    @property
    def omega_rad_s(self) -> np.ndarray:
        """Circular frequency of each step [rad/s]."""
        return derived.omega_rad_s(self.frequency_hz)

    def amplitude_m_s2(self, name: str) -> np.ndarray:
        """Amplitude of a channel [m/s^2], exactly as read/written."""
        return self.polar[self._name(name)][0]

    def phase_deg(self, name: str) -> np.ndarray:
        """Phase of a channel relative to the base acceleration [deg], exactly as read/written."""
        return self.polar[self._name(name)][1]

    def _name(self, name: str) -> str:
        if name not in self.channels:
            raise KeyError(f"no channel '{name}' in the recording (channels: "
                           f"{', '.join(self.channels) or 'none'})")
        return name

    # --- derived quantities ---------------------------------------------------------
    def transmissibility(self, name: str) -> np.ndarray:
        """Complex transmissibility sensor / base acceleration (the paper's P_aa, dimensionless)."""
        return derived.transmissibility(self.channels[self._name(name)], self.base_acc_amp_m_s2)

    def force_per_base_acceleration(self) -> np.ndarray:
        """Complex clamp force per unit base acceleration [N per m/s^2] (apparent mass).

        Raises
        ------
        RecordingError
            The recording has no force channel.
        """
        return derived.transmissibility(self._force(), self.base_acc_amp_m_s2)

    def _force(self) -> np.ndarray:
        if self.force is None:
            raise RecordingError("the recording has no force channel (force_amp_N)",
                                 file=self.source)
        return self.force

    def base_velocity_m_s(self) -> np.ndarray:
        """Complex base velocity ``v0 = a0 / (i w)`` [m/s]."""
        return derived.base_velocity_m_s(self.frequency_hz, self.base_acc_amp_m_s2)

    def base_displacement_amp_m(self) -> np.ndarray:
        """Base displacement amplitude ``|a0| / w**2`` [m] of each step."""
        return derived.base_displacement_amp_m(self.frequency_hz, self.base_acc_amp_m_s2)

    def impedance_N_s_m(self) -> np.ndarray:
        """Complex mechanical impedance ``Z = F / v0`` [N s/m] (needs the force channel)."""
        return derived.impedance_N_s_m(self.frequency_hz, self.base_acc_amp_m_s2, self._force())

    def dissipated_power_W(self) -> np.ndarray:
        """Power ``1/2 Re(F conj(v0))`` [W] fed into the damper (needs the force channel)."""
        return derived.dissipated_power_W(self.frequency_hz, self.base_acc_amp_m_s2,
                                          self._force())
