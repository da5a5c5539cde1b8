"""Natural frequencies and the animated shape of the selected mode.

Frequencies and shapes come from :func:`sbcore.response.modes`; deflections along each
arm from :meth:`sbcore.response.ModeSet.deflection`.  The animation scales the shape by
cos(phase) on a timer; the drawing is normalised to the largest deflection shown.
"""

from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QTimer
from PySide6.QtWidgets import (
    QCheckBox,
    QHBoxLayout,
    QLabel,
    QListWidget,
    QVBoxLayout,
    QWidget,
)

from sbcore.response import ModeSet, modes

from ..project import Project

__all__ = ["ModesPanel"]

MAX_LISTED_MODES = 8
FRAME_MS = 40
FRAMES_PER_CYCLE = 40
ARM_COLORS = ("#1565c0", "#2e7d32")


class ModesPanel(QWidget):
    """List of natural frequencies and an animated mode shape plot."""

    def __init__(self, project: Project, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._project = project
        self._modes: ModeSet | None = None
        self._phase = 0
        self.frequency_list = QListWidget()
        self.frequency_list.setObjectName("natural_frequencies")
        self.frequency_list.setMaximumWidth(170)
        self.frequency_list.currentRowChanged.connect(self._draw)
        self.animate = QCheckBox("Animate")
        self.animate.setChecked(True)
        self.animate.toggled.connect(self._on_animate)
        self.animate.setToolTip("Animate the selected mode shape")
        self.frequency_list.setToolTip("Undamped natural frequencies; select one to see its "
                                       "shape")
        self.plot = pg.PlotWidget()
        self.plot.setBackground("w")
        self.plot.setLabel("bottom", "x along the damper", units="m")
        self.plot.setLabel("left", "relative deflection (normalised)")
        self.plot.showGrid(x=True, y=True, alpha=0.3)
        self.plot.setYRange(-1.2, 1.2)
        self.plot.addLegend(offset=(5, 5))
        self.title = QLabel()
        left = QVBoxLayout()
        left.addWidget(QLabel("Natural frequencies"))
        left.addWidget(self.frequency_list)
        left.addWidget(self.animate)
        right = QVBoxLayout()
        right.addWidget(self.title)
        right.addWidget(self.plot)
        layout = QHBoxLayout(self)
        layout.addLayout(left)
        layout.addLayout(right, 1)
        self._curves: dict[str, tuple[pg.PlotDataItem, pg.PlotDataItem]] = {}
        self._timer = QTimer(self)
        self._timer.setInterval(FRAME_MS)
        self._timer.timeout.connect(self._tick)
        project.model_changed.connect(self.refresh)
        self.refresh()
        self._timer.start()

    @property
    def frequencies_hz(self) -> np.ndarray:
        assert self._modes is not None
        return self._modes.frequency_hz

    def refresh(self) -> None:
        d = self._project.damper
        self._modes = modes(d)
        row = max(self.frequency_list.currentRow(), 0)
        self.frequency_list.blockSignals(True)
        self.frequency_list.clear()
        for i, f in enumerate(self._modes.frequency_hz[:MAX_LISTED_MODES]):
            self.frequency_list.addItem(f"mode {i + 1}: {f:8.2f} Hz")
        self.frequency_list.setCurrentRow(min(row, self.frequency_list.count() - 1))
        self.frequency_list.blockSignals(False)
        self.plot.clear()
        self._curves = {}
        for k, arm in enumerate(d.arms):
            color = ARM_COLORS[k % len(ARM_COLORS)]
            cable = self.plot.plot(pen=pg.mkPen(color, width=2), name=f"{arm.name} cable")
            weight = self.plot.plot(pen=pg.mkPen(color, width=9))
            self._curves[arm.name] = (cable, weight)
        self.plot.addItem(pg.InfiniteLine(0, angle=90, pen=pg.mkPen("#37474f", width=3)))
        self._draw()

    def _shape(self, mode: int) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray,
                                                   np.ndarray]]:
        assert self._modes is not None
        out = {}
        for arm in self._project.damper.arms:
            L = arm.cable.length_m
            s_cable = np.linspace(0.0, L, 41)
            reach = L + max(2 * arm.weight.cg_offset_m, 0.012)
            s_weight = np.array([L, reach])
            v_cable = self._modes.deflection(arm.name, s_cable)[:, mode]
            v_weight = self._modes.deflection(arm.name, s_weight)[:, mode]
            out[arm.name] = (arm.direction * s_cable, v_cable, arm.direction * s_weight, v_weight)
        return out

    def _draw(self) -> None:
        if self._modes is None or self.frequency_list.currentRow() < 0:
            return
        mode = self.frequency_list.currentRow()
        shapes = self._shape(mode)
        scale = max(max(np.max(np.abs(v)), np.max(np.abs(w))) for _, v, _, w in shapes.values())
        scale = scale if scale > 0 else 1.0
        factor = math.cos(2 * math.pi * self._phase / FRAMES_PER_CYCLE)
        for name, (x, v, xw, vw) in shapes.items():
            cable, weight = self._curves[name]
            cable.setData(x, factor * v / scale)
            weight.setData(xw, factor * vw / scale)
        f = self._modes.frequency_hz[mode]
        self.title.setText(f"Mode {mode + 1} at {f:.2f} Hz (undamped), "
                           "deflection relative to the clamp")

    def _tick(self) -> None:
        self._phase = (self._phase + 1) % FRAMES_PER_CYCLE
        if self.isVisible():
            self._draw()

    def _on_animate(self, on: bool) -> None:
        if on:
            self._timer.start()
        else:
            self._timer.stop()
            self._phase = 0
            self._draw()
