"""Vibration-based fault indicators: one code path for simulated and measured accelerations.

From the ``accel_{point}_{axis}_m_s2`` channels of a Run and its shaft angle (or speed, or a
constant speed given for a measured file), per channel, over the longest one-direction stretch
with ``|speed|`` above 20 % of its maximum, its first 25 % dropped as settling:

* level statistics: RMS, crest factor, kurtosis;
* order analysis (shared :mod:`pumpfdi.analysis.orders`): time-synchronous average over
  revolutions (``001_5fed4d758220a839.txt`` 3.5) and its share of the signal power; the
  noise-debiased order spectrum, the amplitude at the piston-passing order ``k`` and the share
  of synchronous order power outside the multiples of ``k`` (the vibration view of the piston
  asymmetry of ``003_d91e7a90c08e2f43.txt`` Fig. 7);
* envelope analysis of the residual (signal minus TSA: the pump's own harmonics removed),
  band-passed where the spectral kurtosis peaks (or around a mode of the modal set), its
  squared-envelope spectrum in shaft orders (:mod:`pumpfdi.analysis.spectra`; Randall & Antoni
  2011); at the bearing's BPFO, BPFI, BSF and FTF (``run.meta["bearing_*_order"]``) the energy
  share of the lines (harmonics, and shaft/cage sidebands for BPFI/BSF) and a detection
  significance.

The significance of a defect: each of its harmonics is searched within +-(2 % + 1.5 bins) of
its order (slip); its peak ``y`` over the local background mean (median / ln 2 of the bins
within +-20 %: noise bins are exponential) has the false-alarm probability
``p = 1 - (1 - exp(-y))^m`` (``m`` bins searched); the harmonics' ``p`` are combined by
Fisher's method (``-2 sum ln p ~ chi2(2L)``) and the indicator is ``-log10`` of the combined
probability. Lines of different defects coincide (``3 BPFO`` and ``2 BPFI`` when
``BPFO + BPFI`` is the ball count; sidebands of one near harmonics of another), so defects are
explained in turn, in the order of the evidence of their whole line family (harmonics and the
sidebands listed above): each is judged only on its harmonics outside the families (harmonics
with +-4 modulation sidebands: shaft for the races, cage for the balls) of the defects already
detected. Sidebands enter the energy share
only. :data:`DETECTION_SIGNIFICANCE` is the detection threshold.

Channels: a Run made by :func:`pumpfdi.vibro.add_vibration` names its reference channels (the
accelerometer nearest the shaft bearing, ``meta["vibro"]["reference_channels"]``); otherwise all
``accel_*`` channels are read. Over several channels each indicator is the maximum (the worst
channel).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from pumpfdi.analysis.orders import (
    asymmetry_ratio,
    bridged,
    order_spectrum,
    samples_per_rev,
    shaft_angle_rad,
    synchronous_average,
    synchronous_residual,
)
from pumpfdi.analysis.spectra import (
    band_pass,
    envelope_order_spectrum,
    kurtogram_bands,
    squared_envelope,
)
from pumpfdi.errors import ConfigError
from pumpfdi.run import Run

FloatArray = npt.NDArray[np.float64]

#: -log10 of the combined false-alarm probability above which a defect is reported (assumed:
#: 1e-4, so that 4 defects x a few channels of a healthy machine rarely reach it).
DETECTION_SIGNIFICANCE: Final = 4.0
#: First part of the window dropped as settling (assumed: a simulated Run starts from an
#: approximate state; the start-up transient would read as an impact).
SETTLING_FRACTION: Final = 0.25
MOVING_FRACTION: Final = 0.20  # as signatures.indicators: |speed| above 20 % of max (assumed)
SEARCH_FRACTION: Final = 0.02  # slip: lines searched within +-2 % (Randall & Antoni: 1-2 %)
SEARCH_BINS: Final = 1.5
BACKGROUND_FRACTION: Final = 0.20
#: Harmonics searched per defect (BSF: 4 to include 2 BSF and 4 BSF, where ball defects show).
HARMONICS: Final = {"bpfo": 3, "bpfi": 3, "bsf": 4, "ftf": 3}
DEFECTS: Final = ("bpfo", "bpfi", "bsf", "ftf")

#: Lowest envelope band edge as a multiple of the highest defect line searched (assumed: the
#: band starts above every line, so no line leaks into the envelope directly).
BAND_FLOOR_FACTOR: Final = 1.0
#: Below this spectral kurtosis no band is clearly impulsive (overlapping ringing of dense
#: impacts, or none): the whole admissible band is demodulated instead (assumed; SK of
#: Gaussian noise is 0 +- about 0.1 at the kurtogram's frame counts).
SK_MIN: Final = 1.0


_SPEED = "shaft_speed_rad_s|shaft_angle_rad"


def _spec(
    name: str, unit: str, meta: tuple[str, ...], targets: tuple[str, ...], text: str, source: str
) -> dict[str, Any]:
    return {
        "name": name,
        "unit": unit,
        "channels": ("accel_*", _SPEED),
        "meta": meta,
        "targets": targets,
        "definition": text,
        "source": source,
    }


_WIN = (
    "over the longest one-direction stretch with |speed| > 20 % of its maximum (first 25 % "
    "dropped); max over accel_* channels"
)
_BEARING = ("bearing_outer_race", "bearing_inner_race", "bearing_ball")
_ENV = "Randall & Antoni 2011 (doi:10.1016/j.ymssp.2010.07.017) sec. 3; Antoni 2006 (SK)"

#: Registry data of the vibration indicators (joined to pumpfdi.signatures.registry).
INDICATOR_SPECS: Final = (
    _spec(
        "accel_rms_m_s2",
        "m/s2",
        (),
        (*_BEARING, "piston_bore_wear"),
        f"RMS of the acceleration about its mean {_WIN}",
        "000_d20ade2252bb5709.txt 4.4",
    ),
    _spec(
        "accel_crest",
        "-",
        (),
        _BEARING,
        f"max |x - mean| / RMS {_WIN}",
        "Randall & Antoni 2011 sec. 1",
    ),
    _spec(
        "accel_kurtosis",
        "-",
        (),
        _BEARING,
        f"kurtosis E[(x - mean)^4] / var^2 (3 for Gaussian) {_WIN}",
        "Randall & Antoni 2011",
    ),
    _spec(
        "accel_residual_kurtosis",
        "-",
        (),
        _BEARING,
        f"kurtosis of the signal minus its time-synchronous average {_WIN}",
        "001_5fed4d758220a839.txt 3.5 (SA); Randall & Antoni 2011 sec. 3.1",
    ),
    _spec(
        "accel_residual_rms_m_s2",
        "m/s2",
        (),
        _BEARING,
        f"RMS of the signal minus its time-synchronous average (the non-synchronous part: "
        f"bearing impacts, noise) {_WIN}",
        "001_5fed4d758220a839.txt 3.5 (SA); Randall & Antoni 2011 sec. 3.1",
    ),
    _spec(
        "accel_sync_share",
        "-",
        (),
        (*_BEARING, "piston_bore_wear"),
        f"power of the time-synchronous average (noise-debiased) over the signal power {_WIN}",
        "001_5fed4d758220a839.txt 3.5",
    ),
    _spec(
        "accel_order_k_amp_m_s2",
        "m/s2",
        (),
        ("piston_bore_wear",),
        f"amplitude of shaft order k (piston passing) of the SA order spectrum {_WIN}",
        "000_d20ade2252bb5709.txt 3.4 Fig. 7; 003_d91e7a90c08e2f43.txt Fig. 7",
    ),
    _spec(
        "accel_order_asym",
        "-",
        (),
        ("piston_bore_wear",),
        f"share of the synchronous order power 1..3k outside the multiples of k {_WIN}",
        "003_d91e7a90c08e2f43.txt 3.2 Fig. 7 (vibration view)",
    ),
    *(
        _spec(f"env_{d}_{kind}", "-", (f"bearing_{d}_order",), targets, text, _ENV)
        for d, targets in (
            ("bpfo", ("bearing_outer_race",)),
            ("bpfi", ("bearing_inner_race",)),
            ("bsf", ("bearing_ball",)),
            ("ftf", ("bearing_ball",)),
        )
        for kind, text in (
            (
                "sig",
                f"detection significance -log10(p) of the {d.upper()} lines (harmonics"
                f"{' and sidebands' if d in ('bpfi', 'bsf') else ''}) in the squared-envelope "
                f"order spectrum of the TSA residual, band from the spectral kurtosis {_WIN}",
            ),
            (
                "energy",
                f"share of the squared-envelope spectrum power in the {d.upper()} lines "
                f"above the local background, same spectrum {_WIN}",
            ),
        )
    ),
)
NAMES: Final = tuple(s["name"] for s in INDICATOR_SPECS)


@dataclass(frozen=True)
class EnvelopeSpectrum:
    """Squared-envelope order spectrum of one channel (for plots and reports).

    Attributes
    ----------
    orders : ndarray
        Shaft orders. [-]
    power : ndarray
        SES power per bin (channel unit^4).
    band_hz : tuple of float
        Demodulation band. [Hz]
    n_revolutions : int
        Revolutions analysed. [-]
    """

    orders: FloatArray
    power: FloatArray
    band_hz: tuple[float, float]
    n_revolutions: int


def _window(t: FloatArray, theta: FloatArray) -> slice:
    omega = np.gradient(theta, t)
    top = float(np.max(np.abs(omega)))
    if not top > 0.0:
        return slice(0, 0)
    best = slice(0, 0)
    for sign in (1.0, -1.0):
        mask = sign * omega > MOVING_FRACTION * top
        d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
        for a, b in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True):
            if b - a > best.stop - best.start:
                best = slice(int(a), int(b))
    return best


#: Encoder-angle smoothing window, a fraction of a revolution (assumed: 1/8 turn, a local
#: quadratic fit over it follows any realistic speed change).
ANGLE_SMOOTH_REV: Final = 0.125


def _smooth_angle(theta: FloatArray) -> FloatArray:
    """Unwrapped shaft angle smoothed by a local quadratic fit (Savitzky-Golay) over 1/8 rev.

    A quantised encoder angle (4096 counts: 1.5 mrad) is a staircase; resampling to angle on it
    jitters every sample by up to one count, a phase noise that grows with frequency and
    smears the kHz resonance bands of envelope analysis. Exact for constant acceleration.
    """
    from scipy.signal import savgol_filter

    if theta.size < 16:
        return theta
    span = abs(float(theta[-1] - theta[0])) / (2 * math.pi)
    n = int(ANGLE_SMOOTH_REV * theta.size / max(span, 1e-12)) | 1
    n = min(max(n, 5), (theta.size - 1) | 1 if theta.size % 2 == 0 else theta.size)
    if n > theta.size:
        return theta
    return np.asarray(savgol_filter(theta, n, 2))


def _kurt(x: FloatArray) -> float:
    x = x - x.mean()
    v = float(np.mean(x * x))
    return float(np.mean(x**4) / v**2) if v > 0 else math.nan


def _line_stats(
    orders: FloatArray, power: FloatArray, centre: float
) -> tuple[float, float, int, float]:
    """Peak over background, bins searched, window power and background mean of one line.

    A peak that sits on a whole shaft order (within 1.5 bins) while the line's expected order
    does not is the shaft's (the pump's own cyclostationarity modulates the residual at whole
    orders), not the defect's: the line then reads as absent (NaN).
    """
    res = float(orders[1] - orders[0])
    half = SEARCH_FRACTION * centre + SEARCH_BINS * res
    win = (orders >= centre - half) & (orders <= centre + half)
    bg_mask = (np.abs(orders - centre) <= BACKGROUND_FRACTION * centre + 10 * res) & ~win
    bg_mask &= orders > 0
    if not win.any() or bg_mask.sum() < 5:
        return math.nan, math.nan, 0, math.nan
    bg = float(np.median(power[bg_mask])) / math.log(2.0)
    if not bg > 0:
        return math.nan, math.nan, 0, math.nan
    i_peak = int(np.flatnonzero(win)[np.argmax(power[win])])
    at = float(orders[i_peak])
    shaft_bins = SEARCH_BINS * res
    if abs(at - round(at)) <= shaft_bins and abs(centre - round(centre)) > shaft_bins:
        return math.nan, math.nan, 0, math.nan
    peak = float(power[i_peak])
    return peak / bg, float(np.sum(power[win])), int(win.sum()), bg


def defect_lines(defect: str, orders_meta: dict[str, float]) -> list[float]:
    """Orders searched for a defect: harmonics, plus sidebands (BPFI: +-1 shaft order;
    BSF: +-FTF)."""
    r = orders_meta[defect]
    out = []
    for h in range(1, HARMONICS[defect] + 1):
        out.append(h * r)
        if defect == "bpfi":
            out += [h * r - 1.0, h * r + 1.0]
        elif defect == "bsf":
            out += [h * r - orders_meta["ftf"], h * r + orders_meta["ftf"]]
    return [o for o in out if o > 0]


def _half_window(centre: float, res: float) -> float:
    return SEARCH_FRACTION * centre + SEARCH_BINS * res


#: Modulation order of each defect's sideband family (Randall & Antoni 2011 sec. 2.1: inner
#: race by the shaft as it turns through the load zone, rolling elements by the cage; outer
#: race by the shaft when the load or the transmission path turns with it).
MODULATION: Final = {"bpfo": "shaft", "bpfi": "shaft", "bsf": "ftf", "ftf": None}
N_SIDEBANDS: Final = 4


def _family(defect: str, orders_meta: dict[str, float]) -> list[float]:
    """Every line a defect explains: harmonics 0..H+1 with +-1..4 modulation sidebands."""
    r = orders_meta[defect]
    mod = MODULATION[defect]
    step = 0.0 if mod is None else (1.0 if mod == "shaft" else orders_meta["ftf"])
    out = []
    for h in range(0, HARMONICS[defect] + 2):
        for k in range(-N_SIDEBANDS, N_SIDEBANDS + 1):
            c = h * r + k * step
            if c > 0 and (step > 0 or k == 0):
                out.append(c)
    return out


def _defect_values(es: EnvelopeSpectrum, orders_meta: dict[str, float]) -> dict[str, float]:
    o, p = es.orders, es.power
    res = float(o[1] - o[0])
    top = max(max(defect_lines(d, orders_meta)) for d in DEFECTS) * (1 + BACKGROUND_FRACTION)
    total = float(np.sum(p[(o > 0) & (o <= top)]))
    out: dict[str, float] = {}
    stats: dict[str, list[tuple[float, float]]] = {}  # defect -> [(centre, log p)] of harmonics
    family: dict[str, list[tuple[float, float]]] = {}  # harmonics and sidebands
    for d in DEFECTS:
        energy = 0.0
        stats[d], family[d] = [], []
        for centre in defect_lines(d, orders_meta):
            if centre > o[-1] * 0.95:
                continue
            y, wsum, m, bg = _line_stats(o, p, centre)
            if not math.isfinite(y):
                continue
            energy += max(wsum - m * bg, 0.0)
            family[d].append((centre, _log_p_line(y, m)))
            if any(abs(centre - h * orders_meta[d]) < 1e-9 for h in range(1, HARMONICS[d] + 1)):
                stats[d].append(family[d][-1])
        out[f"env_{d}_energy"] = energy / total if total > 0 else math.nan
    # explaining away: defects are taken in the order of the evidence of their whole line
    # family (harmonics and sidebands); each is judged on the harmonics that no defect already
    # detected accounts for (its family: harmonics with +-4 modulation sidebands)
    explained: list[float] = []
    order = sorted(DEFECTS, key=lambda d: _fisher(family[d]), reverse=True)
    for d in order:
        keep = [
            lp for c, lp in stats[d]
            if not any(abs(c - e) <= _half_window(c, res) + _half_window(e, res) for e in explained)
        ]  # fmt: skip
        sig = _fisher([(0.0, lp) for lp in keep]) if keep else math.nan
        out[f"env_{d}_sig"] = sig
        if math.isfinite(sig) and sig > DETECTION_SIGNIFICANCE:
            explained += _family(d, orders_meta)
    return out


def _log_p_line(y: float, m: int) -> float:
    """``ln(1 - (1 - e^-y)^m)``: false-alarm probability of a peak ``y`` times the background
    mean among ``m`` exponential bins (first-order form for large ``y``, no underflow)."""
    if y > 30.0:
        return math.log(m) - y
    return math.log(max(-math.expm1(m * math.log1p(-math.exp(-y))), 1e-300))


def _fisher(lines: list[tuple[float, float]]) -> float:
    """-log10 of Fisher's combined probability of the lines' ``ln p`` (NaN for none)."""
    from scipy.stats import chi2

    if not lines:
        return math.nan
    stat = -2.0 * sum(lp for _, lp in lines)
    k = 2 * len(lines)
    log_sf = float(chi2.logsf(stat, k))
    if not log_sf > -600.0:  # asymptotic tail of chi2: no underflow for strong lines
        log_sf = -0.5 * stat + (0.5 * k - 1.0) * math.log(0.5 * stat) - math.lgamma(0.5 * k)
    return max(-log_sf / math.log(10.0), 0.0)


def candidate_bands(
    residual: FloatArray,
    sample_rate_hz: float,
    *,
    band_hz: tuple[float, float] | str = "sk",
    low_limit_hz: float = 0.0,
    high_limit_hz: float | None = None,
    modal_frequencies_hz: Sequence[float] = (),
) -> list[tuple[float, float]]:
    """Demodulation bands to try: given, ``"sk"`` (the band of largest spectral kurtosis over the
    kurtogram levels; the whole admissible band when no SK reaches :data:`SK_MIN`), or
    ``"modal"`` (+-10 % around each natural frequency of the modal set inside the admissible
    range; each is tried, with a Bonferroni penalty).

    Parameters
    ----------
    residual : ndarray
        Signal minus its TSA.
    sample_rate_hz : float
        Sample rate. [Hz]
    band_hz : (low, high), "sk" or "modal"
        Choice.
    low_limit_hz : float
        Lowest admissible band edge. [Hz]
    high_limit_hz : float or None
        Highest admissible band edge (default 0.45 fs; the sensor's upper band limit when
        known: above it the SK of a rolled-off signal is noise). [Hz]
    modal_frequencies_hz : sequence of float
        Natural frequencies of the structure. [Hz]

    Returns
    -------
    list of (low_hz, high_hz)
        Bands. [Hz]
    """
    fs = float(sample_rate_hz)
    if not isinstance(band_hz, str):
        return [(float(band_hz[0]), float(band_hz[1]))]
    if band_hz not in ("sk", "modal"):
        raise ConfigError(f"band: {band_hz!r} is not 'sk', 'modal' or (low_hz, high_hz)")
    top = 0.45 * fs if high_limit_hz is None else min(float(high_limit_hz), 0.45 * fs)
    modal = [(0.9 * f, 1.1 * f) for f in modal_frequencies_hz
             if low_limit_hz < 0.9 * f and 1.1 * f < top]  # fmt: skip
    if band_hz == "modal":
        if not modal:
            raise ConfigError("band: no modal frequency inside the admissible band")
        return modal
    # the band of largest spectral kurtosis alone: trying every level's band (or the modal
    # bands as well) and keeping the best raised false alarms on simulated healthy Runs, whose
    # residual holds the slow modulation of the pump's harmonics by the circuit transients
    bands = kurtogram_bands(residual, fs, low_limit_hz=low_limit_hz, high_limit_hz=top)
    lo, hi, sk = max(bands, key=lambda b: b[2])
    return [(lo, hi)] if sk >= SK_MIN else [(low_limit_hz, top)]


def envelope_spectrum(
    time_s: FloatArray, angle_rad: FloatArray, residual: FloatArray, band: tuple[float, float]
) -> EnvelopeSpectrum:
    """Squared-envelope order spectrum of a residual signal in one band.

    Parameters
    ----------
    time_s : ndarray
        Uniform time stamps. [s]
    angle_rad : ndarray
        Continuous shaft angle. [rad]
    residual : ndarray
        Signal minus its TSA.
    band : (low, high)
        Demodulation band. [Hz]

    Returns
    -------
    EnvelopeSpectrum
        Orders, power, band, revolutions.
    """
    fs = float((time_s.size - 1) / (time_s[-1] - time_s[0]))
    lo, hi = float(band[0]), float(band[1])
    env = squared_envelope(band_pass(residual, fs, lo, hi))
    span = abs(angle_rad[-1] - angle_rad[0]) / (2 * math.pi)
    n_rev = samples_per_rev(time_s.size / max(span, 1e-12), 1)
    o, p, m = envelope_order_spectrum(angle_rad, env, n_per_rev=n_rev)
    return EnvelopeSpectrum(o, p, (lo, hi), m)


def channel_indicators(
    time_s: FloatArray,
    angle_rad: FloatArray,
    values: FloatArray,
    *,
    n_pistons: int = 7,
    bearing_orders: dict[str, float] | None = None,
    band_hz: tuple[float, float] | str = "sk",
    modal_frequencies_hz: Sequence[float] = (),
    high_limit_hz: float | None = None,
) -> tuple[dict[str, float], EnvelopeSpectrum | None]:
    """Vibration indicators of one acceleration record (the per-channel core).

    Parameters
    ----------
    time_s : ndarray
        Uniform time stamps. [s]
    angle_rad : ndarray
        Continuous shaft angle, monotonic. [rad]
    values : ndarray
        Acceleration. [m/s2]
    n_pistons : int
        Piston count ``k``. [-]
    bearing_orders : dict or None
        ``{"ftf", "bpfo", "bpfi", "bsf"}`` in shaft orders (``None``: no envelope indicators).
    band_hz : (low, high), "sk" or "modal"
        Envelope bands (see :func:`candidate_bands`).
    modal_frequencies_hz : sequence of float
        Natural frequencies for ``band_hz="modal"``. [Hz]
    high_limit_hz : float or None
        Upper edge of the sensor's band (envelope bands stay below it). [Hz]

    Returns
    -------
    tuple
        ``(values, envelope spectrum or None)``; values by name (NaN where not computable).
    """
    out = {n: math.nan for n in NAMES}
    x = np.asarray(values, dtype=np.float64)
    xc = x - x.mean()
    rms = float(np.sqrt(np.mean(xc * xc)))
    out["accel_rms_m_s2"] = rms
    out["accel_crest"] = float(np.max(np.abs(xc)) / rms) if rms > 0 else math.nan
    out["accel_kurtosis"] = _kurt(x)
    k = int(n_pistons)
    sp = order_spectrum(angle_rad, x, n_pistons=k, max_order=3 * k)
    if sp is not None:
        out["accel_order_asym"] = asymmetry_ratio(sp, k, 3 * k)
        out["accel_order_k_amp_m_s2"] = (
            float(sp.amplitude[k]) if sp.amplitude.size > k else math.nan
        )
    span_rev = abs(angle_rad[-1] - angle_rad[0]) / (2 * math.pi)
    grid = samples_per_rev(2.0 * x.size / max(span_rev, 1e-12), k)  # 2x the time density
    tsa = synchronous_average(angle_rad, x, n_pistons=k, n_per_rev=grid)
    es = None
    if tsa is None or tsa.n_revolutions < 2 or angle_rad[-1] < angle_rad[0]:
        return out, None
    resid = synchronous_residual(angle_rad, x, tsa)
    var = float(np.var(x))
    p_tsa = float(np.var(tsa.waveform)) - float(np.var(resid)) / tsa.n_revolutions
    out["accel_sync_share"] = min(max(p_tsa / var, 0.0), 1.0) if var > 0 else math.nan
    out["accel_residual_kurtosis"] = _kurt(resid)
    out["accel_residual_rms_m_s2"] = float(np.std(resid))
    if bearing_orders:
        span = abs(angle_rad[-1] - angle_rad[0])
        f_shaft = span / (2 * math.pi) / (time_s[-1] - time_s[0])
        highest = max(max(defect_lines(d, bearing_orders)) for d in DEFECTS)
        floor = BAND_FLOOR_FACTOR * highest * f_shaft
        fs = float((time_s.size - 1) / (time_s[-1] - time_s[0]))
        bands = candidate_bands(resid, fs, band_hz=band_hz, low_limit_hz=floor,
                                high_limit_hz=high_limit_hz,
                                modal_frequencies_hz=modal_frequencies_hz)  # fmt: skip
        # every candidate band is demodulated; a defect's significance is its best band's,
        # less log10 of the number of bands tried (Bonferroni: the false-alarm rate holds)
        penalty = math.log10(len(bands))
        best: dict[str, tuple[float, float]] = {d: (-math.inf, math.nan) for d in DEFECTS}
        for i, band in enumerate(bands):
            spec = envelope_spectrum(time_s, angle_rad, resid, band)
            es = spec if i == 0 else es  # the largest-SK band, for plots
            vals = _defect_values(spec, bearing_orders)
            for d in DEFECTS:
                sig = vals[f"env_{d}_sig"]
                if math.isfinite(sig) and sig > best[d][0]:
                    best[d] = (sig, vals[f"env_{d}_energy"])
        for d in DEFECTS:
            sig, energy = best[d]
            out[f"env_{d}_sig"] = max(sig - penalty, 0.0) if math.isfinite(sig) else math.nan
            out[f"env_{d}_energy"] = energy
    return out, es


def bearing_orders_of(meta: dict[str, Any]) -> dict[str, float] | None:
    """``{"ftf", "bpfo", "bpfi", "bsf"}`` from ``run.meta["bearing_*_order"]`` (or None)."""
    vals = {d: meta.get(f"bearing_{d}_order") for d in DEFECTS}
    if all(isinstance(v, (int, float)) and v > 0 for v in vals.values()):
        return {d: float(v) for d, v in vals.items()}  # type: ignore[arg-type]
    return None


def accel_channels(run: Run) -> list[str]:
    """The Run's ``accel_*`` channels, sorted."""
    return sorted(c for c in run.channels if c.startswith("accel_"))


def vibration_indicators(
    run: Run,
    *,
    n_pistons: int | None = None,
    band_hz: tuple[float, float] | str = "sk",
    channels: Sequence[str] | None = None,
) -> dict[str, float]:
    """Vibration indicators of a Run (measured channels; any source).

    Parameters
    ----------
    run : Run
        Run with ``accel_*`` channels and a shaft angle or speed; the bearing's defect orders
        in ``run.meta["bearing_*_order"]`` for the envelope indicators
        (:func:`pumpfdi.vibro.with_bearing`).
    n_pistons : int or None
        Piston count (default ``run.meta["n_pistons"]`` or 7). [-]
    band_hz : (low, high), "sk" or "modal"
        Envelope band.
    channels : sequence of str or None
        Accelerometer channels (default: ``run.meta["vibro"]["reference_channels"]``, the
        accelerometer the chain placed nearest the shaft bearing, else all ``accel_*``).

    Returns
    -------
    dict
        Indicator name -> value (max over channels; NaN when not computable).
    """
    out = {n: math.nan for n in NAMES}
    ref = (run.meta.get("vibro") or {}).get("reference_channels")
    if channels is not None:
        chans = list(channels)
    elif ref and all(c in run.channels for c in ref):
        chans = list(ref)  # the chain's accelerometer nearest the shaft bearing
    else:
        chans = accel_channels(run)
    t = run.time_s
    if not chans or t.size < 16:
        return out
    has = set(run.channels)
    theta = shaft_angle_rad(
        t,
        run["shaft_angle_rad"] if "shaft_angle_rad" in has else None,
        run["shaft_speed_rad_s"] if "shaft_speed_rad_s" in has else None,
    )
    if theta is None:
        return out
    theta = _smooth_angle(theta)
    win = _window(t, theta)
    win = slice(win.start + int(SETTLING_FRACTION * (win.stop - win.start)), win.stop)
    if win.stop - win.start < 16:
        return out
    k = int(n_pistons if n_pistons is not None else run.meta.get("n_pistons", 7))
    orders = bearing_orders_of(run.meta)
    vib = run.meta.get("vibro") or {}
    modal_f = vib.get("modal_frequencies_hz", ())
    sensor_bands = (vib.get("sensors") or {}).get("bands_hz") or {}
    for c in chans:
        x = bridged(t, run[c])
        if x is None:
            continue
        vals, _ = channel_indicators(t[win], theta[win], x[win], n_pistons=k,
                                     bearing_orders=orders, band_hz=band_hz,
                                     modal_frequencies_hz=modal_f,
                                     high_limit_hz=(sensor_bands.get(c) or [0, None])[1],
                                     )  # fmt: skip
        for name, v in vals.items():
            if math.isfinite(v) and not (v <= out[name]):
                out[name] = v
    return out


def detected_defects(values: dict[str, float]) -> list[str]:
    """Defects whose significance passes :data:`DETECTION_SIGNIFICANCE` (BPFO, BPFI, BSF;
    FTF alone is reported as a cage line only)."""
    return [d for d in DEFECTS if values.get(f"env_{d}_sig", math.nan) > DETECTION_SIGNIFICANCE]
