"""The result of a diagnosis: a frozen dataclass with a stable JSON form.

``Diagnosis.to_dict()`` is what ``pumpfdi diagnose --json`` prints. Its top-level keys are a
documented, stable interface (docs/diagnosis.md): new keys may be added, none is renamed or
removed without a new ``format`` version.

``state``
    ``"healthy"``, ``"faulty"`` or ``"unknown"`` (faulty, and unlike every library fault).
``candidates``
    Ordered by probability: ``{"fault", "probability", "severity", "severity_interval"}``;
    a pair is ``"id1+id2"`` with ``severity`` and ``severity_interval`` lists in that order.
``ambiguity``
    Groups of candidates the library cannot tell apart here, each with its combined
    probability and the indicators (channel, test phase) that would separate them.
``detection``, ``novelty``
    The statistics, thresholds and rates that decided the state.
``conditions``
    The operating condition estimated from the Run.
``residuals``, ``drivers``, ``nearest``
    Every residual (in healthy sigmas), the ones that drove the decision, the nearest
    library signatures.
``ekf``
    The EKF health estimates (``None`` when not run; never printed as a diagnosis when it
    diverged).
``skipped``, ``notes``
    Methods not run and why (missing channels), and warnings.
``detection_limits``
    Fault -> the severity below which this check does not tell it from health (a noise-free
    run of it is detected about half the time there; reported from 0.2 up).
``provenance``
    Library hash and path, pump, indicator and feature versions, model version.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Final

#: Version of the JSON form of a Diagnosis.
FORMAT: Final = "pumpfdi-diagnosis/1"


def _clean(value: Any) -> Any:
    """JSON-able copy: NaN/inf -> None, tuples -> lists, numpy scalars -> Python."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


@dataclass(frozen=True)
class Candidate:
    """One fault hypothesis.

    Attributes
    ----------
    fault : str
        Fault id, or ``"id1+id2"`` for a pair.
    probability : float
        Calibrated probability among the faulty hypotheses. [-]
    severity : float or tuple of float
        Estimated severity (one per fault of a pair). [-]
    severity_interval : tuple
        ``(low, high)`` conformal interval (one per fault of a pair). [-]
    """

    fault: str
    probability: float
    severity: float | tuple[float, ...]
    severity_interval: tuple[float, float] | tuple[tuple[float, float], ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON form ``{"fault", "probability", "severity", "severity_interval"}``."""
        out: dict[str, Any] = _clean(
            {
                "fault": self.fault,
                "probability": self.probability,
                "severity": self.severity,
                "severity_interval": self.severity_interval,
            }
        )
        return out


@dataclass(frozen=True)
class Diagnosis:
    """What :func:`pumpfdi.diagnose` concluded about one Run, and why.

    Attributes
    ----------
    state : str
        ``"healthy"``, ``"faulty"`` or ``"unknown"``.
    candidates : tuple of Candidate
        Fault hypotheses by decreasing probability (empty when healthy or unknown).
    ambiguity : tuple of dict
        ``{"faults", "probability", "separate_by"}`` groups.
    detection : dict
        ``statistic``, ``threshold``, ``p_value``, ``false_alarm_rate``. [-]
    novelty : dict
        ``ratio``, ``threshold``, ``rate``. [-]
    conditions : dict
        Estimated operating condition (SI) and the ones outside the library's range.
    residuals : dict
        Residual name -> value in healthy sigmas. [-]
    drivers : tuple of dict
        The largest residuals, with the top candidate's typical value.
    nearest : tuple of dict
        Nearest library signatures: fault mode, severities, condition, distance.
    ekf : dict or None
        EKF health estimates (see :mod:`pumpfdi.diagnosis`), or ``None``.
    skipped : dict
        Method or feature -> reason it was not used.
    notes : tuple of str
        Warnings.
    provenance : dict
        Library hash/path, pump, indicator/feature/model versions.
    detection_limits : dict
        Fault -> severity below which the check does not tell it from health. [-]
    estimate : HealthEstimate or None
        The EKF estimate itself (with its trajectories; not in ``to_dict``).
    """

    state: str
    candidates: tuple[Candidate, ...] = ()
    ambiguity: tuple[dict[str, Any], ...] = ()
    detection: dict[str, Any] = field(default_factory=dict)
    novelty: dict[str, Any] = field(default_factory=dict)
    conditions: dict[str, Any] = field(default_factory=dict)
    residuals: dict[str, float] = field(default_factory=dict)
    drivers: tuple[dict[str, Any], ...] = ()
    nearest: tuple[dict[str, Any], ...] = ()
    ekf: dict[str, Any] | None = None
    skipped: dict[str, str] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    provenance: dict[str, Any] = field(default_factory=dict)
    detection_limits: dict[str, float] = field(default_factory=dict)
    estimate: Any = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.state not in ("healthy", "faulty", "unknown"):
            raise ValueError(f"state must be healthy, faulty or unknown, got {self.state!r}")

    @property
    def top(self) -> Candidate | None:
        """The most probable candidate (``None`` when there is none)."""
        return self.candidates[0] if self.candidates else None

    def to_dict(self) -> dict[str, Any]:
        """The stable JSON form (see the module docstring for the keys)."""
        out: dict[str, Any] = _clean(
            {
                "format": FORMAT,
                "state": self.state,
                "candidates": [c.to_dict() for c in self.candidates],
                "ambiguity": list(self.ambiguity),
                "detection": self.detection,
                "novelty": self.novelty,
                "conditions": self.conditions,
                "residuals": self.residuals,
                "drivers": list(self.drivers),
                "nearest": list(self.nearest),
                "ekf": self.ekf,
                "skipped": self.skipped,
                "notes": list(self.notes),
                "provenance": self.provenance,
                "detection_limits": self.detection_limits,
            }
        )
        return out

    def to_json(self, indent: int | None = 1) -> str:
        """``to_dict()`` as JSON text (NaN written as ``null``)."""
        return json.dumps(self.to_dict(), indent=indent, sort_keys=False)


def _fmt_sev(severity: Any, interval: Any) -> str:
    if isinstance(severity, (list, tuple)):
        return ", ".join(_fmt_sev(s, i) for s, i in zip(severity, interval, strict=True))
    if severity is None or not math.isfinite(float(severity)):
        return "severity n/a"
    return f"severity {severity:.2f} [{interval[0]:.2f}, {interval[1]:.2f}]"


def summary_text(d: dict[str, Any], source: str) -> str:
    """The one-screen text summary of a diagnosis (its JSON form)."""
    det, nov = d["detection"], d["novelty"]
    cond = d["conditions"]
    lines = [f"{source}: {d['state'].upper()}"]
    temp = cond.get("temp_k")
    charge = cond.get("charge_pa")
    speed = cond.get("speed_rad_s")
    if temp is not None and charge is not None:
        spd = f", {speed * 30.0 / math.pi:.0f} rpm" if speed is not None else ""
        lines.append(f"  condition: {temp - 273.15:.1f} degC, charge {charge / 1e5:.2f} bar{spd}")
    lines.append(
        f"  detection: d2 = {det['statistic']:.1f} vs threshold {det['threshold']:.1f} "
        f"(false-alarm rate {det['false_alarm_rate']:g}, p = {det['p_value']:.3f})"
    )
    if d["state"] != "healthy" and nov.get("ratio") is not None:
        lines.append(
            f"  novelty: largest residual off the nearest signature {nov['ratio']:.2f} vs "
            f"threshold {nov['threshold']:.2f}"
            + (" -> unlike every library fault" if d["state"] == "unknown" else "")
        )
    for c in d["candidates"]:
        lines.append(
            f"  {c['probability']:6.1%}  {c['fault']:<45} "
            f"{_fmt_sev(c['severity'], c['severity_interval'])}"
        )
    for g in d["ambiguity"]:
        lines.append(f"  ambiguous: {' / '.join(g['faults'])} together {g['probability']:.1%}")
        for s in g["separate_by"][:2]:
            have = "" if s.get("available") else " (not in this run)"
            lines.append(
                f"    separated by {s['feature']}{have}: {s['separation']:.1f} sigma, from "
                f"{s['phase']}; channels {', '.join(s['channels'])}"
            )
    if d["drivers"]:
        drv = ", ".join(f"{x['feature']} {x['residual']:+.1f}" for x in d["drivers"][:4])
        lines.append(f"  drivers (healthy sigmas): {drv}")
    if d["nearest"] and d["state"] != "healthy":
        n0 = d["nearest"][0]
        lines.append(
            f"  nearest library signature: {n0['fault']} at severity {n0['severity_1']:.2f}"
            f" ({n0['temp_k'] - 273.15:.0f} degC), distance {n0['distance']:.2f}"
        )
    ekf = d.get("ekf")
    if ekf is not None and ekf.get("diverged"):
        lines.append(f"  EKF diverged ({ekf.get('reason')}): its estimates are not used")
    for name, why in list(d["skipped"].items())[:6]:
        lines.append(f"  skipped {name}: {why}")
    lines.extend(f"  note: {n}" for n in d["notes"])
    prov = d["provenance"]
    lines.append(
        f"  library {prov.get('library')} ({prov.get('library_hash')}), model "
        f"{prov.get('model_version')}, indicators {prov.get('indicators_version')}"
    )
    return "\n".join(lines)
