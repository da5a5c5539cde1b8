"""The project window: layout and actions only; state lives in :class:`Project`."""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from PySide6.QtCore import Qt, QTimer
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import (
    QDockWidget,
    QFileDialog,
    QLabel,
    QMainWindow,
    QMessageBox,
    QTabWidget,
    QVBoxLayout,
    QWidget,
)

from sbcore.errors import InputError
from sbcore.modelfile import save_damper

from .autosave import Autosaver
from .project import RECORDING_SUFFIXES, Project
from .settings import RecentFiles

__all__ = ["MainWindow", "Page", "PAGES"]


@dataclass(frozen=True)
class Page:
    """One tab of the main window.

    Attributes
    ----------
    title : str
        Tab text (also the ``--tab`` name of ``sbgui --screenshot``).
    attribute : str
        The window attribute the page is stored under (``window.fit_panel``).
    module, cls : str
        Where the page's widget class lives (imported when the window is built); it is
        called as ``cls(project)``.
    tooltip : str
        What the page is for, shown on its tab.
    """

    title: str
    attribute: str
    module: str
    cls: str
    tooltip: str = ""

    def build(self, project: Project) -> QWidget:
        module = importlib.import_module(self.module, __package__)
        return getattr(module, self.cls)(project)


#: The pages, in tab order.  A new page is one more line here: its widget class takes the
#: project; its ``shutdown()`` method (else its ``cancel()``), if it has one, is called when
#: the window closes or shows another project (stop background work there).
PAGES: list[Page] = [
    Page("Model", "model_tab", ".panels.model_tab", "ModelTab",
         "1. The damper model: clamp, arms, sensors, nonlinear elements; schematic and modes"),
    Page("Plots", "plots", ".panels.plots", "ResponsePlots",
         "2. Recordings against the model: transmissibility, force, impedance, power, residuals"),
    Page("Fit", "fit_panel", ".panels.fit", "FitPanel",
         "3. Fit the model's parameters to the recordings"),
    Page("Diagnosis", "diagnosis_panel", ".panels.diagnosis", "DiagnosisPanel",
         "4. Find the physics the model leaves out"),
    Page("On the line", "span_panel", ".panels.span", "SpanPanel",
         "The damper on a conductor span: strain and amplitude with and without it"),
    Page("Characteristic test", "characteristic_page", ".panels.characteristic",
         "CharacteristicPage", "IEC 61897 / IEEE 664: impedance, power and resonances of a "
         "shaker test against the declared values; PDF report"),
]

AUTOSAVE_MS = 15_000
PROJECT_FILTER = "sbgui projects (*.sbproj);;All files (*)"
MODEL_FILTER = "Damper models (*.json);;All files (*)"


class MainWindow(QMainWindow):
    """Tabs Model / Plots / Fit / Diagnosis, a Recordings dock, menus and autosave."""

    def __init__(self, project: Project, *, autosaver: Autosaver | None = None,
                 recent: RecentFiles | None = None, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.autosaver = autosaver if autosaver is not None else Autosaver()
        self.recent = recent if recent is not None else RecentFiles()
        self.last_error_dialog: QMessageBox | None = None
        self.project: Project = project
        self.setAcceptDrops(True)
        self.resize(1400, 860)
        self.settings = self.recent._settings  # noqa: SLF001 (one QSettings per window)
        self._build_guidance()
        self._build_menus()
        self._build_toolbar()
        self._autosave_timer = QTimer(self)
        self._autosave_timer.setInterval(AUTOSAVE_MS)
        self._autosave_timer.timeout.connect(self.autosave_now)
        self._autosave_timer.start()
        self.set_project(project)

    # --- project ---------------------------------------------------------------------
    def set_project(self, project: Project) -> None:
        """Show ``project``: the panels are rebuilt as views of it."""
        from .panels.recordings import RecordingsPanel

        old = self.centralWidget()
        if old is not None:
            self._cancel_pages()
        self.project = project
        self.tabs = QTabWidget()
        self.tabs.setObjectName("main_tabs")
        self.pages: dict[str, QWidget] = {}
        for page in PAGES:
            widget = page.build(project)
            setattr(self, page.attribute, widget)
            self.pages[page.title] = widget
            index = self.tabs.addTab(widget, page.title)
            self.tabs.setTabToolTip(index, page.tooltip)
        # not in PAGES: the Batch page is not rebuilt per project (a running batch goes on)
        self.tabs.addTab(self._batch_page(), "Batch")
        central = QWidget()
        column = QVBoxLayout(central)
        column.setContentsMargins(4, 2, 4, 0)
        column.setSpacing(2)
        column.addWidget(self.guidance)
        column.addWidget(self.tabs)
        self.guidance.setParent(central)
        self.setCentralWidget(central)
        if old is not None:
            old.deleteLater()
        for event in (project.recordings_changed, project.fits_changed,
                      project.diagnosis_changed):
            event.connect(self._update_guidance)
        self._update_guidance()
        self.recordings_panel = RecordingsPanel(project)
        self.recordings_panel.files_requested.connect(self.open_recordings)
        dock = getattr(self, "recordings_dock", None)
        if dock is None:
            dock = QDockWidget("Recordings", self)
            dock.setObjectName("recordings_dock")
            self.addDockWidget(Qt.DockWidgetArea.BottomDockWidgetArea, dock)
            self.resizeDocks([dock], [150], Qt.Orientation.Vertical)
            self.recordings_dock = dock
        previous = dock.widget()
        dock.setWidget(self.recordings_panel)
        if previous is not None:
            previous.deleteLater()
        for event in (project.model_changed, project.dirty_changed, project.path_changed):
            event.connect(self._update_title)
        self._update_title()

    def _update_title(self) -> None:
        p = self.project
        self.setWindowTitle(f"sbgui — {p.title}")
        self.undo_action.setEnabled(p.can_undo)
        self.redo_action.setEnabled(p.can_redo)
        self.undo_action.setText(f"&Undo {p.undo_label}".rstrip())
        self.redo_action.setText(f"&Redo {p.redo_label}".rstrip())

    def _cancel_pages(self) -> None:
        """Stop every page's background work (the window closes or shows another project)."""
        for widget in getattr(self, "pages", {}).values():
            stop = getattr(widget, "shutdown", None) or getattr(widget, "cancel", None)
            if callable(stop):
                stop()

    # --- menus -----------------------------------------------------------------------
    def _action(self, menu, text: str, slot, shortcut=None) -> QAction:
        action = QAction(text, self)
        if shortcut is not None:
            action.setShortcut(shortcut)
        action.triggered.connect(slot)
        menu.addAction(action)
        return action

    def _build_menus(self) -> None:
        bar = self.menuBar()
        file_menu = bar.addMenu("&File")
        self._action(file_menu, "&New project from model…", self._new_from_model,
                     QKeySequence.StandardKey.New)
        self._action(file_menu, "&Open project…", self._open_dialog, QKeySequence.StandardKey.Open)
        self.recent_menu = file_menu.addMenu("Open &recent")
        self.recent_menu.aboutToShow.connect(self._fill_recent)
        self._action(file_menu, "&Save", self.save, QKeySequence.StandardKey.Save)
        self._action(file_menu, "Save &as…", self.save_as, QKeySequence.StandardKey.SaveAs)
        file_menu.addSeparator()
        self._action(file_menu, "Open recor&dings…", self._recordings_dialog,
                     QKeySequence("Ctrl+R"))
        self._action(file_menu, "Open time-history &folder…",
                     lambda: self.recordings_panel.choose_folder())
        export = file_menu.addMenu("&Export")
        self._action(export, "Parameter table (CSV)…", lambda: self._export("csv"))
        self._action(export, "Parameter table (XLSX)…", lambda: self._export("xlsx"))
        self._action(export, "Plots (PNG)…", lambda: self._export("png"))
        self._action(export, "Plots (SVG)…", lambda: self._export("svg"))
        self._action(export, "Report (HTML)…", lambda: self._export("html"))
        self._action(export, "Report (PDF)…", lambda: self._export("pdf"))
        self._action(export, "Model (JSON)…", lambda: self._export("json"))
        file_menu.addSeparator()
        self._action(file_menu, "&Quit", self.close, QKeySequence.StandardKey.Quit)
        edit = bar.addMenu("&Edit")
        self.undo_action = self._action(edit, "&Undo", lambda: self.project.undo(),
                                        QKeySequence.StandardKey.Undo)
        self.redo_action = self._action(edit, "&Redo", lambda: self.project.redo(),
                                        QKeySequence.StandardKey.Redo)

        view = bar.addMenu("&View")
        self.guidance_action = self._action(view, "Show the &workflow guide",
                                            lambda on: self.show_guidance(on))
        self.guidance_action.setCheckable(True)
        jobs = bar.addMenu("&Run")
        self.run_action = self._action(jobs, "&Run the current page's job", self.run_current,
                                       QKeySequence("Ctrl+Return"))
        self.run_action.setToolTip("Start the fit (Fit page) or the diagnosis (Diagnosis "
                                   "page) — Ctrl+Enter")
        self.cancel_action = self._action(jobs, "&Cancel the running jobs", self.cancel_jobs,
                                          QKeySequence(Qt.Key.Key_Escape))
        self.cancel_action.setToolTip("Cancel the running fit or diagnosis; the best so far "
                                      "is kept — Esc")
        help_menu = bar.addMenu("&Help")
        self.help_action = self._action(help_menu, "sbgui &help", self.show_help,
                                        QKeySequence(Qt.Key.Key_F1))
        self._action(help_menu, "&Getting started (workflow guide)",
                     lambda: self.show_guidance(True))
        self._action(help_menu, "&About sbgui", self.show_about)

    def _build_toolbar(self) -> None:
        from .style import icon

        bar = self.addToolBar("Main")
        bar.setObjectName("main_toolbar")
        bar.setMovable(False)
        for name, text, tip, slot in (
                ("open", "Open", "Open a project (Ctrl+O)", self._open_dialog),
                ("save", "Save", "Save the project (Ctrl+S)", self.save),
                ("recordings", "Recordings", "Open recordings (Ctrl+R)",
                 self._recordings_dialog),
                ("run", "Run", "Run the current page's job: fit or diagnosis (Ctrl+Enter)",
                 self.run_current),
                ("cancel", "Cancel", "Cancel the running jobs, keeping the best so far (Esc)",
                 self.cancel_jobs),
                ("report", "Report", "Export a PDF report", lambda: self._export("pdf")),
                ("help", "Help", "Help (F1)", self.show_help)):
            action = bar.addAction(icon(name), text)
            action.setObjectName(f"toolbar_{name}")
            action.setToolTip(tip)
            action.triggered.connect(slot)

    # --- guidance, help, jobs --------------------------------------------------------
    def _build_guidance(self) -> None:
        self.guidance = QLabel()
        self.guidance.setObjectName("workflow_guidance")
        self.guidance.setProperty("role", "guidance")
        self.guidance.setStyleSheet("background: #e3f2fd; border: 1px solid #90caf9; "
                                    "padding: 3px 8px; color: #0d47a1;")
        self.guidance.setToolTip("The workflow: model → recordings → fit → diagnose. Hide it "
                                 "with View → Show the workflow guide")
        first_start = not bool(self.settings.value("guidance_seen", False, type=bool))
        self.guidance.setVisible(first_start)
        if first_start:
            self.settings.setValue("guidance_seen", True)

    def show_guidance(self, on: bool) -> None:
        self.guidance.setVisible(on)
        self.guidance_action.setChecked(on)
        self._update_guidance()

    def _update_guidance(self) -> None:
        from .components.workflow import next_hint

        self.guidance.setText(next_hint(self.project))
        if hasattr(self, "guidance_action"):
            self.guidance_action.setChecked(self.guidance.isVisible())

    def run_current(self) -> None:
        """Start the job of the page shown (fit or diagnosis)."""
        page = self.tabs.currentWidget()
        if page is self.fit_panel:
            self.fit_panel.start_fit()
        elif page is self.diagnosis_panel:
            self.diagnosis_panel.run()
        else:
            self.statusBar().showMessage("Ctrl+Enter runs the fit on the Fit page and the "
                                         "diagnosis on the Diagnosis page", 5000)

    def cancel_jobs(self) -> None:
        """Esc: cancel the running fit and diagnosis (the best so far is kept)."""
        cancelled = False
        if self.fit_panel.running:
            self.fit_panel.cancel()
            cancelled = True
        if self.diagnosis_panel.running:
            self.diagnosis_panel.cancel()
            cancelled = True
        if cancelled:
            self.statusBar().showMessage("cancelling… (the best so far is kept)", 4000)

    def show_help(self) -> None:
        from .panels.help import HelpDialog

        self.help_dialog = HelpDialog(self)
        self.help_dialog.show()

    def show_about(self) -> None:
        from .panels.help import about_text

        self.about_box = QMessageBox(QMessageBox.Icon.Information, "About sbgui",
                                     about_text(), QMessageBox.StandardButton.Ok, self)
        self.about_box.setObjectName("about_dialog")
        self.about_box.open()

    def _fill_recent(self) -> None:
        self.recent_menu.clear()
        for path in self.recent.paths():
            action = self.recent_menu.addAction(path)
            action.triggered.connect(lambda _c=False, p=path: self.open_project(p))
        if not self.recent.paths():
            self.recent_menu.addAction("(none)").setEnabled(False)

    # --- errors ----------------------------------------------------------------------
    def show_errors(self, title: str, errors: Sequence[InputError]) -> None:
        from .panels.dialogs import input_error_dialog

        if errors:
            self.last_error_dialog = input_error_dialog(self, title, errors)

    # --- file actions ------------------------------------------------------------------
    def ask_unsaved(self) -> QMessageBox.StandardButton:
        """Ask Save / Discard / Cancel about the unsaved changes (a modal box)."""
        name = Path(self.project.path).name if self.project.path else "the untitled project"
        box = QMessageBox(QMessageBox.Icon.Question, "Unsaved changes",
                          f"Save the changes to {name}?",
                          QMessageBox.StandardButton.Save | QMessageBox.StandardButton.Discard
                          | QMessageBox.StandardButton.Cancel, self)
        box.setObjectName("unsaved_changes_dialog")
        box.setInformativeText("Your changes are lost if you don't save them.")
        box.setDefaultButton(QMessageBox.StandardButton.Save)
        return QMessageBox.StandardButton(box.exec())

    def maybe_save(self) -> bool:
        """True when it is fine to replace or close the project (saved or discarded)."""
        if not self.project.dirty:
            return True
        answer = self.ask_unsaved()
        if answer == QMessageBox.StandardButton.Save:
            return self.save()
        return answer == QMessageBox.StandardButton.Discard

    def open_project(self, path: str) -> bool:
        if not self.maybe_save():
            return False
        try:
            project, problems = Project.open(path)
        except InputError as err:
            self.show_errors("Cannot open project", [err])
            return False
        self.set_project(project)
        self.recent.add(path)
        self.show_missing(problems)
        return True

    def show_missing(self, problems: Sequence[InputError] = ()) -> None:
        """Ask what to do with each recording the project could not read.

        Locate… (choose the file where it is now), Keep as missing (the project keeps its
        path; Save writes it), Remove (from the project).  Nothing is dropped silently.
        """
        from .panels.missing import MissingRecordingsDialog

        if not self.project.missing_recordings:
            self.show_errors("Some files could not be read", problems)
            return
        self.missing_dialog = MissingRecordingsDialog(self.project, self)
        self.missing_dialog.open()

    def open_model(self, path: str) -> bool:
        if not self.maybe_save():
            return False
        try:
            project = Project.from_model_file(path)
        except InputError as err:
            self.show_errors("Cannot open model", [err])
            return False
        self.set_project(project)
        return True

    def open_recordings(self, paths: Sequence[str]) -> None:
        problems = self.project.add_recordings(list(paths))
        self.show_errors("Recording not loaded", problems)
        if not problems:
            self.statusBar().showMessage(f"{len(paths)} recording(s) added", 4000)

    def save(self) -> bool:
        if self.project.path is None:
            return self.save_as()
        return self._save_to(self.project.path)

    def save_as(self) -> bool:
        path, _ = QFileDialog.getSaveFileName(self, "Save project", "", PROJECT_FILTER)
        if not path:
            return False
        if not path.endswith(".sbproj"):
            path += ".sbproj"
        return self._save_to(path)

    def _save_to(self, path: str) -> bool:
        try:
            self.project.save(path)
        except OSError as err:
            self.show_errors("Cannot save", [InputError(str(err.strerror), file=path)])
            return False
        self.recent.add(path)
        self.statusBar().showMessage(f"saved {path}", 4000)
        return True

    def _open_dialog(self) -> None:
        if not self.maybe_save():
            return
        path, _ = QFileDialog.getOpenFileName(self, "Open project", "", PROJECT_FILTER)
        if path:
            self.open_project(path)

    def _new_from_model(self) -> None:
        if not self.maybe_save():
            return
        path, _ = QFileDialog.getOpenFileName(self, "Damper model", "", MODEL_FILTER)
        if path:
            self.open_model(path)

    def _recordings_dialog(self) -> None:
        self.recordings_panel._choose()  # noqa: SLF001 (same dialog as the panel's button)

    def _export(self, kind: str) -> None:
        from . import exports

        filters = {"csv": "CSV (*.csv)", "xlsx": "Excel (*.xlsx)", "png": "PNG image (*.png)",
                   "svg": "SVG image (*.svg)", "html": "HTML report (*.html)",
                   "pdf": "PDF report (*.pdf)",
                   "json": "Damper model (*.json)"}
        path, _ = QFileDialog.getSaveFileName(self, "Export", "", filters[kind])
        if not path:
            return
        if not path.lower().endswith(f".{kind}"):
            path += f".{kind}"
        try:
            if kind == "json":
                save_damper(self.project.damper, path)
            elif kind in ("csv", "xlsx"):
                exports.export_parameter_table(self.project, path)
            elif kind in ("png", "svg"):
                exports.export_plots(self.plots, path)
            elif kind == "pdf":
                exports.export_pdf_report(self.project, self.plots, path,
                                          schematic=self.model_tab.schematic)
            else:
                exports.export_report(self.project, self.plots, path,
                                      schematic=self.model_tab.schematic)
        except InputError as err:
            self.show_errors("Export failed", [err])
            return
        except OSError as err:
            self.show_errors("Export failed", [InputError(str(err.strerror), file=path)])
            return
        self.statusBar().showMessage(f"exported {path}", 4000)

    # --- drag and drop ---------------------------------------------------------------
    def dragEnterEvent(self, event) -> None:  # noqa: N802
        if event.mimeData().hasUrls():
            event.acceptProposedAction()

    def dropEvent(self, event) -> None:  # noqa: N802
        paths = [u.toLocalFile() for u in event.mimeData().urls() if u.isLocalFile()]
        self.open_dropped(paths)
        event.acceptProposedAction()

    def open_dropped(self, paths: Sequence[str]) -> None:
        """Projects open, models start a project, files and folders of recordings are added."""
        from .panels.import_dialog import is_foreign_export, open_import_dialog

        recordings = []
        for p in paths:
            suffix = Path(p).suffix.lower()
            if Path(p).is_dir():
                recordings.append(p)  # a folder of time histories
            elif suffix == ".sbproj":
                self.open_project(p)
            elif suffix == ".json":
                self.open_model(p)
            elif is_foreign_export(p):  # another tool's export: map its columns first
                open_import_dialog(self, p, self.project)
            elif suffix in RECORDING_SUFFIXES:
                recordings.append(p)
            else:
                self.show_errors("Unknown file", [InputError(
                    f"not a project, model or recording (expected .sbproj, .json or "
                    f"{', '.join(RECORDING_SUFFIXES)})", file=p)])
        if recordings:
            self.open_recordings(recordings)

    # --- batch -------------------------------------------------------------------------
    def _batch_page(self):
        """The Batch page; it outlives the projects it opens (a running batch goes on)."""
        if getattr(self, "batch_panel", None) is None:
            from .panels.batch import BatchPanel

            self.batch_panel = BatchPanel()
            self.batch_panel.open_requested.connect(self._open_batch_result)
        return self.batch_panel

    def _open_batch_result(self, project: Project, tab: str) -> None:
        if self.maybe_save():
            self.set_project(project)
            titles = [self.tabs.tabText(i) for i in range(self.tabs.count())]
            self.tabs.setCurrentIndex(titles.index(tab) if tab in titles else 0)

    # --- autosave ----------------------------------------------------------------------
    def autosave_now(self) -> None:
        if self.project.dirty:
            try:
                self.autosaver.save(self.project)
            except OSError as err:
                self.statusBar().showMessage(f"autosave failed: {err.strerror}", 6000)

    def closeEvent(self, event) -> None:  # noqa: N802
        if not self.maybe_save():
            event.ignore()
            return
        self._cancel_pages()
        self._batch_page().cancel()
        self.autosaver.discard_own()
        super().closeEvent(event)
