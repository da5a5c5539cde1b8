"""To-scale side view of the damper; sensors are marks that can be dragged along an arm.

Geometry comes from :func:`sbgui.components.schematic_layout.schematic_layout` (mm).
Dragging a sensor changes ``position_m`` in the project's model live (one undo step per
drag); the view redraws whenever the model changes.
"""

from __future__ import annotations

from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QBrush, QColor, QFont, QPainter, QPen
from PySide6.QtWidgets import (
    QGraphicsItem,
    QGraphicsRectItem,
    QGraphicsScene,
    QGraphicsSimpleTextItem,
    QGraphicsView,
    QWidget,
)

from ..components.schematic_layout import (
    CLAMP_HEIGHT_MM,
    CLAMP_WIDTH_MM,
    ArmShape,
    SchematicLayout,
    position_from_x,
    schematic_layout,
)
from ..project import Project

__all__ = ["SchematicView", "SensorItem"]

SENSOR_SIZE_MM = 7.0
CABLE_COLOR = QColor("#455a64")
WEIGHT_COLOR = QColor("#90a4ae")
CLAMP_COLOR = QColor("#37474f")
SENSOR_COLOR = QColor("#e65100")


class SensorItem(QGraphicsRectItem):
    """A sensor mark that moves only along its arm.

    Its arm's geometry is ``arm_shape``: an attribute named ``shape`` would hide
    :meth:`QGraphicsItem.shape`, which Qt's hit test calls on every mouse move (a segfault).
    """

    def __init__(self, view: SchematicView, name: str, shape: ArmShape) -> None:
        s = SENSOR_SIZE_MM
        super().__init__(QRectF(-s / 2, -s, s, s))
        self.view = view
        self.name = name
        self.arm_shape = shape
        self.setBrush(QBrush(SENSOR_COLOR))
        self.setPen(QPen(Qt.GlobalColor.black, 0))
        self.setFlag(QGraphicsItem.GraphicsItemFlag.ItemIsMovable, True)
        self.setFlag(QGraphicsItem.GraphicsItemFlag.ItemSendsGeometryChanges, True)
        self.setCursor(Qt.CursorShape.SizeHorCursor)
        self.setToolTip(f"{name}: drag along the arm")
        self.label = QGraphicsSimpleTextItem(name, self)
        self.label.setFont(QFont("Sans", 4))
        self.label.setPos(-s / 2, -s - 7)
        self._syncing = False

    def place(self, shape: ArmShape, x_mm: float, y_mm: float) -> None:
        self.arm_shape = shape
        self._syncing = True
        self.setPos(QPointF(x_mm, y_mm))
        self._syncing = False

    def itemChange(self, change, value):  # noqa: N802 (Qt naming)
        if change == QGraphicsItem.GraphicsItemChange.ItemPositionChange and not self._syncing:
            position_m = position_from_x(self.arm_shape, value.x())
            self.view.sensor_dragged(self.name, position_m)
            return QPointF(self.arm_shape.direction * position_m * 1e3, self.pos().y())
        return super().itemChange(change, value)

    def mouseReleaseEvent(self, event) -> None:  # noqa: N802
        super().mouseReleaseEvent(event)
        self.view.drag_finished()


class SchematicView(QGraphicsView):
    """The damper drawn to scale, in millimetres."""

    def __init__(self, project: Project, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self._project = project
        self.setScene(QGraphicsScene(self))
        self.setRenderHint(QPainter.RenderHint.Antialiasing)
        self.setBackgroundBrush(QBrush(QColor("#fafafa")))
        self.setMinimumHeight(160)
        self.sensor_items: dict[str, SensorItem] = {}
        self._layout: SchematicLayout | None = None
        self._dragging: str | None = None
        project.model_changed.connect(self.redraw)
        self.redraw()

    @property
    def layout_mm(self) -> SchematicLayout:
        assert self._layout is not None
        return self._layout

    def redraw(self) -> None:
        """Rebuild the drawing from the model; sensor marks are kept and moved."""
        scene = self.scene()
        for item in scene.items():
            if item.parentItem() is None and not isinstance(item, SensorItem):
                scene.removeItem(item)
        layout = schematic_layout(self._project.damper)
        self._layout = layout
        thin = QPen(CABLE_COLOR, 2.0)
        outline = QPen(Qt.GlobalColor.black, 0)
        scene.addRect(QRectF(-CLAMP_WIDTH_MM / 2, -CLAMP_HEIGHT_MM / 2, CLAMP_WIDTH_MM,
                             CLAMP_HEIGHT_MM), outline, QBrush(CLAMP_COLOR))
        scene.addLine(0, CLAMP_HEIGHT_MM / 2, 0, CLAMP_HEIGHT_MM / 2 + 25,
                      QPen(Qt.GlobalColor.darkGray, 1.5, Qt.PenStyle.DashLine))
        self._text("clamp / exciter", -24, CLAMP_HEIGHT_MM / 2 + 26)
        for a in layout.arms:
            d = a.direction
            scene.addLine(0, 0, d * a.cable_length_mm, 0, thin)
            x0 = d * a.weight_start_mm
            x1 = d * (a.weight_start_mm + a.weight_length_mm)
            r = a.weight_diameter_mm / 2
            scene.addRect(QRectF(min(x0, x1), -r, abs(x1 - x0), 2 * r), outline,
                          QBrush(WEIGHT_COLOR))
            cg = d * a.cg_mm
            scene.addLine(cg, -r - 3, cg, r + 3, QPen(Qt.GlobalColor.black, 0.6,
                                                     Qt.PenStyle.DotLine))
            self._text(f"{a.name}: L = {a.cable_length_mm:.1f} mm", min(0, d * 80) + 2 * d,
                       r + 8 if r > 12 else 20)
        # scale bar 20 mm
        y_bar = -CLAMP_HEIGHT_MM / 2 - 14
        scene.addLine(-10, y_bar, 10, y_bar, QPen(Qt.GlobalColor.black, 1.0))
        self._text("20 mm", -8, y_bar - 8)

        names = {m.name for m in layout.sensors}
        for name in list(self.sensor_items):
            if name not in names:
                scene.removeItem(self.sensor_items.pop(name))
        for m in layout.sensors:
            shape = layout.arm(m.arm)
            item = self.sensor_items.get(m.name)
            if item is None:
                item = SensorItem(self, m.name, shape)
                item.setZValue(10)
                scene.addItem(item)
                self.sensor_items[m.name] = item
            if m.name != self._dragging:
                item.place(shape, m.x_mm, -1.0)
            else:
                item.arm_shape = shape
        left = max((a.reach_mm for a in layout.arms if a.direction < 0), default=20.0)
        right = max((a.reach_mm for a in layout.arms if a.direction > 0), default=20.0)
        h = max(60.0, max((a.weight_diameter_mm for a in layout.arms), default=0) + 30)
        self._scene_rect = QRectF(-left - 15, -h, left + right + 30, 2 * h)
        if self._dragging is None:
            # not while a mark is dragged: a new transform makes the view replay the mouse
            # move to the mark, which moves it again, and so on (unbounded recursion)
            self._fit()

    def _fit(self) -> None:
        self.scene().setSceneRect(self._scene_rect)
        self.fitInView(self._scene_rect, Qt.AspectRatioMode.KeepAspectRatio)

    def _text(self, text: str, x: float, y: float) -> None:
        item = self.scene().addSimpleText(text, QFont("Sans", 4))
        item.setPos(x, y)

    def resizeEvent(self, event) -> None:  # noqa: N802
        super().resizeEvent(event)
        self.fitInView(self.scene().sceneRect(), Qt.AspectRatioMode.KeepAspectRatio)

    # --- editing ---------------------------------------------------------------------
    def sensor_dragged(self, name: str, position_m: float) -> None:
        d = self._project.damper
        if abs(d.sensor(name).position_m - position_m) > 1e-9:
            self._dragging = name
            try:
                self._project.set_damper(
                    d.replace_sensor(name, position_m=round(position_m, 5)),
                    f"move {name}", merge_key=f"drag {name}")
            finally:
                self._dragging = None

    def drag_finished(self) -> None:
        self._project.end_gesture()
        self._fit()
