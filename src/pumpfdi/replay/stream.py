"""The replay loop: sources advanced window by window, merged and resampled into a sink.

One code path for every replay: each input file (and reader kind) is a :class:`Source`, an
iterator of decoded batches in file order. :class:`Stream` advances all sources together by
``window_s`` of log time (the least advanced source sets the pace, so consecutive files of one
recording are read one after the other and a source far ahead waits), commits every sample
older than the *horizon* (the least advanced source's time minus ``margin_s``) to its
:class:`~pumpfdi.replay.merge.ChannelState`, and writes each output instant as soon as every
channel can fill it (:meth:`~pumpfdi.replay.merge.ChannelState.resolved_until`) to a sink:
:class:`RunCollector` (the in-memory :func:`pumpfdi.replay.read_log`) or :class:`ParquetSink`
(:func:`pumpfdi.replay.replay_to_parquet`, one row group per 8 MiB of rows). Memory is then the
window, the margin, the lead-in of the clock rules (:data:`~pumpfdi.replay.merge.LEAD_S`) and
the longest interval still to be interpolated, never the file size.

Two things stop streaming; the replay then runs again with the whole log as one window
(``window_s = inf``, the in-memory path, same rules) and says so in the report:

- a sample earlier than an already committed horizon (a log more than ``margin_s`` out of
  time order): :class:`~pumpfdi.replay.merge.LateSample`;
- more than ``max_held`` samples waiting (a channel whose samples are so sparse that its
  next sample is far ahead).

Every reader streams (:mod:`pumpfdi.replay.formats`): CAN logs (python-can's ``LogReader`` is
sequential), MCAP files (log-time order), MDF files (record blocks per channel group) and
CSV/Parquet tables (chunks, record batches).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final, Protocol

import numpy as np
import numpy.typing as npt
import pandas as pd

from pumpfdi.errors import InputError
from pumpfdi.replay.formats.base import Batch
from pumpfdi.replay.inputs import collect_warnings, warning_notes
from pumpfdi.replay.maps import ChannelMap
from pumpfdi.replay.merge import (
    GAP_PERIODS,
    LEAD_S,
    ChannelState,
    LateSample,
    NonMonotonic,
    check_size,
)
from pumpfdi.replay.report import FileReport, ReplayReport
from pumpfdi.run import Run, RunParquetWriter

Array = npt.NDArray[np.float64]

#: Log time the sources advance per step. [s]
WINDOW_S: Final = 2.0
#: How far a log may be out of time order before the replay falls back to memory. [s]
MARGIN_S: Final = 1.0
#: Samples held (waiting for their window) before the replay falls back to memory. [-]
MAX_HELD: Final = 4_000_000
#: Output bytes per Parquet row group (float64 rows, at least 256 rows). [-]
GROUP_BYTES: Final = 8 << 20
#: Output rows resampled and written per block (bounds memory whatever a window spans). [-]
MAX_ROWS: Final = 262_144
#: Shortest time jump: no channel has a sample for this long (and every channel's gap rule
#: agrees), so the output clock skips the span instead of writing NaN rows across it. [s]
JUMP_S: Final = 1.0
#: Several inputs whose samples lie this far apart have different clocks (an error naming
#: --align / --offset-s), not one recording with a time jump. [s]
FILES_APART_S: Final = 86_400.0
#: Time jumps listed in the report (all are counted). [-]
MAX_JUMPS_KEPT: Final = 20


@dataclass
class Source:
    """One reader over one file: its batches, clock shift and report.

    Parameters
    ----------
    index : int
        Position among the inputs (ties of equal time stamps keep this order). [-]
    name : str
        File name, for the channel origins.
    report : FileReport
        Filled by the reader as it goes.
    batches : iterator
        Decoded :data:`Batch` es in file order.
    offset_s : float
        Clock offset added after alignment. [s]
    align : {"absolute", "start"}
        Keep the file's clock, or start it at 0 (its first frame) before the offset.
    capture : bool
        Collect library warnings while the reader runs (readers that read the whole file at
        once collect their own).
    """

    index: int
    name: str
    report: FileReport
    batches: Iterator[Batch]
    offset_s: float = 0.0
    align: str = "absolute"
    capture: bool = True
    shift_s: float | None = None
    time_s: float = -math.inf
    done: bool = False
    warnings: dict[str, int] = field(default_factory=dict)

    def _shift(self) -> float:
        if self.shift_s is None:
            start = (self.report.t_first_s or 0.0) if self.align == "start" else 0.0
            self.shift_s = self.offset_s - start
        return self.shift_s

    def next_batch(self) -> dict[int, tuple[Array, Array]] | None:
        """The next batch on the common clock, or ``None`` when exhausted."""
        try:
            if self.capture:
                with collect_warnings([], counts=self.warnings):
                    t_s, batch = next(self.batches)
            else:
                t_s, batch = next(self.batches)
        except StopIteration:
            self.done = True
            self.report.notes.extend(warning_notes(self.warnings))
            shift = self._shift()
            if shift:
                self.report.notes.append(
                    f"time shifted by {shift:+.9g} s ({self.align} clock, "
                    f"offset {self.offset_s:+g} s)"
                )
            return None
        shift = self._shift()
        self.time_s = max(self.time_s, t_s + shift)
        if shift:
            batch = {i: (t + shift, v) for i, (t, v) in batch.items()}
        return batch


class Sink(Protocol):
    """Where the output rows go; ``keep`` (set after the run) lists the columns with data."""

    keep: list[int]

    def open(self, names: list[str]) -> None:
        """Start with these channel columns (after ``time_s``)."""

    def write(self, time_s: Array, columns: list[Array]) -> None:
        """Append rows: ``time_s`` from the run start and one array per column. [s]"""

    def abort(self) -> None:
        """Discard everything (an error, or a restart in memory)."""


@dataclass
class StreamSettings:
    """How a replay streams (none of it changes the result, only memory and fallbacks).

    Parameters
    ----------
    window_s : float
        Log time per step; ``inf`` reads the whole log first (in memory). [s]
    margin_s : float
        Tolerated disorder of the log's time stamps. [s]
    lead_s : float
        Lead-in of the clock and period rules (this one does change the result). [s]
    max_held : int
        Samples waiting before falling back to memory. [-]
    """

    window_s: float = WINDOW_S
    margin_s: float = MARGIN_S
    lead_s: float = LEAD_S
    max_held: int = MAX_HELD


class Stream:
    """Advance the sources, commit, resample and write (module docstring).

    Parameters
    ----------
    sources : list of Source
        The inputs.
    channel_map : ChannelMap
        The map.
    candidates : list of int
        Map entries some source may fill, in output column order. [-]
    rate_hz : float or None
        Output rate; ``None``: from the lead-in (:mod:`pumpfdi.replay.merge`). [Hz]
    non_monotonic : {"sort", "reject"}
        Backward time step policy.
    settings : StreamSettings
        Window, margin, lead-in, budget.
    """

    def __init__(
        self,
        sources: list[Source],
        channel_map: ChannelMap,
        candidates: list[int],
        rate_hz: float | None,
        non_monotonic: NonMonotonic,
        settings: StreamSettings,
    ) -> None:
        self.sources = sources
        self.map = channel_map
        self.rate_hz = rate_hz
        self.settings = settings
        self.states = {
            i: ChannelState(
                channel_map.entries[i].channel,
                channel_map.label(i),
                non_monotonic,
                settings.lead_s,
            )
            for i in candidates
        }
        self.horizon = -math.inf
        self.latest = -math.inf  # latest mapped sample seen (for the size check)
        self.t0: float | None = None
        self.rate: float | None = None  # None with t0 set: the shared-stamps clock
        self.note = ""
        self.k_next = 0
        self.e_prev = -math.inf
        self.rows = 0
        self.g_last = math.nan
        self.jumps: list[tuple[float, float]] = []
        self.jump_count = 0

    def _pull(self, src: Source) -> None:
        batch = src.next_batch()
        if not batch:
            return
        for i, (t, v) in batch.items():
            st = self.states.get(i)
            if st is None or not t.size:
                continue
            lo, hi = float(np.min(t)), float(np.max(t))
            if lo <= self.horizon:
                raise LateSample(
                    f"{src.name}: a sample at {lo:.6f} s came after samples up to "
                    f"{self.horizon + self.settings.margin_s:.6f} s (the log is more than "
                    f"{self.settings.margin_s:g} s out of time order)"
                )
            st.ingest(src.index, t, self.map.entries[i].to_si(v))
            src.time_s = max(src.time_s, hi)
            self.latest = max(self.latest, hi)

    def run(self, sink: Sink) -> list[int]:
        """Replay everything into ``sink``.

        Returns
        -------
        list of int
            The map entries that received samples (the output channels), in order. [-]

        Raises
        ------
        LateSample
            When streaming is impossible (module docstring); the caller replays in memory.
        """
        s = self.settings
        sink.open([self.map.entries[i].channel for i in self.states])
        for src in self.sources:
            self._pull(src)
        while True:
            active = [x for x in self.sources if not x.done]
            if active:
                slowest = min(active, key=lambda x: x.time_s)
                target = slowest.time_s + s.window_s
                pulled = False
                for x in active:
                    while not x.done and x.time_s < target:
                        self._pull(x)
                        pulled = True
                if not pulled:  # e.g. an empty table's time is -inf: progress regardless
                    self._pull(slowest)
            active = [x for x in self.sources if not x.done]
            final = not active
            h = math.inf if final else min(x.time_s for x in active) - s.margin_s
            self.horizon = max(self.horizon, h)
            for st in self.states.values():
                st.commit(self.horizon, final)
            self._emit(sink, final)
            if final:
                break
            held = sum(st.held for st in self.states.values())
            if held > s.max_held:
                raise LateSample(
                    f"{held} samples waiting for the output clock (more than {s.max_held}: "
                    "a channel's samples are too sparse to stream)"
                )
        return [i for i, st in self.states.items() if st.report.samples]

    def _fix_clock(self, final: bool) -> bool:
        firsts = [st.first_s for st in self.states.values() if st.first_s is not None]
        if not firsts:
            if final:
                raise InputError(f"replay: no samples in any mapped channel{self._losses()}")
            return False
        t0 = min(firsts)
        if self.rate_hz is not None:
            self.t0, self.rate, self.note = t0, self.rate_hz, "as requested"
            return True
        lead_end = t0 + self.settings.lead_s
        if not final and self.horizon < lead_end:
            return False
        lead = [
            st for st in self.states.values() if st.first_s is not None and st.first_s <= lead_end
        ]
        if any(st.period_s is None for st in lead):
            return False
        upto = float(np.nextafter(lead_end, math.inf))
        first = lead[0].stamps(t0, upto)
        if all(np.array_equal(st.stamps(t0, upto), first) for st in lead[1:]):
            self.t0, self.rate = t0, None
            self.note = "the sources' own time stamps, shared by all channels"
            return True
        periods = [st.period_s for st in lead if st.period_s is not None and not st.sparse]
        if periods:
            self.t0, self.rate = t0, float(f"{1.0 / min(periods):.4g}")
            self.note = "the fastest channel's median rate, 4 significant digits"
        else:  # only sparse channels in the lead-in
            self.t0, self.rate = t0, float(f"{1.0 / self.settings.lead_s:.4g}")
            self.note = "one sample per lead-in span: only sparse channels (pass --rate-hz)"
        return True

    def _losses(self) -> str:
        """What the readers lost, for an error that says nothing was left."""
        parts = []
        for src in self.sources:
            rep = src.report
            if rep.damage:
                parts.append(f"{src.name}: {rep.damage[0].text()}")
            lost = [n for n in rep.notes if n.startswith("lost ")]
            if lost:
                parts.append(f"{src.name}: {lost[0]}")
            elif not rep.records:
                parts.append(f"{src.name}: no records read")
        return f" ({'; '.join(parts)})" if parts else ""

    def _emit(self, sink: Sink, final: bool) -> None:
        if self.t0 is None and not self._fix_clock(final):
            return
        t0 = self.t0
        assert t0 is not None
        states = list(self.states.values())
        ends = [float(st.t[-1]) for st in states if st.t.size]
        t_max = max(ends) if ends else t0
        e = math.inf
        if not final:
            e = min(min(st.resolved_until(self.horizon) for st in states), t_max)
        if self.rate is None:
            parts = [st.stamps(self.e_prev, e) for st in states]
            grid = np.unique(np.concatenate(parts)) if parts else np.empty(0)
            self.e_prev = e
        else:
            rate = self.rate
            if final:
                k_hi = int(np.floor((t_max - t0) * rate + 1e-9)) + 1
            else:
                k_hi = max(self.k_next, int(np.floor((e - t0) * rate)) + 2)
            k = self.k_next
            for a, b in self._gaps(states, t0 + k / rate, t0 + k_hi / rate):
                k_a = min(k_hi, int(np.floor((a - t0) * rate + 1e-9)) + 1)  # rows up to a
                k = self._write_rows(sink, t0, rate, k, k_a, e, final)
                if k < k_a:  # the window ends before the jump: take it up next time
                    break
                k = max(k, int(np.ceil((b - t0) * rate - 1e-9)))
                self._jump(a, b)
            else:
                k = self._write_rows(sink, t0, rate, k, k_hi, e, final)
            self.k_next = k
            return
        self._write(sink, t0, grid)

    def _write(self, sink: Sink, t0: float, grid: Array) -> None:
        for k in range(0, grid.size, MAX_ROWS):  # bounded blocks, whatever the span
            part = grid[k : k + MAX_ROWS]
            check_size(self.rows + int(part.size), float(part[-1] - t0), self.rate or 0.0)
            columns = [st.resample(part) for st in self.states.values()]
            sink.write(part - t0, columns)
            self.rows += int(part.size)
            self.g_last = float(part[-1])

    def _write_rows(
        self, sink: Sink, t0: float, rate: float, k_lo: int, k_end: int, e: float, final: bool
    ) -> int:
        """Rows ``k_lo <= k < k_end`` of the fixed-rate clock (before ``e`` unless final);
        returns the first row not written."""
        k = k_lo
        while k < k_end:
            n = min(MAX_ROWS, k_end - k)
            grid = t0 + np.arange(k, k + n, dtype=np.float64) / rate
            if not final:
                grid = grid[grid < e]
            if grid.size:
                self._write(sink, t0, grid)
            k += int(grid.size)
            if grid.size < n:
                break
        return k

    def _gaps(self, states: list[ChannelState], a: float, b: float) -> list[tuple[float, float]]:
        """Spans inside ``[a, b)`` where no channel has a sample and every channel is in a gap
        (longer than :data:`JUMP_S` and than each channel's gap rule): time jumps."""
        periods = [st.period_s for st in states if st.period_s is not None]
        jump = max([JUMP_S, *(GAP_PERIODS * p for p in periods if math.isfinite(p))])
        parts = [st.t for st in states if st.t.size]
        if not parts or b - a <= jump:
            return []
        t = np.unique(np.concatenate(parts))
        t = t[(t >= a - jump) & (t <= b + jump)] if t.size > 2 else t
        if t.size < 2:
            return []
        dt = np.diff(t)
        return [(float(t[k]), float(t[k + 1])) for k in np.flatnonzero(dt > jump)
                if t[k + 1] > a and t[k] < b]  # fmt: skip

    def _jump(self, a: float, b: float) -> None:
        if len(self.sources) > 1 and b - a > FILES_APART_S:
            raise InputError(
                f"replay: no sample in any channel from {a:.6f} to {b:.6f} s ({b - a:.6g} s) "
                "between the inputs' clocks; if the sources' clocks differ use --align start or "
                "--offset-s"
            )
        if len(self.jumps) < MAX_JUMPS_KEPT:
            self.jumps.append((a, b))
        self.jump_count += 1

    def finish(self, report: ReplayReport, used: list[int], files: list[Source]) -> None:
        """Fill the report's channels and clock (after :meth:`run`).

        Parameters
        ----------
        report : ReplayReport
            Receives channel reports, rate and start time.
        used : list of int
            From :meth:`run`. [-]
        files : list of Source
            The sources, for the channel origins.
        """
        assert self.t0 is not None
        for i in used:
            st = self.states[i]
            e = self.map.entries[i]
            fld = f"{e.message}.{e.signal}" if e.message else e.signal
            st.report.source = "; ".join(
                f"{src.name} {fld}" for src in files if src.index in st.sources
            )
            report.channels.append(st.report)
        span = self.g_last - self.t0
        report.rate_hz = float((self.rows - 1) / span) if self.rows > 1 and span > 0 else None
        if self.rate is None:
            report.rate_note = self.note
        else:
            report.rate_note = f"{self.rate:.6g} Hz, {self.note}"
        report.start_time_s = float(self.t0)
        if self.jump_count:
            shown = ", ".join(f"{a:.6f}..{b:.6f} s" for a, b in self.jumps)
            more = (
                f" (+{self.jump_count - len(self.jumps)} more)"
                if self.jump_count > len(self.jumps)
                else ""
            )
            report.notes.append(
                f"{self.jump_count} time jump(s) with no sample in any channel, skipped by the "
                f"output clock (not filled): {shown}{more} (source clock)"
            )
            report.time_jumps = list(self.jumps)


def run_meta(channel_map: ChannelMap, report: ReplayReport, meta: dict[str, Any]) -> dict[str, Any]:
    """The Run metadata of a replay (what :func:`pumpfdi.replay.read_log` stores).

    Parameters
    ----------
    channel_map : ChannelMap
        The map.
    report : ReplayReport
        The finished report.
    meta : dict
        Files, offsets, alignment, database.

    Returns
    -------
    dict
        JSON-serialisable metadata.
    """
    from pumpfdi._version import __version__

    out: dict[str, Any] = {
        "source": "replay",
        "map_id": channel_map.meta.id,
        "map_path": str(channel_map.path),
        "start_time_s": report.start_time_s,
        "sample_rate_hz": report.rate_hz,
    }
    out.update(meta)
    out["replay"] = report.to_dict()
    out.setdefault("pumpfdi_version", __version__)
    return out


class RunCollector:
    """Sink keeping the rows in memory; :meth:`run` builds the Run."""

    def __init__(self) -> None:
        self.names: list[str] = []
        self.blocks: list[Array] = []
        self.keep: list[int] = []

    def open(self, names: list[str]) -> None:
        """Start (see :class:`Sink`)."""
        self.names = names
        self.blocks = []

    def write(self, time_s: Array, columns: list[Array]) -> None:
        """Append rows (see :class:`Sink`). [s]"""
        self.blocks.append(np.column_stack([time_s, *columns]))

    def abort(self) -> None:
        """Drop the rows."""
        self.blocks = []

    def run(self, meta: dict[str, Any]) -> Run:
        """The Run of the columns in ``keep`` (positions among the opened names).

        Parameters
        ----------
        meta : dict
            Run metadata.
        """
        keep = self.keep
        cols = [0, *(k + 1 for k in keep)]
        if len(cols) == len(self.names) + 1:
            table = np.concatenate(self.blocks) if len(self.blocks) > 1 else self.blocks[0]
        else:
            table = np.concatenate([b[:, cols] for b in self.blocks])
        self.blocks = []
        names = ["time_s", *(self.names[k] for k in keep)]
        return Run(pd.DataFrame(table, columns=names, copy=False), meta)


class ParquetSink:
    """Sink writing Parquet row groups through :class:`pumpfdi.run.RunParquetWriter` (the
    Run's one Parquet layout).

    Rows go to ``path`` (the temporary file of :func:`pumpfdi.atomic.atomic_output`, renamed
    over the target by the caller when complete); the Run metadata (the report is only complete
    at the end) is written when the file is closed.

    Parameters
    ----------
    path : Path
        The ``.parquet`` file to fill.
    rows_per_group : int or None
        Rows buffered per row group; ``None``: :data:`GROUP_BYTES` worth. [-]
    """

    def __init__(self, path: Path, rows_per_group: int | None = None) -> None:
        self.path = path
        self.rows_per_group = rows_per_group
        self.names: list[str] = []
        self.pending: list[Array] = []
        self.pending_rows = 0
        self.writer: RunParquetWriter | None = None
        self.rows = 0
        self.keep: list[int] = []

    def open(self, names: list[str]) -> None:
        """Start (see :class:`Sink`)."""
        self.names = names
        if self.rows_per_group is None:
            self.rows_per_group = max(256, GROUP_BYTES // (8 * (len(names) + 1)))
        self.writer = RunParquetWriter(self.path, names)

    def write(self, time_s: Array, columns: list[Array]) -> None:
        """Append rows (see :class:`Sink`). [s]"""
        self.pending.append(np.column_stack([time_s, *columns]))
        self.pending_rows += int(time_s.size)
        if self.pending_rows >= (self.rows_per_group or 1):
            self._flush()

    def _flush(self) -> None:
        if not self.pending:
            return
        block = np.concatenate(self.pending) if len(self.pending) > 1 else self.pending[0]
        self.pending, self.pending_rows = [], 0
        assert self.writer is not None
        self.writer.write(block)
        self.rows += block.shape[0]

    def abort(self) -> None:
        """Close the writer (the caller's atomic output removes the file)."""
        if self.writer is not None:
            self.writer.abort()
            self.writer = None
        self.pending = []

    def close(self, meta: dict[str, Any]) -> Path:
        """Finish the file with the metadata; drop columns not in ``keep`` (never had samples).

        Parameters
        ----------
        meta : dict
            Run metadata (stored as JSON under the key ``pumpfdi``).

        Returns
        -------
        Path
            The written file.
        """
        self._flush()
        assert self.writer is not None
        out = self.writer.close(meta, [self.names[k] for k in self.keep])
        self.writer = None
        return out
