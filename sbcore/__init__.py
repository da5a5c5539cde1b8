"""sbcore — Stockbridge damper engine: FE model, linear response, harmonic balance,
genetic-algorithm fitting and missing-physics diagnosis.  Pure numpy/scipy/pandas; no Qt.

The public names of ``docs/dev/contracts.md`` are resolved lazily so that ``import sbcore`` stays
light and each subpackage loads only when used.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

# public name -> module that defines it
_EXPORTS: dict[str, str] = {
    # model
    "Damper": "sbcore.model",
    "Clamp": "sbcore.model",
    "Arm": "sbcore.model",
    "Cable": "sbcore.model",
    "Weight": "sbcore.model",
    "Sensor": "sbcore.model",
    "ConstantDamping": "sbcore.model",
    "InverseFrequencyDamping": "sbcore.model",
    "make_arm": "sbcore.model",
    "make_damper": "sbcore.model",
    "half_model": "sbcore.model",
    "mirrored": "sbcore.model",
    # errors
    "InputError": "sbcore.errors",
    "ModelError": "sbcore.errors",
    "RecordingError": "sbcore.errors",
    # files
    "load_damper": "sbcore.modelfile",
    "save_damper": "sbcore.modelfile",
    "damper_from_dict": "sbcore.modelfile",
    "damper_to_dict": "sbcore.modelfile",
    # parameters
    "get_parameter": "sbcore.parameters",
    "with_parameters": "sbcore.parameters",
    "parameter_names": "sbcore.parameters",
    # linear response
    "assemble": "sbcore.fe",
    "natural_frequencies": "sbcore.response",
    "modes": "sbcore.response",
    "frequency_response": "sbcore.response",
    "population_response": "sbcore.response",
    "FrequencyResponse": "sbcore.response",
    "ModeSet": "sbcore.response",
    "acceleration_ratio": "sbcore.response",
    "impedance": "sbcore.response",
    "dissipated_power": "sbcore.response",
    "predict": "sbcore.prediction",
    "StrandFriction": "sbcore.nonlinear",
    "CubicStiffness": "sbcore.nonlinear",
    "FrictionDamping": "sbcore.nonlinear",
    # recordings
    "SteppedSine": "sbcore.recordings",
    "load_steppedsine": "sbcore.recordings",
    "save_steppedsine": "sbcore.recordings",
    "load_recording": "sbcore.recordings",
    "estimate_resonances": "sbcore.recordings",
    # fitting and diagnosis
    "fit": "sbcore.fitting",
    "fit_iter": "sbcore.fitting",
    "Fitter": "sbcore.fitting",
    "FitResult": "sbcore.fitting",
    "FitParameter": "sbcore.fitting",
    "FitOptions": "sbcore.fitting",
    "diagnose": "sbcore.diagnosis",
}

_SUBMODULES = {"hbm", "fe", "response", "model", "modelfile", "parameters", "recordings",
               "fitting", "diagnosis", "testing", "errors", "nonlinear", "atomic",
               "quality", "compare"}

__all__ = sorted([*_EXPORTS, "hbm", "__version__"])


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return importlib.import_module(f"sbcore.{name}")
    raise AttributeError(f"module 'sbcore' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__


if TYPE_CHECKING:  # for type checkers and IDEs
    from . import hbm  # noqa: F401
    from .errors import InputError, ModelError, RecordingError  # noqa: F401
    from .model import (  # noqa: F401
        Arm,
        Cable,
        Clamp,
        ConstantDamping,
        Damper,
        InverseFrequencyDamping,
        Sensor,
        Weight,
    )
