"""The bearing catalogue: geometry of deep-groove ball bearings by designation, defect orders.

The catalogue (``vibro/data/bearings.toml``) holds the ISO 15 boundary dimensions of the
60xx/62xx/63xx sizes the parameter sets use and the common ones, and the measured rolling-element
complement where one is published (CWRU 6203 and 6205); the others are estimated by
:func:`estimate_geometry` and say so. A designation not in the catalogue is one error line
naming the known ones; :func:`custom_bearing` takes any geometry.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from importlib.resources import files
from typing import Any, Final

from pumpfdi.errors import ConfigError
from pumpfdi.physics.rolling_bearings import DefectOrders, defect_orders
from pumpfdi.units import to_si

#: Ball diameter / radial section (D - d) of the estimation rule (fitted: CWRU 6205 0.2941,
#: 6203 0.2933).
BALL_FRACTION: Final = 0.294
#: Pitch-circle fill Z Dw / (pi Dpw) of the estimation rule (CWRU 6205 0.583, 6203 0.603).
FILL_FRACTION: Final = 0.59
_DESIGNATION: Final = re.compile(r"(\d{4,5})")


@dataclass(frozen=True)
class BearingGeometry:
    """Geometry of one rolling bearing (SI).

    Attributes
    ----------
    designation : str
        Catalogue designation, e.g. ``"6205"``.
    bore_m : float
        Bore ``d``. [m]
    outer_diameter_m : float
        Outer diameter ``D``. [m]
    width_m : float
        Width ``B``. [m]
    n_balls : int
        Number of rolling elements. [-]
    ball_diameter_m : float
        Ball diameter. [m]
    pitch_diameter_m : float
        Pitch diameter. [m]
    contact_angle_rad : float
        Contact angle. [rad]
    source : str
        Where the numbers come from.
    estimated : bool
        True when the complement comes from :func:`estimate_geometry`.
    """

    designation: str
    bore_m: float
    outer_diameter_m: float
    width_m: float
    n_balls: int
    ball_diameter_m: float
    pitch_diameter_m: float
    contact_angle_rad: float
    source: str
    estimated: bool

    @property
    def orders(self) -> DefectOrders:
        """FTF, BPFO, BPFI, BSF in shaft orders (``Randall & Antoni 2011`` eq. 1-4)."""
        return defect_orders(
            self.n_balls, self.ball_diameter_m, self.pitch_diameter_m, self.contact_angle_rad
        )

    def meta(self) -> dict[str, Any]:
        """Run-metadata record (the keys the vibration indicators read)."""
        o = self.orders
        return {
            "bearing": self.designation,
            "bearing_ftf_order": o.ftf,
            "bearing_bpfo_order": o.bpfo,
            "bearing_bpfi_order": o.bpfi,
            "bearing_bsf_order": o.bsf,
            "bearing_geometry": {
                "n_balls": self.n_balls,
                "ball_diameter_m": self.ball_diameter_m,
                "pitch_diameter_m": self.pitch_diameter_m,
                "contact_angle_rad": self.contact_angle_rad,
                "source": self.source,
                "estimated": self.estimated,
            },
        }


def estimate_geometry(bore_m: float, outer_diameter_m: float) -> tuple[int, float, float]:
    """Rolling-element complement of a deep-groove ball bearing from its boundary dimensions.

    Parameters
    ----------
    bore_m : float
        Bore ``d``. [m]
    outer_diameter_m : float
        Outer diameter ``D``. [m]

    Returns
    -------
    tuple
        ``(n_balls, ball_diameter_m, pitch_diameter_m)``. [-, m, m]

    Notes
    -----
    Assumed rule (docs/vibro.md): pitch ``Dpw = (d + D)/2``, ball ``Dw = 0.294 (D - d)``, count
    ``round(0.59 pi Dpw / Dw)``, fitted to the two bearings with a published geometry (CWRU
    6205 and 6203, [CWRU] in ``bearings.toml``). It reproduces their ball counts and ball
    diameters within 0.3 %, the 6205 pitch within 1.4 %, and the 9 balls of a 6207 and 8 of a
    6001 that manufacturers list; defect orders follow within about 1 %.

    Examples
    --------
    >>> z, dw, dpw = estimate_geometry(0.025, 0.052)
    >>> z, round(dw * 1e3, 2), round(dpw * 1e3, 2)
    (9, 7.94, 38.5)
    """
    dpw = 0.5 * (bore_m + outer_diameter_m)
    dw = BALL_FRACTION * (outer_diameter_m - bore_m)
    return round(FILL_FRACTION * math.pi * dpw / dw), dw, dpw


@lru_cache(maxsize=1)
def _catalogue() -> dict[str, dict[str, Any]]:
    text = files("pumpfdi.vibro").joinpath("data/bearings.toml").read_text(encoding="utf-8")
    raw = tomllib.loads(text)["bearings"]
    return {str(k): dict(v) for k, v in raw.items()}


def catalogue() -> tuple[str, ...]:
    """Designations in the catalogue.

    Returns
    -------
    tuple of str
        Sorted designations.

    Examples
    --------
    >>> "6205" in catalogue() and "6001" in catalogue()
    True
    """
    return tuple(sorted(_catalogue()))


def bearing(designation: str) -> BearingGeometry:
    """Geometry of a catalogue bearing.

    Parameters
    ----------
    designation : str
        ``"6205"``; prefixes and suffixes are ignored (``"SKF 6205-2RS"``).

    Returns
    -------
    BearingGeometry
        Its geometry.

    Raises
    ------
    ConfigError
        Not in the catalogue (the message lists the known designations).

    Examples
    --------
    >>> b = bearing("SKF 6205-2RSH")
    >>> b.n_balls, round(b.orders.bpfo, 4), b.estimated
    (9, 3.5848, False)
    """
    m = _DESIGNATION.search(str(designation))
    key = m.group(1) if m else str(designation)
    cat = _catalogue()
    if key not in cat:
        raise ConfigError(
            f"bearing: {designation!r} is not in the catalogue (known: {', '.join(catalogue())};"
            " or give the geometry: pumpfdi.vibro.custom_bearing)"
        )
    row = cat[key]
    d = float(to_si(row["bore_mm"], "mm"))
    big = float(to_si(row["outer_diameter_mm"], "mm"))
    est = "n_balls" not in row
    if est:
        z, dw, dpw = estimate_geometry(d, big)
    else:
        z = int(row["n_balls"])
        dw = float(to_si(row["ball_diameter_mm"], "mm"))
        dpw = float(to_si(row["pitch_diameter_mm"], "mm"))
    return BearingGeometry(
        designation=key,
        bore_m=d,
        outer_diameter_m=big,
        width_m=float(to_si(row["width_mm"], "mm")),
        n_balls=z,
        ball_diameter_m=dw,
        pitch_diameter_m=dpw,
        contact_angle_rad=float(to_si(row.get("contact_angle_deg", 0.0), "deg")),
        source=str(row["source"]),
        estimated=est,
    )


def custom_bearing(
    n_balls: int,
    ball_diameter_m: float,
    pitch_diameter_m: float,
    contact_angle_rad: float = 0.0,
    designation: str = "custom",
) -> BearingGeometry:
    """A bearing of given geometry (not in the catalogue).

    Parameters
    ----------
    n_balls : int
        Number of rolling elements (>= 3). [-]
    ball_diameter_m : float
        Ball diameter. [m]
    pitch_diameter_m : float
        Pitch diameter (> ball diameter). [m]
    contact_angle_rad : float
        Contact angle in [0, pi/2). [rad]
    designation : str
        Label.

    Returns
    -------
    BearingGeometry
        The geometry (boundary dimensions derived from pitch and ball diameters).

    Examples
    --------
    >>> round(custom_bearing(9, 7.94e-3, 39.04e-3).orders.bpfi, 4)
    5.4152
    """
    if int(n_balls) < 3:
        raise ConfigError(f"n_balls: must be >= 3, got {n_balls}")
    if not 0.0 < ball_diameter_m < pitch_diameter_m:
        raise ConfigError("ball_diameter_m: must be > 0 and below pitch_diameter_m")
    if not 0.0 <= contact_angle_rad < 0.5 * math.pi:
        raise ConfigError(f"contact_angle_rad: must be in [0, pi/2), got {contact_angle_rad}")
    return BearingGeometry(
        designation=designation,
        bore_m=pitch_diameter_m - 1.7 * ball_diameter_m,
        outer_diameter_m=pitch_diameter_m + 1.7 * ball_diameter_m,
        width_m=ball_diameter_m * 1.9,
        n_balls=int(n_balls),
        ball_diameter_m=float(ball_diameter_m),
        pitch_diameter_m=float(pitch_diameter_m),
        contact_angle_rad=float(contact_angle_rad),
        source="user geometry",
        estimated=False,
    )
