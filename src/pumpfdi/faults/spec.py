"""Fault modes as data: the ``faults/<id>.toml`` schema, its loader and the drift laws.

A fault file describes one fault mode (``003_d91e7a90c08e2f43.txt`` 1.2: "the models of every
fault that need to be monitored", injected as drifts of the model's parameters)::

    id = "piston_bore_wear"            # = the file stem
    kind = "pump"                      # "pump": drifts parameters; "sensor": a measured channel
    description = "..."
    reference = "003_d91e7a90c08e2f43.txt 3.2, Fig. 7"
    notes = "..."                      # optional: why these end values (assumptions)
    severities = [0.0, 0.25, 0.5, 0.75, 1.0]   # default sweep grid, each in [0, 1]

    [scope]                            # named placeholders of the paths, overridable:
    piston = 0                         # an index, "all" (every piston: [*]) or a name

    [[drift]]                          # one or more
    path = "leakage.piston_clearance_m[{piston}]"   # kind "pump": a parameter-schema path
    # channel = "p_a_pa"                            # kind "sensor": a canonical channel
    op = "set"                         # set | scale | add
    law = "linear"                     # step | linear | exponential
    start = "nominal"                  # value at severity 0 (default: nominal / 1 / 0)
    end = 60.0                         # value at severity 1
    unit = "um"                        # edge unit of start/end (set and add only)
    # nominal_from = "group.key"       # nominal value when the target is an unset optional

    [symptoms]                         # indicator -> expected direction as severity grows
    q_a_order_asym = "up"

Paths are validated against the parameter schema (:mod:`pumpfdi.params.schema`) when the file
is loaded: the group and key must exist, ``[i]``/``[*]``/``[{piston}]`` only on per-piston
fields, the unit must be one of the field's unit, and absolute ``set`` values must lie in the
field's bounds. Every mistake raises :class:`~pumpfdi.errors.ConfigError` with one line naming
the file and the key.

Drift laws map severity ``s`` in [0, 1] to a fraction ``f(s)`` with ``f(0) = 0`` and
``f(1) = 1`` (monotone non-decreasing); the drifted quantity is ``start + f(s) (end - start)``:

- ``linear`` (alias ``ramp``): ``f = s``;
- ``exponential``: ``f = (exp(rate s) - 1) / (exp(rate) - 1)``, ``rate > 0`` (default 3):
  wear that accelerates as it progresses;
- ``step``: ``f = 0`` for ``s < at``, 1 from ``at`` (``0 < at <= 1``, default 0.5).

The quantity is the parameter value itself (``op = "set"``), a factor on the nominal value
(``"scale"``) or an offset added to it (``"add"``). pydantic validates the file structure.
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
import types
import typing
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, replace
from importlib.resources.abc import Traversable
from os import PathLike, fspath
from pathlib import Path
from typing import Annotated, Any, Final, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pumpfdi.errors import ConfigError
from pumpfdi.run import is_channel
from pumpfdi.tomlio import loads_toml, read_text_file
from pumpfdi.units import canonical_unit, si_unit, to_si, unit_of_name

Law = Literal["step", "linear", "ramp", "exponential"]
Op = Literal["set", "scale", "add"]
Direction = Literal["up", "down"]

_PATH_RE: Final = re.compile(r"^(?P<group>[a-z_]+)\.(?P<key>[a-z0-9_]+)(?:\[(?P<index>[^\]]+)\])?$")
_PLACEHOLDER: Final = re.compile(r"\{([a-z_]+)\}")
_CFG: Final = ConfigDict(extra="forbid", frozen=True)
_NAME: Final = r"^[a-z][a-z0-9_]*$"  # a scope value that is a name ("all", "a", ...)


# ------------------------------------------------------------------------------ drift laws


def drift_fraction(law: str, severity: float, *, rate: float = 3.0, at: float = 0.5) -> float:
    """Fraction of the full drift reached at ``severity`` (0 at severity 0, 1 at severity 1).

    Parameters
    ----------
    law : {"step", "linear", "ramp", "exponential"}
        Drift law.
    severity : float
        Fault severity in [0, 1]. [-]
    rate : float
        Growth rate of the exponential law (> 0). [-]
    at : float
        Severity at which the step law jumps, in (0, 1]. [-]

    Returns
    -------
    float
        ``f(severity)`` in [0, 1]. [-]

    Raises
    ------
    ConfigError
        Severity outside [0, 1] or an unknown law.

    Examples
    --------
    >>> drift_fraction("linear", 0.25), drift_fraction("step", 0.25), drift_fraction("step", 0.5)
    (0.25, 0.0, 1.0)
    >>> round(drift_fraction("exponential", 0.5, rate=3.0), 4)  # (e^1.5 - 1) / (e^3 - 1)
    0.1824
    """
    s = float(severity)
    if not 0.0 <= s <= 1.0:
        raise ConfigError(f"severity: {severity!r} is outside [0, 1]")
    if law in ("linear", "ramp"):
        return s
    if law == "exponential":
        return math.expm1(rate * s) / math.expm1(rate)
    if law == "step":
        return 1.0 if s >= at else 0.0
    raise ConfigError(f"law: unknown drift law {law!r} (known: step, linear, ramp, exponential)")


# ------------------------------------------------------------------------------ file schema


class _Drift(BaseModel):
    model_config = _CFG

    path: str | None = None
    channel: str | None = None
    op: Op = "set"
    law: Law = "linear"
    start: float | Literal["nominal"] | None = None
    end: float
    unit: str | None = None
    rate: Annotated[float, Field(gt=0.0, le=50.0)] = 3.0
    at: Annotated[float, Field(gt=0.0, le=1.0)] = 0.5
    nominal_from: str | None = None

    @model_validator(mode="after")
    def _check(self) -> _Drift:
        if (self.path is None) == (self.channel is None):
            raise ValueError("give exactly one of path (pump fault) or channel (sensor fault)")
        if self.start == "nominal" and self.op != "set":
            raise ValueError(f"start = 'nominal' only applies to op = 'set' (op is {self.op!r})")
        if self.op == "scale" and self.unit is not None:
            raise ValueError("op = 'scale' takes dimensionless factors: drop unit")
        if self.op == "scale" and (self.end <= 0.0 or (self._start_num() or 1.0) <= 0.0):
            raise ValueError("scale factors must be > 0")
        return self

    def _start_num(self) -> float | None:
        return self.start if isinstance(self.start, float) else None


class _FaultFile(BaseModel):
    model_config = _CFG

    id: Annotated[str, Field(pattern=r"^[a-z][a-z0-9_]*$")]
    kind: Literal["pump", "sensor"]
    description: Annotated[str, Field(min_length=10)]
    reference: Annotated[str, Field(min_length=3)]
    notes: str = ""
    severities: tuple[Annotated[float, Field(ge=0.0, le=1.0)], ...] = (0.0, 0.25, 0.5, 0.75, 1.0)
    scope: dict[str, Annotated[int, Field(ge=0)] | Annotated[str, Field(pattern=_NAME)]] = Field(
        default_factory=dict
    )
    drift: Annotated[tuple[_Drift, ...], Field(min_length=1)]
    symptoms: dict[str, Direction] = Field(default_factory=dict)


# ------------------------------------------------------------------------------ public objects


@dataclass(frozen=True)
class Drift:
    """One drifted quantity of a fault (see the module docstring for the fields).

    Attributes
    ----------
    target : str
        Parameter path template (``pump`` faults) or canonical channel (``sensor`` faults).
    op : {"set", "scale", "add"}
        How the drifted quantity acts on the nominal value.
    law : str
        Drift law name (:func:`drift_fraction`).
    start : float or None
        SI value at severity 0; ``None`` = nominal (set), 1 (scale) or 0 (add).
    end : float
        SI value at severity 1.
    rate, at : float
        Law parameters. [-]
    nominal_from : str or None
        Parameter whose value is the nominal one when the target is unset (an optional
        field left out of the set, e.g. a per-valve value defaulting to a common one).
    """

    target: str
    op: str
    law: str
    start: float | None
    end: float
    rate: float = 3.0
    at: float = 0.5
    nominal_from: str | None = None

    def quantity(self, severity: float, nominal: float) -> float:
        """The parameter (or channel offset/gain) value at ``severity``.

        Parameters
        ----------
        severity : float
            Fault severity in [0, 1]. [-]
        nominal : float
            Nominal value of the target (SI; unused for sensor offsets).

        Returns
        -------
        float
            ``set``: the new value; ``scale``: ``nominal * factor``; ``add``: ``nominal +
            offset`` (SI).
        """
        f = drift_fraction(self.law, severity, rate=self.rate, at=self.at)
        if self.op == "set":
            return _lerp(nominal if self.start is None else self.start, self.end, f)
        if self.op == "scale":
            return nominal * _lerp(1.0 if self.start is None else self.start, self.end, f)
        return nominal + _lerp(0.0 if self.start is None else self.start, self.end, f)


def _lerp(a: float, b: float, f: float) -> float:
    """``a + f (b - a)``: exactly ``a`` at 0 and ``b`` at 1, monotone in ``f``, never past b."""
    if f >= 1.0:
        return b
    value = a + f * (b - a)
    return min(max(value, min(a, b)), max(a, b))


@dataclass(frozen=True)
class FaultSpec:
    """A validated fault mode loaded from ``faults/<id>.toml``.

    Attributes
    ----------
    id : str
        Fault id (the file stem).
    kind : {"pump", "sensor"}
        Pump faults drift the ParameterSet; sensor faults alter a measured Run channel.
    description, reference, notes : str
        What the fault is, its source, and the reasoning behind assumed values.
    severities : tuple of float
        Default severity grid for sweeps. [-]
    scope : dict
        Placeholder values of the target paths (e.g. ``{"piston": 0}``).
    drifts : tuple of Drift
        The drifted quantities.
    symptoms : dict
        Indicator name -> ``"up"`` / ``"down"``: how it should move as severity grows.
    source : str
        File the spec came from (for messages).
    """

    id: str
    kind: str
    description: str
    reference: str
    severities: tuple[float, ...]
    scope: dict[str, int | str]
    drifts: tuple[Drift, ...]
    symptoms: dict[str, str] = field(default_factory=dict)
    source: str = "<memory>"
    notes: str = ""

    def targets(self) -> list[str]:
        """Target paths (or channels) with the scope filled in."""
        return [_fill(d.target, self.scope, self.source) for d in self.drifts]

    def with_scope(self, **scope: int | str) -> FaultSpec:
        """A copy with scope values replaced (e.g. ``with_scope(piston=3)``).

        Raises
        ------
        ConfigError
            A scope key the fault does not have, or a bad value.
        """
        for key, value in scope.items():
            if key not in self.scope:
                known = ", ".join(self.scope) or "none"
                raise ConfigError(f"{self.source}: scope.{key}: unknown (this fault has: {known})")
            ok_int = isinstance(value, int) and not isinstance(value, bool) and value >= 0
            if not (ok_int or (isinstance(value, str) and re.match(_NAME, value))):
                raise ConfigError(
                    f"{self.source}: scope.{key}: {value!r} must be an index >= 0 or a name "
                    f"such as 'all'"
                )
        out = replace(self, scope={**self.scope, **scope})
        if out.kind == "pump":
            for path in out.targets():
                _resolve(path, f"{self.source}: scope {scope}")
        return out

    def record(self, severity: float) -> dict[str, Any]:
        """What a Run's metadata stores about this fault at ``severity``."""
        return {"id": self.id, "kind": self.kind, "severity": float(severity), "scope": self.scope}

    def definition(self) -> dict[str, Any]:
        """The whole spec as plain JSON data (SI values; for manifests and content addresses).

        Examples
        --------
        >>> d = load_faults()["bearing_degradation"].definition()
        >>> d["drifts"][0]["target"], d["drifts"][0]["op"], d["drifts"][0]["end"]
        ('bearings.friction_multiplier', 'scale', 4.0)
        """
        return {
            "id": self.id,
            "kind": self.kind,
            "description": self.description,
            "reference": self.reference,
            "severities": list(self.severities),
            "scope": dict(self.scope),
            "targets": self.targets(),
            "drifts": [asdict(d) for d in self.drifts],
            "symptoms": dict(self.symptoms),
        }


def _fill(template: str, scope: Mapping[str, int | str], source: str) -> str:
    def sub(m: re.Match[str]) -> str:
        key = m.group(1)
        if key not in scope:
            raise ConfigError(f"{source}: drift path {template!r}: no scope.{key} for {{{key}}}")
        value = scope[key]
        return "*" if value == "all" else str(value)

    return _PLACEHOLDER.sub(sub, template)


# ------------------------------------------------------------------------------ schema checks


def _intervals(annotation: Any) -> list[Any]:
    """Interval constraints found anywhere in a field annotation (its Annotated metadata)."""
    from pumpfdi.params import Interval

    out: list[Any] = []
    for arg in typing.get_args(annotation):
        if isinstance(arg, Interval):
            out.append(arg)
        elif arg is not Ellipsis and not isinstance(arg, (str, int, float)):
            out.extend(_intervals(arg))
    return out


def _is_tuple(annotation: Any) -> bool:
    origin = typing.get_origin(annotation)
    if origin is tuple:
        return True
    if origin in (typing.Union, types.UnionType):
        return any(_is_tuple(a) for a in typing.get_args(annotation))
    return False


def _resolve(path: str, at: str) -> Any:
    """Validate a parameter path (placeholders filled) against the schema; its field info."""
    from pumpfdi.params import GROUPS, RENAMED, ParameterSet

    m = _PATH_RE.match(path)
    if m is None:
        raise ConfigError(f"{at}: {path!r} is not group.key or group.key[i]")
    group, key, index = m["group"], m["key"], m["index"]
    if group not in GROUPS:
        near = difflib.get_close_matches(group, GROUPS, n=1)
        hint = f"; did you mean {near[0]}?" if near else ""
        raise ConfigError(f"{at}: unknown parameter group {group!r}{hint}")
    if f"{group}.{key}" in RENAMED:
        raise ConfigError(f"{at}: {group}.{key} was renamed, use {RENAMED[f'{group}.{key}']}")
    model = ParameterSet.model_fields[group].annotation
    fields = model.model_fields  # type: ignore[union-attr]
    if key not in fields:
        near = difflib.get_close_matches(key, list(fields), n=1)
        hint = f"; did you mean {group}.{near[0]}?" if near else ""
        raise ConfigError(f"{at}: {group} has no parameter {key!r}{hint}")
    info = fields[key]
    if index is not None:
        if not _is_tuple(info.annotation):
            raise ConfigError(f"{at}: {group}.{key} is not a per-piston array, drop [{index}]")
        if not (index == "*" or index.isdigit()):
            raise ConfigError(f"{at}: index [{index}] must be a number, * or {{piston}}")
    elif _is_tuple(info.annotation):
        raise ConfigError(f"{at}: {group}.{key} is per piston: add [i], [*] or [{{piston}}]")
    base = typing.get_args(info.annotation) or (info.annotation,)
    if not (set(base) & {float, int} or _intervals(info.annotation)):
        raise ConfigError(f"{at}: {group}.{key} is not numeric, a fault cannot drift it")
    return info


def _check_path(path: str, drift: _Drift, where_: str) -> None:
    """Validate a drift's target path, unit, absolute values and ``nominal_from``."""
    info = _resolve(path, f"{where_}.path")
    m = _PATH_RE.match(path)
    assert m is not None  # checked by _resolve
    group, key = m["group"], m["key"]
    _check_unit(key, drift, where_)
    if drift.op == "set":
        for bound in _intervals(info.annotation):
            for name in ("start", "end"):
                value = getattr(drift, name)
                if isinstance(value, float):
                    si = float(to_si(value, drift.unit)) if drift.unit else value
                    if not bound.contains(si):
                        raise ConfigError(
                            f"{where_}.{name}: {value:g} is outside the bounds "
                            f"{bound.format(drift.unit)} of {group}.{key}"
                        )
    if drift.nominal_from is not None:
        at = f"{where_}.nominal_from"
        _resolve(drift.nominal_from, at)
        other = drift.nominal_from.partition("[")[0].split(".")[-1]
        if unit_of_name(other) != unit_of_name(key):
            raise ConfigError(f"{at}: {drift.nominal_from} is not in the unit of {key}")


def _check_unit(name: str, drift: _Drift, where_: str) -> None:
    if drift.unit is None:
        return
    want = unit_of_name(name)
    have = si_unit(drift.unit)
    if want != have:
        raise ConfigError(
            f"{where_}.unit: {drift.unit!r} is a unit of {have}, {name} is in {want or '[-]'}"
        )


# ------------------------------------------------------------------------------ loading


def _validation_line(exc: ValidationError, source: str) -> ConfigError:
    errors = exc.errors()
    # drop follow-on errors of a parent (e.g. "drift: too short" after its item failed)
    locs = [tuple(e["loc"]) for e in errors]
    errors = [
        e
        for e, loc in zip(errors, locs, strict=True)
        if not any(len(o) > len(loc) and o[: len(loc)] == loc for o in locs)
    ] or errors
    err = errors[0]
    loc = ".".join(f"[{p}]" if isinstance(p, int) else str(p) for p in err["loc"])
    loc = loc.replace(".[", "[")
    kind = err["type"]
    if kind == "extra_forbidden":
        message = "unknown key"
    elif kind == "missing":
        message = "missing (required)"
    else:
        message = str(err["msg"]).removeprefix("Value error, ")
    more = f" (+{len(errors) - 1} more)" if len(errors) > 1 else ""
    return ConfigError(f"{source}: {loc or '(file)'}: {message}{more}")


def parse_fault(raw: Mapping[str, Any], source: str) -> FaultSpec:
    """Validate a fault table (as read from TOML) into a :class:`FaultSpec`.

    Parameters
    ----------
    raw : mapping
        The file's top-level table.
    source : str
        Name used in error messages.

    Returns
    -------
    FaultSpec
        The validated spec.

    Raises
    ------
    ConfigError
        One line naming ``source`` and the key.
    """
    try:
        model = _FaultFile.model_validate(dict(raw))
    except ValidationError as exc:
        raise _validation_line(exc, source) from None
    drifts = []
    for i, d in enumerate(model.drift):
        where_ = f"{source}: drift[{i}]"
        if d.unit is not None:
            try:
                canonical_unit(d.unit)
            except ConfigError as exc:
                raise ConfigError(f"{where_}.unit: {exc}") from None
        if model.kind == "pump":
            if d.path is None:
                raise ConfigError(f"{where_}: a pump fault drifts a parameter: give path")
            for key in _PLACEHOLDER.findall(d.path):
                if key not in model.scope:
                    raise ConfigError(f"{where_}.path: {{{key}}} needs scope.{key}")
            _check_path(_fill(d.path, model.scope, source), d, where_)
            target = d.path
        else:
            if d.channel is None:
                raise ConfigError(f"{where_}: a sensor fault alters a channel: give channel")
            if d.nominal_from is not None:
                raise ConfigError(f"{where_}.nominal_from: only for pump faults")
            if not is_channel(d.channel) or d.channel == "time_s":
                raise ConfigError(f"{where_}.channel: {d.channel!r} is not a measured channel")
            if d.op == "set":
                raise ConfigError(f"{where_}.op: a sensor fault is an offset (add) or gain (scale)")
            _check_unit(d.channel, d, where_)
            target = d.channel
        start = None if d.start in (None, "nominal") else _si(float(d.start), d.unit)
        drifts.append(
            Drift(
                target,
                d.op,
                "linear" if d.law == "ramp" else d.law,
                start,
                _si(d.end, d.unit),
                d.rate,
                d.at,
                d.nominal_from,
            )
        )
    return FaultSpec(
        id=model.id,
        kind=model.kind,
        description=model.description,
        reference=model.reference,
        severities=tuple(model.severities),
        scope=dict(model.scope),
        drifts=tuple(drifts),
        symptoms=dict(model.symptoms),
        source=source,
        notes=model.notes,
    )


def _si(value: float, unit: str | None) -> float:
    return float(to_si(value, unit)) if unit else float(value)


def load_fault(path: str | PathLike[str] | Traversable) -> FaultSpec:
    """Load and validate one fault file.

    Parameters
    ----------
    path : path or Traversable
        ``faults/<id>.toml``.

    Returns
    -------
    FaultSpec
        The validated spec.

    Raises
    ------
    ConfigError
        Unreadable file, TOML syntax, unknown key, bad target path, law parameter or severity
        out of range, or an id that differs from the file stem: one line naming file and key.

    Examples
    --------
    >>> from pumpfdi.resources import faults_dir
    >>> spec = load_fault(faults_dir() / "piston_bore_wear.toml")
    >>> spec.targets(), round(spec.drifts[0].end * 1e6, 9)  # SI inside: 60 um
    (['leakage.piston_clearance_m[0]'], 60.0)
    """
    file: Traversable = path if isinstance(path, Traversable) else Path(fspath(path))
    source = str(path)
    try:
        text = read_text_file(file) if isinstance(file, Path) else file.read_text("utf-8")
        raw = loads_toml(text, source)
    except FileNotFoundError:
        raise ConfigError(f"{source}: file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{source}: cannot read ({exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: TOML syntax: {exc}") from None
    spec = parse_fault(raw, source)
    stem = file.name.removesuffix(".toml")
    if spec.id != stem:
        raise ConfigError(f"{source}: id: {spec.id!r} must equal the file name {stem!r}")
    return spec


def load_faults(folder: str | PathLike[str] | None = None) -> dict[str, FaultSpec]:
    """Every fault of a folder (default: the shipped ``faults/``), by id.

    Parameters
    ----------
    folder : path or None
        Folder of ``*.toml`` fault files; ``None`` = :func:`pumpfdi.resources.faults_dir`.

    Returns
    -------
    dict
        Fault id -> FaultSpec, sorted by id.

    Examples
    --------
    >>> "pressure_sensor_bias" in load_faults()
    True
    """
    from pumpfdi.resources import faults_dir

    root = faults_dir(folder)
    files = sorted((f for f in root.iterdir() if f.name.endswith(".toml")), key=lambda f: f.name)
    if not files:
        raise ConfigError(f"{root}: no *.toml fault files")
    specs = [load_fault(f) for f in files]
    return {s.id: s for s in sorted(specs, key=lambda s: s.id)}
