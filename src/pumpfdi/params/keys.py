"""File keys <-> SI field names: edge-unit suffixes and renamed keys.

Parameter files may write a field in SI (``piston_diameter_m = 0.007``) or with a readable edge
unit (``piston_diameter_mm = 7.0``, ``plate_film_um = 12``, ``charge_pressure_bar = 50``,
``tilt_angle_deg = 20``); the edge form is converted to SI through :mod:`pumpfdi.units` on load.
Writing both forms of one field is an error. The built-in files use the edge units that
:func:`pumpfdi.params.schema.display_unit` gives for each field, the same units
``pumpfdi params show`` prints.

Renamed keys raise an error naming the new key (never a silent alias, STYLE.md section 4).
"""

from __future__ import annotations

from typing import Any, Final

from pumpfdi.errors import ConfigError, where
from pumpfdi.params.base import display_unit, si_suffix
from pumpfdi.units import to_si

#: Edge suffix in a file key -> (SI suffix of the field, edge unit of pumpfdi.units).
EDGE_SUFFIXES: Final[dict[str, tuple[str, str]]] = {
    "_um": ("_m", "um"),
    "_mm": ("_m", "mm"),
    "_mm2": ("_m2", "mm2"),
    "_cm3": ("_m3", "cm3"),
    "_l": ("_m3", "L"),
    "_bar": ("_pa", "bar"),
    "_mpa": ("_pa", "MPa"),
    "_deg": ("_rad", "deg"),
    "_rpm": ("_rad_s", "rpm"),
    "_degc": ("_k", "degC"),
}
_SUFFIX_OF_UNIT: Final = {unit: suffix for suffix, (_, unit) in EDGE_SUFFIXES.items()}

#: Old dotted SI path -> new dotted SI path. Extend, never delete (old files must keep failing
#: with a pointer to the new key).
RENAMED: Final[dict[str, str]] = {
    "geometry.swash_angle_rad": "geometry.tilt_angle_rad",
    "geometry.bent_axis_angle_rad": "geometry.tilt_angle_rad",
    "geometry.n_piston": "geometry.n_pistons",
    "leakage.plate_gap_m": "leakage.plate_film_m",
    "leakage.piston_eccentricity": "leakage.piston_eccentricity_ratio",
    "leakage.clearance_m": "leakage.piston_clearance_m",
    "circuit.precharge_pa": "circuit.accumulator_precharge_pa",
    "circuit.charge_pa": "circuit.charge_pressure_pa",
}


#: Keys that no longer exist, with the reason (a file using one gets an error saying so).
REMOVED: Final[dict[str, str]] = {
    key: "removed: the valve-plate land leakage is derived from the plate geometry "
    "(geometry.slot_*, groove_angle_rad, port_width_rad, r1..r4; docs/prototype.md), "
    "delete this key"
    for key in (
        "leakage.chamber_land_angle_rad",
        "leakage.port_land_angle_rad",
        "leakage.port_port_land_angle_rad",
    )
}


def split_edge(key: str) -> tuple[str, str | None]:
    """SI key and edge unit of a file key (``None`` when the key is already SI).

    Parameters
    ----------
    key : str
        Key as written in a file, e.g. ``"piston_diameter_mm"``.

    Returns
    -------
    tuple of (str, str or None)
        ``("piston_diameter_m", "mm")`` for ``"piston_diameter_mm"``.

    Examples
    --------
    >>> split_edge("plate_film_um")
    ('plate_film_m', 'um')
    >>> split_edge("r1_m")
    ('r1_m', None)
    """
    for suffix in sorted(EDGE_SUFFIXES, key=len, reverse=True):
        if key.endswith(suffix):
            si_suffix, unit = EDGE_SUFFIXES[suffix]
            return key[: -len(suffix)] + si_suffix, unit
    return key, None


def edge_key(si_key: str) -> tuple[str, str | None]:
    """File key and edge unit used to write SI field ``si_key`` (its display unit).

    Examples
    --------
    >>> edge_key("piston_clearance_m")
    ('piston_clearance_um', 'um')
    >>> edge_key("inertia_kg_m2")
    ('inertia_kg_m2', None)
    """
    unit = display_unit(si_key)
    suffix = si_suffix(si_key)
    if unit is None or suffix is None:
        return si_key, None
    return si_key[: -len(suffix)] + _SUFFIX_OF_UNIT[unit], unit


def _convert(value: Any, unit: str, source: str, path: str) -> Any:
    if isinstance(value, bool) or not isinstance(value, int | float | list | tuple):
        raise ConfigError(f"{where(source, path)}: must be a number in {unit}, got {value!r}")
    if isinstance(value, list | tuple):
        if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
            raise ConfigError(f"{where(source, path)}: must be numbers in {unit}")
        return tuple(float(to_si(v, unit)) for v in value)
    return float(to_si(value, unit))


def renamed_error(source: str, group: str, key: str) -> ConfigError | None:
    """The error for a renamed key (written in SI or edge form), or ``None``."""
    si_key, unit = split_edge(key)
    gone = REMOVED.get(f"{group}.{si_key}")
    if gone is not None:
        return ConfigError(f"{where(source, f'{group}.{key}')}: {gone}")
    new = RENAMED.get(f"{group}.{si_key}")
    if new is None:
        return None
    new_group, new_key = new.split(".", 1)
    suffix = si_suffix(new_key)
    if unit is not None and suffix is not None:
        new_key = new_key[: -len(suffix)] + _SUFFIX_OF_UNIT[unit]
    return ConfigError(
        f"{where(source, f'{group}.{key}')}: renamed, write {new_group}.{new_key} instead"
    )


def to_si_table(
    table: dict[str, Any], group: str, source: str, origin: dict[str, str]
) -> dict[str, Any]:
    """Convert one group's file keys to SI field names and values.

    Parameters
    ----------
    table : dict
        The group's table as read from TOML.
    group : str
        Group name, for messages.
    source : str
        File name (or ``"override"``), for messages.
    origin : dict
        Filled with ``"group.si_key" -> "group.file_key"`` so errors can name the key as the
        user wrote it.

    Returns
    -------
    dict
        SI keys -> SI values; lists become tuples.
    """
    out: dict[str, Any] = {}
    for key, value in table.items():
        err = renamed_error(source, group, key)
        if err is not None:
            raise err
        si_key, unit = split_edge(key)
        path = f"{group}.{key}"
        if si_key in out:
            raise ConfigError(
                f"{where(source, path)}: given twice ({origin[f'{group}.{si_key}']} and {path})"
            )
        if unit is not None:
            out[si_key] = _convert(value, unit, source, path)
        else:
            out[si_key] = tuple(value) if isinstance(value, list) else value
        origin[f"{group}.{si_key}"] = path
    return out
