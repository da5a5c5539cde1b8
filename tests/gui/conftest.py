"""GUI tests run offscreen; recovery files and settings go to temporary folders."""

from __future__ import annotations

import gc
import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

from dataclasses import replace  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import sbcore  # noqa: E402
from sbcore import testing as synthetic  # noqa: E402
from sbcore.recordings import save_steppedsine  # noqa: E402

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


@pytest.fixture(autouse=True)
def _isolated(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SBGUI_RECOVERY_DIR", str(tmp_path / "recovery"))


@pytest.fixture
def half_model() -> sbcore.Damper:
    return sbcore.load_damper(SAMPLE / "sample_half_model.json")


@pytest.fixture
def campaign(tmp_path: Path, half_model: sbcore.Damper) -> list[Path]:
    """Two cam recordings of the half model (0.5 and 1.5 mm), written as CSV."""
    truth = synthetic.Truth(half_model)
    rng = np.random.default_rng(7)
    paths = []
    for e, tag in ((0.5, "0p5"), (1.5, "1p5")):
        rec = synthetic.simulate(truth, synthetic.CamTest(e), rng=rng)
        path = tmp_path / f"cam_{tag}mm.csv"
        save_steppedsine(rec, path)
        paths.append(path)
    return paths


@pytest.fixture
def recent(tmp_path: Path):
    from PySide6.QtCore import QSettings

    from sbgui.settings import RecentFiles

    return RecentFiles(QSettings(str(tmp_path / "settings.ini"), QSettings.Format.IniFormat))


@pytest.fixture
def make_window(qtbot, tmp_path: Path, recent):
    """Build a main window around a project (closed by qtbot at the end)."""
    from PySide6.QtWidgets import QMessageBox

    from sbgui.autosave import Autosaver
    from sbgui.main_window import MainWindow

    def make(project, unsaved_answer=QMessageBox.StandardButton.Discard):
        """``unsaved_answer``: what the save-changes question answers (``None``: ask)."""
        window = MainWindow(project, autosaver=Autosaver(tmp_path / "recovery"), recent=recent)
        if unsaved_answer is not None:  # no modal box may block the suite
            window.ask_unsaved = lambda: unsaved_answer
        qtbot.addWidget(window)
        window.resize(1300, 820)
        window.show()
        qtbot.waitExposed(window)
        return window

    return make


@pytest.fixture(autouse=True)
def _collect_garbage_between_tests(qtbot):
    """Collect the finished test's windows here, in the GUI thread, between tests.

    The application collects garbage on a GUI-thread timer (``sbgui.workers``); without
    this, the windows of earlier tests pile up and one long collection lands inside the
    next test's responsiveness measurement.
    """
    yield
    qtbot.wait(10)  # let deleteLater run
    gc.collect()


@pytest.fixture
def small_model(half_model: sbcore.Damper) -> sbcore.Damper:
    """The sample half model with 4 elements (fast harmonic balance)."""
    arm = half_model.arms[0]
    return replace(half_model, arms=(replace(arm, cable=replace(arm.cable, elements=4)),))


@pytest.fixture
def short_campaign(tmp_path: Path, small_model: sbcore.Damper) -> list[Path]:
    """Two short cam sweeps (0.5 mm up, 1.5 mm down) around the first resonance."""
    truth = synthetic.Truth(small_model)
    rng = np.random.default_rng(3)
    paths = []
    for e, direction in ((0.5, "up"), (1.5, "down")):
        test = synthetic.CamTest(e, f_start_hz=6.0, f_stop_hz=14.0, step_hz=0.5,
                                 direction=direction)
        rec = synthetic.simulate(truth, test, rng=rng)
        path = tmp_path / f"cam_{e:g}mm_{direction}.csv"
        save_steppedsine(rec, path)
        paths.append(path)
    return paths
