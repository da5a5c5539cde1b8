"""Exports: parameter table (CSV, XLSX), plots (PNG, SVG), an HTML report.

Every file is written through the engine's one atomic writer (:mod:`sbcore.atomic`), so a
failed export never leaves half a file.  Errors are :class:`sbcore.errors.InputError`
naming the file.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import math
import os
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

import pyqtgraph as pg
import pyqtgraph.exporters as pg_exporters
from PySide6.QtCore import QBuffer, QByteArray, QIODevice

from sbcore.atomic import atomic_path, write_bytes_atomic, write_text_atomic
from sbcore.errors import InputError
from sbcore.parameters import get_parameter, parameter_names

from .project import Project

__all__ = ["ParameterRow", "parameter_rows", "export_parameter_table", "export_plots",
           "export_report", "plot_views"]


@dataclass(frozen=True)
class ParameterRow:
    """One exported parameter: fitted value and standard error when a fit exists."""

    name: str
    value: float
    standard_error: float
    source: str  # "fit" or "model"


def parameter_rows(project: Project) -> list[ParameterRow]:
    """The latest fit's parameters (with errors), then the model's other parameters."""
    rows: list[ParameterRow] = []
    fit = project.latest_fit
    fitted = set()
    if fit is not None:
        for name, value in fit.parameters.items():
            rows.append(ParameterRow(name, value, fit.standard_errors.get(name, math.nan), "fit"))
            fitted.add(name)
    for name in parameter_names(project.damper):
        if name not in fitted:
            rows.append(ParameterRow(name, get_parameter(project.damper, name), math.nan,
                                     "model"))
    return rows


def _number(v: float) -> float | str:
    return v if math.isfinite(v) else ""


def export_parameter_table(project: Project, path: str | os.PathLike[str]) -> None:
    """``.csv`` or ``.xlsx``: columns parameter, value, standard_error, source."""
    rows = parameter_rows(project)
    header = ("parameter", "value", "standard_error", "source")
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        buffer = io.StringIO(newline="")
        w = csv.writer(buffer, lineterminator="\n")
        w.writerow(header)
        for r in rows:
            w.writerow((r.name, repr(r.value), "" if not math.isfinite(r.standard_error)
                        else repr(r.standard_error), r.source))
        write_text_atomic(path, buffer.getvalue())
    elif suffix == ".xlsx":
        from openpyxl import Workbook

        book = Workbook()
        sheet = book.active
        sheet.title = "parameters"
        sheet.append(header)
        for r in rows:
            sheet.append((r.name, _number(r.value), _number(r.standard_error), r.source))
        sheet.column_dimensions["A"].width = 38
        info = book.create_sheet("model")
        info.append(("model", project.damper.name))
        info.append(("recordings", ", ".join(project.recording_labels)))
        with atomic_path(path) as tmp:
            book.save(tmp)
    else:
        raise InputError("the parameter table is exported as .csv or .xlsx", file=str(path))


def plot_views(plots: object) -> list[tuple[str, pg.GraphicsLayoutWidget]]:
    """(title, view) of every plot page of a :class:`ResponsePlots`."""
    plots.refresh_now()  # type: ignore[attr-defined]
    tabs = plots.tabs  # type: ignore[attr-defined]
    return [(tabs.tabText(i), tabs.widget(i)) for i in range(tabs.count())]


def _ready(view: pg.GraphicsLayoutWidget) -> None:
    if view.width() < 200 or not view.isVisible():
        view.resize(1100, 650)
    view.ci.setGeometry(view.rect().toRectF() if hasattr(view.rect(), "toRectF")
                        else view.rect())


def export_plots(plots: object, path: str | os.PathLike[str], page: int | None = None) -> None:
    """The current (or ``page``) plot page as ``.png`` or ``.svg``."""
    plots.refresh_now()  # type: ignore[attr-defined]
    tabs = plots.tabs  # type: ignore[attr-defined]
    view = tabs.widget(tabs.currentIndex() if page is None else page)
    _ready(view)
    suffix = Path(path).suffix.lower()
    if suffix == ".png":
        write_bytes_atomic(path, _png_bytes(view, max(int(view.width()), 800)))
    elif suffix == ".svg":
        # Qt's own SVG painter: pyqtgraph's SVGExporter fails on the path syntax of Qt >= 6.7
        write_bytes_atomic(path, _svg_bytes(view))
    else:
        raise InputError("plots are exported as .png or .svg", file=str(path))


def _svg_bytes(view: pg.GraphicsLayoutWidget) -> bytes:
    from PySide6.QtCore import QRect, QSize
    from PySide6.QtGui import QPainter
    from PySide6.QtSvg import QSvgGenerator

    w, h = int(view.width()), int(view.height())
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.OpenModeFlag.WriteOnly)
    generator = QSvgGenerator()
    generator.setOutputDevice(buffer)
    generator.setSize(QSize(w, h))
    generator.setViewBox(QRect(0, 0, w, h))
    generator.setTitle("sbgui plots")
    painter = QPainter(generator)
    try:
        view.render(painter)
    finally:
        painter.end()
    buffer.close()
    return bytes(data.data())


def _png_bytes(view: pg.GraphicsLayoutWidget, width: int = 1100) -> bytes:
    _ready(view)
    image = pg_exporters.ImageExporter(view.scene())
    image.parameters()["width"] = width
    qimage = image.export(toBytes=True)
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.OpenModeFlag.WriteOnly)
    qimage.save(buffer, "PNG")
    buffer.close()
    return bytes(data.data())


def _png_base64(view: pg.GraphicsLayoutWidget) -> str:
    return base64.b64encode(_png_bytes(view)).decode("ascii")


def _table(header: tuple[str, ...], rows: list[tuple[object, ...]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
                   for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _fmt(v: float) -> str:
    return "—" if not math.isfinite(v) else f"{v:.6g}"


def export_report(project: Project, plots: object, path: str | os.PathLike[str]) -> None:
    """A self-contained HTML report: model, recordings, fit, diagnosis, plots."""
    if Path(path).suffix.lower() not in (".html", ".htm"):
        raise InputError("the report is written as .html", file=str(path))
    d = project.damper
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<title>sbgui report — {html.escape(d.name)}</title>",
        "<style>body{font-family:sans-serif;margin:2em;max-width:1200px}"
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;"
        "padding:3px 8px;text-align:left}th{background:#eee}img{max-width:100%}</style>",
        "</head><body>",
        f"<h1>{html.escape(d.name)}</h1>",
        f"<p>Report written {datetime.now():%Y-%m-%d %H:%M} by sbgui. Transmissibility is "
        "sensor / reference acceleration.</p>",
        "<h2>Model parameters</h2>",
        _table(("parameter", "value"), [(n, _fmt(get_parameter(d, n)))
                                        for n in parameter_names(d)]),
        "<h2>Recordings</h2>",
        _table(("recording", "test", "eccentricity [mm]", "range [Hz]", "quality"),
               [(lab, e.test, "—" if e.eccentricity_mm is None else f"{e.eccentricity_mm:g}",
                 "{:g} – {:g}".format(*e.frequency_range_hz), e.quality)
                for lab, e in zip(project.recording_labels, project.recordings, strict=True)]),
    ]
    fit = project.latest_fit
    if fit is not None:
        parts += [
            "<h2>Fit</h2>",
            f"<p>cost {fit.cost:.4g}, {fit.evaluations} evaluations, seed {fit.seed}"
            f"{', cancelled (best so far)' if fit.stopped else ''}</p>",
            _table(("parameter", "value", "standard error"),
                   [(k, _fmt(v), _fmt(fit.standard_errors.get(k, math.nan)))
                    for k, v in fit.parameters.items()]),
        ]
    diag = project.diagnosis
    if diag is not None:
        parts += [
            "<h2>Diagnosis</h2>",
            f"<p><b>Verdict:</b> {html.escape(diag.verdict)}</p>",
            f"<p>{html.escape(diag.explanation)}</p>",
            _table(("effect", "ΔBIC", "error"),
                   [(c.effect, f"{c.delta_bic:.1f}", _fmt(c.error)) for c in diag.candidates]),
        ]
    parts.append("<h2>Plots</h2>")
    for title, view in plot_views(plots):
        parts.append(f"<h3>{html.escape(title)}</h3>"
                     f"<img alt='{html.escape(title)}' src='data:image/png;base64,"
                     f"{_png_base64(view)}'>")
    parts.append("</body></html>")
    write_text_atomic(path, "\n".join(parts) + "\n")

