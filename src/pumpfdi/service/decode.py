"""Live CAN frames to canonical samples, through the replay layer's channel map and database.

The map and database are those of ``pumpfdi replay`` (:func:`pumpfdi.replay.load_map`,
:func:`pumpfdi.replay.can_io.load_database`); the map is checked against the database by the
replay layer's own :class:`~pumpfdi.replay.can_io.CanDecoder` (a required entry whose message
or signal is missing fails in one line; an optional one is listed), and every value goes
through the map entry's own :meth:`~pumpfdi.replay.maps.MapEntry.to_si`, so a live bus and a
replayed log of it give the same numbers. Frames are decoded by cantools
(``Message.decode``, choices as numbers), as the replay layer decodes them.

What a live bus may throw, each counted (never an exception on the receiving thread):

- ``error_frames``, ``remote_frames``: skipped;
- ``unknown_id``: an id the database does not know (per-id counts kept for the first
  :data:`MAX_IDS` ids); ``unmapped``: a database message the map does not use;
- ``malformed``: a frame that does not decode (too short for its message, bad multiplexer
  value, cantools' decode error);
- ``out_of_range``: a signal outside its database range or a value outside the channel's
  plausibility limits (:mod:`pumpfdi.service.validate`): NaN;
- ``nan``: a NaN or infinite decoded value: NaN;
- ``duplicates``: the same frame (id, time stamp and data) received twice: dropped.

Frames are queued per id by :meth:`FrameDecoder.push` (cheap, on the receiving thread) and
decoded in batches by :meth:`FrameDecoder.drain`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from pumpfdi.replay.maps import ChannelMap, MapEntry
from pumpfdi.service.validate import screen

Array = npt.NDArray[np.float64]

_EXT: Final = 1 << 31
#: Distinct ids with their own counts in the report (the rest are summed). [-]
MAX_IDS: Final = 256
#: Counter names of the decoder.
COUNTERS: Final = (
    "frames",
    "error_frames",
    "remote_frames",
    "unknown_id",
    "unmapped",
    "malformed",
    "out_of_range",
    "nan",
    "duplicates",
)


@dataclass
class _Target:
    signal: str
    entry: MapEntry
    bus: str | None
    lo: float
    hi: float


@dataclass
class _Route:
    message: Any
    targets: list[_Target]
    t: list[float] = field(default_factory=list)
    data: list[bytes] = field(default_factory=list)
    bus: list[str] = field(default_factory=list)
    last: tuple[float, bytes] | None = None


def id_text(key: int) -> str:
    """A routing key as text (``0x123``, ``0x18FF1020x`` for 29-bit ids).

    Examples
    --------
    >>> id_text(0x101), id_text(0x18FF1020 | (1 << 31))
    ('0x101', '0x18FF1020x')
    """
    if key & _EXT:
        return f"0x{key & 0x1FFFFFFF:08X}x"
    return f"0x{key:03X}"


class FrameDecoder:
    """Decode the mapped signals of live CAN frames (module docstring).

    Parameters
    ----------
    channel_map : ChannelMap
        The map (its ``source = "can"`` entries).
    database : CanDatabase
        From :func:`pumpfdi.replay.can_io.load_database`.

    Raises
    ------
    ConfigError
        The map has no CAN entry, or a required entry is not in the database.
    """

    def __init__(self, channel_map: ChannelMap, database: Any) -> None:
        from pumpfdi.errors import ConfigError
        from pumpfdi.replay.can_io import CanDecoder

        checked = CanDecoder(database, channel_map)  # the replay layer's map/database check
        if not checked.entries:
            raise ConfigError(f"{channel_map.path}: the map has no CAN entry to decode live")
        self.map = channel_map
        self.database = database
        self.missing = {channel_map.label(i): why for i, why in checked.missing.items()}
        self.channels = sorted({e.channel for e, _ in checked.entries.values()})
        self._by_msg: dict[int, list[_Target]] = {}
        self._msg_of: dict[int, Any] = {}
        for entry, msg in checked.entries.values():
            sig = msg.get_signal_by_name(entry.signal)
            lo = -math.inf if sig.minimum is None else float(sig.minimum)
            hi = math.inf if sig.maximum is None else float(sig.maximum)
            bus = None if entry.bus is None else str(entry.bus)
            self._by_msg.setdefault(id(msg), []).append(_Target(entry.signal, entry, bus, lo, hi))
            self._msg_of[id(msg)] = msg
        self._by_key: dict[int, Any] = {}
        for m in database.db.messages:
            key = (m.frame_id & 0x1FFFFFFF) | (_EXT if m.is_extended_frame else 0)
            self._by_key.setdefault(key, m)
        self._routes: dict[int, _Route | str] = {}
        self.counts: dict[str, int] = dict.fromkeys(COUNTERS, 0)
        self.by_id: dict[str, dict[str, int]] = {"unknown_id": {}, "malformed": {}}
        self.by_channel: dict[str, dict[str, int]] = {"out_of_range": {}, "nan": {}}
        self.first_error: dict[str, str] = {}

    def _route(self, key: int) -> _Route | str:
        m = self._by_key.get(key)
        if m is None:
            return "unknown_id"
        targets = [
            t
            for t in self._by_msg.get(id(m), [])
            if t.entry.frame_id is None or t.entry.frame_id == key & 0x1FFFFFFF
        ]
        if not targets:
            return "unmapped"
        return _Route(m, targets)

    def _count_id(self, kind: str, key: int) -> None:
        per = self.by_id[kind]
        name = id_text(key)
        if name in per or len(per) < MAX_IDS:
            per[name] = per.get(name, 0) + 1
        else:
            per["other"] = per.get("other", 0) + 1

    def push(
        self,
        t_s: float,
        arbitration_id: int,
        data: bytes,
        *,
        extended: bool = False,
        error: bool = False,
        remote: bool = False,
        bus: Any = None,
    ) -> None:
        """Queue one frame (cheap: routing and counting only).

        Parameters
        ----------
        t_s : float
            Receive time stamp. [s]
        arbitration_id : int
            Frame id (11 or 29 bit). [-]
        data : bytes
            Payload.
        extended : bool
            29-bit id.
        error, remote : bool
            Error or remote frame (skipped, counted).
        bus : any
            The channel it arrived on (for map entries pinned to a bus).
        """
        c = self.counts
        c["frames"] += 1
        if error:
            c["error_frames"] += 1
            return
        if remote:
            c["remote_frames"] += 1
            return
        key = (arbitration_id & 0x1FFFFFFF) | (_EXT if extended else 0)
        route = self._routes.get(key)
        if route is None:
            route = self._routes[key] = self._route(key)
        if isinstance(route, str):
            c[route] += 1
            if route == "unknown_id":
                self._count_id("unknown_id", key)
            return
        payload = bytes(data)
        if route.last is not None and route.last == (t_s, payload):
            c["duplicates"] += 1
            return
        route.last = (t_s, payload)
        route.t.append(float(t_s))
        route.data.append(payload)
        route.bus.append("" if bus is None else str(bus))

    def push_message(self, msg: Any) -> None:
        """Queue a ``can.Message``."""
        self.push(
            msg.timestamp,
            msg.arbitration_id,
            msg.data,
            extended=msg.is_extended_id,
            error=msg.is_error_frame,
            remote=msg.is_remote_frame,
            bus=msg.channel,
        )

    @property
    def pending(self) -> int:
        """Frames queued and not yet decoded. [-]"""
        return sum(len(r.t) for r in self._routes.values() if not isinstance(r, str))

    def drain(self) -> dict[str, tuple[Array, Array]]:
        """Decode every queued frame into per-channel ``(time, SI value)`` arrays.

        Returns
        -------
        dict
            Channel -> ``(t_s, values)``, each in arrival order (values NaN where a sample
            was out of range or not a number).
        """
        raw: dict[str, tuple[list[float], list[float], list[int], MapEntry]] = {}
        for key, route in self._routes.items():
            if isinstance(route, str) or not route.t:
                continue
            ts, datas, buses = route.t, route.data, route.bus
            route.t, route.data, route.bus = [], [], []
            decode = route.message.decode
            for t, d, b in zip(ts, datas, buses, strict=True):
                try:
                    vals = decode(d, decode_choices=False)
                except Exception as exc:  # cantools DecodeError, bitstruct errors, bad mux
                    self.counts["malformed"] += 1
                    self._count_id("malformed", key)
                    self.first_error.setdefault(id_text(key), f"{type(exc).__name__}: {exc}")
                    continue
                for tg in route.targets:
                    if tg.bus is not None and tg.bus != b:
                        continue
                    v = vals.get(tg.signal)
                    if v is None:
                        continue
                    fv = float(v)
                    slot = raw.get(tg.entry.channel)
                    if slot is None:
                        slot = raw[tg.entry.channel] = ([], [], [], tg.entry)
                    if math.isfinite(fv) and not tg.lo <= fv <= tg.hi:
                        slot[2].append(len(slot[0]))  # outside the database's range
                    slot[0].append(t)
                    slot[1].append(fv)
        out: dict[str, tuple[Array, Array]] = {}
        for ch, (t_l, v_l, flagged, entry) in raw.items():
            si = entry.to_si(np.asarray(v_l, dtype=np.float64))
            nan = int((~np.isfinite(si)).sum())
            if flagged:
                si[flagged] = np.nan
            si, bad, _ = screen(ch, si)
            if bad + len(flagged):
                self._bad("out_of_range", ch, bad + len(flagged))
            if nan:
                self._bad("nan", ch, nan)
            out[ch] = (np.asarray(t_l, dtype=np.float64), si)
        return out

    def _bad(self, kind: str, channel: str, n: int = 1) -> None:
        self.counts[kind] += n
        per = self.by_channel[kind]
        per[channel] = per.get(channel, 0) + n

    def report(self) -> dict[str, Any]:
        """Counts, per-id and per-channel breakdowns, first decode error per id."""
        return {
            "counts": dict(self.counts),
            "by_id": {k: dict(v) for k, v in self.by_id.items()},
            "by_channel": {k: dict(v) for k, v in self.by_channel.items()},
            "first_error": dict(list(self.first_error.items())[:MAX_IDS]),
            "missing_entries": dict(self.missing),
        }
