"""Forms for clamp, arms (cable + weight) and sensors, with units and validation.

Every numeric field is bound to a parameter name of ``docs/formats.md`` and
writes through :func:`sbcore.parameters.with_parameters`; the model is checked by
:func:`sbcore.modelfile.validate_damper` before it reaches the project, so a bad value is
shown next to the form and never enters the model.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QLineEdit,
    QPushButton,
    QScrollArea,
    QSpinBox,
    QVBoxLayout,
    QWidget,
)

from sbcore.errors import InputError, ModelError
from sbcore.model import ConstantDamping, Damper, InverseFrequencyDamping, Sensor
from sbcore.modelfile import validate_damper
from sbcore.nonlinear import CubicStiffness, FrictionDamping, StrandFriction
from sbcore.parameters import get_parameter, with_parameters

from ..components.nonlinear_text import (
    ELEMENT_KINDS,
    describe,
    format_number,
    new_element,
    parse_number,
    parse_thresholds,
)
from ..project import Project
from .number_field import NumberField

__all__ = ["DamperEditor", "FieldSpec", "MAX_ARMS"]

#: a Stockbridge damper has one arm each side of the clamp
MAX_ARMS = 2


@dataclass(frozen=True)
class FieldSpec:
    """How one numeric model field is edited."""

    key: str  # field part of the parameter name
    label: str
    unit: str
    decimals: int
    minimum: float
    maximum: float
    step: float


CABLE_FIELDS = (
    FieldSpec("length_m", "Cable length", "m", 4, 0.001, 2.0, 0.001),
    FieldSpec("bending_stiffness_Nm2", "Bending stiffness EI", "N m²", 3, 0.001, 1000.0, 0.05),
    FieldSpec("mass_per_length_kg_m", "Mass per length ρA", "kg/m", 3, 0.001, 20.0, 0.01),
)
DAMPING_FIELDS = {
    "eta": FieldSpec("eta", "Loss factor η", "", 4, 0.0, 5.0, 0.005),
    "eta_i_rad_s": FieldSpec("eta_i_rad_s", "Loss coefficient η_i (η = η_i/ω)", "rad/s", 3,
                             0.0, 500.0, 0.25),
}
WEIGHT_FIELDS = (
    FieldSpec("mass_kg", "Weight mass", "kg", 4, 0.0, 50.0, 0.01),
    FieldSpec("cg_offset_m", "Centre-of-mass offset", "m", 4, -0.5, 0.5, 0.001),
    FieldSpec("inertia_cg_kg_m2", "Inertia about c.o.m.", "kg m²", 6, 0.0, 10.0, 0.0001),
)
CLAMP_FIELDS = (
    FieldSpec("mass_kg", "Clamp mass", "kg", 4, 0.0, 50.0, 0.01),
    FieldSpec("rotational_inertia_kg_m2", "Pitch inertia", "kg m²", 6, 0.0, 10.0, 0.0001),
)
CLAMP_STIFFNESS = FieldSpec("rotational_stiffness_Nm_per_rad", "Rotational stiffness",
                            "N m/rad", 1, 0.1, 1.0e7, 10.0)
SENSOR_FIELDS = (
    FieldSpec("position_m", "Position from clamp", "m", 4, 0.0, 2.0, 0.001),
    FieldSpec("mass_kg", "Sensor mass", "kg", 4, 0.0, 1.0, 0.001),
)


def _number_field(name: str, spec: FieldSpec) -> NumberField:
    """The field of parameter ``name``: typed text, refused visibly, never clamped."""
    return NumberField(name, spec.unit, spec.minimum, spec.maximum, spec.step,
                       digits=max(spec.decimals + 2, 6), tooltip=spec.label)


class DamperEditor(QScrollArea):
    """The model forms; a view of ``project.damper``."""

    def __init__(self, project: Project, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setWidgetResizable(True)
        self._project = project
        self._fields: dict[str, NumberField] = {}
        self._structure: tuple[object, ...] = ()
        self.message = QLabel()
        self.message.setObjectName("validation_message")
        self.message.setWordWrap(True)
        self.message.setStyleSheet("color: #b00020;")
        project.model_changed.connect(self.refresh)
        self._build()

    # --- building -------------------------------------------------------------------
    def _structure_of(self, d: Damper) -> tuple[object, ...]:
        elements = {a.name: a.cable.elements for a in d.arms}
        return (tuple((a.name, a.side, a.cable.damping.law) for a in d.arms),
                tuple((s.name, s.arm) for s in d.sensors), d.clamp.pitching,
                # a node field's range follows its arm's element count
                tuple((type(e).__name__, e.arm, 0 if isinstance(e, StrandFriction)
                       else elements.get(e.arm, 0)) for e in d.nonlinear))

    def _field(self, name: str, spec: FieldSpec, form: QFormLayout) -> NumberField:
        field = _number_field(name, spec)
        field.edited.connect(self._on_number)
        field.edit.editingFinished.connect(self._project.end_gesture)
        self._fields[name] = field
        form.addRow(spec.label, field)
        return field

    def _build(self) -> None:
        d = self._project.damper
        self._fields = {}
        self._structure = self._structure_of(d)
        body = QWidget()
        layout = QVBoxLayout(body)

        top = QFormLayout()
        self.name_edit = QLineEdit(d.name)
        self.name_edit.setObjectName("model_name")
        self.name_edit.editingFinished.connect(self._on_name)
        self.name_edit.setToolTip("The model's name (written into files and reports)")
        top.addRow("Model name", self.name_edit)
        layout.addLayout(top)

        clamp_box = QGroupBox("Clamp")
        form = QFormLayout(clamp_box)
        for spec in CLAMP_FIELDS:
            self._field(f"clamp.{spec.key}", spec, form)
        self.pitch_check = QCheckBox("Clamp can pitch (rotational spring)")
        self.pitch_check.setObjectName("clamp_pitching")
        self.pitch_check.setChecked(d.clamp.pitching)
        self.pitch_check.toggled.connect(self._on_pitching)
        self.pitch_check.setToolTip("Unticked: a rigid clamp; ticked: the clamp pitches on a "
                                    "rotational spring")
        form.addRow(self.pitch_check)
        stiffness = self._field(f"clamp.{CLAMP_STIFFNESS.key}", CLAMP_STIFFNESS, form)
        stiffness.setEnabled(d.clamp.pitching)
        layout.addWidget(clamp_box)

        for arm in d.arms:
            box = QGroupBox(f"Arm “{arm.name}” ({arm.side})")
            form = QFormLayout(box)
            if len(d.arms) > 1:
                remove_arm = QPushButton(f"Remove arm “{arm.name}” and its sensors")
                remove_arm.setObjectName(f"remove_arm_{arm.name}")
                remove_arm.clicked.connect(lambda _c=False, a=arm.name: self.remove_arm(a))
                remove_arm.setToolTip("Remove this arm, its sensors and its nonlinear elements "
                                      "(undoable)")
                form.addRow(remove_arm)
            for spec in CABLE_FIELDS:
                self._field(f"{arm.name}.{spec.key}", spec, form)
            elements = QSpinBox()
            elements.setObjectName(f"{arm.name}.elements")
            elements.setRange(1, 64)
            elements.setValue(arm.cable.elements)
            elements.setKeyboardTracking(False)
            elements.setToolTip("Finite elements of the cable (more: more accurate, slower)")
            elements.valueChanged.connect(lambda n, a=arm.name: self._on_elements(a, n))
            form.addRow("Finite elements", elements)
            law = QComboBox()
            law.setObjectName(f"{arm.name}.damping_law")
            law.addItem("η = η_i / ω (inverse frequency)", "inverse_frequency")
            law.addItem("η constant", "constant")
            law.setCurrentIndex(law.findData(arm.cable.damping.law))
            law.setToolTip("How the cable's loss factor depends on frequency")
            law.currentIndexChanged.connect(
                lambda _i, a=arm.name, w=law: self._on_law(a, str(w.currentData())))
            form.addRow("Damping law", law)
            coef = arm.cable.damping.coefficient_name
            self._field(f"{arm.name}.{coef}", DAMPING_FIELDS[coef], form)
            for spec in WEIGHT_FIELDS:
                self._field(f"{arm.name}.{spec.key}", spec, form)
            layout.addWidget(box)
        if len(d.arms) < MAX_ARMS:
            free = "left" if d.arms and d.arms[0].side == "right" else "right"
            add_arm = QPushButton(f"Add an arm on the {free} side")
            add_arm.setObjectName("add_arm")
            add_arm.setToolTip("A copy of the existing arm (cable and weight) on the free side "
                               "of the clamp; edit it below")
            add_arm.clicked.connect(self.add_arm)
            layout.addWidget(add_arm)

        sensors_box = QGroupBox("Sensors (accelerometers)")
        sensors_layout = QVBoxLayout(sensors_box)
        for s in d.sensors:
            row = QGroupBox(s.name)
            form = QFormLayout(row)
            arm_box = QComboBox()
            arm_box.setObjectName(f"{s.name}.arm")
            for a in d.arms:
                arm_box.addItem(a.name)
            arm_box.setCurrentText(s.arm)
            arm_box.setToolTip("The arm the sensor sits on")
            arm_box.currentTextChanged.connect(lambda t, n=s.name: self._on_sensor_arm(n, t))
            form.addRow("On arm", arm_box)
            for spec in SENSOR_FIELDS:
                self._field(f"{s.name}.{spec.key}", spec, form)
            remove = QPushButton(f"Remove {s.name}")
            remove.setToolTip(f"Remove sensor {s.name} (undoable)")
            remove.clicked.connect(lambda _c=False, n=s.name: self._remove_sensor(n))
            form.addRow(remove)
            sensors_layout.addWidget(row)
        buttons = QHBoxLayout()
        add = QPushButton("Add sensor")
        add.setObjectName("add_sensor")
        add.setToolTip("Add an accelerometer at the middle of the first arm (undoable)")
        add.clicked.connect(self._add_sensor)
        buttons.addWidget(add)
        buttons.addStretch(1)
        sensors_layout.addLayout(buttons)
        layout.addWidget(sensors_box)
        layout.addWidget(self._build_nonlinear(d))
        layout.addWidget(self.message)
        layout.addStretch(1)
        self.setWidget(body)
        self.refresh()

    def _build_nonlinear(self, d: Damper) -> QGroupBox:
        """The "Nonlinear elements" group: one row per element, then Add."""
        box = QGroupBox("Nonlinear elements")
        box.setObjectName("nonlinear_box")
        outer = QVBoxLayout(box)
        note = QLabel("Solved by harmonic balance at each recording's level; without them "
                      "(the linear part) the model is its small-amplitude limit.")
        note.setWordWrap(True)
        note.setStyleSheet("color: #606060;")
        outer.addWidget(note)
        self._nl_labels: list[QLabel] = []
        self._nl_messages: dict[tuple[int, str], QLabel] = {}
        self._nl_widgets: list[dict[str, QWidget]] = []
        if not d.nonlinear:
            none = QLabel("none: the model is linear")
            none.setStyleSheet("color: #606060;")
            outer.addWidget(none)
        for i, e in enumerate(d.nonlinear):
            row = QGroupBox()
            form = QFormLayout(row)
            label = QLabel(describe(e))
            label.setObjectName(f"nonlinear[{i}].label")
            label.setWordWrap(True)
            label.setStyleSheet("font-weight: bold;")
            form.addRow(label)
            self._nl_labels.append(label)
            widgets: dict[str, QWidget] = {}
            if isinstance(e, StrandFriction):
                frac = NumberField(f"nonlinear[{i}].slip_fraction", "", 0.0, 1.0, 0.01,
                                   tooltip="fraction α of the bending stiffness EI carried "
                                   "through friction (0..1); fully slipped the cable keeps "
                                   "(1 − α) EI")
                frac.edited.connect(
                    lambda _n, v, k=i: self.edit_nonlinear(k, "slip_fraction", repr(v)))
                frac.edit.editingFinished.connect(self._project.end_gesture)
                form.addRow("Slip fraction α of EI", frac)
                widgets["slip_fraction"] = frac
                thresholds = QLineEdit()
                thresholds.setToolTip("slip curvatures κ_s [1/m] of the sliders, e.g. "
                                      "0.08/0.16/0.32 (each ≥ 0; each slider carries an "
                                      "equal share of α)")
                thresholds.editingFinished.connect(
                    lambda k=i, w=thresholds: self.edit_nonlinear(k, "thresholds", w.text()))
                form.addRow("Slip curvature thresholds [1/m]", thresholds)
                form.addRow(self._nl_message(i, "thresholds"))
                widgets["thresholds"] = thresholds
            elif isinstance(e, (CubicStiffness, FrictionDamping)):
                key = "k3" if isinstance(e, CubicStiffness) else "slip_force"
                value = QLineEdit()
                value.setToolTip("k3 of the cubic spring (either sign)" if key == "k3" else
                                 "slip force (moment) of the friction damper, ≥ 0")
                value.editingFinished.connect(
                    lambda k=i, w=value, f=key: self.edit_nonlinear(k, f, w.text()))
                form.addRow("Cubic coefficient k3 [N/m³ or N m/rad³]" if key == "k3"
                            else "Slip force [N or N m]", value)
                form.addRow(self._nl_message(i, key))
                widgets[key] = value
                node = QSpinBox()
                node.setRange(0, d.arm(e.arm).cable.elements)
                node.setSpecialValueText("end (weight) node")
                node.setKeyboardTracking(False)
                node.setToolTip("The node it acts on, counted from the clamp (0: the end node "
                                "at the weight)")
                node.valueChanged.connect(lambda n, k=i: self.edit_nonlinear(k, "node", str(n)))
                form.addRow("On node (counted from the clamp)", node)
                widgets["node"] = node
                rotation = QCheckBox("acts on the node's rotation (not its deflection)")
                rotation.setToolTip("Ticked: a moment on the rotation; else a force on the "
                                    "deflection")
                rotation.toggled.connect(
                    lambda on, k=i: self.edit_nonlinear(k, "rotation", "1" if on else ""))
                form.addRow(rotation)
                widgets["rotation"] = rotation
            for name, w in widgets.items():
                w.setObjectName(f"nonlinear[{i}].{name}")
            remove = QPushButton("Remove")
            remove.setObjectName(f"remove_nonlinear_{i}")
            remove.setToolTip("Remove this nonlinear element (undoable)")
            remove.clicked.connect(lambda _c=False, k=i: self.remove_nonlinear(k))
            form.addRow(remove)
            self._nl_widgets.append(widgets)
            outer.addWidget(row)
        add = QHBoxLayout()
        add.addWidget(QLabel("Add on arm"))
        self.nonlinear_arm = QComboBox()
        self.nonlinear_arm.setObjectName("nonlinear_arm")
        self.nonlinear_arm.setToolTip("The arm a new nonlinear element goes on")
        for a in d.arms:
            self.nonlinear_arm.addItem(a.name)
        add.addWidget(self.nonlinear_arm)
        self.add_nonlinear_buttons: dict[str, QPushButton] = {}
        for kind, text in ELEMENT_KINDS.items():
            button = QPushButton(f"Add {text}")
            button.setObjectName(f"add_{kind}")
            button.setToolTip(f"Add {text} on the chosen arm (a moderate start value to edit; "
                              "undoable)")
            button.clicked.connect(
                lambda _c=False, k=kind: self.add_nonlinear(k, self.nonlinear_arm.currentText()))
            add.addWidget(button)
            self.add_nonlinear_buttons[kind] = button
        add.addStretch(1)
        outer.addLayout(add)
        return box

    def nonlinear_labels(self) -> list[str]:
        """The element descriptions shown (tests, accessibility)."""
        return [label.text() for label in getattr(self, "_nl_labels", [])]

    def nonlinear_widget(self, index: int, name: str) -> QWidget:
        return self._nl_widgets[index][name]

    def _nl_message(self, index: int, name: str) -> QLabel:
        """The (hidden) message line under a nonlinear element's text field."""
        label = QLabel()
        label.setObjectName(f"nonlinear[{index}].{name}.message")
        label.setStyleSheet("color: #b00020;")
        label.setWordWrap(True)
        label.hide()
        self._nl_messages[(index, name)] = label
        return label

    def _refresh_nonlinear(self, d: Damper) -> None:
        for (index, name), label in self._nl_messages.items():  # the model's values again
            label.hide()
            widget = self._nl_widgets[index].get(name) if index < len(self._nl_widgets) \
                else None
            if widget is not None:
                widget.setStyleSheet("")
        for label, widgets, e in zip(self._nl_labels, self._nl_widgets, d.nonlinear,
                                     strict=False):
            label.setText(describe(e))
            for name, w in widgets.items():
                w.blockSignals(True)
                if name == "slip_fraction":
                    w.show_value(e.slip_fraction)
                elif name == "thresholds":
                    w.setText("/".join(f"{k:g}" for k in e.thresholds))
                elif name in ("k3", "slip_force"):
                    w.setText(format_number(getattr(e, name), 4).replace("−", "-"))
                elif name == "node":
                    w.setValue(0 if e.node is None else e.node)
                elif name == "rotation":
                    w.setChecked(e.rotation)
                w.blockSignals(False)

    def field(self, name: str) -> NumberField:
        """The spin box of parameter ``name`` (for tests and keyboard focus)."""
        return self._fields[name]

    # --- model -> view ---------------------------------------------------------------
    def refresh(self) -> None:
        d = self._project.damper
        if self._structure_of(d) != self._structure:
            # rebuilt after the current signal returns: the sender may be a form widget
            self._structure = self._structure_of(d)
            QTimer.singleShot(0, self._build)
            return
        if self.name_edit.text() != d.name:
            self.name_edit.setText(d.name)
        for name, field in self._fields.items():
            value = get_parameter(d, name)
            if name == f"clamp.{CLAMP_STIFFNESS.key}":
                field.setEnabled(d.clamp.pitching)
                if not d.clamp.pitching:
                    continue
            field.show_value(value)
        self._refresh_nonlinear(d)

    # --- view -> model ---------------------------------------------------------------
    def _propose(self, damper: Damper, label: str, merge_key: str | None = None,
                 field: NumberField | None = None) -> bool:
        """Put ``damper`` into the project if it is valid; else say why — beside ``field``
        (the one edited, its typed text kept) and below the forms — and keep the model."""
        typed = None if field is None else field.edit.text()
        try:
            validate_damper(damper)
        except ModelError as err:
            self.message.setText(str(err))
            self.refresh()
            if field is not None:
                field.show_error(f"refused: {err.message}"
                                 + (f" ({err.field})" if err.field else ""), typed)
            return False
        self.message.clear()
        self._project.set_damper(damper, label, merge_key)
        return True

    def _on_number(self, name: str, value: float) -> None:
        if name == f"clamp.{CLAMP_STIFFNESS.key}" and not self._project.damper.clamp.pitching:
            return
        self._propose(with_parameters(self._project.damper, {name: value}), f"edit {name}",
                      merge_key=name, field=self._fields.get(name))

    def _on_name(self) -> None:
        text = self.name_edit.text().strip()
        if text and text != self._project.damper.name:
            self._propose(replace(self._project.damper, name=text), "rename model")

    def _on_pitching(self, on: bool) -> None:
        d = self._project.damper
        k = self._fields[f"clamp.{CLAMP_STIFFNESS.key}"].value() if on else None
        self._propose(replace(d, clamp=replace(d.clamp, rotational_stiffness_Nm_per_rad=k)),
                      "clamp pitching" if on else "rigid clamp")

    def _on_elements(self, arm: str, n: int) -> None:
        d = self._project.damper
        cable = replace(d.arm(arm).cable, elements=int(n))
        self._propose(d.replace_arm(arm, cable=cable), f"{arm} elements", f"{arm}.elements")

    def _on_law(self, arm: str, law: str) -> None:
        d = self._project.damper
        cable = d.arm(arm).cable
        if cable.damping.law == law:
            return
        # keep the loss factor at the first natural frequency of a typical damper (10 Hz)
        omega = 2 * 3.141592653589793 * 10.0
        eta = float(cable.damping.loss_factor(omega))
        new = ConstantDamping(eta) if law == "constant" else InverseFrequencyDamping(eta * omega)
        self._propose(d.replace_arm(arm, cable=replace(cable, damping=new)),
                      f"{arm} damping law")

    def _on_sensor_arm(self, sensor: str, arm: str) -> None:
        d = self._project.damper
        if d.sensor(sensor).arm != arm:
            s = d.sensor(sensor)
            position = min(s.position_m, d.arm(arm).cable.length_m)
            self._propose(d.replace_sensor(sensor, arm=arm, position_m=position),
                          f"move {sensor}")

    def _add_sensor(self) -> None:
        d = self._project.damper
        names = set(d.sensor_names)
        k = len(names) + 1
        while f"acc{k}" in names:
            k += 1
        arm = d.arms[0]
        sensor = Sensor(f"acc{k}", arm.name, arm.cable.length_m / 2)
        self._propose(replace(d, sensors=(*d.sensors, sensor)), f"add acc{k}")

    def add_arm(self) -> None:
        """A second arm on the free side: a copy of the first (one undo step)."""
        d = self._project.damper
        if len(d.arms) >= MAX_ARMS or not d.arms:
            return
        first = d.arms[0]
        side = "left" if first.side == "right" else "right"
        names = {a.name for a in d.arms} | set(d.sensor_names)
        name = side if side not in names else f"{side}_arm"
        self._propose(replace(d, arms=(*d.arms, replace(first, name=name, side=side))),
                      f"add arm {name}")

    def remove_arm(self, name: str) -> None:
        """Remove arm ``name`` and the sensors on it (one undo step); one arm stays."""
        d = self._project.damper
        if len(d.arms) < 2:
            return
        self._propose(replace(d, arms=tuple(a for a in d.arms if a.name != name),
                              sensors=tuple(s for s in d.sensors if s.arm != name),
                              nonlinear=tuple(e for e in d.nonlinear if e.arm != name)),
                      f"remove arm {name}")

    # --- nonlinear elements ----------------------------------------------------------
    def add_nonlinear(self, kind: str, arm: str) -> None:
        """Add a nonlinear element of ``kind`` (:data:`ELEMENT_KINDS`) on ``arm``."""
        d = self._project.damper
        try:
            element = new_element(kind, arm)
        except InputError as err:
            self.message.setText(str(err))
            return
        self._propose(replace(d, nonlinear=(*d.nonlinear, element)),
                      f"add {ELEMENT_KINDS[kind]} on {arm}")

    def remove_nonlinear(self, index: int) -> None:
        d = self._project.damper
        if 0 <= index < len(d.nonlinear):
            kept = d.nonlinear[:index] + d.nonlinear[index + 1:]
            self._propose(replace(d, nonlinear=kept),
                          f"remove {describe(d.nonlinear[index]).split(':')[0]}")

    def edit_nonlinear(self, index: int, name: str, text: str) -> bool:
        """Set field ``name`` of element ``index`` from the typed ``text``; a value the
        element refuses is named in red and never enters the model."""
        d = self._project.damper
        e = d.nonlinear[index]
        field = f"nonlinear[{index}].{name}"
        try:
            if name == "slip_fraction":
                value = parse_number(text, field, minimum=0.0)
                if value > 1.0:
                    raise InputError("the slip fraction must lie in 0..1", field=field)
                changes: dict[str, object] = {"slip_fraction": value}
            elif name == "thresholds":
                k = parse_thresholds(text, field)
                changes = {"slip_curvature_per_m": k[0] if len(k) == 1 else k}
            elif name == "k3":
                changes = {"k3": parse_number(text, field)}
            elif name == "slip_force":
                changes = {"slip_force": parse_number(text, field, minimum=0.0)}
            elif name == "node":
                n = int(parse_number(text, field, minimum=0.0))
                changes = {"node": None if n == 0 else n}
            elif name == "rotation":
                changes = {"rotation": bool(text)}
            else:
                raise InputError(f"unknown field {name!r}", field=field)
            new = replace(e, **changes)
        except (InputError, ValueError) as err:
            self.message.setText(str(err))
            self.refresh()
            self._show_nl_error(index, name, text, str(getattr(err, "message", err)))
            return False
        self._show_nl_error(index, name, None, "")
        if new == e:
            return True
        nonlinear = d.nonlinear[:index] + (new,) + d.nonlinear[index + 1:]
        return self._propose(replace(d, nonlinear=nonlinear), f"edit {field}",
                             merge_key=field)

    def _show_nl_error(self, index: int, name: str, text: str | None, message: str) -> None:
        """Red frame and the reason under a nonlinear text field (the typed text stays);
        ``text`` None clears it."""
        label = self._nl_messages.get((index, name))
        widget = self._nl_widgets[index].get(name) if index < len(self._nl_widgets) else None
        if label is None or not isinstance(widget, QLineEdit):
            return
        if text is None:
            widget.setStyleSheet("")
            label.hide()
            return
        widget.blockSignals(True)
        widget.setText(text)
        widget.blockSignals(False)
        widget.setStyleSheet("border: 2px solid #b00020; background: #fff3f3;")
        label.setText(message)
        label.show()

    def _remove_sensor(self, name: str) -> None:
        d = self._project.damper
        sensors = tuple(s for s in d.sensors if s.name != name)
        self._propose(replace(d, sensors=sensors), f"remove {name}")

    def keyPressEvent(self, event) -> None:  # noqa: N802 (Qt naming)
        if event.key() == Qt.Key.Key_Escape:
            self.message.clear()
        super().keyPressEvent(event)
