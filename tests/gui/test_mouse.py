"""The app driven with a real mouse: hover, tooltips, clicks, drags and the wheel on the
viewports of every graphics view (issue 12: the schematic segfaulted on hover)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from PySide6.QtCore import QPoint, Qt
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


def _wheel(widget, pos: QPoint, delta: int) -> None:
    from PySide6.QtCore import QPointF
    from PySide6.QtGui import QWheelEvent
    from PySide6.QtWidgets import QApplication

    local = QPointF(pos)
    event = QWheelEvent(local, QPointF(widget.mapToGlobal(pos)), QPoint(0, 0),
                        QPoint(0, delta), Qt.MouseButton.NoButton,
                        Qt.KeyboardModifier.NoModifier, Qt.ScrollPhase.NoScrollPhase, False)
    QApplication.sendEvent(widget, event)


def _tooltip(widget, pos: QPoint) -> None:
    from PySide6.QtCore import QEvent
    from PySide6.QtGui import QHelpEvent
    from PySide6.QtWidgets import QApplication

    QApplication.sendEvent(widget, QHelpEvent(QEvent.Type.ToolTip, pos, widget.mapToGlobal(pos)))


def _sweep(view, qtbot) -> int:
    """Hover, tooltip, click, drag and wheel over a grid of points of ``view``'s viewport."""
    vp = view.viewport()
    w, h = vp.width(), vp.height()
    n = 0
    for fx in (0.08, 0.3, 0.5, 0.7, 0.92):
        for fy in (0.1, 0.4, 0.6, 0.9):
            p = QPoint(int(fx * w), int(fy * h))
            QTest.mouseMove(vp, p)
            _tooltip(vp, p)
            QTest.mouseClick(vp, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, p)
            n += 1
    for fx, fy in ((0.3, 0.4), (0.6, 0.5)):
        p = QPoint(int(fx * w), int(fy * h))
        QTest.mousePress(vp, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier, p)
        for k in range(1, 6):
            QTest.mouseMove(vp, p + QPoint(8 * k, 3 * k))
        QTest.mouseRelease(vp, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                           p + QPoint(40, 15))
        _wheel(vp, p, 120)
        _wheel(vp, p, -120)
        n += 1
    qtbot.wait(5)
    return n


def test_mouse_sweep_over_every_view_of_every_page(make_window, qtbot) -> None:
    """Every graphics view of every page (and of every sub-tab) of the demo survives a
    mouse sweep: hover, tooltip, click, drag, wheel."""
    from PySide6.QtWidgets import QGraphicsView, QTabWidget

    from sbgui.demo import demo_project

    project, _ = demo_project()
    window = make_window(project)
    swept: list[str] = []
    for index in range(window.tabs.count()):
        window.tabs.setCurrentIndex(index)
        page = window.tabs.widget(index)
        inner = [t for t in page.findChildren(QTabWidget)]
        choices = [(None, None)] + [(t, i) for t in inner for i in range(t.count())]
        for tabs, sub in choices:
            if tabs is not None:
                tabs.setCurrentIndex(sub)
            qtbot.wait(20)
            for view in page.findChildren(QGraphicsView):
                if view.isVisible() and view.viewport().width() > 20:
                    name = f"{window.tabs.tabText(index)}/{view.__class__.__name__}"
                    if tabs is not None:
                        name += f"/{tabs.tabText(sub)}"
                    if name in swept:
                        continue
                    _sweep(view, qtbot)
                    swept.append(name)
    assert window.isVisible()
    print("swept:", swept)
    pages = {s.split("/")[0] for s in swept}
    assert {"Model", "Plots", "Fit", "Diagnosis"} <= pages, swept
    assert len(swept) >= 8, swept
    window.project.mark_clean()
