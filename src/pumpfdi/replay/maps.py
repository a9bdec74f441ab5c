"""Channel maps: which source field fills which canonical channel, in what unit (TOML, pydantic).

A channel map is a TOML file with a ``[meta]`` table and one ``[[channel]]`` table per mapped
field; every key, the order of the conversions, units, gauge pressures, clocks and complete
examples are in ``docs/channel-maps.md`` (the user documentation; ``tests/replay/
test_docs_maps.py`` keeps it in step with this schema).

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
from pumpfdi.units import conversion

Source = Literal["can", "mcap", "table", "mdf"]

#: Time-column names tried, in order, when a map does not name one.
TIME_COLUMNS: Final = ("time_s", "time", "timestamp", "t", "Time", "Timestamp", "t_s")

_PATH_RX: Final = re.compile(r"^[A-Za-z_@$][\w@$-]*(\[\d+\])*(\.[A-Za-z_@$][\w@$-]*(\[\d+\])*)*$")
_TOKEN_RX: Final = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def _unit_si(unit: str) -> str:
    return conversion(unit).si


#: Time sources of an MCAP entry besides a field path (``time`` key).
MCAP_TIMES: Final = ("log_time", "publish_time")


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
    unit: str | None = None
    scale: float = 1.0
    offset: float = 0.0
    required: bool = True
    frame_id: int | None = Field(default=None, ge=0, le=0x1FFFFFFF)
    bus: int | str | None = None

    ambient_pa: float | None = Field(default=None, gt=0.0)
    bit_offset: int | None = Field(default=None, ge=0, le=63)
    bit_length: int = Field(default=1, ge=1, le=64)
    time: str = "log_time"
    time_unit: str | None = None

    @field_validator("channel")
    @classmethod
    def _canonical(cls, value: str) -> str:
        if not is_channel(value):
            import difflib

            from pumpfdi.run import CHANNEL_PATTERNS, CHANNELS

            names = [c for c in CHANNELS if c != "time_s"]
            close = difflib.get_close_matches(value, names, n=3, cutoff=0.5)
            hint = f"did you mean {', '.join(close)}? " if close else ""
            raise ValueError(
                f"{value!r} is not a canonical channel ({hint}known: {', '.join(names)}, "
                f"patterns {', '.join(CHANNEL_PATTERNS)}; docs/channel-maps.md)"
            )
        return value

    @field_validator("scale", "offset")
    @classmethod
    def _finite(cls, value: float) -> float:
        if not math.isfinite(value):
            raise ValueError("must be finite")
        return value

    @model_validator(mode="after")
    def _consistent(self) -> MapEntry:
        want = channel_unit(self.channel)
        if self.unit is None:
            if self.source != "can":
                raise ValueError("unit: required (only a CAN entry may take its DBC's unit)")
            if self.ambient_pa is not None:
                raise ValueError("ambient_pa needs the gauge unit written in the map")
            return self  # the database's unit, checked when the database is loaded
        try:
            conv = conversion(self.unit, want)
        except PumpfdiError as exc:
            raise ValueError(f"{exc}; {self.channel} is in {want}") from None
        if self.bit_offset is not None and self.source == "can":
            raise ValueError("bit_offset: a CAN bit field is a signal of the database; map it")
        if self.ambient_pa is not None and not conv.gauge:
            raise ValueError(
                f"ambient_pa applies to gauge units (psig, barg, kPag), not {self.unit!r}"
            )
        if self.source != "mcap" and (self.time != "log_time" or self.time_unit is not None):
            raise ValueError("time and time_unit apply to source 'mcap' only (tables: meta)")
        if self.time not in MCAP_TIMES and not _PATH_RX.match(self.time):
            raise ValueError(
                f"time {self.time!r} is not log_time, publish_time or a field path like "
                "header.stamp"
            )
        if self.time_unit is not None:
            if self.time in MCAP_TIMES:
                raise ValueError(f"time_unit applies to a time field, not to {self.time}")
            if conversion(self.time_unit).si != "s":
                raise ValueError(f"time_unit {self.time_unit!r} is not a unit of time")
        if self.scale == 0.0:
            raise ValueError("scale must not be 0")
        from pumpfdi.replay.formats import by_name  # each format checks its own entries

        problem = by_name(self.source).check_entry(self)
        if problem:
            raise ValueError(problem)
        if self.frame_id is not None and self.source != "can":
            raise ValueError("frame_id applies to source 'can' only")
        if self.bus is not None and self.source != "can":
            raise ValueError("bus applies to source 'can' only")
        return self

    def _unit(self) -> str:
        if self.unit is None:
            raise ConfigError(
                f"{self.channel}: no unit (a CAN entry without unit takes the DBC signal's "
                "unit; load the map through a replay with its database)"
            )
        return self.unit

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
        conv = conversion(self._unit(), channel_unit(self.channel))
        value = np.asarray(raw, dtype=np.float64)
        if self.bit_offset is not None:  # a field of a packed integer word
            ok = np.isfinite(value)
            word = np.where(ok, value, 0.0).astype(np.int64)
            bits = (word >> self.bit_offset) & ((1 << self.bit_length) - 1)
            value = np.where(ok, bits.astype(np.float64), np.nan)
        value = value * self.scale + self.offset
        return np.asarray(conv.to_si(value, self.ambient_pa), dtype=np.float64)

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
        conv = conversion(self._unit(), channel_unit(self.channel))
        value = np.asarray(conv.from_si(value_si, self.ambient_pa), dtype=np.float64)
        return (value - self.offset) / self.scale


class _MapFile(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    meta: MapMeta
    channel: list[MapEntry] = Field(min_length=1)

    @model_validator(mode="after")
    def _unique(self) -> _MapFile:
        tables = any(e.source == "table" for e in self.channel)
        for key in ("time_column", "time_unit"):
            if key in self.meta.model_fields_set and not tables:
                raise ValueError(
                    f"meta.{key} applies to table sources only and this map has none (for an "
                    "MCAP topic's clock set time = 'publish_time' or a field path per channel)"
                )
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
    def notes(self) -> list[str]:
        """What a replay should say about the map itself (assumed references)."""
        out = []
        for i, e in enumerate(self.entries):
            if e.unit is not None and e.ambient_pa is None and conversion(e.unit).gauge:
                out.append(
                    f"{self.label(i)}: gauge unit {e.unit!r} referenced to the standard "
                    "atmosphere, 101325 Pa (set ambient_pa to the rig's ambient pressure)"
                )
        return out

    @property
    def sources(self) -> set[str]:
        """Source kinds this map reads."""
        return {e.source for e in self.entries}

    def with_database_units(self, database: Any) -> ChannelMap:
        """The map with each CAN entry that has no ``unit`` given its DBC signal's unit.

        Raises
        ------
        ConfigError
            A signal without a unit in the database, or one of the wrong dimension (naming the
            entry and the database's spelling).
        """
        entries = list(self.entries)
        changed = False
        for i, e in enumerate(entries):
            if e.unit is not None or e.source != "can":
                continue
            try:
                sig = database.db.get_message_by_name(e.message).get_signal_by_name(e.signal)
            except KeyError:
                continue  # reported by the decoder, with close names
            unit = (sig.unit or "").strip()
            if not unit:
                raise ConfigError(
                    f"{self.label(i)}: no unit in the map and none in {database.path.name} "
                    f"for {e.message}.{e.signal}: give unit"
                )
            want = channel_unit(e.channel)
            try:
                conversion(unit, want)
            except PumpfdiError as exc:
                raise ConfigError(
                    f"{self.label(i)}: the DBC's unit of {e.message}.{e.signal}: {exc}; "
                    f"{e.channel} is in {want} (give unit in the map)"
                ) from None
            entries[i] = e.model_copy(update={"unit": unit})
            changed = True
        return ChannelMap(self.path, self.meta, tuple(entries)) if changed else self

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
