"""Channel maps: which source field fills which canonical channel, in what unit (TOML, pydantic).

A channel map is a TOML file with a ``[meta]`` table and one ``[[channel]]`` table per mapped
field::

    [meta]
    id = "eha-can-example"
    schema_version = 1
    description = "..."
    dbc = "eha_pump.dbc"      # optional: CAN database, relative to the map file
    time_column = "time"      # optional: time column of tables (default: time_s, time, t, ...)
    time_unit = "s"           # optional: unit of that column (s, ms, us, ns)

    [[channel]]
    channel = "p_a_pa"        # canonical channel (pumpfdi.run.is_channel)
    source = "can"            # "can" | "mcap" | "table" | "mdf"
    message = "EHA_Pressure"  # CAN message / MCAP topic / MDF group (index or name); not for tables
    signal = "PortA"          # CAN signal / MCAP field path (a.b[0].c) / table column / MDF channel
    unit = "bar"              # unit of value_in_unit (pumpfdi.units, must convert to the SI unit)
    scale = 1.0               # value_in_unit = raw * scale + offset
    offset = 0.0
    required = true           # optional: false lets a replay go on without this field (reported)
    frame_id = 0x0CF00400     # optional (CAN): decode only this arbitration id (J1939 source pick)
    bus = 1                   # optional (CAN): only frames of this channel, as python-can reports
                              # it (``pumpfdi replay --inspect LOG`` lists each id's buses)

Validation uses pydantic v2 (``extra="forbid"``): a non-canonical channel, a unit that does not
convert to the channel's SI unit or a channel mapped twice fails with one line naming the map
file, the entry and the reason. Missing messages, signals and columns are found at replay time
by the readers, which name the entry with :meth:`ChannelMap.label`.

The shipped example map and the EHA pump DBC are package data in ``pumpfdi/replay/data/``;
:func:`load_map` also accepts a shipped map's id (``"eha-can-example"``).
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from importlib import resources
from os import PathLike
from pathlib import Path
from typing import Any, Final, Literal

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from pumpfdi.errors import ConfigError, PumpfdiError, where
from pumpfdi.run import channel_unit, is_channel
from pumpfdi.tomlio import loads_toml, read_text_file
from pumpfdi.units import UNITS, canonical_unit

Source = Literal["can", "mcap", "table", "mdf"]

#: Time-column names tried, in order, when a map does not name one.
TIME_COLUMNS: Final = ("time_s", "time", "timestamp", "t", "Time", "Timestamp", "t_s")

_PATH_RX: Final = re.compile(r"^[A-Za-z_@$][\w@$-]*(\[\d+\])*(\.[A-Za-z_@$][\w@$-]*(\[\d+\])*)*$")
_TOKEN_RX: Final = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def _unit_si(unit: str) -> str:
    return UNITS[canonical_unit(unit)][0]


class MapMeta(BaseModel):
    """The ``[meta]`` table of a channel map."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    id: str = Field(min_length=1)
    schema_version: Literal[1]
    description: str = ""
    dbc: str | None = None
    time_column: str | None = None
    time_unit: str = "s"

    @field_validator("time_unit")
    @classmethod
    def _time_unit(cls, value: str) -> str:
        try:
            si = _unit_si(value)
        except PumpfdiError as exc:
            raise ValueError(str(exc)) from None
        if si != "s":
            raise ValueError(f"time unit {value!r} converts to {si}, not s")
        return value


class MapEntry(BaseModel):
    """One ``[[channel]]`` entry: a source field and the canonical channel it fills."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    channel: str
    source: Source
    message: str | None = None
    signal: str = Field(min_length=1)
    unit: str
    scale: float = 1.0
    offset: float = 0.0
    required: bool = True
    frame_id: int | None = Field(default=None, ge=0, le=0x1FFFFFFF)
    bus: int | str | None = None

    @field_validator("channel")
    @classmethod
    def _canonical(cls, value: str) -> str:
        if not is_channel(value):
            raise ValueError(f"{value!r} is not a canonical channel (pumpfdi.run.CHANNELS)")
        return value

    @field_validator("scale", "offset")
    @classmethod
    def _finite(cls, value: float) -> float:
        if not math.isfinite(value):
            raise ValueError("must be finite")
        return value

    @model_validator(mode="after")
    def _consistent(self) -> MapEntry:
        try:
            si = _unit_si(self.unit)
        except PumpfdiError as exc:
            raise ValueError(str(exc)) from None
        want = channel_unit(self.channel)
        if si != want:
            raise ValueError(
                f"unit {self.unit!r} converts to {si}, but {self.channel} is in {want}"
            )
        if self.scale == 0.0:
            raise ValueError("scale must not be 0")
        if self.source in ("can", "mcap") and not self.message:
            what = "CAN message name" if self.source == "can" else "MCAP topic"
            raise ValueError(f"source {self.source!r} needs message (the {what})")
        if self.source == "table" and self.message:
            raise ValueError("source 'table' takes no message (the signal is the column)")
        if self.source == "mcap" and not _PATH_RX.match(self.signal):
            raise ValueError(f"signal {self.signal!r} is not a field path like a.b[0].c")
        if self.frame_id is not None and self.source != "can":
            raise ValueError("frame_id applies to source 'can' only")
        if self.bus is not None and self.source != "can":
            raise ValueError("bus applies to source 'can' only")
        return self

    def to_si(self, raw: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Source values to SI: ``to_si(raw * scale + offset, unit)``.

        Parameters
        ----------
        raw : array_like
            Decoded source values (DBC physical value, MCAP field, column). [-]

        Returns
        -------
        ndarray
            Values in the channel's SI unit. [-]
        """
        _, k, b = UNITS[canonical_unit(self.unit)]
        return (np.asarray(raw, dtype=np.float64) * self.scale + self.offset) * k + b

    def from_si(self, value_si: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Inverse of :meth:`to_si` (SI values to raw source values, used by the writers).

        Parameters
        ----------
        value_si : array_like
            Values in the channel's SI unit. [-]

        Returns
        -------
        ndarray
            Raw source values. [-]
        """
        _, k, b = UNITS[canonical_unit(self.unit)]
        return ((np.asarray(value_si, dtype=np.float64) - b) / k - self.offset) / self.scale


class _MapFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    meta: MapMeta
    channel: list[MapEntry] = Field(min_length=1)

    @model_validator(mode="after")
    def _unique(self) -> _MapFile:
        seen: dict[str, int] = {}
        for i, entry in enumerate(self.channel):
            if entry.channel in seen:
                raise ValueError(
                    f"channel {entry.channel} is mapped twice (entries {seen[entry.channel]} "
                    f"and {i})"
                )
            seen[entry.channel] = i
        return self


@dataclass(frozen=True)
class ChannelMap:
    """A validated channel map and the file it came from.

    Parameters
    ----------
    path : Path
        The map file (used in error messages and to resolve ``meta.dbc``).
    meta : MapMeta
        The ``[meta]`` table.
    entries : tuple of MapEntry
        The ``[[channel]]`` entries in file order.
    """

    path: Path
    meta: MapMeta
    entries: tuple[MapEntry, ...]

    def label(self, index: int) -> str:
        """``"<map file>: channel[i] (p_a_pa <- can EHA_Pressure.PortA)"`` for error lines."""
        e = self.entries[index]
        field = f"{e.message}.{e.signal}" if e.message else e.signal
        return f"{self.path}: channel[{index}] ({e.channel} <- {e.source} {field})"

    def by_source(self, source: Source) -> list[tuple[int, MapEntry]]:
        """The ``(index, entry)`` pairs reading from ``source``."""
        return [(i, e) for i, e in enumerate(self.entries) if e.source == source]

    @property
    def sources(self) -> set[str]:
        """Source kinds this map reads."""
        return {e.source for e in self.entries}

    def dbc_path(self) -> Path | None:
        """The CAN database named by ``meta.dbc`` (relative to the map file), if any."""
        if self.meta.dbc is None:
            return None
        p = Path(self.meta.dbc)
        return p if p.is_absolute() else self.path.parent / p


def data_path(name: str) -> Path:
    """Path of a file shipped in ``pumpfdi/replay/data``.

    Parameters
    ----------
    name : str
        File name, e.g. ``"eha_pump.dbc"``.

    Returns
    -------
    Path
        The file on disk.
    """
    return Path(str(resources.files("pumpfdi.replay").joinpath("data", name)))


def shipped_maps() -> dict[str, Path]:
    """Shipped channel maps: map id -> file.

    Returns
    -------
    dict
        ``{"eha-can-example": Path(...)}`` and any other shipped map.

    Examples
    --------
    >>> "eha-can-example" in shipped_maps()
    True
    """
    out: dict[str, Path] = {}
    folder = data_path("")
    for p in sorted(folder.glob("*.toml")):
        try:
            meta = loads_toml(p.read_text(encoding="utf-8"), str(p)).get("meta", {})
        except (OSError, tomllib.TOMLDecodeError, ConfigError):
            continue
        out[str(meta.get("id", p.stem))] = p
    return out


def shipped_dbc() -> Path:
    """The shipped EHA pump CAN database (``eha_pump.dbc``).

    Returns
    -------
    Path
        The DBC file.
    """
    return data_path("eha_pump.dbc")


def _format_error(path: Path, exc: ValidationError, raw: dict[str, Any]) -> str:
    errors = exc.errors()
    first = errors[0]
    loc = list(first["loc"])
    text = ""
    for i, part in enumerate(loc):
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += ("." if i else "") + str(part)
    if len(loc) >= 2 and loc[0] == "channel" and isinstance(loc[1], int):
        entries = raw.get("channel")
        if (
            isinstance(entries, list)
            and loc[1] < len(entries)
            and isinstance(entries[loc[1]], dict)
        ):
            name = entries[loc[1]].get("channel")
            if name is not None:
                text += f" ({name})"
    msg = str(first["msg"]).removeprefix("Value error, ")
    more = f" (+{len(errors) - 1} more)" if len(errors) > 1 else ""
    return f"{where(path, text or None)}: {msg}{more}"


def parse_map(text: str, path: str | PathLike[str] = "<map>") -> ChannelMap:
    """Validate a channel map given as TOML text.

    Parameters
    ----------
    text : str
        TOML document.
    path : str or path
        Name used in error messages and to resolve ``meta.dbc``.

    Returns
    -------
    ChannelMap
        The validated map.

    Raises
    ------
    ConfigError
        One line naming the file, the entry and the reason.

    Examples
    --------
    >>> m = parse_map('''
    ... [meta]
    ... id = "x"
    ... schema_version = 1
    ... [[channel]]
    ... channel = "p_a_pa"
    ... source = "table"
    ... signal = "pa_bar"
    ... unit = "bar"
    ... ''', "x.toml")
    >>> float(m.entries[0].to_si(2.0))
    200000.0
    """
    p = Path(path)
    try:
        raw = loads_toml(text, where(p))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{where(p)}: not valid TOML ({exc})") from exc
    try:
        doc = _MapFile.model_validate(raw)
    except ValidationError as exc:
        raise ConfigError(_format_error(p, exc, raw)) from None
    return ChannelMap(p, doc.meta, tuple(doc.channel))


def load_map(spec: str | PathLike[str]) -> ChannelMap:
    """Load a channel map from a TOML file or a shipped map's id.

    Parameters
    ----------
    spec : str or path
        Path of a map file, or the id of a shipped map (see :func:`shipped_maps`).

    Returns
    -------
    ChannelMap
        The validated map.

    Raises
    ------
    ConfigError
        If the file is missing or unreadable or the map is invalid.

    Examples
    --------
    >>> load_map("eha-can-example").entries[0].channel
    'p_a_pa'
    """
    p = Path(spec)
    if not p.exists():
        shipped = shipped_maps()
        if str(spec) in shipped:
            p = shipped[str(spec)]
        else:
            known = ", ".join(shipped) or "none"
            raise ConfigError(f"{where(p)}: no such map file or shipped map (shipped: {known})")
    if p.is_dir():
        raise ConfigError(f"{where(p)}: is a directory, not a channel map file")
    try:
        text = read_text_file(p, where(p))  # bounded, never blocks on a FIFO
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{where(p)}: cannot read ({exc})") from exc
    return parse_map(text, p)


def parse_field_path(path: str) -> list[str | int]:
    """Split an MCAP field path into keys and indices.

    Parameters
    ----------
    path : str
        Dotted path with ``[i]`` indices, e.g. ``"pose.position[2]"``.

    Returns
    -------
    list
        Keys (str) and indices (int).

    Examples
    --------
    >>> parse_field_path("data.values[3].x")
    ['data', 'values', 3, 'x']
    """
    return [k if k else int(i) for k, i in _TOKEN_RX.findall(path)]


def get_field(message: Any, tokens: list[str | int]) -> Any:
    """Follow parsed field-path tokens into a decoded message (dicts, lists, attributes).

    Parameters
    ----------
    message : Any
        Decoded message (dict from JSON, or an object from protobuf / ROS 2).
    tokens : list
        From :func:`parse_field_path`.

    Returns
    -------
    Any
        The field value.

    Raises
    ------
    KeyError
        If a key or index is absent.

    Examples
    --------
    >>> get_field({"a": [{"b": 2.5}]}, ["a", 0, "b"])
    2.5
    """
    value = message
    for tok in tokens:
        if isinstance(tok, int):
            try:
                value = value[tok]
            except (IndexError, KeyError, TypeError):
                raise KeyError(tok) from None
        elif isinstance(value, dict):
            if tok not in value:
                raise KeyError(tok)
            value = value[tok]
        elif hasattr(value, tok):
            value = getattr(value, tok)
        else:
            raise KeyError(tok)
    return value
