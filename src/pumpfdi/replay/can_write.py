"""Runs as CAN logs (``.blf``, ``.asc``) through a database and a channel map.

Library: cantools encodes the frames (raw integers computed here: rounding, clipping and
angle wrapping are explicit and counted), python-can's ``can.Logger`` writes the file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from pumpfdi.errors import ConfigError, PumpfdiError, where
from pumpfdi.replay.can_batch import na_raw
from pumpfdi.replay.can_io import load_database
from pumpfdi.replay.inputs import one_line
from pumpfdi.replay.maps import ChannelMap, load_map, shipped_dbc
from pumpfdi.run import Run, channel_unit

#: Latest absolute time a .blf/.asc header can carry (datetime's year 9999, Unix s). [s]
_MAX_LOG_S = 253_402_300_799.0


@dataclass
class CanWriteReport:
    """What :func:`write_can_log` wrote and left out."""

    path: Path
    frames: int = 0
    exported: dict[str, str] = field(default_factory=dict)  # channel -> Message.Signal
    not_exported: list[str] = field(default_factory=list)
    clipped: dict[str, int] = field(default_factory=dict)
    nan_skipped: dict[str, int] = field(default_factory=dict)
    nan_as_na: dict[str, int] = field(default_factory=dict)
    zero_filled: list[str] = field(default_factory=list)
    na_filled: list[str] = field(default_factory=list)

    def lines(self) -> list[str]:
        """Text for ``pumpfdi convert``."""
        out = [f"{self.path}: wrote {self.frames} frames, {len(self.exported)} channels"]
        if self.not_exported:
            out.append(
                f"  not exported (no map entry in the database): {', '.join(self.not_exported)}"
            )
        for ch, k in self.clipped.items():
            out.append(f"  {ch}: {k} sample(s) clipped to the signal's range")
        for ch, k in self.nan_skipped.items():
            out.append(f"  {ch}: {k} NaN/inf sample(s): those frames not written")
        for ch, k in self.nan_as_na.items():
            out.append(f"  {ch}: {k} NaN/inf sample(s) written as the signal's 'not available'")
        if self.na_filled:
            out.append(
                "  signals without a channel written as 'not available' (read back as NaN): "
                + ", ".join(self.na_filled)
            )
        if self.zero_filled:
            out.append(
                f"  signals without a channel written as raw 0: {', '.join(self.zero_filled)}"
            )
        return out


def _raw_range(sig: Any) -> tuple[float, float]:
    if sig.is_float:
        lo, hi = -np.inf, np.inf
    elif sig.is_signed:
        lo, hi = -(2.0 ** (sig.length - 1)), 2.0 ** (sig.length - 1) - 1
    else:
        lo, hi = 0.0, 2.0**sig.length - 1
    for bound, pick in ((sig.minimum, max), (sig.maximum, min)):
        if bound is not None and sig.scale:
            r = (bound - sig.offset) / sig.scale
            r = np.ceil(r - 1e-9) if pick is max else np.floor(r + 1e-9)
            if sig.scale < 0:
                continue
            lo, hi = (pick(lo, r), hi) if pick is max else (lo, pick(hi, r))
    return float(lo), float(hi)


def write_can_log(
    run: Run,
    path: str | PathLike[str],
    dbc: str | PathLike[str] | None = None,
    channel_map: ChannelMap | str | PathLike[str] | None = None,
) -> CanWriteReport:
    """Write a Run as a CAN log (``.blf`` or ``.asc``) through a database and a channel map.

    Every mapped message is sent once per Run sample (time stamps = ``time_s``); a multiplexed
    message once per multiplexer value that carries a mapped signal. Values are rounded to the
    signal's resolution, so reading the log back with the same map reproduces the Run within
    half a scale step. Angles (channels in rad) are written modulo one turn; values outside a
    signal's range are clipped (counted). A NaN sample, and a signal of a written message that no
    channel fills, are written as the signal's "not available" raw value when its value table
    has one (:func:`~pumpfdi.replay.can_batch.na_raw`; the shipped DBC has one for every
    signal), which a replay reads back as NaN; without one the frame is not written (NaN) or
    the signal is written as raw 0 (both listed in the report).

    Parameters
    ----------
    run : Run
        The run.
    path : str or path
        Output ``.blf`` or ``.asc``.
    dbc : str or path or None
        Database; default the map's ``meta.dbc``, else the shipped EHA DBC.
    channel_map : ChannelMap or str or path or None
        Map (object, file or shipped id); default ``"eha-can-example"``.

    Returns
    -------
    CanWriteReport
        Frames written, channels exported/left out, clipped and NaN samples.

    Raises
    ------
    PumpfdiError
        On a bad suffix, database or map, or when nothing can be exported.
    """
    import can

    out = Path(path)
    s = out.suffix.lower()
    if s not in (".blf", ".asc"):
        raise PumpfdiError(f"{where(out)}: CAN export writes .blf or .asc, not {s!r}")
    cmap = (
        channel_map
        if isinstance(channel_map, ChannelMap)
        else load_map(channel_map or "eha-can-example")
    )
    db_path = dbc or cmap.dbc_path() or shipped_dbc()
    database = load_database(db_path)
    cmap = cmap.with_database_units(database)
    report = CanWriteReport(out)
    n = len(run.data)
    # message name -> list of (signal, raw int/float array, bad mask)
    per_msg: dict[str, list[tuple[Any, npt.NDArray[Any], npt.NDArray[np.bool_]]]] = {}
    messages: dict[str, Any] = {}
    for i, entry in cmap.by_source("can"):
        if entry.channel not in run.data.columns:
            continue
        assert entry.message is not None
        msg = database.message(entry.message, cmap.label(i))
        try:
            sig = msg.get_signal_by_name(entry.signal)
        except KeyError:
            raise ConfigError(
                f"{cmap.label(i)}: signal {entry.signal!r} is not in message {msg.name}"
            ) from None
        si = run[entry.channel]
        if channel_unit(entry.channel) == "rad":  # an angle: written modulo one turn
            si = np.mod(si, 2.0 * np.pi)
        phys = entry.from_si(si)
        bad = ~np.isfinite(phys)
        raw = (np.where(bad, 0.0, phys) - sig.offset) / sig.scale
        lo, hi = _raw_range(sig)
        if not sig.is_float:
            raw = np.rint(raw)
        clipped = ((raw < lo) | (raw > hi)) & ~bad
        if clipped.any():
            report.clipped[entry.channel] = int(clipped.sum())
        raw = np.clip(raw, lo, hi)
        na = na_raw(sig)
        if bad.any() and na is not None:
            report.nan_as_na[entry.channel] = int(bad.sum())
            raw = np.where(bad, float(na), raw)
            bad = np.zeros(n, dtype=bool)
        elif bad.any():
            report.nan_skipped[entry.channel] = int(bad.sum())
        per_msg.setdefault(msg.name, []).append((sig, raw, bad))
        messages[msg.name] = msg
        report.exported[entry.channel] = f"{msg.name}.{sig.name}"
    report.not_exported = [c for c in run.channels if c not in report.exported]
    if not per_msg:
        raise PumpfdiError(
            f"{where(out)}: no channel of the run is mapped to {database.path.name} by {cmap.path}"
        )
    # frame groups: (message, mux {name: value} or {}, signals in this frame)
    groups: list[
        tuple[Any, dict[str, int], list[tuple[Any, npt.NDArray[Any], npt.NDArray[np.bool_]]]]
    ] = []
    for name, sigs in per_msg.items():
        msg = messages[name]
        plain = [x for x in sigs if not x[0].multiplexer_ids]
        muxed = [x for x in sigs if x[0].multiplexer_ids]
        if not muxed:
            groups.append((msg, {}, plain))
            continue
        for value in sorted({v for x in muxed for v in x[0].multiplexer_ids}):
            members = [x for x in muxed if value in x[0].multiplexer_ids]
            mux_name = members[0][0].multiplexer_signal
            groups.append((msg, {mux_name: value}, plain + members))
    t = run.time_s
    t0 = float(run.meta.get("start_time_s", 0.0) or 0.0)
    if n:
        lo, hi = t0 + float(t[0]), t0 + float(t[-1])
        if not (lo >= 0.0 and hi < _MAX_LOG_S):
            raise PumpfdiError(
                f"{where(out)}: the run's times reach {lo:.6g}..{hi:.6g} s (start_time_s "
                f"{t0:.6g} + time_s); a {s} log stores absolute times from 1970 to year 9999 "
                f"(0..{_MAX_LOG_S:.6g} s): check the Run's time_s/start_time_s"
            )
    zero: set[str] = set()
    na_fill: set[str] = set()
    try:
        writer = can.Logger(str(out))
    except Exception as exc:
        raise PumpfdiError(f"{where(out)}: cannot write ({one_line(exc)})") from exc
    frames = 0
    try:
        prepared = []
        for msg, mux, sigs in groups:
            active = {s.name for s, _, _ in sigs} | set(mux)
            needed = _branch_signals(msg, mux)
            fill = {}
            for nm in needed:
                if nm in active:
                    continue
                na = na_raw(msg.get_signal_by_name(nm))
                fill[nm] = 0 if na is None else na
                (zero if na is None else na_fill).add(f"{msg.name}.{nm}")
            bad_any = np.zeros(n, dtype=bool)
            cols = []
            for sig, raw, bad in sigs:
                bad_any |= bad
                cols.append(
                    (sig.name, raw.tolist() if sig.is_float else raw.astype(np.int64).tolist())
                )
            prepared.append((msg, mux, fill, cols, bad_any.tolist()))
        for k in range(n):
            ts = t0 + float(t[k])
            for msg, mux, fill, cols, skip in prepared:
                if skip[k]:
                    continue
                data = dict(fill)
                data.update(mux)
                for nm, col in cols:
                    data[nm] = col[k]
                payload = msg.encode(data, scaling=False, strict=False)
                writer.on_message_received(
                    can.Message(
                        timestamp=ts,
                        arbitration_id=msg.frame_id,
                        is_extended_id=bool(msg.is_extended_frame),
                        data=payload,
                        channel=0,
                    )
                )
                frames += 1
    except PumpfdiError:
        raise
    except Exception as exc:  # cantools EncodeError, OSError
        raise PumpfdiError(f"{where(out)}: cannot write frame {frames} ({one_line(exc)})") from exc
    finally:
        writer.stop()
    report.frames = frames
    report.zero_filled = sorted(zero)
    report.na_filled = sorted(na_fill)
    return report


def _branch_signals(msg: Any, mux: dict[str, int]) -> list[str]:
    """Signal names cantools needs to encode ``msg`` with the multiplexer values ``mux``."""
    names: list[str] = []

    def walk(tree: list[Any]) -> None:
        for node in tree:
            if isinstance(node, str):
                names.append(node)
            else:
                for mux_name, branches in node.items():
                    names.append(mux_name)
                    value = mux.get(mux_name)
                    if value is None:
                        value = min(branches)
                        mux[mux_name] = value
                    walk(branches.get(value, []))

    walk(msg.signal_tree)
    return names
