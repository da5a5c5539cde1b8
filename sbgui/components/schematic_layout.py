"""Qt-free geometry of the to-scale damper schematic (millimetres, x along the damper).

The model gives lengths, the weights' masses and centre-of-mass offsets but not their
shape; the schematic draws each weight as a steel cylinder (7850 kg/m^3) spanning from
the cable end to twice the centre-of-mass offset, so mass and offset are both to scale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sbcore.model import Arm, Damper

__all__ = ["ArmShape", "SensorMark", "SchematicLayout", "schematic_layout"]

STEEL_DENSITY_KG_M3 = 7850.0
MIN_WEIGHT_LENGTH_MM = 12.0
CLAMP_WIDTH_MM = 24.0
CLAMP_HEIGHT_MM = 40.0


@dataclass(frozen=True)
class ArmShape:
    name: str
    direction: int  # +1 right, -1 left
    cable_length_mm: float
    weight_start_mm: float  # distance from clamp along the arm
    weight_length_mm: float
    weight_diameter_mm: float
    cg_mm: float  # distance of the weight's centre of mass from the clamp
    sensor_reach_mm: float  # farthest sensor position the model accepts (cable + 2 x cg offset)

    @property
    def reach_mm(self) -> float:
        """Farthest point of the arm from the clamp [mm]."""
        return self.weight_start_mm + self.weight_length_mm


@dataclass(frozen=True)
class SensorMark:
    name: str
    arm: str
    x_mm: float  # signed x of the sensor
    position_mm: float  # along the arm


@dataclass(frozen=True)
class SchematicLayout:
    arms: tuple[ArmShape, ...]
    sensors: tuple[SensorMark, ...]

    def arm(self, name: str) -> ArmShape:
        return next(a for a in self.arms if a.name == name)


def _arm_shape(arm: Arm) -> ArmShape:
    L = arm.cable.length_m * 1e3
    length = max(2.0 * arm.weight.cg_offset_m * 1e3, MIN_WEIGHT_LENGTH_MM)
    volume_mm3 = arm.weight.mass_kg / STEEL_DENSITY_KG_M3 * 1e9
    diameter = math.sqrt(4.0 * volume_mm3 / (math.pi * length)) if volume_mm3 > 0 else 4.0
    return ArmShape(arm.name, arm.direction, L, L, length, diameter,
                    L + arm.weight.cg_offset_m * 1e3,
                    L + 2.0 * max(arm.weight.cg_offset_m, 0.0) * 1e3)


def schematic_layout(damper: Damper) -> SchematicLayout:
    arms = tuple(_arm_shape(a) for a in damper.arms)
    sensors = []
    for s in damper.sensors:
        a = damper.arm(s.arm)
        sensors.append(SensorMark(s.name, s.arm, a.direction * s.position_m * 1e3,
                                  s.position_m * 1e3))
    return SchematicLayout(arms, tuple(sensors))


def position_from_x(shape: ArmShape, x_mm: float) -> float:
    """Position along the arm [m] for a dragged mark at signed ``x_mm``, kept on the arm."""
    along = min(max(shape.direction * x_mm, 0.0), shape.sensor_reach_mm)
    return along * 1e-3
