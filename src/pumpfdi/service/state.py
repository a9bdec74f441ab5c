"""The events a Monitor emits: :class:`HealthState`, one per window.

``confidence`` is the probability-like number the diagnosis gives for the state it reports:

- ``faulty``: the calibrated probability of the top candidate (given that the pump is
  faulty), from the isolation classifier;
- ``healthy``: the conformal p-value of the detection statistic: the share of the library's
  healthy runs at least as far from nominal as this one (near 1: a typical healthy run; near
  the false-alarm rate: a borderline one);
- ``unknown`` and ``error``: ``None`` (no library hypothesis fits / nothing was diagnosed).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from typing import Any


def utc_text(t_s: float) -> str:
    """ISO 8601 UTC text of a Unix time.

    Examples
    --------
    >>> utc_text(0.0)
    '1970-01-01T00:00:00.000Z'
    """
    return datetime.fromtimestamp(t_s, UTC).strftime("%Y-%m-%dT%H:%M:%S.%f")[:-3] + "Z"


@dataclass(frozen=True)
class HealthState:
    """The health of the pump after one window (module docstring for ``confidence``).

    Attributes
    ----------
    monitor : str
        Monitor name.
    window : int
        Window sequence number (continues across restarts). [-]
    flight : int
        Usage count of the trends (windows diagnosed so far). [-]
    t_start_s, t_end_s : float
        Window span on the source clock. [s]
    created_s : float
        Wall-clock time of the diagnosis, Unix. [s]
    state : str
        ``healthy``, ``faulty``, ``unknown`` or ``error``.
    top_fault : str or None
        Most probable fault (``id`` or ``id1+id2``).
    severity : float or None
        Its severity (first of a pair). [-]
    severity_interval : list or None
        Its interval. [-]
    confidence : float or None
        See the module docstring. [-]
    candidates : list of dict
        ``{fault, probability, severity, severity_interval}``, most probable first.
    health : dict
        Health indices of this window (:mod:`pumpfdi.service.health`). [-]
    latency_s : float
        From the window's close to its diagnosis stored. [s]
    diagnosis_id : int or None
        Row id in the store (``None`` while not stored). [-]
    notes : list of str
        Window and diagnosis notes.
    error : str or None
        Why the window was not diagnosed (state ``error``).
    """

    monitor: str
    window: int
    flight: int
    t_start_s: float
    t_end_s: float
    created_s: float
    state: str
    top_fault: str | None = None
    severity: float | None = None
    severity_interval: list[Any] | None = None
    confidence: float | None = None
    candidates: list[dict[str, Any]] = field(default_factory=list)
    health: dict[str, float] = field(default_factory=dict)
    latency_s: float = math.nan
    diagnosis_id: int | None = None
    notes: list[str] = field(default_factory=list)
    error: str | None = None

    @classmethod
    def from_diagnosis(cls, d: dict[str, Any], **kw: Any) -> HealthState:
        """Build from ``Diagnosis.to_dict()`` plus the window's fields."""
        cands = list(d.get("candidates") or [])
        top = cands[0] if cands else None
        state = str(d.get("state"))
        conf: float | None = None
        if state == "faulty" and top is not None:
            conf = _num(top.get("probability"))
        elif state == "healthy":
            conf = _num((d.get("detection") or {}).get("p_value"))
        sev = top.get("severity") if top else None
        sev1 = sev[0] if isinstance(sev, (list, tuple)) and sev else sev
        interval = top.get("severity_interval") if top else None
        return cls(
            state=state,
            top_fault=str(top["fault"]) if top else None,
            severity=_num(sev1),
            severity_interval=list(interval) if isinstance(interval, (list, tuple)) else None,
            confidence=conf,
            candidates=cands,
            notes=[str(n) for n in d.get("notes") or []],
            **kw,
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (NaN as ``None``, ``time_utc`` added)."""
        out = asdict(self)
        for k, v in list(out.items()):
            if isinstance(v, float) and not math.isfinite(v):
                out[k] = None
        out["time_utc"] = utc_text(self.created_s)
        return out

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> HealthState:
        """Inverse of :meth:`to_dict` (a stored state on restart)."""
        fields = {k: d[k] for k in cls.__dataclass_fields__ if k in d}
        for k in ("t_start_s", "t_end_s", "latency_s"):
            if fields.get(k) is None:
                fields[k] = math.nan
        return cls(**fields)


def _num(v: Any) -> float | None:
    return float(v) if isinstance(v, (int, float)) and math.isfinite(v) else None
