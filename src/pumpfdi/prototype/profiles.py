"""Test profiles as data: the operating conditions a simulation follows over time.

A profile is a TOML file (shipped ones in ``pumpfdi/prototype/profiles/*.toml``, found by id
through :mod:`importlib.resources`; a user's file works the same way)::

    [profile]
    id = "fig6-unloading"
    description = "..."
    reference = "003 Fig. 6"
    load = "orifice"            # default load: ports | orifice | actuator
    drive = "speed"             # speed (imposed) | torque (motor torque, shaft inertia)
    duration_s = 2.0

    [operating_point]           # constants, overridable by simulate()/CLI options
    temp_degc = 40.0
    charge_bar = 50.0
    orifice_area_mm2 = 1.5

    [knots]                     # piecewise-linear time histories (all arrays equally long)
    time_s = [0.0, 0.15, 0.35]
    speed_rpm = [0.0, 8000.0, 8000.0]

Column keys take an SI suffix or an edge unit (``_rpm``, ``_bar``, ``_degc``, ``_mm2``, ...,
converted through :mod:`pumpfdi.units`). Columns: ``speed`` [rad/s], ``torque`` [N m],
``p_a``/``p_b`` [Pa] (ideal sources of the ``ports`` load), ``temp`` [K], ``orifice_area``
[m2], ``load_force`` [N] (actuator); ``charge`` [Pa] is a constant (initial accumulator
state). A column given in ``[knots]`` follows its knots; otherwise the operating-point value
holds for the whole run. Every mistake raises one :class:`~pumpfdi.errors.ConfigError` line
naming the file and the key.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from importlib.resources import files
from pathlib import Path
from typing import Any, Final

import numpy as np

from pumpfdi.errors import ConfigError, where
from pumpfdi.params.keys import split_edge
from pumpfdi.prototype import layout as L
from pumpfdi.tomlio import loads_toml, read_text_file
from pumpfdi.units import to_si

LOADS: Final = ("ports", "orifice", "actuator")
DRIVES: Final = ("speed", "torque")
#: Operating-point quantities (SI name) and their built-in defaults (``None``: from the pump).
OPERATING_DEFAULTS: Final[dict[str, float | None]] = {
    "speed_rad_s": 10366.0 * math.pi / 30.0,  # 003 Fig. 7 speed
    "torque_n_m": 0.0,
    "p_a_pa": 153e5,  # 003 Fig. 7: 103 bar differential above the 50 bar charge
    "p_b_pa": 50e5,
    "temp_k": 313.15,  # 003 Fig. 5: 40 degC
    "orifice_area_m2": 1.5e-6,  # 003 Fig. 6 load orifice
    "load_force_n": 0.0,
    "charge_pa": None,  # circuit.charge_pressure_pa of the pump
}
_COLUMN_OF: Final = {
    "speed_rad_s": L.C_SPEED,
    "torque_n_m": L.C_TORQUE,
    "p_a_pa": L.C_PA,
    "p_b_pa": L.C_PB,
    "temp_k": L.C_TEMP,
    "orifice_area_m2": L.C_ORIF,
    "load_force_n": L.C_FORCE,
}
_PROFILE_KEYS: Final = {"id", "description", "reference", "load", "drive", "duration_s"}


@dataclass(frozen=True)
class Profile:
    """A validated test profile (SI).

    Attributes
    ----------
    id : str
        Profile id.
    description : str
        What the profile exercises.
    load : str
        Default load (``ports``, ``orifice``, ``actuator``).
    drive : str
        ``speed`` or ``torque``.
    duration_s : float
        Default duration. [s]
    operating_point : dict
        SI name -> constant value.
    knots : dict
        SI name -> values at ``time_s``; includes ``time_s``.
    source : str
        Built-in file name or user path.
    reference : str
        Source of the profile, e.g. ``"003 Fig. 6"``.
    """

    id: str
    description: str
    load: str
    drive: str
    duration_s: float
    operating_point: dict[str, float] = field(default_factory=dict)
    knots: dict[str, np.ndarray] = field(default_factory=dict)
    source: str = "<python>"
    reference: str = ""

    def with_operating_point(self, **values: float | None) -> Profile:
        """A copy with operating-point constants replaced (``None`` values are ignored).

        A quantity given here also replaces its knots, so a CLI option always wins.
        """
        op = dict(self.operating_point)
        knots = dict(self.knots)
        for key, value in values.items():
            if value is None:
                continue
            if key not in OPERATING_DEFAULTS:
                raise ConfigError(f"profile {self.id}: unknown operating-point quantity {key!r}")
            check_operating_value(key, float(value))  # the checks a profile file gets
            op[key] = float(value)
            knots.pop(key, None)
        if set(knots) == {"time_s"}:
            knots = {}
        return replace(self, operating_point=op, knots=knots)

    def value(self, name: str, default: float) -> float:
        """Operating-point constant ``name`` (SI), or ``default``."""
        v = self.operating_point.get(name)
        return default if v is None else float(v)

    def table(self, charge_pa: float) -> tuple[np.ndarray, np.ndarray]:
        """Knot times and the SI table of ``layout.PROFILE_COLUMNS`` for the integrator.

        Parameters
        ----------
        charge_pa : float
            Charge pressure: default of ``p_a_pa``/``p_b_pa`` when not given. [Pa]

        Returns
        -------
        tuple of ndarray
            ``(time_s, table)``, the table of shape ``(knots, columns)``. [s], [SI]
        """
        t = self.knots.get("time_s", np.array([0.0]))
        tab = np.empty((t.size, len(L.PROFILE_COLUMNS)))
        for name, col in _COLUMN_OF.items():
            if name in self.knots:
                tab[:, col] = self.knots[name]
            else:
                default = OPERATING_DEFAULTS[name]
                tab[:, col] = self.value(name, charge_pa if default is None else default)
        return np.ascontiguousarray(t, dtype=np.float64), np.ascontiguousarray(tab)

    def describe(self) -> dict[str, Any]:
        """JSON-able description for Run metadata."""
        return {
            "id": self.id,
            "source": self.source,
            "reference": self.reference,
            "load": self.load,
            "drive": self.drive,
            "duration_s": self.duration_s,
            "operating_point": dict(self.operating_point),
            "knots": {k: v.tolist() for k, v in self.knots.items()},
        }


def _profile_dir() -> Any:
    return files("pumpfdi.prototype") / "profiles"


def builtin_profiles() -> dict[str, str]:
    """Shipped profile ids -> file names.

    Returns
    -------
    dict
        Sorted by id.

    Examples
    --------
    >>> sorted(builtin_profiles())[:3]
    ['constant', 'fig6-unloading', 'preflight']
    """
    out = {}
    for entry in _profile_dir().iterdir():
        if entry.name.endswith(".toml"):
            data = loads_toml(entry.read_text(encoding="utf-8"), entry.name)
            out[str(data.get("profile", {}).get("id", entry.name))] = entry.name
    return dict(sorted(out.items()))


def load_profile(name: str | Path | Profile) -> Profile:
    """A shipped profile by id, or a user's profile file.

    Parameters
    ----------
    name : str or Path or Profile
        Profile id (``constant``, ``fig6-unloading``, ``preflight``, ...), a path to a TOML
        file, or a Profile (returned as is).

    Returns
    -------
    Profile
        Validated profile.

    Raises
    ------
    ConfigError
        Unknown id, unreadable file or invalid content (one line, naming file and key).

    Examples
    --------
    >>> p = load_profile("fig6-unloading")
    >>> p.load, round(p.operating_point["orifice_area_m2"] * 1e6, 3)
    ('orifice', 1.5)
    """
    if isinstance(name, Profile):
        return name
    text = str(name)
    shipped = builtin_profiles()
    if text in shipped:
        entry = _profile_dir() / shipped[text]
        return parse_profile(entry.read_text(encoding="utf-8"), shipped[text])
    path = Path(text)
    if path.suffix.lower() != ".toml" and not path.exists():
        known = ", ".join(shipped)
        raise ConfigError(f"profile {text!r}: no such built-in profile (known: {known}) or file")
    try:
        content = read_text_file(path, where(path))  # bounded, never blocks on a FIFO
    except OSError as exc:
        raise ConfigError(f"{where(path)}: cannot read profile ({exc.strerror or exc})") from exc
    return parse_profile(content, str(path))


def parse_profile(text: str, source: str) -> Profile:
    """Parse and validate profile TOML text (see the module docstring for the format).

    Parameters
    ----------
    text : str
        TOML content.
    source : str
        File name used in error messages.

    Returns
    -------
    Profile
        Validated profile.
    """
    try:
        data = loads_toml(text, where(source))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{where(source)}: not valid TOML ({exc})") from exc
    unknown = set(data) - {"profile", "operating_point", "knots"}
    if unknown:
        raise ConfigError(f"{where(source, sorted(unknown)[0])}: unknown table")
    head = _table(data, "profile", source)
    bad = set(head) - _PROFILE_KEYS
    if bad:
        raise ConfigError(f"{where(source, 'profile.' + sorted(bad)[0])}: unknown key")
    pid = head.get("id")
    if not isinstance(pid, str) or not pid:
        raise ConfigError(f"{where(source, 'profile.id')}: a non-empty string is required")
    load = str(head.get("load", "ports"))
    if load not in LOADS:
        raise ConfigError(f"{where(source, 'profile.load')}: {load!r} is not one of {LOADS}")
    drive = str(head.get("drive", "speed"))
    if drive not in DRIVES:
        raise ConfigError(f"{where(source, 'profile.drive')}: {drive!r} is not one of {DRIVES}")
    op = {
        k: _scalar(v, source, f"operating_point.{k}")
        for k, v in _table(data, "operating_point", source).items()
    }
    op = _si_keys(op, source, "operating_point", allowed=set(OPERATING_DEFAULTS))
    knots_raw = _table(data, "knots", source)
    knots: dict[str, np.ndarray] = {}
    if knots_raw:
        arrays = {k: _array(v, source, f"knots.{k}") for k, v in knots_raw.items()}
        knots = _si_keys(arrays, source, "knots", allowed=set(_COLUMN_OF) | {"time_s"})
        if "time_s" not in knots:
            raise ConfigError(f"{where(source, 'knots.time_s')}: required with [knots]")
        t = knots["time_s"]
        if t[0] != 0.0 or (t.size > 1 and not np.all(np.diff(t) > 0.0)):
            raise ConfigError(
                f"{where(source, 'knots.time_s')}: must start at 0 and strictly increase"
            )
        for k, v in knots.items():
            if v.size != t.size:
                raise ConfigError(
                    f"{where(source, _key(source, 'knots', k))}: {v.size} values, "
                    f"knots.time_s has {t.size}"
                )
    duration = head.get("duration_s", knots["time_s"][-1] if knots else 0.2)
    duration = _scalar(duration, source, "profile.duration_s")
    if not duration > 0.0:
        raise ConfigError(f"{where(source, 'profile.duration_s')}: must be > 0")
    _check_ranges(op, knots, source)
    return Profile(
        id=pid,
        description=str(head.get("description", "")),
        load=load,
        drive=drive,
        duration_s=duration,
        operating_point=op,
        knots=knots,
        source=source,
        reference=str(head.get("reference", "")),
    )


def _table(data: Mapping[str, Any], key: str, source: str) -> dict[str, Any]:
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise ConfigError(f"{where(source, key)}: must be a table")
    return dict(value)


def _scalar(value: Any, source: str, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where(source, key)}: a number is required, got {value!r}")
    if not math.isfinite(float(value)):
        raise ConfigError(f"{where(source, key)}: must be finite")
    return float(value)


def _array(value: Any, source: str, key: str) -> np.ndarray:
    if not isinstance(value, list) or not value:
        raise ConfigError(f"{where(source, key)}: a non-empty list of numbers is required")
    return np.array([_scalar(v, source, key) for v in value], dtype=np.float64)


def _si_keys(values: dict[str, Any], source: str, table: str, allowed: set[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    written: dict[str, str] = {}
    for key, value in values.items():
        si_key, unit = split_edge(key)
        if key == "charge_bar":  # "charge" is a pressure: edge key without "_pressure"
            si_key, unit = "charge_pa", "bar"
        if si_key not in allowed:
            known = ", ".join(sorted(allowed))
            raise ConfigError(f"{where(source, f'{table}.{key}')}: unknown key (known SI: {known})")
        if si_key in out:
            raise ConfigError(f"{where(source, f'{table}.{key}')}: given twice (SI and edge unit)")
        written[si_key] = key
        out[si_key] = value if unit is None else np.asarray(to_si(value, unit), dtype=np.float64)
        if unit is not None and np.ndim(out[si_key]) == 0:
            out[si_key] = float(out[si_key])
    _WRITTEN[(source, table)] = written
    return out


#: (source, table) -> SI key -> key as written in the file (for error messages).
_WRITTEN: dict[tuple[str, str], dict[str, str]] = {}


def _key(source: str, table: str, si_key: str) -> str:
    return f"{table}.{_WRITTEN.get((source, table), {}).get(si_key, si_key)}"


#: Physically possible values of the operating-point quantities (SI), for profile files and
#: for simulate()/CLI options alike.
LIMITS: Final[dict[str, tuple[float, float]]] = {
    "p_a_pa": (0.0, 1e8),
    "p_b_pa": (0.0, 1e8),
    "charge_pa": (1e4, 1e8),
    "temp_k": (150.0, 500.0),
    "orifice_area_m2": (0.0, 1e-2),
    "speed_rad_s": (-5e3, 5e3),
    "torque_n_m": (-1e4, 1e4),
    "load_force_n": (-1e7, 1e7),
}


def _check_ranges(op: dict[str, float], knots: dict[str, np.ndarray], source: str) -> None:
    """Physically impossible inputs (negative pressure, temperature, area) fail early."""
    for name, (lo, hi) in LIMITS.items():
        for table, vals in (("operating_point", op.get(name)), ("knots", knots.get(name))):
            if vals is None:
                continue
            arr = np.atleast_1d(np.asarray(vals, dtype=np.float64))
            if np.any(arr < lo) or np.any(arr > hi):
                key = _key(source, table, name)
                raise ConfigError(f"{where(source, key)}: outside [{lo:g}, {hi:g}] (SI: {name})")


def check_operating_value(name: str, value: float) -> None:
    """One operating-point value (SI) against :data:`LIMITS`, as a profile file is checked.

    Raises
    ------
    ConfigError
        ``"name: value is outside [lo, hi]"``, naming the SI quantity.
    """
    if not math.isfinite(value):
        raise ConfigError(f"{name}: must be finite, got {value!r}")
    lo, hi = LIMITS.get(name, (-math.inf, math.inf))
    if not lo <= value <= hi:
        raise ConfigError(f"{name}: {value:g} is outside [{lo:g}, {hi:g}]")
