"""The question asked when a fit or diagnosis result meets edits made while it ran.

One row per question of a :class:`sbgui.components.merge.MergePlan`: a parameter both
fitted and edited (the result's value or yours), a per-recording parameter (which
recording's value, or keep the model's), the nonlinear elements, or a new structure.
"""

from __future__ import annotations

from collections.abc import Callable

from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QDialog,
    QDialogButtonBox,
    QFormLayout,
    QLabel,
    QVBoxLayout,
    QWidget,
)

from ..components.merge import MergePlan

__all__ = ["MergeDialog"]


class MergeDialog(QDialog):
    """Asks; on OK calls ``on_accept(choices, take_nonlinear)``."""

    def __init__(self, plan: MergePlan, title: str,
                 on_accept: Callable[[dict[str, float], bool], None],
                 parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setObjectName("merge_dialog")
        self.setWindowTitle(title)
        self._plan = plan
        self._on_accept = on_accept
        self.combos: dict[str, QComboBox] = {}
        layout = QVBoxLayout(self)
        intro = QLabel("The model was changed while the job ran. Choose what to keep; "
                       "everything else you changed stays as it is.")
        intro.setWordWrap(True)
        layout.addWidget(intro)
        form = QFormLayout()
        for c in plan.conflicts:
            box = QComboBox()
            box.setObjectName(f"merge.{c.name}")
            box.addItem(f"result: {c.proposed:.6g}", c.proposed)
            box.addItem(f"yours: {c.current:.6g} (was {c.start:.6g} at the start)", c.current)
            box.setToolTip(f"{c.name}: the result found {c.proposed:.6g}; you changed it from "
                           f"{c.start:.6g} to {c.current:.6g} meanwhile")
            self.combos[c.name] = box
            form.addRow(c.name, box)
        for p in plan.per_recording:
            box = QComboBox()
            box.setObjectName(f"merge.{p.name}")
            box.addItem(f"keep the model's {p.current:.6g}", p.current)
            for label, value in p.values.items():
                box.addItem(f"{label}: {value:.6g}", value)
            box.setToolTip(f"{p.name} was fitted per recording; the model holds one value")
            self.combos[p.name] = box
            form.addRow(f"{p.name} (per recording)", box)
        layout.addLayout(form)
        self.take_nonlinear = QCheckBox("take the result's nonlinear elements (replacing the "
                                        "ones you changed)")
        self.take_nonlinear.setObjectName("merge.nonlinear")
        self.take_nonlinear.setChecked(True)
        self.take_nonlinear.setVisible(plan.nonlinear_conflict)
        layout.addWidget(self.take_nonlinear)
        if plan.structure_conflict:
            warn = QLabel("The result changes the model's arms or sensors: taking it replaces "
                          "your model, and the edits you made while the job ran are lost.")
            warn.setWordWrap(True)
            warn.setStyleSheet("color: #b00020;")
            layout.addWidget(warn)
        buttons = QDialogButtonBox(QDialogButtonBox.StandardButton.Ok
                                   | QDialogButtonBox.StandardButton.Cancel)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        layout.addWidget(buttons)
        self.accepted.connect(self._accepted)

    def _accepted(self) -> None:
        choices = {name: float(box.currentData()) for name, box in self.combos.items()}
        self._on_accept(choices, self.take_nonlinear.isChecked())
