"""Shared fixtures for the recordings tests: files written to tmp_path."""

from __future__ import annotations

from pathlib import Path

import pytest

GOOD = """\
# format: sbcore-steppedsine/1
# test: cam
# eccentricity_mm: 0.5
# rig: cam machine 2
frequency_hz,base_acc_amp_m_s2,acc1_amp_m_s2,acc1_phase_deg,acc2_amp_m_s2,acc2_phase_deg,force_amp_N,force_phase_deg
5.0000,0.4935,0.5281,-1.52,0.6127,-3.40,0.901,178.2
5.2500,0.5441,0.5881,-1.62,0.6927,-3.60,0.951,177.2
5.5000,0.5971,0.6581,-1.82,0.7927,-3.90,1.051,176.2
"""


@pytest.fixture
def write(tmp_path: Path):
    """Write text (or bytes) to a file in tmp_path and return its path."""

    def _write(content: str | bytes, name: str = "rec.csv") -> Path:
        path = tmp_path / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_bytes(content.encode("utf-8"))
        return path

    return _write
