"""CAN log and database inspection: ids, lengths, buses, time spans, decoded signal ranges.

What ``pumpfdi replay --inspect`` prints for CAN logs and databases, so a user can write a
channel map (the listing a CANalyzer trace or ``cantools dump`` gives). Reads through
:mod:`pumpfdi.replay.can_io` (python-can readers, cantools decoding).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

from pumpfdi.replay.can_io import (
    _EXT,
    CanDatabase,
    CanDecoder,
    id_text,
    iter_frames,
    open_can_log,
)
from pumpfdi.replay.inputs import collect_warnings
from pumpfdi.replay.maps import ChannelMap

__all__ = ["CanInspection", "IdStats", "database_lines", "inspect_can"]


def database_lines(database: CanDatabase) -> list[str]:
    """A database's messages and signals (id, length, cycle time, unit, range, mux, choices).

    Parameters
    ----------
    database : CanDatabase
        The database.

    Returns
    -------
    list of str
        Lines for ``pumpfdi replay --inspect DB``.

    Examples
    --------
    >>> from pumpfdi.replay.can_io import load_database
    >>> from pumpfdi.replay.maps import shipped_dbc
    >>> database_lines(load_database(shipped_dbc()))[1]
    '  0x100        EHA_Pressure             8 bytes, cycle 1 ms'
    """
    db = database.db
    out = [f"{database.path}: CAN database, {len(db.messages)} messages"]
    for m in sorted(db.messages, key=lambda m: (m.frame_id, m.name)):
        key = m.frame_id | (_EXT if m.is_extended_frame else 0)
        cycle = f", cycle {m.cycle_time} ms" if m.cycle_time else ""
        proto = f", {m.protocol}" if m.protocol else ""
        out.append(f"  {id_text(key):12s} {m.name:24s} {m.length} bytes{cycle}{proto}")
        for s in m.signals:
            rng = f"[{s.minimum}..{s.maximum}]" if s.minimum is not None else ""
            mux = " (multiplexer)" if s.is_multiplexer else ""
            if s.multiplexer_ids:
                mux = f" (when {s.multiplexer_signal} in {s.multiplexer_ids})"
            choices = f" choices {dict(s.choices)}" if s.choices else ""
            out.append(
                f"      {s.name:24s} {s.unit or '-':8s} x{s.scale}+{s.offset} {rng}{mux}{choices}"
            )
    out.extend(f"  note: {n}" for n in database.notes)
    return out


@dataclass
class IdStats:
    """Per-id statistics of :func:`inspect_can`."""

    key: int
    count: int = 0
    t_first_s: float = 0.0
    t_last_s: float = 0.0
    lengths: set[int] = field(default_factory=set)
    fd: bool = False
    name: str | None = None
    buses: set[str] = field(default_factory=set)
    signals: dict[str, list[float]] = field(default_factory=dict)  # name -> [n, min, max]
    decode_errors: int = 0


@dataclass
class CanInspection:
    """What :func:`inspect_can` found."""

    path: Path
    frames: int
    error_frames: int
    remote_frames: int
    ids: dict[int, IdStats]
    notes: list[str]

    def lines(self) -> list[str]:
        """Text for ``pumpfdi replay --inspect``."""
        out = [
            f"{self.path}: CAN log, {self.frames} frames, {len(self.ids)} ids, "
            f"{self.error_frames} error frames, {self.remote_frames} remote frames"
        ]
        for key in sorted(self.ids):
            s = self.ids[key]
            span = s.t_last_s - s.t_first_s
            rate = f", {(s.count - 1) / span:.4g} Hz" if s.count > 1 and span > 0 else ""
            dl = "/".join(str(x) for x in sorted(s.lengths))
            dl += f"  bus {'/'.join(sorted(s.buses))}"
            head = f"  {id_text(key):12s} {s.name or '(not in database)':24s} x{s.count}"
            out.append(
                f"{head}  len {dl}{' FD' if s.fd else ''}  "
                f"{s.t_first_s:.6f}..{s.t_last_s:.6f} s{rate}"
            )
            if s.decode_errors:
                out.append(f"      {s.decode_errors} frame(s) failed to decode")
            for sig, (cnt, lo, hi) in s.signals.items():
                out.append(f"      {sig:24s} x{int(cnt)}  {lo:.6g} .. {hi:.6g}")
        if not self.frames:
            out.append("  note: no CAN frame found (the reader skipped every line or record)")
        out.extend(f"  note: {n}" for n in self.notes)
        return out


def inspect_can(
    path: str | PathLike[str], database: CanDatabase | None = None, progress: bool = False
) -> CanInspection:
    """List the ids of a CAN log with counts, lengths and time span (and signals with a DB).

    Parameters
    ----------
    path : str or path
        The CAN log.
    database : CanDatabase or None
        When given, each known id is named and its signals decoded (count, min, max).
    progress : bool
        Show a progress bar on large files.

    Returns
    -------
    CanInspection
        Per-id statistics.
    """
    p = Path(path)
    ids: dict[int, IdStats] = {}
    notes: list[str] = [] if database is None else list(database.notes)
    decoder_msgs: dict[int, Any] = {}
    n = err = rtr = 0
    helper = None
    if database is not None:
        helper = CanDecoder(database, _empty_map())
    damage: list[Any] = []
    with collect_warnings(notes), open_can_log(p) as reader:
        for msg in iter_frames(reader, p, progress, damage):
            n += 1
            if msg.is_error_frame:
                err += 1
                continue
            if msg.is_remote_frame:
                rtr += 1
            key = msg.arbitration_id | _EXT if msg.is_extended_id else msg.arbitration_id
            s = ids.get(key)
            t = msg.timestamp
            if s is None:
                s = ids[key] = IdStats(key, t_first_s=t, t_last_s=t)
                if helper is not None:
                    m = helper.message(key)
                    if m is not None:
                        s.name = m.name
                        decoder_msgs[key] = m
            s.count += 1
            s.t_first_s = min(s.t_first_s, t)
            s.t_last_s = max(s.t_last_s, t)
            s.lengths.add(len(msg.data))
            s.buses.add(str(msg.channel))
            s.fd = s.fd or bool(msg.is_fd)
            m = decoder_msgs.get(key)
            if m is None or msg.is_remote_frame:
                continue
            try:
                values = m.decode(msg.data, False)
            except Exception:  # counted, shown by lines()
                s.decode_errors += 1
                continue
            for name, v in values.items():
                try:
                    x = float(v)
                except (TypeError, ValueError):
                    continue
                st = s.signals.get(name)
                if st is None:
                    s.signals[name] = [1.0, x, x]
                else:
                    st[0] += 1
                    st[1] = min(st[1], x)
                    st[2] = max(st[2], x)
    notes.extend(d.text() for d in damage)
    if not n and damage:
        from pumpfdi.errors import InputError, where

        raise InputError(f"{where(p)}: no CAN frame readable ({damage[0].text()})")
    return CanInspection(p, n, err, rtr, ids, notes)


def _empty_map() -> ChannelMap:
    from pumpfdi.replay.maps import MapMeta

    return ChannelMap(Path("<none>"), MapMeta(id="none", schema_version=1), ())
