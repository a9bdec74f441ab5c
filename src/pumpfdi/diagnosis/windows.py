"""Shaft-synchronous measurement windows: the EKF's view of a Run.

The mean-value model has no piston ripple, so the filter is fed window means over one piston
pitch of shaft rotation (``2 pi / n``): a time-synchronous average over one period of the
``n``-th shaft order removes the kinematic and compressibility ripple of every channel exactly
at constant speed (Braun, "The extraction of periodic waveforms by time domain averaging",
Acustica 32, 1975; the same synchronous averaging ``pumpfdi.analysis`` uses for the
indicators). At low speed a window ends after ``max_window_s`` instead. Windows never span a
gap in the time stamps (dropped frames). Each window mean uses only the finite samples of each
channel, and carries their count: a channel with no finite sample in a window is missing in
that update, never filled in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from numba import njit

from pumpfdi.run import Run

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Windows:
    """Window means of a Run's channels.

    Attributes
    ----------
    t_s : ndarray
        Mean sample time of each window (where its mean is a measurement). [s]
    channels : tuple of str
        Channels averaged (columns of ``mean`` and ``count``).
    mean : ndarray
        ``(k, len(channels))`` means of the finite samples, NaN where none. [SI]
    count : ndarray
        ``(k, len(channels))`` number of finite samples averaged. [-]
    start_s, end_s : ndarray
        First and last sample time of each window. [s]
    """

    t_s: Array
    channels: tuple[str, ...]
    mean: Array
    count: npt.NDArray[np.int64]
    start_s: Array
    end_s: Array

    def column(self, name: str) -> Array:
        """Window means of one channel (NaN where missing). [SI]"""
        return self.mean[:, self.channels.index(name)]


def shaft_travel_rad(run: Run) -> Array:
    """Cumulative absolute shaft rotation at each sample. [rad]

    From the unwrapped ``shaft_angle_rad`` where it is present and finite, else from the
    integral of ``|shaft_speed_rad_s|`` (trapezoidal, NaN samples bridged by the neighbours).

    Parameters
    ----------
    run : Run
        The run.

    Returns
    -------
    ndarray
        Non-decreasing travel from 0. [rad]
    """
    t = run.time_s
    if "shaft_angle_rad" in run.channels:
        a = run["shaft_angle_rad"]
        if np.all(np.isfinite(a)) and a.size > 1:
            step = np.abs(np.diff(np.unwrap(a)))
            return np.concatenate([[0.0], np.cumsum(step)])
    if "shaft_speed_rad_s" not in run.channels or t.size < 2:
        return np.zeros(t.size)
    w = np.abs(run["shaft_speed_rad_s"])
    ok = np.isfinite(w)
    if not ok.any():
        return np.zeros(t.size)
    w = np.interp(t, t[ok], w[ok])
    return np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(t))])


def measurement_windows(
    run: Run,
    channels: tuple[str, ...],
    n_pistons: int,
    max_window_s: float,
    gap_factor: float = 3.0,
    pitches: int = 1,
) -> Windows:
    """Cut a Run into pitch-synchronous windows and average each channel over them.

    Parameters
    ----------
    run : Run
        The run.
    channels : tuple of str
        Channels to average (absent ones come out all-NaN with zero counts).
    n_pistons : int
        Number of pistons (the window is ``2 pi / n`` of shaft travel). [-]
    max_window_s : float
        Longest window (low speed, standstill). [s]
    gap_factor : float
        A time step longer than this many median steps is a gap: windows end before it. [-]
    pitches : int
        Piston pitches per window (``n_pistons``: one revolution, which also removes the
        shaft-order-1 ripple of a single worn piston). [-]

    Returns
    -------
    Windows
        The window means.

    Examples
    --------
    >>> import pandas as pd
    >>> t = np.arange(0, 0.01, 1e-4)
    >>> run = Run(pd.DataFrame({"time_s": t, "shaft_speed_rad_s": np.full(t.size, 100.0),
    ...                         "p_a_pa": np.full(t.size, 5e6)}))
    >>> w = measurement_windows(run, ("p_a_pa",), 7, 2e-3)
    >>> len(w.t_s), float(w.column("p_a_pa")[0])
    (5, 5000000.0)
    """
    t = run.time_s
    k = t.size
    travel = shaft_travel_rad(run)
    pitch = 2.0 * math.pi / max(int(n_pistons), 1) * max(int(pitches), 1)
    dt = np.diff(t)
    med = float(np.median(dt)) if dt.size else math.inf
    starts = _window_starts(t, travel, pitch, float(max_window_s), gap_factor * med)
    bounds = np.append(starts, k)
    labels = np.repeat(np.arange(len(starts)), np.diff(bounds))
    nw = len(starts)
    mean = np.full((nw, len(channels)), np.nan)
    count = np.zeros((nw, len(channels)), dtype=np.int64)
    for j, name in enumerate(channels):
        if name not in run.channels:
            continue
        x = run[name]
        ok = np.isfinite(x)
        cnt = np.bincount(labels[ok], minlength=nw)
        tot = np.bincount(labels[ok], weights=x[ok], minlength=nw)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean[:, j] = np.where(cnt > 0, tot / np.maximum(cnt, 1), np.nan)
        count[:, j] = cnt
    tm = np.bincount(labels, weights=t, minlength=nw) / np.bincount(labels, minlength=nw)
    last = bounds[1:] - 1
    return Windows(
        t_s=tm,
        channels=tuple(channels),
        mean=mean,
        count=count,
        start_s=t[bounds[:-1]],
        end_s=t[last],
    )


@njit(cache=True)
def _window_starts(
    t: np.ndarray, travel: np.ndarray, pitch: float, max_s: float, gap_s: float
) -> np.ndarray:
    """First sample of each window: a window ends after ``pitch`` of travel, ``max_s`` of
    time, or before a time step longer than ``gap_s``."""
    k = t.size
    out = np.empty(max(k, 1), dtype=np.int64)
    out[0] = 0
    m = 1
    i0 = 0
    base = travel[0] if k else 0.0
    for i in range(1, k):
        if t[i] - t[i - 1] > gap_s or travel[i] - base >= pitch or t[i] - t[i0] >= max_s:
            out[m] = i
            m += 1
            i0 = i
            base = travel[i]
    return out[:m]
