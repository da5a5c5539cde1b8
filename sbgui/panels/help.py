"""Help (F1) and About: the workflow, the shortcuts, and the versions."""

from __future__ import annotations

import platform
from pathlib import Path

from PySide6.QtWidgets import QDialog, QTextBrowser, QVBoxLayout, QWidget

__all__ = ["HelpDialog", "about_text", "HELP_MARKDOWN"]

HELP_MARKDOWN = """# sbgui — quick help

**The workflow:** 1. **Model** (clamp, arms, sensors, nonlinear elements) →
2. **Recordings** (File → Open recordings…, Ctrl+R, or drop files) →
3. **Fit** (tick parameters, Start, Apply) → 4. **Diagnosis** (Run, Apply the found physics).

| Keys | Action |
|---|---|
| Ctrl+Enter | run the fit (Fit page) or the diagnosis (Diagnosis page) |
| Esc | cancel the running jobs (the best so far is kept); in a field: restore its value |
| F1 | this help |
| Ctrl+Z / Ctrl+Shift+Z | undo / redo a model edit |
| Ctrl+O / Ctrl+S / Ctrl+R | open project / save / open recordings |
| Up / Down in a number field | step the value |

**Plots:** the mouse wheel zooms, dragging pans, every frequency axis follows. The cursor
snaps to the nearest point of a curve and shows its values; a click fixes a reference, and
the readout then shows the difference to it. *dB* switches magnitudes between dB and
linear; *Nyquist* shows real against imaginary part. The "shown" boxes of the Recordings
list hide or show a recording in every plot at once.

**Numbers** are taken exactly as typed (the decimal separator of your locale, or the
point); a value that is refused keeps its text, gets a red frame, and the reason stands
right below the field.
"""


def about_text() -> str:
    import numpy
    import pyqtgraph
    import PySide6
    import scipy
    from PySide6.QtCore import qVersion

    import sbcore

    return (f"sbgui {sbcore.__version__} — the vibration-lab application of sbcore "
            f"(Stockbridge damper models, harmonic balance, fitting, diagnosis).\n\n"
            f"sbcore {sbcore.__version__}, Python {platform.python_version()}, "
            f"Qt {qVersion()}, PySide6 {PySide6.__version__}, pyqtgraph "
            f"{pyqtgraph.__version__}, numpy {numpy.__version__}, scipy {scipy.__version__}")


class HelpDialog(QDialog):
    """The quick help, then the full page ``docs/gui.md`` when it is there (a checkout)."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("help_dialog")
        self.setWindowTitle("sbgui help")
        self.resize(820, 640)
        self.browser = QTextBrowser()
        text = HELP_MARKDOWN
        docs = Path(__file__).resolve().parents[2] / "docs" / "gui.md"
        if docs.is_file():
            text += "\n\n---\n\n" + docs.read_text(encoding="utf-8")
        self.browser.setMarkdown(text)
        layout = QVBoxLayout(self)
        layout.addWidget(self.browser)
