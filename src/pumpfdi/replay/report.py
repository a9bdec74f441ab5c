"""What a replay found and did: the report stored in ``Run.meta["replay"]`` and printed by the CLI.

Nothing is dropped or changed silently: every file lists its frames, skipped error/remote frames,
removed duplicate frames, undecodable ids and unmapped messages/signals; every channel lists
its samples, NaN/inf counts, duplicate and out-of-order timestamps (and whether they were sorted
or rejected), gaps, an estimate of dropped frames and how many output samples are NaN.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

#: How many items of a long list (ids, gaps) the text report shows; the dict keeps all counts.
SHOW: int = 8


@dataclass
class Damage:
    """An unreadable part of a log: where, why, and what was lost around it.

    Parameters
    ----------
    reason : str
        What was wrong (the reader's one-line message).
    offset : int or None
        Byte offset of the damage from the start of the file (``None``: unknown). [-]
    length : int or None
        Bytes skipped (``None``: unknown, e.g. to the end of the file). [-]
    line : int or None
        Line number (text formats). [-]
    frames_lost : int or None
        Frames lost (``None``: unknown, e.g. inside a compressed block). [-]
    t_before_s, t_after_s : float or None
        Time stamps of the last frame read before and the first one after the damage (the time
        span that is missing from the log; ``None``: no frame on that side). [s]
    """

    reason: str
    offset: int | None = None
    length: int | None = None
    line: int | None = None
    frames_lost: int | None = None
    t_before_s: float | None = None
    t_after_s: float | None = None

    def text(self) -> str:
        """One line for the report."""
        at = []
        if self.line is not None:
            at.append(f"line {self.line}")
        if self.offset is not None:
            at.append(f"byte {self.offset}")
        place = ", ".join(at) or "unknown position"
        size = f" (+{self.length} B)" if self.length else ""
        lost = (
            "unknown number of frames lost"
            if self.frames_lost is None
            else f"{self.frames_lost} frame(s) lost"
        )
        a = "start" if self.t_before_s is None else f"{self.t_before_s:.6f} s"
        b = "end of file" if self.t_after_s is None else f"{self.t_after_s:.6f} s"
        return f"damaged at {place}{size}: {self.reason}; {lost}, between {a} and {b}"


@dataclass
class FileReport:
    """One input file.

    Parameters
    ----------
    path : str
        The file.
    kind : str
        Reader used: ``"can"``, ``"mdf"``, ``"table"``, ``"mcap"``.
    records : int
        Frames, rows or messages read. [-]
    """

    path: str
    kind: str
    records: int = 0
    t_first_s: float | None = None
    t_last_s: float | None = None
    error_frames: int = 0
    remote_frames: int = 0
    duplicate_frames: int = 0
    undecodable_ids: dict[str, int] = field(default_factory=dict)
    decode_errors: dict[str, int] = field(default_factory=dict)
    unmapped_messages: dict[str, int] = field(default_factory=dict)
    unmapped_signals: list[str] = field(default_factory=list)
    ids_seen: dict[str, int] = field(default_factory=dict)
    damage: list[Damage] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def lines(self) -> list[str]:
        """Human-readable summary lines."""
        span = ""
        if self.t_first_s is not None and self.t_last_s is not None:
            span = f", {self.t_last_s - self.t_first_s:.6g} s"
        out = [f"{self.path}: {self.kind}, {self.records} records{span}"]
        if self.error_frames or self.remote_frames:
            out.append(
                f"  skipped {self.error_frames} error frame(s), "
                f"{self.remote_frames} remote frame(s)"
            )
        if self.duplicate_frames:
            out.append(
                f"  removed {self.duplicate_frames} duplicate frame(s) (same id, data, time)"
            )
        for title, counts in (
            ("undecodable ids (not in database)", self.undecodable_ids),
            ("decode errors", self.decode_errors),
            ("unmapped messages", self.unmapped_messages),
        ):
            if counts:
                top = sorted(counts.items(), key=lambda kv: -kv[1])
                shown = ", ".join(f"{k} x{v}" for k, v in top[:SHOW])
                more = f", ... ({len(top) - SHOW} more)" if len(top) > SHOW else ""
                out.append(f"  {title}: {sum(counts.values())} frames, {shown}{more}")
        if self.unmapped_signals:
            sigs = self.unmapped_signals
            more = f", ... ({len(sigs) - SHOW} more)" if len(sigs) > SHOW else ""
            out.append(f"  unmapped signals of mapped messages: {', '.join(sigs[:SHOW])}{more}")
        out.extend(f"  {d.text()}" for d in self.damage)
        out.extend(f"  note: {n}" for n in self.notes)
        return out


@dataclass
class ChannelReport:
    """One output channel.

    Parameters
    ----------
    channel : str
        Canonical channel.
    source : str
        Map entry label.
    """

    channel: str
    source: str
    samples: int = 0
    rate_hz: float | None = None
    nan: int = 0
    inf: int = 0
    duplicates_removed: int = 0
    conflicting_duplicates: int = 0
    non_monotonic: int = 0
    non_monotonic_action: str = ""
    gaps: list[tuple[float, float]] = field(default_factory=list)
    gap_count: int = 0
    dropped_frames: int = 0
    output_nan: int = 0
    implausible: int = 0
    implausible_min: float | None = None
    implausible_max: float | None = None
    bounds: tuple[float, float] | None = None

    def lines(self) -> list[str]:
        """Human-readable summary lines."""
        rate = f"{self.rate_hz:.6g} Hz" if self.rate_hz else "rate n/a"
        out = [f"{self.channel} <- {self.source}: {self.samples} samples, {rate}"]
        if self.nan or self.inf:
            out.append(f"  {self.nan} NaN and {self.inf} inf source value(s), kept as NaN")
        if self.duplicates_removed:
            out.append(
                f"  removed {self.duplicates_removed} duplicate sample(s) (same time, value)"
            )
        if self.conflicting_duplicates:
            out.append(
                f"  {self.conflicting_duplicates} sample(s) repeat a time with another value: "
                "kept the first"
            )
        if self.non_monotonic:
            out.append(f"  {self.non_monotonic} backward time step(s): {self.non_monotonic_action}")
        if self.dropped_frames:
            out.append(f"  about {self.dropped_frames} dropped frame(s) (missing periods)")
        if self.gap_count:
            shown = ", ".join(f"{a:.6g}..{b:.6g} s" for a, b in self.gaps[:SHOW])
            more = f", ... ({self.gap_count - SHOW} more)" if self.gap_count > SHOW else ""
            out.append(f"  {self.gap_count} gap(s) left NaN in the output: {shown}{more}")
        if self.output_nan:
            out.append(f"  {self.output_nan} output sample(s) NaN (no data there)")
        if self.implausible and self.bounds is not None:
            lo, hi = self.bounds
            seen_lo, seen_hi = self.implausible_min or 0.0, self.implausible_max or 0.0
            out.append(
                f"  {self.implausible} sample(s) outside the physical bounds {lo:.6g}..{hi:.6g} "
                f"(SI; seen {seen_lo:.6g}..{seen_hi:.6g}): check the "
                "database's byte order, scale and the map's unit/offset (gauge vs absolute)"
            )
        return out


@dataclass
class ReplayReport:
    """The whole replay: files, channels, the clock and notes."""

    files: list[FileReport] = field(default_factory=list)
    channels: list[ChannelReport] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    rate_hz: float | None = None
    rate_note: str = ""
    start_time_s: float | None = None
    time_jumps: list[tuple[float, float]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def lines(self) -> list[str]:
        """The report as text lines (what ``pumpfdi replay`` prints)."""
        out: list[str] = []
        for f in self.files:
            out.extend(f.lines())
        if self.rate_hz:
            out.append(f"output rate {self.rate_hz:.6g} Hz ({self.rate_note})")
        for c in self.channels:
            out.extend(c.lines())
        out.extend(f"missing optional field: {m}" for m in self.missing)
        out.extend(f"note: {n}" for n in self.notes)
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form (stored in ``Run.meta["replay"]``)."""
        return asdict(self)
