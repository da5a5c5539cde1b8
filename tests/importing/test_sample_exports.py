"""The bundled foreign exports (sample_data/exports) import to the recordings they were
written from, and the bundled characteristic test passes its own specification."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sbcore.characteristic import evaluate_characteristic, load_minimum_power, parse_declared
from sbcore.recordings import load_steppedsine
from sbcore.recordings.importer import import_recording

from .test_import_roundtrip import assert_same

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


@pytest.mark.parametrize("export,original", [
    ("testlab_cam_0p5mm.txt", "cam_0p5mm.csv"),
    ("spreadsheet_shaker_0p1ms.xlsx", "shaker_0p1ms.csv"),
])
def test_sample_export_imports_to_the_original(export, original):
    source = SAMPLE / "exports" / export
    map_path = source.with_name(source.name.rsplit(".", 1)[0] + ".map.json")
    got = import_recording(source, map_path)
    assert_same(got, load_steppedsine(SAMPLE / original))
    assert got.metadata["import_source"] == export


def test_sample_characteristic_passes_its_specification():
    text = (SAMPLE / "characteristic" / "declared_frequencies.txt").read_text()
    declared = parse_declared(text.strip().splitlines()[-1])
    rec = load_steppedsine(SAMPLE / "shaker_0p1ms.csv")
    result = evaluate_characteristic(
        rec, declared_hz=declared, tolerance_percent=5, nominal_velocity_m_s=0.1,
        minimum_power=load_minimum_power(SAMPLE / "characteristic" / "minimum_power.csv"))
    assert result.passed, [c for c in result.checks if not c.passed]
    assert len(result.impedance_peaks) == len(declared) == 4
    assert np.all(np.diff([p.frequency_hz for p in result.impedance_peaks]) > 0)
