from __future__ import annotations

from sbcore.model import (
    Arm,
    Cable,
    Clamp,
    ConstantDamping,
    Damper,
    InverseFrequencyDamping,
    Sensor,
    Weight,
)


def cantilever(length=0.1, ei=2.0, rho_a=0.4, elements=8, tip_mass=0.0, eta=0.02) -> Damper:
    """A bare cable (optionally with a point tip mass) on a rigid clamp."""
    cable = Cable(length, ei, rho_a, elements, ConstantDamping(eta))
    arm = Arm("a", "right", cable, Weight(tip_mass, 0.0, 0.0))
    return Damper("cantilever", Clamp(0.2), (arm,), (Sensor("tip", "a", length),))


def asymmetric(pitching: float | None = 40.0) -> Damper:
    """Two unequal arms, mixed damping laws, sensors on cable and weight, sensor masses."""
    large = Arm(
        "large", "right", Cable(0.095, 1.8, 0.42, 8, ConstantDamping(0.08)), Weight(0.8, 0.02, 0.004)
    )
    small = Arm(
        "small", "left", Cable(0.07, 1.5, 0.40, 6, InverseFrequencyDamping(5.0)), Weight(0.5, 0.015, 0.002)
    )
    sensors = (
        Sensor("acc1", "large", 0.0475, 0.01),
        Sensor("acc2", "large", 0.11, 0.02),
        Sensor("acc3", "small", 0.03, 0.005),
    )
    return Damper("asym", Clamp(0.35, pitching, 3e-4), (large, small), sensors)


