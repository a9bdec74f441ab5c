"""The health-monitoring service: streaming Monitor, live sources, HTTP API, persistence.

Embeddable core (DESIGN.md "service/"):

- :class:`~.monitor.Monitor` (``pumpfdi.Monitor``): feed samples or raw CAN frames; windows by
  detected test phase or by time; the library's diagnosis per window off the receiving thread;
  :class:`~.state.HealthState` events; bounded memory; resumes from its store;
- :mod:`.health` and :mod:`.trend`: health indices, drift laws, time or flights to the
  maintenance threshold with an interval;
- :class:`~.store.Store`: diagnoses, health history and resume state behind one database URL
  (SQLite WAL by default, PostgreSQL for a fleet).

The service (``pumpfdi serve``): :class:`~.app.DiagnosisService` with its sources
(:mod:`.sources`: CAN bus with a reconnecting watchdog, MCAP folder, log replay), metrics
(:mod:`.metrics`), JSON logs (:mod:`.logs`) and the FastAPI app from
:func:`~.app.create_app` with its page (:mod:`.page`). Operator's guide: docs/service.md.
"""

from __future__ import annotations

from pumpfdi.service.config import ServiceConfig
from pumpfdi.service.engine import DiagnosisEngine
from pumpfdi.service.health import HealthHistory, health_indices
from pumpfdi.service.monitor import Monitor
from pumpfdi.service.state import HealthState
from pumpfdi.service.store import DiagnosisRecord, Store, StoreError
from pumpfdi.service.trend import Prognosis, fit_drift
from pumpfdi.service.windows import WindowSpec

__all__ = [
    "DiagnosisEngine",
    "DiagnosisRecord",
    "HealthHistory",
    "HealthState",
    "Monitor",
    "Prognosis",
    "ServiceConfig",
    "Store",
    "StoreError",
    "WindowSpec",
    "create_app",
    "fit_drift",
    "health_indices",
]


def __getattr__(name: str) -> object:
    if name in ("create_app", "DiagnosisService"):  # FastAPI is imported only when asked for
        from pumpfdi.service import app

        return getattr(app, name)
    raise AttributeError(f"module 'pumpfdi.service' has no attribute {name!r}")
