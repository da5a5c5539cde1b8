"""Exports exist and parse; the entry point renders a screenshot; recent files."""

from __future__ import annotations

import csv
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from PySide6.QtGui import QImage

import sbcore
from sbgui import exports
from sbgui.components.results import FitRecord
from sbgui.project import Project


@pytest.fixture
def fitted_project(half_model, campaign) -> Project:
    project = Project(half_model)
    project.add_recordings(campaign)
    project.add_fit(FitRecord({"large.bending_stiffness_Nm2": 1.91, "large.eta_i_rad_s": 6.1},
                              {"large.bending_stiffness_Nm2": 0.01,
                               "large.eta_i_rad_s": float("nan")},
                              0.5, 100, 1, half_model))
    return project


def test_parameter_table_csv_and_xlsx(tmp_path: Path, fitted_project: Project) -> None:
    exports.export_parameter_table(fitted_project, tmp_path / "p.csv")
    lines = (tmp_path / "p.csv").read_text(encoding="utf-8").splitlines()
    rows = list(csv.DictReader(line for line in lines if not line.startswith("#")))
    first = rows[0]
    assert first["parameter"] == "large.bending_stiffness_Nm2" and first["unit"] == "N m²"
    assert float(first["fit_value"]) == 1.91 and float(first["standard_error"]) == 0.01
    assert first["status"] == "fitted, not applied" and rows[1]["standard_error"] == ""
    assert {r["parameter"] for r in rows} >= set(sbcore.parameter_names(fitted_project.damper))

    from openpyxl import load_workbook

    exports.export_parameter_table(fitted_project, tmp_path / "p.xlsx")
    sheet = load_workbook(tmp_path / "p.xlsx")["parameters"]
    values = list(sheet.iter_rows(values_only=True))
    assert values[0] == exports.TABLE_HEADER
    assert values[1][:4] == ("large.bending_stiffness_Nm2", "N m²", 1.9, 1.91)
    with pytest.raises(sbcore.InputError, match="csv or .xlsx"):
        exports.export_parameter_table(fitted_project, tmp_path / "p.doc")


def test_plots_png_svg_and_html_report(make_window, tmp_path: Path,
                                       fitted_project: Project) -> None:
    window = make_window(fitted_project)
    exports.export_plots(window.plots, tmp_path / "t.png")
    image = QImage(str(tmp_path / "t.png"))
    assert not image.isNull() and image.width() >= 800
    exports.export_plots(window.plots, tmp_path / "t.svg", page=1)
    root = ET.parse(tmp_path / "t.svg").getroot()
    assert root.tag.endswith("svg")
    assert not root.findall(".//{http://www.w3.org/2000/svg}image")  # vectors, no bitmaps
    exports.export_report(fitted_project, window.plots, tmp_path / "r.html")
    text = (tmp_path / "r.html").read_text(encoding="utf-8")
    assert text.count("data:image/png;base64,") == 4  # three frequency pages and Nyquist
    assert "large.bending_stiffness_Nm2" in text and "cam_0p5mm" in text and "<h2>Fit</h2>" in text


def test_model_json_export_round_trips(make_window, tmp_path: Path, half_model) -> None:
    window = make_window(Project(half_model))
    sbcore.save_damper(window.project.damper, tmp_path / "m.json")
    assert sbcore.load_damper(tmp_path / "m.json") == half_model


def test_save_open_through_the_window(make_window, tmp_path: Path, half_model, campaign,
                                      recent) -> None:
    project = Project(half_model)
    project.add_recordings(campaign)
    window = make_window(project)
    window.model_tab.editor.field("large.mass_kg").setValue(0.95)
    path = tmp_path / "w.sbproj"
    assert window._save_to(str(path))  # noqa: SLF001 (the Save As dialog's target)
    assert "*" not in window.windowTitle()
    assert recent.paths() == [str(path.resolve())]
    other = make_window(Project(half_model))
    assert other.open_project(str(path))
    assert other.project.damper.arm("large").weight.mass_kg == 0.95
    assert len(other.project.recordings) == 2
    bad = tmp_path / "bad.sbproj"
    bad.write_text("[1, 2")
    assert not other.open_project(str(bad))
    assert "bad.sbproj" in other.last_error_dialog.text()


def test_autosave_writes_recovery(make_window, tmp_path: Path, half_model) -> None:
    window = make_window(Project(half_model))
    window.model_tab.editor.field("large.mass_kg").setValue(0.7)
    window.autosave_now()
    own = window.autosaver.recovery_file
    assert own.is_file()
    assert not window.autosaver.pending()  # its own copy: this instance is alive
    recovered, _ = Project.open(own)
    assert recovered.damper.arm("large").weight.mass_kg == 0.7
    window.close()  # a clean exit removes it
    assert not own.exists()


def test_screenshot_entry_point(tmp_path: Path, qapp) -> None:
    from sbgui.app import main

    out = tmp_path / "shot.png"
    assert main(["--screenshot", str(out), "--tab", "Model", "--size", "1300x820"]) == 0
    image = QImage(str(out))
    assert image.width() == 1300 and image.height() == 820


def test_demo_project_shows_model_curves(qapp) -> None:
    from sbgui.demo import demo_project

    project, problems = demo_project()
    assert problems == []
    assert project.damper.sensor_names
