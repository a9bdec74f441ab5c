"""Modal data files: the structure of a pump housing as natural frequencies, damping, modal
masses and mode-shape values at named points (TOML, pydantic schema, one-line errors).

A modal set is what a finite-element modal analysis or an experimental modal analysis of the
housing gives (``000_d20ade2252bb5709.txt`` 4.1-4.3): per mode ``n`` the natural frequency,
the damping ratio, the modal mass ``m_n`` of the shape's scaling, and the shape ``psi_n``
sampled at the points the chain needs:

* load points with a ``role`` (``valve_plate``, ``drive`` = swash plate or drive flange,
  ``bearing_near``, ``bearing_far``): translations ``[-]`` and rotations ``[1/m]`` (moments);
* surface points: translations, and for radiating patches an outward ``normal`` and an
  ``area_m2`` (the equivalent-source radiation model of :mod:`.radiation`);
* accelerometer positions (``axes``: the default measured directions).

File layout (all keys SI with suffixes; see ``vibro/data/*.toml`` and docs/vibro.md)::

    [meta]
    id = "swash-9-71cc"          # what --modal takes
    pump_id = "swash-9-71cc"     # the parameter set it belongs to (default set of its Runs)
    schema_version = 1
    description = "..."
    references = ["000_d20ade2252bb5709.txt Table 2 (frequencies)"]
    assumptions = ["..."]

    [[modes]]
    frequency_hz = 960.6
    damping_ratio = 0.05
    modal_mass_kg = 4.8
    description = "rocking about y"

    [[points]]
    name = "p1"                 # [a-z0-9]+ (it names Run channels)
    role = "valve_plate"
    position_m = [0.0, 0.0, 0.02]
    shape = [[0, 0, 1], ...]            # one [x, y, z] row per mode [-]
    rotation_1_m = [[0, 0, 0], ...]     # one [rx, ry, rz] row per mode [1/m] (load points)
    # normal = [0, 1, 0]; area_m2 = 0.004   (radiating patches)
    # axes = "y"                            (accelerometer position)

    [acoustics]
    air_density_kg_m3 = 1.29    # 000 5.1
    sound_speed_m_s = 340.0     # 000 5.1
    floor_y_m = -0.25           # reflecting plane y = floor_y_m (hemi-anechoic, ISO 3745)
    hemisphere_radius_m = 1.0
    hemisphere_centre_m = [0.0, 0.125]   # (x, z) of the hemisphere centre on the floor
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import cached_property, lru_cache
from importlib.resources import files
from os import PathLike
from pathlib import Path
from typing import Annotated, Any, Final, Literal

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pumpfdi.errors import ConfigError, where

FloatArray = npt.NDArray[np.float64]
SCHEMA_VERSION: Final = 1
ROLES: Final = ("valve_plate", "drive", "bearing_near", "bearing_far")
_CFG: Final = ConfigDict(extra="forbid", frozen=True)
Vec3 = Annotated[tuple[float, float, float], Field()]


class ModalMeta(BaseModel):
    """Identity and sources of a modal set."""

    model_config = _CFG
    id: Annotated[str, Field(pattern=r"^[a-z0-9][a-z0-9.-]*$")]
    pump_id: str
    schema_version: int
    description: str
    references: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = ()
    generator: str | None = None

    @model_validator(mode="after")
    def _check(self) -> ModalMeta:
        if self.schema_version != SCHEMA_VERSION:
            raise ValueError(f"schema_version: must be {SCHEMA_VERSION}")
        return self


class Mode(BaseModel):
    """One mode."""

    model_config = _CFG
    frequency_hz: Annotated[float, Field(gt=0.0, le=1e6)]
    damping_ratio: Annotated[float, Field(gt=0.0, lt=1.0)]
    modal_mass_kg: Annotated[float, Field(gt=0.0, le=1e6)]
    description: str = ""


class Point(BaseModel):
    """One point of the structure (load point, surface patch, accelerometer position)."""

    model_config = _CFG
    name: Annotated[str, Field(pattern=r"^[a-z0-9]+$")]
    role: Literal["valve_plate", "drive", "bearing_near", "bearing_far"] | None = None
    position_m: Vec3
    shape: tuple[Vec3, ...]
    rotation_1_m: tuple[Vec3, ...] | None = None
    normal: Vec3 | None = None
    area_m2: Annotated[float, Field(gt=0.0, le=10.0)] | None = None
    axes: Annotated[str, Field(pattern=r"^[xyz]{1,3}$")] | None = None

    @model_validator(mode="after")
    def _check(self) -> Point:
        if (self.normal is None) != (self.area_m2 is None):
            raise ValueError("normal and area_m2 go together (a radiating patch needs both)")
        if self.normal is not None:
            norm = math.sqrt(sum(c * c for c in self.normal))
            if abs(norm - 1.0) > 1e-3:
                raise ValueError(f"normal: must be a unit vector, |n| = {norm:.6g}")
        return self


class Acoustics(BaseModel):
    """Radiation settings (``000`` sec. 5.1-5.2)."""

    model_config = _CFG
    air_density_kg_m3: Annotated[float, Field(gt=0.0, le=10.0)] = 1.29
    sound_speed_m_s: Annotated[float, Field(gt=100.0, le=1000.0)] = 340.0
    floor_y_m: float | None = None
    hemisphere_radius_m: Annotated[float, Field(gt=0.0, le=100.0)] = 1.0
    hemisphere_centre_m: tuple[float, float] = (0.0, 0.0)


class ModalFile(BaseModel):
    """The whole file."""

    model_config = _CFG
    meta: ModalMeta
    modes: Annotated[tuple[Mode, ...], Field(min_length=1)]
    points: Annotated[tuple[Point, ...], Field(min_length=1)]
    acoustics: Acoustics = Acoustics()

    @model_validator(mode="after")
    def _check(self) -> ModalFile:
        n = len(self.modes)
        names = [p.name for p in self.points]
        dup = sorted({x for x in names if names.count(x) > 1})
        if dup:
            raise ValueError(f"points: duplicate name {dup[0]!r}")
        for i, p in enumerate(self.points):
            if len(p.shape) != n:
                raise ValueError(
                    f"points[{i}] ({p.name}).shape: {len(p.shape)} rows, the set has {n} modes"
                )
            if p.rotation_1_m is not None and len(p.rotation_1_m) != n:
                raise ValueError(
                    f"points[{i}] ({p.name}).rotation_1_m: {len(p.rotation_1_m)} rows, the set "
                    f"has {n} modes"
                )
            if p.role is not None and p.rotation_1_m is None:
                raise ValueError(
                    f"points[{i}] ({p.name}).rotation_1_m: a load point ({p.role}) needs "
                    "rotations (moments act there); give zeros if the shapes have none"
                )
        roles = [p.role for p in self.points if p.role is not None]
        dup = sorted({r for r in roles if roles.count(r) > 1})
        if dup:
            raise ValueError(f"points: role {dup[0]!r} given to more than one point")
        if "valve_plate" not in roles:
            raise ValueError("points: no point has role 'valve_plate' (000 P1: required)")
        return self


def _one_line(exc: ValidationError) -> str:
    err = exc.errors()[0]
    loc = ".".join(str(x) for x in err["loc"] if x not in ("function-after", "tuple"))
    msg = str(err["msg"]).removeprefix("Value error, ")
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif err["type"] == "missing":
        msg = "missing"
    return f"{loc}: {msg}" if loc else msg


@dataclass(frozen=True)
class ModalSet:
    """A validated modal set with its shapes as arrays.

    Attributes
    ----------
    spec : ModalFile
        The validated file content.
    source : str
        File it was read from.
    """

    spec: ModalFile
    source: str

    @property
    def id(self) -> str:
        """The set id."""
        return self.spec.meta.id

    @cached_property
    def frequency_hz(self) -> FloatArray:
        """Natural frequencies. [Hz]"""
        return np.array([m.frequency_hz for m in self.spec.modes])

    @cached_property
    def omega_rad_s(self) -> FloatArray:
        """Natural angular frequencies. [rad/s]"""
        return 2.0 * math.pi * self.frequency_hz

    @cached_property
    def damping(self) -> FloatArray:
        """Damping ratios. [-]"""
        return np.array([m.damping_ratio for m in self.spec.modes])

    @cached_property
    def modal_mass_kg(self) -> FloatArray:
        """Modal masses. [kg]"""
        return np.array([m.modal_mass_kg for m in self.spec.modes])

    @cached_property
    def _points(self) -> dict[str, Point]:
        return {p.name: p for p in self.spec.points}

    @property
    def point_names(self) -> list[str]:
        """Names of all points, in file order."""
        return [p.name for p in self.spec.points]

    def point(self, name: str) -> Point:
        """One point by name (one-line error naming the known ones)."""
        try:
            return self._points[name]
        except KeyError:
            raise ConfigError(
                f"{where(self.source)}: no point {name!r} (points: {', '.join(self.point_names)})"
            ) from None

    def role_point(self, role: str) -> Point | None:
        """The point with a load role, or None."""
        for p in self.spec.points:
            if p.role == role:
                return p
        return None

    def shape6(self, name: str) -> FloatArray:
        """Mode shapes at a point as ``(n_modes, 6)``: x y z [-], rx ry rz [1/m]."""
        p = self.point(name)
        rot = np.zeros((len(p.shape), 3)) if p.rotation_1_m is None else np.array(p.rotation_1_m)
        return np.hstack([np.array(p.shape, dtype=np.float64), rot])

    @cached_property
    def patches(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Radiating patches: positions ``(P, 3)`` [m], areas ``(P,)`` [m2] and normal shape
        values ``(n_modes, P)`` [-]."""
        pos, area, psi = [], [], []
        for p in self.spec.points:
            if p.normal is None or p.area_m2 is None:
                continue
            pos.append(p.position_m)
            area.append(p.area_m2)
            psi.append(np.array(p.shape) @ np.array(p.normal))
        if not pos:
            return np.empty((0, 3)), np.empty(0), np.empty((len(self.spec.modes), 0))
        return np.array(pos), np.array(area), np.array(psi).T

    def accelerometers(self) -> list[tuple[str, str]]:
        """Default accelerometer channels: ``(point, axis)`` of every point with ``axes``."""
        return [(p.name, a) for p in self.spec.points if p.axes for a in p.axes]


def _data_dir() -> Any:
    return files("pumpfdi.vibro").joinpath("data")


def modal_sets() -> tuple[str, ...]:
    """Ids of the shipped modal sets.

    Returns
    -------
    tuple of str
        E.g. ``("eha-mbd7", "swash-9-71cc")``.

    Examples
    --------
    >>> "swash-9-71cc" in modal_sets()
    True
    """
    out = []
    for f in _data_dir().iterdir():
        if f.name.startswith("modal_") and f.name.endswith(".toml"):
            out.append(f.name.removeprefix("modal_").removesuffix(".toml"))
    return tuple(sorted(out))


def load_modal(source: str | PathLike[str]) -> ModalSet:
    """Load a modal set: a shipped id (``modal_sets()``) or a TOML file (see :func:`_load`)."""
    if str(source) in modal_sets():
        return _shipped(str(source))
    return _load(source)


@lru_cache(maxsize=8)
def _shipped(set_id: str) -> ModalSet:
    return _load(set_id)


def _load(source: str | PathLike[str]) -> ModalSet:
    """Load a modal set from a shipped id or a TOML file.

    Parameters
    ----------
    source : str or path
        Shipped id or file path.

    Returns
    -------
    ModalSet
        The validated set.

    Raises
    ------
    ConfigError
        Unknown id, unreadable file, or a missing/inconsistent field (one line naming the
        file and the field).

    Examples
    --------
    >>> m = _load("swash-9-71cc")
    >>> m.frequency_hz.tolist()
    [960.6, 1034.2, 1747.4, 2098.4, 2910.2]
    """
    text_src = str(source)
    if text_src in modal_sets():
        name = f"modal_{text_src}.toml"
        text = _data_dir().joinpath(name).read_text(encoding="utf-8")
        label = f"modal set {text_src}"
    else:
        path = Path(source)
        if not path.is_file():
            raise ConfigError(
                f"{where(path)}: not a file nor a shipped modal set (shipped: "
                f"{', '.join(modal_sets())})"
            )
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError(f"{where(path)}: cannot read ({exc})") from exc
        label = str(path)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{label}: not valid TOML ({exc})") from exc
    try:
        spec = ModalFile.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(f"{label}: {_one_line(exc)}") from exc
    return ModalSet(spec, label)


def default_modal_for(pump_id: str) -> ModalSet:
    """The shipped modal set of a parameter set id (one-line error when there is none)."""
    for sid in modal_sets():
        m = load_modal(sid)
        if m.spec.meta.pump_id == pump_id:
            return m
    raise ConfigError(
        f"modal: no shipped modal set for pump {pump_id!r} (shipped: {', '.join(modal_sets())});"
        " pass one with --modal FILE"
    )
