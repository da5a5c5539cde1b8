"""A damper on a conductor span: the energy balance of aeolian vibration.

Does the fitted damper keep the conductor below its fatigue limit?  Wind power in, conductor
self-damping and the damper's power out, balanced at each frequency for the antinode
amplitude; the bending at the suspension clamp gives the outer-wire strain and Y_b.  Physics
and its checks: ``docs/span.md``.  Pure numpy/scipy (and matplotlib, lazily, for the PDF).
"""

from __future__ import annotations

from .balance import Balance, net_power, solve_balance
from .bending import (
    YB_DISTANCE_M,
    bending_amplitude_pkpk,
    clamp_shape,
    clamp_strain,
    poffenberger_swart_strain,
    poffenberger_swart_stress,
    wavenumbers,
)
from .conductor import (
    CONDUCTOR_FORMAT,
    Conductor,
    ConductorError,
    FotiMartinelliDamping,
    FrequencyGrid,
    Limit,
    PowerLawDamping,
    SpanCase,
    Wind,
    conductor_library,
    load_span,
    save_span,
    span_from_dict,
    span_to_dict,
)
from .impedance import ImpedanceTable, impedance_table, linear_impedance, nonlinear_impedance
from .self_damping import foti_martinelli_power, lilien_k, power_law_power, self_damping_power
from .solve import (
    Exceedance,
    PositionSweep,
    SpanResult,
    SweepProgress,
    iter_position_sweep,
    position_sweep,
    solve_span,
    strain_pkpk_microstrain,
    sweep_positions,
)
from .string import DamperOnString, damper_on_string, small_damper_power
from .wind import cigre_fnc, diana_falco_fnc, turbulence_factor, wind_power_per_m, wind_speed_m_s

__all__ = [
    "Balance", "net_power", "solve_balance",
    "YB_DISTANCE_M", "bending_amplitude_pkpk", "clamp_shape", "clamp_strain",
    "poffenberger_swart_strain", "poffenberger_swart_stress", "wavenumbers",
    "CONDUCTOR_FORMAT", "Conductor", "ConductorError", "FotiMartinelliDamping", "FrequencyGrid",
    "Limit", "PowerLawDamping", "SpanCase", "Wind", "conductor_library", "load_span", "save_span",
    "span_from_dict", "span_to_dict",
    "ImpedanceTable", "impedance_table", "linear_impedance", "nonlinear_impedance",
    "foti_martinelli_power", "lilien_k", "power_law_power", "self_damping_power",
    "Exceedance", "PositionSweep", "SpanResult", "SweepProgress", "iter_position_sweep",
    "position_sweep", "solve_span", "strain_pkpk_microstrain", "sweep_positions",
    "DamperOnString", "damper_on_string", "small_damper_power",
    "cigre_fnc", "diana_falco_fnc", "turbulence_factor", "wind_power_per_m", "wind_speed_m_s",
]
