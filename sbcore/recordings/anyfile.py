"""Open any recording the lab produces: the reader is chosen from the file.

Stepped-sine CSV (``sbcore-steppedsine/1``), UFF 58 transmissibility, and time histories
(``sbcore-timehistory/1`` CSV, a folder of them, NI TDMS, UFF 58 time data), which are
reduced to a stepped-sine recording on the way in.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import RecordingError
from ._table import read_text
from .csvfile import check_against, load_steppedsine
from .steppedsine import SteppedSine
from .timefiles import load_timehistory
from .timehistory import StepQuality
from .uff import load_steppedsine_uff, read_uff_sets

if TYPE_CHECKING:
    from ..model import Damper

__all__ = ["RECORDING_SUFFIXES", "load_recording", "load_recording_with_quality"]

#: file endings of the recordings :func:`load_recording` reads (and folders of time histories)
RECORDING_SUFFIXES = (".csv", ".txt", ".uff", ".unv", ".tdms")


def _is_timehistory_csv(path: Path) -> bool:

    text, _ = read_text(path)
    for line in text.split("\n"):
        stripped = line.strip()
        if stripped.startswith("#"):
            if "sbcore-timehistory" in stripped:
                return True
            continue
        if stripped:
            return "time_s" in stripped and "base_acc_amp_m_s2" not in stripped
    return False


def load_recording_with_quality(
    path: str | Path, damper: Damper | None = None
) -> tuple[SteppedSine, tuple[StepQuality, ...]]:
    """Load a stepped-sine CSV or UFF file, or reduce a time-history file/folder.

    Returns the recording and, for time histories, the quality of each step.  The one
    loader of the command line and the GUI: a missing path, an unknown file type or a
    file that is not text is a :class:`~sbcore.errors.RecordingError` naming the file.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if not path.exists():
        raise RecordingError("no such file or folder", file=str(path))
    if path.is_file() and suffix not in RECORDING_SUFFIXES:
        raise RecordingError(f"unknown recording type {path.suffix!r} (expected one of "
                             f"{', '.join(RECORDING_SUFFIXES)} or a folder of time "
                             "histories)", file=str(path))
    try:
        return _load(path, suffix, damper)
    except UnicodeDecodeError as err:
        raise RecordingError(f"not a text file ({err.reason})", file=str(path)) from err


def _load(path: Path, suffix: str, damper: Damper | None
          ) -> tuple[SteppedSine, tuple[StepQuality, ...]]:
    quality: tuple[StepQuality, ...] = ()
    if path.is_dir() or suffix == ".tdms" or (
            suffix in (".csv", ".txt") and path.is_file() and _is_timehistory_csv(path)):
        rec, quality = load_timehistory(path).reduce()
    elif suffix in (".uff", ".unv"):
        if any(s.get("func_type") == 1 for s in read_uff_sets(path)):
            rec, quality = load_timehistory(path).reduce()
        else:
            rec = load_steppedsine_uff(path)
    else:
        return load_steppedsine(path, damper), ()
    if damper is not None:
        check_against(rec, damper)
    return rec, quality




def load_recording(path: str | Path, damper: Damper | None = None) -> SteppedSine:
    """Load any supported recording as a :class:`SteppedSine`.

    Parameters
    ----------
    path : str or Path
        A stepped-sine CSV or UFF file, or a time-history CSV/folder/TDMS/UFF (reduced).
    damper : Damper, optional
        If given, every sensor channel must belong to the model.

    Raises
    ------
    RecordingError
        Naming file, line and column.
    """
    return load_recording_with_quality(path, damper)[0]
