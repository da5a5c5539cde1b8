"""Small files of every format cut at every byte: refused with a RecordingError, never a
crash; TDMS and UFF files cut inside a segment or data set are always refused."""

from __future__ import annotations

from collections import Counter

import pytest

from sbcore.errors import RecordingError
from sbcore.recordings import load_recording
from sbcore.recordings.uff import uff_truncation

from .corpus import truncations


def _tdms_boundaries(data: bytes) -> set[int]:
    """Byte offsets where a TDMS segment ends (a cut there leaves whole segments)."""
    ends, position = {0}, 0
    while position + 28 <= len(data):
        position += 28 + int.from_bytes(data[position + 12:position + 20], "little")
        ends.add(position)
    return ends


def _csv_cut_keeps_every_field(cut: bytes, full: bytes) -> bool:
    """True when a CSV cut leaves every field of its last row: it ends on a row boundary, or
    inside the row's last number (a shorter number is still a number, so that cut cannot be
    detected).  A cut that drops whole fields of a row must be refused."""
    lines, full_lines = cut.rstrip(b"\r\n").splitlines(), full.splitlines()
    if not lines:
        return True

    def fields(line: bytes) -> int:
        return sum(line.count(d) for d in (b",", b";", b"\t"))

    return fields(lines[-1]) == fields(full_lines[len(lines) - 1])


def test_every_truncation_is_refused_or_whole(tmp_path):
    outcomes: Counter[tuple[str, str]] = Counter()
    escaped = []
    accepted_cut = []
    boundaries: dict[str, set[int]] = {}
    sources = {"steppedsine csv": "src.csv", "time-history csv": "src_th.csv"}
    for kind, path, n, size in truncations(tmp_path):
        if kind == "tdms" and kind not in boundaries:
            boundaries[kind] = _tdms_boundaries((tmp_path / "src.tdms").read_bytes())
        try:
            load_recording(path)
        except RecordingError:
            outcomes[kind, "refused"] += 1
            continue
        except Exception as exc:  # noqa: BLE001 - the defect this test looks for
            escaped.append((kind, n, repr(exc)[:120]))
            continue
        outcomes[kind, "read"] += 1
        data = path.read_bytes()
        whole = (n in boundaries[kind] if kind == "tdms" else
                 data.rstrip().endswith(b"-1") if kind.startswith("uff") else
                 _csv_cut_keeps_every_field(data, (tmp_path / sources[kind]).read_bytes()))
        if not whole:
            accepted_cut.append((kind, n, size))
    assert not escaped, escaped[:10]
    assert not accepted_cut, accepted_cut[:10]
    kinds = {k for k, _ in outcomes}
    assert kinds == {"steppedsine csv", "time-history csv", "tdms", "uff 58 frf", "uff 58 time"}
    total = sum(outcomes.values())
    assert total > 7000  # every byte of five small files
    # a cut file is almost always refused; the rest end on a row / segment / data set
    assert sum(v for (k, o), v in outcomes.items() if o == "refused") > 0.9 * total


def test_uff_truncation_names_the_open_data_set():
    text = b"    -1\n    58\nheader\n  1.0e+00  2.0e+00\n    -1\n    -1\n    58\n  -1.1"
    assert "line 6" in uff_truncation(text)
    assert uff_truncation(text[: text.index(b"    -1\n    -1") + 7]) is None
    # "  -1" cut from "  -1.10e+00" is not the closing line
    assert uff_truncation(b"    -1\n    58\n  -1") is not None


def test_tdms_cut_inside_a_segment_is_refused_with_the_reason(tmp_path):
    from .corpus import small_steps, write_tdms

    path = tmp_path / "run.tdms"
    write_tdms(small_steps(), path)
    data = path.read_bytes()
    cut = tmp_path / "cut.tdms"
    cut.write_bytes(data[:-5])
    with pytest.raises(RecordingError, match="truncated TDMS file: segment 3 .* declares"):
        load_recording(cut)
    unfinished = bytearray(data)
    unfinished[12:20] = b"\xff" * 8  # the lead-in a crashed writer leaves
    cut.write_bytes(bytes(unfinished))
    with pytest.raises(RecordingError, match="never completed"):
        load_recording(cut)
