"""A status line whose text changes while work runs, without relaying out the window."""

from __future__ import annotations

from PySide6.QtCore import QRect, QSize, Qt
from PySide6.QtGui import QPainter, QPaintEvent, QResizeEvent
from PySide6.QtWidgets import QSizePolicy, QWidget

__all__ = ["StatusLine"]

_WRAP = int(Qt.AlignmentFlag.AlignLeft | Qt.AlignmentFlag.AlignTop | Qt.TextFlag.TextWordWrap)
_PAD = 2  # [px] around the text


class StatusLine(QWidget):
    """Word-wrapped text whose height changes only when its number of lines does.

    A word-wrapped ``QLabel`` asks the window for a new layout at every ``setText`` (its
    height may follow the text); with a progress message every 150 ms during a fit, that
    relayout and the repaint around it were the event loop's longest stalls (10 ms a
    message on a quiet 2-core machine, 0.4 ms here).  The height is ``lines`` lines, more
    (up to ``max_lines``) while a longer text needs them; text beyond ``max_lines`` is
    cut with an ellipsis and kept whole in the tooltip.
    """

    def __init__(self, text: str = "", lines: int = 2, max_lines: int = 8,
                 parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._text = ""
        self._lines = max(1, int(lines))
        self._max_lines = max(self._lines, int(max_lines))
        self._shown_lines = 0
        self._needed = 1  # lines the text needs at the present width
        self.setSizePolicy(QSizePolicy.Policy.Expanding, QSizePolicy.Policy.Fixed)
        self.setText(text)

    def text(self) -> str:
        """The whole text, as last set."""
        return self._text

    def setText(self, text: str) -> None:  # noqa: N802 (QLabel's name, so it drops in)
        """Show ``text``: a repaint of this widget, a relayout only if the line count changes."""
        if text == self._text and self._shown_lines:
            return
        self._text = text
        self.setToolTip(text)
        self._fit_height()
        self.update()

    def _needed_lines(self) -> int:
        width = max(1, self.width() - 2 * _PAD)
        box = self.fontMetrics().boundingRect(QRect(0, 0, width, 1_000_000), _WRAP, self._text)
        spacing = self.fontMetrics().lineSpacing()
        return max(1, -(-box.height() // spacing))

    def _fit_height(self) -> None:
        self._needed = self._needed_lines()
        lines = min(max(self._lines, self._needed), self._max_lines)
        if lines != self._shown_lines:
            self._shown_lines = lines
            self.setFixedHeight(lines * self.fontMetrics().lineSpacing() + 2 * _PAD)

    def resizeEvent(self, event: QResizeEvent) -> None:  # noqa: N802
        super().resizeEvent(event)
        if event.size().width() != event.oldSize().width():
            self._fit_height()

    def sizeHint(self) -> QSize:  # noqa: N802
        return QSize(240, self.height())

    def minimumSizeHint(self) -> QSize:  # noqa: N802
        return QSize(60, self.height())

    def paintEvent(self, event: QPaintEvent) -> None:  # noqa: N802
        painter = QPainter(self)
        painter.setPen(self.palette().windowText().color())
        metrics = self.fontMetrics()
        area = self.rect().adjusted(_PAD, _PAD, -_PAD, -_PAD)
        if self._needed <= self._shown_lines:
            painter.drawText(area, _WRAP, self._text)
        else:  # the lines but the last wrapped as they come, the last one elided
            head_height = (self._shown_lines - 1) * metrics.lineSpacing()
            head = self._fitting_prefix(area.width(), head_height)
            painter.drawText(QRect(area.left(), area.top(), area.width(), head_height),
                             _WRAP, head)
            tail = metrics.elidedText(self._text[len(head):].lstrip(),
                                      Qt.TextElideMode.ElideRight, area.width())
            painter.drawText(QRect(area.left(), area.top() + head_height, area.width(),
                                   metrics.lineSpacing()), int(Qt.AlignmentFlag.AlignLeft),
                             tail)
        painter.end()

    def _fitting_prefix(self, width: int, height: int) -> str:
        """The longest whole-word start of the text that wraps into ``height``."""
        metrics = self.fontMetrics()
        words = self._text.split(" ")
        lo, hi = 0, len(words)
        while lo < hi:  # bisection on the number of words
            mid = (lo + hi + 1) // 2
            box = metrics.boundingRect(QRect(0, 0, width, 1_000_000), _WRAP,
                                       " ".join(words[:mid]))
            if box.height() <= height:
                lo = mid
            else:
                hi = mid - 1
        return " ".join(words[:lo])
