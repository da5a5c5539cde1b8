"""The app driven with a real mouse: hover, tooltips, clicks, drags and the wheel on the
viewports of every graphics view (issue 12: the schematic segfaulted on hover)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest

from sbgui.project import Project

ROOT = Path(__file__).resolve().parents[2]


def test_hover_over_a_sensor_mark_does_not_crash(tmp_path: Path) -> None:
    """A real mouse move over a sensor of the schematic (in a child process: before the fix
    this killed the interpreter with SIGSEGV, exit 139)."""
    script = textwrap.dedent(f"""
        from pathlib import Path
        from PySide6.QtCore import QPoint
        from PySide6.QtTest import QTest
        from PySide6.QtWidgets import QApplication
        app = QApplication([])
        from sbgui.autosave import Autosaver
        from sbgui.demo import demo_project
        from sbgui.main_window import MainWindow
        project, _ = demo_project()
        window = MainWindow(project, autosaver=Autosaver(Path({str(tmp_path)!r})))
        window.show()
        QTest.qWaitForWindowExposed(window)
        view = window.model_tab.schematic
        for item in view.sensor_items.values():
            centre = view.mapFromScene(item.sceneBoundingRect().center())
            for dx in (-3, 0, 2):
                QTest.mouseMove(view.viewport(), centre + QPoint(dx, 0))
                app.processEvents()
        print("survived", flush=True)
    """)
    env = dict(os.environ, PYTHONPATH=str(ROOT), QT_QPA_PLATFORM="offscreen")
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, (done.returncode, done.stderr[-2000:])
    assert "survived" in done.stdout


def test_drag_a_sensor_with_the_mouse(make_window, half_model, qtbot) -> None:
    """Press on a sensor mark, move, release: its position changes by the dragged distance,
    in one undo step."""
    window = make_window(Project(half_model))
    view = window.model_tab.schematic
    name = half_model.sensors[0].name
    item = view.sensor_items[name]
    before = window.project.damper.sensor(name).position_m
    start = view.mapFromScene(item.sceneBoundingRect().center())
    target_scene = item.sceneBoundingRect().center().x() + 20.0  # 20 mm farther out
    end = view.mapFromScene(target_scene, item.sceneBoundingRect().center().y())
    vp = view.viewport()
    QTest.mouseMove(vp, start)
    QTest.mousePress(vp, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, start)
    for k in range(1, 11):
        QTest.mouseMove(vp, start + (end - start) * (k / 10))
        qtbot.wait(5)
    QTest.mouseRelease(vp, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, end)
    after = window.project.damper.sensor(name).position_m
    direction = half_model.arm(half_model.sensors[0].arm).direction
    assert after - before == pytest.approx(direction * 0.020, abs=0.0015)
    window.project.undo()
    assert window.project.damper.sensor(name).position_m == pytest.approx(before)
