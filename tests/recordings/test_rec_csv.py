"""Stepped-sine CSV loader and writer: good files, real-export quirks, round trips."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.errors import RecordingError
from sbcore.recordings import (
    SteppedSine,
    format_steppedsine,
    load_steppedsine,
    parse_steppedsine,
    save_steppedsine,
)

from .conftest import GOOD


def test_good_file_loads_exactly(write):
    rec = load_steppedsine(write(GOOD))
    np.testing.assert_array_equal(rec.frequency_hz, [5.0, 5.25, 5.5])
    np.testing.assert_array_equal(rec.base_acc_amp_m_s2, [0.4935, 0.5441, 0.5971])
    assert rec.channel_names == ("acc1", "acc2")
    np.testing.assert_array_equal(rec.amplitude_m_s2("acc1"), [0.5281, 0.5881, 0.6581])
    np.testing.assert_array_equal(rec.phase_deg("acc2"), [-3.40, -3.60, -3.90])
    expected = 0.5281 * np.exp(1j * np.deg2rad(-1.52))
    assert rec.channels["acc1"][0] == pytest.approx(expected, rel=1e-15)
    assert abs(rec.force[0]) == pytest.approx(0.901)
    assert np.rad2deg(np.angle(rec.force[0])) == pytest.approx(178.2)
    assert rec.test == "cam" and rec.eccentricity_mm == 0.5
    assert rec.metadata == {"rig": "cam machine 2"}
    assert rec.sweep_direction == "up"
    assert rec.notes == ()
    assert rec.source.endswith("rec.csv")


def test_sweep_down_loads_as_sweep_down(write):
    lines = GOOD.splitlines()
    text = "\n".join(lines[:5] + lines[:4:-1]) + "\n"
    rec = load_steppedsine(write(text))
    assert rec.sweep_direction == "down"
    np.testing.assert_array_equal(rec.frequency_hz, [5.5, 5.25, 5.0])
    np.testing.assert_array_equal(rec.amplitude_m_s2("acc1"), [0.6581, 0.5881, 0.5281])


def test_column_order_is_free(write):
    text = ("# test: shaker\n"
            "acc2_phase_deg,frequency_hz,acc2_amp_m_s2,base_acc_amp_m_s2\n"
            "-3,5,0.6,0.5\n-4,6,0.7,0.6\n")
    rec = load_steppedsine(write(text))
    assert rec.channel_names == ("acc2",) and rec.force is None
    np.testing.assert_array_equal(rec.phase_deg("acc2"), [-3.0, -4.0])
    assert any("format" in n for n in rec.notes)


def test_real_export_quirks_bom_crlf_semicolon_decimal_comma(write):
    european = GOOD.replace(",", ";").replace(".", ",").replace("\n", "\r\n")
    european = european.replace("machine 2", "machine 2").replace("eccentricity_mm: 0,5",
                                                                     "eccentricity_mm: 0,5")
    rec = load_steppedsine(write(b"\xef\xbb\xbf" + european.encode("utf-8")))
    assert rec == load_steppedsine(write(GOOD, "plain.csv"))
    assert any("decimal point" in n for n in rec.notes)


def test_utf16_and_latin1_and_trailing_separators(write):
    rec = load_steppedsine(write(GOOD.encode("utf-16")))
    assert rec == load_steppedsine(write(GOOD, "plain.csv"))
    latin = GOOD.replace("cam machine 2", "Prüfstand").encode("latin-1")
    rec = load_steppedsine(write(latin, "latin.csv"))
    assert rec.metadata["rig"] == "Prüfstand" and any("Latin-1" in n for n in rec.notes)
    trailing = "\n".join(line + ("," if not line.startswith("#") else "")
                         for line in GOOD.splitlines()) + "\n"
    assert load_steppedsine(write(trailing, "trail.csv")) == load_steppedsine(
        write(GOOD, "plain2.csv"))


def test_extra_columns_are_ignored_and_named(write):
    text = ("# format: sbcore-steppedsine/1\n# test: shaker\n"
            "frequency_hz,temperature_C,base_acc_amp_m_s2,acc1_amp_m_s2,acc1_phase_deg,comment\n"
            "5,21.5,0.5,0.6,-1,ok\n6,21.6,0.6,0.7,-2,\n")
    rec = load_steppedsine(write(text))
    assert rec.channel_names == ("acc1",)
    assert any("'temperature_C'" in n and "'comment'" in n for n in rec.notes)


def test_missing_test_and_eccentricity_are_assumed_and_said(write):
    f = np.array([5.0, 6.0, 7.0, 8.0])
    base = 0.4e-3 * (2 * np.pi * f) ** 2
    rows = "".join(f"{float(fi)!r},{float(bi)!r},{float(bi)!r},0.0\n" for fi, bi in zip(f, base, strict=True))
    rec = load_steppedsine(write("frequency_hz,base_acc_amp_m_s2,acc1_amp_m_s2,acc1_phase_deg\n"
                                 + rows))
    assert rec.test == "cam"
    assert rec.eccentricity_mm == pytest.approx(0.4)
    assert any("eccentricity" in n for n in rec.notes)
    rec = load_steppedsine(write("# test: cam\nfrequency_hz,base_acc_amp_m_s2,acc1_amp_m_s2,"
                                 "acc1_phase_deg\n" + rows, "cam.csv"))
    assert rec.eccentricity_mm == pytest.approx(0.4)
    assert any("assumed 0.4 mm" in n for n in rec.notes)
    shaker = "frequency_hz,base_acc_amp_m_s2,acc1_amp_m_s2,acc1_phase_deg\n5,1,1,0\n6,1,1,0\n"
    rec = load_steppedsine(write(shaker, "shaker.csv"))
    assert rec.test == "shaker" and rec.eccentricity_mm is None
    assert any("assumed 'shaker'" in n for n in rec.notes)


def test_save_then_load_is_bit_exact(tmp_path):
    rng = np.random.default_rng(1)
    n = 40
    f = np.sort(rng.uniform(3, 30, n))[::-1]
    channels = {"acc1": rng.normal(size=n) + 1j * rng.normal(size=n),
                "tip": rng.normal(size=n) * 1e-7 + 1j * rng.normal(size=n)}
    rec = SteppedSine(f, rng.uniform(0.1, 30, n), channels,
                      force=rng.normal(size=n) + 1j * rng.normal(size=n), test="shaker",
                      eccentricity_mm=None, metadata={"operator": "A. N. Other"})
    path = tmp_path / "out.csv"
    save_steppedsine(rec, path)
    back = load_steppedsine(path)
    np.testing.assert_array_equal(back.frequency_hz, rec.frequency_hz)
    np.testing.assert_array_equal(back.base_acc_amp_m_s2, rec.base_acc_amp_m_s2)
    for name in rec.channel_names:
        np.testing.assert_array_equal(back.amplitude_m_s2(name), rec.amplitude_m_s2(name))
        np.testing.assert_array_equal(back.phase_deg(name), rec.phase_deg(name))
        np.testing.assert_allclose(back.channels[name], rec.channels[name], rtol=1e-15,
                                   atol=0)
    assert back.sweep_direction == "down"
    assert back.metadata == rec.metadata and back.test == "shaker"
    save_steppedsine(back, tmp_path / "again.csv")
    again = load_steppedsine(tmp_path / "again.csv")
    assert again == back
    assert (tmp_path / "again.csv").read_text() == path.read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["again.csv", "out.csv"]


def test_load_save_load_equal_for_foreign_file(write, tmp_path):
    first = load_steppedsine(write(GOOD))
    save_steppedsine(first, tmp_path / "copy.csv")
    second = load_steppedsine(tmp_path / "copy.csv")
    assert second == first
    for name in first.channel_names:
        np.testing.assert_array_equal(second.channels[name], first.channels[name])
    np.testing.assert_array_equal(second.force, first.force)


def test_format_text_shape():
    rec = parse_steppedsine(GOOD)
    text = format_steppedsine(rec)
    lines = text.splitlines()
    assert lines[0] == "# format: sbcore-steppedsine/1"
    assert lines[1] == "# test: cam" and lines[2] == "# eccentricity_mm: 0.5"
    assert lines[4].startswith("frequency_hz,base_acc_amp_m_s2,acc1_amp_m_s2,acc1_phase_deg")
    assert lines[5] == "5.0,0.4935,0.5281,-1.52,0.6127,-3.4,0.901,178.2"


def test_equality_detects_a_change():
    rec = parse_steppedsine(GOOD)
    from dataclasses import replace

    other = replace(rec, channels={**rec.channels, "acc1": rec.channels["acc1"] * 1.001})
    assert other != rec
    assert not np.array_equal(other.amplitude_m_s2("acc1"), rec.amplitude_m_s2("acc1"))
    assert replace(rec, notes=("x",)) == rec


def test_arrays_are_read_only():
    rec = parse_steppedsine(GOOD)
    with pytest.raises(ValueError):
        rec.frequency_hz[0] = 1.0
    with pytest.raises(ValueError):
        rec.channels["acc1"][0] = 1.0


def test_constructor_refuses_bad_arrays():
    with pytest.raises(RecordingError, match="strictly"):
        SteppedSine([1.0, 1.0], [1.0, 1.0], {"a": [1, 1]})
    with pytest.raises(RecordingError, match="> 0"):
        SteppedSine([1.0, 2.0], [1.0, 0.0], {"a": [1, 1]})
    with pytest.raises(RecordingError, match="channel name"):
        SteppedSine([1.0, 2.0], [1.0, 1.0], {"a b": [1, 1]})
