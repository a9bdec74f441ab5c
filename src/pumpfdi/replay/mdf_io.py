"""ASAM MDF (``.mf4``, ``.mdf``) signal channels via asammdf, and MDF inspection.

Library: asammdf reads the file lazily, one channel and one block of records at a time
(``MDF.get`` with ``record_offset``/``record_count``), so only the mapped channels are loaded
and memory does not grow with the file (:func:`iter_mdf`). Time stamps are absolute: the file's
``start_time`` (Unix seconds) plus the channel group's master channel, so an MDF file aligns
with CAN logs of the same recording.
Bus-logging files (a ``CAN_DataFrame`` group, e.g. CANedge) are decoded through the CAN path
(python-can's ``MF4Reader`` + a DBC) when the map has ``source = "can"`` entries.

Map entries with ``source = "mdf"`` name the channel in ``signal`` and optionally the channel
group in ``message``: its index (``"2"``) or its acquisition name.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, Final

import numpy as np

from pumpfdi.errors import ConfigError, InputError, where
from pumpfdi.replay.inputs import check_file, collect_warnings, one_line, quiet_library
from pumpfdi.replay.maps import ChannelMap
from pumpfdi.replay.report import Damage, FileReport
from pumpfdi.replay.series import Buffer


def open_mdf(path: str | PathLike[str]) -> Any:
    """Open an MDF file with asammdf.

    Parameters
    ----------
    path : str or path
        The file.

    Returns
    -------
    asammdf.MDF
        The open file (close it, or use it as a context manager).

    Raises
    ------
    InputError
        If it is not a readable MDF file.
    """
    from asammdf import MDF

    p = check_file(path)
    with quiet_library():
        try:
            return MDF(str(p))
        except Exception as exc:  # asammdf raises MdfException, struct.error, ...
            reason = one_line(exc)
        # the failed object is freed here (no traceback keeps it), its destructor's noise
        # is dropped by quiet_library
    raise InputError(f"{where(p)}: not a readable MDF file ({reason})")


_DATA_BLOCKS: Final = (b"##DT", b"##DZ", b"##SD", b"##RD", b"##DV", b"##DI")


def truncation(path: str | PathLike[str], t_last_s: float | None) -> Damage | None:
    """A damage entry when an MDF 4 file ends inside its last data block (asammdf then reads
    the records up to the cut without a word); ``None`` for a whole file.

    MDF 4 blocks start with ``##`` + a 2-letter id and hold their length as a little-endian
    uint64 at byte 8 (ASAM MDF 4.1 block header); the last data block's end must lie within
    the file.

    Parameters
    ----------
    path : str or path
        The MDF file.
    t_last_s : float or None
        Time of the last record read (the start of the missing span). [s]
    """
    import struct

    p = Path(path)
    size = p.stat().st_size
    with p.open("rb") as fh:
        head = fh.read(8)
        if head.startswith(b"UnFinMF"):
            return Damage(
                "unfinalized MDF (the logger did not close it): its end cannot be checked, "
                "records are read up to the end of the data present",
                None,
                None,
                None,
                0,
                t_last_s,
            )
        if not head.startswith(b"MDF"):
            return None
        tail_from = max(0, size - (64 << 20))  # the last data block lies in the last 64 MiB
        fh.seek(tail_from)
        tail = fh.read()
    best = -1
    for tag in _DATA_BLOCKS:
        k = tail.rfind(tag)
        while k >= 0 and (tail_from + k) % 8:
            k = tail.rfind(tag, 0, k)
        best = max(best, k)
    if best < 0 or best + 16 > len(tail):
        return None
    (length,) = struct.unpack_from("<Q", tail, best + 8)
    start = tail_from + best
    if start + length <= size:
        return None
    return Damage(
        f"file ends inside a data block (declares {length} B, {size - start} B present): "
        "the records after the cut are missing",
        start,
        size - start,
        None,
        None,
        t_last_s,
    )


def close_mdf(mdf: Any) -> None:
    """Close an MDF file without asammdf's destructor noise on a damaged file."""
    with quiet_library(), contextlib.suppress(Exception):  # damaged: nothing more to lose
        mdf.close()


def _start_s(mdf: Any) -> float:
    start = getattr(mdf, "start_time", None)
    return float(start.timestamp()) if start is not None else 0.0


def _group(mdf: Any, spec: str | None, label: str, p: Path) -> int | None:
    if spec is None:
        return None
    if spec.isdigit():
        g = int(spec)
        if g >= len(mdf.groups):
            raise ConfigError(f"{label}: {p} has {len(mdf.groups)} channel groups, no group {g}")
        return g
    names = [grp.channel_group.acq_name for grp in mdf.groups]
    if spec not in names:
        shown = ", ".join(str(n) for n in names[:20])
        raise ConfigError(f"{label}: no channel group {spec!r} in {p} (groups: {shown})")
    return names.index(spec)


def is_bus_log(mdf: Any) -> bool:
    """Whether the file holds raw CAN frames (an ASAM bus-logging ``CAN_DataFrame`` group)."""
    return any(ch.name == "CAN_DataFrame" for grp in mdf.groups for ch in grp.channels)


@dataclass
class MdfRead:
    """Buffers per map entry and the file report."""

    buffers: dict[int, Buffer]
    report: FileReport


def read_mdf(path: str | PathLike[str], channel_map: ChannelMap, offset_s: float = 0.0) -> MdfRead:
    """Read the ``source = "mdf"`` entries of a map from an MDF file (all in memory).

    Parameters
    ----------
    path : str or path
        The MDF file.
    channel_map : ChannelMap
        The map.
    offset_s : float
        Added to the time stamps. [s]

    Returns
    -------
    MdfRead
        One buffer per entry found and the report.
    """
    report = FileReport(str(path), "mdf")
    buffers: dict[int, Buffer] = {}
    for _, batch in iter_mdf(path, channel_map, report):
        for i, (t, v) in batch.items():
            buffers.setdefault(i, Buffer()).extend(t + offset_s, v)
    return MdfRead(buffers, report)


#: Records read per channel group and step (bounded memory whatever the file size). [-]
RECORDS: Final = 65_536


def _locate(mdf: Any, name: str, group: int | None, label: str, p: Path) -> tuple[int, int]:
    where_ = [gi for gi in mdf.whereis(name) if group is None or gi[0] == group]
    if not where_:
        import difflib

        names = sorted({ch.name for g in mdf.groups for ch in g.channels})
        close = difflib.get_close_matches(name, names, n=3, cutoff=0.5)
        hint = f"did you mean {', '.join(close)}? " if close else ""
        raise ConfigError(f"{label}: {p}: no channel {name!r} ({hint}{len(names)} channels)")
    if len(where_) > 1:
        groups = ", ".join(str(g) for g, _ in where_)
        raise ConfigError(
            f"{label}: {p}: channel {name!r} is in several groups ({groups}): set message to "
            "the group index or name"
        )
    return int(where_[0][0]), int(where_[0][1])


def iter_mdf(
    path: str | PathLike[str], channel_map: ChannelMap, report: FileReport
) -> Iterator[tuple[float, dict[int, tuple[Any, Any]]]]:
    """Stream the ``source = "mdf"`` entries of a map from an MDF file, record block by block.

    Each channel group holding a mapped channel is read :data:`RECORDS` records at a time
    (asammdf ``get_master`` / ``get`` with ``record_offset`` and ``record_count``), always
    advancing the group that is furthest behind in time, so memory is bounded by one step of
    each group, not by the file. A part of a group that cannot be read is recorded in
    ``report.damage`` (records lost, time span) and the reader goes on after it; a group that
    ends before the record count its header declares (a truncated file) is reported the same.

    Parameters
    ----------
    path : str or path
        The MDF file.
    channel_map : ChannelMap
        The map.
    report : FileReport
        Filled as the file is read.

    Yields
    ------
    tuple
        The least time reached by the groups still being read and, per entry, new
        ``(time, value)`` arrays (source values, absolute time). [s]

    Raises
    ------
    ConfigError
        If a required channel or group is missing or ambiguous (naming the map entry).
    """
    p = Path(path)
    mdf = open_mdf(p)
    try:
        start = _start_s(mdf)
        plan: dict[int, list[tuple[int, int, str]]] = {}
        for i, e in channel_map.by_source("mdf"):
            label = channel_map.label(i)
            group = _group(mdf, e.message, label, p)
            try:
                g, idx = _locate(mdf, e.signal, group, label, p)
            except ConfigError:
                if e.required:
                    raise
                continue
            plan.setdefault(g, []).append((i, idx, e.signal))
        state: dict[int, list[float]] = {
            g: [0, int(mdf.groups[g].channel_group.cycles_nr), -np.inf] for g in plan
        }
        while True:
            live = [g for g, st in state.items() if st[0] < st[1]]
            if not live:
                break
            g = min(live, key=lambda x: state[x][2])
            off, total = int(state[g][0]), int(state[g][1])
            n = min(RECORDS, total - off)
            batch: dict[int, tuple[Any, Any]] = {}
            try:
                with collect_warnings(report.notes, limit=5):
                    t = np.asarray(
                        mdf.get_master(g, record_offset=off, record_count=n), dtype=np.float64
                    )
                    for i, idx, name in plan[g]:
                        sig = mdf.get(name, group=g, index=idx, record_offset=off,
                                      record_count=n)  # fmt: skip
                        v = np.asarray(sig.samples)
                        if v.dtype.kind not in "biuf":
                            raise ConfigError(
                                f"{channel_map.label(i)}: {p}: channel {name!r} holds "
                                f"{v.dtype} values, not numbers"
                            )
                        batch[i] = (t[: v.size] + start, v.astype(np.float64))
            except ConfigError:
                raise
            except Exception as exc:  # asammdf / numpy errors on a damaged block
                report.damage.append(
                    Damage(
                        f"group {g}: records {off}..{off + n - 1} unreadable ({one_line(exc)})",
                        None,
                        None,
                        None,
                        n,
                        report.t_last_s,
                    )
                )
                state[g][0] = off + n
                continue
            state[g][0] = off + n
            if t.size < n:  # fewer records than the group declares: the rest is missing
                lost = total - off - int(t.size)
                report.damage.append(
                    Damage(
                        f"group {g}: {total} records declared, only {off + t.size} "
                        "readable (file cut or damaged)",
                        None,
                        None,
                        None,
                        lost,
                        float(t[-1] + start) if t.size else report.t_last_s,
                    )
                )
                state[g][0] = total
            if t.size:
                t_abs = t + start
                report.records += int(t.size)
                first, last = float(t_abs[0]), float(t_abs[-1])
                report.t_first_s = (
                    first if report.t_first_s is None else min(report.t_first_s, first)
                )
                report.t_last_s = last if report.t_last_s is None else max(report.t_last_s, last)
                state[g][2] = last
                for d in report.damage:
                    if d.t_after_s is None and d.frames_lost is not None and d.t_before_s != last:
                        d.t_after_s = first
            reached = min((st[2] for st in state.values() if st[0] < st[1]), default=np.inf)
            yield (float(reached) if np.isfinite(reached) else (report.t_last_s or 0.0)), batch
    finally:
        close_mdf(mdf)
    cut = truncation(p, report.t_last_s)
    if cut is not None:
        report.damage.append(cut)


def inspect_mdf(path: str | PathLike[str]) -> list[str]:
    """Channel groups and channels of an MDF file with units, sample counts and time span.

    Parameters
    ----------
    path : str or path
        The MDF file.

    Returns
    -------
    list of str
        Text lines for ``pumpfdi replay --inspect``.
    """
    p = Path(path)
    mdf = open_mdf(p)
    notes: list[str] = []
    try:
        with collect_warnings(notes):
            out = [
                f"{p}: MDF {mdf.version}, {len(mdf.groups)} channel group(s), start "
                f"{_start_s(mdf):.6f} s (Unix)"
            ]
            if is_bus_log(mdf):
                out.append(
                    "  bus log (CAN_DataFrame): map it with source = 'can' and a DBC; "
                    "use --inspect with --dbc to list ids and signals"
                )
            for g, grp in enumerate(mdf.groups):
                cg = grp.channel_group
                try:
                    master = np.asarray(mdf.get_master(g), dtype=np.float64)
                    span = f"{master[0]:.6f}..{master[-1]:.6f} s" if master.size else "empty"
                except Exception as exc:  # a group without a master channel
                    span = f"no time ({one_line(exc)})"
                out.append(f"  group {g} {cg.acq_name or ''!s}: {cg.cycles_nr} samples, {span}")
                for ch in grp.channels:
                    unit = getattr(ch, "unit", "") or ""
                    out.append(f"      {ch.name:32s} {unit}")
    finally:
        close_mdf(mdf)
    out.extend(f"  note: {n}" for n in notes)
    return out
