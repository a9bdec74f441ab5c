"""``indicators(run)``: a Run reduced to fault indicators, one code for simulated and replayed data.

Computed from canonical channels (``run.CHANNELS``) and two metadata keys only:
``run.meta["n_pistons"]`` (default 7, the ``003`` pump) and ``run.meta["displacement_m3_rad"]``
(needed for volumetric/mechanical efficiency, torque loss and the friction breakaway torque;
NaN without it). A channel that is absent makes the indicators that need it NaN, and their
names are listed in the ``unavailable`` column; nothing raises. Definitions, targeted faults
and sources are in :data:`pumpfdi.signatures.registry.INDICATORS`.

Rows: one row for the whole run (``segment = "run"``) by default, or one row per test-profile
segment (``segments="meta"`` reads ``run.meta["segments"]``, a list of ``{"name", "t0_s",
"t1_s"}``; or pass ``(name, t0_s, t1_s)`` tuples). Each row is computed on its own window.

Windows inside a row (all found from the speed, so they work on logs with no profile info):

- order window: the longest one-direction stretch with ``|speed| > 20 %`` of its maximum
  (shaft-order spectra, asymmetry ratios, ripple rates);
- test-point window: the longest stretch with speed within 3 % of its most frequent value,
  its first 20 % dropped as settling (assumed), cut to whole revolutions so that the flow
  ripple averages out - drain flow, efficiencies, torque loss;
- unloading window: the longest stretch with ``|speed| < 5 %`` of its maximum that follows
  motion (reversals pass through zero too, but briefly; ``003_d91e7a90c08e2f43.txt`` Fig. 6:
  the speed reduction unloads the pump) - decay time constant, port-pressure offset;
- breakaway window: the low-speed samples of a still stretch that is followed by motion.

Data requirements of the order indicators: the time sampling must resolve orders up to 3k
(at least ``2 (3k + 1)`` samples per revolution at the top speed of the window, else NaN), and
it must be anti-aliased, as a real acquisition chain is. Unfiltered samples of port flows with
sharp slot-transition spikes fold high orders back onto low ones; when the sample rate is a
whole multiple of the shaft frequency (e.g. 20 kHz at 3000 rpm, 10 kHz at 8000 rpm) the folded
orders are synchronous and read as asymmetry (measured on simulated runs: 0.43 instead of
0.001 at 10 kHz vs 25 kHz on the ``fig6-unloading`` cycle).

scipy is used for the first-order decay fit (``scipy.optimize.curve_fit``) and, through
:mod:`pumpfdi.analysis.orders`, for integration and resampling.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from typing import Any, Final

import numpy as np
import numpy.typing as npt
import pandas as pd

from pumpfdi.analysis.orders import (
    OrderSpectrum,
    asymmetry_ratio,
    bridged,
    order_spectrum,
    ripple_rate,
    shaft_angle_rad,
)
from pumpfdi.analysis.sensors import white_noise_std
from pumpfdi.errors import ConfigError
from pumpfdi.run import Run
from pumpfdi.signatures.registry import INDICATORS

FloatArray = npt.NDArray[np.float64]

DEFAULT_N_PISTONS: Final = 7  # 003_d91e7a90c08e2f43.txt section II: 7-piston pump
MOVING_FRACTION: Final = 0.20  # order window: |speed| above 20 % of max (assumed)
STEADY_BAND: Final = 0.03  # test point: speed within 3 % of its mode (assumed)
SETTLING_FRACTION: Final = 0.20  # first 20 % of a test point dropped (assumed)
STILL_FRACTION: Final = 0.05  # unloading: |speed| below 5 % of max (assumed)
BREAKAWAY_FRACTION: Final = 0.02  # breakaway: |speed| <= 2 % of max ... (assumed)
BREAKAWAY_FLOOR_RAD_S: Final = 1.0  # ... or 1 rad/s, the +-1 rpm class of 000 Table 3
MIN_WINDOW_SAMPLES: Final = 10
UNLOAD_START_SAMPLES: Final = 5  # median of the first 5 still samples: the pressure left (assumed)


def _longest(mask: npt.NDArray[np.bool_]) -> slice | None:
    runs = _runs(mask)
    if not runs:
        return None
    return max(runs, key=lambda s: s.stop - s.start)


def _runs(mask: npt.NDArray[np.bool_]) -> list[slice]:
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts, stops = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    return [slice(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


class _Ctx:
    """The windows of one row, found once."""

    def __init__(self, run: Run, n_pistons: int, displacement_m3_rad: float) -> None:
        self.run = run
        self.k = n_pistons
        self.d = displacement_m3_rad
        self.t = run.time_s
        has = set(run.channels)
        ang = run["shaft_angle_rad"] if "shaft_angle_rad" in has else None
        spd = run["shaft_speed_rad_s"] if "shaft_speed_rad_s" in has else None
        self.theta = shaft_angle_rad(self.t, ang, spd) if self.t.size > 1 else None
        spd = bridged(self.t, spd)
        if spd is not None:
            self.omega: FloatArray | None = spd
        elif self.theta is not None:
            self.omega = np.gradient(self.theta, self.t)
        else:
            self.omega = None
        self.top = float(np.max(np.abs(self.omega))) if self.omega is not None else math.nan
        self.order_win = self._order_window()
        self.tp_win = self._test_point_window()
        self.still_win = self._still_window()

    def _order_window(self) -> slice | None:
        if self.omega is None or not self.top > 0.0:
            return None
        lim = MOVING_FRACTION * self.top
        cands = [_longest(self.omega > lim), _longest(self.omega < -lim)]
        best = max((c for c in cands if c is not None), key=lambda s: s.stop - s.start)
        return best if best.stop - best.start >= MIN_WINDOW_SAMPLES else None

    def _test_point_window(self) -> slice | None:
        w = self.omega
        if w is None or not self.top > 0.0:
            return None
        moving = np.abs(w) > MOVING_FRACTION * self.top
        if not moving.any():
            return None
        hist, edges = np.histogram(w[moving], bins=200, range=(-self.top, self.top))
        i = int(np.argmax(hist))
        ref = 0.5 * (edges[i] + edges[i + 1])
        near = moving & (np.abs(w - ref) <= STEADY_BAND * abs(ref))
        ref = float(np.median(w[near])) if near.any() else ref
        win = _longest(np.abs(w - ref) <= STEADY_BAND * abs(ref))
        if win is None:
            return None
        start = win.start + int(SETTLING_FRACTION * (win.stop - win.start))
        if win.stop - start < MIN_WINDOW_SAMPLES:
            return None
        return self._whole_revolutions(slice(start, win.stop))

    def _whole_revolutions(self, win: slice) -> slice:
        """``win`` shortened to a whole number of shaft revolutions (when it spans one or
        more): the means of rippling channels then hold no partial-cycle bias."""
        if self.theta is None:
            return win
        rel = np.abs(self.theta[win] - self.theta[win.start])
        turns = math.floor(rel[-1] / (2.0 * math.pi))
        if turns < 1:
            return win
        stop = win.start + int(np.searchsorted(rel, turns * 2.0 * math.pi, side="right"))
        return slice(win.start, stop) if stop - win.start >= MIN_WINDOW_SAMPLES else win

    def _still_window(self) -> slice | None:
        if self.omega is None or not self.top > 0.0:
            return None
        still = np.abs(self.omega) < STILL_FRACTION * self.top
        moving = np.abs(self.omega) > MOVING_FRACTION * self.top
        after_motion = [r for r in _runs(still) if moving[: r.start].any()]
        if not after_motion:
            return None
        # the longest: speed reversals also pass through zero, briefly
        best = max(after_motion, key=lambda r: r.stop - r.start)
        return best if best.stop - best.start >= MIN_WINDOW_SAMPLES else None

    def has(self, channel: str) -> bool:
        return channel in self.run.data.columns

    def ch(self, channel: str, win: slice | None = None) -> FloatArray:
        x = self.run[channel]
        return x if win is None else x[win]


# ------------------------------------------------------------------------ indicator groups


def _orders(c: _Ctx) -> dict[str, float]:
    out: dict[str, float] = {}
    if c.order_win is None or c.theta is None:
        return out
    th = c.theta[c.order_win]
    step = float(np.max(np.abs(np.diff(th)))) if th.size > 1 else math.inf
    n_min = 2.0 * math.pi / step if step > 0 else 0.0  # time samples per rev at top speed
    n_max = 2.0 * math.pi / max(float(np.min(np.abs(np.diff(th)))), 1e-300)
    nyq = int(n_min // 2) - 1  # highest order the time sampling resolves
    for ch, full in (
        ("q_a", "q_a_m3_s"),
        ("q_b", "q_b_m3_s"),
        ("q_drain", "q_drain_m3_s"),
        ("p_a", "p_a_pa"),
        ("p_b", "p_b_pa"),
    ):
        if not c.has(full):
            continue
        top = nyq
        sp = order_spectrum(
            th, c.ch(full, c.order_win), n_pistons=c.k, max_order=top, n_time_per_rev=n_max
        )
        if sp is None:
            continue
        out[f"{ch}_order_asym"] = asymmetry_ratio(sp, c.k, min(3 * c.k, top))
        if ch != "q_drain":
            out[f"{ch}_ripple"] = ripple_rate(sp)
        if ch in ("q_a", "p_a"):
            suffix = full.removeprefix(f"{ch}_")
            out[f"{ch}_order1_amp_{suffix}"] = _amp(sp, 1)
            out[f"{ch}_order_k_amp_{suffix}"] = _amp(sp, c.k)
    return out


def _amp(sp: OrderSpectrum, order: int) -> float:
    return float(sp.amplitude[order]) if order < sp.amplitude.size else math.nan


def _test_point(c: _Ctx) -> dict[str, float]:
    out: dict[str, float] = {}
    w = c.tp_win
    if w is None or c.omega is None:
        return out
    om = float(np.mean(c.omega[w]))
    s = 1.0 if om >= 0.0 else -1.0
    out["speed_mean_rad_s"] = om
    dp = math.nan
    if c.has("p_a_pa") and c.has("p_b_pa"):
        dp = float(np.nanmean(c.ch("p_a_pa", w) - c.ch("p_b_pa", w)))
        out["dp_mean_pa"] = dp
    if c.has("q_drain_m3_s"):
        out["q_drain_mean_m3_s"] = float(np.nanmean(c.ch("q_drain_m3_s", w)))
    port = "q_a_m3_s" if s > 0 else "q_b_m3_s"
    if c.has(port) and c.d > 0.0:
        delivered = s * float(np.nanmean(c.ch(port, w)))
        out["volumetric_efficiency"] = delivered / (c.d * abs(om))
    if c.has("torque_shaft_nm"):
        torque = float(np.nanmean(c.ch("torque_shaft_nm", w)))
        out["torque_mean_n_m"] = torque
        if c.d > 0.0 and math.isfinite(dp):
            out["torque_loss_n_m"] = s * (torque - c.d * dp)
            out["mechanical_efficiency"] = c.d * dp / torque if torque != 0.0 else math.nan
    return out


def _decay_model(t: FloatArray, p_inf: float, p0: float, tau: float) -> FloatArray:
    return p_inf + (p0 - p_inf) * np.exp(-t / tau)


def fit_first_order_decay(time_s: FloatArray, p_pa: FloatArray) -> tuple[float, float, float]:
    """Fit ``p(t) = p_inf + (p0 - p_inf) exp(-t / tau)`` by nonlinear least squares.

    Parameters
    ----------
    time_s : ndarray
        Sample times; the fit's origin is the first one. [s]
    p_pa : ndarray
        Pressure samples (noisy). [Pa]

    Returns
    -------
    tuple of float
        ``(tau_s, p_inf_pa, p0_pa)``; NaNs when the record shows no decay above the noise or
        the fit does not converge. [s, Pa, Pa]

    Notes
    -----
    First-order decay of the unloaded power lines towards the charge pressure
    (``003_d91e7a90c08e2f43.txt`` 3.1, Fig. 6: resistance of the pump gaps times the
    capacitance of fluid and walls). Starting values: ``p0`` from the median of the first 5
    samples, ``p_inf`` from the median of the last 5 % of the record, ``tau`` from the ``1/e``
    crossing. A decay smaller than 3 noise standard deviations (noise from the median absolute
    first difference) is not fitted.

    Examples
    --------
    >>> t = np.linspace(0.0, 0.5, 2001)
    >>> tau, p_inf, p0 = fit_first_order_decay(t, 5e6 + 5e6 * np.exp(-t / 0.08))
    >>> round(tau, 6), round(p_inf / 1e5, 3)
    (0.08, 50.0)
    """
    from scipy.optimize import OptimizeWarning, curve_fit

    nan3 = (math.nan, math.nan, math.nan)
    ok = np.isfinite(time_s) & np.isfinite(p_pa)
    t, p = np.asarray(time_s[ok], float), np.asarray(p_pa[ok], float)
    if t.size < MIN_WINDOW_SAMPLES:
        return nan3
    t = t - t[0]
    n5 = max(3, t.size // 20)
    p0, p_inf = float(np.median(p[:UNLOAD_START_SAMPLES])), float(np.median(p[-n5:]))
    sigma = float(np.median(np.abs(np.diff(p)))) / (0.6745 * math.sqrt(2.0))
    amp = p0 - p_inf
    if abs(amp) <= 3.0 * sigma or amp == 0.0:
        return nan3
    crossed = np.flatnonzero((p - (p_inf + amp / math.e)) * math.copysign(1.0, amp) <= 0.0)
    tau0 = float(t[crossed[0]]) if crossed.size and t[crossed[0]] > 0 else t[-1] / 3.0
    span = float(t[-1])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", OptimizeWarning)
            popt, _ = curve_fit(
                _decay_model,
                t,
                p,
                p0=[p_inf, p0, tau0],
                bounds=([-np.inf, -np.inf, span * 1e-4], [np.inf, np.inf, span * 1e3]),
                max_nfev=2000,
            )
    except (RuntimeError, ValueError):
        return nan3
    return float(popt[2]), float(popt[0]), float(popt[1])


def _unloading(c: _Ctx) -> dict[str, float]:
    out: dict[str, float] = {}
    w = c.still_win
    if w is None:
        return out
    ports = [p for p in ("p_a_pa", "p_b_pa") if c.has(p)]
    if not ports:
        return out
    p = np.mean([c.ch(x, w) for x in ports], axis=0)
    tau, p_inf, _ = fit_first_order_decay(c.t[w], p)
    out["decay_tau_s"], out["decay_p_inf_pa"] = tau, p_inf
    n_edge = max(3, p.size // 20)
    start = float(np.nanmedian(p[:UNLOAD_START_SAMPLES]))
    out["unload_dp_pa"] = start - float(np.nanmedian(p[-n_edge:]))
    if len(ports) == 2:
        half = slice((w.start + w.stop) // 2, w.stop)
        out["p_ab_still_offset_pa"] = float(
            np.nanmedian(c.ch("p_a_pa", half) - c.ch("p_b_pa", half))
        )
    return out


def unloading_window(run: Run) -> slice | None:
    """Sample slice of a run's unloading window (the one ``decay_tau_s`` is fitted on).

    Parameters
    ----------
    run : Run
        Any run.

    Returns
    -------
    slice or None
        The longest stretch with ``|speed| < 5 %`` of its maximum that follows motion (module
        docstring, "unloading window"); ``None`` when the run has none.
    """
    if len(run.data) < 2:
        return None
    c = _Ctx(run, int(run.meta.get("n_pistons", DEFAULT_N_PISTONS)), 0.0)
    return c.still_win


def unloading_decay(run: Run) -> tuple[float, float]:
    """``(decay_tau_s, decay_p_inf_pa)`` of a run's unloading, the indicators' own fit.

    Parameters
    ----------
    run : Run
        Any run (NaNs when it has no unloading or no port pressures).

    Returns
    -------
    tuple of float
        Time constant [s] and final pressure [Pa] of :func:`fit_first_order_decay` on the
        unloading window (the same window and code as the ``decay_tau_s`` indicator).
    """
    if len(run.data) < 2:
        return math.nan, math.nan
    c = _Ctx(run, int(run.meta.get("n_pistons", DEFAULT_N_PISTONS)), 0.0)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        out = _unloading(c)
    return out.get("decay_tau_s", math.nan), out.get("decay_p_inf_pa", math.nan)


def _accumulator(c: _Ctx) -> dict[str, float]:
    if not c.has("p_acc_pa"):
        return {}
    p = c.ch("p_acc_pa")
    ok = np.isfinite(p)
    if ok.sum() < 2:
        return {}
    slope = float(np.polyfit(c.t[ok] - c.t[ok][0], p[ok], 1)[0])
    x = p[ok]
    width = max(1, int(0.01 * x.size))  # moving mean over 1 % of the window (assumed)
    smooth = np.convolve(x, np.ones(width) / width, mode="valid")
    # white sensor noise left in the moving mean: sigma^2 / width, sigma from the first
    # differences (the slow accumulator pressure barely moves between samples)
    sigma = white_noise_std(x) if x.size > 2 else 0.0
    var = float(np.var(smooth)) - sigma**2 / width
    return {
        "p_acc_mean_pa": float(np.mean(x)),
        "p_acc_change_pa": slope * c.run.duration_s,
        "p_acc_rms_pa": math.sqrt(max(var, 0.0)),
    }


def _breakaway(c: _Ctx) -> dict[str, float]:
    if c.omega is None or not c.top > 0.0 or not c.has("torque_shaft_nm"):
        return {}
    low = np.abs(c.omega) <= max(BREAKAWAY_FRACTION * c.top, BREAKAWAY_FLOOR_RAD_S)
    moving = np.abs(c.omega) > MOVING_FRACTION * c.top
    picks = [r for r in _runs(low) if moving[r.stop :].any()]
    if not picks:
        return {}
    torque = c.ch("torque_shaft_nm")
    kernel = np.ones(5) / 5.0  # 5-sample moving mean against sensor noise (assumed)
    smooth = np.convolve(torque, kernel, mode="same")
    idx = np.concatenate([np.arange(r.start, r.stop) for r in picks])
    out = {"breakaway_torque_n_m": float(np.nanmax(np.abs(smooth[idx])))}
    if c.d > 0.0 and c.has("p_a_pa") and c.has("p_b_pa"):
        fric = torque - c.d * (c.ch("p_a_pa") - c.ch("p_b_pa"))
        fric = np.convolve(fric, kernel, mode="same")
        out["breakaway_friction_torque_n_m"] = float(np.nanmax(np.abs(fric[idx])))
    return out


_GROUPS: Final = (_orders, _test_point, _unloading, _accumulator, _breakaway)


# ------------------------------------------------------------------------ public API


def unavailable(run: Run) -> dict[str, str]:
    """Indicators the run cannot give, with the reason (missing channel or metadata).

    Parameters
    ----------
    run : Run
        Any run.

    Returns
    -------
    dict
        Indicator name -> reason, e.g. ``{"q_drain_mean_m3_s": "no channel q_drain_m3_s"}``.

    Examples
    --------
    >>> import pandas as pd
    >>> r = Run(pd.DataFrame({"time_s": [0.0, 1.0], "p_acc_pa": [1e6, 1e6]}))
    >>> "p_acc_mean_pa" in unavailable(r), "decay_tau_s" in unavailable(r)
    (False, True)
    """
    have = set(run.data.columns)
    out: dict[str, str] = {}
    for ind in INDICATORS.values():
        for need in ind.channels:
            if not any(_has(have, alt) for alt in need.split("|")):
                out[ind.name] = f"no channel {need.replace('|', ' or ')}"
                break
        else:
            for key in ind.meta:
                value = run.meta.get(key)
                if not isinstance(value, (int, float)) or not value > 0:
                    out[ind.name] = f"no run.meta[{key!r}]"
                    break
    return out


def _has(have: set[str], channel: str) -> bool:
    """A channel, or a pattern ``prefix*``, is among the Run's columns."""
    if channel.endswith("*"):
        return any(h.startswith(channel[:-1]) for h in have)
    return channel in have


# ---- vibration hook (pumpfdi.vibro): computed only when the Run has accelerometer channels
def _vibration(part: Run, k: int) -> dict[str, float]:
    if not any(c.startswith("accel_") for c in part.channels):
        return {}
    from pumpfdi.vibro.indicators import vibration_indicators

    return vibration_indicators(part, n_pistons=k)


def _segments(run: Run, segments: str | Iterable[Sequence[Any]] | None) -> list[tuple[str, Run]]:
    if segments is None:
        return [("run", run)]
    if segments == "meta":
        raw = run.meta.get("segments")
        if not isinstance(raw, list) or not raw:
            raise ConfigError("run.meta['segments']: missing or empty (needed by segments='meta')")
        items: list[Sequence[Any]] = []
        for i, seg in enumerate(raw):
            try:
                items.append((str(seg["name"]), float(seg["t0_s"]), float(seg["t1_s"])))
            except (KeyError, TypeError, ValueError) as exc:
                raise ConfigError(
                    f"run.meta['segments'][{i}]: needs name, t0_s and t1_s ({exc})"
                ) from exc
    elif isinstance(segments, str):
        raise ConfigError(f"segments: {segments!r} is not 'meta', None or a list of tuples")
    else:
        items = list(segments)
    rows = []
    for name, t0, t1 in items:
        if not float(t1) > float(t0):
            raise ConfigError(f"segment {name!r}: t1_s must exceed t0_s")
        rows.append((str(name), run.window(float(t0), float(t1))))
    return rows


def indicators(
    run: Run,
    *,
    segments: str | Iterable[Sequence[Any]] | None = None,
    n_pistons: int | None = None,
    displacement_m3_rad: float | None = None,
) -> pd.DataFrame:
    """Fault indicators of a run: one row for the run, or one per test-profile segment.

    Parameters
    ----------
    run : Run
        Simulated or replayed run (canonical channels, SI units).
    segments : None, "meta" or iterable of (name, t0_s, t1_s)
        Rows to compute: the whole run (default), the segments listed in
        ``run.meta["segments"]``, or explicit windows.
    n_pistons : int or None
        Number of pistons ``k``; default ``run.meta["n_pistons"]`` or 7. [-]
    displacement_m3_rad : float or None
        Pump displacement; default ``run.meta["displacement_m3_rad"]`` (NaN-valued
        efficiency indicators when neither is given). [m3/rad]

    Returns
    -------
    pandas.DataFrame
        Columns ``segment``, ``t0_s``, ``t1_s``, every name of :data:`INDICATORS` (float,
        NaN when not computable) and ``unavailable`` (comma-separated names whose channels
        or metadata are missing).

    Examples
    --------
    >>> import pandas as pd
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> r = Run(pd.DataFrame({"time_s": t, "p_acc_pa": 3e6 + 1e5 * t}))
    >>> row = indicators(r).iloc[0]
    >>> round(row["p_acc_mean_pa"]), round(row["p_acc_change_pa"])
    (3050000, 100000)
    >>> [n for n in row["unavailable"].split(",") if n.startswith("breakaway")]
    ['breakaway_friction_torque_n_m', 'breakaway_torque_n_m']
    """
    k = int(n_pistons if n_pistons is not None else run.meta.get("n_pistons", DEFAULT_N_PISTONS))
    if k < 1:
        raise ConfigError(f"n_pistons: must be >= 1, got {k}")
    d_raw = displacement_m3_rad
    if d_raw is None:
        d_raw = run.meta.get("displacement_m3_rad")
    d = float(d_raw) if isinstance(d_raw, (int, float)) and d_raw > 0 else math.nan
    meta = dict(run.meta)
    if math.isfinite(d):
        meta["displacement_m3_rad"] = d
    rows = []
    for name, part in _segments(run, segments):
        part = Run(part.data, meta, None)
        missing = unavailable(part)
        row: dict[str, Any] = {"segment": name}
        row["t0_s"] = float(part.time_s[0]) if len(part.data) else math.nan
        row["t1_s"] = float(part.time_s[-1]) if len(part.data) else math.nan
        values: dict[str, float] = {"duration_s": part.duration_s}
        if len(part.data) >= 2:
            ctx = _Ctx(part, k, d if math.isfinite(d) else 0.0)
            if ctx.has("temp_fluid_k"):
                values["temp_mean_k"] = float(np.nanmean(ctx.ch("temp_fluid_k")))
            for group in _GROUPS:
                with np.errstate(all="ignore"), warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)  # nanmean of all-NaN
                    values.update(group(ctx))
            values.update(_vibration(part, k))
        for ind in INDICATORS:
            row[ind] = math.nan if ind in missing else float(values.get(ind, math.nan))
        row["unavailable"] = ",".join(sorted(missing))
        rows.append(row)
    return pd.DataFrame(rows)
