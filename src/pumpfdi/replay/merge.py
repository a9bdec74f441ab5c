"""Clean mapped series and resample them onto one clock, window by window.

This is the one merge of :mod:`pumpfdi.replay`: :mod:`pumpfdi.replay.stream` feeds each map
entry's samples to a :class:`ChannelState` in time windows (the in-memory :func:`read_log` uses
the same windows and collects them; a window of ``inf`` seconds is the whole log at once), and
every rule below is defined by the data, not by where a window boundary falls, so the result
does not depend on the window length:

- NaN and inf source values are counted and kept as NaN (inf becomes NaN); linear
  interpolation never bridges them;
- backward time steps within a file are counted and then sorted (stable,
  ``non_monotonic="sort"``) or rejected with an :class:`~pumpfdi.errors.InputError`
  (``"reject"``); the samples of several files are merged in time order;
- repeated time stamps with the same value are removed (counted); with another value the
  first is kept (counted as conflicting);
- angle channels (SI unit rad, e.g. ``shaft_angle_rad``) are unwrapped before resampling (each
  step taken modulo one turn into [-pi, pi), continued across windows) and wrapped into
  [0, 2 pi) after, so an angle logged in [0, 2 pi) is interpolated from 6.2 rad to 0.1 rad
  through 2 pi, not back through pi (numpy.unwrap; NaN samples are skipped, not propagated);
- the sample period is the median of the channel's first intervals: those ending within
  :data:`LEAD_S` of its first sample (at most :data:`PERIOD_INTERVALS` of them); intervals
  above :data:`DROP_PERIODS` periods count ``round(dt / period) - 1`` dropped frames, intervals
  above :data:`GAP_PERIODS` periods are gaps whose output samples are NaN (never interpolated
  across). A *sparse* channel (no interval ends within the lead-in, e.g. a message sent once)
  takes :data:`LEAD_S` as its period: intervals above ``GAP_PERIODS * LEAD_S`` are gaps, no
  dropped frames are estimated and its report has no rate. (A streamed replay must decide a
  channel's period before its far-away next sample arrives; this rule makes the decision from
  the lead-in alone, so memory and results do not depend on how far ahead that sample is.)

The output clock starts at the earliest sample of any channel (``Run.meta["start_time_s"]``
keeps that instant on the source clock) and ticks at ``rate_hz``. Without ``rate_hz`` the
clock is chosen from the lead-in (the channels whose first sample lies within :data:`LEAD_S` of
the earliest one, and their samples in that span): when those channels share their time stamps
there, the output follows the channels' own time stamps (their union, window by window);
otherwise it ticks at the fastest lead-in channel's median rate (4 significant digits). Samples
outside a channel's own span are NaN (never extrapolated). Linear interpolation (numpy.interp)
is what PlotJuggler/asammdf show between samples; resampling far below a channel's rate aliases
(no anti-alias filter: choose ``rate_hz`` accordingly).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Final, Literal

import numpy as np
import numpy.typing as npt

from pumpfdi.errors import InputError
from pumpfdi.replay.report import ChannelReport
from pumpfdi.run import channel_unit, is_channel

NonMonotonic = Literal["sort", "reject"]
Array = npt.NDArray[np.float64]

#: An interval longer than this many median periods is a gap (output NaN there). [-]
GAP_PERIODS: Final = 10.0
#: Intervals above this many median periods count dropped frames. [-]
DROP_PERIODS: Final = 1.5
#: Gaps listed in the report (all are counted and all are NaN in the output). [-]
MAX_GAPS_KEPT: Final = 100
#: Largest output table (samples per channel) before the clocks are presumed inconsistent. [-]
MAX_SAMPLES: Final = 50_000_000
#: Lead-in: the span after a channel's first sample whose intervals give its period, and after
#: the earliest sample whose channels choose the output clock. [s]
LEAD_S: Final = 10.0
#: At most this many leading intervals give a channel's median period. [-]
PERIOD_INTERVALS: Final = 10_000

_EMPTY: Final = np.empty(0)

#: Physical bounds of canonical channels (SI): values outside are counted per channel, so a
#: database with the wrong byte order, scale or unit does not pass silently. Pressures are
#: absolute (>= 0, vacuum) and below 1000 bar (an aerospace EHA's rating is 207-350 bar,
#: SAE AS5440); fluid temperature 200-450 K (hydraulic fluids' service range is about
#: -54..+135 degC, MIL-PRF-83282/5606); shaft speed below 50 000 rpm (EHA pumps run up to
#: ~20 000 rpm, 003 Fig. 6-7 use 8000-10366 rpm).
PLAUSIBLE: Final[dict[str, tuple[float, float]]] = {
    "p_a_pa": (0.0, 1e8),
    "p_b_pa": (0.0, 1e8),
    "p_acc_pa": (0.0, 1e8),
    "p_case_pa": (0.0, 1e8),
    "temp_fluid_k": (200.0, 450.0),
    "shaft_speed_rad_s": (-50_000 * 2 * np.pi / 60, 50_000 * 2 * np.pi / 60),
}
_CHAMBER: Final = (0.0, 1e8)


def plausible_range(channel: str) -> tuple[float, float] | None:
    """Physical bounds of a channel in SI (:data:`PLAUSIBLE`), ``None`` when unbounded.

    Examples
    --------
    >>> plausible_range("temp_fluid_k")
    (200.0, 450.0)
    """
    if channel in PLAUSIBLE:
        return PLAUSIBLE[channel]
    if channel.startswith("p_chamber_"):
        return _CHAMBER
    return None


class LateSample(Exception):
    """A sample arrived for a time the stream has already committed (disorder beyond the margin)."""


@dataclass
class Clean:
    """One channel after cleaning: sorted unique times and SI values."""

    t_s: Array
    values: Array
    period_s: float
    gaps: list[tuple[float, float]]


def _median_period(t: Array, lead_s: float) -> float | None:
    """The period rule of the module docstring on a channel's leading samples ``t``.

    Returns ``None`` for a sparse channel (no interval ends within the lead-in). [s]
    """
    dt = np.diff(t)
    lead = dt[t[1:] <= t[0] + lead_s][:PERIOD_INTERVALS]
    return float(np.median(lead)) if lead.size else None


@dataclass
class ChannelState:
    """One map entry's samples on their way from the sources to the output clock.

    :meth:`ingest` takes a source's samples as they are decoded (counts NaN/inf and backward
    steps), :meth:`commit` moves those up to the stream's horizon into time order (removing
    duplicates, counting drops and gaps), :meth:`resample` fills output instants and forgets
    the samples no later instant needs.

    Parameters
    ----------
    channel : str
        Canonical channel.
    label : str
        Map entry label for error lines.
    non_monotonic : {"sort", "reject"}
        Policy for backward time steps.
    lead_s : float
        Lead-in span of the period rule. [s]

    Examples
    --------
    >>> c = ChannelState("p_a_pa", "x")
    >>> c.ingest(0, np.array([0.0, 2.0, 1.0, 1.0]), np.array([1.0, 3.0, 2.0, 2.0]))
    >>> c.commit(float("inf"), final=True)
    >>> c.t.tolist(), c.report.non_monotonic, c.report.duplicates_removed, c.period_s
    ([0.0, 1.0, 2.0], 1, 1, 1.0)
    """

    channel: str
    label: str
    non_monotonic: NonMonotonic = "sort"
    lead_s: float = LEAD_S
    report: ChannelReport = field(init=False)
    pending: dict[int, list[tuple[Array, Array]]] = field(default_factory=dict)
    t: Array = field(default_factory=lambda: _EMPTY)
    v: Array = field(default_factory=lambda: _EMPTY)
    first_s: float | None = None
    period_s: float | None = None  # None: not fixed yet
    sparse: bool = False  # no interval within the lead-in: period_s is the lead-in span
    sources: set[int] = field(default_factory=set)
    _last_in: dict[int, float] = field(default_factory=dict)
    _stat_from: float | None = None  # last sample whose interval statistics are counted
    held_pending: int = 0
    angle: bool = False  # unwrap before resampling, wrap after (module docstring)
    _turns: float = math.nan  # last unwrapped angle committed [rad]

    def __post_init__(self) -> None:
        self.report = ChannelReport(self.channel, "")
        self.bounds = plausible_range(self.channel)
        self.angle = is_channel(self.channel) and channel_unit(self.channel) == "rad"

    @property
    def held(self) -> int:
        """Samples held (pending and retained). [-]"""
        return self.held_pending + int(self.t.size)

    def ingest(self, source: int, t_s: Array, values_si: Array) -> None:
        """Take samples of one source in its file order.

        Parameters
        ----------
        source : int
            Source index (files merge in this order on equal time stamps). [-]
        t_s : ndarray
            Time stamps on the common clock. [s]
        values_si : ndarray
            Values in SI. [-]

        Raises
        ------
        InputError
            Non-finite time stamps, or backward steps with ``non_monotonic="reject"``.
        """
        if not t_s.size:
            return
        t = np.asarray(t_s, dtype=np.float64)
        v = np.asarray(values_si, dtype=np.float64)
        bad_t = ~np.isfinite(t)
        if bad_t.any():
            raise InputError(f"{self.label}: {int(bad_t.sum())} time stamp(s) are NaN or inf")
        rep = self.report
        if self.bounds is not None:
            lo, hi = self.bounds
            with np.errstate(invalid="ignore"):
                out = (v < lo) | (v > hi)
            k = int(out.sum())
            if k:
                rep.implausible += k
                lo_v, hi_v = float(np.min(v[out])), float(np.max(v[out]))
                rep.implausible_min = (
                    lo_v if rep.implausible_min is None else min(rep.implausible_min, lo_v)
                )
                rep.implausible_max = (
                    hi_v if rep.implausible_max is None else max(rep.implausible_max, hi_v)
                )
                rep.bounds = (lo, hi)
        rep.nan += int(np.isnan(v).sum())
        inf = np.isinf(v)
        n_inf = int(inf.sum())
        if n_inf:
            rep.inf += n_inf
            v = np.where(inf, np.nan, v)  # a new array: the caller's values stay untouched
        prev = self._last_in.get(source)
        back = int((np.diff(t) < 0).sum()) + int(prev is not None and t[0] < prev)
        self._last_in[source] = float(t[-1])
        if back:
            if self.non_monotonic == "reject":
                raise InputError(
                    f"{self.label}: {rep.non_monotonic + back} backward time step(s) "
                    "(non_monotonic='reject'; use 'sort' to reorder them)"
                )
            rep.non_monotonic += back
            rep.non_monotonic_action = "sorted (stable) into time order"
        self.pending.setdefault(source, []).append((t, v))
        self.held_pending += int(t.size)
        self.sources.add(source)

    def commit(self, horizon_s: float, final: bool = False) -> None:
        """Move pending samples with ``t <= horizon_s`` into time order.

        Parameters
        ----------
        horizon_s : float
            No sample at or before this instant can still arrive. [s]
        final : bool
            All sources are exhausted (fixes the period with whatever data there is).

        Raises
        ------
        LateSample
            Never here; the stream raises it when a sample precedes a committed horizon.
        """
        parts_t: list[Array] = []
        parts_v: list[Array] = []
        for src in sorted(self.pending):
            keep: list[tuple[Array, Array]] = []
            for t, v in self.pending[src]:
                now = t <= horizon_s
                if now.all():
                    parts_t.append(t)
                    parts_v.append(v)
                elif now.any():
                    parts_t.append(t[now])
                    parts_v.append(v[now])
                    keep.append((t[~now], v[~now]))
                else:
                    keep.append((t, v))
            self.pending[src] = keep
        if parts_t:
            t = np.concatenate(parts_t) if len(parts_t) > 1 else parts_t[0]
            v = np.concatenate(parts_v) if len(parts_v) > 1 else parts_v[0]
            self.held_pending -= int(t.size)
            if t.size > 1 and (np.diff(t) < 0).any():
                order = np.argsort(t, kind="stable")
                t, v = t[order], v[order]
            t, v = self._dedupe(t, v)
            if self.angle:
                v = self._unwrap(v)
            if self.first_s is None:
                self.first_s = float(t[0])
            self.report.samples += int(t.size)
            self.t = np.concatenate((self.t, t)) if self.t.size else t
            self.v = np.concatenate((self.v, v)) if self.v.size else v
        self._fix_period(horizon_s, final)
        self._count_intervals()

    def _unwrap(self, v: Array) -> Array:
        ok = np.flatnonzero(np.isfinite(v))
        if not ok.size:
            return v
        out = v.copy()
        seq = v[ok]
        if math.isfinite(self._turns):
            seq = np.unwrap(np.concatenate(([self._turns], seq)))[1:]
        else:
            seq = np.unwrap(seq)
        out[ok] = seq
        self._turns = float(seq[-1])
        return out

    def _dedupe(self, t: Array, v: Array) -> tuple[Array, Array]:
        if t.size < 2:
            return t, v
        same = np.diff(t) == 0
        if not same.any():
            return t, v
        prev, nxt = v[:-1], v[1:]
        equal = same & ((prev == nxt) | (np.isnan(prev) & np.isnan(nxt)))
        self.report.duplicates_removed += int(equal.sum())
        self.report.conflicting_duplicates += int((same & ~equal).sum())
        keep = np.concatenate(([True], ~same))
        return t[keep], v[keep]

    def _fix_period(self, horizon_s: float, final: bool) -> None:
        if self.period_s is not None or self.first_s is None:
            return
        t = self.t  # nothing is forgotten before the period is fixed
        dt_n = t.size - 1
        lead_end = self.first_s + self.lead_s
        enough = dt_n >= PERIOD_INTERVALS and t[PERIOD_INTERVALS] <= lead_end
        if enough or final or horizon_s >= lead_end:
            period = _median_period(t, self.lead_s)
            if period is None:  # sparse: gaps above GAP_PERIODS lead-ins, no drop estimate
                self.sparse = True
                self.period_s = self.lead_s
            else:
                self.period_s = period
                self.report.rate_hz = 1.0 / period

    def _count_intervals(self) -> None:
        period = self.period_s
        if period is None or not self.t.size:
            return
        if self._stat_from is None:
            t = self.t
        else:
            j = int(np.searchsorted(self.t, self._stat_from, side="left"))
            t = self.t[j:]
        self._stat_from = float(self.t[-1])
        if t.size < 2 or not (np.isfinite(period) and period > 0):
            return
        dt = np.diff(t)
        if not self.sparse:
            long = dt > DROP_PERIODS * period
            self.report.dropped_frames += int(np.sum(np.rint(dt[long] / period) - 1.0))
        rep = self.report
        for k in np.flatnonzero(dt > GAP_PERIODS * period):
            if len(rep.gaps) < MAX_GAPS_KEPT:
                rep.gaps.append((float(t[k]), float(t[k + 1])))
            rep.gap_count += 1

    def resolved_until(self, horizon_s: float) -> float:
        """Output instants before this one can be filled now. [s]

        Parameters
        ----------
        horizon_s : float
            The stream's committed horizon (``inf`` once every source is exhausted). [s]
        """
        if horizon_s == np.inf:
            return np.inf
        if self.first_s is None:
            return horizon_s  # nothing up to the horizon: NaN there
        if self.period_s is None:
            return self.first_s
        last = float(self.t[-1])
        if np.isfinite(self.period_s) and horizon_s - last >= GAP_PERIODS * self.period_s:
            return horizon_s  # any later sample opens a gap: NaN after the last one
        return last

    def resample(self, grid: Array) -> Array:
        """Fill output instants (all before :meth:`resolved_until`) and forget older samples.

        Parameters
        ----------
        grid : ndarray
            Output instants on the source clock, increasing. [s]

        Returns
        -------
        ndarray
            Values on ``grid``. [-]
        """
        period = self.period_s if self.period_s is not None else float("nan")
        gaps: list[tuple[float, float]] = []
        if self.t.size > 1 and np.isfinite(period) and period > 0:
            dt = np.diff(self.t)
            gaps = [
                (float(self.t[j]), float(self.t[j + 1]))
                for j in np.flatnonzero(dt > GAP_PERIODS * period)
            ]
        out = resample(Clean(self.t, self.v, period, gaps), grid)
        if self.angle:
            out = np.mod(out, 2.0 * np.pi)
        self.report.output_nan += int(np.isnan(out).sum())
        if grid.size and self.period_s is not None and self.t.size > 1:
            j = int(np.searchsorted(self.t, grid[-1], side="right")) - 1
            if j > 0:
                self.t, self.v = self.t[j:].copy(), self.v[j:].copy()
        return out

    def stamps(self, t0_s: float, t1_s: float) -> Array:
        """Own time stamps in ``[t0_s, t1_s)`` (for the shared-stamps clock). [s]"""
        i0, i1 = np.searchsorted(self.t, [t0_s, t1_s], side="left")
        return self.t[i0:i1]


def check_size(n: int, span_s: float, rate_hz: float) -> None:
    """Raise :class:`InputError` when the output would exceed :data:`MAX_SAMPLES`.

    Parameters
    ----------
    n : int
        Output samples per channel. [-]
    span_s : float
        Output span. [s]
    rate_hz : float
        Output rate. [Hz]
    """
    if n > MAX_SAMPLES:
        raise InputError(
            f"replay: output would hold {n} samples per channel "
            f"({span_s:.6g} s at {rate_hz:.6g} Hz); "
            "if the sources' clocks differ use --align start or --offset-s, else a lower --rate-hz"
        )


def resample(clean: Clean, grid: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Linear interpolation onto ``grid``; NaN outside the span and inside gaps.

    Parameters
    ----------
    clean : Clean
        Cleaned channel.
    grid : ndarray
        Output time stamps. [s]

    Returns
    -------
    ndarray
        Values on the grid. [-]

    Examples
    --------
    >>> c = Clean(np.array([0.0, 1.0]), np.array([0.0, 10.0]), 1.0, [])
    >>> resample(c, np.array([-1.0, 0.25, 1.0, 2.0])).tolist()
    [nan, 2.5, 10.0, nan]
    """
    if clean.t_s.size == 0:
        return np.full(grid.size, np.nan)
    if clean.t_s.size == 1:
        out = np.full(grid.size, np.nan)
        out[grid == clean.t_s[0]] = clean.values[0]
        return out
    out = np.interp(grid, clean.t_s, clean.values, left=np.nan, right=np.nan)
    if clean.gaps:
        a, b = np.asarray(clean.gaps, dtype=np.float64).T
        i0 = np.searchsorted(grid, a, side="right")  # first grid point after the gap opens
        i1 = np.searchsorted(grid, b, side="left")  # first grid point at/after it closes
        marks = np.zeros(grid.size + 1, dtype=np.int64)
        np.add.at(marks, i0, 1)
        np.add.at(marks, i1, -1)
        out[np.cumsum(marks[:-1]) > 0] = np.nan
    return out
