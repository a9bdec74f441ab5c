"""Mapped MCAP fields into series: the channel-map side of the MCAP reader.

Uses :func:`pumpfdi.replay.mcap_io.iter_mcap_messages` (decoding, index fallback, loss report)
and its field paths; this module only routes the mapped topics' fields into buffers and turns
the MCAP read report into file-report lines. Time stamps are the messages' log times.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

from pumpfdi.errors import ConfigError, PumpfdiError, where
from pumpfdi.replay.maps import ChannelMap
from pumpfdi.replay.report import FileReport
from pumpfdi.replay.series import CHUNK, Buffer
from pumpfdi.units import conversion


def _mcap() -> Any:
    try:
        from pumpfdi.replay import mcap_io
    except ImportError as exc:  # the MCAP reader is a separate module
        raise PumpfdiError(f"mcap support not available ({exc})") from exc
    return mcap_io


@dataclass
class McapRead:
    """Buffers per map entry and the file report."""

    buffers: dict[int, Buffer]
    report: FileReport


def _report_notes(rep: Any) -> list[str]:
    notes: list[str] = []
    if not getattr(rep, "order_guaranteed", True):
        notes.append(
            f"read without the index ({rep.fallback_reason}): file order, "
            f"{rep.out_of_order} message(s) earlier than their predecessor"
        )
    for item in getattr(rep, "lost", []):
        offset, length = getattr(item, "offset", None), getattr(item, "length", None)
        where_ = f"bytes {offset}..{offset + length}" if offset is not None and length else "?"
        count = getattr(item, "messages", None)
        what = "messages (count unknown)" if count is None else f"{count} message(s)"
        notes.append(f"lost {what} at {where_}: {getattr(item, 'reason', item)}")
    for topic, und in getattr(rep, "undecoded", {}).items():
        notes.append(f"not decoded: {topic}: {und}")
    lost = getattr(rep, "messages_lost", 0)
    if lost:
        notes.append(f"{lost} message(s) lost")
    return notes


#: Lists longer than this are reported as one ``field[...]`` entry, not element by element.
_MAX_LISTED_ITEMS = 16


def numeric_fields(message: Any, prefix: str = "") -> list[str]:
    """Field paths (dotted, ``[i]`` indices) of the numeric leaves of a decoded message.

    Parameters
    ----------
    message : Any
        Decoded message (dicts, lists, scalars).
    prefix : str
        Path of ``message`` inside its parent.

    Returns
    -------
    list of str
        Paths in the syntax of the map's ``signal`` key.

    Examples
    --------
    >>> numeric_fields({"a": 1.0, "b": {"c": [2, 3]}, "s": "x", "ok": True})
    ['a', 'b.c[0]', 'b.c[1]']
    """
    if isinstance(message, bool):
        return []
    if isinstance(message, (int, float)):
        return [prefix] if prefix else []
    if isinstance(message, dict):
        out: list[str] = []
        for key, value in message.items():
            out.extend(numeric_fields(value, f"{prefix}.{key}" if prefix else str(key)))
        return out
    if isinstance(message, (list, tuple)):
        if len(message) > _MAX_LISTED_ITEMS:
            return [f"{prefix}[...]"] if numeric_fields(message[0], "item") else []
        out = []
        for k, value in enumerate(message):
            out.extend(numeric_fields(value, f"{prefix}[{k}]"))
        return out
    return []


def _unmapped_report(
    path: Path, mapped_topics: list[str], signals: dict[str, set[str]],
    first: dict[str, Any], report: FileReport,
) -> set[str] | None:  # fmt: skip
    """Record unmapped topics (with counts) and unmapped numeric fields of mapped topics;
    returns the file's topics (``None`` when they could not be listed)."""
    for topic in mapped_topics:
        if topic in first:
            extra = [f for f in numeric_fields(first[topic]) if f not in signals[topic]]
            report.unmapped_signals.extend(f"{topic}.{f}" for f in extra)
    try:
        rows = _mcap().inspect_mcap(path)
    except PumpfdiError as exc:  # the main read succeeded; say why topics were not listed
        report.notes.append(f"unmapped topics not listed: {exc}")
        return None
    for row in rows:
        if row.topic not in signals and row.message_count:
            report.unmapped_messages[row.topic] = report.unmapped_messages.get(row.topic, 0) + int(
                row.message_count
            )
    return {row.topic for row in rows}


def read_mcap(path: str | PathLike[str], channel_map: ChannelMap) -> McapRead:
    """Read the ``source = "mcap"`` entries of a map from an MCAP file (all in memory).

    Parameters
    ----------
    path : str or path
        MCAP file.
    channel_map : ChannelMap
        The map (``message`` = topic, ``signal`` = field path).

    Returns
    -------
    McapRead
        One buffer per entry (source values, log time in s) and the report.

    Raises
    ------
    ConfigError
        If a required field is absent from every message of its topic.
    """
    report = FileReport(str(path), "mcap")
    buffers = {i: Buffer() for i, _ in channel_map.by_source("mcap")}
    for _, batch in iter_mcap(path, channel_map, report):
        for i, (t, v) in batch.items():
            buffers[i].extend(t, v)
    return McapRead(buffers, report)


def _clock(entry: Any, mcap_io: Any) -> Any:
    """The time-stamp function of a map entry (``time`` key): message -> seconds."""
    if entry.time == "log_time":
        return lambda m: m.log_time_ns * 1e-9
    if entry.time == "publish_time":
        return lambda m: m.publish_time_ns * 1e-9
    getter = mcap_io.field_getter(entry.time)
    scale = None if entry.time_unit is None else conversion(entry.time_unit, "s").scale

    def field_time(m: Any) -> float:
        v = getter(m.message)
        if isinstance(v, dict):  # ROS 2 builtin_interfaces/Time (sec, nanosec), ROS 1 secs/nsecs
            sec = v.get("sec", v.get("secs"))
            nsec = v.get("nanosec", v.get("nsecs", 0))
            if isinstance(sec, (int, float)) and isinstance(nsec, (int, float)):
                return float(sec) + float(nsec) * 1e-9
            raise ConfigError(
                f"time field {entry.time!r} is a message without sec/nanosec "
                f"(has: {', '.join(map(str, v))})"
            )
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise ConfigError(f"time field {entry.time!r} holds {v!r:.40}, not a number")
        if scale is None:
            raise ConfigError(
                f"time field {entry.time!r} is a number: give time_unit (s, ms, us or ns)"
            )
        return float(v) * scale

    return field_time


def iter_mcap(
    path: str | PathLike[str], channel_map: ChannelMap, report: FileReport, progress: bool = False
) -> Iterator[tuple[float, dict[int, tuple[Any, Any]]]]:
    """Stream the ``source = "mcap"`` entries of a map from an MCAP file, in log-time order.

    Parameters
    ----------
    path : str or path
        MCAP file.
    channel_map : ChannelMap
        The map (``message`` = topic, ``signal`` = field path).
    report : FileReport
        Filled as the file is read (complete when the iterator is exhausted).
    progress : bool
        Show a tqdm progress bar (messages) for files of 8 MiB or more.

    Yields
    ------
    tuple
        The log time of the last message read and, per entry, new ``(time, value)`` arrays
        (source values, log time). [s]

    Raises
    ------
    ConfigError
        If a required field is absent from every message of its topic.
    """
    mcap_io = _mcap()
    p = Path(path)
    entries = channel_map.by_source("mcap")
    topics = sorted({str(e.message) for _, e in entries})
    getters: dict[str, list[tuple[int, Any, Buffer]]] = {}
    buffers: dict[int, Buffer] = {}
    for i, e in entries:
        buf = buffers[i] = Buffer()
        getters.setdefault(str(e.message), []).append((i, mcap_io.field_getter(e.signal), buf))
    got = dict.fromkeys(buffers, 0)
    missing: dict[int, int] = {}
    first_error: dict[int, str] = {}
    bad_type: dict[int, int] = {}
    per_topic: dict[str, int] = {}
    first: dict[str, Any] = {}  # first decoded message per mapped topic (unmapped-field report)
    rep = mcap_io.McapReadReport()
    n = 0
    t = 0.0

    def drain() -> dict[int, tuple[Any, Any]]:
        out = {}
        for i, b in buffers.items():
            if len(b):
                s = b.series(i, "")
                got[i] += int(s.t_s.size)
                out[i] = (s.t_s, s.values)
        return out

    clocks = {i: _clock(e, mcap_io) for i, e in entries}
    from tqdm import tqdm

    bar = tqdm(unit="msg", desc=p.name, leave=False,
               disable=not progress or p.stat().st_size < (8 << 20))  # fmt: skip
    for msg in mcap_io.iter_mcap_messages(p, topics, rep):
        n += 1
        t = msg.log_time_ns * 1e-9
        if report.t_first_s is None:
            report.t_first_s = t
        per_topic[msg.topic] = per_topic.get(msg.topic, 0) + 1
        first.setdefault(msg.topic, msg.message)
        for i, getter, buf in getters.get(msg.topic, ()):
            try:
                value = getter(msg.message)
                ts = clocks[i](msg)
            except PumpfdiError as exc:
                missing[i] = missing.get(i, 0) + 1
                first_error.setdefault(i, str(exc))
                continue
            try:
                x = float("nan") if value is None else float(value)  # JSON null: no value
            except (TypeError, ValueError):
                bad_type[i] = bad_type.get(i, 0) + 1
                first_error.setdefault(i, f"value {value!r:.60} is not a number")
                continue
            buf.t.append(ts)
            buf.v.append(x)
        if not n % CHUNK:
            report.records = n
            if rep.messages_expected and bar.total is None:
                bar.total = rep.messages_expected
            bar.update(CHUNK)
            yield t, drain()
    bar.close()
    last = drain()
    report.records = n
    report.t_last_s = t if n else None
    report.notes.extend(_report_notes(rep))
    signals: dict[str, set[str]] = {}
    for _, e in entries:
        signals.setdefault(str(e.message), set()).add(str(e.signal))
    in_file = _unmapped_report(p, topics, signals, first, report)
    for i, e in entries:
        label = channel_map.label(i)
        topic = str(e.message)
        if in_file is not None and topic not in in_file and not rep.lost:
            import difflib

            close = difflib.get_close_matches(topic, sorted(in_file), n=3, cutoff=0.5)
            hint = f"did you mean {', '.join(close)}? " if close else ""
            shown = ", ".join(sorted(in_file)[:20]) or "none"
            why = f"topic {topic!r} is not in {p.name} ({hint}topics: {shown})"
            if e.required:
                raise ConfigError(f"{label}: {why}")
            report.notes.append(f"{label}: {why}")
            continue
        if not got[i] and per_topic.get(topic) and e.required:
            raise ConfigError(f"{label}: {where(p)}: {first_error.get(i, 'no value')}")
        lost = missing.get(i, 0) + bad_type.get(i, 0)
        if lost:
            report.notes.append(
                f"{label}: {lost} message(s) without a numeric value ({first_error[i]})"
            )
    if n:
        yield t, last


#: Fields listed per topic by ``--inspect`` (a protobuf ground-truth message has thousands).
_MAX_FIELDS_SHOWN = 200


def _schema_units(schema: Any) -> dict[str, str]:
    """Field path -> unit from a JSON Schema (``unit`` key or ``[unit]`` in a description)."""
    import json
    import re

    out: dict[str, str] = {}
    if schema is None or getattr(schema, "encoding", "") != "jsonschema":
        return out
    try:
        doc = json.loads(bytes(schema.data))
    except (ValueError, UnicodeDecodeError):
        return out

    def walk(node: Any, prefix: str) -> None:
        if not isinstance(node, dict):
            return
        for name, sub in (node.get("properties") or {}).items():
            path = f"{prefix}.{name}" if prefix else str(name)
            if isinstance(sub, dict):
                unit = sub.get("unit")
                if unit is None:
                    m = re.search(r"\[([^\]]+)\]\s*$", str(sub.get("description", "")))
                    unit = m.group(1) if m else None
                if unit:
                    out[path] = str(unit)
                walk(sub, path)

    walk(doc, "")
    return out


def _leaves(message: Any, prefix: str = "") -> list[tuple[str, str, Any]]:
    """(path, type, sample) of a decoded message's leaves (long arrays as ``field[...]``)."""
    if isinstance(message, dict):
        out: list[tuple[str, str, Any]] = []
        for k, v in message.items():
            out.extend(_leaves(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    if isinstance(message, (list, tuple)):
        if len(message) > _MAX_LISTED_ITEMS:
            return [(f"{prefix}[...]", f"array[{len(message)}]", message[0] if message else None)]
        out = []
        for k, v in enumerate(message):
            out.extend(_leaves(v, f"{prefix}[{k}]"))
        return out
    kind = type(message).__name__
    return [(prefix, kind, message)]


def inspect_lines(path: str | PathLike[str]) -> list[str]:
    """Topics of an MCAP file with their fields, metadata and attachments, as text lines.

    Per topic: encoding, schema, message count, time span and rate; then each field as a map's
    ``signal`` writes it (``a.b[0].c``), its type, the unit the schema states (JSON Schema
    ``unit`` or a trailing ``[unit]`` in the description), and a sample value from the first
    message. Then the Metadata records and attachments.

    Parameters
    ----------
    path : str or path
        MCAP file.

    Returns
    -------
    list of str
        Lines for ``pumpfdi replay --inspect``.
    """
    mcap_io = _mcap()
    rows = mcap_io.inspect_mcap(path)
    out = [f"{path}: MCAP, {len(rows)} topic(s)"]
    wanted = [r.topic for r in rows if r.decodable and r.message_count]
    first: dict[str, Any] = {}
    rep = mcap_io.McapReadReport()
    try:
        for msg in mcap_io.iter_mcap_messages(path, wanted, rep):
            first.setdefault(msg.topic, msg.message)
            if len(first) == len(set(wanted)):
                break
    except PumpfdiError as exc:
        out.append(f"  note: fields not listed ({exc})")
    units = _units_by_topic(path)
    for r in rows:
        if r.first_log_time_ns is not None and r.last_log_time_ns is not None:
            span_s = (r.last_log_time_ns - r.first_log_time_ns) * 1e-9
            span = f"{r.first_log_time_ns * 1e-9:.6f}..{r.last_log_time_ns * 1e-9:.6f} s"
            if r.message_count > 1 and span_s > 0:
                span += f", {(r.message_count - 1) / span_s:.4g} Hz"
        else:
            span = "no messages"
        note = f"  ({r.note})" if r.note else ""
        flag = "" if r.decodable else "  [not decodable]"
        out.append(
            f"  {r.topic:32s} {r.message_encoding}/{r.schema_encoding} {r.schema_name} "
            f"x{r.message_count}  {span}{flag}{note}"
        )
        sample = first.get(r.topic)
        if sample is None:
            continue
        u = units.get(r.topic, {})
        leaves = _leaves(sample)
        if len(leaves) > _MAX_FIELDS_SHOWN:
            out.append(f"      ({len(leaves)} fields; the first {_MAX_FIELDS_SHOWN} shown)")
        for fpath, kind, value in leaves[:_MAX_FIELDS_SHOWN]:
            shown = f"{value!r:.40}" if not isinstance(value, (bytes, bytearray)) else "<bytes>"
            unit = f"  [{u[fpath]}]" if fpath in u else ""
            out.append(f"      {fpath:40s} {kind:8s} e.g. {shown}{unit}")
    for name, md in rep.metadata.items():
        keys = ", ".join(f"{k}={v!r:.30}" for k, v in list(md.items())[:8])
        out.append(f"  metadata {name!r}: {keys}")
    for name, media, size in _attachments(path, rep):
        out.append(f"  attachment {name!r} ({media or 'no media type'}, {size} B)")
    return out


def _units_by_topic(path: str | PathLike[str]) -> dict[str, dict[str, str]]:
    from pumpfdi.replay.mcap_report import McapReadReport
    from pumpfdi.replay.mcap_scan import McapFile, check_file

    rep = McapReadReport()
    size = check_file(path)
    with Path(path).open("rb") as fh:
        mf = McapFile(fh, size, rep, False)
        try:
            mf.read_header()
            summary, _ = mf.read_summary()
        except PumpfdiError:
            return {}
        if summary is None:
            return {}
        return {
            ch.topic: _schema_units(summary.schemas.get(ch.schema_id))
            for ch in summary.channels.values()
        }


def _attachments(path: str | PathLike[str], rep: Any) -> list[tuple[str, str, int]]:
    from pumpfdi.replay.mcap_report import McapReadReport
    from pumpfdi.replay.mcap_scan import McapFile, check_file

    found = list(rep.attachments)
    if found:
        return found
    size = check_file(path)
    with Path(path).open("rb") as fh:
        mf = McapFile(fh, size, McapReadReport(), False)
        try:
            mf.read_header()
            summary, _ = mf.read_summary()
        except PumpfdiError:
            return found
        if summary is not None:
            return [(a.name, a.media_type, int(a.data_size)) for a in summary.attachment_indexes]
    return found
