"""Dotted-path overrides: a new validated set with some values replaced.

Paths are ``group.key`` (whole field, arrays included) or ``group.key[i]`` (one item of a
per-piston array, 0-based). Keys are SI (``leakage.plate_film_m``) or edge-unit forms
(``leakage.plate_film_um``, converted through :mod:`pumpfdi.units`). The prototype's
``--set dotted.path=VALUE`` option goes through :func:`parse_assignment`.

Examples
--------
>>> import pumpfdi
>>> pump = pumpfdi.load_pump("eha-mbd7")
>>> worn = pump.with_overrides({"leakage.plate_film_um": 17})
>>> round(worn.leakage.plate_film_m * 1e6, 9)
17.0
>>> parse_assignment("leakage.piston_clearance_m[2]=60e-6")
('leakage.piston_clearance_m[2]', 6e-05)
"""

from __future__ import annotations

import difflib
import re
import tomllib
from collections.abc import Mapping
from typing import Any, Final

from pumpfdi.errors import ConfigError, where
from pumpfdi.params.keys import renamed_error, split_edge
from pumpfdi.params.schema import GROUPS, ParameterSet
from pumpfdi.tomlio import loads_toml
from pumpfdi.units import to_si

_PATH: Final = re.compile(r"^(?P<group>[a-z_]+)\.(?P<key>[a-z0-9_]+)(?:\[(?P<index>-?\d+)\])?$")
_SOURCE: Final = "override"


def parse_assignment(text: str) -> tuple[str, Any]:
    """Split ``"dotted.path=VALUE"``; VALUE is read as a TOML value (number, array, string).

    Parameters
    ----------
    text : str
        E.g. ``"leakage.piston_clearance_m[2]=60e-6"`` or ``"fluid.name=MIL-PRF-5606"``.

    Returns
    -------
    tuple of (str, object)
        Path and value; a VALUE that is not a TOML literal is kept as a string.
    """
    path, sep, value = text.partition("=")
    if not sep or not path.strip():
        raise ConfigError(f"{_SOURCE}: {text!r}: expected dotted.parameter.path=VALUE")
    value = value.strip()
    try:
        parsed: Any = loads_toml(f"v = {value}", f"{_SOURCE}: {path.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value
    return path.strip(), parsed


def _fail(path: str, message: str) -> ConfigError:
    return ConfigError(f"{where(_SOURCE, path)}: {message}")


def _number(path: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise _fail(path, f"must be a number, got {value!r}")
    return float(value)


def _convert(path: str, value: Any, unit: str | None, is_array: bool, indexed: bool) -> Any:
    def one(v: Any) -> Any:
        if unit is None:
            return v
        return float(to_si(_number(path, v), unit))

    if is_array and not indexed:
        if not isinstance(value, list | tuple):
            raise _fail(path, f"is a per-piston array, give [v0, v1, ...] (got {value!r})")
        return tuple(one(v) for v in value)
    if unit is None and is_array:
        return _number(path, value)
    return one(value)


def apply_overrides(pset: ParameterSet, overrides: Mapping[str, Any]) -> ParameterSet:
    """A new validated :class:`ParameterSet` with dotted-path values replaced.

    Parameters
    ----------
    pset : ParameterSet
        The base set (unchanged).
    overrides : mapping
        Path -> value; SI values for SI keys, edge-unit values for edge keys.

    Returns
    -------
    ParameterSet
        The new set; its provenance marks each overridden field ``override: ...`` and
        ``overrides`` lists the assignments applied.

    Raises
    ------
    ConfigError
        A bad path (naming it and the valid keys nearby) or a value breaking the schema.
    """
    data = pset.model_dump(mode="python")
    provenance = dict(data.get("provenance", {}))
    origin: dict[str, str] = {}
    for path, value in overrides.items():
        m = _PATH.match(path)
        if m is None:
            raise _fail(path, "expected group.key or group.key[i], e.g. leakage.plate_film_m")
        group, key, index = m["group"], m["key"], m["index"]
        if group not in GROUPS:
            near = difflib.get_close_matches(group, GROUPS, n=1)
            hint = f"; did you mean {near[0]}?" if near else ""
            raise _fail(path, f"unknown group {group!r}{hint} (valid: {', '.join(GROUPS)})")
        si_key, unit = split_edge(key)
        renamed = renamed_error(_SOURCE, group, key)
        if renamed is not None:
            raise renamed
        fields = data[group]
        if si_key not in fields:
            near = difflib.get_close_matches(si_key, list(fields), n=1)
            hint = f"; did you mean {group}.{near[0]}?" if near else ""
            raise _fail(path, f"unknown key{hint} (valid keys of {group}: {', '.join(fields)})")
        current = fields[si_key]
        is_array = isinstance(current, tuple)
        if index is not None and not is_array:
            raise _fail(path, f"{group}.{si_key} is not an array, drop [{index}]")
        new_value = _convert(path, value, unit, is_array, index is not None)
        si_path = f"{group}.{si_key}"
        if index is not None:
            i = int(index)
            items = list(current)
            if not 0 <= i < len(items):
                raise _fail(path, f"index {i} out of range 0..{len(items) - 1}")
            items[i] = new_value
            new_value = tuple(items)
        fields[si_key] = new_value
        origin[si_path] = f"{group}.{key}"
        provenance[si_path] = f"override: {path} = {value!r}"
    data["provenance"] = provenance
    from pumpfdi.params.loader import validate

    out = validate(data, _SOURCE, origin)
    out._source = pset.source
    out._overrides = (*pset.overrides, *((p, v) for p, v in overrides.items()))
    return out
