"""Resource limits, stated once and checked before any allocation.

Hostile or mistaken input must fail with one :class:`~sbcore.errors.InputError` message,
not exhaust memory or hang.  Each limit has a default that covers every real damper and
recording by a wide margin, and can be raised (or lowered) without touching code:

=====================  ===============================  =========  ===========================
limit                  what                             default    environment variable
=====================  ===============================  =========  ===========================
``elements``           finite elements per cable        1000       ``SBCORE_MAX_ELEMENTS``
``population``         GA population size               20000      ``SBCORE_MAX_POPULATION``
``generations``        GA generations                   100000     ``SBCORE_MAX_GENERATIONS``
``frequency_points``   frequencies of one response      1000000    ``SBCORE_MAX_FREQUENCY_POINTS``
``file_mib``           size of one input file [MiB]     256        ``SBCORE_MAX_FILE_MIB``
``model_file_mib``     size of one model file [MiB]     16         ``SBCORE_MAX_MODEL_FILE_MIB``
``samples``            samples of a tolerance study     10000000   ``SBCORE_MAX_SAMPLES``
``workers``            local worker processes           256        ``SBCORE_MAX_WORKERS``
=====================  ===============================  =========  ===========================

In a program, :func:`override` changes them for a block (``with limits.override(elements=
5000): ...``).  Numbers in models and recordings must also lie in a physical range:
magnitudes at most :data:`MAX_MAGNITUDE` (1e15 in the SI unit of the field) and positive
quantities at least :data:`MIN_POSITIVE` (1e-15), so that no product of them overflows.

Input files are checked with :func:`check_input_file` before they are opened: only regular
files are read (a FIFO, a device such as ``/dev/zero`` or a socket would hang or never end),
and a file larger than the limit is refused from its size, without reading it.
"""

from __future__ import annotations

import contextlib
import os
import stat
from collections.abc import Iterator
from dataclasses import dataclass, fields, replace
from pathlib import Path

from .errors import InputError

__all__ = ["Limits", "MAX_MAGNITUDE", "MIN_POSITIVE", "check_count", "check_input_file",
           "current", "override", "read_input_bytes"]

MAX_MAGNITUDE = 1e15
MIN_POSITIVE = 1e-15

_ENV = {"elements": "SBCORE_MAX_ELEMENTS", "population": "SBCORE_MAX_POPULATION",
        "generations": "SBCORE_MAX_GENERATIONS",
        "frequency_points": "SBCORE_MAX_FREQUENCY_POINTS", "file_mib": "SBCORE_MAX_FILE_MIB",
        "model_file_mib": "SBCORE_MAX_MODEL_FILE_MIB", "samples": "SBCORE_MAX_SAMPLES",
        "workers": "SBCORE_MAX_WORKERS"}


@dataclass(frozen=True)
class Limits:
    """The resource limits (see the module docstring for the defaults).

    Attributes
    ----------
    elements : int
        Finite elements per cable (each adds two DOFs; the eigen-solution costs O(n^3)).
    population : int
        Genetic-algorithm population size.
    generations : int
        Genetic-algorithm generations.
    frequency_points : int
        Frequencies of one response evaluation (``sbcore response --points``).
    file_mib : float
        Size of one recording file [MiB].
    model_file_mib : float
        Size of one model file [MiB].
    samples : int
        Samples of a tolerance study (``sbcore study --samples``).
    workers : int
        Local worker processes of a batch run or study (``--workers``).
    """

    elements: int = 1000
    population: int = 20000
    generations: int = 100000
    frequency_points: int = 1_000_000
    file_mib: float = 256.0
    model_file_mib: float = 16.0
    samples: int = 10_000_000
    workers: int = 256


_override: Limits | None = None


def _from_environment() -> Limits:
    values = {}
    for f in fields(Limits):
        text = os.environ.get(_ENV[f.name])
        if text is None or not text.strip():
            continue
        kind = int if f.type in (int, "int") else float
        try:
            value = kind(text)
        except ValueError:
            raise InputError(f"{_ENV[f.name]}={text!r}: must be a positive number") from None
        if not value > 0 or value != value:
            raise InputError(f"{_ENV[f.name]}={text!r}: must be a positive number")
        values[f.name] = value
    return Limits(**values)


def current() -> Limits:
    """The limits in force: :func:`override`'s, else the environment's, else the defaults."""
    return _override if _override is not None else _from_environment()


@contextlib.contextmanager
def override(**changes: float) -> Iterator[Limits]:
    """Change some limits for the ``with`` block (``override(elements=5000)``)."""
    global _override
    saved = _override
    _override = replace(current(), **changes)
    try:
        yield _override
    finally:
        _override = saved


def check_count(value: int, limit_name: str, what: str, **where: object) -> None:
    """Refuse a count above the limit ``limit_name`` with a message that says how to raise it.

    Raises
    ------
    InputError
        ``value`` exceeds the limit.
    """
    limit = getattr(current(), limit_name)
    if value > limit:
        raise InputError(f"{what} {_short(value)} exceeds the limit of {limit:g} "
                         f"(raise it with {_ENV[limit_name]})", **where)  # type: ignore[arg-type]


def _short(value: float) -> str:
    text = f"{value:g}" if isinstance(value, float) else str(value)
    return text if len(text) <= 20 else f"{text[:8]}...({len(text)} digits)"


def check_input_file(path: str | os.PathLike[str], *, model: bool = False,
                     error: type[InputError] = InputError) -> os.stat_result:
    """Check that ``path`` is a regular file within the size limit, without opening it.

    Parameters
    ----------
    path : str or Path
        The file.
    model : bool
        Apply the model-file limit instead of the recording-file limit.
    error : type
        The :class:`InputError` subclass to raise.

    Returns
    -------
    os.stat_result
        The file's status.

    Raises
    ------
    InputError (or ``error``)
        Missing, a folder, a FIFO, a device or a socket, or larger than the limit.
    """
    p = Path(path)
    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise error("cannot read the file: no such file", file=p) from None
    except OSError as exc:
        raise error(f"cannot read the file ({exc.strerror or exc})", file=p) from None
    mode = st.st_mode
    if stat.S_ISDIR(mode):
        raise error("is a folder, not a file", file=p)
    if not stat.S_ISREG(mode):
        kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(mode) else
                "a character device" if stat.S_ISCHR(mode) else
                "a block device" if stat.S_ISBLK(mode) else
                "a socket" if stat.S_ISSOCK(mode) else "not a regular file")
        raise error(f"is {kind}: only regular files are read", file=p)
    name = "model_file_mib" if model else "file_mib"
    limit = getattr(current(), name)
    if st.st_size > limit * (1 << 20):
        raise error(f"file of {st.st_size / (1 << 20):.1f} MiB exceeds the limit of {limit:g} "
                    f"MiB (raise it with {_ENV[name]})", file=p)
    return st


def read_input_bytes(path: str | os.PathLike[str], *, model: bool = False,
                     error: type[InputError] = InputError) -> bytes:
    """The bytes of ``path`` after :func:`check_input_file` (regular file within the limit).

    Raises
    ------
    InputError (or ``error``)
        As :func:`check_input_file`, or the file cannot be read.
    """
    check_input_file(path, model=model, error=error)
    try:
        with open(path, "rb") as fh:
            return fh.read()
    except OSError as exc:
        raise error(f"cannot read the file ({exc.strerror or exc})", file=path) from None
    except MemoryError:
        raise error("not enough memory to read the file", file=path) from None
