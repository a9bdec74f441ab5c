"""Order tracking: signals resampled to uniform shaft angle, synchronous averaging, order spectra.

A rotating machine's periodic content is locked to the shaft, not to the clock. Resampling a
channel from uniform time to uniform shaft angle makes each shaft order ``o`` (``o`` cycles per
revolution) fall into one FFT bin whatever the speed, even through a speed ramp. The
resampled record is cut into whole revolutions and averaged (synchronous averaging, SA,
``001_5fed4d758220a839.txt`` section 3.5: ``m_p(theta) = 1/M sum_l p(theta + l Theta)``, there
done with linear interpolation; here a cubic spline, which attenuates high orders less). The SA
keeps only the content synchronous with the shaft and divides uncorrelated measurement noise
power by the number of revolutions ``M``.

Noise debiasing: the SA spectrum still holds a residual noise power ``E|N_o|^2 / M`` in each
order bin. It is estimated per bin from the scatter of the single-revolution spectra about
their mean (an unbiased estimate that needs no assumption about the noise colour, so the
spline's colouring of the noise does no harm) and subtracted, so that a pump without
asymmetry reads a near-zero asymmetry ratio under transducer noise (0.3 % of full scale,
``000_d20ade2252bb5709.txt`` Table 3).

Aliasing guard: the number of angle samples per revolution is ``k * 2**m`` (``k`` = number of
pistons) and at least the number of time samples per revolution. Anything folded back by the
angle grid from a multiple of ``k`` therefore lands on a multiple of ``k`` and cannot create
spurious piston-asymmetry orders.

scipy is used for the cumulative integral of speed (``scipy.integrate``) and the cubic spline
(``scipy.interpolate``); numpy's FFT gives the spectra.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from pumpfdi.run import Run

FloatArray = npt.NDArray[np.float64]

#: Minimum number of whole revolutions for an order spectrum (the noise estimate needs
#: several revolutions; assumed: 4 gives a usable scatter estimate).
MIN_REVOLUTIONS: Final = 4
#: Shaft angle/speed records with fewer finite samples than this are not bridged (assumed).
MIN_FINITE_FRACTION: Final = 0.9
#: Upper bound of angle samples per revolution (memory guard; assumed).
MAX_SAMPLES_PER_REV: Final = 16384
#: An order enters the SA waveform when its amplitude exceeds this many standard deviations
#: of the bin's residual noise (assumed: a pure-noise bin passes with probability e^-9).
SIGNIFICANCE: Final = 3.0


@dataclass(frozen=True)
class OrderSpectrum:
    """Synchronously averaged order spectrum of one channel.

    Attributes
    ----------
    orders : ndarray
        Shaft orders 0, 1, ..., ``max_order``. [-]
    amplitude : ndarray
        Single-sided amplitude of each order of the SA (order 0: the mean), channel unit.
    power : ndarray
        Mean-square power of each order, noise-debiased (may be slightly negative for an
        empty bin: it is an unbiased estimate), channel unit squared.
    noise_power : ndarray
        The residual noise power estimated in each bin of the SA and subtracted. (unit squared)
    waveform : ndarray
        One revolution of the SA rebuilt from the orders 0..``max_order`` that stand above
        their residual noise (``SIGNIFICANCE``), on a grid 8 times finer, channel unit.
    n_revolutions : int
        Number of whole revolutions averaged. [-]
    samples_per_rev : int
        Angle samples per revolution of the grid. [-]
    """

    orders: FloatArray
    amplitude: FloatArray
    power: FloatArray
    noise_power: FloatArray
    waveform: FloatArray
    n_revolutions: int
    samples_per_rev: int


def shaft_angle_rad(
    time_s: FloatArray, shaft_angle: FloatArray | None, shaft_speed_rad_s: FloatArray | None
) -> FloatArray | None:
    """Continuous shaft angle from the angle channel or, failing that, integrated speed.

    Parameters
    ----------
    time_s : ndarray
        Time stamps. [s]
    shaft_angle : ndarray or None
        Measured or simulated shaft angle, possibly wrapped to one turn. [rad]
    shaft_speed_rad_s : ndarray or None
        Shaft speed. [rad/s]

    Returns
    -------
    ndarray or None
        Unwrapped shaft angle, ``None`` when neither channel is usable. [rad]

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> shaft_angle_rad(t, None, np.full(5, 2.0)).tolist()
    [0.0, 0.5, 1.0, 1.5, 2.0]
    """
    angle = bridged(time_s, shaft_angle, unwrap=True)
    if angle is not None:
        return angle
    speed = bridged(time_s, shaft_speed_rad_s)
    if speed is not None:
        from scipy.integrate import cumulative_trapezoid

        return np.asarray(cumulative_trapezoid(speed, time_s, initial=0.0))
    return None


def bridged(
    time_s: FloatArray, values: FloatArray | None, *, unwrap: bool = False
) -> FloatArray | None:
    """A channel with its NaN gaps bridged linearly, or ``None`` if too much is missing.

    Parameters
    ----------
    time_s : ndarray
        Time stamps. [s]
    values : ndarray or None
        Channel samples (a replayed log may hold NaN where a slower sensor had no sample).
    unwrap : bool
        Unwrap an angle (of the finite samples) before bridging.

    Returns
    -------
    ndarray or None
        The bridged channel; ``None`` when ``values`` is None or less than
        ``MIN_FINITE_FRACTION`` of it is finite.

    Examples
    --------
    >>> x = np.arange(10.0)
    >>> x[3] = np.nan
    >>> bridged(np.arange(10.0), x)[2:5].tolist()
    [2.0, 3.0, 4.0]
    """
    if values is None:
        return None
    x = np.asarray(values, dtype=np.float64)
    ok = np.isfinite(x)
    if ok.all():
        return np.unwrap(x) if unwrap else x
    if ok.sum() < 2 or ok.mean() < MIN_FINITE_FRACTION:
        return None
    good = np.unwrap(x[ok]) if unwrap else x[ok]
    return np.asarray(np.interp(time_s, time_s[ok], good))


def samples_per_rev(n_time_per_rev: float, n_pistons: int) -> int:
    """Angle-grid size: ``n_pistons * 2**m``, at least the time samples per revolution.

    Parameters
    ----------
    n_time_per_rev : float
        Largest number of time samples per revolution in the record. [-]
    n_pistons : int
        Number of pistons ``k``. [-]

    Returns
    -------
    int
        Samples per revolution of the angle grid. [-]

    Examples
    --------
    >>> samples_per_rev(289.4, 7)
    448
    """
    need = max(float(n_time_per_rev), 8.0 * n_pistons)
    m = max(0, math.ceil(math.log2(need / n_pistons)))
    n = n_pistons * 2**m
    while n > MAX_SAMPLES_PER_REV and m > 0:
        m -= 1
        n = n_pistons * 2**m
    return int(n)


def order_spectrum(
    angle_rad: FloatArray,
    values: FloatArray,
    *,
    n_pistons: int = 7,
    max_order: int | None = None,
    n_time_per_rev: float | None = None,
) -> OrderSpectrum | None:
    """Order spectrum of a signal over a window of monotonic shaft angle.

    Parameters
    ----------
    angle_rad : ndarray
        Continuous shaft angle over the window, monotonic (either direction). [rad]
    values : ndarray
        Channel samples at the same instants (NaN samples are dropped), channel unit.
    n_pistons : int
        Number of pistons ``k``, which sets the aliasing-safe grid. [-]
    max_order : int or None
        Highest order kept; default the grid's Nyquist order minus one. [-]
    n_time_per_rev : float or None
        Largest number of time samples per revolution (default from ``angle_rad``). [-]

    Returns
    -------
    OrderSpectrum or None
        ``None`` when fewer than ``MIN_REVOLUTIONS`` whole revolutions are available.

    Notes
    -----
    SA over ``M`` revolutions (``001_5fed4d758220a839.txt`` section 3.5). With ``X_l[o]`` the
    FFT of revolution ``l`` normalised by ``N``, the SA bin is ``Xbar[o] = mean_l X_l[o]``, the
    single-sided amplitude ``A_o = 2 |Xbar[o]|`` and the debiased mean-square power

    .. math::
        P_o = 2 \\left(|\\bar X_o|^2
              - \\frac{1}{M(M-1)} \\sum_l |X_{l,o} - \\bar X_o|^2\\right)

    Examples
    --------
    >>> th = np.linspace(0.0, 20 * np.pi, 4001)
    >>> sp = order_spectrum(th, 3.0 + np.sin(7 * th), max_order=14)
    >>> round(float(sp.amplitude[7]), 6), sp.n_revolutions  # 10 turns, one for detrending
    (1.0, 9)
    """
    th = np.asarray(angle_rad, dtype=np.float64)
    x = np.asarray(values, dtype=np.float64)
    ok = np.isfinite(th) & np.isfinite(x)
    th, x = th[ok], x[ok]
    if th.size < 8:
        return None
    if th[-1] < th[0]:
        th = -th
    # keep strictly increasing samples only (quantised encoders repeat, jitter steps back)
    keep = th > np.concatenate(([-np.inf], np.maximum.accumulate(th)[:-1]))
    th, x = th[keep], x[keep]
    span = th[-1] - th[0]
    whole = int(span // (2.0 * math.pi))
    m_rev = whole - 1  # one revolution is spent on the detrending baseline
    if m_rev < MIN_REVOLUTIONS:
        return None
    if n_time_per_rev is None:
        n_time_per_rev = th.size / (span / (2.0 * math.pi))
    n = samples_per_rev(n_time_per_rev, n_pistons)
    _, y = _angle_grid(th, x, n, whole)
    level = float(np.mean(y[:-1]))  # mean over the whole revolutions
    blocks = _detrended(y, n)[: m_rev * n].reshape(m_rev, n)
    spec = np.fft.rfft(blocks, axis=1) / n
    mean = spec.mean(axis=0)
    mean[0] = level
    scatter = np.sum(np.abs(spec - mean) ** 2, axis=0) / (m_rev - 1)
    top = n // 2 - 1 if max_order is None else min(int(max_order), n // 2 - 1)
    mean, scatter = mean[: top + 1], scatter[: top + 1]
    amp = 2.0 * np.abs(mean)
    amp[0] = abs(mean[0].real)
    noise = 2.0 * scatter / m_rev
    power = 2.0 * np.abs(mean) ** 2 - noise
    power[0] = mean[0].real ** 2
    noise[0] = scatter[0] / m_rev
    # waveform: orders whose SA amplitude stands out of the bin's residual noise, evaluated
    # on an 8x finer grid so that the sampled extremes are the waveform's extremes
    keep = np.abs(mean) ** 2 > SIGNIFICANCE**2 * scatter / m_rev
    keep[0] = True
    n_out = min(8 * n, 1 << 16)
    full = np.zeros(n_out // 2 + 1, dtype=np.complex128)
    full[: top + 1] = np.where(keep, mean, 0.0)
    waveform = np.fft.irfft(full * n_out, n_out)
    return OrderSpectrum(
        orders=np.arange(top + 1, dtype=np.float64),
        amplitude=amp,
        power=power,
        noise_power=noise,
        waveform=waveform,
        n_revolutions=m_rev,
        samples_per_rev=n,
    )


def _detrended(y: FloatArray, n: int) -> FloatArray:
    """``y`` minus its one-revolution moving mean (trapezoidal, centred; ``n`` even).

    The trapezoidal mean over exactly one period is zero for every shaft order 1..n-1, so
    the periodic content passes unchanged, while a trend (pressure building up, speed-dependent
    level) is removed; left in, a trend would read as a sawtooth with power at every order and
    fake an asymmetry. Returns ``len(y) - n`` samples, centred on ``y[n//2 : -n//2]``.
    """
    h = n // 2
    c = np.concatenate(([0.0], np.cumsum(y)))
    i = np.arange(h, y.size - h)
    window_sum = c[i + h + 1] - c[i - h] - 0.5 * (y[i - h] + y[i + h])
    out: FloatArray = y[i] - window_sum / n
    return out


def asymmetry_ratio(spectrum: OrderSpectrum, n_pistons: int, max_order: int) -> float:
    """Share of the AC order power outside the multiples of the piston count.

    Parameters
    ----------
    spectrum : OrderSpectrum
        Order spectrum with at least ``max_order`` orders.
    n_pistons : int
        Number of pistons ``k``. [-]
    max_order : int
        Highest order summed. [-]

    Returns
    -------
    float
        ``sum_{o not multiple of k} P_o / sum_{o >= 1} P_o`` over orders 1..``max_order``,
        clipped to [0, 1]; NaN when the spectrum is shorter than ``k`` orders or its AC
        power does not exceed the residual noise power of the SA (a constant signal). [-]

    Notes
    -----
    A symmetric ``k``-piston pump delivers a flow periodic in ``2 pi / k`` of shaft angle: only
    orders ``k, 2k, ...`` are present. A piston whose leakage differs from the others (bore
    wear, ``003_d91e7a90c08e2f43.txt`` 3.2 and Fig. 7) breaks that symmetry and adds orders
    that are not multiples of ``k``.

    Examples
    --------
    >>> th = np.linspace(0.0, 40 * np.pi, 8001)
    >>> sp = order_spectrum(th, np.sin(7 * th) + 0.5 * np.sin(th))
    >>> round(asymmetry_ratio(sp, 7, 21), 4)  # 0.25 / (0.25 + 1)
    0.2
    """
    top = min(int(max_order), int(spectrum.orders[-1]))
    if top < n_pistons:
        return math.nan
    p = spectrum.power[1 : top + 1]
    o = np.arange(1, top + 1)
    total = float(np.sum(p))
    if not total > float(np.sum(spectrum.noise_power[1 : top + 1])):
        return math.nan  # no periodic content above the residual noise: ratio undefined
    non_k = float(np.sum(p[o % n_pistons != 0]))
    return min(max(non_k / total, 0.0), 1.0)


def ripple_rate(spectrum: OrderSpectrum) -> float:
    """Ripple rate of the synchronously averaged waveform (``002_32ae803d20fa2a0a.txt`` eq. 14).

    Parameters
    ----------
    spectrum : OrderSpectrum
        Order spectrum whose ``waveform`` is one revolution of the SA.

    Returns
    -------
    float
        ``(max - min) / max |x|`` of the SA waveform; NaN for an all-zero waveform. [-]

    Notes
    -----
    Eq. (14) in ``002``: :math:`\\sigma = \\Delta Q / Q_{max} = (Q_{max} - Q_{min}) / Q_{max}`.
    Computed on the SA waveform (orders significant above their residual noise) so that
    uncorrelated sensor noise, which would inflate a raw max - min, is averaged out and
    filtered.

    Examples
    --------
    >>> th = np.linspace(0.0, 40 * np.pi, 8001)
    >>> round(ripple_rate(order_spectrum(th, 10.0 + 0.5 * np.sin(7 * th))), 4)  # 1 / 10.5
    0.0952
    """
    w = spectrum.waveform
    top = float(np.max(np.abs(w)))
    if not top > 0.0:
        return math.nan
    return float((np.max(w) - np.min(w)) / top)


def run_order_spectrum(
    run: Run,
    channel: str,
    *,
    n_pistons: int | None = None,
    start_fraction: float = 0.5,
    max_order: int | None = None,
) -> OrderSpectrum | None:
    """Order spectrum of one channel of a Run over its last part (plots, quick looks).

    The window is ``t >= t0 + start_fraction (t1 - t0)``; the shaft angle comes from
    ``shaft_angle_rad`` (unwrapped) or integrated ``shaft_speed_rad_s``
    (:func:`shaft_angle_rad`), and the spectrum is :func:`order_spectrum` (synchronous
    average, noise-debiased), the same code the indicators use.

    Parameters
    ----------
    run : Run
        Run with the channel and a shaft angle or speed.
    channel : str
        Channel to analyse.
    n_pistons : int or None
        Piston count (default ``run.meta["n_pistons"]``, else 7). [-]
    start_fraction : float
        Start of the window as a fraction of the run's duration. [-]
    max_order : int or None
        Highest order kept. [-]

    Returns
    -------
    OrderSpectrum or None
        ``None`` when the channel or a shaft angle is missing, the shaft turns the wrong way
        through the window, or fewer than ``MIN_REVOLUTIONS`` whole revolutions remain.

    Examples
    --------
    >>> import pandas as pd
    >>> t = np.arange(4000) / 4000.0
    >>> th = 2 * np.pi * 20.0 * t
    >>> run = Run(pd.DataFrame({"time_s": t, "shaft_angle_rad": np.mod(th, 2 * np.pi),
    ...                         "q_a_m3_s": 1e-4 + 1e-5 * np.sin(7 * th)}), {})
    >>> sp = run_order_spectrum(run, "q_a_m3_s")
    >>> round(float(sp.amplitude[7]), 9), sp.n_revolutions
    (1e-05, 8)
    """
    if channel not in run.channels or run.time_s.size < 8:
        return None
    t = run.time_s
    has = set(run.channels)
    angle = shaft_angle_rad(
        t,
        run["shaft_angle_rad"] if "shaft_angle_rad" in has else None,
        run["shaft_speed_rad_s"] if "shaft_speed_rad_s" in has else None,
    )
    if angle is None:
        return None
    win = t >= t[0] + float(start_fraction) * (t[-1] - t[0])
    th, x = angle[win], run[channel][win]
    if th.size < 8 or not np.all(np.diff(th) * (th[-1] - th[0]) >= 0.0):
        return None
    k = int(run.meta.get("n_pistons", 7)) if n_pistons is None else int(n_pistons)
    return order_spectrum(th, x, n_pistons=k, max_order=max_order)


def _angle_grid(th: FloatArray, x: FloatArray, n: int, whole: int) -> tuple[FloatArray, FloatArray]:
    """``x`` resampled (cubic spline) onto ``whole * n + 1`` uniform angles from ``th[0]``.

    The one angle-domain resampling of pumpfdi: order spectra, synchronous averages and the
    envelope order spectra of :mod:`pumpfdi.analysis.spectra` all go through it.
    """
    from scipy.interpolate import CubicSpline

    grid = th[0] + (2.0 * math.pi / n) * np.arange(whole * n + 1)
    return grid, np.asarray(CubicSpline(th, x)(grid))


def _increasing(angle_rad: FloatArray, values: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Finite samples with a strictly increasing angle (a reversed record is negated)."""
    th = np.asarray(angle_rad, dtype=np.float64)
    x = np.asarray(values, dtype=np.float64)
    ok = np.isfinite(th) & np.isfinite(x)
    th, x = th[ok], x[ok]
    if th.size and th[-1] < th[0]:
        th = -th
    keep = th > np.concatenate(([-np.inf], np.maximum.accumulate(th)[:-1]))
    return th[keep], x[keep]


def angle_resample(
    angle_rad: FloatArray, values: FloatArray, n_per_rev: int
) -> tuple[FloatArray, FloatArray]:
    """A signal resampled to uniform shaft angle over its whole revolutions.

    Parameters
    ----------
    angle_rad : ndarray
        Continuous shaft angle, monotonic (either direction). [rad]
    values : ndarray
        Samples at the same instants (NaN dropped), channel unit.
    n_per_rev : int
        Angle samples per revolution of the grid. [-]

    Returns
    -------
    tuple of ndarray
        ``(angle_rad, values)`` on the uniform grid, ``whole * n_per_rev`` samples
        (the last, closing sample of the spline grid dropped); empty arrays when the record
        spans less than one revolution.

    Examples
    --------
    >>> th = np.linspace(0.0, 4 * np.pi, 801)
    >>> g, y = angle_resample(th, np.cos(th), 8)
    >>> g.size, round(float(y[2]), 6)
    (16, 0.0)
    """
    th, x = _increasing(angle_rad, values)
    if th.size < 4:
        return np.empty(0), np.empty(0)
    whole = int((th[-1] - th[0]) // (2.0 * math.pi))
    if whole < 1:
        return np.empty(0), np.empty(0)
    grid, y = _angle_grid(th, x, int(n_per_rev), whole)
    return grid[:-1], y[:-1]


@dataclass(frozen=True)
class SynchronousAverage:
    """Time-synchronous average (TSA) of a signal over whole shaft revolutions.

    Attributes
    ----------
    waveform : ndarray
        One revolution of the average, ``samples_per_rev`` samples from ``start_angle_rad``,
        channel unit.
    n_revolutions : int
        Revolutions averaged. [-]
    samples_per_rev : int
        Angle samples per revolution. [-]
    start_angle_rad : float
        Shaft angle of the first sample (modulo a turn, of the input's angle). [rad]
    """

    waveform: FloatArray
    n_revolutions: int
    samples_per_rev: int
    start_angle_rad: float

    def at(self, angle_rad: FloatArray) -> FloatArray:
        """The average evaluated at any shaft angles (periodic linear interpolation)."""
        n = self.samples_per_rev
        pos = (np.asarray(angle_rad, dtype=np.float64) - self.start_angle_rad) * n / (2 * math.pi)
        pos = np.mod(pos, n)
        i0 = np.floor(pos).astype(np.int64)
        frac = pos - i0
        w = self.waveform
        return np.asarray(w[i0 % n] * (1.0 - frac) + w[(i0 + 1) % n] * frac)


def synchronous_average(
    angle_rad: FloatArray,
    values: FloatArray,
    *,
    n_pistons: int = 7,
    n_per_rev: int | None = None,
) -> SynchronousAverage | None:
    """Time-synchronous average over whole revolutions (``001_5fed4d758220a839.txt`` 3.5).

    Parameters
    ----------
    angle_rad : ndarray
        Continuous shaft angle, monotonic (either direction). [rad]
    values : ndarray
        Samples at the same instants, channel unit.
    n_pistons : int
        Piston count ``k`` of the aliasing-safe grid (:func:`samples_per_rev`). [-]
    n_per_rev : int or None
        Grid size; default :func:`samples_per_rev` of the time samples per revolution. [-]

    Returns
    -------
    SynchronousAverage or None
        ``None`` for fewer than one whole revolution.

    Notes
    -----
    ``m_p(theta) = 1/M sum_{l=0}^{M-1} p(theta + l Theta)`` (``001`` eq. in sec. 3.5) on the
    angle grid of :func:`angle_resample`; content not synchronous with the shaft (bearing
    defect impacts, noise) averages towards zero as ``1/sqrt(M)``.

    Examples
    --------
    >>> th = np.linspace(0.0, 40 * np.pi, 20001)
    >>> tsa = synchronous_average(th, np.sin(3 * th), n_per_rev=64)
    >>> tsa.n_revolutions, round(float(np.max(tsa.waveform)), 3)
    (20, 1.0)
    """
    th, x = _increasing(angle_rad, values)
    if th.size < 4:
        return None
    span = th[-1] - th[0]
    if n_per_rev is None:
        n_per_rev = samples_per_rev(th.size / (span / (2 * math.pi)), n_pistons)
    n = int(n_per_rev)
    grid, y = angle_resample(th, x, n)
    if y.size < n:
        return None
    m = y.size // n
    return SynchronousAverage(
        waveform=y[: m * n].reshape(m, n).mean(axis=0),
        n_revolutions=m,
        samples_per_rev=n,
        start_angle_rad=float(grid[0]),
    )


def synchronous_residual(
    angle_rad: FloatArray, values: FloatArray, tsa: SynchronousAverage
) -> FloatArray:
    """The signal minus its time-synchronous average, at the signal's own samples.

    Parameters
    ----------
    angle_rad : ndarray
        Continuous, increasing shaft angle of the samples (the one the TSA was made from).
        [rad]
    values : ndarray
        Samples, channel unit.
    tsa : SynchronousAverage
        Its average (:func:`synchronous_average`).

    Returns
    -------
    ndarray
        Residual at every sample (the non-synchronous part: noise, bearing impacts).

    Notes
    -----
    The subtraction is done on the angle grid of the TSA, where it is exact, and the residual
    is brought back to the time samples by a cubic spline (the residual is band-limited like
    the signal); interpolating the TSA itself to the samples instead would leave the
    interpolation error of every sharp synchronous feature in the residual.

    Examples
    --------
    >>> th = np.linspace(0.0, 40 * np.pi, 8001)
    >>> x = np.sin(3 * th) + 0.1 * np.sin(2.5 * th)
    >>> r = synchronous_residual(th, x, synchronous_average(th, x, n_per_rev=64))
    >>> bool(np.max(np.abs(r[100:-100] - 0.1 * np.sin(2.5 * th[100:-100]))) < 0.03)
    True
    """
    from scipy.interpolate import CubicSpline

    th = np.asarray(angle_rad, dtype=np.float64)
    x = np.asarray(values, dtype=np.float64)
    n = tsa.samples_per_rev
    grid, y = angle_resample(th, x, n)
    m = y.size // n
    resid = y[: m * n] - np.tile(tsa.waveform, m)
    g = grid[: m * n]
    out = np.asarray(CubicSpline(g, resid)(np.clip(th, g[0], g[-1])))
    outside = (th < g[0]) | (th > g[-1])
    out[outside] = x[outside] - tsa.at(th[outside])
    return out
