"""Unit conversion at the edges, and the closed table of name suffixes.

pumpfdi computes in SI. Non-SI units (bar, rpm, L/min, degC, mm, ...) appear only in parameter
files, channel maps, CLI options and plots, and are converted here, through one table, on entry
and on exit (STYLE.md section 3).

``SUFFIX_UNITS`` is the closed table of boundary-name suffixes. It extends STYLE.md's table with
the suffixes the physics needs and STYLE.md's list lacks (velocity ``_m_s``, acceleration
``_m_s2``, mass ``_kg``, inertia ``_kg_m2``, angular acceleration ``_rad_s2``, linear damping
``_n_s_m``, stiffness ``_n_per_m``, rotary damping ``_n_m_s_rad``, displacement per radian
``_m3_rad``, hydraulic capacitance ``_m3_pa`` and conductance ``_m3_s_pa``, rates ``_1_s``,
``_1_pa``, ``_1_k``); each addition is documented in ``docs/nomenclature.md``.
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
import numpy.typing as npt

from pumpfdi.errors import ConfigError

#: Boundary-name suffix -> SI unit written in docstring brackets. Longest suffix wins.
SUFFIX_UNITS: Final[dict[str, str]] = {
    "_pa": "Pa",
    "_m": "m",
    "_m2": "m2",
    "_m3": "m3",
    "_m3_s": "m3/s",
    "_s": "s",
    "_hz": "Hz",
    "_rad": "rad",
    "_rad_s": "rad/s",
    "_rad_s2": "rad/s2",
    "_k": "K",
    "_kg_m3": "kg/m3",
    "_pa_s": "Pa s",
    "_m2_s": "m2/s",
    "_n": "N",
    "_n_m": "N m",
    "_w": "W",
    "_j": "J",
    # additions (docs/nomenclature.md)
    "_m_s": "m/s",
    "_m_s2": "m/s2",
    "_kg": "kg",
    "_kg_m2": "kg m2",
    "_n_s_m": "N s/m",
    "_n_per_m": "N/m",
    "_n_m_s_rad": "N m s/rad",
    "_m3_rad": "m3/rad",
    "_m3_pa": "m3/Pa",
    "_m3_s_pa": "m3/(s Pa)",
    "_1_s": "1/s",
    "_1_pa": "1/Pa",
    "_1_k": "1/K",
    "_1_m": "1/m",  # rotation mode-shape values per unit modal coordinate (pumpfdi.vibro)
    "_ns": "ns",  # integer log times of MCAP/CAN files (exact, no float rounding)
}


def unit_of_name(name: str) -> str | None:
    """SI unit implied by a boundary name's suffix, ``None`` for dimensionless names.

    Parameters
    ----------
    name : str
        Argument, field, column or key name.

    Returns
    -------
    str or None
        The unit as written in docstring brackets.

    Examples
    --------
    >>> unit_of_name("shaft_speed_rad_s")
    'rad/s'
    >>> unit_of_name("p_a_pa")
    'Pa'
    >>> unit_of_name("n_pistons") is None
    True
    """
    best: str | None = None
    for suffix in SUFFIX_UNITS:
        if name.endswith(suffix) and (best is None or len(suffix) > len(best)):
            best = suffix
    return None if best is None else SUFFIX_UNITS[best]


_G0: Final = 9.80665  # standard gravity, ISO 80000-3 [m/s2]

#: Edge unit -> (SI unit, scale, offset): ``si = value * scale + offset``.
UNITS: Final[dict[str, tuple[str, float, float]]] = {
    # pressure
    "Pa": ("Pa", 1.0, 0.0),
    "kPa": ("Pa", 1e3, 0.0),
    "MPa": ("Pa", 1e6, 0.0),
    "bar": ("Pa", 1e5, 0.0),
    "mbar": ("Pa", 1e2, 0.0),
    "psi": ("Pa", 6894.757293168361, 0.0),  # NIST SP 811 B.8
    # length, area, volume
    "m": ("m", 1.0, 0.0),
    "mm": ("m", 1e-3, 0.0),
    "um": ("m", 1e-6, 0.0),
    "in": ("m", 0.0254, 0.0),
    "m2": ("m2", 1.0, 0.0),
    "mm2": ("m2", 1e-6, 0.0),
    "m3": ("m3", 1.0, 0.0),
    "cm3": ("m3", 1e-6, 0.0),
    "L": ("m3", 1e-3, 0.0),
    # flow
    "m3/s": ("m3/s", 1.0, 0.0),
    "L/min": ("m3/s", 1e-3 / 60.0, 0.0),
    "L/s": ("m3/s", 1e-3, 0.0),
    "cm3/s": ("m3/s", 1e-6, 0.0),
    "gpm": ("m3/s", 3.785411784e-3 / 60.0, 0.0),  # US gallon, NIST SP 811
    # displacement
    "m3/rad": ("m3/rad", 1.0, 0.0),
    "cm3/rev": ("m3/rad", 1e-6 / (2.0 * math.pi), 0.0),
    # angle, speed
    "rad": ("rad", 1.0, 0.0),
    "deg": ("rad", math.pi / 180.0, 0.0),
    "rev": ("rad", 2.0 * math.pi, 0.0),
    "rad/s": ("rad/s", 1.0, 0.0),
    "rpm": ("rad/s", 2.0 * math.pi / 60.0, 0.0),
    "rev/s": ("rad/s", 2.0 * math.pi, 0.0),
    "deg/s": ("rad/s", math.pi / 180.0, 0.0),
    # time, frequency
    "s": ("s", 1.0, 0.0),
    "ms": ("s", 1e-3, 0.0),
    "us": ("s", 1e-6, 0.0),
    "ns": ("s", 1e-9, 0.0),
    "Hz": ("Hz", 1.0, 0.0),
    "kHz": ("Hz", 1e3, 0.0),
    # temperature
    "K": ("K", 1.0, 0.0),
    "degC": ("K", 1.0, 273.15),
    "degF": ("K", 5.0 / 9.0, 273.15 - 32.0 * 5.0 / 9.0),
    # force, torque, power
    "N": ("N", 1.0, 0.0),
    "kN": ("N", 1e3, 0.0),
    "N m": ("N m", 1.0, 0.0),
    "Nm": ("N m", 1.0, 0.0),
    "W": ("W", 1.0, 0.0),
    "kW": ("W", 1e3, 0.0),
    # acceleration
    "m/s2": ("m/s2", 1.0, 0.0),
    "g": ("m/s2", _G0, 0.0),
    # velocity
    "m/s": ("m/s", 1.0, 0.0),
    "mm/s": ("m/s", 1e-3, 0.0),
    # viscosity, density
    "Pa s": ("Pa s", 1.0, 0.0),
    "mPa s": ("Pa s", 1e-3, 0.0),
    "cP": ("Pa s", 1e-3, 0.0),
    "m2/s": ("m2/s", 1.0, 0.0),
    "cSt": ("m2/s", 1e-6, 0.0),
    "mm2/s": ("m2/s", 1e-6, 0.0),
    "kg/m3": ("kg/m3", 1.0, 0.0),
    "kg": ("kg", 1.0, 0.0),
    # dimensionless
    "1": ("1", 1.0, 0.0),
    "%": ("1", 1e-2, 0.0),
}

#: Spellings accepted for the same unit; each maps to its canonical key in ``UNITS``.
_ALIASES: Final[dict[str, str]] = {
    "l/min": "L/min",
    "lpm": "L/min",
    "°C": "degC",
    "C": "degC",
    "°F": "degF",
    "µm": "um",
    "N.m": "N m",
    "N*m": "N m",
    "m/s^2": "m/s2",
    "m/s²": "m/s2",
    "1/min": "rpm",
    "-": "1",
    "": "1",
}


def canonical_unit(unit: str) -> str:
    """The canonical spelling of an edge unit.

    Parameters
    ----------
    unit : str
        Unit as written in a file or option, e.g. ``"bar"``, ``"l/min"``, ``"°C"``.

    Returns
    -------
    str
        The key of ``UNITS``.

    Raises
    ------
    ConfigError
        If the unit is not in the table.
    """
    key = _ALIASES.get(unit.strip(), unit.strip())
    if key not in UNITS:
        known = ", ".join(sorted(UNITS))
        raise ConfigError(f"unknown unit {unit!r} (known: {known})")
    return key


def si_unit(unit: str) -> str:
    """SI unit an edge unit converts to.

    Parameters
    ----------
    unit : str
        Edge unit.

    Returns
    -------
    str
        SI unit, e.g. ``"Pa"`` for ``"bar"``.

    Examples
    --------
    >>> si_unit("rpm")
    'rad/s'
    """
    return UNITS[canonical_unit(unit)][0]


def to_si(value: npt.ArrayLike, unit: str) -> npt.NDArray[np.float64] | float:
    """Convert a value from an edge unit to SI.

    Parameters
    ----------
    value : float or array_like
        Value in ``unit``.
    unit : str
        Edge unit.

    Returns
    -------
    float or ndarray
        Value in the SI unit given by :func:`si_unit`.

    Examples
    --------
    >>> to_si(50.0, "bar")
    5000000.0
    >>> round(to_si(40.0, "degC"), 2)
    313.15
    """
    _, scale, offset = UNITS[canonical_unit(unit)]
    out = np.asarray(value, dtype=np.float64) * scale + offset
    return float(out) if out.ndim == 0 else out


def from_si(value: npt.ArrayLike, unit: str) -> npt.NDArray[np.float64] | float:
    """Convert a value from SI to an edge unit (inverse of :func:`to_si`).

    Parameters
    ----------
    value : float or array_like
        Value in the SI unit of ``unit``.
    unit : str
        Edge unit.

    Returns
    -------
    float or ndarray
        Value in ``unit``.

    Examples
    --------
    >>> round(from_si(1047.1975511965977, "rpm"), 6)
    10000.0
    """
    _, scale, offset = UNITS[canonical_unit(unit)]
    out = (np.asarray(value, dtype=np.float64) - offset) / scale
    return float(out) if out.ndim == 0 else out
