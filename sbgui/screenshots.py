"""Render every panel of the demo project to PNGs: ``python -m sbgui.screenshots DIR``.

The fit and the diagnosis are run to completion first (their generators consumed here,
outside any slot), so the Fit and Diagnosis pages show real results.  The Model and Plots
pages are then rendered with :data:`SAMPLE_NONLINEAR` applied to the model (strand
friction, close to the sample campaign's truth), so they show the nonlinear element and the
per-recording harmonic-balance curves.  ``python -m sbgui.screenshots DIR [WxH] [page ...]``
renders only the named pages (e.g. ``model plots_residuals``).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["render_all", "SAMPLE_NONLINEAR", "PAGES"]

#: the sample half model's parameters with strand friction, near the campaign's truth
SAMPLE_NONLINEAR = {"large.bending_stiffness_Nm2": 2.05, "large.eta_i_rad_s": 3.5}
PAGES = ("fit", "diagnosis", "model", "plots_transmissibility", "plots_force_impedance_power",
         "plots_residuals", "plots_nyquist", "plots_resonances", "cursor_readout",
         "diagnosis_cursor", "model_refused_value", "report")


def _nonlinear_sample(damper):  # noqa: ANN001, ANN202
    from dataclasses import replace

    from sbcore.nonlinear import StrandFriction
    from sbcore.parameters import with_parameters

    return replace(with_parameters(damper, SAMPLE_NONLINEAR),
                   nonlinear=(StrandFriction("large", 0.25, (0.08, 0.16, 0.32)),))


def render_all(folder: Path, size: tuple[int, int] = (1280, 800),
               pages: tuple[str, ...] = PAGES) -> list[Path]:
    """Every page (or ``pages``) at ``size`` (the smallest lab laptop screen by default)."""
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    from PySide6.QtWidgets import QApplication, QWidget

    from .autosave import Autosaver
    from .demo import demo_project
    from .main_window import MainWindow
    from .workers import DiagnosisJob, FitJob

    app = QApplication.instance() or QApplication(sys.argv[:1])
    project, _ = demo_project()
    cams = [e.recording for e in project.recordings if e.test == "cam"] or \
        [e.recording for e in project.recordings]
    if "fit" in pages:
        job = FitJob(project.damper, [e.recording for e in project.recordings],
                     project.fit_setup)
        gen = job.run()
        try:
            while True:
                next(gen)
        except StopIteration as stop:
            project.add_fit(stop.value)
    if "diagnosis" in pages or "diagnosis_cursor" in pages:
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
    order = [("fit", window.fit_panel, None), ("diagnosis", window.diagnosis_panel, None),
             ("diagnosis_cursor", window.diagnosis_panel, None),
             ("model", window.model_tab, None), ("plots_transmissibility", window.plots, 0),
             ("plots_force_impedance_power", window.plots, 1),
             ("plots_residuals", window.plots, 2), ("plots_nyquist", window.plots, 3),
             ("plots_resonances", window.plots, 4), ("cursor_readout", window.plots, 0),
             ("model_refused_value", window.model_tab, None)]
    window.show_guidance(True)
    folder.mkdir(parents=True, exist_ok=True)
    nonlinear_applied = False
    for name, page, sub in order:
        if name not in pages:
            continue
        if name not in ("fit", "diagnosis", "diagnosis_cursor") and not nonlinear_applied:
            project.set_damper(_nonlinear_sample(project.damper), "apply strand friction")
            nonlinear_applied = True
        window.tabs.setCurrentWidget(page)
        if sub is not None:
            window.plots.tabs.setCurrentIndex(sub)
        for _ in range(6):
            app.processEvents()
        if page is window.plots:
            runner = window.plots.runner
            while not runner.done:  # the harmonic balance runs on worker threads
                app.processEvents()
                time.sleep(0.01)
            for _ in range(30):
                app.processEvents()
                time.sleep(0.01)
        if page is window.diagnosis_panel:
            runner = window.diagnosis_panel.after_runner
            while runner.busy:  # the "after" curves of a nonlinear best model
                app.processEvents()
                time.sleep(0.01)
            for _ in range(10):
                app.processEvents()
        if page is window.model_tab:
            editor = window.model_tab.editor
            for _ in range(6):
                app.processEvents()
            box = editor.findChild(QWidget, "nonlinear_box")
            if box is not None:
                editor.ensureWidgetVisible(box, 0, 10)
                editor.horizontalScrollBar().setValue(0)
            for _ in range(6):
                app.processEvents()
        if name == "cursor_readout":
            plots = window.plots
            key = [k for k in plots.plots if k.endswith(".magnitude")][-1]
            _point_the_cursor(app, plots.transmissibility_view, plots.plots[key])
        if name == "diagnosis_cursor":
            panel = window.diagnosis_panel
            _point_the_cursor(app, panel.before_after, list(panel.plots.values())[-1])
        if name == "model_refused_value":
            _type_a_refused_value(app, window.model_tab.editor)
        path = folder / f"{name}.png"
        window.grab().save(str(path))
        shots.append(path)
    if "report" in pages:
        shots += _report_pages(window, folder)
    window.autosaver.discard_own()
    window.project.mark_clean()  # type: ignore[attr-defined]
    window.close()
    return shots


def _point_the_cursor(app, view, plot) -> None:  # noqa: ANN001
    """Hover a measured point of ``plot`` (in the layout ``view``), click it (the
    reference), hover another: the readout shows the snapped values and the difference."""
    from PySide6.QtCore import QPoint, QPointF, Qt
    from PySide6.QtTest import QTest

    item = next(i for i in plot.listDataItems() if i.name() and i.opts.get("symbol"))
    x, y = item.getData()
    vp = view.viewport()

    def at(i: int) -> QPoint:
        return view.mapFromScene(plot.vb.mapViewToScene(QPointF(x[i], y[i])))

    i_peak = int(np.nanargmax(y))
    for i, click in ((i_peak, True), (min(i_peak + 12, len(x) - 1), False)):
        QTest.mouseMove(vp, at(i))
        for _ in range(10):
            app.processEvents()
            time.sleep(0.01)
        if click:
            QTest.mouseClick(vp, Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier,
                             at(i))


def _type_a_refused_value(app, editor) -> None:  # noqa: ANN001
    from PySide6.QtCore import Qt
    from PySide6.QtTest import QTest

    field = editor.field(next(n for n in editor._fields if n.endswith("mass_per_length_kg_m")))  # noqa: SLF001
    editor.ensureWidgetVisible(field)
    field.edit.setFocus()
    QTest.keyClick(field.edit, Qt.Key.Key_A, Qt.KeyboardModifier.ControlModifier)
    QTest.keyClicks(field.edit, "25")
    QTest.keyClick(field.edit, Qt.Key.Key_Return)
    for _ in range(6):
        app.processEvents()


def _report_pages(window, folder: Path) -> list[Path]:  # noqa: ANN001
    """The PDF report, and its pages as PNG (``pdftoppm``, poppler-utils) when available."""
    import shutil
    import subprocess

    from . import exports

    pdf = folder / "report.pdf"
    exports.export_pdf_report(window.project, window.plots, pdf,
                              schematic=window.model_tab.schematic)
    if shutil.which("pdftoppm") is None:
        print("pdftoppm not found (apt-get install poppler-utils): no report page PNGs")
        return [pdf]
    for old in folder.glob("report_page-*.png"):
        old.unlink()
    subprocess.run(["pdftoppm", "-r", "60", "-png", str(pdf), str(folder / "report_page")],
                   check=True)
    return [pdf, *sorted(folder.glob("report_page-*.png"))]


if __name__ == "__main__":
    args = sys.argv[1:]
    w, _, h = (args[1] if len(args) > 1 else "1280x800").partition("x")
    chosen = tuple(a for a in args[2:] if a in PAGES) or PAGES
    for p in render_all(Path(args[0] if args else "docs/screenshots"), (int(w), int(h)),
                        chosen):
        print(p)
