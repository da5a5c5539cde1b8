"""How a person works with the response plots, the same on every page: a cursor that snaps
to the nearest shown point (within 30 px) with a readout, a click fixing a reference for a
difference cursor, and per-recording show/hide in every plot (the project's choice, from
the recordings list or a legend click).

Used by the Plots page (:class:`sbgui.panels.plots.ResponsePlots`) and the Diagnosis page
(:class:`sbgui.panels.diagnosis.DiagnosisPanel`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QLabel

from ..project import Project

__all__ = ["SNAP_RADIUS_PX", "CursorPoint", "RecordingVisibility", "SnapCursor"]

#: the cursor snaps to a point at most this far from the mouse (scene pixels)
SNAP_RADIUS_PX = 30.0
#: (plot key, curve name, frequency Hz, value) of a snapped point
CursorPoint = tuple[str, str, float, float]


class SnapCursor:
    """Snapping cursor, readout and difference cursor over the plots of one page.

    Parameters
    ----------
    readout : QLabel
        Where the snapped point (and the difference to the reference) is written.
    name_of : callable
        The name a curve item is read out by (a recording's label, "model", ...).
    unit_of : callable
        The unit of the values of plot ``key`` ("dB", "°" or "").
    """

    def __init__(self, readout: QLabel, name_of: Callable[[pg.PlotDataItem], str],
                 unit_of: Callable[[str], str]) -> None:
        self.readout = readout
        self._name_of = name_of
        self._unit_of = unit_of
        self.plots: dict[str, pg.PlotItem] = {}
        self.snapped: CursorPoint | None = None
        self.reference: CursorPoint | None = None
        self._markers: dict[str, pg.ScatterPlotItem] = {}
        self._crosshairs: list[pg.InfiniteLine] = []
        self._proxies: list[pg.SignalProxy] = []
        self._views: list[pg.GraphicsLayoutWidget] = []

    def attach(self, plots: dict[str, pg.PlotItem],
               views: Sequence[pg.GraphicsLayoutWidget]) -> None:
        """Follow the mouse over ``plots`` (newly built) drawn in ``views``."""
        self.plots = plots
        self._markers = {}
        self._crosshairs = []
        for p in plots.values():
            line = pg.InfiniteLine(angle=90, movable=False, pen=pg.mkPen("#607d8b", width=1))
            line.setVisible(False)
            p.addItem(line, ignoreBounds=True)
            self._crosshairs.append(line)
        for view in views:
            if any(v is view for v in self._views):
                continue  # its scene is already followed (the plots are rebuilt in it)
            self._views.append(view)
            self._proxies.append(pg.SignalProxy(view.scene().sigMouseMoved, rateLimit=30,
                                                slot=self._mouse_moved))
            view.scene().sigMouseClicked.connect(self._clicked)

    def _mouse_moved(self, event: tuple) -> None:
        pos = event[0]
        for key, plot in self.plots.items():
            if plot.isVisible() and plot.sceneBoundingRect().contains(pos):
                point = plot.vb.mapSceneToView(pos)
                self.show_crosshair(key, point.x(), point.y())
                self.snap(key, pos)
                return

    def show_crosshair(self, key: str, x_view: float, y_view: float) -> None:
        """Put the crosshair at view coordinates of plot ``key`` and update the readout."""
        plot = self.plots[key]
        log_x, log_y = plot.ctrl.logXCheck.isChecked(), plot.ctrl.logYCheck.isChecked()
        f = 10**x_view if log_x else x_view
        y = 10**y_view if log_y else y_view
        for line in self._crosshairs:
            line.setVisible(True)
            line.setPos(x_view)
        self.readout.setText(f"{key}:  f = {f:.3f} Hz,  value = {y:.4g}")

    def snap(self, key: str, scene_pos: object) -> CursorPoint | None:
        """Snap the cursor to the nearest shown point of plot ``key`` (within 30 px) and
        read it out; returns (plot, curve name, frequency Hz, value) or None."""
        plot = self.plots[key]
        t = plot.vb.childGroup.sceneTransform()
        best = None
        for item in plot.listDataItems():
            if not item.isVisible():
                continue
            x, y = item.getData()
            if x is None or len(x) == 0:
                continue
            x, y = np.asarray(x, float), np.asarray(y, float)
            sx = t.m11() * x + t.m21() * y + t.dx()
            sy = t.m12() * x + t.m22() * y + t.dy()
            d = np.hypot(sx - scene_pos.x(), sy - scene_pos.y())
            d[~np.isfinite(d)] = np.inf
            if item.opts.get("symbol") is None:
                d = d + 6.0  # a measured point near the cursor wins over a curve through it
            i = int(np.argmin(d))
            if d[i] < SNAP_RADIUS_PX and (best is None or d[i] < best[0]):
                best = (float(d[i]), item, float(x[i]), float(y[i]))
        marker = self._markers.get(key)
        if best is None:
            if marker is not None:
                marker.setData([], [])
            return None
        _, item, xv, yv = best
        if marker is None:
            marker = pg.ScatterPlotItem(size=11, pen=pg.mkPen("#000000", width=1.5),
                                        brush=pg.mkBrush(255, 235, 59, 200))
            plot.addItem(marker, ignoreBounds=True)
            self._markers[key] = marker
        marker.setData([xv], [yv])
        log_x, log_y = plot.ctrl.logXCheck.isChecked(), plot.ctrl.logYCheck.isChecked()
        f = 10**xv if log_x else xv
        value = 10**yv if log_y else yv
        self.snapped = (key, str(self._name_of(item)), f, value)
        self.show_readout()
        return self.snapped

    def _clicked(self, event: object) -> None:
        """A click fixes the snapped point as the reference of the difference cursor."""
        if self.snapped is not None and event.button() == Qt.MouseButton.LeftButton:
            self.set_reference(self.snapped)

    def set_reference(self, point: CursorPoint | None) -> None:
        """Fix ``point`` as the reference of the difference cursor (None: no reference)."""
        self.reference = point
        self.show_readout()

    def show_readout(self) -> None:
        """Write the snapped point and its difference to the reference into the readout."""
        s = self.snapped
        if s is None:
            return
        key, name, f, value = s
        u = self._unit_of(key)
        text = f"{key} · {name}:  f = {f:.3f} Hz,  value = {value:.4g} {u}".rstrip()
        r = self.reference
        if r is not None and r != s:
            text += f"    Δ to reference ({r[1]}, {r[2]:.3f} Hz): Δf = {f - r[2]:+.3f} Hz, " \
                    f"Δ = {value - r[3]:+.4g}"
            if r[3] > 0 and value > 0 and not u:
                text += f" ({20 * math.log10(value / r[3]):+.2f} dB)"
        self.readout.setText(text)
        self.readout.setToolTip(text)


class RecordingVisibility:
    """The plot items drawn for each recording, shown or hidden together in every plot
    as the project says (``Project.hidden_recordings``).

    Parameters
    ----------
    project : Project
    """

    def __init__(self, project: Project) -> None:
        self._project = project
        #: recording index -> the items drawn for it
        self.items: dict[int, list[pg.PlotDataItem]] = {}
        self._recording: dict[int, int] = {}

    def clear(self) -> None:
        """Forget the items (the plots are rebuilt)."""
        self.items = {}
        self._recording = {}

    def own(self, k: int, item: pg.PlotDataItem) -> pg.PlotDataItem:
        """Register ``item`` as drawn for recording ``k`` (shown/hidden together)."""
        self.items.setdefault(k, []).append(item)
        self._recording[id(item)] = k
        item.setVisible(self.shown(k))
        return item

    def recording_of(self, item: object) -> int | None:
        """The index of the recording ``item`` is drawn for, or None."""
        return self._recording.get(id(item))

    def shown(self, k: int) -> bool:
        entries = self._project.recordings
        return k >= len(entries) or entries[k].path not in self._project.hidden_recordings

    def apply(self) -> None:
        """Show or hide every recording's items in every plot (the project's choice)."""
        for k, items in self.items.items():
            shown = self.shown(k)
            for item in items:
                item.setVisible(shown)

    def toggle(self, item: object) -> None:
        """Hide (show) the recording ``item`` is drawn for, in every plot of every page."""
        k = self.recording_of(item)
        if k is None or k >= len(self._project.recordings):
            return
        path = self._project.recordings[k].path
        self._project.set_recording_shown(path, path in self._project.hidden_recordings)

    def follow_legend(self, legend: object, accept: Callable[[object], bool] | None = None
                      ) -> None:
        """A click on an entry of ``legend`` toggles its recording (if ``accept`` it)."""
        if legend is None or not hasattr(legend, "sigSampleClicked"):
            return
        legend.sigSampleClicked.connect(
            lambda item: self.toggle(item) if accept is None or accept(item) else None)
