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

__all__ = ["main", "launch", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sbgui", description="Stockbridge damper lab application")
    p.add_argument("file", nargs="?", help="project (.sbproj) or damper model (.json) to open")
    p.add_argument("--demo", action="store_true",
                   help="open the bundled sample project (the default without FILE)")
    p.add_argument("--screenshot", metavar="PATH",
                   help="render the main window offscreen to a PNG and exit")
    p.add_argument("--tab", default="Plots",
                   help="tab shown in the screenshot (Model, Plots, Fit, Diagnosis, ...)")
    p.add_argument("--size", default="1400x860", help="window size WxH of the screenshot")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="processes that solve a harmonic-balance fit's population in parallel "
                        "(default: one per core, at most 4; 1: in the application's process)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run sbgui; the exit code (2: a file given on the command line is damaged).

    Harmonic-balance fits solve their populations in worker processes (one per core, at
    most 4, unless ``--workers`` says otherwise); :func:`launch` alone (tests) keeps the
    library's single process unless ``--workers`` is given.
    """
    from sbcore.fitting.nonlinear import set_population_workers

    set_population_workers(None)
    window = launch(argv)
    if isinstance(window, int):
        return window
    from PySide6.QtWidgets import QApplication

    return QApplication.instance().exec()


def launch(argv: Sequence[str] | None = None) -> object:
    """Everything of :func:`main` but the event loop: the shown main window, or the exit
    code of a non-interactive run (``--screenshot``).  Tests drive the window it returns."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.workers is not None:
        if args.workers < 1:
            parser.error(f"--workers must be at least 1, got {args.workers}")
        from sbcore.fitting.nonlinear import set_population_workers

        set_population_workers(args.workers)
    if args.screenshot:
        os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

    from PySide6.QtWidgets import QApplication

    from sbcore.errors import InputError

    from .autosave import Autosaver
    from .demo import demo_project
    from .main_window import MainWindow

    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setApplicationName("sbgui")
    app.setOrganizationName("sbcore")
    from .style import apply_style

    apply_style(app)
    problems: list[InputError] = []
    autosaver = Autosaver()
    recovered = False
    open_error: InputError | None = None
    project = None
    if args.file:
        try:
            project, problems = _open_file(Path(args.file))
        except InputError as err:
            if args.screenshot:  # non-interactive: the message and exit code 2
                print(f"sbgui: {err}", file=sys.stderr)
                return 2
            open_error = err  # interactive: a dialog, and the app stays up
    if project is None:
        project, problems = demo_project()
    recovery_error: InputError | None = None
    if not args.screenshot and open_error is None:
        try:
            recovered_project = _offer_recovery(autosaver)
        except InputError as err:
            recovered_project, recovery_error = None, err
        if recovered_project is not None:
            project, problems = recovered_project
            recovered = True
    window = MainWindow(project, autosaver=autosaver)
    if args.screenshot:
        return _screenshot(app, window, args.screenshot, args.tab, args.size)
    window.show()
    if open_error is not None:
        window.show_errors("Cannot open", [open_error])
    elif recovery_error is not None:
        window.show_errors("Recovery failed", [recovery_error])
    else:
        window.show_missing(problems)
    if recovered:
        window.statusBar().showMessage("recovered the unsaved work of the last session", 8000)
    return window


def _open_file(path: Path) -> tuple[object, list]:
    """A project (``.sbproj``) or a new project around a model file; typed errors only."""
    from .project import Project

    if path.suffix.lower() == ".sbproj":
        return Project.open(path)
    return Project.from_model_file(path), []


def _offer_recovery(autosaver: object) -> tuple[object, list] | None:
    """Offer the newest recovery copy of an ended session: Restore / Keep / Discard.

    Raises :class:`InputError` when the copy is damaged (it is then kept aside).
    """
    from PySide6.QtWidgets import QMessageBox

    orphans = autosaver.orphans()  # type: ignore[attr-defined]
    if not orphans:
        return None
    orphan = orphans[0]
    box = QMessageBox(QMessageBox.Icon.Question, "Recover unsaved work?",
                      "A session of sbgui did not end normally. Restore its unsaved project?")
    box.setObjectName("recovery_dialog")
    box.setInformativeText(orphan.description
                           + (f"\n({len(orphans) - 1} more copies wait)" if len(orphans) > 1
                              else ""))
    restore = box.addButton("Restore", QMessageBox.ButtonRole.AcceptRole)
    box.addButton("Keep for later", QMessageBox.ButtonRole.RejectRole)
    discard = box.addButton("Discard", QMessageBox.ButtonRole.DestructiveRole)
    box.setDefaultButton(restore)
    box.exec()
    clicked = box.clickedButton()
    if clicked is discard:
        autosaver.discard(orphan)  # type: ignore[attr-defined]
        return None
    if clicked is not restore:
        return None
    return autosaver.recover(orphan)  # type: ignore[attr-defined]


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
