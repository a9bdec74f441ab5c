"""Steady segments and transients in a Run (a long test log holds many operating points).

Generic detection on canonical channels, for simulated and replayed Runs alike:

* :func:`block_means` -- channel means over fixed time blocks (noise and ripple averaged);
* :func:`steady_segments` -- stretches where the block means of every listed channel stay
  within a band (``max - min <= tolerance``), grown greedily from the earliest start that
  reaches farthest (of the next ``settle_s`` worth of blocks), their first ``settle_s``
  dropped (the settling after a change of operating point);
* :func:`unloadings` -- the speed falling from motion to standstill and staying still (the
  unloading of ``003_d91e7a90c08e2f43.txt`` sec. 3.1, Fig. 6);
* :func:`reversals` -- the speed crossing zero slowly, both sides reaching a minimum speed
  inside a window where it stays below a maximum (``003`` sec. 2.3: friction around null
  velocity).

Every function returns time intervals; nothing is fitted here.

Examples
--------
>>> import numpy as np, pandas as pd
>>> from pumpfdi.run import Run
>>> t = np.arange(0.0, 1.0, 1e-3)
>>> w = np.where(t < 0.5, 100.0, 300.0)
>>> run = Run(pd.DataFrame({"time_s": t, "shaft_speed_rad_s": w}))
>>> segs = steady_segments(run, {"shaft_speed_rad_s": 1.0}, block_s=0.01,
...                        min_duration_s=0.1, settle_s=0.02)
>>> [(round(s.t0_s, 2), round(s.t1_s, 2)) for s in segs]
[(0.02, 0.5), (0.52, 1.0)]
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from pumpfdi.run import Run

FloatArray = npt.NDArray[np.float64]

_CHUNK = 512  # blocks examined per step when growing a segment


@dataclass(frozen=True)
class Interval:
    """A time interval of a Run.

    Attributes
    ----------
    t0_s, t1_s : float
        Start and end. [s]
    t_event_s : float
        The instant that defines it (standstill reached, zero crossing); ``nan`` for a steady
        segment. [s]
    """

    t0_s: float
    t1_s: float
    t_event_s: float = math.nan

    @property
    def duration_s(self) -> float:
        """Length. [s]"""
        return self.t1_s - self.t0_s


def block_means(
    time_s: FloatArray, values: FloatArray, block_s: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Means of ``values`` over consecutive blocks of ``block_s`` from the first sample.

    Parameters
    ----------
    time_s : ndarray
        Sample times, increasing. [s]
    values : ndarray
        Samples (1-D, or 2-D with one column per channel). [unit of values]
    block_s : float
        Block length. [s]

    Returns
    -------
    tuple of ndarray
        Block start times [s], block end times [s] and the means (one row per block that
        holds samples).

    Examples
    --------
    >>> t0, t1, m = block_means(np.arange(6.0), np.arange(6.0), 2.0)
    >>> t0.tolist(), m.ravel().tolist()
    ([0.0, 2.0, 4.0], [0.5, 2.5, 4.5])
    """
    t = np.asarray(time_s, dtype=np.float64)
    x = np.asarray(values, dtype=np.float64)
    x2 = x.reshape(x.shape[0], -1)
    k = np.floor((t - t[0]) / block_s + 1e-9).astype(np.int64)
    n_blocks = int(k[-1]) + 1 if k.size else 0
    counts = np.bincount(k, minlength=n_blocks).astype(np.float64)
    sums = np.stack(
        [np.bincount(k, weights=x2[:, j], minlength=n_blocks) for j in range(x2.shape[1])], axis=1
    )
    keep = counts > 0
    means = sums[keep] / counts[keep, None]
    starts = t[0] + np.flatnonzero(keep) * block_s
    return starts, starts + block_s, means


def _grow(means: FloatArray, tol: FloatArray, i: int) -> int:
    """End (exclusive) of the longest run of blocks from ``i`` whose range stays within tol."""
    n = int(means.shape[0])
    hi = means[i].copy()
    lo = means[i].copy()
    j = i + 1
    while j < n:
        chunk = means[j : min(n, j + _CHUNK)]
        run_hi = np.maximum.accumulate(np.vstack([hi, chunk]), axis=0)[1:]
        run_lo = np.minimum.accumulate(np.vstack([lo, chunk]), axis=0)[1:]
        bad = np.flatnonzero(np.any(run_hi - run_lo > tol, axis=1))
        if bad.size:
            return j + int(bad[0])
        hi, lo = run_hi[-1], run_lo[-1]
        j += chunk.shape[0]
    return n


def steady_segments(
    run: Run,
    tolerances: Mapping[str, float],
    *,
    block_s: float,
    min_duration_s: float,
    settle_s: float = 0.0,
) -> list[Interval]:
    """Stretches of ``run`` where every listed channel holds steady.

    Parameters
    ----------
    run : Run
        The data (channels of ``tolerances`` must be present and finite).
    tolerances : mapping
        Channel -> largest allowed range (max - min) of its block means inside a segment.
        [channel unit]
    block_s : float
        Averaging block. [s]
    min_duration_s : float
        Shortest segment kept (after the settling is dropped). [s]
    settle_s : float
        Dropped at the start of each segment. [s]

    Returns
    -------
    list of Interval
        In time order, not overlapping.
    """
    t = run.time_s
    if t.size < 2 or not tolerances:
        return []
    names = list(tolerances)
    values = np.column_stack([run[c] for c in names])
    b0, b1, means = block_means(t, values, block_s)
    tol = np.array([float(tolerances[c]) for c in names])
    out: list[Interval] = []
    i = 0
    n = means.shape[0]
    # a segment may start on a block still settling: try the next few starts too (up to the
    # settling time) and keep the one that reaches farthest, so a slow approach to a hold does
    # not cut it in two
    lookahead = max(1, math.ceil(settle_s / block_s)) + 1
    while i < n:
        j = _grow(means, tol, i)
        for k in range(i + 1, min(n, i + lookahead + 1)):
            jk = _grow(means, tol, k)
            if jk > j:
                i, j = k, jk
        t0 = float(b0[i]) + settle_s
        t1 = float(min(b1[j - 1], t[-1]))
        if t1 - t0 >= min_duration_s:
            out.append(Interval(t0, t1))
            i = j
        else:
            i += 1
    return out


def unloadings(
    run: Run,
    *,
    moving_rad_s: float,
    still_rad_s: float,
    max_drop_s: float,
    min_still_s: float,
    block_s: float,
) -> list[Interval]:
    """Unloadings: the speed falls from ``> moving`` to ``< still`` quickly and stays still.

    Parameters
    ----------
    run : Run
        Needs ``shaft_speed_rad_s``.
    moving_rad_s : float
        Speed before the drop is above this. [rad/s]
    still_rad_s : float
        Standstill: block-mean speed below this. [rad/s]
    max_drop_s : float
        Longest time from the last moving block to standstill. [s]
    min_still_s : float
        Standstill lasts at least this (the decay recorded). [s]
    block_s : float
        Averaging block of the speed. [s]

    Returns
    -------
    list of Interval
        ``t0_s``: last moving instant, ``t_event_s``: standstill reached, ``t1_s``: end of the
        standstill.
    """
    t = run.time_s
    if t.size < 2:
        return []
    b0, b1, m = block_means(t, np.abs(run["shaft_speed_rad_s"]), block_s)
    w = m[:, 0]
    still = w < still_rad_s
    out: list[Interval] = []
    for s, e in _runs(still):
        if b1[e - 1] - b0[s] < min_still_s:
            continue
        before = np.flatnonzero((w[:s] > moving_rad_s) & (b1[:s] >= b0[s] - max_drop_s))
        if before.size == 0:
            continue
        out.append(Interval(float(b1[before[-1]]), float(b1[e - 1]), float(b0[s])))
    return out


def reversals(
    run: Run,
    *,
    max_rad_s: float,
    min_rad_s: float,
    half_window_s: float,
    block_s: float,
) -> list[Interval]:
    """Slow speed reversals: zero crossings with ``min <= |speed| <= max`` around them.

    Parameters
    ----------
    run : Run
        Needs ``shaft_speed_rad_s``.
    max_rad_s : float
        ``|speed|`` stays below this in the window. [rad/s]
    min_rad_s : float
        The speed reaches at least this on both sides (opposite signs) at the window ends.
        [rad/s]
    half_window_s : float
        Window half-length around the crossing. [s]
    block_s : float
        Averaging block of the speed. [s]

    Returns
    -------
    list of Interval
        ``t_event_s``: the crossing (linear interpolation of block means).
    """
    t = run.time_s
    if t.size < 2:
        return []
    b0, b1, m = block_means(t, run["shaft_speed_rad_s"], block_s)
    w = m[:, 0]
    centre = 0.5 * (b0 + b1)
    sign = np.sign(w)
    out: list[Interval] = []
    last = -math.inf
    for k in np.flatnonzero(sign[:-1] * sign[1:] < 0):
        tc = float(centre[k] - w[k] * (centre[k + 1] - centre[k]) / (w[k + 1] - w[k]))
        if tc - last < 2.0 * half_window_s:
            continue
        t0, t1 = tc - half_window_s, tc + half_window_s
        if t0 < t[0] or t1 > t[-1]:
            continue
        inside = (centre >= t0) & (centre <= t1)
        if not inside.any() or np.max(np.abs(w[inside])) > max_rad_s:
            continue
        ends = w[inside][[0, -1]]
        if np.min(np.abs(ends)) < min_rad_s or ends[0] * ends[1] > 0:
            continue
        out.append(Interval(t0, t1, tc))
        last = tc
    return out


def _runs(mask: npt.NDArray[np.bool_]) -> list[tuple[int, int]]:
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts, stops = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]
