"""pumpfdi: model-based fault detection and identification for EHA axial-piston pumps.

The public API is re-exported here and imported lazily, so ``import pumpfdi`` stays fast and
does not compile the simulator.

>>> import pumpfdi
>>> pumpfdi.Run.__name__
'Run'
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from pumpfdi._version import __version__
from pumpfdi.errors import ConfigError, InputError, PumpfdiError, SimulationError
from pumpfdi.run import Run

if TYPE_CHECKING:
    from pumpfdi.params import load_pump as load_pump

#: Public name -> module providing it (imported on first use).
_LAZY: dict[str, str] = {
    "load_pump": "pumpfdi.params",
    "ParameterSet": "pumpfdi.params",
    "simulate": "pumpfdi.prototype",
    "read_log": "pumpfdi.replay",
    "replay_to_parquet": "pumpfdi.replay",
    "indicators": "pumpfdi.signatures",
    "load_faults": "pumpfdi.faults",
    "build_library": "pumpfdi.signatures.build",
    "open_library": "pumpfdi.signatures.library",
    "diagnose": "pumpfdi.diagnosis",
    "Diagnosis": "pumpfdi.diagnosis",
    "calibrate": "pumpfdi.calibration",
    "Monitor": "pumpfdi.service",
    "HealthState": "pumpfdi.service",
}

__all__ = [
    "ConfigError",
    "InputError",
    "PumpfdiError",
    "Run",
    "SimulationError",
    "__version__",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'pumpfdi' has no attribute {name!r}")
