"""Lab-tool behaviour (issue 12): shortcuts (Ctrl+Enter run, Esc cancel, F1 help), Help /
About with the version, the first-start workflow guide, bundled icons and style sheet."""

from __future__ import annotations

from dataclasses import replace

from PySide6.QtCore import Qt
from PySide6.QtTest import QTest

import sbcore
from sbcore.resources import resource_path
from sbgui.project import Project


def _focus(window, qtbot) -> None:
    """Make ``window`` the focus window (shortcuts act on the focus window)."""
    from PySide6.QtGui import QGuiApplication

    window.activateWindow()
    window.windowHandle().requestActivate()
    qtbot.waitUntil(lambda: QGuiApplication.focusWindow() is window.windowHandle(),
                    timeout=3000)


def test_ctrl_enter_runs_and_esc_cancels_the_fit(make_window, half_model, campaign,
                                                 qtbot) -> None:
    project = Project(half_model)
    project.add_recordings(campaign)
    setup = project.fit_setup
    project.set_fit_setup(replace(setup, settings=replace(setup.settings, population=20,
                                                          generations=500, patience=500)))
    window = make_window(project)
    window.tabs.setCurrentWidget(window.fit_panel)
    _focus(window, qtbot)
    QTest.keyClick(window.windowHandle(), Qt.Key.Key_Return, Qt.KeyboardModifier.ControlModifier)
    assert window.fit_panel.running
    qtbot.wait(300)
    QTest.keyClick(window.windowHandle(), Qt.Key.Key_Escape)
    qtbot.waitUntil(lambda: not window.fit_panel.running, timeout=5000)
    assert project.latest_fit is not None and project.latest_fit.stopped


def test_f1_help_and_about_with_the_version(make_window, half_model, qtbot) -> None:
    window = make_window(Project(half_model))
    _focus(window, qtbot)
    QTest.keyClick(window.windowHandle(), Qt.Key.Key_F1)
    assert window.help_dialog.isVisible()
    assert "Ctrl+Enter" in window.help_dialog.browser.toPlainText()
    window.help_dialog.close()
    window.show_about()
    assert sbcore.__version__ in window.about_box.text()
    window.about_box.close()


def test_first_start_guidance_follows_the_workflow(make_window, half_model, campaign,
                                                   qtbot) -> None:
    window = make_window(Project(half_model))  # a fresh settings file: the first start
    guide = window.guidance
    assert guide.isVisible()
    assert "1. model ✓" in guide.text() and "2. recordings ·" in guide.text()
    assert "Open recordings" in guide.text()  # what to do next
    window.open_recordings([str(p) for p in campaign])
    assert "2. recordings (2) ✓" in guide.text() and "Fit page" in guide.text()
    window.show_guidance(False)
    assert not guide.isVisible()
    again = make_window(Project(half_model))  # the next start: not shown again
    assert not again.guidance.isVisible()


def test_bundled_icons_and_style(make_window, half_model) -> None:
    from PySide6.QtWidgets import QApplication, QToolBar

    from sbgui.style import apply_style, icon

    for name in ("sbgui", "open", "save", "recordings", "run", "cancel", "report", "help"):
        assert resource_path("icons", f"{name}.svg").is_file()
        assert not icon(name).isNull()
    assert resource_path("templates", "report.html").is_file()
    app = QApplication.instance()
    apply_style(app)
    assert "invalid" in app.styleSheet() and not app.windowIcon().isNull()
    window = make_window(Project(half_model))
    bar = window.findChild(QToolBar, "main_toolbar")
    assert all(a.toolTip() and not a.icon().isNull() for a in bar.actions())
    app.setStyleSheet("")


def test_every_control_of_the_core_pages_has_a_tooltip(make_window, half_model, campaign,
                                                       qtbot) -> None:
    """Buttons, fields, boxes and lists of Model, Plots, Fit, Diagnosis, the Recordings dock
    and the toolbar explain themselves."""
    from PySide6.QtWidgets import (
        QAbstractButton,
        QAbstractSpinBox,
        QComboBox,
        QLineEdit,
        QListWidget,
        QTableWidget,
    )

    project = Project(half_model)
    project.add_recordings(campaign)
    window = make_window(project)
    roots = [window.model_tab, window.plots, window.fit_panel, window.diagnosis_panel,
             window.recordings_panel]
    missing = []
    for root in roots:
        for cls in (QAbstractButton, QLineEdit, QComboBox, QAbstractSpinBox, QListWidget):
            for w in root.findChildren(cls):
                if w.objectName().startswith("qt_") or w.objectName().startswith("Scroll") \
                        or isinstance(w.parent(), QTableWidget):
                    continue
                if isinstance(w.parent(), (QComboBox, QAbstractSpinBox)):
                    continue  # the line edit inside a box: the box has the tooltip
                if not w.toolTip():
                    missing.append((type(root).__name__, type(w).__name__, w.objectName(),
                                    getattr(w, "text", lambda: "")()))
    assert missing == []
