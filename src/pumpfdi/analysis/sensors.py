"""Sensor models: what an instrumented EHA (or a test bench) would record of the true signals.

Shared by every layer that makes or reads measured channels (the prototype's simulated
sensors, the vibroacoustic chain's accelerometers and microphones), so that a simulated
channel is "measured" by one code path.

Each canonical channel has a :class:`SensorSpec`: its own sample rate (zero-order hold of the
simulated signal, at most the run's rate), additive white Gaussian noise, a constant bias and a
quantisation step, all in the channel's SI unit. Noise is drawn from a
:class:`numpy.random.Generator` seeded per run, so a run is reproducible from its seed; the
noise-free signals are kept as the Run's ``truth``.

Default specifications (``typical``) follow transducers of the seeds' test rigs: pressure
0.3 % FS accuracy (``000`` Table 3, taken as 3 sigma) over a range sized to the line, as that
rig sizes its outlet sensor 0-400 bar and its inlet sensor 0-10 bar: the power lines 0-400 bar,
the charge side (accumulator and case, at the 50 bar charge) 0-100 bar, flow 0.5 % FS over
40 L/min (``002`` sec. 6, flowmeter precision grade), 16-bit resolution; torque 0.1 % of a
10 N m sensor; speed and angle from a 4096-count motor resolver; fluid temperature 0.1 K.
Chamber pressures are virtual sensors of the model (noise-free).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING, Any, Final

import numpy as np

from pumpfdi.errors import ConfigError

if TYPE_CHECKING:  # the column functions below work without pandas (CLI start-up)
    import pandas as pd


@dataclass(frozen=True)
class SensorSpec:
    """One channel's sensor (values in the channel's SI unit).

    Attributes
    ----------
    noise_std : float
        Standard deviation of additive white noise (0: none). [channel unit]
    bias : float
        Constant offset. [channel unit]
    resolution : float
        Quantisation step (0: none). [channel unit]
    sample_rate_hz : float
        Own sample rate; 0 = the run's rate. Slower sensors hold their last sample. [Hz]
    """

    noise_std: float = 0.0
    bias: float = 0.0
    resolution: float = 0.0
    sample_rate_hz: float = 0.0


_P_FS: Final = 400e5  # power lines: 0-400 bar transducer (000 Table 3, outlet sensor)
#: Charge side (accumulator, case): the same class of transducer sized to the 50 bar charge
#: circuit, 0-100 bar, as 000 Table 3 sizes its inlet sensor (0-10 bar) to the inlet. Assumed
#: range: the next standard range above the charge pressure's 47-53 bar and the relief valves'
#: venting into it. It sets how small an accumulator pre-charge loss a pre-flight check sees:
#: a 0.25 loss is about 15 healthy seed sigmas of ``p_acc_rms_pa`` on it and 3 on a 0-400 bar
#: sensor (docs/diagnosis.md, "Observability").
_P_CHARGE_FS: Final = 100e5
_Q_FS: Final = 40e-3 / 60.0  # 40 L/min (003 sec. II duty)
_ENC: Final = 2.0 * math.pi / 4096.0

#: Typical sensors by channel (patterns: ``p_chamber_*`` stay ideal).
TYPICAL: Final[dict[str, SensorSpec]] = {
    "shaft_angle_rad": SensorSpec(resolution=_ENC),
    "shaft_speed_rad_s": SensorSpec(noise_std=0.5, resolution=0.01),
    "p_a_pa": SensorSpec(noise_std=0.001 * _P_FS, resolution=_P_FS / 65536.0),
    "p_b_pa": SensorSpec(noise_std=0.001 * _P_FS, resolution=_P_FS / 65536.0),
    "p_acc_pa": SensorSpec(noise_std=0.001 * _P_CHARGE_FS, resolution=_P_CHARGE_FS / 65536.0),
    "p_case_pa": SensorSpec(noise_std=0.001 * _P_CHARGE_FS, resolution=_P_CHARGE_FS / 65536.0),
    "q_a_m3_s": SensorSpec(noise_std=0.005 * _Q_FS / 3.0, resolution=_Q_FS / 65536.0),
    "q_b_m3_s": SensorSpec(noise_std=0.005 * _Q_FS / 3.0, resolution=_Q_FS / 65536.0),
    "q_drain_m3_s": SensorSpec(noise_std=0.005 * _Q_FS / 30.0, resolution=_Q_FS / 655360.0),
    "torque_shaft_nm": SensorSpec(noise_std=0.01, resolution=10.0 / 65536.0),
    "temp_fluid_k": SensorSpec(noise_std=0.1, resolution=0.01),
    "jack_pos_m": SensorSpec(noise_std=1e-5, resolution=1e-6),
}
SENSOR_SETS: Final = ("typical", "ideal")


def sensor_specs(
    channels: list[str], base: str = "typical", overrides: Mapping[str, Any] | None = None
) -> dict[str, SensorSpec]:
    """Sensor specification of each channel.

    Parameters
    ----------
    channels : list of str
        Canonical channels of the run (``time_s`` excluded).
    base : {"typical", "ideal"}
        Starting set: realistic transducers or perfect ones.
    overrides : mapping or None
        Channel -> SensorSpec or dict of its fields (e.g. ``{"p_a_pa": {"bias": 3e5}}``).

    Returns
    -------
    dict
        Channel -> SensorSpec.

    Examples
    --------
    >>> specs = sensor_specs(["p_a_pa"], "typical", {"p_a_pa": {"bias": 2e5}})
    >>> specs["p_a_pa"].bias
    200000.0
    """
    if base not in SENSOR_SETS:
        raise ConfigError(f"sensors: unknown sensor set {base!r} (known: {', '.join(SENSOR_SETS)})")
    out = {
        c: (TYPICAL.get(c, SensorSpec()) if base == "typical" else SensorSpec()) for c in channels
    }
    for name, spec in (overrides or {}).items():
        if name not in out:
            raise ConfigError(f"sensors.{name}: not a channel of this run")
        if isinstance(spec, SensorSpec):
            out[name] = spec
            continue
        if not isinstance(spec, Mapping):
            raise ConfigError(f"sensors.{name}: must be a SensorSpec or a mapping of its fields")
        fields_ = set(asdict(SensorSpec()))
        bad = set(spec) - fields_
        if bad:
            raise ConfigError(
                f"sensors.{name}.{sorted(bad)[0]}: unknown (known: {sorted(fields_)})"
            )
        try:
            out[name] = replace(out[name], **{k: float(v) for k, v in spec.items()})
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"sensors.{name}: {exc}") from exc
    for name, sp in out.items():
        vals = (sp.noise_std, sp.bias, sp.resolution, sp.sample_rate_hz)
        if not all(math.isfinite(v) for v in vals) or min(sp.noise_std, sp.resolution) < 0:
            raise ConfigError(f"sensors.{name}: noise_std and resolution must be finite and >= 0")
    return out


def measure(truth: pd.DataFrame, specs: Mapping[str, SensorSpec], seed: int) -> pd.DataFrame:
    """Apply the sensor models to a noise-free table.

    Parameters
    ----------
    truth : pandas.DataFrame
        ``time_s`` plus channels, noise-free.
    specs : mapping
        Channel -> SensorSpec (channels absent here are copied unchanged).
    seed : int
        Seed of the noise generator. [-]

    Returns
    -------
    pandas.DataFrame
        The measured table, same columns and index.
    """
    import pandas as pd

    cols = {str(name): truth[name].to_numpy() for name in truth.columns}
    return pd.DataFrame(measure_columns(cols, specs, seed), columns=list(truth.columns))


def measure_columns(
    truth: Mapping[str, np.ndarray], specs: Mapping[str, SensorSpec], seed: int
) -> dict[str, np.ndarray]:
    """:func:`measure` on one array per channel (``time_s`` first), without pandas.

    Parameters
    ----------
    truth : mapping
        ``time_s`` plus channels, noise-free.
    specs : mapping
        Channel -> SensorSpec (channels absent here are copied unchanged).
    seed : int
        Seed of the noise generator. [-]

    Returns
    -------
    dict
        The measured channels, same names and order (new arrays).
    """
    rng = np.random.default_rng(seed)
    t = np.asarray(truth["time_s"])
    out = {"time_s": t}
    for name in truth:
        if name == "time_s":
            continue
        x = np.asarray(truth[name], dtype=np.float64).copy()
        sp = specs.get(name)
        if sp is not None:
            if sp.sample_rate_hz > 0.0 and t.size > 1:
                held = np.floor((t - t[0]) * sp.sample_rate_hz + 1e-9) / sp.sample_rate_hz + t[0]
                idx = np.clip(np.searchsorted(t, held, side="left"), 0, t.size - 1)
                x = x[idx]
            x = x + sp.bias
            if sp.noise_std > 0.0:
                x = x + rng.normal(0.0, sp.noise_std, size=x.size)
            if sp.resolution > 0.0:
                x = np.round(x / sp.resolution) * sp.resolution
        out[name] = x
    return out


#: Channels that are sampled, not low-pass filtered, by :func:`antialias_decimate` (an
#: encoder count is picked at the sample instant; filtering a wrapped angle would smear the wrap).
PICKED_CHANNELS: Final = frozenset({"shaft_angle_rad"})


def antialias_decimate(table: pd.DataFrame, q: int, n: int | None = None) -> pd.DataFrame:
    """Anti-aliasing low-pass filter and decimation by ``q`` of every analog channel.

    Parameters
    ----------
    table : pandas.DataFrame
        ``time_s`` plus channels sampled at ``q`` times the output rate.
    q : int
        Decimation factor (oversampling of the acquisition chain). [-]
    n : int or None
        Number of output samples kept (default all). [-]

    Returns
    -------
    pandas.DataFrame
        The decimated table, same columns.

    Notes
    -----
    A polyphase FIR (:func:`pumpfdi.analysis.decimate.fir_decimate`, the filter of
    ``scipy.signal.resample_poly``: Kaiser window, half-length of 10 output samples,
    ``padtype="line"``) as the anti-aliasing stage of a data-acquisition chain. The
    channels of :data:`PICKED_CHANNELS` (the wrapped shaft angle) are picked, as an encoder
    is sampled. Zero phase: the filter does not delay the signals.

    Examples
    --------
    >>> import pandas as pd
    >>> t = np.arange(80) / 8000.0
    >>> tab = pd.DataFrame({"time_s": t, "p_a_pa": np.full(80, 2e5)})
    >>> out = antialias_decimate(tab, 8)
    >>> out.shape, round(float(out["p_a_pa"].iloc[3]), 6)
    ((10, 2), 200000.0)
    """
    import pandas as pd

    cols = {str(name): table[name].to_numpy() for name in table.columns}
    return pd.DataFrame(antialias_decimate_columns(cols, q, n), columns=list(table.columns))


def antialias_decimate_columns(
    table: Mapping[str, np.ndarray], q: int, n: int | None = None
) -> dict[str, np.ndarray]:
    """:func:`antialias_decimate` on one array per channel (``time_s`` first), without pandas.

    Parameters
    ----------
    table : mapping
        ``time_s`` plus channels sampled at ``q`` times the output rate.
    q : int
        Decimation factor (oversampling of the acquisition chain). [-]
    n : int or None
        Number of output samples kept (default all). [-]

    Returns
    -------
    dict
        The decimated channels, same names and order.
    """
    from pumpfdi.analysis.decimate import fir_decimate

    t = np.asarray(table["time_s"])
    m = t.shape[0] // q if n is None else int(n)
    out = {"time_s": t[::q][:m]}
    for name in table:
        if name == "time_s":
            continue
        x = np.asarray(table[name])
        if name in PICKED_CHANNELS:
            out[name] = x[::q][:m]
        else:
            out[name] = fir_decimate(x, q)[:m]
    return out


def white_noise_std(x: Any) -> float:
    """White-noise standard deviation of a slow signal from its first differences.

    Parameters
    ----------
    x : array-like
        Samples of one channel (NaNs dropped).

    Returns
    -------
    float
        ``median(|diff x|) / (0.6745 sqrt 2)``: the median absolute deviation of the
        differences, which for white noise of standard deviation ``s`` have standard
        deviation ``s sqrt 2`` (Hampel 1974); a slow signal's own change between samples and
        its rare steps barely move the median. NaN with fewer than 3 samples. [unit of x]

    Notes
    -----
    One estimator for every caller: the indicator ``p_acc_rms_pa`` removes the noise from its
    moving mean with it (:mod:`pumpfdi.signatures.indicators`), the diagnosis compares a Run's
    sensor with the library's (:mod:`pumpfdi.diagnosis.sensing`), the calibration weights its
    block means (:mod:`pumpfdi.calibration.targets`).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> round(white_noise_std(50e5 + 1e4 * rng.standard_normal(20000)) / 1e4, 2)
    1.0
    """
    v = np.asarray(x, dtype=np.float64)
    v = v[np.isfinite(v)]
    if v.size < 3:
        return math.nan
    return float(np.median(np.abs(np.diff(v)))) / (0.6745 * math.sqrt(2.0))


def describe(specs: Mapping[str, SensorSpec]) -> dict[str, dict[str, float]]:
    """Sensor specifications as JSON-able metadata."""
    return {k: asdict(v) for k, v in specs.items()}


def band_limit(
    values: np.ndarray, sample_rate_hz: float, low_hz: float, high_hz: float, order: int = 2
) -> np.ndarray:
    """A transducer's own band limits: causal Butterworth high- and low-pass.

    Parameters
    ----------
    values : ndarray
        True signal, uniformly sampled.
    sample_rate_hz : float
        Sample rate. [Hz]
    low_hz : float
        Lower -3 dB corner (0: none; e.g. an IEPE accelerometer's high-pass). [Hz]
    high_hz : float
        Upper -3 dB corner (>= Nyquist: none; e.g. the mounted-resonance roll-off). [Hz]
    order : int
        Order of each edge. [-]

    Returns
    -------
    ndarray
        The signal as the transducer passes it.

    Notes
    -----
    Causal, as the transducer's electro-mechanical response is (``scipy.signal.sosfilt``),
    started in steady state (high-pass: of the record's mean, low-pass: of its first sample) so
    that a record does not begin with a step response (a zero-phase ``filtfilt`` would need a
    record much longer than the high-pass time constant).

    Examples
    --------
    >>> t = np.arange(20000) / 20000.0
    >>> y = band_limit(1.0 + np.sin(2 * np.pi * 200 * t), 20000.0, 1.0, 5000.0)
    >>> round(float(np.std(y[10000:]) * np.sqrt(2)), 2), bool(abs(np.mean(y[10000:])) < 0.05)
    (1.0, True)
    """
    from scipy.signal import butter, sosfilt, sosfilt_zi

    x = np.asarray(values, dtype=np.float64)
    nyq = 0.5 * sample_rate_hz
    if x.size == 0:
        return x.copy()
    y = x
    if low_hz > 0.0:
        sos = butter(order, low_hz / nyq, btype="highpass", output="sos")
        # steady state of the record's mean (the high-pass has long forgotten any start)
        y, _ = sosfilt(sos, y, zi=sosfilt_zi(sos) * float(np.mean(y)))
    if high_hz < nyq:
        sos = butter(order, high_hz / nyq, btype="lowpass", output="sos")
        y, _ = sosfilt(sos, y, zi=sosfilt_zi(sos) * float(y[0]))
    return np.asarray(y if y is not x else x.copy())
