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
from pathlib import Path

import pyqtgraph as pg
import pyqtgraph.exporters as pg_exporters
from PySide6.QtCore import QBuffer, QByteArray, QIODevice

from sbcore.atomic import atomic_path, write_bytes_atomic, write_text_atomic
from sbcore.errors import InputError

from .components.provenance import Provenance, format_value, table_rows, unit_of
from .project import Project

__all__ = ["TABLE_HEADER", "export_parameter_table", "export_plots", "export_report",
           "export_pdf_report", "plot_views"]


TABLE_HEADER = ("parameter", "unit", "value", "fit_value", "standard_error", "status")


def export_parameter_table(project: Project, path: str | os.PathLike[str]) -> None:
    """``.csv`` or ``.xlsx``: every parameter with its unit, the model's value, the latest
    fit's value and standard error and whether it is applied; the nonlinear elements; and
    where it came from (software version, date, input files with SHA-256).

    CSV: ``# key: value`` lines first, then the table; a non-finite value is written
    ``inf`` (a rigid clamp) in both formats, a missing one is empty.
    """
    rows = table_rows(project.damper, project.latest_fit)
    about = Provenance.of(project)
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        buffer = io.StringIO(newline="")
        for key, value in about.lines():
            buffer.write(f"# {key}: {value}\n")
        w = csv.writer(buffer, lineterminator="\n")
        w.writerow(TABLE_HEADER)
        for r in rows:
            w.writerow((r.name, r.unit, format_value(r.value), format_value(r.fit_value),
                        format_value(r.standard_error), r.status))
        write_text_atomic(path, buffer.getvalue())
    elif suffix == ".xlsx":
        from openpyxl import Workbook

        book = Workbook()
        sheet = book.active
        sheet.title = "parameters"
        sheet.append(TABLE_HEADER)
        for r in rows:
            sheet.append((r.name, r.unit, _cell(r.value), _cell(r.fit_value),
                          _cell(r.standard_error), r.status))
        sheet.column_dimensions["A"].width = 44
        info = book.create_sheet("about")
        for key, value in about.lines():
            info.append((key, value))
        info.column_dimensions["B"].width = 100
        with atomic_path(path) as tmp:
            book.save(tmp)
    else:
        raise InputError("the parameter table is exported as .csv or .xlsx", file=str(path))


def _cell(v: float | str) -> float | str | None:
    """An XLSX cell: a finite number, ``"inf"`` as text, None (empty) for NaN."""
    if isinstance(v, str):
        return v
    if math.isnan(v):
        return None
    return v if math.isfinite(v) else format_value(v)


def plot_views(plots: object) -> list[tuple[str, pg.GraphicsLayoutWidget]]:
    """(title, view) of every plot page of a :class:`ResponsePlots`."""
    plots.refresh_now()  # type: ignore[attr-defined]
    tabs = plots.tabs  # type: ignore[attr-defined]
    return [(tabs.tabText(i), tabs.widget(i)) for i in range(tabs.count())
            if isinstance(tabs.widget(i), pg.GraphicsLayoutWidget)]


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
    if not isinstance(view, pg.GraphicsLayoutWidget):
        raise InputError("the page shown is a table, not plots: choose a plot page (the "
                         "resonance table is part of the HTML and PDF reports)", file=str(path))
    _ready(view)
    suffix = Path(path).suffix.lower()
    if suffix == ".png":
        write_bytes_atomic(path, _png_bytes(view, max(int(view.width()), 800)))
    elif suffix == ".svg":  # true vector paths, the geometry of the PNG
        from .svg_export import plot_page_svg

        write_bytes_atomic(path, plot_page_svg(view, max(int(view.width()), 800)))
    else:
        raise InputError("plots are exported as .png or .svg", file=str(path))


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


def _fmt(v: float | str) -> str:
    if isinstance(v, str):
        return v
    if math.isinf(v):
        return "inf"
    return "—" if not math.isfinite(v) else f"{v:.6g}"


def report_html(project: Project, images: list[tuple[str, str]], image_width: int = 900
                ) -> str:
    """The report (template ``resources/templates/report.html``): where it came from, the
    model with units and nonlinear elements, the recordings with checksums, the fit with
    standard errors, the diagnosis ladder and ``images`` ((title, src) pairs)."""
    from string import Template

    from sbcore.resources import resource_path

    from .components.nonlinear_text import describe

    d = project.damper
    about = Provenance.of(project)
    body = [f"<p class='meta'>{'<br>'.join(html.escape(f'{k}: {v}') for k, v in about.lines())}"
            "</p>",
            "<p>Transmissibility is sensor / reference acceleration.</p>",
            "<h2>Model</h2>",
            _table(("parameter", "unit", "value", "fit value", "standard error", "status"),
                   [(r.name, r.unit, _fmt(r.value), _fmt(r.fit_value),
                     _fmt(r.standard_error), r.status)
                    for r in table_rows(d, project.latest_fit)])]
    if d.nonlinear:
        body.append("<p>Nonlinear elements: " + "; ".join(html.escape(describe(e))
                                                            for e in d.nonlinear) + "</p>")
    checks = {f.path: f.sha256 for f in about.inputs}
    body += ["<h2>Recordings</h2>",
             _table(("recording", "test", "eccentricity [mm]", "range [Hz]", "quality",
                     "sha256"),
                    [(lab, e.test, "—" if e.eccentricity_mm is None else
                      f"{e.eccentricity_mm:g}", "{:g} – {:g}".format(*e.frequency_range_hz),
                      e.quality, checks.get(e.path, "")[:16] + "…")
                     for lab, e in zip(project.recording_labels, project.recordings,
                                       strict=True)])]
    if project.recordings:
        from .components.resonances import RESONANCE_COLUMNS, resonance_rows

        rows = resonance_rows(d, list(zip(project.recording_labels,
                                          [e.recording for e in project.recordings],
                                          strict=True)))
        body += ["<h2>Resonances</h2>", _table(RESONANCE_COLUMNS, [r.cells() for r in rows])]
    fit = project.latest_fit
    if fit is not None:
        state = "cancelled (best so far)" if fit.stopped else "finished"
        body += ["<h2>Fit</h2>",
                 f"<p>{state}: cost {fit.cost:.4g}, {fit.evaluations} evaluations, "
                 f"seed {fit.seed}</p>",
                 _table(("parameter", "unit", "value", "± standard error"),
                        [(k, unit_of(k), _fmt(v), _se(fit.standard_errors.get(k, math.nan)))
                         for k, v in fit.parameters.items()])]
    diag = project.diagnosis
    if diag is not None:
        body += ["<h2>Diagnosis</h2>",
                 f"<p><b>Verdict:</b> {html.escape(diag.verdict)}</p>",
                 f"<p>{html.escape(diag.headline or diag.explanation)}</p>"]
        if diag.steps:
            body.append("<h3>Ladder (model building, one effect per step)</h3>")
            body.append(_table(("step", "effect", "ΔBIC", "error before", "error after"),
                               [(i + 1, s.effect, _fmt(s.delta_bic), _fmt(s.error_before),
                                 _fmt(s.error_after)) for i, s in enumerate(diag.steps)]))
        body.append(_table(("candidate", "ΔBIC", "error"),
                           [(c.effect, f"{c.delta_bic:.1f}", _fmt(c.error))
                            for c in diag.candidates]))
    body.append("<h2>Plots</h2>")
    for title, src in images:
        body.append(f"<h3>{html.escape(title)}</h3><img alt='{html.escape(title)}' "
                    f"src='{src}' width='{image_width}'>")
    template = Template(resource_path("templates", "report.html").read_text(encoding="utf-8"))
    return template.substitute(title=html.escape(f"sbgui report — {d.name}"),
                               body="\n".join(body))


def _se(v: float) -> str:
    return "not estimated" if not math.isfinite(v) else f"± {v:.3g}"


def export_report(project: Project, plots: object, path: str | os.PathLike[str],
                  schematic: object | None = None) -> None:
    """A self-contained HTML report (images embedded as PNG)."""
    if Path(path).suffix.lower() not in (".html", ".htm"):
        raise InputError("the report is written as .html", file=str(path))
    images = []
    if schematic is not None:
        images.append(("Schematic", "data:image/png;base64," + base64.b64encode(
            _widget_png(schematic)).decode("ascii")))
    images += [(title, f"data:image/png;base64,{_png_base64(view)}")
               for title, view in plot_views(plots)]
    write_text_atomic(path, report_html(project, images))


def _widget_png(widget: object) -> bytes:
    data = QByteArray()
    buffer = QBuffer(data)
    buffer.open(QIODevice.OpenModeFlag.WriteOnly)
    widget.grab().save(buffer, "PNG")  # type: ignore[attr-defined]
    buffer.close()
    return bytes(data.data())


def export_pdf_report(project: Project, plots: object, path: str | os.PathLike[str],
                      schematic: object | None = None) -> None:
    """The report as PDF, A4, through Qt's own writer (:class:`QPdfWriter`)."""
    from PySide6.QtCore import QMarginsF, QUrl
    from PySide6.QtGui import QImage, QPageLayout, QPageSize, QPdfWriter, QTextDocument

    if Path(path).suffix.lower() != ".pdf":
        raise InputError("the PDF report is written as .pdf", file=str(path))
    doc = QTextDocument()
    images = []
    pngs = ([("Schematic", _widget_png(schematic))] if schematic is not None else []) + \
        [(title, _png_bytes(view)) for title, view in plot_views(plots)]
    for i, (title, png) in enumerate(pngs):
        name = f"image{i}.png"
        doc.addResource(QTextDocument.ResourceType.ImageResource, QUrl(name),
                        QImage.fromData(png, "PNG"))
        images.append((title, name))
    doc.setHtml(report_html(project, images, image_width=720))
    with atomic_path(path) as tmp:
        writer = QPdfWriter(str(tmp))
        writer.setPageSize(QPageSize(QPageSize.PageSizeId.A4))
        writer.setPageMargins(QMarginsF(12, 12, 12, 12), QPageLayout.Unit.Millimeter)
        writer.setResolution(110)
        writer.setTitle(f"sbgui report — {project.damper.name}")
        writer.setCreator("sbgui")
        doc.setPageSize(writer.pageLayout().paintRectPixels(writer.resolution()).size()
                        .toSizeF())
        doc.print_(writer)
        del writer  # closes the file
