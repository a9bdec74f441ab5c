"""pumpfdi: model-based fault detection and identification for EHA axial-piston pumps.

The public API is re-exported here and imported lazily (module ``__getattr__``), so
``import pumpfdi`` stays fast: it loads none of pandas, pyarrow, numba, scipy or pydantic, and
does not load the simulator (``tests/test_startup.py``).

>>> import pumpfdi
>>> pumpfdi.Run.__name__
'Run'
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from pumpfdi.errors import ConfigError, InputError, PumpfdiError, SimulationError

if TYPE_CHECKING:
    from pumpfdi._version import __version__ as __version__
    from pumpfdi.params import load_pump as load_pump
    from pumpfdi.run import Run as Run

#: Public name -> module providing it (imported on first use).
_LAZY: dict[str, str] = {
    "__version__": "pumpfdi._version",  # importlib.metadata: 55 ms
    "Run": "pumpfdi.run",  # numpy (pandas only when a Run's table is built)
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
    "SimulationError",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name]), name)
        globals()[name] = value  # later look-ups skip this function
        return value
    raise AttributeError(f"module 'pumpfdi' has no attribute {name!r}")
