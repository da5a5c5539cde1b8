"""Open recordings (also by drop), list them, and survive bad files with a dialog."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sbgui.project import Project


def test_open_recordings_lists_and_overlays(make_window, half_model, campaign) -> None:
    window = make_window(Project(half_model))
    window.open_recordings([str(p) for p in campaign])
    table = window.recordings_panel.table
    window.tabs.setCurrentWidget(window.plots)
    assert table.rowCount() == 2
    assert table.item(0, 0).text() == "cam_0p5mm"
    assert table.item(0, 1).text() == "cam"
    assert table.item(0, 2).text() == "stepped sine"
    assert table.item(1, 3).text() == "1.5"
    assert table.item(0, 4).text() == "5 – 17"
    assert "noise" in table.item(0, 6).text() and "%" in table.item(0, 6).text()
    plot = window.plots.plots["acc2.magnitude"]
    names = [c.name() for c in plot.listDataItems()]
    assert names.count("cam_0p5mm") == 1 and "model" in names
    power = window.plots.plots["power"]
    assert len(power.listDataItems()) == 4  # two recordings: points + model at their motion


def test_bad_file_gives_a_dialog_and_the_app_keeps_running(make_window, half_model,
                                                           campaign, tmp_path: Path) -> None:
    window = make_window(Project(half_model))
    bad = tmp_path / "broken.csv"
    text = campaign[0].read_text().splitlines()
    text[6] = text[6].replace(text[6].split(",")[2], "nan", 1)
    bad.write_text("\n".join(text) + "\n")
    window.open_recordings([str(bad), str(campaign[1])])
    box = window.last_error_dialog
    assert box is not None and box.isVisible()
    assert "broken.csv" in box.text() and "Line: 7" in box.text() and "Column:" in box.text()
    assert [e.name for e in window.project.recordings] == ["cam_1p5mm.csv"]
    box.accept()
    window.model_tab.editor.field("large.mass_kg").setValue(0.9)  # still alive and editable
    assert window.project.damper.arm("large").weight.mass_kg == 0.9


def test_drop_files_opens_them(make_window, half_model, campaign, tmp_path: Path) -> None:
    window = make_window(Project(half_model))
    other = tmp_path / "notes.docx"
    other.write_text("x")
    window.open_dropped([str(campaign[0]), str(other)])
    assert len(window.project.recordings) == 1
    assert "notes.docx" in window.last_error_dialog.text()


def test_residuals_and_mismatch_bands(make_window, half_model, campaign) -> None:
    from sbgui.components.results import DiagnosisView, MismatchBand

    project = Project(half_model)
    project.add_recordings(campaign)
    window = make_window(project)
    window.tabs.setCurrentWidget(window.plots)
    residual = window.plots.plots["acc2.residual"]
    data = [c for c in residual.listDataItems() if c.name() == "cam_0p5mm"]
    assert data and np.all(np.abs(data[0].getData()[1]) < 3.0)  # dB; truth = model + noise
    project.set_diagnosis(DiagnosisView("cubic_stiffness", mismatch=(
        MismatchBand("cam_1p5mm.csv", "acc2", 7.5, 9.25, "resonance lower"),)))
    import pyqtgraph as pg

    window.plots.refresh_now()
    regions = [i for i in window.plots.plots["acc2.residual"].items
               if isinstance(i, pg.LinearRegionItem)]
    assert len(regions) == 1  # log frequency axis: the band in log10 Hz
    assert regions[0].getRegion() == pytest.approx((np.log10(7.5), np.log10(9.25)))
    window.plots.log_frequency.setChecked(False)
    window.plots.refresh_now()
    regions = [i for i in window.plots.plots["acc2.residual"].items
               if isinstance(i, pg.LinearRegionItem)]
    assert regions[0].getRegion() == (7.5, 9.25)
