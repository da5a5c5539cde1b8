"""Unexplained regions are shaded on the plot of their channel — the clamp force's too —
and hovering a shaded band shows its words as tooltip."""

from __future__ import annotations

import json
import math
from pathlib import Path

from PySide6.QtCore import QPointF
from PySide6.QtWidgets import QToolTip

from sbgui.project import Project

from .interact import hover, move_in

FORCE_WORDS = ("the clamp force in cam_1p5mm.csv, 9.5-12.0 Hz: lags the model as a delay of "
               "0.49 ms would; suspect the force's measurement chain")
ACC2_WORDS = "acc2 in cam_0p5mm.csv, 6.0-7.0 Hz: acc2 alone misses the model"
REPORT = {
    "format": "sbcore-diagnosis/2", "verdict": "unexplained",
    "headline": "The model misses the data and no catalogue effect fits.",
    "baseline": {"parameters": {"large.bending_stiffness_Nm2": 1.8}, "error": 0.06},
    "effects": [],
    "unexplained": [
        {"dataset": "cam_1p5mm.csv", "channel": "force", "f_low_hz": 9.5, "f_high_hz": 12.0,
         "description": FORCE_WORDS, "excess": 80.0},
        {"dataset": "cam_0p5mm.csv", "channel": "acc2", "f_low_hz": 6.0, "f_high_hz": 7.0,
         "description": ACC2_WORDS, "excess": 30.0}],
    "best": {"effects": [], "parameters": {}, "error": 0.06, "bic": 0.0},
    "candidates": [], "mismatch": [], "explanation": "statistics ...",
}


def _hover(panel, channel: str, f_hz: float, qtbot) -> str:
    """Move the mouse onto plot ``channel`` at ``f_hz`` (mid-height) and wait for a
    tooltip; its text."""
    plot = panel.plots[channel]
    (_, _), (y0, y1) = plot.vb.viewRange()
    scene = plot.vb.mapViewToScene(QPointF(math.log10(f_hz), 0.5 * (y0 + y1)))
    pos = panel.before_after.mapFromScene(scene)
    return hover(panel.before_after.viewport(), pos, qtbot)


def test_regions_shaded_on_the_force_plot_with_their_words(make_window, half_model,
                                                            campaign, tmp_path: Path,
                                                            qtbot) -> None:
    project = Project(half_model)
    project.add_recordings(campaign)
    window = make_window(project)
    panel = window.diagnosis_panel
    window.tabs.setCurrentWidget(panel)
    path = tmp_path / "report.json"
    path.write_text(json.dumps(REPORT))
    panel.load_report(str(path))
    qtbot.wait(50)  # the plots laid out
    assert list(panel.plots) == ["acc1", "acc2", "force"]
    assert sorted(name for name, _ in panel.unexplained_items) == ["acc2", "force"]
    region = next(r for name, r in panel.unexplained_items if name == "force")
    lo, hi = region.getRegion()
    assert math.isclose(10 ** lo, 9.5) and math.isclose(10 ** hi, 12.0)
    # a person hovering the shaded band of the force plot reads its words
    assert _hover(panel, "force", 10.7, qtbot) == FORCE_WORDS
    assert _hover(panel, "acc2", 6.5, qtbot) == ACC2_WORDS
    # outside any band: no region's words
    plot = panel.plots["force"]
    (_, _), (y0, y1) = plot.vb.viewRange()
    pos = panel.before_after.mapFromScene(
        plot.vb.mapViewToScene(QPointF(math.log10(15.0), 0.5 * (y0 + y1))))
    move_in(panel.before_after.viewport(), pos, qtbot)
    qtbot.wait(1200)
    assert not (QToolTip.isVisible() and QToolTip.text() in (FORCE_WORDS, ACC2_WORDS))
