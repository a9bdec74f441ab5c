"""A calibration problem declared as data: free parameters, targets, weights, solver settings.

A problem is a TOML file (the shipped example: ``pumpfdi/calibration/data/
eha-mbd7-acceptance.toml``, found by its id ``eha-mbd7-acceptance``)::

    [problem]
    id = "my-pump-acceptance"
    description = "..."

    [[parameters]]                      # one table per free parameter
    path = "leakage.plate_film_um"      # a parameter-set path; edge units as in pump files
    lower = 8.0                         # bounds (and start) in the path's unit
    upper = 20.0
    # start = 12.0                      # default: the pump's value
    # scale = "log"                     # fit log(value) (positive bounds), default "linear"

    [targets.steady]                    # steady-state map: which quantities, how uncertain
    min_points = 6
    [targets.steady.drain_flow]
    sigma_rel = 0.01
    sigma_l_min = 0.005
    [targets.decay]                     # 003 Fig. 6 pressure decay after unloading
    orifice_area_mm2 = 1.5
    [targets.reversal]                  # low-speed reversal: friction torque through zero

    [solver]                            # scipy.optimize.least_squares settings
    loss = "soft_l1"

A path without ``[i]`` on a per-piston array (``leakage.piston_clearance_um``) frees one
common value for every piston; ``leakage.piston_clearance_um[3]`` frees one piston's. Every
mistake is one :class:`~pumpfdi.errors.ConfigError` line ``file: key: reason``.

The schema is pydantic v2 (``extra="forbid"``, frozen); edge-unit fields (``_rpm``, ``_bar``,
``_mm2``, ``_l_min``) are converted to SI by the properties of each table.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass
from importlib.resources import files
from os import PathLike, fspath
from pathlib import Path
from typing import Annotated, Any, Final, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pumpfdi.errors import ConfigError, where
from pumpfdi.params import GROUPS, ParameterSet, field_bounds, split_edge
from pumpfdi.units import to_si

_CFG: Final = ConfigDict(extra="forbid", frozen=True)
_PATH: Final = re.compile(r"^(?P<group>[a-z_]+)\.(?P<key>[a-z0-9_]+)(?:\[(?P<index>\d+)\])?$")

Positive = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]

#: Steady-map quantities and the unit their absolute uncertainty is written in.
STEADY_QUANTITIES: Final[dict[str, str]] = {
    "delivered_flow": "sigma_l_min",
    "drain_flow": "sigma_l_min",
    "shaft_torque": "sigma_n_m",
    "volumetric_efficiency": "sigma",
    "mechanical_efficiency": "sigma",
}


class ProblemMeta(BaseModel):
    """``[problem]``: identity of the problem."""

    model_config = _CFG

    id: Annotated[str, Field(pattern=r"^[a-z0-9][a-z0-9.-]*$")]
    description: str = ""
    pump: str | None = Field(default=None, description="Default pump (id or file).")


class ParameterSpec(BaseModel):
    """One ``[[parameters]]`` entry: a free parameter by its parameter-set path."""

    model_config = _CFG

    path: str
    lower: Finite
    upper: Finite
    start: Finite | None = None
    scale: Literal["linear", "log"] = "linear"

    @model_validator(mode="after")
    def _check(self) -> ParameterSpec:
        if not self.lower < self.upper:
            raise ValueError(f"lower {self.lower:g} must be < upper {self.upper:g}")
        if self.scale == "log" and not self.lower > 0.0:
            raise ValueError("scale = 'log' needs lower > 0")
        if self.start is not None and not self.lower <= self.start <= self.upper:
            raise ValueError(f"start {self.start:g} is outside [{self.lower:g}, {self.upper:g}]")
        return self


class SteadyDetect(BaseModel):
    """``[targets.steady.detect]``: how steady segments are found in a log."""

    model_config = _CFG

    block_s: Positive = 0.005
    min_duration_s: Positive = 0.03
    settle_s: NonNegative = 0.01
    min_speed_rpm: NonNegative = 1000.0
    speed_tolerance_rpm: Positive = 30.0
    pressure_tolerance_bar: Positive = 3.0
    temp_tolerance_k: Positive = 1.0

    @property
    def min_speed_rad_s(self) -> float:
        """Slowest speed of a steady point. [rad/s]"""
        return float(to_si(self.min_speed_rpm, "rpm"))

    @property
    def tolerances(self) -> dict[str, float]:
        """Largest range of each channel's block means inside a segment (SI)."""
        return {
            "shaft_speed_rad_s": float(to_si(self.speed_tolerance_rpm, "rpm")),
            "p_a_pa": float(to_si(self.pressure_tolerance_bar, "bar")),
            "p_b_pa": float(to_si(self.pressure_tolerance_bar, "bar")),
            "temp_fluid_k": self.temp_tolerance_k,
        }


class Quantity(BaseModel):
    """One steady-map quantity: weight and measurement uncertainty.

    The uncertainty of a point's measured mean is
    ``sqrt(sigma_stat^2 + sigma_abs^2 + (sigma_rel * |value|)^2)``, ``sigma_stat`` from the
    data (batch means), ``sigma_abs`` from ``sigma_l_min`` / ``sigma_n_m`` / ``sigma``.
    """

    model_config = _CFG

    weight: Positive = 1.0
    sigma_rel: NonNegative = 0.002
    sigma_l_min: NonNegative | None = None
    sigma_n_m: NonNegative | None = None
    sigma: NonNegative | None = None

    def sigma_abs(self, name: str) -> float:
        """Absolute uncertainty floor of quantity ``name`` in SI (0 when not given). [SI]"""
        field = STEADY_QUANTITIES[name]
        value = getattr(self, field)
        if value is None:
            return 0.0
        return float(to_si(value, "L/min")) if field == "sigma_l_min" else float(value)


class Steady(BaseModel):
    """``[targets.steady]``: the steady-state map."""

    model_config = _CFG

    min_points: Annotated[int, Field(ge=1)] = 6
    detect: SteadyDetect = SteadyDetect()
    settle_revs: Annotated[float, Field(ge=0.25, le=20.0)] = 0.5
    average_revs: Annotated[int, Field(ge=1, le=20)] = 1
    delivered_flow: Quantity | None = None
    drain_flow: Quantity | None = None
    shaft_torque: Quantity | None = None
    volumetric_efficiency: Quantity | None = None
    mechanical_efficiency: Quantity | None = None

    @model_validator(mode="after")
    def _check(self) -> Steady:
        if not self.quantities:
            raise ValueError(
                "no quantity: add at least one of "
                + ", ".join(f"[targets.steady.{q}]" for q in STEADY_QUANTITIES)
            )
        for name, q in self.quantities.items():
            allowed = STEADY_QUANTITIES[name]
            for field in ("sigma_l_min", "sigma_n_m", "sigma"):
                if field != allowed and getattr(q, field) is not None:
                    raise ValueError(f"{name}.{field}: not a unit of {name}, use {allowed}")
        return self

    @property
    def quantities(self) -> dict[str, Quantity]:
        """The quantities given, by name (in the order of :data:`STEADY_QUANTITIES`)."""
        out = {}
        for name in STEADY_QUANTITIES:
            q = getattr(self, name)
            if q is not None:
                out[name] = q
        return out


class Decay(BaseModel):
    """``[targets.decay]``: pressure decay after unloading (003 sec. 3.1, Fig. 6)."""

    model_config = _CFG

    weight: Positive = 1.0
    orifice_area_mm2: Annotated[float, Field(ge=0.0, allow_inf_nan=False)] = 1.5
    moving_speed_rpm: Positive = 1000.0
    still_speed_rpm: Positive = 20.0
    max_drop_s: Positive = 0.05
    lead_s: Positive = 0.04
    compare_s: Positive = 0.06
    block_s: Positive = 0.002
    knot_s: Positive = 0.0005
    sigma_bar: NonNegative = 0.2
    sigma_rel: NonNegative = 0.002
    min_count: Annotated[int, Field(ge=1)] = 1
    max_count: Annotated[int, Field(ge=1)] = 3

    @property
    def orifice_area_m2(self) -> float:
        """Load orifice area of the test. [m2]"""
        return float(to_si(self.orifice_area_mm2, "mm2"))


class Reversal(BaseModel):
    """``[targets.reversal]``: low-speed reversal through zero (friction torque)."""

    model_config = _CFG

    weight: Positive = 1.0
    max_speed_rpm: Positive = 600.0
    min_speed_rpm: Positive = 50.0
    half_window_s: Positive = 0.2
    block_s: Positive = 0.01
    knot_s: Positive = 0.001
    sigma_n_m: NonNegative = 0.005
    sigma_rel: NonNegative = 0.002
    min_count: Annotated[int, Field(ge=1)] = 1
    max_count: Annotated[int, Field(ge=1)] = 2


class Targets(BaseModel):
    """``[targets]``: at least one of steady, decay, reversal."""

    model_config = _CFG

    steady: Steady | None = None
    decay: Decay | None = None
    reversal: Reversal | None = None

    @model_validator(mode="after")
    def _check(self) -> Targets:
        if self.steady is None and self.decay is None and self.reversal is None:
            raise ValueError(
                "no target: add [targets.steady], [targets.decay] or [targets.reversal]"
            )
        return self


class SolverSpec(BaseModel):
    """``[solver]``: ``scipy.optimize.least_squares`` and simulation settings."""

    model_config = _CFG

    loss: Literal["linear", "soft_l1", "huber", "cauchy", "arctan"] = "soft_l1"
    f_scale: Positive = 3.0
    max_nfev: Annotated[int, Field(ge=1, le=1000)] = 30
    xtol: Positive = 1e-3
    ftol: Positive = 1e-4
    gtol: Positive = 1e-8
    fd_step: Annotated[float, Field(gt=0.0, le=0.1)] = 0.005
    steady_rtol: Annotated[float, Field(gt=0.0, le=1e-3)] = 1e-5
    transient_rtol: Annotated[float, Field(gt=0.0, le=1e-3)] = 1e-5


class Identifiability(BaseModel):
    """``[identifiability]``: when a parameter counts as determined by the data."""

    model_config = _CFG

    max_interval_fraction: Annotated[float, Field(gt=0.0, le=10.0)] = 0.25
    confidence: Annotated[float, Field(gt=0.5, lt=1.0)] = 0.95


class Problem(BaseModel):
    """A validated calibration problem (load it with :func:`load_problem`)."""

    model_config = _CFG

    problem: ProblemMeta
    parameters: Annotated[tuple[ParameterSpec, ...], Field(min_length=1)]
    targets: Targets
    solver: SolverSpec = SolverSpec()
    identifiability: Identifiability = Identifiability()

    @property
    def id(self) -> str:
        """Problem id."""
        return self.problem.id

    def digest(self) -> str:
        """SHA-256 of the problem's content (keys the persisted evaluations)."""
        text = json.dumps(self.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()


# ------------------------------------------------------------------------------ loading


def builtin_problems() -> dict[str, str]:
    """Shipped example problems: id -> file name.

    Examples
    --------
    >>> "eha-mbd7-acceptance" in builtin_problems()
    True
    """
    out: dict[str, str] = {}
    for entry in (files("pumpfdi.calibration") / "data").iterdir():
        if entry.name.endswith(".toml"):
            data = tomllib.loads(entry.read_text(encoding="utf-8"))
            out[str(data.get("problem", {}).get("id", entry.name))] = entry.name
    return dict(sorted(out.items()))


def _validation_line(exc: ValidationError, source: str) -> ConfigError:
    errors = exc.errors()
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


def parse_problem(text: str, source: str) -> Problem:
    """Parse and validate problem TOML text.

    Parameters
    ----------
    text : str
        TOML content.
    source : str
        File name used in messages.

    Returns
    -------
    Problem
        The validated problem.

    Raises
    ------
    ConfigError
        Invalid TOML or content (one line naming the file and key).
    """
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{where(source)}: not valid TOML ({exc})") from None
    try:
        return Problem.model_validate(raw)
    except ValidationError as exc:
        raise _validation_line(exc, source) from None


def load_problem(name: str | PathLike[str]) -> tuple[Problem, str]:
    """A shipped problem by id, or a user's problem file.

    Parameters
    ----------
    name : str or path
        Id (``eha-mbd7-acceptance``) or a ``.toml`` path.

    Returns
    -------
    tuple of (Problem, str)
        The problem and its source name (for messages and provenance).

    Examples
    --------
    >>> problem, source = load_problem("eha-mbd7-acceptance")
    >>> problem.targets.decay is not None, source
    (True, 'eha-mbd7-acceptance.toml')
    """
    text = fspath(name)
    shipped = builtin_problems()
    if text in shipped:
        entry = files("pumpfdi.calibration") / "data" / shipped[text]
        return parse_problem(entry.read_text(encoding="utf-8"), shipped[text]), shipped[text]
    path = Path(text)
    if not path.is_file():
        known = ", ".join(shipped)
        raise ConfigError(f"--problem {text}: no such file or shipped problem (shipped: {known})")
    try:
        content = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{where(path)}: cannot read ({exc})") from None
    return parse_problem(content, str(path)), str(path)


# ------------------------------------------------------------------------------ parameters


@dataclass(frozen=True)
class FreeParameter:
    """A free parameter resolved against a parameter set (SI).

    Attributes
    ----------
    label : str
        The path as written in the problem (``leakage.plate_film_um``).
    si_path : str
        Dotted SI path of the field (``leakage.plate_film_m``).
    index : int or None
        Item of a per-piston array, ``None`` for a scalar or a common array value.
    n_items : int
        Items of the array field (0 for a scalar). [-]
    unit : str or None
        Edge unit of the label (``um``), ``None`` when SI.
    lower, upper, start : float
        Bounds and start value in SI. [SI]
    scale : str
        ``linear`` or ``log``.
    """

    label: str
    si_path: str
    index: int | None
    n_items: int
    unit: str | None
    lower: float
    upper: float
    start: float
    scale: str

    @property
    def name(self) -> str:
        """SI name with index (``leakage.piston_clearance_m[3]``)."""
        return self.si_path + (f"[{self.index}]" if self.index is not None else "")

    def to_internal(self, value: float) -> float:
        """Value [SI] -> the solver's coordinate (value / start, or its log). [-]"""
        ref = self._ref()
        if self.scale == "log":
            return math.log(value / ref)
        return value / ref

    def from_internal(self, x: float) -> float:
        """The solver's coordinate -> value. [SI]"""
        ref = self._ref()
        return ref * math.exp(x) if self.scale == "log" else ref * x

    def _ref(self) -> float:
        if self.start != 0.0:
            return abs(self.start)
        return self.upper - self.lower

    def display(self, value: float) -> float:
        """SI value in the label's unit. [label unit]"""
        from pumpfdi.units import from_si

        return float(from_si(value, self.unit)) if self.unit else value

    def assignment(self, value: float, pump: ParameterSet) -> tuple[str, Any]:
        """The ``with_overrides`` entry that sets this parameter to ``value`` [SI]."""
        if self.index is not None:
            return f"{self.name}", value
        if self.n_items:
            return self.si_path, tuple(value for _ in range(self.n_items))
        return self.si_path, value


def _numeric_fields(pump: ParameterSet, group: str) -> dict[str, Any]:
    return dict(getattr(pump, group).model_dump())


def resolve_parameters(problem: Problem, pump: ParameterSet, source: str) -> list[FreeParameter]:
    """Check the problem's parameter paths against a set and convert bounds to SI.

    Parameters
    ----------
    problem : Problem
        The problem.
    pump : ParameterSet
        The set being calibrated.
    source : str
        Problem file name, for messages.

    Returns
    -------
    list of FreeParameter
        One per ``[[parameters]]`` entry, in order.

    Raises
    ------
    ConfigError
        Unknown group/key, a non-numeric field, an index out of range, bounds outside the
        schema's interval or breaking a cross-field rule, a parameter given twice.

    Examples
    --------
    >>> import pumpfdi
    >>> problem, src = load_problem("eha-mbd7-acceptance")
    >>> free = resolve_parameters(problem, pumpfdi.load_pump("eha-mbd7"), src)
    >>> free[0].label, round(free[0].start * 1e6, 3)
    ('leakage.plate_film_um', 12.0)
    """
    out: list[FreeParameter] = []
    seen: dict[str, str] = {}
    for i, spec in enumerate(problem.parameters):
        key = f"parameters[{i}].path"
        m = _PATH.match(spec.path)
        if m is None:
            raise ConfigError(
                f"{where(source, key)}: {spec.path!r} is not group.key or group.key[i] "
                "(e.g. leakage.plate_film_um)"
            )
        group, file_key, index = m["group"], m["key"], m["index"]
        if group not in GROUPS:
            raise ConfigError(
                f"{where(source, key)}: unknown group {group!r} (valid: {', '.join(GROUPS)})"
            )
        si_key, unit = split_edge(file_key)
        fields = _numeric_fields(pump, group)
        if si_key not in fields:
            near = difflib.get_close_matches(si_key, list(fields), n=1)
            hint = f"; did you mean {group}.{near[0]}?" if near else ""
            raise ConfigError(f"{where(source, key)}: {group} has no key {si_key}{hint}")
        current = fields[si_key]
        is_array = isinstance(current, tuple)
        items = current if is_array else (current,)
        if current is None or not all(
            isinstance(v, float) and not isinstance(v, bool) for v in items
        ):
            raise ConfigError(f"{where(source, key)}: {group}.{si_key} is not a real number")
        if index is not None and not is_array:
            raise ConfigError(f"{where(source, key)}: {group}.{si_key} is not an array")
        if index is not None and int(index) >= len(current):
            raise ConfigError(
                f"{where(source, key)}: index {index} out of range 0..{len(current) - 1}"
            )
        si_path = f"{group}.{si_key}"
        name = si_path + (f"[{index}]" if index is not None else "")
        for other, label in seen.items():
            same_field = other.split("[")[0] == si_path and ("[" not in other or index is None)
            if other == name or same_field:
                raise ConfigError(f"{where(source, key)}: {spec.path} is already free as {label}")
        seen[name] = spec.path

        lower, upper = _si(spec.lower, unit), _si(spec.upper, unit)
        if index is not None:
            start_now = float(current[int(index)])
        elif is_array:
            start_now = float(sum(current) / len(current))
        else:
            start_now = float(current)
        start = _si(spec.start, unit) if spec.start is not None else start_now
        if not lower <= start <= upper:
            raise ConfigError(
                f"{where(source, f'parameters[{i}]')}: the pump's value {spec.path} = "
                f"{_show(start, unit)} is outside [lower, upper]; give start or widen the bounds"
            )
        interval = field_bounds(si_path)
        for bound, value in (("lower", lower), ("upper", upper)):
            if interval is not None and not interval.contains(value):
                raise ConfigError(
                    f"{where(source, f'parameters[{i}].{bound}')}: {_show(value, unit)} is "
                    f"outside the schema's range {interval.format(unit)}"
                )
        free = FreeParameter(
            label=spec.path,
            si_path=si_path,
            index=None if index is None else int(index),
            n_items=len(current) if is_array else 0,
            unit=unit,
            lower=lower,
            upper=upper,
            start=start,
            scale=spec.scale,
        )
        for bound, value in (("lower", lower), ("upper", upper)):
            try:
                pump.with_overrides(dict([free.assignment(value, pump)]))
            except ConfigError as exc:
                reason = str(exc).removeprefix("override: ")
                raise ConfigError(
                    f"{where(source, f'parameters[{i}].{bound}')}: {_show(value, unit)} breaks "
                    f"a rule of the parameter set ({reason})"
                ) from None
        out.append(free)
    return out


def _si(value: float, unit: str | None) -> float:
    return float(to_si(value, unit)) if unit else float(value)


def _show(value: float, unit: str | None) -> str:
    from pumpfdi.units import from_si

    return f"{float(from_si(value, unit)):.6g} {unit}" if unit else f"{value:.6g}"
