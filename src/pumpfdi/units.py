"""Unit conversion at the edges, and the closed table of name suffixes.

pumpfdi computes in SI. Non-SI units (bar, rpm, L/min, degC, mm, ...) appear only in parameter
files, channel maps, CLI options and plots, and are converted here on entry and on exit
(STYLE.md section 3).

Two layers, one answer per unit string (:func:`conversion`):

- ``UNITS``: the exact table of the units pumpfdi's own files use (and their common spellings
  in ``_ALIASES``), so parameter files and shipped maps convert with the factors written here;
- anything else (the spellings of other people's logs and databases: ``lbf*in``, ``degF``,
  ``kPa``, ``gpm``, ``rev/min``, ``in/s``, ``ft*lbf``, ``inHg``, ...) is parsed by pint
  (pint.UnitRegistry, the CODATA/NIST definitions it ships) and checked dimensionally against
  the SI unit the caller expects. Angles are dimensionless to pint, so a unit converting to an
  angle (``rad``, ``rad/s``) must name one (``deg``, ``rev``, ``rpm``, ``rad``): ``Hz`` or
  ``1/s`` is refused for a shaft speed instead of being taken as rad/s.

Gauge pressures (``psig``, ``barg``, ``kPag``, ``bar(g)``, ``psi g``) convert to absolute by
adding an ambient reference (:data:`P_ATM_PA`, the standard atmosphere, unless the caller gives
the rig's own, e.g. a channel map's ``ambient``). An unknown or dimensionally wrong unit raises
:class:`~pumpfdi.errors.ConfigError` listing the close matches.

``SUFFIX_UNITS`` is the closed table of boundary-name suffixes. It extends STYLE.md's table with
the suffixes the physics needs and STYLE.md's list lacks (velocity ``_m_s``, acceleration
``_m_s2``, mass ``_kg``, inertia ``_kg_m2``, angular acceleration ``_rad_s2``, linear damping
``_n_s_m``, stiffness ``_n_per_m``, rotary damping ``_n_m_s_rad``, displacement per radian
``_m3_rad``, hydraulic capacitance ``_m3_pa`` and conductance ``_m3_s_pa``, rates ``_1_s``,
``_1_pa``, ``_1_k``); each addition is documented in ``docs/nomenclature.md``.
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Final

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
    "LPM": "L/min",
    "l/s": "L/s",
    "F": "degF",
    "deg F": "degF",
    "deg C": "degC",
    "degrees": "deg",
    "°": "deg",
    "RPM": "rpm",
    "rev/min": "rpm",
    "r/min": "rpm",
    "GPM": "gpm",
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


#: Standard atmosphere, the default ambient reference of gauge pressures (ISO 2533). [Pa]
P_ATM_PA: Final = 101325.0

_GAUGE: Final = re.compile(r"^(?P<base>.+?)\s*(\(g\)|\(gauge\)|\s+gauge|\s+g|g)$")
_GAUGE_BASES: Final = ("psi", "bar", "mbar", "kPa", "MPa", "Pa", "inHg", "inH2O")

#: SI units a pint-parsed unit may convert to (first match of dimensionality wins).
_SI_PLAIN: Final = (
    "Pa", "m", "m2", "m3", "m3/s", "s", "K", "N", "N m", "W", "kg", "kg/m3",
    "Pa s", "m2/s", "m/s", "m/s2", "1/s", "1/Pa", "1/K", "kg m2", "N/m", "1",
)  # fmt: skip
_SI_ANGLE: Final = ("rad", "rad/s", "rad/s2", "m3/rad")
_ANGLE_WORDS: Final = ("radian", "degree", "revolution", "turn", "arcminute", "arcsecond", "rpm")


@dataclass(frozen=True)
class Conversion:
    """How a unit converts to SI: ``si = value * scale + offset`` (plus the ambient pressure for
    a gauge unit).

    Parameters
    ----------
    unit : str
        The unit as given.
    si : str
        The SI unit it converts to (the bracket spelling of ``SUFFIX_UNITS``).
    scale : float
        Factor to SI. [-]
    offset : float
        Offset in SI (temperatures). [-]
    gauge : bool
        A gauge pressure (relative to ambient).
    """

    unit: str
    si: str
    scale: float
    offset: float = 0.0
    gauge: bool = False

    def to_si(self, value: Any, ambient_pa: float | None = None) -> Any:
        """Values in this unit to SI (gauge: plus ``ambient_pa``, default :data:`P_ATM_PA`)."""
        out = np.asarray(value, dtype=np.float64) * self.scale + self.offset
        if self.gauge:
            out = out + (P_ATM_PA if ambient_pa is None else ambient_pa)
        return out

    def from_si(self, value: Any, ambient_pa: float | None = None) -> Any:
        """Inverse of :meth:`to_si`."""
        v = np.asarray(value, dtype=np.float64)
        if self.gauge:
            v = v - (P_ATM_PA if ambient_pa is None else ambient_pa)
        return (v - self.offset) / self.scale


@lru_cache(maxsize=1)
def _registry() -> Any:
    import pint

    ureg: Any = pint.UnitRegistry()
    ureg.define("rev = revolution")
    ureg.define("gpm = gallon / minute")
    ureg.define("cfm = foot ** 3 / minute")
    return ureg


def _pint_conversion(text: str, want: str | None) -> Conversion:
    import pint

    ureg = _registry()
    try:
        q = ureg.Quantity(1.0, text)
    except (pint.errors.PintError, AttributeError, TypeError, ValueError, SyntaxError,
            AssertionError, KeyError, IndexError) as exc:  # fmt: skip
        raise ConfigError(f"unknown unit {text!r}{_close(text)}") from exc
    names = str(q.units)
    angular = any(w in names for w in _ANGLE_WORDS)
    candidates = [want] if want is not None else list(_SI_ANGLE if angular else _SI_PLAIN)
    for si in candidates:
        target = ureg.Quantity(1.0, _pint_si(si))
        if q.dimensionality != target.dimensionality:
            continue
        if si in _SI_ANGLE and not angular:
            raise ConfigError(
                f"unit {text!r} names no angle: it cannot give {si} (write deg, rev, rpm or rad"
                f"{', e.g. rpm or rev/s for a shaft speed' if si == 'rad/s' else ''})"
            )
        one = q.to(target.units)
        zero = ureg.Quantity(0.0, text).to(target.units)
        offset = float(zero.magnitude)
        return Conversion(text, si, float(one.magnitude) - offset, offset)
    if want is not None:
        raise ConfigError(
            f"unit {text!r} ({q.units:~}) does not convert to {want} (dimension "
            f"{q.dimensionality}){_of(want)}"
        )
    raise ConfigError(f"unit {text!r} ({q.units:~}) converts to no SI unit pumpfdi uses")


def _pint_si(si: str) -> str:
    """Our bracket spelling of an SI unit as pint reads it (``m3/s`` -> ``m**3/s``)."""
    if si == "1":
        return "dimensionless"
    return re.sub(r"([A-Za-z])(\d)", r"\1**\2", si).replace(" ", "*")


def _of(si: str) -> str:
    units = [k for k, v in UNITS.items() if v[0] == si]
    if si == "Pa":
        units += ["psig", "barg"]
    return f" (units of {si}: {', '.join(units)}, ...)" if units else ""


def _close(text: str) -> str:
    known = sorted({*UNITS, *_ALIASES, "psig", "barg", "kPag", "lbf*in", "ft*lbf", "in/s",
                    "rev/s", "inHg", "gal/min"} - {"", text})  # fmt: skip
    close = difflib.get_close_matches(text, known, n=4, cutoff=0.5)
    return f" (close: {', '.join(close)})" if close else ""


@lru_cache(maxsize=1024)
def conversion(unit: str, want_si: str | None = None) -> Conversion:
    """How ``unit`` converts to SI (the table first, then pint; module docstring).

    Parameters
    ----------
    unit : str
        Unit as written in a file, database or option (``"bar"``, ``"lbf*in"``, ``"psig"``).
    want_si : str or None
        The SI unit the caller needs (e.g. a channel's); a unit of another dimension fails.

    Returns
    -------
    Conversion
        SI unit, scale, offset, gauge flag.

    Raises
    ------
    ConfigError
        Unknown unit (with close matches) or a dimension other than ``want_si``.

    Examples
    --------
    >>> c = conversion("lbf*in", "N m")
    >>> round(c.scale, 9)
    0.112984829
    >>> float(conversion("psig", "Pa").to_si(0.0))
    101325.0
    >>> float(conversion("degF").to_si(212.0))
    373.15
    """
    text = unit.strip()
    m = _GAUGE.match(text)
    if m and text not in UNITS and text not in _ALIASES:
        base = m.group("base").strip()
        if base in _GAUGE_BASES:
            c = conversion(base, want_si)
            if c.si != "Pa":
                raise ConfigError(f"gauge unit {unit!r}: {base} is not a pressure")
            return Conversion(unit, c.si, c.scale, c.offset, gauge=True)
    key = _ALIASES.get(text, text)
    if key in UNITS:
        si, scale, offset = UNITS[key]
        if want_si is not None and si != want_si:
            raise ConfigError(f"unit {unit!r} converts to {si}, not {want_si}{_of(want_si)}")
        return Conversion(unit, si, scale, offset)
    return _pint_conversion(text, want_si)


def canonical_unit(unit: str) -> str:
    """The canonical spelling of an edge unit.

    Parameters
    ----------
    unit : str
        Unit as written in a file or option, e.g. ``"bar"``, ``"l/min"``, ``"°C"``.

    Returns
    -------
    str
        The key of ``UNITS`` for the table's units, else the unit as pint reads it.

    Raises
    ------
    ConfigError
        If the unit is unknown (listing close matches).
    """
    key = _ALIASES.get(unit.strip(), unit.strip())
    if key in UNITS:
        return key
    conversion(unit)  # raises for an unknown unit
    return unit.strip()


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
    >>> si_unit("rpm"), si_unit("kPa")
    ('rad/s', 'Pa')
    """
    return conversion(unit).si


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
    out = np.asarray(conversion(unit).to_si(value), dtype=np.float64)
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
    out = np.asarray(conversion(unit).from_si(value), dtype=np.float64)
    return float(out) if out.ndim == 0 else out
