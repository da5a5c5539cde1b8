"""The Batch page: a manifest of jobs (built from folders or opened), run on a local Dask
cluster with progress per job, any job's result opened in the normal pages, the summary
exported.

All the work is :func:`sbcore.batch.batch_iter` on a worker thread (which starts the
cluster's worker processes); the page only draws its progress.  Cancel stops the jobs not
yet finished — the finished ones keep their results and a later start resumes the rest.
"""

from __future__ import annotations

import json
import os
from collections.abc import Generator
from pathlib import Path

from PySide6.QtCore import QUrl, Signal
from PySide6.QtGui import QColor, QDesktopServices
from PySide6.QtWidgets import (
    QAbstractItemView,
    QComboBox,
    QFileDialog,
    QFormLayout,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QLineEdit,
    QMessageBox,
    QProgressBar,
    QPushButton,
    QSpinBox,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from sbcore.atomic import write_bytes_atomic
from sbcore.batch import (
    BatchProgress,
    BatchResult,
    JobOutcome,
    Manifest,
    batch_iter,
    load_manifest,
    manifest_from_folders,
)
from sbcore.batch.kinds import KINDS
from sbcore.batch.manifest import expand_recordings
from sbcore.batch.progress import format_duration
from sbcore.errors import InputError

from ..components.json_reader import read_json_object
from ..project import Project
from .dialogs import input_error_dialog

__all__ = ["BatchJob", "BatchPanel", "COLUMNS", "project_for_job"]

COLUMNS = ("job", "kind", "recordings", "status", "seconds", "result", "message")
STATUS_COLOURS = {"ok": "#2e7d32", "skipped": "#607d8b", "failed": "#c62828",
                  "running": "#1565c0", "cancelled": "#ef6c00", "queued": "#9e9e9e"}
MANIFEST_FILTER = "Batch manifests (*.csv *.json);;All files (*)"


class BatchJob:
    """A batch for a superqt generator worker: yields :class:`BatchProgress`, returns the
    :class:`BatchResult`; :meth:`cancel` is thread-safe."""

    def __init__(self, manifest: Manifest, out_dir: str, workers: int | None) -> None:
        if not out_dir:
            raise InputError("choose an output folder first", field="output folder")
        self.manifest, self.out_dir, self.workers = manifest, out_dir, workers
        self._stop = False

    def cancel(self) -> None:
        self._stop = True

    def run(self) -> Generator[BatchProgress, None, BatchResult | None]:
        result = None
        for item in batch_iter(self.manifest, self.out_dir, workers=self.workers,
                               stop=lambda: self._stop):
            if isinstance(item, BatchResult):
                result = item
            else:
                yield item
        return result


def _result_words(o: JobOutcome) -> str:
    f = o.figures
    if o.kind == "diagnose" and "verdict" in f:
        before, after = f.get("error_before"), f.get("error_after")
        errors = (f", error {100 * before:.1f} % -> {100 * after:.1f} %"
                  if isinstance(before, float) and isinstance(after, float) else "")
        return f"{f['verdict']}{errors}"
    if o.kind == "fit" and "cost" in f:
        return f"cost {f['cost']:.4g}"
    if o.kind == "characteristic" and "verdict" in f:
        return f"{f['verdict']} ({f.get('checks_failed', 0)} of {f.get('checks', 0)} failed)"
    if o.kind == "response":
        peaks = [f"{k.removesuffix('_peak_transmissibility')} |T| {v:.3g}"
                 for k, v in f.items() if k.endswith("_peak_transmissibility")]
        return ", ".join(peaks)
    return ""


def project_for_job(manifest: Manifest, job: str, out_dir: str | os.PathLike[str]
                    ) -> tuple[Project, str, list[InputError]]:
    """A project showing one finished job: its model and recordings, and its fit or
    diagnosis; with the tab to show and the recordings that could not be read.

    Raises
    ------
    InputError
        The job has no result to open (not run, failed) or no model.
    """
    spec = manifest.job(job)
    folder = Path(out_dir) / job
    try:
        status = json.loads((folder / "JOB.json").read_text(encoding="utf-8"))["status"]
    except (OSError, ValueError, KeyError):
        raise InputError(f"job {job!r} has no result yet: start the batch first") from None
    if status != "ok":
        raise InputError(f"job {job!r} {status}: see its message", file=folder / "JOB.json")
    if spec.model is None:
        raise InputError(f"job {job!r} has no model to open; its report is "
                         f"{folder / 'REPORT.pdf'}")
    project = Project.from_model_file(str(spec.model))
    problems = project.add_recordings([str(p) for p in expand_recordings(spec.recordings)])
    tab = "Plots"
    if spec.kind == "fit":
        from ..components.results import FitRecord

        data = read_json_object(str(folder / "RESULT.json"))
        project.add_fit(FitRecord.from_dict(data, source=str(folder / "RESULT.json")))
        tab = "Fit"
    elif spec.kind == "diagnose":
        from ..components.results import DiagnosisView

        report = read_json_object(str(folder / "REPORT.json"))
        project.set_diagnosis(DiagnosisView.from_report(report, source=str(folder)))
        tab = "Diagnosis"
    return project, tab, problems


class BatchPanel(QWidget):
    """Build or open a manifest, start it on a local cluster, watch each job, open results.

    Signals
    -------
    open_requested(Project, str)
        A job's result as a project, and the title of the page to show it on.
    """

    open_requested = Signal(object, str)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.manifest = Manifest(())
        self.result: BatchResult | None = None
        self.last_error_dialog: QMessageBox | None = None
        self._job: BatchJob | None = None
        self._worker = None
        self._status: dict[str, str] = {}
        self._outcomes: dict[str, JobOutcome] = {}

        self.model_edit = QLineEdit()
        self.model_edit.setObjectName("batch_model")
        self.model_edit.setPlaceholderText("damper model (sbcore-damper/1) for new jobs")
        self.model_edit.setToolTip("The damper model file the jobs added next will use")
        model_button = QPushButton("Model…")
        model_button.setObjectName("batch_choose_model")
        model_button.setToolTip("Choose the damper model file for new jobs")
        model_button.clicked.connect(self._choose_model)
        self.kind_combo = QComboBox()
        self.kind_combo.setObjectName("batch_kind")
        self.kind_combo.addItems(list(KINDS))
        self.kind_combo.setToolTip("What each new job runs: the same as the sbcore command "
                                   "of that name (fit, diagnose, response, characteristic, …)")
        self.seed_spin = QSpinBox()
        self.seed_spin.setObjectName("batch_seed")
        self.seed_spin.setRange(0, 2**31 - 1)
        self.seed_spin.setValue(1)
        self.seed_spin.setToolTip("Random seed of the fits: the same seed gives the same "
                                  "result, job by job")
        self.pattern_edit = QLineEdit("*.csv")
        self.pattern_edit.setObjectName("batch_pattern")
        self.pattern_edit.setToolTip("Which files of a folder are its recordings (a glob "
                                     "pattern, e.g. *.csv or cam_*.tdms)")
        add_button = QPushButton("Add folders…")
        add_button.setObjectName("batch_add_folders")
        add_button.setToolTip("One job per folder holding recordings (a folder of folders: "
                              "one job per sub-folder)")
        add_button.clicked.connect(self._choose_folders)
        open_button = QPushButton("Open manifest…")
        open_button.setObjectName("batch_open_manifest")
        open_button.setToolTip("Open a batch manifest (the list of jobs) saved before")
        open_button.clicked.connect(self._choose_manifest)
        save_button = QPushButton("Save manifest…")
        save_button.setObjectName("batch_save_manifest")
        save_button.setToolTip("Save the list of jobs as a manifest, to run it again or with "
                               "the sbcore batch command")
        save_button.clicked.connect(self._save_manifest)
        clear_button = QPushButton("Clear")
        clear_button.setToolTip("Remove every job from the list (no file is touched)")
        clear_button.clicked.connect(lambda: self.set_manifest(Manifest(())))

        self.out_edit = QLineEdit()
        self.out_edit.setObjectName("batch_out")
        self.out_edit.setPlaceholderText("output folder: <job>/ per job, summary.csv")
        self.out_edit.setToolTip("Where the results go: one folder per job and summary.csv; "
                                 "jobs already done there are not run again")
        out_button = QPushButton("Output folder…")
        out_button.setObjectName("batch_choose_out")
        out_button.setToolTip("Choose the output folder")
        out_button.clicked.connect(self._choose_out)
        self.workers_spin = QSpinBox()
        self.workers_spin.setObjectName("batch_workers")
        self.workers_spin.setRange(1, max(1, os.cpu_count() or 1) * 4)
        self.workers_spin.setValue(max(1, os.cpu_count() or 1))
        self.workers_spin.setToolTip("Jobs run at the same time, each in its own process")
        self.start_button = QPushButton("Start")
        self.start_button.setObjectName("batch_start")
        self.start_button.setToolTip("Run the jobs not yet done (on workers; the window stays "
                                     "usable)")
        self.start_button.clicked.connect(self.start)
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setObjectName("batch_cancel")
        self.cancel_button.setToolTip("Stop: running jobs are stopped, finished ones are kept")
        self.cancel_button.setEnabled(False)
        self.cancel_button.clicked.connect(self.cancel)
        self.open_button = QPushButton("Open result")
        self.open_button.setObjectName("batch_open_result")
        self.open_button.setToolTip("Open the selected job's result")
        self.open_button.clicked.connect(self.open_selected)
        self.export_button = QPushButton("Export summary…")
        self.export_button.setObjectName("batch_export")
        self.export_button.setToolTip("Write the summary table (CSV or Parquet)")
        self.export_button.clicked.connect(self._export)

        self.progress = QProgressBar()
        self.progress.setObjectName("batch_progress")
        self.progress.setRange(0, 1)
        self.progress.setValue(0)
        self.status_label = QLabel("no batch running")
        self.status_label.setObjectName("batch_status")

        self.table = QTableWidget(0, len(COLUMNS))
        self.table.setObjectName("batch_table")
        self.table.setHorizontalHeaderLabels(COLUMNS)
        self.table.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.table.setSelectionMode(QAbstractItemView.SelectionMode.SingleSelection)
        self.table.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        header = self.table.horizontalHeader()
        header.setSectionResizeMode(QHeaderView.ResizeMode.ResizeToContents)
        header.setStretchLastSection(True)
        self.table.verticalHeader().setVisible(False)
        self.table.cellDoubleClicked.connect(lambda row, _col: self.open_selected())

        build = QHBoxLayout()
        for w in (self.model_edit, model_button, QLabel("kind"), self.kind_combo,
                  QLabel("seed"), self.seed_spin, QLabel("files"), self.pattern_edit,
                  add_button):
            build.addWidget(w)
        files = QHBoxLayout()
        for w in (open_button, save_button, clear_button):
            files.addWidget(w)
        files.addStretch(1)
        run = QHBoxLayout()
        for w in (self.out_edit, out_button, QLabel("workers"), self.workers_spin,
                  self.start_button, self.cancel_button):
            run.addWidget(w)
        form = QFormLayout()
        form.addRow("New jobs", build)
        form.addRow("Manifest", files)
        form.addRow("Run", run)
        bottom = QHBoxLayout()
        bottom.addWidget(self.progress, 1)
        bottom.addWidget(self.status_label, 2)
        bottom.addWidget(self.open_button)
        bottom.addWidget(self.export_button)
        layout = QVBoxLayout(self)
        layout.addLayout(form)
        layout.addWidget(self.table, 1)
        layout.addLayout(bottom)
        self._update_buttons()

    # --- manifest ----------------------------------------------------------------------
    @property
    def running(self) -> bool:
        return self._worker is not None

    def set_manifest(self, manifest: Manifest) -> None:
        """Show ``manifest``'s jobs (statuses reset to queued)."""
        self.manifest = manifest
        self._status = {j.name: "queued" for j in manifest.jobs}
        self._outcomes = {}
        self.table.setRowCount(len(manifest.jobs))
        for row, j in enumerate(manifest.jobs):
            recs = "; ".join(Path(r).name if "*" not in Path(r).name else
                             f"{Path(r).parent.name}/{Path(r).name}" for r in j.recordings)
            for col, text in enumerate((j.name, j.kind, recs, "queued", "", "", "")):
                self.table.setItem(row, col, QTableWidgetItem(text))
        self._update_buttons()

    def add_folders(self, folders: list[str]) -> None:
        """Add one job per folder with recordings (or per sub-folder of a folder of them)."""
        model = self.model_edit.text().strip()
        if not model:
            self._error("Cannot add jobs", InputError("choose the model for the new jobs first",
                                                      field="model"))
            return
        pattern = self.pattern_edit.text().strip() or "*.csv"
        expanded: list[Path] = []
        for f in map(Path, folders):
            if any(f.glob(pattern)):
                expanded.append(f)
            else:
                expanded += sorted(p for p in f.iterdir() if p.is_dir())
        options = {"seed": self.seed_spin.value()} if self.kind_combo.currentText() in (
            "fit", "diagnose") else {}
        new = manifest_from_folders(model, expanded, kind=self.kind_combo.currentText(),
                                    pattern=pattern, options=options)
        names = {j.name for j in self.manifest.jobs}
        jobs = list(self.manifest.jobs)
        for j in new.jobs:
            name, k = j.name, 2
            while name in names:
                name, k = f"{j.name}_{k}", k + 1
            names.add(name)
            from dataclasses import replace

            jobs.append(replace(j, name=name, row=len(jobs)))
        if not new.jobs:
            self._error("No jobs added", InputError(f"no folder holds files matching {pattern}"))
        self.set_manifest(Manifest(tuple(jobs)))

    def open_manifest(self, path: str) -> bool:
        try:
            manifest = load_manifest(path)
        except InputError as err:
            self._error("Cannot open the manifest", err)
            return False
        self.set_manifest(manifest)
        return True

    def save_manifest(self, path: str) -> bool:
        try:
            self.manifest.to_csv(path)
        except OSError as exc:
            self._error("Cannot save the manifest", InputError(str(exc), file=path))
            return False
        return True

    # --- running -----------------------------------------------------------------------
    def start(self) -> None:
        """Run the manifest on a local cluster (a worker thread; the window stays live)."""
        if self.running:
            return
        if not self.manifest.jobs:
            self._error("Nothing to run", InputError("add folders or open a manifest first"))
            return
        try:
            job = BatchJob(self.manifest, self.out_edit.text().strip(), self.workers_spin.value())
        except InputError as err:
            self._error("Cannot start the batch", err)
            return
        from ..workers import start

        self.set_manifest(self.manifest)
        self.result = None
        self._job = job
        self.progress.setRange(0, len(self.manifest.jobs))
        self.progress.setValue(0)
        self.status_label.setText(f"starting {self.workers_spin.value()} worker process(es)…")
        self._worker = start(job, yielded=self._on_progress, returned=self._on_result,  # type: ignore[arg-type]
                             errored=self._on_error, finished=self._on_finished)
        self._update_buttons()

    def cancel(self) -> None:
        """Stop the jobs not yet finished (the finished ones keep their results)."""
        if self._job is not None:
            self._job.cancel()
            self.status_label.setText("cancelling…")

    def wait(self, timeout_s: float = 120.0) -> bool:
        """Process events until the batch has ended (for scripts and tests)."""
        import time

        from PySide6.QtWidgets import QApplication

        deadline = time.monotonic() + timeout_s
        while self.running and time.monotonic() < deadline:
            QApplication.processEvents()
            time.sleep(0.02)
        return not self.running

    def _set_row(self, job: str, status: str, outcome: JobOutcome | None = None) -> None:
        names = [j.name for j in self.manifest.jobs]
        if job not in names:
            return
        row = names.index(job)
        self._status[job] = status
        item = QTableWidgetItem(status)
        item.setForeground(QColor(STATUS_COLOURS.get(status, "#000000")))
        self.table.setItem(row, COLUMNS.index("status"), item)
        if outcome is not None:
            self._outcomes[job] = outcome
            seconds = f"{outcome.seconds:.1f}" if outcome.status != "skipped" else ""
            self.table.setItem(row, COLUMNS.index("seconds"), QTableWidgetItem(seconds))
            self.table.setItem(row, COLUMNS.index("result"),
                               QTableWidgetItem(_result_words(outcome)))
            message = QTableWidgetItem(outcome.message)
            message.setToolTip(outcome.message)
            self.table.setItem(row, COLUMNS.index("message"), message)

    def _on_progress(self, p: BatchProgress) -> None:
        if p.outcome is not None:
            self._set_row(p.outcome.job, p.outcome.status, p.outcome)
        for job in p.running:
            if self._status.get(job) == "queued":
                self._set_row(job, "running")
        self.progress.setValue(p.done)
        self.status_label.setText(
            f"{p.done}/{p.total} done: {p.ok} ok, {p.failed} failed, {p.skipped} skipped, "
            f"{len(p.running)} running — {format_duration(p.elapsed_s)} elapsed, "
            f"ETA {format_duration(p.eta_s)}")

    def _on_result(self, result: BatchResult | None) -> None:
        self.result = result
        if result is None:
            return
        for o in result.outcomes:
            self._set_row(o.job, o.status, o)
        self.status_label.setText(
            f"{len(result.outcomes)} jobs: {result.count('ok')} ok, {result.count('failed')} "
            f"failed, {result.count('skipped')} skipped, {result.count('cancelled')} cancelled "
            f"in {format_duration(result.elapsed_s)}; summary {result.summary_csv}")

    def _on_error(self, err: Exception) -> None:
        if isinstance(err, InputError):
            self._error("The batch could not run", err)
        else:
            self._error("The batch stopped", InputError(f"internal error: {err}"))

    def _on_finished(self) -> None:
        self._worker = None
        self._job = None
        self._update_buttons()

    def _update_buttons(self) -> None:
        self.start_button.setEnabled(not self.running and bool(self.manifest.jobs))
        self.cancel_button.setEnabled(self.running)
        self.export_button.setEnabled(self.result is not None and not self.running)

    # --- results -----------------------------------------------------------------------
    def selected_job(self) -> str | None:
        rows = self.table.selectionModel().selectedRows()
        if not rows:
            return None
        return self.manifest.jobs[rows[0].row()].name

    def open_selected(self) -> None:
        """Open the selected job's result in the normal pages (``open_requested``)."""
        job = self.selected_job()
        if job is None:
            return
        spec = self.manifest.job(job)
        out = self.out_edit.text().strip()
        if spec.kind == "characteristic" and spec.model is None:
            pdf = Path(out) / job / "REPORT.pdf"
            if pdf.is_file():
                QDesktopServices.openUrl(QUrl.fromLocalFile(str(pdf)))
                return
        try:
            project, tab, problems = project_for_job(self.manifest, job, out)
        except InputError as err:
            self._error("Cannot open the result", err)
            return
        if problems:
            self._error("Some recordings could not be read", *problems)
        self.open_requested.emit(project, tab)

    def export_summary(self, path: str) -> bool:
        """Write the last batch's summary to ``path`` (``.parquet``: Parquet, else CSV)."""
        if self.result is None:
            return False
        source = (self.result.summary_parquet if path.lower().endswith(".parquet")
                  else self.result.summary_csv)
        try:
            write_bytes_atomic(path, source.read_bytes())
        except OSError as exc:
            self._error("Cannot export the summary", InputError(str(exc), file=path))
            return False
        return True

    # --- dialogs -----------------------------------------------------------------------
    def _error(self, title: str, *errors: InputError) -> None:
        self.last_error_dialog = input_error_dialog(self, title, list(errors))

    def _choose_model(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Model for new jobs", "",
                                              "Damper models (*.json);;All files (*)")
        if path:
            self.model_edit.setText(path)

    def _choose_folders(self) -> None:
        folder = QFileDialog.getExistingDirectory(self, "Folder of recordings (or of folders)")
        if folder:
            self.add_folders([folder])

    def _choose_manifest(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Open batch manifest", "", MANIFEST_FILTER)
        if path:
            self.open_manifest(path)

    def _save_manifest(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Save batch manifest", "manifest.csv",
                                              "CSV (*.csv)")
        if path:
            self.save_manifest(path)

    def _choose_out(self) -> None:
        folder = QFileDialog.getExistingDirectory(self, "Output folder")
        if folder:
            self.out_edit.setText(folder)

    def _export(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Export summary", "summary.csv",
                                              "CSV (*.csv);;Parquet (*.parquet)")
        if path:
            self.export_summary(path)
