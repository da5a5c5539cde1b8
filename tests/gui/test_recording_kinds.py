"""Recordings of every kind (stepped sine, UFF, time histories, folders), the quality
column, residuals from sbcore.compare, and linked frequency axes across plot pages."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from sbcore import testing as synthetic
from sbcore.compare import model_residuals
from sbcore.recordings import save_steppedsine_uff
from sbgui.panels.recordings import COLUMNS, FILE_FILTER, QUALITY_COLUMN
from sbgui.project import Project

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"
RAW = SAMPLE / "raw" / "cam_0p5mm_timehistory.csv"


def _cell(window, row: int, column: str) -> str:
    return window.recordings_panel.table.item(row, COLUMNS.index(column)).text()


def test_file_dialog_offers_every_kind() -> None:
    for pattern in ("*.csv", "*.uff", "*.unv", "*.tdms"):
        assert pattern in FILE_FILTER


def test_time_history_is_reduced_and_quality_summarised(make_window, half_model) -> None:
    window = make_window(Project(half_model))
    window.open_recordings([str(RAW)])
    assert window.last_error_dialog is None
    entry = window.project.recordings[0]
    assert entry.kind == "time history" and entry.step_quality
    assert _cell(window, 0, "data") == "time history"
    assert _cell(window, 0, "eccentricity [mm]") == "0.5"
    quality = _cell(window, 0, "quality")
    snr = min(q.snr_db for q in entry.step_quality)
    assert f"SNR ≥ {snr:.0f} dB" in quality and "distortion ≤" in quality
    assert f"of {len(entry.step_quality)} steps flagged" in quality
    tip = window.recordings_panel.table.item(0, QUALITY_COLUMN).toolTip()
    assert "acc1: noise" in tip


def test_folder_of_time_histories_by_drop(make_window, half_model, tmp_path: Path) -> None:
    folder = tmp_path / "run"
    folder.mkdir()
    shutil.copy(RAW, folder / "cam_0p5mm_timehistory.csv")
    window = make_window(Project(half_model))
    window.open_dropped([str(folder)])
    assert window.last_error_dialog is None
    assert [e.kind for e in window.project.recordings] == ["time history"]
    assert window.recordings_panel.table.rowCount() == 1


def test_uff_transmissibility(make_window, half_model, tmp_path: Path) -> None:
    rec = synthetic.simulate(synthetic.Truth(half_model), synthetic.CamTest(0.75), rng=3)
    path = tmp_path / "cam_0p75mm.uff"
    save_steppedsine_uff(rec, path)
    window = make_window(Project(half_model))
    window.open_dropped([str(path)])
    assert window.last_error_dialog is None
    entry = window.project.recordings[0]
    assert entry.kind == "stepped sine" and len(entry.recording.frequency_hz) == 49


@pytest.mark.parametrize("name, content, problem", [
    ("garbage.tdms", b"\x00\x01not tdms" * 50, "TDMS"),
    ("empty.csv", b"", "empty"),
    ("noise.uff", b"hello\n", "UFF"),
])
def test_bad_files_of_every_kind_give_a_dialog(make_window, half_model, tmp_path: Path,
                                               name, content, problem) -> None:
    path = tmp_path / name
    path.write_bytes(content)
    window = make_window(Project(half_model))
    window.open_dropped([str(path)])
    box = window.last_error_dialog
    assert box is not None and box.isVisible()
    assert name in box.text() and problem in box.text()
    assert window.project.recordings == ()


def test_stepped_sine_quality_is_the_estimated_noise(make_window, half_model,
                                                    tmp_path: Path) -> None:
    from sbcore.recordings import save_steppedsine

    paths = []
    for sigma in (0.005, 0.05):
        noise = synthetic.Noise(sigma, 0.5, 0.0, 0.0)
        rec = synthetic.simulate(synthetic.Truth(half_model),
                                 synthetic.ShakerTest(points=400), rng=5, noise=noise)
        paths.append(tmp_path / f"shaker_{sigma}.csv")
        save_steppedsine(rec, paths[-1])
    window = make_window(Project(half_model))
    window.open_recordings([str(p) for p in paths])
    low, high = (max(n.magnitude_rel for n in e.noise) for e in window.project.recordings)
    assert low < 0.015 < 0.04 < high
    assert f"{100 * high:.1f} % magnitude" in _cell(window, 1, "quality")


def test_residual_plot_shows_the_engine_residuals(make_window, half_model, campaign) -> None:
    project = Project(half_model)
    project.add_recordings(campaign)
    window = make_window(project)
    window.tabs.setCurrentWidget(window.plots)
    window.plots.refresh_now()
    expected = {r.channel: r for r in model_residuals(project.recordings[1].recording,
                                                      project.damper)}
    items = window.plots._items  # noqa: SLF001
    x, y = items["acc1.residual/rec1"].getData()
    np.testing.assert_allclose(y, expected["acc1"].magnitude_db)
    _, phase = items["acc2.phase_residual/rec1"].getData()
    np.testing.assert_allclose(phase, expected["acc2"].phase_deg)
    # editing the model moves the residuals
    window.model_tab.editor.field("large.bending_stiffness_Nm2").setValue(2.5)
    window.plots.refresh_now()
    assert not np.allclose(items["acc1.residual/rec1"].getData()[1], y)


def test_frequency_axes_are_linked_across_pages(make_window, half_model, campaign) -> None:
    project = Project(half_model)
    project.add_recordings(campaign)
    window = make_window(project)
    plots = window.plots
    window.tabs.setCurrentWidget(plots)
    plots.refresh_now()
    assert plots.log_frequency.isChecked()  # log frequency by default
    plots.plots["acc1.magnitude"].setXRange(np.log10(6.0), np.log10(12.0), padding=0)
    for key in ("acc2.phase", "force", "power", "acc1.residual", "force.phase_residual"):
        lo, hi = plots.plots[key].vb.viewRange()[0]
        assert (lo, hi) == pytest.approx((np.log10(6.0), np.log10(12.0)), abs=1e-6), key


def test_transmissibility_axes_state_the_definition(make_window, half_model) -> None:
    window = make_window(Project(half_model))
    window.plots.refresh_now()
    title = window.plots.plots["acc1.magnitude"].titleLabel.text
    assert "|T|" in title and "reference" in title
