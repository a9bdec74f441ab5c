"""Applying faults: pump faults drift a ParameterSet, sensor faults alter a Run's measured channel.

Two kinds, two places, one selection object (:class:`FaultInstance` = spec + severity):

- ``kind = "pump"``: :func:`apply_faults` returns a new validated ParameterSet (through
  :meth:`ParameterSet.with_overrides`, so the schema's bounds and cross-field rules hold and the
  provenance marks each drifted field). The simulator runs the drifted pump.
- ``kind = "sensor"`` (e.g. ``pressure_sensor_bias``): the pump is healthy, the transducer is
  not. :func:`apply_sensor_faults` offsets (``op = "add"``) or scales (``op = "scale"``) the
  measured channel of a finished Run, simulated or replayed; ``run.truth`` (the noise-free
  values) is left as it was. The simulator calls it after its sensor-noise model, so a biased
  sensor is also noisy. :func:`apply_faults` ignores sensor faults, and
  :func:`apply_sensor_faults` ignores pump faults, so both can be given the same list.

Combined faults are applied in the order given; each drift acts on the value left by the
previous ones (two ``scale`` faults multiply, two ``add`` faults add, the later ``set`` wins).
``run.meta["faults"]`` should hold :func:`fault_records` of the whole list.

The recipe (what ``pumpfdi simulate --fault ID=SEVERITY ...`` and a sweep case do)::

    faults = parse_fault_args(["piston_bore_wear=0.5", "pressure_sensor_bias=1"])
    run = pumpfdi.simulate(apply_faults(pump, faults), profile, faults=fault_records(faults))
    run = apply_sensor_faults(run, faults)
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Final

import numpy as np

from pumpfdi.errors import ConfigError
from pumpfdi.faults.spec import FaultSpec, load_faults
from pumpfdi.run import Run

if TYPE_CHECKING:
    from pumpfdi.params import ParameterSet

_ARG: Final = re.compile(r"^(?P<id>[a-z][a-z0-9_]*)(?:\[(?P<scope>[^\]]*)\])?=(?P<severity>[^=]+)$")
_INDEXED: Final = re.compile(r"^(?P<base>[a-z_]+\.[a-z0-9_]+)\[(?P<index>\*|\d+)\]$")


@dataclass(frozen=True)
class FaultInstance:
    """One fault mode at one severity.

    Attributes
    ----------
    spec : FaultSpec
        The fault (scope already chosen).
    severity : float
        Severity in [0, 1]. [-]
    """

    spec: FaultSpec
    severity: float

    def __post_init__(self) -> None:
        if not 0.0 <= float(self.severity) <= 1.0:
            raise ConfigError(f"fault {self.spec.id}: severity {self.severity!r} outside [0, 1]")

    def record(self) -> dict[str, Any]:
        """JSON metadata of this fault (id, kind, severity, scope)."""
        return self.spec.record(self.severity)


FaultLike = FaultInstance | tuple[FaultSpec, float]


def _instances(faults: Iterable[FaultLike]) -> list[FaultInstance]:
    return [f if isinstance(f, FaultInstance) else FaultInstance(f[0], f[1]) for f in faults]


def fault_records(faults: Iterable[FaultLike]) -> list[dict[str, Any]]:
    """Metadata records of faults, for ``run.meta["faults"]``.

    Parameters
    ----------
    faults : iterable of FaultInstance or (FaultSpec, severity)
        The faults.

    Returns
    -------
    list of dict
        One ``{"id", "kind", "severity", "scope"}`` per fault.
    """
    return [f.record() for f in _instances(faults)]


def parse_fault_args(
    args: Sequence[str], faults: Mapping[str, FaultSpec] | None = None
) -> list[FaultInstance]:
    """Parse ``--fault ID=SEVERITY`` options (repeatable: combined faults).

    Parameters
    ----------
    args : sequence of str
        Items ``"ID=SEVERITY"`` or ``"ID[key=value,...]=SEVERITY"`` to override the scope,
        e.g. ``"piston_bore_wear[piston=3]=0.5"``; ``piston=all`` selects every piston.
    faults : mapping or None
        Known faults by id; default :func:`pumpfdi.faults.spec.load_faults` (shipped folder).

    Returns
    -------
    list of FaultInstance
        In the order given.

    Raises
    ------
    ConfigError
        Malformed item, unknown id, severity not a number in [0, 1], bad scope.

    Examples
    --------
    >>> [(f.spec.id, f.severity, f.spec.scope) for f in parse_fault_args(
    ...     ["piston_bore_wear[piston=3]=0.5", "bearing_degradation=1"])]
    [('piston_bore_wear', 0.5, {'piston': 3}), ('bearing_degradation', 1.0, {})]
    """
    known = load_faults() if faults is None else faults
    out = []
    for text in args:
        m = _ARG.match(text.strip())
        if m is None:
            raise ConfigError(f"--fault {text!r}: expected ID=SEVERITY, e.g. piston_bore_wear=0.5")
        fid = m["id"]
        if fid not in known:
            raise ConfigError(
                f"--fault {text!r}: unknown fault {fid!r} (known: {', '.join(known)})"
            )
        try:
            severity = float(m["severity"])
        except ValueError:
            raise ConfigError(f"--fault {text!r}: severity must be a number in [0, 1]") from None
        if not 0.0 <= severity <= 1.0:
            raise ConfigError(f"--fault {text!r}: severity {severity:g} is outside [0, 1]")
        spec = known[fid]
        if m["scope"]:
            scope: dict[str, int | str] = {}
            for item in m["scope"].split(","):
                key, sep, value = item.partition("=")
                if not sep:
                    raise ConfigError(f"--fault {text!r}: scope item {item!r} is not key=value")
                value = value.strip()
                scope[key.strip()] = int(value) if value.isdigit() else value
            try:
                spec = spec.with_scope(**scope)
            except ConfigError as exc:
                raise ConfigError(f"--fault {text!r}: {exc}") from None
        out.append(FaultInstance(spec, severity))
    return out


def _current(params: ParameterSet, path: str) -> Any:
    base, _, _ = path.partition("[")
    group, key = base.split(".")
    return getattr(getattr(params, group), key)


def drifted_values(params: ParameterSet, spec: FaultSpec, severity: float) -> dict[str, Any]:
    """The overrides a pump fault makes at ``severity`` (path -> SI value).

    Parameters
    ----------
    params : ParameterSet
        The set the fault acts on (its values are the nominal ones).
    spec : FaultSpec
        A ``kind = "pump"`` fault.
    severity : float
        Severity in [0, 1]. [-]

    Returns
    -------
    dict
        ``{"leakage.piston_clearance_m[0]": 3.6e-05, ...}`` (``[*]`` expanded to the whole
        per-piston tuple under the bare path).
    """
    out: dict[str, Any] = {}
    for drift, path in zip(spec.drifts, spec.targets(), strict=True):
        m = _INDEXED.match(path)
        if m is None:
            current = _current(params, path)
            nominal = current
            if current is None and drift.nominal_from is None and drift.start is not None:
                nominal = drift.start  # unset optional: the file states its healthy value
            elif current is None:
                if drift.nominal_from is None:
                    raise ConfigError(
                        f"{spec.source}: {path} is not set in {params.id} and the drift has "
                        f"no nominal_from"
                    )
                nominal = _current(params, drift.nominal_from)
            value = drift.quantity(severity, float(nominal))
            if current is None and value == float(nominal):
                continue  # a no-op drift of an unset optional: leave it unset
            out[path] = value
            continue
        values = tuple(float(v) for v in _current(params, m["base"]))
        if m["index"] == "*":
            out[m["base"]] = tuple(drift.quantity(severity, v) for v in values)
        else:
            i = int(m["index"])
            if i >= len(values):
                raise ConfigError(
                    f"{spec.source}: scope: index {i} out of range 0..{len(values) - 1} "
                    f"for {m['base']} of {params.id}"
                )
            out[path] = drift.quantity(severity, values[i])
    return out


def apply_fault(params: ParameterSet, spec: FaultSpec, severity: float) -> ParameterSet:
    """A new validated ParameterSet with one pump fault applied at ``severity``.

    Parameters
    ----------
    params : ParameterSet
        Nominal (or already faulted) set; unchanged.
    spec : FaultSpec
        The fault; a sensor fault returns ``params`` unchanged (see
        :func:`apply_sensor_faults`).
    severity : float
        Severity in [0, 1]. [-]

    Returns
    -------
    ParameterSet
        The drifted set (the same physics, ``params_hash`` equal, at severity 0).

    Raises
    ------
    ConfigError
        Severity out of range, or a drifted value the schema rejects (naming the fault file).

    Examples
    --------
    >>> from pumpfdi.params import load_pump
    >>> spec = load_faults()["piston_bore_wear"]
    >>> worn = apply_fault(load_pump("eha-mbd7"), spec, 0.5)
    >>> [round(c * 1e6, 6) for c in worn.leakage.piston_clearance_m[:2]]
    [36.0, 12.0]
    """
    FaultInstance(spec, severity)  # range check with a clear message
    if spec.kind != "pump":
        return params
    overrides = drifted_values(params, spec, severity)
    if not overrides:
        return params
    try:
        return params.with_overrides(overrides)
    except ConfigError as exc:
        raise ConfigError(f"{spec.source}: at severity {severity:g}: {exc}") from None


def apply_faults(params: ParameterSet, faults: Iterable[FaultLike]) -> ParameterSet:
    """Apply every pump fault of a list, in order (sensor faults are skipped).

    Parameters
    ----------
    params : ParameterSet
        Nominal set; unchanged.
    faults : iterable of FaultInstance or (FaultSpec, severity)
        Combined faults.

    Returns
    -------
    ParameterSet
        The drifted set.
    """
    out = params
    for f in _instances(faults):
        out = apply_fault(out, f.spec, f.severity)
    return out


def apply_sensor_faults(run: Run, faults: Iterable[FaultLike]) -> Run:
    """A copy of ``run`` with every sensor fault of a list applied to its measured channels.

    Parameters
    ----------
    run : Run
        Simulated (after its sensor model) or replayed run; unchanged.
    faults : iterable of FaultInstance or (FaultSpec, severity)
        Faults; pump faults are skipped (they act on the ParameterSet).

    Returns
    -------
    Run
        Same truth; the faulted channels offset (``add``) or scaled (``scale``);
        ``meta["sensor_faults"]`` lists the records applied.

    Raises
    ------
    ConfigError
        The run lacks a channel a sensor fault targets (naming the fault file).

    Examples
    --------
    >>> import pandas as pd
    >>> run = Run(pd.DataFrame({"time_s": [0.0, 1.0], "p_a_pa": [5e6, 5e6]}))
    >>> bias = load_faults()["pressure_sensor_bias"]
    >>> apply_sensor_faults(run, [(bias, 0.5)])["p_a_pa"].tolist()  # 2.5 bar offset
    [5250000.0, 5250000.0]
    """
    sensor = [f for f in _instances(faults) if f.spec.kind == "sensor"]
    if not sensor:
        return run  # unchanged (and its pandas table not built: CLI start-up)
    data = run.data.copy()
    applied = []
    for f in sensor:
        for drift, channel in zip(f.spec.drifts, f.spec.targets(), strict=True):
            if channel not in data.columns:
                raise ConfigError(
                    f"{f.spec.source}: drift channel {channel}: the run has no such channel"
                )
            x = data[channel].to_numpy(dtype=np.float64)
            if drift.op == "add":
                data[channel] = x + drift.quantity(f.severity, 0.0)
            else:
                data[channel] = x * drift.quantity(f.severity, 1.0)
        applied.append(f.record())
    meta = dict(run.meta)
    meta["sensor_faults"] = [*meta.get("sensor_faults", []), *applied]
    return Run(data, meta, run.truth)
