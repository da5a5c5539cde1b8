"""Exports in other tools' conventions import back to the recordings they were written from
(1e-4 relative amplitude, 0.01 degree phase) — for every quantity, unit and layout of §4."""

from __future__ import annotations

import numpy as np
import pytest

from sbcore.cli import main
from sbcore.recordings import SteppedSine, load_steppedsine
from sbcore.recordings.importer import import_recording

from .conftest import at_level
from .foreign import Layout, export

LAYOUTS = {
    "testlab_semicolon_g_dB_latin1": Layout(
        reference=("acceleration", "g"), channel=("transmissibility", "dB"), delimiter=";",
        decimal=",", encoding="latin-1", units_row=True, digits=9,
        preamble=("Simcenter Testlab 2306", "Section;Run 3", "Points;49", ""),
        names={"acc1": "Point 1 °", "acc2": "Point 2 °"}),
    "xlsx_velocity_mm_s_force_re_im": Layout(
        reference=("velocity", "mm/s"), channel=("velocity", "mm/s"), force_form="cartesian",
        xlsx=True, preamble=("Shaker run", ""), units_row=True),
    "tab_utf16_displacement_rad": Layout(
        reference=("displacement", "mm"), channel=("displacement", "um"), phase_unit="rad",
        delimiter="\t", encoding="utf-16", force_unit="kN"),
    "rad_s_mm_s2_lbf_cartesian_bom": Layout(
        frequency_unit="rad/s", reference=("acceleration", "mm/s2"),
        channel=("acceleration", "mm/s2"), force_unit="lbf", force_form="cartesian",
        encoding="utf-8-sig", preamble=("# LabVIEW export", "# operator: K")),
    "ratio_cartesian_velocity_reference": Layout(
        reference=("velocity", "m/s"), channel=("transmissibility", "ratio"),
        form="cartesian", delimiter=";"),
    "g_no_phase_unit_auto_decimal_comma": Layout(
        reference=("acceleration", "g"), channel=("acceleration", "g"), phase_unit=None,
        delimiter="\t", decimal=None, digits=10),
    "displacement_reference_velocity_channels_m_s": Layout(
        reference=("displacement", "m"), channel=("velocity", "m/s"), phase_unit="rad",
        force_unit="N", force_form="cartesian"),
    "xlsx_accel_m_s2_dB_rad": Layout(
        reference=("acceleration", "m/s2"), channel=("transmissibility", "dB"),
        phase_unit="rad", xlsx=True, sheet="FRF"),
}


def assert_same(got: SteppedSine, want: SteppedSine) -> None:
    np.testing.assert_allclose(got.frequency_hz, want.frequency_hz, rtol=1e-7)
    np.testing.assert_allclose(got.base_acc_amp_m_s2, want.base_acc_amp_m_s2, rtol=1e-4)
    assert got.channel_names == want.channel_names
    pairs = [(got.channels[n], want.channels[n]) for n in want.channel_names]
    if want.force is not None:
        assert got.force is not None
        pairs.append((got.force, want.force))
    for g, w in pairs:
        np.testing.assert_allclose(np.abs(g), np.abs(w), rtol=1e-4)
        dphase = np.rad2deg(np.angle(g / w))
        assert np.max(np.abs(dphase)) < 0.01
    assert got.test == want.test
    assert got.eccentricity_mm == want.eccentricity_mm


def _decimal_comma_tab(layout: Layout) -> Layout:
    # a tab file written with decimal commas, but a map that does not say so
    from dataclasses import replace
    return replace(layout, decimal=",")


@pytest.mark.parametrize("name", sorted(LAYOUTS))
@pytest.mark.parametrize("which", ["cam", "shaker"])
def test_export_imports_back(name, which, cam, shaker, tmp_path):
    rec = cam if which == "cam" else shaker
    layout = LAYOUTS[name]
    if name.startswith("g_no_phase_unit"):
        # written with decimal commas; the map leaves 'decimal' out (auto, and noted)
        layout = _decimal_comma_tab(layout)
    path, map_path = export(rec, layout, tmp_path, name)
    if name.startswith("g_no_phase_unit"):
        import json
        data = json.loads(map_path.read_text(encoding="utf-8"))
        data.pop("decimal")
        map_path.write_text(json.dumps(data), encoding="utf-8")
    got = import_recording(path, map_path)
    assert_same(got, rec)
    if name.startswith("g_no_phase_unit"):
        assert any("decimal point" in n for n in got.notes)
        assert any("no phase_unit" in n for n in got.notes)


@pytest.mark.parametrize("quantity,unit,value", [("velocity", "m/s", 0.1),
                                                 ("velocity", "mm/s", 100.0)])
def test_reference_level_instead_of_a_column(quantity, unit, value, shaker, tmp_path):
    omega = 2 * np.pi * shaker.frequency_hz
    held = at_level(shaker, omega * 0.1)        # a controller that holds 0.1 m/s exactly
    layout = Layout(reference=None, level=(quantity, unit, value),
                    channel=("acceleration", "g"), force_form="cartesian", delimiter=";")
    path, map_path = export(held, layout, tmp_path, "dewesoft")
    got = import_recording(path, map_path)
    assert_same(got, held)
    assert any("constant velocity level" in n for n in got.notes)
    assert any("-90 deg" in n for n in got.notes)


def test_cam_reference_level_displacement(cam, tmp_path):
    omega = 2 * np.pi * cam.frequency_hz
    held = at_level(cam, omega**2 * 0.5e-3)
    layout = Layout(reference=None, level=("displacement", "mm", 0.5),
                    channel=("displacement", "mm"), phase_unit="rad")
    path, map_path = export(held, layout, tmp_path, "cam_level")
    assert_same(import_recording(path, map_path), held)


def test_command_writes_the_recording_with_its_notes(cam, tmp_path, capsys):
    path, map_path = export(cam, LAYOUTS["testlab_semicolon_g_dB_latin1"], tmp_path, "tl")
    out = tmp_path / "out.csv"
    assert main(["import", str(path), "--map", str(map_path), "--out", str(out)]) == 0
    written = load_steppedsine(out)
    assert_same(written, cam)
    text = out.read_text(encoding="utf-8")
    assert "# import_source: tl.txt" in text
    assert "# import_source_sha256: " in text
    assert "dB" in text and "x 9.80665" in text
    assert "Latin-1" in text
    assert "acc1: transmissibility" in capsys.readouterr().out


def test_command_refuses_with_exit_2_and_no_traceback(cam, tmp_path, capsys):
    path, map_path = export(cam, LAYOUTS["rad_s_mm_s2_lbf_cartesian_bom"], tmp_path, "lv")
    text = path.read_text(encoding="utf-8-sig").splitlines()
    text[5] = text[5].replace(text[5].split(",")[2], "abc", 1)
    path.write_text("\n".join(text), encoding="utf-8")
    assert main(["import", str(path), "--map", str(map_path), "--out",
                 str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert "line 6" in err and "not a number: 'abc'" in err and "Traceback" not in err
    assert not (tmp_path / "o.csv").exists()
