"""Exports are complete and self-describing; SVG is true vector with the PNG's geometry;
a PDF report through QPdfWriter (issue 12)."""

from __future__ import annotations

import csv
import hashlib
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PySide6.QtGui import QColor, QImage, QPainter
from PySide6.QtSvg import QSvgRenderer

import sbcore
from sbcore.nonlinear import StrandFriction
from sbgui import exports
from sbgui.components.results import FitRecord
from sbgui.project import Project

EI = "large.bending_stiffness_Nm2"
SVG = "{http://www.w3.org/2000/svg}"


@pytest.fixture
def project(half_model, campaign) -> Project:
    model = replace(half_model, nonlinear=(StrandFriction("large", 0.25, (0.08, 0.16)),))
    p = Project(model)
    p.add_recordings(campaign)
    # a cancelled fit that was not applied
    p.add_fit(FitRecord({EI: 1.8}, {EI: float("nan")}, 0.5, 40, 1,
                        sbcore.with_parameters(model, {EI: 1.8}), stopped=True,
                        start_model=model))
    return p


def _csv(path: Path) -> tuple[dict[str, str], list[dict[str, str]]]:
    lines = path.read_text(encoding="utf-8").splitlines()
    meta: dict[str, str] = {}
    for line in lines:
        if line.startswith("# "):
            key, _, value = line[2:].partition(": ")
            meta.setdefault(key, "")
            meta[key] += value + "\n"
    return meta, list(csv.DictReader(x for x in lines if not x.startswith("#")))


def test_parameter_table_is_complete_and_self_describing(tmp_path, project, campaign) -> None:
    exports.export_parameter_table(project, tmp_path / "p.csv")
    meta, rows = _csv(tmp_path / "p.csv")
    assert sbcore.__version__ in meta["software"] and meta["written"].startswith("20")
    for path in campaign:  # every input file with its checksum
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
        assert f"sha256:{digest}" in meta["input"]
    by = {r["parameter"]: r for r in rows}
    assert by[EI]["unit"] == "N m²" and by["large.mass_kg"]["unit"] == "kg"
    assert by[EI]["status"] == "cancelled fit, not applied"  # not labelled "fit"
    assert by[EI]["value"] == "1.9" and by[EI]["fit_value"] == "1.8"
    friction = [r for r in rows if r["parameter"].startswith("nonlinear[0].StrandFriction")]
    assert {r["unit"] for r in friction} == {"1", "1/m"}
    assert any(r["value"] == "0.08/0.16" for r in friction)
    assert all(r["unit"] for r in rows)  # a unit on every row
    rigid = by["clamp.rotational_stiffness_Nm_per_rad"]
    assert rigid["value"] == "inf"

    from openpyxl import load_workbook

    exports.export_parameter_table(project, tmp_path / "p.xlsx")
    book = load_workbook(tmp_path / "p.xlsx")
    sheet = {r[0]: r for r in book["parameters"].iter_rows(values_only=True)}
    assert sheet["clamp.rotational_stiffness_Nm_per_rad"][2] == "inf"  # as in the CSV
    about = dict(book["about"].iter_rows(values_only=True))
    assert sbcore.__version__ in about["software"]


def _array(image: QImage) -> np.ndarray:
    image = image.convertToFormat(QImage.Format.Format_RGB32)
    w, h = image.width(), image.height()
    return np.frombuffer(image.constBits(), np.uint8).reshape(h, image.bytesPerLine())[
        :, : 4 * w].reshape(h, w, 4)[:, :, :3].astype(int)


def _box(rgb: np.ndarray, color: str) -> tuple[int, int, int, int]:
    c = QColor(color)
    target = np.array([c.blue(), c.green(), c.red()])  # RGB32 is BGRA in memory
    ys, xs = np.nonzero(np.abs(rgb - target).sum(axis=2) < 40)
    return int(xs.min()), int(ys.min()), int(xs.max()), int(ys.max())


def test_svg_is_vector_with_the_geometry_of_the_png(make_window, tmp_path, campaign,
                                                    half_model) -> None:
    p = Project(half_model)
    p.add_recordings(campaign)
    window = make_window(p)
    for page in (0, 2):
        exports.export_plots(window.plots, tmp_path / "t.png", page=page)
        exports.export_plots(window.plots, tmp_path / "t.svg", page=page)
        root = ET.parse(tmp_path / "t.svg").getroot()
        assert not root.findall(f".//{SVG}image")  # no embedded bitmaps
        assert root.findall(f".//{SVG}path") and root.findall(f".//{SVG}circle")
        png = QImage(str(tmp_path / "t.png"))
        svg = QImage(png.size(), QImage.Format.Format_RGB32)
        svg.fill(QColor("white"))
        painter = QPainter(svg)
        QSvgRenderer(str(tmp_path / "t.svg")).render(painter)
        painter.end()
        a, b = _array(png), _array(svg)
        for color in ("#1f77b4", "#ff7f0e"):  # the two recordings' markers
            box_png, box_svg = _box(a, color), _box(b, color)
            assert np.max(np.abs(np.subtract(box_png, box_svg))) <= 4, (page, color, box_png,
                                                                        box_svg)


def test_pdf_report(make_window, tmp_path, project) -> None:
    window = make_window(project)
    text = exports.report_html(project, [])
    for words in ("Model", "N m²", "not estimated", "strand friction on large", "sha256",
                  sbcore.__version__):
        assert words in text
    exports.export_pdf_report(project, window.plots, tmp_path / "r.pdf",
                              schematic=window.model_tab.schematic)
    data = (tmp_path / "r.pdf").read_bytes()
    assert data.startswith(b"%PDF-") and data.count(b"/Type /Page") >= 3
    with pytest.raises(sbcore.InputError):
        exports.export_pdf_report(project, window.plots, tmp_path / "r.doc")
