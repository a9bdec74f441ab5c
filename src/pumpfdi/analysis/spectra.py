"""Spectra, envelope analysis, spectral kurtosis and A-weighting (shared signal analysis).

One implementation each, used by the vibration indicators (simulated and measured data alike),
the vibroacoustic chain and its plots:

* :func:`amplitude_spectrum`: single-sided amplitude spectrum with window-gain correction;
* :func:`spectral_kurtosis` and :func:`kurtogram_band`: the STFT-based spectral kurtosis of
  Antoni [1]_ and the band where it peaks (the resonance band that impulsive faults excite);
* :func:`band_pass`, :func:`squared_envelope` and :func:`envelope_order_spectrum`: the
  squared-envelope spectrum of a band-passed signal, in shaft orders (resampled to uniform shaft
  angle with the order-tracking grid of :mod:`.orders`), so that defect lines of a bearing stay
  sharp through speed changes ([2]_ sec. 3);
* :func:`a_weighting_db`: the A-weighting of IEC 61672-1 [3]_.

scipy provides the STFT, Butterworth filters and the Hilbert transform (``scipy.signal``).

References
----------
.. [1] J. Antoni, "The spectral kurtosis: a useful tool for characterising non-stationary
   signals," *Mech. Syst. Signal Process.*, vol. 20, no. 2, pp. 282-307, 2006,
   doi: 10.1016/j.ymssp.2004.09.001.
.. [2] R. B. Randall and J. Antoni, "Rolling element bearing diagnostics - A tutorial,"
   *Mech. Syst. Signal Process.*, vol. 25, no. 2, pp. 485-520, 2011,
   doi: 10.1016/j.ymssp.2010.07.017.
.. [3] IEC 61672-1:2013, *Electroacoustics - Sound level meters - Part 1: Specifications*,
   Annex E (analytic frequency weightings).
"""

from __future__ import annotations

from typing import Final

import numpy as np
import numpy.typing as npt

from pumpfdi.analysis.orders import _detrended, angle_resample
from pumpfdi.errors import ConfigError

FloatArray = npt.NDArray[np.float64]

#: STFT window lengths tried by :func:`kurtogram_band` (powers of two; assumed: 2^5..2^10
#: spans bands from fs/32 to fs/1024, resonance widths of housings at 5 % damping).
KURTOGRAM_LEVELS: Final = (32, 64, 128, 256, 512, 1024)

# IEC 61672-1:2013 eq. (E.1)-(E.6): pole frequencies and the 1 kHz normalisation
_F1: Final = 20.598997
_F2: Final = 107.65265
_F3: Final = 737.86223
_F4: Final = 12194.217
_A1000: Final = -2.0


def a_weighting_db(frequency_hz: FloatArray | float) -> FloatArray:
    """A-weighting of IEC 61672-1 in decibels.

    Parameters
    ----------
    frequency_hz : array_like
        Frequencies (> 0). [Hz]

    Returns
    -------
    ndarray
        ``A(f)`` in dB (0 at 1 kHz).

    Notes
    -----
    IEC 61672-1:2013 Annex E, eq. (E.6):

    .. math::
        A(f) = 20 \\log_{10}\\frac{f_4^2 f^4}{(f^2 + f_1^2)\\sqrt{(f^2 + f_2^2)(f^2 + f_3^2)}
               (f^2 + f_4^2)} - A_{1000}

    with ``f1 = 20.60 Hz``, ``f2 = 107.7 Hz``, ``f3 = 737.9 Hz``, ``f4 = 12194 Hz`` and
    ``A1000 = -2.000 dB``.

    Examples
    --------
    >>> [round(float(v), 1) for v in a_weighting_db([100.0, 225.0, 1000.0, 4000.0])]
    [-19.1, -9.7, 0.0, 1.0]
    """
    f = np.asarray(frequency_hz, dtype=np.float64)
    f2 = f * f
    num = _F4**2 * f2 * f2
    den = (f2 + _F1**2) * np.sqrt((f2 + _F2**2) * (f2 + _F3**2)) * (f2 + _F4**2)
    with np.errstate(divide="ignore"):
        return np.asarray(20.0 * np.log10(num / den) - _A1000)


def amplitude_spectrum(
    values: FloatArray, sample_rate_hz: float, *, window: str = "hann"
) -> tuple[FloatArray, FloatArray]:
    """Single-sided amplitude spectrum of a record (window coherent gain corrected).

    Parameters
    ----------
    values : ndarray
        Samples (mean kept), channel unit.
    sample_rate_hz : float
        Sample rate. [Hz]
    window : {"hann", "boxcar"}
        Window; ``boxcar`` is exact for a record of whole periods.

    Returns
    -------
    tuple of ndarray
        ``(frequency_hz, amplitude)``: a sine of amplitude ``A`` on a bin reads ``A``.

    Examples
    --------
    >>> t = np.arange(1000) / 1000.0
    >>> f, a = amplitude_spectrum(2.0 * np.sin(2 * np.pi * 50.0 * t), 1000.0)
    >>> float(f[np.argmax(a)]), round(float(a.max()), 6)
    (50.0, 2.0)
    """
    x = np.asarray(values, dtype=np.float64)
    n = x.size
    if window == "hann":
        w = np.hanning(n + 1)[:-1] if n > 1 else np.ones(n)
    elif window == "boxcar":
        w = np.ones(n)
    else:
        raise ConfigError(f"window: {window!r} is not 'hann' or 'boxcar'")
    spec = np.abs(np.fft.rfft(x * w)) / max(float(w.sum()), 1e-300)
    spec[1:] *= 2.0
    if n % 2 == 0 and n > 0:
        spec[-1] /= 2.0
    return np.asarray(np.fft.rfftfreq(n, 1.0 / sample_rate_hz), dtype=np.float64), spec


def spectral_kurtosis(
    values: FloatArray, sample_rate_hz: float, n_per_segment: int
) -> tuple[FloatArray, FloatArray]:
    """STFT-based spectral kurtosis (Antoni [1]_).

    Parameters
    ----------
    values : ndarray
        Samples.
    sample_rate_hz : float
        Sample rate. [Hz]
    n_per_segment : int
        STFT window length (Hann, 75 % overlap). [-]

    Returns
    -------
    tuple of ndarray
        ``(frequency_hz, sk)``: ``SK(f) = <|X|^4> / <|X|^2>^2 - 2``, 0 for stationary
        Gaussian noise, positive where the signal is impulsive.

    Notes
    -----
    [1]_ eq. (8)-(11): the fourth-order normalised cumulant of the complex envelope of each
    STFT bin; ``-2`` removes the Gaussian value of a circular complex variable.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> f, sk = spectral_kurtosis(rng.normal(size=20000), 1000.0, 64)
    >>> bool(abs(float(np.median(sk[2:-2]))) < 0.2)
    True
    """
    from scipy.signal import stft

    x = np.asarray(values, dtype=np.float64)
    n = int(n_per_segment)
    f, _, z = stft(x - x.mean(), fs=sample_rate_hz, window="hann", nperseg=n, noverlap=3 * n // 4)
    p2 = np.mean(np.abs(z) ** 2, axis=1)
    p4 = np.mean(np.abs(z) ** 4, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        sk = np.where(p2 > 0.0, p4 / p2**2 - 2.0, 0.0)
    return np.asarray(f), np.asarray(sk)


def kurtogram_band(
    values: FloatArray,
    sample_rate_hz: float,
    *,
    levels: tuple[int, ...] = KURTOGRAM_LEVELS,
    low_limit_hz: float = 0.0,
    high_limit_hz: float | None = None,
) -> tuple[float, float, float]:
    """The frequency band where the spectral kurtosis peaks (a coarse STFT kurtogram).

    Parameters
    ----------
    values : ndarray
        Samples (the deterministic part best removed first, e.g. the TSA).
    sample_rate_hz : float
        Sample rate. [Hz]
    levels : tuple of int
        STFT window lengths to try. [-]
    low_limit_hz : float
        Lowest admissible band edge (e.g. above the shaft harmonics). [Hz]
    high_limit_hz : float or None
        Highest admissible band edge (default 0.45 fs: below the anti-aliasing roll-off). [Hz]

    Returns
    -------
    tuple of float
        ``(low_hz, high_hz, sk_max)``: the band ``f* -+ fs/N`` (the Hann main lobe) around the
        peak of the level ``N`` with the largest SK, and that SK. [Hz, Hz, -]

    Notes
    -----
    The STFT alternative to the fast kurtogram suggested in [1]_ sec. 5: each window length
    ``N`` is a filter bank of bandwidth about ``2 fs / N``; the (level, bin) of largest SK
    gives the demodulation band of envelope analysis ([2]_ sec. 3.4).

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> fs = 20000.0
    >>> t = np.arange(40000) / fs
    >>> hits = np.zeros_like(t); hits[::400] = 1.0       # 50 impacts/s
    >>> ring = np.exp(-800 * t[:200]) * np.sin(2 * np.pi * 4000.0 * t[:200])
    >>> x = np.convolve(hits, ring)[: t.size] + 0.3 * rng.normal(size=t.size)
    >>> lo, hi, sk = kurtogram_band(x, fs)
    >>> bool(lo < 4000.0 < hi), bool(sk > 1.0)
    (True, True)
    """
    bands = kurtogram_bands(
        values, sample_rate_hz, levels=levels, low_limit_hz=low_limit_hz,
        high_limit_hz=high_limit_hz,
    )  # fmt: skip
    return max(bands, key=lambda b: b[2])


def kurtogram_bands(
    values: FloatArray,
    sample_rate_hz: float,
    *,
    levels: tuple[int, ...] = KURTOGRAM_LEVELS,
    low_limit_hz: float = 0.0,
    high_limit_hz: float | None = None,
) -> list[tuple[float, float, float]]:
    """The band of largest spectral kurtosis at each STFT window length (see
    :func:`kurtogram_band`).

    Parameters
    ----------
    values : ndarray
        Samples.
    sample_rate_hz : float
        Sample rate. [Hz]
    levels : tuple of int
        STFT window lengths to try. [-]
    low_limit_hz : float
        Lowest admissible band edge. [Hz]
    high_limit_hz : float or None
        Highest admissible band edge (default 0.45 fs). [Hz]

    Returns
    -------
    list of tuple
        ``(low_hz, high_hz, sk)`` per usable level. [Hz, Hz, -]

    Raises
    ------
    ConfigError
        No level fits the record and the limits.
    """
    x = np.asarray(values, dtype=np.float64)
    top = 0.45 * sample_rate_hz if high_limit_hz is None else float(high_limit_hz)
    out = []
    for n in levels:
        if n * 4 > x.size:
            continue
        f, sk = spectral_kurtosis(x, sample_rate_hz, n)
        half = sample_rate_hz / n
        ok = (f - half >= low_limit_hz) & (f + half <= top) & (f > 0)
        if not ok.any():
            continue
        i = int(np.argmax(np.where(ok, sk, -np.inf)))
        out.append((float(f[i] - half), float(f[i] + half), float(sk[i])))
    if not out:
        raise ConfigError(
            f"kurtogram: record of {x.size} samples too short for any band between "
            f"{low_limit_hz:.6g} and {top:.6g} Hz"
        )
    return out


def band_pass(
    values: FloatArray, sample_rate_hz: float, low_hz: float, high_hz: float, order: int = 4
) -> FloatArray:
    """Zero-phase Butterworth band-pass (high-pass when ``low_hz`` is 0, low-pass when
    ``high_hz`` reaches Nyquist).

    Parameters
    ----------
    values : ndarray
        Samples.
    sample_rate_hz : float
        Sample rate. [Hz]
    low_hz : float
        Lower -3 dB edge (0: none). [Hz]
    high_hz : float
        Upper -3 dB edge (>= Nyquist: none). [Hz]
    order : int
        Filter order per edge. [-]

    Returns
    -------
    ndarray
        The filtered samples.

    Examples
    --------
    >>> t = np.arange(2000) / 1000.0
    >>> y = band_pass(np.sin(2 * np.pi * 5 * t) + np.sin(2 * np.pi * 200 * t), 1000.0, 100, 300)
    >>> round(float(np.std(y[500:-500]) * np.sqrt(2)), 2)
    1.0
    """
    from scipy.signal import butter, sosfiltfilt

    nyq = 0.5 * sample_rate_hz
    x = np.asarray(values, dtype=np.float64)
    lo = float(low_hz) / nyq
    hi = float(high_hz) / nyq
    if lo <= 0.0 and hi >= 1.0:
        return x.copy()
    if lo <= 0.0:
        sos = butter(order, hi, btype="lowpass", output="sos")
    elif hi >= 1.0:
        sos = butter(order, lo, btype="highpass", output="sos")
    else:
        if not lo < hi:
            raise ConfigError(f"band: low edge {low_hz} Hz must be below high edge {high_hz} Hz")
        sos = butter(order, [lo, hi], btype="bandpass", output="sos")
    return np.asarray(sosfiltfilt(sos, x))


def squared_envelope(values: FloatArray) -> FloatArray:
    """Squared envelope ``|x + j H[x]|^2`` of a (band-passed) signal.

    Parameters
    ----------
    values : ndarray
        Samples.

    Returns
    -------
    ndarray
        Squared magnitude of the analytic signal.

    Notes
    -----
    [2]_ sec. 3.3: the squared envelope spectrum (SES) of the resonance band shows the
    repetition frequency of the impacts and their modulation.

    Examples
    --------
    >>> t = np.arange(1000) / 1000.0
    >>> e = squared_envelope(np.cos(2 * np.pi * 100 * t))
    >>> round(float(np.median(e)), 6)
    1.0
    """
    from scipy.signal import hilbert

    z = hilbert(np.asarray(values, dtype=np.float64))
    return np.asarray(np.abs(z) ** 2)


def envelope_order_spectrum(
    angle_rad: FloatArray, envelope: FloatArray, *, n_per_rev: int, detrend: bool = False
) -> tuple[FloatArray, FloatArray, int]:
    """Power spectrum of a squared envelope in shaft orders (resampled to uniform angle).

    Parameters
    ----------
    angle_rad : ndarray
        Continuous shaft angle at the envelope's samples. [rad]
    envelope : ndarray
        Squared envelope (:func:`squared_envelope`).
    n_per_rev : int
        Angle samples per revolution (at least the envelope's time samples per rev; rounded
        up to even). [-]
    detrend : bool
        Subtract the one-revolution moving mean first (removes level drift; attenuates the
        orders below 1, e.g. the cage frequency, by ``1 - sinc(o)``).

    Returns
    -------
    tuple
        ``(orders, power, n_revolutions)``: orders ``0, 1/M, 2/M, ...`` up to
        ``n_per_rev / 2`` for ``M`` whole revolutions, the mean-removed SES power per bin
        (boxcar window: over ``M`` whole revolutions a defect order ``r`` falls within
        ``1/M`` of a bin), and ``M``.

    Examples
    --------
    >>> th = np.linspace(0.0, 40 * np.pi, 40001)
    >>> o, p, m = envelope_order_spectrum(th, 1.0 + np.cos(3.5 * th), n_per_rev=64)
    >>> m, float(o[np.argmax(p)])
    (20, 3.5)
    """
    n = int(n_per_rev)
    if n % 2:
        n += 1
    _, y = angle_resample(angle_rad, envelope, n)
    if detrend and y.size > 3 * n:
        # drift of the envelope level (a record that is not quite stationary) spreads a
        # continuum over the low orders; the one-revolution moving mean removes it and leaves
        # the whole orders >= 1 (its nulls) untouched
        y = _detrended(y, n)
    m = y.size // n
    if m < 1:
        return np.empty(0), np.empty(0), 0
    y = y[: m * n]
    spec = np.fft.rfft(y - y.mean()) / y.size
    freq = np.asarray(np.fft.rfftfreq(y.size, 1.0 / n_per_rev), dtype=np.float64)
    return freq, np.asarray(np.abs(spec) ** 2, dtype=np.float64), m
