"""Windows of a live sample stream: by time, or by detected test phases (a pre-flight check).

:class:`Windower` takes per-channel batches of ``(time, SI value)`` samples in arrival order
and returns the windows they close. Two ways to cut windows (:class:`WindowSpec`):

``profile`` (:meth:`WindowSpec.from_profile`)
    A test phase detected on ``shaft_speed_rad_s``: the test profile the library was built on
    (``manifest["profile"]``, e.g. the 0.5 s pre-flight check of 003 sec. 1.2) starts from
    rest; a start is a sample with ``|speed| >= start_speed`` after at least ``min_rest_s``
    at ``|speed| <= rest_speed`` (or since the stream began at rest). The window then spans
    the profile: from ``start - lead_s`` (``lead_s`` is how long the profile's own speed
    takes to reach ``start_speed``, so window time 0 is the profile's time 0) for
    ``duration_s``. Samples of the last ``pre_roll_s`` are kept while waiting, so the window
    has its first milliseconds (the charge pressure is measured there:
    :func:`pumpfdi.diagnosis.features.charge_pressure_pa`).
``time`` (:meth:`WindowSpec.fixed`)
    Consecutive windows of ``duration_s`` from the first sample.

A window closes when a sample ``margin_s`` past its end has arrived (the later channels'
samples are in by then), or on :meth:`Windower.flush` (end of input) when it is at least
``COMPLETE`` covered. Memory is bounded: each channel keeps at most
``duration_s * max_rate_hz`` samples per window (more are counted as ``overflow`` and the
window is marked truncated), and while waiting only the pre-roll.

Time stamps: a sample not later than its channel's previous one is dropped (``backward`` or
``duplicate`` count); a step back of more than ``reset_s`` is a clock reset (a replayed log
started again, a node rebooted): the open window is abandoned (``abandoned`` count) and the
stream starts afresh from that sample.

:func:`window_run` turns a closed window into a :class:`~pumpfdi.run.Run` on a uniform clock,
through the replay layer's resampling rule (:func:`pumpfdi.replay.merge.resample`: linear,
NaN outside a channel's span and across gaps longer than ``GAP_PERIODS`` periods).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from pumpfdi.errors import ConfigError
from pumpfdi.run import Run, channel_unit

Array = npt.NDArray[np.float64]

SPEED: Final = "shaft_speed_rad_s"
#: A window at the end of input is diagnosed when its samples cover this share of it. [-]
COMPLETE: Final = 0.98
#: Start threshold as a share of the profile's top speed. Assumed 5 %: far above a speed
#: sensor's noise at rest, and reached within about 1 ms of a pre-flight ramp's start. [-]
START_SHARE: Final = 0.05
#: Rest threshold as a share of the profile's top speed (assumed 2 %, below the start). [-]
REST_SHARE: Final = 0.02
#: Counter names of the windower.
COUNTERS: Final = (
    "samples",
    "backward",
    "duplicate",
    "overflow",
    "abandoned",
    "resets",
    "incomplete",
)


@dataclass(frozen=True)
class WindowSpec:
    """How windows are cut (module docstring).

    Attributes
    ----------
    mode : {"profile", "time"}
        Detected test phase, or fixed length.
    duration_s : float
        Window length. [s]
    lead_s : float
        Profile time until ``|speed|`` reaches ``start_speed_rad_s``. [s]
    start_speed_rad_s : float
        Test-running speed threshold. [rad/s]
    rest_speed_rad_s : float
        At-rest speed threshold. [rad/s]
    min_rest_s : float
        Rest needed before a start counts. [s]
    pre_roll_s : float
        Samples kept before a start. [s]
    margin_s : float
        A window closes once a sample this far past its end arrived. [s]
    max_rate_hz : float
        Samples per second per channel kept at most (memory bound). [Hz]
    reset_s : float
        A step back in time longer than this is a clock reset. [s]
    profile_id : str
        Profile the windows follow (``""`` for time windows).
    """

    mode: str
    duration_s: float
    lead_s: float = 0.0
    start_speed_rad_s: float = math.inf
    rest_speed_rad_s: float = 0.0
    min_rest_s: float = 0.05
    pre_roll_s: float = 0.0
    margin_s: float = 0.01
    max_rate_hz: float = 1e5
    reset_s: float = 1.0
    profile_id: str = ""

    def __post_init__(self) -> None:
        if self.mode not in ("profile", "time"):
            raise ConfigError(f"--windows: {self.mode!r} is not 'profile' or 'time'")
        for name in ("duration_s", "max_rate_hz", "reset_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"window {name}: {v!r} must be a positive number")
        for name in ("lead_s", "min_rest_s", "pre_roll_s", "margin_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ConfigError(f"window {name}: {v!r} must be >= 0")
        if self.duration_s * self.max_rate_hz > 5e7:
            raise ConfigError(
                f"window: {self.duration_s} s at up to {self.max_rate_hz} Hz is more than 5e7 "
                "samples per channel (use shorter windows)"
            )

    @classmethod
    def fixed(cls, window_s: float, **kw: Any) -> WindowSpec:
        """Consecutive windows of ``window_s`` seconds.

        Examples
        --------
        >>> WindowSpec.fixed(2.0).duration_s
        2.0
        """
        return cls("time", float(window_s), **kw)

    @classmethod
    def from_profile(cls, profile: Mapping[str, Any], **kw: Any) -> WindowSpec:
        """Windows that follow a test profile (a library manifest's ``profile``).

        Parameters
        ----------
        profile : mapping
            ``duration_s`` and ``knots`` (``time_s``, ``speed_rad_s``) of a speed-driven
            profile.
        **kw
            Overrides of the other fields.

        Raises
        ------
        ConfigError
            Not a speed profile starting from rest.

        Examples
        --------
        >>> p = {"id": "x", "duration_s": 0.5, "knots": {"time_s": [0.0, 0.02, 0.5],
        ...      "speed_rad_s": [0.0, 400.0, 400.0]}}
        >>> w = WindowSpec.from_profile(p)
        >>> w.start_speed_rad_s, round(w.lead_s, 6)  # 5 % of 400 rad/s, reached at 1 ms
        (20.0, 0.001)
        """
        knots = profile.get("knots") or {}
        t = np.asarray(knots.get("time_s") or [], dtype=np.float64)
        w = np.abs(np.asarray(knots.get("speed_rad_s") or [], dtype=np.float64))
        pid = str(profile.get("id", ""))
        if t.size < 2 or w.size != t.size or not np.all(np.diff(t) >= 0):
            raise ConfigError(
                f"profile {pid!r}: no speed knots to detect its start (use --windows time)"
            )
        top = float(w.max())
        if not top > 0 or w[0] > REST_SHARE * top:
            raise ConfigError(
                f"profile {pid!r}: does not start from rest, its start cannot be detected "
                "(use --windows time)"
            )
        start = START_SHARE * top
        j = int(np.argmax(w >= start))
        lead = float(np.interp(start, [w[j - 1], w[j]], [t[j - 1], t[j]])) if j else float(t[0])
        duration = float(profile.get("duration_s") or t[-1])
        args: dict[str, Any] = {
            "lead_s": lead,
            "start_speed_rad_s": start,
            "rest_speed_rad_s": REST_SHARE * top,
            "pre_roll_s": lead + 0.02,
            "profile_id": pid,
        }
        args.update(kw)
        return cls("profile", duration, **args)


@dataclass
class Window:
    """A closed window: per-channel samples between ``t_start_s`` and ``t_end_s``."""

    t_start_s: float
    t_end_s: float
    channels: dict[str, tuple[Array, Array]]
    closed_s: float = field(default_factory=time.time)
    notes: list[str] = field(default_factory=list)
    mode: str = "profile"

    @property
    def samples(self) -> int:
        """Samples in the window (all channels). [-]"""
        return sum(int(t.size) for t, _ in self.channels.values())


class _Chan:
    """One channel's kept samples (chunks) and last time stamp."""

    __slots__ = ("chunks", "last", "n")

    def __init__(self) -> None:
        self.chunks: list[tuple[Array, Array]] = []
        self.last = -math.inf
        self.n = 0

    def append(self, t: Array, v: Array) -> None:
        self.chunks.append((t, v))
        self.n += int(t.size)

    def trim_before(self, t0: float) -> None:
        keep = []
        n = 0
        for t, v in self.chunks:
            if t.size and t[-1] < t0:
                continue
            if t.size and t[0] < t0:
                k = int(np.searchsorted(t, t0, side="left"))
                t, v = t[k:], v[k:]
            keep.append((t, v))
            n += int(t.size)
        self.chunks, self.n = keep, n

    def take(self, t0: float, t1: float, keep_from: float) -> tuple[Array, Array]:
        """Samples in ``[t0, t1]``; those at or after ``keep_from`` stay."""
        if not self.chunks:
            return np.empty(0), np.empty(0)
        t = np.concatenate([c[0] for c in self.chunks])
        v = np.concatenate([c[1] for c in self.chunks])
        i0 = int(np.searchsorted(t, t0, side="left"))
        i1 = int(np.searchsorted(t, t1, side="right"))
        k = int(np.searchsorted(t, keep_from, side="left"))
        rest_t, rest_v = t[k:], v[k:]
        self.chunks = [(rest_t, rest_v)] if rest_t.size else []
        self.n = int(rest_t.size)
        return t[i0:i1], v[i0:i1]


class Windower:
    """Cut per-channel sample batches into windows (module docstring; not thread-safe: the
    :class:`~pumpfdi.service.monitor.Monitor` calls it under its input lock).

    Parameters
    ----------
    spec : WindowSpec
        How to cut.
    """

    def __init__(self, spec: WindowSpec) -> None:
        self.spec = spec
        self.counts: dict[str, int] = dict.fromkeys(COUNTERS, 0)
        self._reset()

    def _reset(self) -> None:
        self._chan: dict[str, _Chan] = {}
        self._t_max = -math.inf
        self._window: tuple[float, float] | None = None
        self._rest_since: float | None = None
        self._fresh = True  # no speed sample yet: a stream that begins at rest counts as rested
        self._armed = False
        self._prev_speed = (-math.inf, math.inf)
        self._next_start: float | None = None
        self._truncated: set[str] = set()

    @property
    def open_window(self) -> tuple[float, float] | None:
        """``(t_start_s, t_end_s)`` of the window being filled, if any. [s]"""
        return self._window

    @property
    def held(self) -> int:
        """Samples held (window and pre-roll). [-]"""
        return sum(c.n for c in self._chan.values())

    @property
    def last_time_s(self) -> float:
        """Latest time stamp seen (``-inf`` before any). [s]"""
        return self._t_max

    # ---------------------------------------------------------------- input
    def add(self, batch: Mapping[str, tuple[Array, Array]]) -> list[Window]:
        """Take new samples; return the windows they close.

        Parameters
        ----------
        batch : mapping
            Channel -> ``(t_s, values)`` in arrival order (SI, NaN allowed).

        Returns
        -------
        list of Window
            Closed windows, oldest first.
        """
        clean = self._clean(batch)
        if not clean:
            return []
        for ch, (t, _) in clean.items():
            self._chan.setdefault(ch, _Chan())
            self._t_max = max(self._t_max, float(t[-1]))
        closed: list[Window] = []
        if self.spec.mode == "time":
            self._add_time(clean, closed)
        else:
            self._add_profile(clean, closed)
        if self._window is None:
            self._trim()
        return closed

    def _clean(self, batch: Mapping[str, tuple[Array, Array]]) -> dict[str, tuple[Array, Array]]:
        """Drop non-increasing stamps; a long step back resets the stream."""
        reset_at: dict[str, int] = {}
        for ch, (t, _) in batch.items():
            t = np.asarray(t, dtype=np.float64)
            if not t.size:
                continue
            c = self._chan.get(ch)
            prev = np.maximum.accumulate(np.concatenate(([c.last if c else -math.inf], t)))[:-1]
            back = np.flatnonzero(t < prev - self.spec.reset_s)
            if back.size:
                reset_at[ch] = int(back[0])
        if reset_at:
            if self._window is not None:
                self.counts["abandoned"] += 1
            self.counts["resets"] += 1
            self._reset()
        out: dict[str, tuple[Array, Array]] = {}
        for ch, (t, v) in batch.items():
            t = np.asarray(t, dtype=np.float64)
            v = np.asarray(v, dtype=np.float64)
            if reset_at:
                if ch not in reset_at:
                    self.counts["backward"] += int(t.size)  # old clock's samples: dropped
                    continue
                t, v = t[reset_at[ch] :], v[reset_at[ch] :]
            if not t.size:
                continue
            finite = np.isfinite(t)
            c = self._chan.get(ch)
            last = c.last if c is not None else -math.inf
            prev = np.maximum.accumulate(np.concatenate(([last], np.where(finite, t, -np.inf))))
            ok = finite & (t > prev[:-1])
            dup = finite & (t == prev[:-1])
            self.counts["duplicate"] += int(dup.sum())
            self.counts["backward"] += int((~ok & ~dup).sum())
            if not ok.all():
                t, v = t[ok], v[ok]
            if t.size:
                out[ch] = (t, v)
                self._chan.setdefault(ch, _Chan()).last = float(t[-1])
                self.counts["samples"] += int(t.size)
        return out

    def _store(self, clean: Mapping[str, tuple[Array, Array]], t_from: float | None = None) -> None:
        cap = int(self.spec.duration_s * self.spec.max_rate_hz) + 16
        for ch, (t, v) in clean.items():
            if t_from is not None:
                k = int(np.searchsorted(t, t_from, side="left"))
                t, v = t[k:], v[k:]
            if not t.size:
                continue
            c = self._chan[ch]
            room = cap - c.n
            if self._window is not None and t.size > room:
                self.counts["overflow"] += int(t.size - max(room, 0))
                self._truncated.add(ch)
                t, v = t[: max(room, 0)], v[: max(room, 0)]
            if t.size:
                c.append(t, v)

    def _trim(self) -> None:
        keep_from = self._t_max - max(self.spec.pre_roll_s, 0.0)
        if self.spec.mode == "time" and self._next_start is not None:
            keep_from = min(keep_from, self._next_start)
        for c in self._chan.values():
            c.trim_before(keep_from)

    def _close(self, closed: list[Window]) -> None:
        assert self._window is not None
        t0, t1 = self._window
        m = self.spec.margin_s  # the window's samples reach m beyond its ends (window_run)
        chans = {}
        for ch, c in self._chan.items():
            t, v = c.take(t0 - m, t1 + m, t1 - m)
            if t.size:
                chans[ch] = (t, v)
        notes = [
            f"{ch}: more than {self.spec.max_rate_hz:g} samples/s, window truncated"
            for ch in sorted(self._truncated)
        ]
        closed.append(Window(t0, t1, chans, notes=notes, mode=self.spec.mode))
        self._window = None
        self._truncated = set()

    # ---------------------------------------------------------------- time windows
    def _add_time(self, clean: Mapping[str, tuple[Array, Array]], closed: list[Window]) -> None:
        d = self.spec.duration_s
        if self._window is None:
            first = min(float(t[0]) for t, _ in clean.values())
            start = self._next_start if self._next_start is not None else first
            self._window = (start, start + d)
        self._store(clean)
        while self._window is not None and self._t_max >= self._window[1] + self.spec.margin_s:
            end = self._window[1]
            self._close(closed)
            self._next_start = end
            self._window = (end, end + d)

    # ---------------------------------------------------------------- profile windows
    def _add_profile(self, clean: Mapping[str, tuple[Array, Array]], closed: list[Window]) -> None:
        spec = self.spec
        if self._window is None:
            start = self._detect(*clean[SPEED]) if SPEED in clean else None
            if start is None:
                self._store(clean)
                return
            self._open(start)
        assert self._window is not None
        self._store(clean, self._window[0] - spec.margin_s)
        while self._window is not None and self._t_max >= self._window[1] + spec.margin_s:
            end = self._window[1]
            self._close(closed)
            self._rest_since = self._rest_at_end(closed[-1])
            self._armed = False
            if SPEED not in clean:
                break
            t, w = clean[SPEED]
            later = t > end
            start = self._detect(t[later], w[later]) if later.any() else None
            if start is not None:
                self._open(start)  # samples after ``end`` are already stored

    def _rest_at_end(self, window: Window) -> float | None:
        """Since when the speed has been at rest at the end of a closed window."""
        if SPEED not in window.channels:
            return None
        t, w = window.channels[SPEED]
        ok = np.isfinite(w)
        t, a = t[ok], np.abs(w[ok])
        if not a.size or a[-1] > self.spec.rest_speed_rad_s:
            return None
        moving = np.flatnonzero(a > self.spec.rest_speed_rad_s)
        return float(t[int(moving[-1]) + 1]) if moving.size else float(t[0])

    def _open(self, start: float) -> None:
        t0 = start - self.spec.lead_s
        self._window = (t0, t0 + self.spec.duration_s)
        for c in self._chan.values():
            c.trim_before(t0 - self.spec.margin_s)

    def _detect(self, t: Array, w: Array, allow_start: bool = True) -> float | None:
        """Run the rest/start state machine over speed samples; a valid start's time, if any.

        States: at rest since ``_rest_since``; *armed* (left a long enough rest, waiting for
        ``start_speed``); neither (moving: waiting for a rest).
        """
        ok = np.isfinite(w)
        if not ok.any():
            return None
        t, a = t[ok], np.abs(w[ok])
        try:
            return self._scan(t, a, allow_start)
        finally:
            self._prev_speed = (float(t[-1]), float(a[-1]))

    def _scan(self, t: Array, a: Array, allow_start: bool) -> float | None:
        spec = self.spec
        if self._fresh:
            self._fresh = False
            if a[0] <= spec.rest_speed_rad_s:
                self._rest_since = float(t[0]) - spec.min_rest_s  # began at rest: rested
        i, n = 0, a.size
        while i < n:
            if self._armed:
                hi = np.flatnonzero(a[i:] >= spec.start_speed_rad_s)
                lo = np.flatnonzero(a[i:] <= spec.rest_speed_rad_s)
                if hi.size and (not lo.size or hi[0] < lo[0]):
                    self._armed = False
                    return self._crossing(t, a, i + int(hi[0]))
                if not lo.size:
                    return None
                self._armed = False
                i += int(lo[0])
                self._rest_since = float(t[i])
            if self._rest_since is None:
                lo = np.flatnonzero(a[i:] <= spec.rest_speed_rad_s)
                if not lo.size:
                    return None
                i += int(lo[0])
                self._rest_since = float(t[i])
            moving = np.flatnonzero(a[i:] > spec.rest_speed_rad_s)
            if not moving.size:
                return None
            j = i + int(moving[0])
            rested = float(t[j]) - self._rest_since >= spec.min_rest_s - 1e-12
            self._rest_since = None
            self._armed = rested and allow_start
            i = j
        return None

    def _crossing(self, t: Array, a: Array, j: int) -> float:
        """When ``|speed|`` crossed ``start_speed``: interpolated between samples ``j - 1`` and
        ``j`` (the previous batch's last sample for ``j = 0``). [s]"""
        if j > 0:
            t_prev, a_prev = float(t[j - 1]), float(a[j - 1])
        else:
            t_prev, a_prev = self._prev_speed
        tj, aj = float(t[j]), float(a[j])
        level = self.spec.start_speed_rad_s
        if math.isfinite(t_prev) and a_prev < level <= aj and aj > a_prev:
            return t_prev + (level - a_prev) / (aj - a_prev) * (tj - t_prev)
        return tj

    # ---------------------------------------------------------------- end of input
    def flush(self) -> list[Window]:
        """Close the open window at the end of input (when it is :data:`COMPLETE`).

        What follows is a new recording (the next file of a folder): like a fresh stream, it
        counts as rested when it begins at rest.

        Returns
        -------
        list of Window
            The window, or nothing (an incomplete window is counted and dropped).
        """
        if self._window is None:
            return []
        t0, t1 = self._window
        covered = (min(self._t_max, t1) - t0) / (t1 - t0)
        closed: list[Window] = []
        if covered >= COMPLETE:
            self._close(closed)
        else:
            self.counts["incomplete"] += 1
            self._window = None
        self._rest_since = None
        self._armed = False
        self._fresh = True  # the next input is a new recording: beginning at rest counts
        self._trim()
        return closed


def window_run(
    window: Window, rate_hz: float, meta: Mapping[str, Any] | None = None
) -> tuple[Run, list[str]]:
    """A closed window as a Run on a uniform clock starting at 0.

    Parameters
    ----------
    window : Window
        The window.
    rate_hz : float
        Output sample rate (the library's, so the Run is measured as its rows were). [Hz]
    meta : mapping or None
        Extra metadata.

    Returns
    -------
    tuple
        The Run and notes (channels left out and why).

    Notes
    -----
    The clock starts at the first sample of the fastest channel at or after the window's
    start, so a source sampled at ``rate_hz`` (a simulated run played as frames) is taken at
    its own instants, without interpolation. Angles (``rad`` channels) are unwrapped before
    interpolating (a wrapped CAN angle would otherwise interpolate across the wrap).
    """
    from pumpfdi.replay.merge import GAP_PERIODS, Clean, resample

    notes: list[str] = []
    chans = {ch: tv for ch, tv in window.channels.items() if tv[0].size >= 2}
    for ch in sorted(set(window.channels) - set(chans)):
        notes.append(f"{ch}: fewer than 2 samples in the window, left out")
    if not chans:
        return Run(pd_frame({"time_s": np.empty(0)}), dict(meta or {})), notes
    fastest = max(chans, key=lambda c: chans[c][0].size)
    tf = chans[fastest][0]
    k = int(np.searchsorted(tf, window.t_start_s - 0.5 / rate_hz, side="left"))
    t0 = float(tf[min(k, tf.size - 1)])
    n = round((window.t_end_s - window.t_start_s) * rate_hz) + 1
    grid = t0 + np.arange(max(n, 1)) / rate_hz
    cols: dict[str, Array] = {"time_s": grid - t0}
    for ch in sorted(chans):
        t, v = chans[ch]
        if channel_unit(ch) == "rad":
            ok = np.isfinite(v)
            v = v.copy()
            v[ok] = np.unwrap(v[ok])
        period = float(np.median(np.diff(t)))
        gaps: list[tuple[float, float]] = []
        if period > 0:
            dt = np.diff(t)
            gaps = [
                (float(t[j]), float(t[j + 1])) for j in np.flatnonzero(dt > GAP_PERIODS * period)
            ]
        j0 = int(np.searchsorted(t, grid[0] - 1e-6 / rate_hz, side="left"))
        same = t[j0 : j0 + grid.size]
        if same.size == grid.size and np.all(np.abs(same - grid) <= 1e-6 / rate_hz):
            out = v[j0 : j0 + grid.size].copy()  # sampled on the grid: taken as is
        else:
            out = resample(Clean(t, v, period, gaps), grid)
        nan_share = float(np.isnan(out).mean())
        if nan_share > 0.5:
            notes.append(f"{ch}: {nan_share:.0%} of the window has no value, left out")
            continue
        cols[ch] = out
    m = {
        "source": "service",
        "start_time_s": t0,
        "window_t_start_s": window.t_start_s,
        "window_t_end_s": window.t_end_s,
        "sample_rate_hz": rate_hz,
    }
    m.update(meta or {})
    return Run(pd_frame(cols), m), notes


def pd_frame(cols: Mapping[str, Array]) -> Any:
    """A DataFrame of columns (``time_s`` first)."""
    import pandas as pd

    return pd.DataFrame(dict(cols))
