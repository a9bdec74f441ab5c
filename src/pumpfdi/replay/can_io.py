"""CAN logs: read through python-can + cantools into mapped series.

Inspection is in :mod:`pumpfdi.replay.can_inspect`, writing in :mod:`pumpfdi.replay.can_write`.

Libraries: python-can's ``LogReader`` parses the log formats (``.asc``, ``.asc.gz``, ``.blf``,
candump ``.log``, PCAN ``.trc``, python-can ``.csv`` and ASAM MDF 4 bus logs ``.mf4`` via
asammdf; SavvyCAN/GVRET ``.csv`` exports are parsed here, PEAK-Converter CSV exports are refused
with a pointer to their ``.trc``); cantools loads the databases (DBC, KCD, SYM, ARXML) and
decodes frames.

Decoding rules (what a CANalyzer or ``cantools decode`` user expects):

- a frame is looked up by arbitration id *and* id type (and, with the map's ``bus``, channel):
  a 29-bit id never decodes as the 11-bit message with the same number (and vice versa);
  J1939 messages (``protocol == "j1939"``, or all 29-bit messages of a database with
  ``ProtocolType = "J1939"``) match by PGN, so any source address decodes (pin one with the
  map's ``frame_id``);
- multiplexed messages decode only the signals of the frame's multiplexer value;
- choices (value tables) are decoded as numbers, never as their labels;
- error and remote frames are skipped and counted; a frame repeating the previous frame of its
  id with the same time stamp and data is a duplicate: removed and counted; ids not in the
  database, frames that fail to decode, and database messages or signals the map does not use
  are counted in the report.

Only mapped messages are decoded, each into one :class:`~pumpfdi.replay.series.Buffer` per mapped
signal (bounded chunks), so memory does not grow with the unmapped traffic.
"""

from __future__ import annotations

import contextlib
import difflib
import io
import os
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any, Final

from pumpfdi.errors import ConfigError, InputError, PumpfdiError, where
from pumpfdi.replay.can_batch import MessageCodec
from pumpfdi.replay.inputs import (
    DB_SUFFIXES,
    check_file,
    collect_warnings,
    one_line,
    quiet_library,
    suffix,
)
from pumpfdi.replay.maps import ChannelMap, MapEntry
from pumpfdi.replay.report import Damage, FileReport
from pumpfdi.replay.series import CHUNK

_EXT: Final = 1 << 31
_PYTHON_CAN_CSV: Final = "timestamp,arbitration_id,extended,remote,error,dlc,data"
_PROGRESS_MIN_BYTES: Final = 8 << 20


def id_text(key: int) -> str:
    """A routing key as text: ``0x123`` (11-bit) or ``0x18FF1020x`` (29-bit).

    Examples
    --------
    >>> id_text(0x123), id_text(0x18FF1020 | (1 << 31))
    ('0x123', '0x18FF1020x')
    """
    if key & _EXT:
        return f"0x{key & 0x1FFFFFFF:08X}x"
    return f"0x{key:03X}"


# ------------------------------------------------------------------------------------ database


@dataclass
class CanDatabase:
    """A loaded cantools database and what loading it needed.

    Parameters
    ----------
    db : cantools.database.can.Database
        The database.
    path : Path
        Its file.
    notes : list of str
        E.g. that it loaded only with ``strict=False``.
    """

    db: Any
    path: Path
    notes: list[str] = field(default_factory=list)

    def message(self, name: str, label: str) -> Any:
        """The message called ``name``; :class:`ConfigError` naming ``label`` if absent."""
        try:
            return self.db.get_message_by_name(name)
        except KeyError:
            names = [m.name for m in self.db.messages]
            close = difflib.get_close_matches(name, names, n=3, cutoff=0.5)
            hint = f"did you mean {', '.join(close)}? " if close else ""
            shown = ", ".join(names[:30]) + (", ..." if len(names) > 30 else "")
            raise ConfigError(
                f"{label}: message {name!r} is not in {self.path.name} ({hint}has: {shown})"
            ) from None


def load_database(path: str | PathLike[str]) -> CanDatabase:
    """Load a CAN database (DBC, KCD, SYM, ARXML) with cantools.

    Loads strictly first; a database that only loads with ``strict=False`` (overlapping or
    overflowing signals) is accepted with a note in the report.

    Parameters
    ----------
    path : str or path
        Database file.

    Returns
    -------
    CanDatabase
        The database and notes.

    Raises
    ------
    ConfigError
        One line naming the file and cantools' reason when it does not load.

    Examples
    --------
    >>> from pumpfdi.replay.maps import shipped_dbc
    >>> db = load_database(shipped_dbc())
    >>> db.db.get_message_by_name("EHA_Pressure").frame_id
    256
    """
    import cantools

    p = Path(path)
    try:
        check_file(p, "CAN database")
    except InputError as exc:
        raise ConfigError(str(exc)) from None
    s = p.suffix.lower()
    if s not in DB_SUFFIXES:
        raise ConfigError(
            f"{where(p)}: unsupported CAN database format {s or '(no suffix)'!r} "
            f"(known: {', '.join(DB_SUFFIXES)})"
        )
    notes: list[str] = []
    try:
        with collect_warnings(notes):
            return CanDatabase(cantools.database.load_file(str(p), strict=True), p, notes)
    except Exception as exc:  # cantools raises many types for a bad file
        strict_error = one_line(exc)
    try:
        with collect_warnings(notes):
            db = cantools.database.load_file(str(p), strict=False)
    except Exception as exc:
        raise ConfigError(f"{where(p)}: cannot load CAN database ({one_line(exc)})") from None
    notes.insert(0, f"{p.name} loaded only with strict=False ({strict_error})")
    return CanDatabase(db, p, notes)


# ------------------------------------------------------------------------------------ reading


_SAVVYCAN_CSV: Final = "Time Stamp,ID,Extended,Dir,Bus,LEN"


def csv_layout(p: Path) -> str:
    """Which CSV layout ``p`` has, from its first line.

    Returns
    -------
    str
        ``"python-can"``, ``"savvycan"`` (SavvyCAN/GVRET export, microsecond time stamps),
        ``"peak"`` (PEAK-Converter export) or ``"other"`` (a table of values).
    """
    import gzip

    opener = gzip.open if p.suffix.lower() == ".gz" else open
    try:
        with opener(p, "rt", encoding="utf-8", errors="replace") as fh:
            head = fh.readline().strip()
    except OSError as exc:
        raise InputError(f"{where(p)}: cannot read ({one_line(exc)})") from exc
    if head.replace(" ", "") == _PYTHON_CAN_CSV:
        return "python-can"
    if head.startswith(_SAVVYCAN_CSV):
        return "savvycan"
    if head.startswith("$STARTTIME") or "PEAK" in head:
        return "peak"
    return "other"


class SavvyCanReader:
    """Frames of a SavvyCAN (GVRET) CSV export: ``Time Stamp,ID,Extended,Dir,Bus,LEN,D1..D8``.

    Time stamps are microseconds; yields ``can.Message`` like python-can's readers.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        self.file: Any = path.open("r", encoding="utf-8", errors="replace")
        self.header_done = False

    def __enter__(self) -> SavvyCanReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.file.close()

    def __iter__(self) -> Iterator[Any]:
        import can

        if not self.header_done:
            self.file.readline()
            self.header_done = True
        for line in self.file:
            cells = line.strip().split(",")
            if not cells or cells == [""]:
                continue
            length = int(cells[5])
            data = bytes(int(x, 16) for x in cells[6 : 6 + length])
            if len(data) != length:
                raise ValueError(f"LEN {length} but {len(data)} data bytes")
            yield can.Message(
                timestamp=int(cells[0]) * 1e-6,
                arbitration_id=int(cells[1], 16),
                is_extended_id=cells[2].strip().lower() == "true",
                is_rx=cells[3].strip().lower() != "tx",
                channel=cells[4],
                dlc=length,
                data=data,
            )


def open_can_log(path: str | PathLike[str]) -> Any:
    """Open a CAN log with python-can's ``LogReader`` (format from the suffix).

    Parameters
    ----------
    path : str or path
        ``.asc``, ``.asc.gz``, ``.blf``, ``.log``, ``.trc``, ``.csv`` (python-can or SavvyCAN
        layout) or ``.mf4`` file.

    Returns
    -------
    can.io.generic.MessageReader
        The reader (a context manager and an iterator of ``can.Message``).

    Raises
    ------
    InputError
        If the file is missing/empty/a directory, the suffix is unknown or the header is bad.
    """
    import can

    p = check_file(path)
    s = suffix(p)
    if s not in (".asc", ".blf", ".log", ".trc", ".csv", ".mf4"):
        raise InputError(f"{where(p)}: unsupported CAN log format {s or '(no suffix)'!r}")
    if s == ".csv":
        layout = csv_layout(p)
        if layout == "savvycan":
            return SavvyCanReader(p)
        if layout == "peak":
            raise InputError(
                f"{where(p)}: a PEAK-Converter CSV export is not read; replay the .trc it was "
                "converted from"
            )
        if layout != "python-can":
            raise InputError(
                f"{where(p)}: not a CAN log CSV (header is neither python-can "
                f"{_PYTHON_CAN_CSV!r} nor SavvyCAN); for a table of values use a map with "
                "source = 'table'"
            )
    with quiet_library():  # a half-built asammdf object prints its destructor's traceback
        try:
            return can.LogReader(str(p))
        except Exception as exc:  # python-can raises ValueError/struct/zlib errors on bad headers
            reason = one_line(exc)
    if s == ".mf4" and "out of range" in reason:
        reason += "; the file is cut or damaged: its blocks point past its end"
    raise InputError(f"{where(p)}: not a readable {s} CAN log ({reason})")


#: Damages listed one by one in a report (all are counted).
MAX_DAMAGES: Final = 50


class _Lines:
    """Lines of a text log read from its bytes: exact line numbers and byte offsets, and bytes
    that are not UTF-8 replaced (U+FFFD) instead of stopping the reader."""

    def __init__(self, raw: Any, encoding: str) -> None:
        self.raw = raw
        self.encoding = encoding or "utf-8"
        self.line = 0
        self.offset = 0  # of the line last returned
        self._next_offset = 0
        self.pushback: list[str] = []

    def __iter__(self) -> _Lines:
        return self

    def __next__(self) -> str:
        if self.pushback:
            return self.pushback.pop()
        data = self.raw.readline()
        if not data:
            raise StopIteration
        self.line += 1
        self.offset = self._next_offset
        self._next_offset += len(data)
        return str(data.decode(self.encoding, errors="replace"))

    def readline(self) -> str:
        try:
            return next(self)
        except StopIteration:
            return ""

    def tell(self) -> int:
        return self._next_offset

    def __getattr__(self, name: str) -> Any:
        return getattr(self.raw, name)


def _attach_lines(reader: Any) -> _Lines | None:
    """Give a python-can text reader a counted, damage-tolerant line source."""
    fh = getattr(reader, "file", None)
    if isinstance(reader, SavvyCanReader):
        fh = reader.file
    if not isinstance(fh, io.TextIOWrapper):
        return None
    encoding = fh.encoding
    try:
        raw = fh.detach()
    except (ValueError, io.UnsupportedOperation):
        return None
    lines = _Lines(raw, encoding)
    reader.file = lines
    return lines


def _restart(reader: Any, lines: _Lines) -> Iterator[Any]:
    """Iterate a text reader again after a damaged line, without re-reading its header."""
    import can

    if isinstance(reader, (can.ASCReader, can.TRCReader)):
        setattr(reader, "_extract_header", lambda: None)  # noqa: B010 - header already read
    elif isinstance(reader, can.CSVReader):
        lines.pushback.append("")  # its __iter__ skips one header line first
    elif isinstance(reader, SavvyCanReader):
        reader.header_done = True
    return iter(reader)


def _inflate(data: bytes) -> tuple[bytes, str]:
    """zlib-inflate as much of ``data`` as is readable; the reason it stopped, if damaged."""
    import zlib

    z = zlib.decompressobj()
    out = []
    step = 4096
    for k in range(0, len(data), step):
        try:
            out.append(z.decompress(data[k : k + step]))
        except zlib.error as exc:
            return b"".join(out), f"zlib: {one_line(exc)}"
    return b"".join(out), ""


def _blf_frames(reader: Any, lost: Any) -> Iterator[Any]:
    """python-can's BLF object loop, resynchronising on the next object after damage.

    ``lost(offset, length, reason)`` records each damaged part; frames of readable containers
    before and after it are kept (python-can's own loop stops at the first bad object).
    """
    import struct

    from can.io import blf

    fh = reader.file
    head_st = blf.OBJ_HEADER_BASE_STRUCT
    size = os.fstat(fh.fileno()).st_size
    while True:
        pos = fh.tell()
        head = fh.read(head_st.size)
        if not head:
            return
        if len(head) < head_st.size:
            lost(pos, len(head), "file ends inside a BLF object header")
            return
        sig, _, _, obj_size, obj_type = head_st.unpack(head)
        if sig != b"LOBJ" or obj_size < head_st.size:
            nxt = _find(fh, pos + 1, b"LOBJ", size)
            end = size if nxt is None else nxt
            lost(pos, end - pos, "not a BLF object header (damaged); skipped to the next object")
            if nxt is None:
                return
            fh.seek(nxt)
            reader._tail = b""
            continue
        body = fh.read(obj_size - head_st.size)
        fh.read(obj_size % 4)
        cut = len(body) < obj_size - head_st.size
        if obj_type != blf.LOG_CONTAINER:
            if cut:
                lost(pos, size - pos, "file ends inside a BLF object")
                return
            continue
        try:
            method, _ = blf.LOG_CONTAINER_STRUCT.unpack_from(body)
        except struct.error:
            lost(pos, size - pos, "file ends inside a BLF container header")
            return
        payload = body[blf.LOG_CONTAINER_STRUCT.size :]
        why = ""
        if method == blf.NO_COMPRESSION:
            data = payload
        elif method == blf.ZLIB_DEFLATE:
            data, why = _inflate(payload)
        else:
            lost(pos, obj_size, f"unknown BLF container compression {method}")
            reader._tail = b""
            continue
        try:
            yield from reader._parse_container(data)
        except (blf.BLFParseError, struct.error, ValueError) as exc:
            why = why or f"objects inside a container unreadable ({one_line(exc)})"
        if cut:
            lost(pos, size - pos, "file ends inside a BLF container (truncated)" +
                 (f", {why}" if why else ""))  # fmt: skip
            return
        if why:
            lost(pos, obj_size, why)
            reader._tail = b""


def _find(fh: Any, start: int, token: bytes, size: int) -> int | None:
    """Offset of the next ``token`` at or after ``start`` (reads in 1 MiB blocks)."""
    pos = start
    while pos < size:
        fh.seek(pos)
        block = fh.read((1 << 20) + len(token))
        k = int(block.find(token))
        if k >= 0:
            return pos + k
        pos += 1 << 20
    return None


def iter_frames(
    reader: Any,
    path: Path,
    progress: bool = False,
    damage: list[Damage] | None = None,
) -> Iterator[Any]:
    """Iterate a python-can reader; damaged lines and blocks are skipped and recorded.

    Parameters
    ----------
    reader : can.io.generic.MessageReader
        From :func:`open_can_log`.
    path : Path
        The file (for messages and the progress bar).
    progress : bool
        Show a tqdm progress bar (bytes) for files of 8 MiB or more.
    damage : list of Damage or None
        Receives each unreadable part (line, byte offset, reason, frames lost, time span);
        ``None``: the first unreadable part raises :class:`InputError` instead.

    Yields
    ------
    can.Message
        Frames in file order.
    """
    import can
    from tqdm import tqdm

    size = path.stat().st_size
    lines = _attach_lines(reader) if damage is not None else None
    fh = getattr(reader, "file", None)
    bar = tqdm(
        total=size,
        unit="B",
        unit_scale=True,
        desc=path.name,
        disable=not progress or size < _PROGRESS_MIN_BYTES,
        leave=False,
    )
    n = 0
    t_last: float | None = None
    pending: list[Damage] = []
    hidden = 0

    def lost(offset: int | None, length: int | None, reason: str, line: int | None = None,
             frames: int | None = None) -> None:  # fmt: skip
        nonlocal hidden
        assert damage is not None
        d = Damage(reason, offset, length, line, frames, t_last)
        pending.append(d)
        if len(damage) < MAX_DAMAGES:
            damage.append(d)
        else:
            hidden += 1

    blf = damage is not None and isinstance(reader, can.BLFReader)
    it = _blf_frames(reader, lost) if blf else iter(reader)
    last_line = -1
    try:
        while True:
            try:
                msg = next(it)
            except StopIteration:
                return
            except PumpfdiError:
                raise
            except Exception as exc:  # parse error deep inside python-can
                why = f"{type(exc).__name__}: {one_line(exc)}"
                if damage is None:
                    raise InputError(f"{where(path)}: unreadable after frame {n} ({why})") from exc
                if lines is None or lines.line == last_line:
                    lost(None, None, f"{why}; the rest of the file is unreadable")
                    return
                last_line = lines.line
                lost(lines.offset, None, why, lines.line, 1)
                it = _restart(reader, lines)
                continue
            n += 1
            t = msg.timestamp
            if pending:
                for d in pending:
                    d.t_after_s = t
                pending.clear()
            t_last = t
            if not n % CHUNK and fh is not None and not bar.disable:
                with contextlib.suppress(OSError, ValueError, io.UnsupportedOperation, TypeError):
                    bar.update(min(reader.file.tell(), size) - bar.n)
            yield msg
    finally:
        bar.close()
        if hidden and damage is not None:
            damage.append(Damage(f"and {hidden} more damaged part(s) (not listed)"))


@dataclass
class _Route:
    """A routed id: its message, batch codec and the map entries it fills, with the frames
    collected since the last flush (time, payload, frame number, bus)."""

    message: Any
    codec: MessageCodec
    targets: list[tuple[str, int, str | None]]  # (signal, map entry, bus or None)
    t: list[float] = field(default_factory=list)
    d: list[Any] = field(default_factory=list)
    k: list[int] = field(default_factory=list)
    ch: list[Any] | None = None
    prev: tuple[float, bytes, str] | None = None  # last kept frame (duplicate check)
    other_bus: int = 0
    count: int = 0


class CanDecoder:
    """Decode mapped CAN signals of one or more logs into per-entry batches.

    Frames are collected per routed id in file order and decoded in batches of
    :data:`~pumpfdi.replay.series.CHUNK` frames by :class:`~pumpfdi.replay.can_batch.
    MessageCodec` (NumPy bit extraction, identical values to cantools).

    Parameters
    ----------
    database : CanDatabase
        The database.
    channel_map : ChannelMap
        The map (its ``source = "can"`` entries are used).

    Raises
    ------
    ConfigError
        If a mapped message or signal is not in the database (naming the map entry).
    """

    def __init__(self, database: CanDatabase, channel_map: ChannelMap) -> None:
        from cantools.j1939 import pgn_from_frame_id

        self.database = database
        self.map = channel_map
        db = database.db
        self.entries: dict[int, tuple[MapEntry, Any]] = {}
        self.missing: dict[int, str] = {}  # optional entries the database lacks -> why
        for i, entry in channel_map.by_source("can"):
            label = channel_map.label(i)
            assert entry.message is not None  # enforced by MapEntry
            try:
                msg = database.message(entry.message, label)
                names = [s.name for s in msg.signals]
                if entry.signal not in names:
                    close = difflib.get_close_matches(entry.signal, names, n=3, cutoff=0.5)
                    hint = f"did you mean {', '.join(close)}? " if close else ""
                    raise ConfigError(
                        f"{label}: signal {entry.signal!r} is not in message {msg.name} "
                        f"of {database.path.name} ({hint}has: {', '.join(names)})"
                    )
            except ConfigError as exc:
                if entry.required:
                    raise
                self.missing[i] = str(exc).removeprefix(f"{label}: ")
                continue
            self.entries[i] = (entry, msg)
        self.by_key = message_keys(db)
        attrs = getattr(getattr(db, "dbc", None), "attributes", None) or {}
        proto = attrs.get("ProtocolType")
        whole_db = proto is not None and str(proto.value).upper() == "J1939"
        pgn_of: Any = pgn_from_frame_id  # cantools.j1939 is untyped
        self._pgn = {
            pgn_of(m.frame_id): m
            for m in db.messages
            if m.is_extended_frame and (m.protocol == "j1939" or whole_db)
        }
        self._pgn_of = pgn_of
        self.ids_seen: dict[int, int] = {}

    def message(self, key: int) -> Any:
        """The database message for a routing key (id | extended flag), or ``None``.

        An 11-bit and a 29-bit id with the same number are different messages (a database
        may define both); J1939 messages also match any source address of their PGN.
        """
        m = self.by_key.get(key)
        if m is not None:
            return m
        if key & _EXT and self._pgn:
            return self._pgn.get(self._pgn_of(key & 0x1FFFFFFF))
        return None

    def _route(self, key: int) -> _Route | str:
        m = self.message(key)
        if m is None:
            return "undecodable"
        arb = key & 0x1FFFFFFF
        chosen = [
            (i, entry)
            for i, (entry, msg) in self.entries.items()
            if msg is m and (entry.frame_id is None or entry.frame_id == arb)
        ]
        if not chosen:
            return f"unmapped:{m.name}"
        targets = [(e.signal, i, None if e.bus is None else str(e.bus)) for i, e in chosen]
        codec = MessageCodec(m, {e.signal for _, e in chosen})
        route = _Route(m, codec, targets)
        if any(b is not None for _, _, b in targets):
            route.ch = []
        return route

    def read(self, path: str | PathLike[str], progress: bool = False) -> FileReport:
        """Decode one log completely (the batches are discarded; for benchmarks and checks).

        Parameters
        ----------
        path : str or path
            The CAN log.
        progress : bool
            Show a progress bar on large files.

        Returns
        -------
        FileReport
            Counts of frames, skipped, duplicate, undecodable and unmapped frames.
        """
        p = Path(path)
        report = FileReport(str(p), "can")
        with collect_warnings(report.notes):
            for _ in self._decode(p, report, progress):
                pass
        return report

    def iter_read(
        self, path: str | PathLike[str], report: FileReport, progress: bool = False
    ) -> Iterator[tuple[float, dict[int, tuple[Any, Any]]]]:
        """Decode one log as a stream of batches (every :data:`~pumpfdi.replay.series.CHUNK`
        frames), filling ``report`` as it goes (complete when the iterator is exhausted).

        Library warnings are not collected here (the caller resumes the iterator inside
        :func:`~pumpfdi.replay.inputs.collect_warnings`).

        Parameters
        ----------
        path : str or path
            The CAN log.
        report : FileReport
            Filled in place.
        progress : bool
            Show a progress bar on large files.

        Yields
        ------
        tuple
            The time of the last frame read (file clock) and, per map entry, the new
            ``(time, value)`` arrays (source values, before the map's scale and unit). [s]
        """
        return self._decode(Path(path), report, progress)

    def _flush(
        self, routes: Iterable[_Route], errors: dict[int, int], first_error: dict[int, str],
        keys: dict[int, int], report: FileReport,
    ) -> dict[int, tuple[Any, Any]]:  # fmt: skip
        import numpy as np

        pieces: dict[int, list[tuple[Any, Any, Any]]] = {}
        for r in routes:
            if not r.t:
                continue
            t = np.asarray(r.t, dtype=np.float64)
            r.count += int(t.size)
            k = np.asarray(r.k, dtype=np.int64)
            frames = r.d
            ch = [str(c) for c in r.ch] if r.ch is not None else None
            r.t, r.d, r.k = [], [], []
            if r.ch is not None:
                r.ch = []
            keep = self._dedupe(r, t, frames, ch, report)
            if keep is not None:
                t, k = t[keep], k[keep]
                frames = [f for f, ok in zip(frames, keep, strict=True) if ok]
                if ch is not None:
                    ch = [c for c, ok in zip(ch, keep, strict=True) if ok]
            got = r.codec.decode(frames)
            bad = int(got.error.sum())
            if bad:
                key = keys[id(r)]
                errors[key] = errors.get(key, 0) + bad
                first_error.setdefault(key, got.first_error)
            bus = np.asarray(ch) if ch is not None else None
            taken = np.zeros(t.size, dtype=bool) if bus is not None else None
            for signal, i, want in r.targets:
                hit = got.values.get(signal)
                if hit is None:
                    continue
                idx, val = hit
                if want is not None and bus is not None:
                    sel = bus[idx] == want
                    idx, val = idx[sel], val[sel]
                if taken is not None:
                    taken[idx] = True
                pieces.setdefault(i, []).append((k[idx], t[idx], val))
            if taken is not None:
                r.other_bus += int((~taken & ~got.error).sum())
        out: dict[int, tuple[Any, Any]] = {}
        for i, parts in pieces.items():
            if len(parts) == 1:
                _, t, v = parts[0]
            else:  # several ids fill one entry (J1939 source addresses): file order
                kk = np.concatenate([p[0] for p in parts])
                order = np.argsort(kk, kind="stable")
                t = np.concatenate([p[1] for p in parts])[order]
                v = np.concatenate([p[2] for p in parts])[order]
            if t.size:
                out[i] = (t, v)
        return out

    @staticmethod
    def _dedupe(
        r: _Route, t: Any, frames: list[Any], ch: list[str] | None, report: FileReport
    ) -> Any:
        """Mask of frames to keep: a frame repeating the previous one of its id (same time,
        data and bus) is a duplicate (counted); ``None`` when there is none."""
        import numpy as np

        prev_t = np.concatenate(([r.prev[0] if r.prev else np.nan], t[:-1]))
        same = np.flatnonzero(t == prev_t)
        keep = None
        if same.size:
            keep = np.ones(t.size, dtype=bool)
            for j in same.tolist():
                if j == 0:
                    assert r.prev is not None
                    _, pd_, pc = r.prev
                else:
                    pd_, pc = frames[j - 1], (ch[j - 1] if ch is not None else "")
                if frames[j] == pd_ and (ch is None or ch[j] == pc):
                    keep[j] = False
            dup = int((~keep).sum())
            report.duplicate_frames += dup
            if not dup:
                keep = None
        r.prev = (float(t[-1]), bytes(frames[-1]), ch[-1] if ch is not None else "")
        return keep

    def _decode(
        self, p: Path, report: FileReport, progress: bool
    ) -> Iterator[tuple[float, dict[int, tuple[Any, Any]]]]:
        route: dict[int, _Route] = {}
        keys: dict[int, int] = {}  # id(route) -> key
        other: dict[int, int] = {}
        kinds: dict[int, str] = {}
        errors: dict[int, int] = {}
        first_error: dict[int, str] = {}
        n = err = rtr = 0
        t_first: float | None = None
        last: Any = None
        every = CHUNK  # frames read between decoded batches (payloads of mapped ids only)
        flush_at = every
        damage: list[Damage] = []
        with open_can_log(p) as reader:
            for msg in iter_frames(reader, p, progress, damage):
                n += 1
                last = msg
                if n == 1:
                    t_first = report.t_first_s = msg.timestamp
                if msg.is_error_frame:
                    err += 1
                    continue
                if msg.is_remote_frame:
                    rtr += 1
                    continue
                key = msg.arbitration_id | _EXT if msg.is_extended_id else msg.arbitration_id
                r = route.get(key)
                if r is None:
                    c = other.get(key)
                    if c is not None:
                        other[key] = c + 1
                        continue
                    routed = self._route(key)
                    if isinstance(routed, str):
                        kinds[key] = routed
                        other[key] = 1
                        continue
                    r = route[key] = routed
                    keys[id(r)] = key
                r.t.append(msg.timestamp)
                r.d.append(msg.data)
                r.k.append(n)
                if r.ch is not None:
                    r.ch.append(msg.channel)
                if n >= flush_at:
                    flush_at = n + every
                    report.records = n
                    yield (
                        msg.timestamp,
                        self._flush(route.values(), errors, first_error, keys, report),
                    )
        report.records = n
        report.t_first_s = t_first
        report.t_last_s = last.timestamp if last is not None else None
        if suffix(p) == ".mf4":
            from pumpfdi.replay.mdf_io import truncation

            cut = truncation(p, report.t_last_s)
            if cut is not None:
                damage.append(cut)
        report.error_frames, report.remote_frames = err, rtr
        report.damage.extend(damage)
        batch = self._flush(route.values(), errors, first_error, keys, report)
        for key, count in other.items():
            kind = kinds[key]
            if kind == "undecodable":
                report.undecodable_ids[id_text(key)] = count
            else:
                name = kind.removeprefix("unmapped:")
                report.unmapped_messages[name] = report.unmapped_messages.get(name, 0) + count
        seen_ids = {**other, **{k: r.count for k, r in route.items()}}
        report.ids_seen = {id_text(k): c for k, c in sorted(seen_ids.items())}
        for key, count in errors.items():
            report.decode_errors[f"{id_text(key)} ({first_error[key]})"] = count
        mapped = {(e.message, e.signal) for e, _ in self.entries.values()}
        seen = {m.name: m for _, m in self.entries.values()}
        report.unmapped_signals = sorted(
            f"{name}.{s.name}"
            for name, m in seen.items()
            for s in m.signals
            if (name, s.name) not in mapped and not s.is_multiplexer
        )
        for key, r in route.items():
            if r.other_bus:
                report.notes.append(
                    f"{id_text(key)}: {r.other_bus} frame(s) on buses the map does not take"
                )
        report.notes[:0] = self.database.notes
        if not n and damage:
            raise InputError(f"{where(p)}: no CAN frame readable ({damage[0].text()})")
        if n:
            yield last.timestamp, batch


def message_keys(db: Any) -> dict[int, Any]:
    """Database messages by routing key: frame id, plus bit 31 for a 29-bit (extended) id.

    cantools' own ``get_message_by_frame_id`` keeps one message per number, so a database with
    a standard 0x0C1 and an extended 0x0C1 message would decode both frame kinds as one of them.

    Parameters
    ----------
    db : cantools.database.can.Database
        The database.

    Returns
    -------
    dict
        Routing key -> message. [-]
    """
    out: dict[int, Any] = {}
    for m in db.messages:
        key = (m.frame_id & 0x1FFFFFFF) | (_EXT if m.is_extended_frame else 0)
        out.setdefault(key, m)
    return out
