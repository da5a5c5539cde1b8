"""A plot page as SVG with true vector paths, in the same geometry as its PNG.

Qt's SVG painter draws pyqtgraph's curves off the axes and its markers as embedded
bitmaps; pyqtgraph's own exporter fails on Qt >= 6.7.  This writer reads what is drawn —
each plot's frame, axes and ticks, every curve (a ``<path>``), every marker (a
``<circle>``), titles, labels and the legend — and writes it in scene coordinates, with the
scene rectangle as the view box and the PNG's pixel size as width and height.
"""

from __future__ import annotations

import html
import math

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt

__all__ = ["plot_page_svg"]

_DASH = {Qt.PenStyle.DashLine: "6,4", Qt.PenStyle.DotLine: "1.5,3",
         Qt.PenStyle.DashDotLine: "6,3,1.5,3", Qt.PenStyle.DashDotDotLine: "6,3,1.5,3,1.5,3"}


def _color(c: object) -> tuple[str, float]:
    color = pg.mkColor(c)
    return color.name(), color.alphaF()


def _pen_attrs(pen: object) -> str:
    if pen is None:
        return "stroke='none'"
    p = pg.mkPen(pen)
    if p.style() == Qt.PenStyle.NoPen:
        return "stroke='none'"
    name, alpha = _color(p.color())
    width = p.widthF() if p.widthF() > 0 else 1.0
    dash = _DASH.get(p.style())
    out = f"stroke='{name}' stroke-width='{width:g}' fill='none'"
    if alpha < 1:
        out += f" stroke-opacity='{alpha:.3f}'"
    if dash:
        out += f" stroke-dasharray='{dash}'"
    return out


def _text(x: float, y: float, text: str, size: float = 11, anchor: str = "start",
          rotate: float = 0.0, color: str = "#202020") -> str:
    transform = f" transform='rotate({rotate:g} {x:.2f} {y:.2f})'" if rotate else ""
    return (f"<text x='{x:.2f}' y='{y:.2f}' font-family='sans-serif' font-size='{size:g}' "
            f"fill='{color}' text-anchor='{anchor}'{transform}>{html.escape(text)}</text>")


def _mapper(vb: pg.ViewBox):  # noqa: ANN202
    t = vb.childGroup.sceneTransform()

    def to_scene(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (t.m11() * x + t.m21() * y + t.dx(), t.m12() * x + t.m22() * y + t.dy())

    return to_scene


def _curve(item: pg.PlotDataItem, to_scene, clip: str) -> list[str]:  # noqa: ANN001
    x, y = item.getData()  # display coordinates (log10 in log mode)
    if x is None or len(x) == 0:
        return []
    x, y = np.asarray(x, float), np.asarray(y, float)
    sx, sy = to_scene(x, y)
    out = []
    opts = item.opts
    pen = opts.get("pen")
    if pen is not None and pg.mkPen(pen).style() != Qt.PenStyle.NoPen:
        finite = np.isfinite(sx) & np.isfinite(sy)
        parts, run = [], []
        for ok, px, py in zip(finite, sx, sy, strict=True):
            if ok:
                run.append(f"{px:.2f},{py:.2f}")
            elif run:
                parts.append("M" + " L".join(run))
                run = []
        if run:
            parts.append("M" + " L".join(run))
        if parts:
            out.append(f"<path d='{' '.join(parts)}' {_pen_attrs(pen)} "
                       f"clip-path='url(#{clip})'/>")
    if opts.get("symbol") is not None:
        brush = opts.get("symbolBrush")
        fill, alpha = _color(pg.mkBrush(brush).color() if brush is not None else "k")
        r = float(opts.get("symbolSize", 5)) / 2
        ok = np.isfinite(sx) & np.isfinite(sy)
        circles = "".join(f"<circle cx='{px:.2f}' cy='{py:.2f}' r='{r:g}'/>"
                          for px, py in zip(sx[ok], sy[ok], strict=True))
        out.append(f"<g fill='{fill}' fill-opacity='{alpha:.3f}' stroke='none' "
                   f"clip-path='url(#{clip})'>{circles}</g>")
    return out


def _axis(plot: pg.PlotItem, side: str, to_scene, rect) -> list[str]:  # noqa: ANN001
    axis = plot.getAxis(side)
    if not axis.isVisible():
        return []
    (x0, x1), (y0, y1) = plot.vb.viewRange()
    lo, hi, size = (x0, x1, rect.width()) if side == "bottom" else (y0, y1, rect.height())
    out = []
    labelled: set[float] = set()
    try:
        levels = axis.tickValues(lo, hi, size)
    except Exception:  # noqa: BLE001 - an axis that cannot tick draws no ticks
        levels = []
    for level, (spacing, values) in enumerate(levels[:2]):
        values = [v for v in values if lo <= v <= hi]
        strings = axis.tickStrings(values, axis.autoSIPrefixScale, spacing) if level == 0 \
            or axis.logMode else [""] * len(values)
        for v, label in zip(values, strings, strict=False):
            if round(v, 9) in labelled:
                label = ""  # already labelled by the major level
            labelled.add(round(v, 9))
            if side == "bottom":
                px, _ = to_scene(np.array([v]), np.array([y0]))
                px = float(px[0])
                y = rect.bottom()
                length = 5 if level == 0 else 3
                out.append(f"<line x1='{px:.2f}' y1='{y:.2f}' x2='{px:.2f}' "
                           f"y2='{y + length:.2f}' stroke='#606060' stroke-width='1'/>")
                out.append(f"<line x1='{px:.2f}' y1='{rect.top():.2f}' x2='{px:.2f}' "
                           f"y2='{y:.2f}' stroke='#000000' stroke-opacity='0.08' "
                           f"stroke-width='1'/>")
                if label:
                    out.append(_text(px, y + 17, label, 10, "middle"))
            else:
                _, py = to_scene(np.array([x0]), np.array([v]))
                py = float(py[0])
                x = rect.left()
                length = 5 if level == 0 else 3
                out.append(f"<line x1='{x - length:.2f}' y1='{py:.2f}' x2='{x:.2f}' "
                           f"y2='{py:.2f}' stroke='#606060' stroke-width='1'/>")
                out.append(f"<line x1='{x:.2f}' y1='{py:.2f}' x2='{rect.right():.2f}' "
                           f"y2='{py:.2f}' stroke='#000000' stroke-opacity='0.08' "
                           f"stroke-width='1'/>")
                if label:
                    out.append(_text(x - 8, py + 4, label, 10, "end"))
    label = axis.label.toPlainText().strip() if axis.label.isVisible() else ""
    if label:
        b = axis.label.sceneBoundingRect()
        if side == "bottom":
            out.append(_text(b.center().x(), b.center().y() + 4, label, 11, "middle"))
        else:
            out.append(_text(b.center().x() + 4, b.center().y(), label, 11, "middle", -90))
    return out


def _legend(legend: pg.LegendItem) -> list[str]:
    out = []
    for sample, label in legend.items:
        if not label.isVisible() or not sample.isVisible():
            continue
        r = sample.sceneBoundingRect()
        item = sample.item
        opts = getattr(item, "opts", {})
        cy = r.center().y()
        pen = opts.get("pen")
        if pen is not None and pg.mkPen(pen).style() != Qt.PenStyle.NoPen:
            out.append(f"<line x1='{r.left() + 2:.2f}' y1='{cy:.2f}' x2='{r.right() - 2:.2f}' "
                       f"y2='{cy:.2f}' {_pen_attrs(pen)}/>")
        if opts.get("symbol") is not None:
            fill, _ = _color(pg.mkBrush(opts.get("symbolBrush") or "k").color())
            out.append(f"<circle cx='{r.center().x():.2f}' cy='{cy:.2f}' "
                       f"r='{float(opts.get('symbolSize', 5)) / 2:g}' fill='{fill}'/>")
        b = label.sceneBoundingRect()
        out.append(_text(b.left() + 2, b.center().y() + 4, label.text, 10))
    return out


def plot_page_svg(view: pg.GraphicsLayoutWidget, width_px: int) -> bytes:
    """The plots of ``view`` as SVG; ``width_px`` wide (the PNG export's width)."""
    scene_rect = view.viewRect()  # what pyqtgraph's PNG exporter renders
    scale = width_px / scene_rect.width() if scene_rect.width() > 0 else 1.0
    height_px = int(round(scene_rect.height() * scale))
    body: list[str] = []
    defs: list[str] = []
    items = view.ci.items if hasattr(view.ci, "items") else {}
    plots = [i for i in items if isinstance(i, pg.PlotItem)]
    legends = [i for i in items if isinstance(i, pg.LegendItem)]
    for k, plot in enumerate(plots):
        if not plot.isVisible():
            continue
        vb_rect = plot.vb.sceneBoundingRect()
        clip = f"clip{k}"
        defs.append(f"<clipPath id='{clip}'><rect x='{vb_rect.left():.2f}' "
                    f"y='{vb_rect.top():.2f}' width='{vb_rect.width():.2f}' "
                    f"height='{vb_rect.height():.2f}'/></clipPath>")
        to_scene = _mapper(plot.vb)
        body.append("<g>")
        body.append(f"<rect x='{vb_rect.left():.2f}' y='{vb_rect.top():.2f}' "
                    f"width='{vb_rect.width():.2f}' height='{vb_rect.height():.2f}' "
                    "fill='none' stroke='#606060' stroke-width='1'/>")
        for side in ("bottom", "left"):
            body += _axis(plot, side, to_scene, vb_rect)
        for item in plot.vb.addedItems:
            if isinstance(item, pg.InfiniteLine) and item.isVisible() and item.angle == 0:
                _, py = to_scene(np.array([0.0]), np.array([item.value()]))
                body.append(f"<line x1='{vb_rect.left():.2f}' y1='{float(py[0]):.2f}' "
                            f"x2='{vb_rect.right():.2f}' y2='{float(py[0]):.2f}' "
                            f"{_pen_attrs(item.pen)}/>")
            elif isinstance(item, pg.LinearRegionItem) and item.isVisible():
                a, b = item.getRegion()
                xa, _ = to_scene(np.array([a, b]), np.array([0.0, 0.0]))
                fill, alpha = _color(item.brush.color())
                body.append(f"<rect x='{min(xa):.2f}' y='{vb_rect.top():.2f}' "
                            f"width='{abs(xa[1] - xa[0]):.2f}' height='{vb_rect.height():.2f}'"
                            f" fill='{fill}' fill-opacity='{alpha:.3f}' "
                            f"clip-path='url(#{clip})'/>")
        for item in plot.listDataItems():
            if item.isVisible():
                body += _curve(item, to_scene, clip)
        title = plot.titleLabel
        if title.isVisible() and title.text:
            b = title.sceneBoundingRect()
            body.append(_text(b.center().x(), b.center().y() + 4,
                              title.item.toPlainText(), 12, "middle"))
        if plot.legend is not None and plot.legend not in legends and plot.legend.isVisible():
            legends.append(plot.legend)
        body.append("</g>")
    for legend in legends:
        if legend.isVisible():
            r = legend.sceneBoundingRect()
            body.append(f"<rect x='{r.left():.2f}' y='{r.top():.2f}' width='{r.width():.2f}' "
                        f"height='{r.height():.2f}' fill='#ffffff' fill-opacity='0.82' "
                        "stroke='#b0b0b0'/>")
            body += _legend(legend)
    x0, y0, w, h = scene_rect.left(), scene_rect.top(), scene_rect.width(), scene_rect.height()
    head = ("<?xml version='1.0' encoding='UTF-8'?>\n"
            f"<svg xmlns='http://www.w3.org/2000/svg' width='{width_px}' height='{height_px}' "
            f"viewBox='{x0:.2f} {y0:.2f} {w:.2f} {h:.2f}'>"
            f"<title>sbgui plots</title><defs>{''.join(defs)}</defs>"
            f"<rect x='{x0:.2f}' y='{y0:.2f}' width='{w:.2f}' height='{h:.2f}' fill='#ffffff'/>")
    if not math.isfinite(scale):
        raise ValueError("the plot page has no size")
    return (head + "".join(body) + "</svg>\n").encode("utf-8")

