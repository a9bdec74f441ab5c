"""Health indices of a diagnosis, their laws and thresholds, and their history.

One diagnosed window gives these indices (all dimensionless):

``anomaly``
    ``sqrt(d^2 / threshold)`` of the detector (:mod:`pumpfdi.diagnosis.detect`: ``d^2`` the
    squared Mahalanobis distance of the residuals from the healthy library runs, the
    threshold its conformal threshold at the false-alarm rate): 1 is where the Mahalanobis
    test alone alarms (the diagnosis also combines it with the classifier's p-value, so the
    healthy/faulty decision is the diagnosis', not this index's). The square root
    makes it a distance, which grows in proportion to the residuals; residuals grow in
    proportion to a small parameter drift (first-order sensitivity), so a linearly drifting
    fault gives a roughly linear anomaly index (assumed: it bends once the residuals saturate).
    Law ``linear``, threshold 1.
``severity:<fault>``
    The severity (0-1, the fault file's range) estimated for that fault, recorded on the
    windows where that fault is isolated (a candidate, alone or in a pair); a healthy window
    records none (it says only that every fault is below detection, and a 0 there would bias
    the fit). Law: the fault file's ``[[drift]] law``; threshold 1 by default: severity 1 is
    the fault file's end value, which the fault files describe as the maintenance point
    (e.g. ``accumulator_precharge_loss``: "50 % is the loss at which maintenance would
    re-charge"); an operator sets their own per fault.
``ekf:<parameter>``
    The EKF health-parameter estimate (``Diagnosis.ekf["estimates"]``, SI units of its name),
    when the diagnosis has one and the filter did not diverge. Law ``linear`` unless set;
    no threshold unless set.

:class:`HealthHistory` keeps a bounded history per index and fits :func:`~.trend.fit_drift`
on both usage axes (flights: the window's sequence number; time: the window's start time).
"""

from __future__ import annotations

import math
import threading
from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from pumpfdi.service.trend import Prognosis, fit_drift

#: Points kept per index (older points are forgotten: bounded memory). [-]
MAX_POINTS: Final = 2000
#: Points the drift is fitted on (the most recent). [-]
FIT_POINTS: Final = 200


@dataclass(frozen=True)
class Point:
    """One index value of one window."""

    flight: int
    time_s: float
    value: float


def health_indices(diagnosis: Mapping[str, Any]) -> dict[str, float]:
    """The health indices of one diagnosis (its ``to_dict()`` form).

    Parameters
    ----------
    diagnosis : mapping
        ``Diagnosis.to_dict()``.

    Returns
    -------
    dict
        Index name -> value [-] (see the module docstring; EKF parameters in the SI unit of
        their name).

    Examples
    --------
    >>> health_indices({"state": "faulty", "detection": {"statistic": 4.0, "threshold": 1.0},
    ...                 "candidates": [{"fault": "a+b", "severity": [0.2, 0.5]}]})
    {'anomaly': 2.0, 'severity:a': 0.2, 'severity:b': 0.5}
    """
    out: dict[str, float] = {}
    det = diagnosis.get("detection") or {}
    stat, thr = det.get("statistic"), det.get("threshold")
    s = float(stat) if isinstance(stat, (int, float)) else math.nan
    th = float(thr) if isinstance(thr, (int, float)) else math.nan
    if th > 0 and math.isfinite(s) and s >= 0:
        out["anomaly"] = math.sqrt(s / th)
    if diagnosis.get("state") == "faulty":
        for cand in diagnosis.get("candidates") or []:
            faults = str(cand.get("fault", "")).split("+")
            sev = cand.get("severity")
            sevs = sev if isinstance(sev, (list, tuple)) else [sev]
            for f, s in zip(faults, sevs, strict=False):
                key = f"severity:{f}"
                if key not in out and isinstance(s, (int, float)) and math.isfinite(s):
                    out[key] = float(s)
    ekf = diagnosis.get("ekf") or {}
    if isinstance(ekf, Mapping) and not ekf.get("diverged", False):
        for name, v in (ekf.get("estimates") or {}).items():
            if isinstance(v, (int, float)) and math.isfinite(v):
                out[f"ekf:{name}"] = float(v)
    return out


@dataclass(frozen=True)
class IndexRule:
    """Drift law and maintenance threshold of one index."""

    law: str
    threshold: float | None


def default_rules(fault_laws: Mapping[str, str]) -> dict[str, IndexRule]:
    """Rules of the indices a library can give (module docstring).

    Parameters
    ----------
    fault_laws : mapping
        Fault id -> drift law of its fault file.

    Returns
    -------
    dict
        Index name -> rule.
    """
    rules = {"anomaly": IndexRule("linear", 1.0)}
    for f, law in fault_laws.items():
        rules[f"severity:{f}"] = IndexRule(law, 1.0)
    return rules


class HealthHistory:
    """Bounded per-index history with drift fits (thread-safe).

    Parameters
    ----------
    rules : mapping
        Index name -> :class:`IndexRule`; an index without a rule is fitted ``linear`` with
        no threshold.
    coverage : float
        Interval coverage of the prognoses. [-]
    max_points : int
        Points kept per index. [-]
    """

    def __init__(
        self, rules: Mapping[str, IndexRule], coverage: float = 0.9, max_points: int = MAX_POINTS
    ) -> None:
        self.rules = dict(rules)
        self.coverage = coverage
        self.max_points = max_points
        self._points: dict[str, deque[Point]] = {}
        self._lock = threading.Lock()
        self._cache: dict[str, dict[str, Prognosis]] | None = None

    def rule(self, index: str) -> IndexRule:
        """The rule of an index (``severity:<fault>`` of an unknown fault: linear, 1)."""
        if index in self.rules:
            return self.rules[index]
        if index.startswith("severity:"):
            return IndexRule("linear", 1.0)
        return IndexRule("linear", None)

    def add(self, flight: int, time_s: float, values: Mapping[str, float]) -> None:
        """Record one window's indices."""
        with self._lock:
            for name, v in values.items():
                q = self._points.setdefault(name, deque(maxlen=self.max_points))
                q.append(Point(int(flight), float(time_s), float(v)))
            self._cache = None

    def extend(self, rows: Iterable[tuple[str, int, float, float]]) -> None:
        """Load stored points ``(index, flight, time_s, value)`` (a restart)."""
        with self._lock:
            for name, flight, t, v in rows:
                q = self._points.setdefault(name, deque(maxlen=self.max_points))
                q.append(Point(int(flight), float(t), float(v)))
            self._cache = None

    def points(self, index: str) -> list[Point]:
        """The kept points of one index, oldest first."""
        with self._lock:
            return list(self._points.get(index, ()))

    def names(self) -> list[str]:
        """Indices with at least one point."""
        with self._lock:
            return sorted(self._points)

    def prognoses(self) -> dict[str, dict[str, Prognosis]]:
        """Index -> ``{"flights": Prognosis, "time_s": Prognosis}`` (cached until a new point)."""
        with self._lock:
            if self._cache is not None:
                return self._cache
            snap = {k: list(v)[-FIT_POINTS:] for k, v in self._points.items()}
        out: dict[str, dict[str, Prognosis]] = {}
        for name, pts in sorted(snap.items()):
            rule = self.rule(name)
            y = np.array([p.value for p in pts])
            out[name] = {
                axis: fit_drift(
                    np.array([p.flight if axis == "flights" else p.time_s for p in pts], float),
                    y,
                    rule.law,
                    rule.threshold,
                    index=name,
                    axis=axis,
                    coverage=self.coverage,
                )
                for axis in ("flights", "time_s")
            }
        with self._lock:
            self._cache = out
        return out
