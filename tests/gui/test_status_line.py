"""The status line: new progress texts repaint it alone; long texts still show whole."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import QEvent, QObject
from PySide6.QtGui import QImage
from PySide6.QtWidgets import QLabel, QVBoxLayout, QWidget

from sbgui.panels.status_line import StatusLine


class _LayoutRequests(QObject):
    def __init__(self) -> None:
        super().__init__()
        self.count = 0

    def eventFilter(self, watched: QObject, event: QEvent) -> bool:  # noqa: N802
        if event.type() == QEvent.Type.LayoutRequest:
            self.count += 1
        return False


def _requests_while_progress(qtbot, line: QWidget) -> int:
    page = QWidget()
    qtbot.addWidget(page)
    layout = QVBoxLayout(page)
    layout.addWidget(QLabel("above"))
    layout.addWidget(line)
    page.resize(400, 200)
    page.show()
    qtbot.waitExposed(page)
    qtbot.wait(50)
    watcher = _LayoutRequests()
    page.installEventFilter(watcher)
    for generation in range(10):
        line.setText(f"ga: generation {generation}/200, best cost {0.123 * generation:.4g}, "
                     f"{200 * generation} evaluations; about {60 - generation} s left")
        qtbot.wait(5)
    page.removeEventFilter(watcher)
    return watcher.count


def test_progress_texts_do_not_relayout_the_page(qtbot) -> None:
    wrapped = QLabel("")
    wrapped.setWordWrap(True)
    assert _requests_while_progress(qtbot, wrapped) > 0  # what the status line avoids
    assert _requests_while_progress(qtbot, StatusLine("", lines=2)) == 0


def test_a_longer_text_grows_the_line_then_is_cut_with_its_whole_in_the_tooltip(qtbot) -> None:
    page = QWidget()
    qtbot.addWidget(page)
    line = StatusLine("ready", lines=2, max_lines=4)
    QVBoxLayout(page).addWidget(line)
    page.resize(300, 400)
    page.show()
    qtbot.waitExposed(page)
    spacing = line.fontMetrics().lineSpacing()
    two = line.height()
    assert two >= 2 * spacing
    reason = "recordings/cam_3.csv line 17, field 'frequency_Hz': not a number ('1,2.5') "
    line.setText(reason * 2)
    qtbot.waitUntil(lambda: line.height() > two, timeout=2_000)
    assert line.height() < 5 * spacing + 10
    line.setText(reason * 20)
    qtbot.wait(20)
    assert line.height() < 5 * spacing + 10  # at most four lines
    assert line.text() == reason * 20 and line.toolTip() == reason * 20
    inked = _inked_rows(line)
    assert inked[-spacing:].any()  # the cut text's last, elided line is drawn
    line.setText("ready")
    qtbot.waitUntil(lambda: line.height() == two, timeout=2_000)
    inked = _inked_rows(line)
    assert inked[:spacing + 2].any() and not inked[spacing + 2:].any()  # one line of ink


def _inked_rows(line: StatusLine) -> np.ndarray:
    """Which pixel rows of the line's picture hold text (pixels darker than the background)."""
    image = line.grab().toImage().convertToFormat(QImage.Format.Format_Grayscale8)
    width, height = image.width(), image.height()
    pixels = np.frombuffer(image.constBits(), np.uint8,
                           count=image.bytesPerLine() * height).reshape(height, -1)[:, :width]
    return (pixels < 128).any(axis=1)
