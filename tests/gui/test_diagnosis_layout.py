"""The diagnosis page with a three-step ladder and many unexplained regions at a laptop's
window size: no text is squeezed under a table or cut at the splitter (seen on the demo:
the headline overlapped the ladder, the captions widened the column past its edge)."""

from __future__ import annotations

import json
from pathlib import Path

from PySide6.QtCore import QPoint
from PySide6.QtWidgets import QLabel, QSplitter

from sbgui.project import Project

from .test_diagnosis_ladder import REPORT


def test_texts_keep_their_height_and_stay_inside_the_column(make_window, half_model,
                                                            tmp_path: Path, qtbot) -> None:
    report = dict(REPORT)
    report["verdict"] = "missing_arm"
    report["headline"] = " ".join(["The model leaves out three things, found clearly."] * 6)
    region = dict(REPORT["unexplained"][0])
    region["description"] = " ".join(["acc2 alone lags the model; suspect its chain."] * 4)
    report["unexplained"] = [region] * 6
    path = tmp_path / "report.json"
    path.write_text(json.dumps(report))
    window = make_window(Project(half_model))
    window.resize(1400, 900)
    panel = window.diagnosis_panel
    window.tabs.setCurrentWidget(panel)
    panel.load_report(str(path))
    qtbot.wait(50)
    split = panel.findChild(QSplitter)
    edge = split.mapTo(window, QPoint(split.sizes()[0], 0)).x()  # the column's right edge
    labels = [w for w in panel.findChildren(QLabel) if w.isVisible() and w.text()
              and not split.widget(1).isAncestorOf(w)]
    assert panel.verdict in labels and panel.headline in labels and panel.unexplained in labels
    for label in labels:
        if label.wordWrap():
            assert label.height() >= label.heightForWidth(label.width()) - 1, label.text()[:60]
        right = label.mapTo(window, QPoint(label.width(), 0)).x()
        assert right <= edge + 1, label.text()[:60]
