"""The raw time history of each step of a recording, with the sine fitted to it.

For a recording reduced from time histories: pick a step, see the reference and every
channel as sampled, and the least-squares fit of the reduction
(:func:`sbcore.recordings.timehistory.fit_signals`: fundamental and harmonics, drift
removed) drawn over it, with its SNR and distortion.
"""

from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6.QtWidgets import QComboBox, QDialog, QLabel, QVBoxLayout, QWidget

from sbcore.recordings.timefiles import load_timehistory
from sbcore.recordings.timehistory import estimate_frequency, fit_signals

from .plots import PALETTE, TEXT_COLOR, style_plot

__all__ = ["StepViewer", "fitted_wave"]


def fitted_wave(harmonics: np.ndarray, frequency_hz: float, time_s: np.ndarray) -> np.ndarray:
    """``sum_k Re(C_k exp(i k w t))``: the fitted periodic part (``C_k = a_k - i b_k``)."""
    w = 2 * math.pi * frequency_hz
    t = np.asarray(time_s, float)
    return sum((np.real(c * np.exp(1j * (k + 1) * w * t)) for k, c in enumerate(harmonics)),
               np.zeros_like(t))


class StepViewer(QDialog):
    """Steps of the time-history recording at ``path``."""

    def __init__(self, path: str, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("step_viewer")
        self.setWindowTitle(f"Time history steps — {path}")
        self.resize(900, 620)
        self.data = load_timehistory(path)
        self.step_box = QComboBox()
        self.step_box.setObjectName("step_choice")
        self.step_box.setToolTip("The frequency step to show")
        for i, s in enumerate(self.data.steps):
            f = s.frequency_hz
            self.step_box.addItem(f"step {i + 1}" + ("" if f is None else f": {f:g} Hz"))
        self.info = QLabel()
        self.info.setObjectName("step_info")
        self.info.setWordWrap(True)
        self.view = pg.GraphicsLayoutWidget()
        self.view.setBackground("w")
        layout = QVBoxLayout(self)
        layout.addWidget(self.step_box)
        layout.addWidget(self.info)
        layout.addWidget(self.view, 1)
        self.step_box.currentIndexChanged.connect(self.show_step)
        self.fits: dict[str, object] = {}
        self.show_step(0)

    def show_step(self, index: int) -> None:
        step = self.data.steps[index]
        t = np.asarray(step.time_s, float)
        signals = {"reference": np.asarray(step.reference_m_s2, float),
                   **{k: np.asarray(v, float) for k, v in step.channels.items()}}
        f = step.frequency_hz if step.frequency_hz is not None else \
            estimate_frequency(t, signals["reference"])
        self.fits = fit_signals(t, signals, f)
        self.frequency_hz = float(f)
        self.view.clear()
        words = []
        for row, (name, y) in enumerate(signals.items()):
            fit = self.fits[name]
            plot = self.view.addPlot(row=row, col=0)
            style_plot(plot, f"{name}: samples and fitted sine at {f:g} Hz")
            plot.setLabel("left", name, units="m/s²", color=TEXT_COLOR)
            plot.getAxis("left").enableAutoSIPrefix(False)
            plot.showGrid(x=True, y=True, alpha=0.25)
            color = PALETTE[row % len(PALETTE)]
            wave = fitted_wave(fit.harmonics, f, t)
            offset = float(np.mean(y - wave))  # the drift, for the drawing only
            plot.plot(t, y, pen=None, symbol="o", symbolSize=3, symbolBrush=color,
                      symbolPen=None, name="samples")
            plot.plot(t, wave + offset, pen=pg.mkPen("k", width=1.5), name="fit")
            words.append(f"{name}: amplitude {abs(fit.fundamental):.4g} m/s², SNR "
                         f"{fit.snr_db:.0f} dB, distortion {100 * fit.thd:.1f} %")
        plot.setLabel("bottom", "time", units="s", color=TEXT_COLOR)
        self.info.setText("; ".join(words))
