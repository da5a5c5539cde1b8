"""``sbgui`` entry point.

``sbgui`` or ``sbgui --demo`` opens the bundled sample project; ``sbgui FILE`` opens a
project (``.sbproj``) or a damper model (``.json``); ``sbgui --screenshot PATH`` renders
the main window offscreen to a PNG and exits.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sbgui", description="Stockbridge damper lab application")
    p.add_argument("file", nargs="?", help="project (.sbproj) or damper model (.json) to open")
    p.add_argument("--demo", action="store_true",
                   help="open the bundled sample project (the default without FILE)")
    p.add_argument("--screenshot", metavar="PATH",
                   help="render the main window offscreen to a PNG and exit")
    p.add_argument("--tab", default="Plots",
                   help="tab shown in the screenshot (Model, Plots, Fit, Diagnosis)")
    p.add_argument("--size", default="1400x860", help="window size WxH of the screenshot")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.screenshot:
        os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

    from PySide6.QtWidgets import QApplication

    from sbcore.errors import InputError

    from .autosave import Autosaver
    from .demo import demo_project
    from .main_window import MainWindow
    from .project import Project

    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setApplicationName("sbgui")
    app.setOrganizationName("sbcore")
    problems: list[InputError] = []
    autosaver = Autosaver()
    recovered = False
    if args.file and not args.screenshot:
        path = Path(args.file)
        try:
            if path.suffix.lower() == ".sbproj":
                project, problems = Project.open(path)
            else:
                project = Project.from_model_file(path)
        except InputError as err:
            print(f"sbgui: {err}", file=sys.stderr)
            return 2
    else:
        project, problems = demo_project()
    if not args.screenshot and autosaver.pending():
        recovered_project = _offer_recovery(autosaver)
        if recovered_project is not None:
            project, problems = recovered_project
            recovered = True
    window = MainWindow(project, autosaver=autosaver)
    if args.screenshot:
        return _screenshot(app, window, args.screenshot, args.tab, args.size)
    window.show()
    window.show_errors("Some files could not be read", problems)
    if recovered:
        window.statusBar().showMessage("recovered the unsaved work of the last session", 8000)
    return app.exec()


def _offer_recovery(autosaver: object) -> tuple[object, list] | None:
    from PySide6.QtWidgets import QMessageBox

    from sbcore.errors import InputError

    answer = QMessageBox.question(
        None, "Recover unsaved work?",
        "The last session did not end normally. Restore its unsaved project?",
        QMessageBox.StandardButton.Yes | QMessageBox.StandardButton.No)
    if answer != QMessageBox.StandardButton.Yes:
        autosaver.discard()  # type: ignore[attr-defined]
        return None
    try:
        return autosaver.recover()  # type: ignore[attr-defined]
    except InputError as err:
        QMessageBox.warning(None, "Recovery failed", str(err))
        return None


def _screenshot(app: object, window: object, path: str, tab: str, size: str) -> int:
    width, _, height = size.partition("x")
    window.resize(int(width), int(height))  # type: ignore[attr-defined]
    tabs = window.tabs  # type: ignore[attr-defined]
    for i in range(tabs.count()):
        if tabs.tabText(i).lower() == tab.lower():
            tabs.setCurrentIndex(i)
    window.show()  # type: ignore[attr-defined]
    for _ in range(5):
        app.processEvents()  # type: ignore[attr-defined]
    ok = window.grab().save(path)  # type: ignore[attr-defined]
    window.autosaver.discard_own()  # type: ignore[attr-defined]
    window.project.mark_clean()  # type: ignore[attr-defined]
    window.close()  # type: ignore[attr-defined]
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
