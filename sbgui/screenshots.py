"""Render every panel of the demo project to PNGs: ``python -m sbgui.screenshots DIR``.

The fit and the diagnosis are run to completion first (their generators consumed here,
outside any slot), so the Fit and Diagnosis pages show real results.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

__all__ = ["render_all"]


def render_all(folder: Path, size: tuple[int, int] = (1280, 800)) -> list[Path]:
    """Every page at ``size`` (the smallest lab laptop screen by default) to ``folder``."""
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    from PySide6.QtWidgets import QApplication

    from .autosave import Autosaver
    from .demo import demo_project
    from .main_window import MainWindow
    from .workers import DiagnosisJob, FitJob

    app = QApplication.instance() or QApplication(sys.argv[:1])
    project, _ = demo_project()
    cams = [e.recording for e in project.recordings if e.test == "cam"] or \
        [e.recording for e in project.recordings]
    job = FitJob(project.damper, [e.recording for e in project.recordings], project.fit_setup)
    gen = job.run()
    try:
        while True:
            next(gen)
    except StopIteration as stop:
        project.add_fit(stop.value)
    diag = DiagnosisJob(project.damper, cams, seed=1).run()
    try:
        while True:
            next(diag)
    except StopIteration as stop:
        if stop.value is not None:
            project.set_diagnosis(stop.value)
    window = MainWindow(project, autosaver=Autosaver(folder / ".recovery"))
    window.resize(*size)
    window.show()
    window.fit_panel.show_latest_result()
    shots = []
    pages = [("model", window.model_tab, None), ("plots_transmissibility", window.plots, 0),
             ("plots_force_impedance_power", window.plots, 1),
             ("plots_residuals", window.plots, 2), ("fit", window.fit_panel, None),
             ("diagnosis", window.diagnosis_panel, None)]
    folder.mkdir(parents=True, exist_ok=True)
    for name, page, sub in pages:
        window.tabs.setCurrentWidget(page)
        if sub is not None:
            window.plots.tabs.setCurrentIndex(sub)
        for _ in range(6):
            app.processEvents()
        path = folder / f"{name}.png"
        window.grab().save(str(path))
        shots.append(path)
    window.autosaver.discard_own()
    window.project.mark_clean()  # type: ignore[attr-defined]
    window.close()
    return shots


if __name__ == "__main__":
    args = sys.argv[1:]
    w, _, h = (args[1] if len(args) > 1 else "1280x800").partition("x")
    for p in render_all(Path(args[0] if args else "docs/screenshots"), (int(w), int(h))):
        print(p)
