"""The import dialog and the characteristic-test page, driven as a person does: a file dropped
on the window, typed settings, combo boxes chosen by keyboard, button clicks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PySide6.QtCore import QMimeData, QPointF, Qt, QUrl
from PySide6.QtGui import QDropEvent
from PySide6.QtTest import QTest
from PySide6.QtWidgets import QApplication, QComboBox, QSpinBox

import sbcore
from sbcore.recordings import load_steppedsine
from sbgui.project import Project

from .interact import click

SAMPLE = Path(__file__).resolve().parents[2] / "sample_data"


@pytest.fixture(autouse=True)
def _profiles(tmp_path, monkeypatch):
    monkeypatch.setenv("SBGUI_IMPORT_PROFILES_DIR", str(tmp_path / "profiles"))


def type_into(widget, text: str) -> None:
    """Select what the field holds and type ``text`` over it."""
    edit = widget.lineEdit() if isinstance(widget, (QSpinBox, QComboBox)) else widget
    edit.setFocus()
    QTest.mouseDClick(edit, Qt.MouseButton.LeftButton, pos=edit.rect().center())
    QTest.keyClick(edit, Qt.Key.Key_A, Qt.KeyboardModifier.ControlModifier)
    QTest.keyClicks(edit, text)


def choose(combo: QComboBox, text: str) -> None:
    """Pick an item of a (non-editable) combo box with the arrow keys, as from the keyboard."""
    combo.setFocus()
    QTest.keyClick(combo, Qt.Key.Key_Home)
    for _ in range(combo.findText(text)):
        QTest.keyClick(combo, Qt.Key.Key_Down)
    assert combo.currentText() == text, (combo.objectName(), combo.currentText())


def drop(window, path: Path) -> None:
    mime = QMimeData()
    mime.setUrls([QUrl.fromLocalFile(str(path))])
    pos = QPointF(window.rect().center())
    event = QDropEvent(pos, Qt.DropAction.CopyAction, mime, Qt.MouseButton.LeftButton,
                       Qt.KeyboardModifier.NoModifier)
    window.dropEvent(event)  # the window's own handler, with a real drop event


def open_dialog(qtbot):
    dialogs = [w for w in QApplication.topLevelWidgets()
               if w.objectName() == "import_dialog" and w.isVisible()]
    assert len(dialogs) == 1
    return dialogs[0]


def test_dropped_testlab_export_is_mapped_previewed_saved_as_profile_and_imported(
        qtbot, make_window, half_model, tmp_path):
    source = tmp_path / "run7.txt"
    source.write_bytes((SAMPLE / "exports" / "testlab_cam_0p5mm.txt").read_bytes())
    window = make_window(Project(half_model))
    drop(window, source)
    dialog = open_dialog(qtbot)
    # the header is on line 6: row 4 of the non-blank, non-comment lines; a units row follows.
    # The dialog guessed it; a person types it again all the same
    assert (dialog.header_row.value(), dialog.skip_rows.value()) == (4, 1)
    type_into(dialog.header_row, "4")
    type_into(dialog.skip_rows, "1")
    choose(dialog.test_combo, "cam")
    type_into(dialog.eccentricity, "0.5")
    qtbot.waitUntil(lambda: dialog.recording is not None and dialog.recording.test == "cam",
                    timeout=5000)
    # guessed from the column names: Drive (g) is the reference, dB transmissibility
    roles = {r.column: (r.role, r.target, r.quantity, r.unit) for r in dialog.roles}
    assert roles["Drive (g)"] == ("reference", "", "acceleration", "g")
    assert roles["Point 2:+Z [dB]"] == ("amplitude", "acc2", "transmissibility", "dB")
    assert roles["Point 2:+Z phase [°]"] == ("phase", "acc2", "", "deg")
    assert "49 steps" in dialog.status_label.text()
    assert len(dialog.plot.getPlotItem().listDataItems()) == 2   # |T| of acc1 and acc2
    dialog.grab().save(str(tmp_path / "import_dialog.png"))
    # a wrong unit shows at once in the preview, naming the problem
    choose(dialog.mapping_table.cellWidget(2, 4), "ratio")
    qtbot.waitUntil(lambda: dialog.error is not None, timeout=5000)
    assert "negative amplitude" in dialog.status_label.text()
    assert "Line: 22\nColumn: Point 1:+Z [dB]" in dialog.status_label.text()  # first dB < 0
    assert not dialog.import_button.isEnabled()
    choose(dialog.mapping_table.cellWidget(2, 4), "dB")
    qtbot.waitUntil(lambda: dialog.error is None and dialog.recording is not None,
                    timeout=5000)
    # saved as a profile
    type_into(dialog.profile_name, "Testlab FRF g dB")
    click(dialog.findChild(type(dialog.import_button), "save_profile"))
    assert (tmp_path / "profiles" / "Testlab_FRF_g_dB.json").is_file()
    out = tmp_path / "run7_imported.csv"
    type_into(dialog.output_path, str(out))
    assert dialog.output_path.text() == str(out)
    click(dialog.import_button)
    qtbot.waitUntil(lambda: len(window.project.recordings) == 1, timeout=5000)
    got = load_steppedsine(out)
    want = load_steppedsine(SAMPLE / "cam_0p5mm.csv")
    for name in want.channel_names:
        np.testing.assert_allclose(np.abs(got.channels[name]), np.abs(want.channels[name]),
                                   rtol=1e-4)
        assert np.max(np.abs(np.angle(got.channels[name] / want.channels[name], deg=True))) \
            < 0.01
    assert got.test == "cam" and got.eccentricity_mm == 0.5


def test_profile_is_offered_again_and_restores_the_map(qtbot, tmp_path):
    from sbcore.recordings.importmap import load_import_map, save_import_map
    from sbgui.panels.import_dialog import ImportDialog

    imap = load_import_map(SAMPLE / "exports" / "testlab_cam_0p5mm.map.json")
    (tmp_path / "profiles").mkdir()
    save_import_map(imap, tmp_path / "profiles" / "testlab.json")
    dialog = ImportDialog(SAMPLE / "exports" / "testlab_cam_0p5mm.txt")
    qtbot.addWidget(dialog)
    dialog.show()
    choose(dialog.profile_combo, imap.name)
    assert dialog.header_row.value() == 4 and dialog.skip_rows.value() == 1
    assert dialog.test_combo.currentText() == "cam"
    qtbot.waitUntil(lambda: dialog.recording is not None, timeout=5000)
    assert dialog.current_map().channels == imap.channels


def test_xlsx_with_velocities_and_force_parts(qtbot, make_window, half_model, tmp_path):
    window = make_window(Project(half_model))
    drop(window, SAMPLE / "exports" / "spreadsheet_shaker_0p1ms.xlsx")
    dialog = open_dialog(qtbot)
    assert dialog.sheet_combo.currentText() == "Run 1"    # the data sheet, not the notes
    assert dialog.header_row.value() == 1                 # guessed under the sheet's title
    type_into(dialog.header_row, "1")
    qtbot.waitUntil(lambda: dialog.recording is not None, timeout=5000)
    assert dialog.recording.force is not None
    roles = {r.column: (r.role, r.target) for r in dialog.roles}
    assert roles["Force Re (N)"] == ("real", "force")
    out = tmp_path / "shaker.csv"
    type_into(dialog.output_path, str(out))
    click(dialog.import_button)
    qtbot.waitUntil(lambda: len(window.project.recordings) == 1, timeout=5000)
    got, want = load_steppedsine(out), load_steppedsine(SAMPLE / "shaker_0p1ms.csv")
    np.testing.assert_allclose(np.abs(got.force), np.abs(want.force), rtol=1e-4)
    assert np.max(np.abs(np.angle(got.force / want.force, deg=True))) < 0.01


def test_characteristic_page_evaluates_and_writes_the_report(qtbot, make_window, tmp_path):
    damper = sbcore.load_damper(SAMPLE / "sample_damper.json")
    project = Project(damper)
    assert not project.add_recordings([str(SAMPLE / "shaker_0p1ms.csv"),
                                       str(SAMPLE / "cam_0p5mm.csv")])
    window = make_window(project)
    window.tabs.setCurrentWidget(window.characteristic_page)
    page = window.characteristic_page
    assert page.recording_combo.currentText() == "shaker_0p1ms.csv"   # only tests with force
    type_into(page.declared_edit, "7.1, 13.3, 36.2, 66.3")
    type_into(page.tolerance_spin, "5")
    type_into(page.velocity_edit, "0.1")
    type_into(page.min_power_edit, str(SAMPLE / "characteristic" / "minimum_power.csv"))
    page.model_check.setFocus()
    QTest.keyClick(page.model_check, Qt.Key.Key_Space)
    assert page.model_check.isChecked()
    click(page.evaluate_button)
    qtbot.waitUntil(lambda: page.result is not None and not page.busy, timeout=30000)
    assert page.result.passed
    assert page.checks_table.rowCount() == 4 + 2
    assert all(page.checks_table.item(r, 3).text() == "PASS" for r in range(6))
    assert page.peaks_table.rowCount() == 8 and page.peaks_table.item(0, 4).text()
    assert "verdict: PASS" in page.status_label.text()
    page.grab().save(str(tmp_path / "characteristic_page.png"))
    pdf = tmp_path / "report.pdf"
    page.save_report(str(pdf))
    qtbot.waitUntil(lambda: not page.busy, timeout=60000)
    assert pdf.read_bytes().startswith(b"%PDF")
    assert "sha256" in (tmp_path / "report.csv").read_text()


def test_characteristic_page_refuses_bad_declared_with_a_dialog(qtbot, make_window,
                                                                monkeypatch):
    damper = sbcore.load_damper(SAMPLE / "sample_damper.json")
    project = Project(damper)
    project.add_recordings([str(SAMPLE / "shaker_0p1ms.csv")])
    window = make_window(project)
    page = window.characteristic_page
    shown = []
    monkeypatch.setattr("sbgui.panels.characteristic.input_error_dialog",
                        lambda parent, title, errors: shown.append(errors[0]))
    type_into(page.declared_edit, "7.1, x")
    click(page.evaluate_button)
    assert shown and "not a number" in str(shown[0]) and page.result is None


def test_closing_during_a_conversion_drops_its_late_result(qtbot):
    from sbgui.panels.import_dialog import ImportDialog

    dialog = ImportDialog(SAMPLE / "exports" / "testlab_cam_0p5mm.txt")
    qtbot.addWidget(dialog)
    dialog.show()
    dialog.refresh_now()                     # a conversion starts on a worker …
    click(dialog.findChild(type(dialog.import_button), "cancel_button"))   # … and Cancel
    qtbot.waitUntil(lambda: not dialog.busy, timeout=10000)
    assert not dialog.isVisible() and dialog.recording is None


def test_every_control_of_the_import_dialog_has_a_tooltip(qtbot, make_window, half_model,
                                                          tmp_path):
    from .interact import controls_without_tooltip

    source = tmp_path / "run7.txt"
    source.write_bytes((SAMPLE / "exports" / "testlab_cam_0p5mm.txt").read_bytes())
    window = make_window(Project(half_model))
    drop(window, source)
    dialog = open_dialog(qtbot)
    assert dialog.mapping_table.rowCount() > 3  # the per-column role, sensor, unit boxes too
    assert controls_without_tooltip(dialog) == []
    click(dialog.findChild(type(dialog.import_button), "cancel_button"))
