"""EKF health-parameter estimation of a Run: ``estimate_health(run, pump) -> HealthEstimate``.

Output contract (stable; the classifier and the report use it):

* ``estimate_health(run, pump, **options) -> HealthEstimate``, any Run (simulated or replayed);
  a Run missing channels uses what is there and lists what it skipped;
* ``HealthEstimate.estimates: dict[str, float]`` and ``.sigmas: dict[str, float]``, keyed by
  :data:`pumpfdi.diagnosis.health.PARAMETER_NAMES` plus ``bulk_modulus_eff_pa`` (SI, unit
  suffixes); ``.nominal`` holds the healthy pump's equivalents at the run's conditions;
* ``.diverged: bool`` and ``.reason: str | None`` (one line): a diverged filter's estimates are
  not a diagnosis;
* ``.to_dict()``: JSON-ready, with the trajectories, NIS statistics, channels and provenance;
* ``health_features(estimate) -> dict[str, float]``: the classifier features
  ``ekf_<name>`` = ``(estimate - nominal) / scale`` for every health parameter (``scale`` the
  nominal value, or for a parameter whose nominal is 0 a physical scale in
  ``HealthEstimate.scales``), plus ``ekf_nis_per_dof`` and ``ekf_diverged``; all parameter
  features NaN when the filter diverged.

The filter (:class:`pumpfdi.diagnosis.ekf.ExtendedKalmanFilter`) runs the mean-value model
(:mod:`pumpfdi.diagnosis.mvm`) between shaft-synchronous window means
(:mod:`pumpfdi.diagnosis.windows`), with the node pressures and the augmented parameters as
state, scaled to order one. Its prior is the healthy pump (the nominal equivalents,
:func:`pumpfdi.diagnosis.health.equivalent_health`) with the spreads of :class:`EkfSettings`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from pumpfdi._version import __version__
from pumpfdi.analysis.sensors import TYPICAL, SensorSpec
from pumpfdi.diagnosis import _mvm_kernel as K
from pumpfdi.diagnosis import health as hp
from pumpfdi.diagnosis.ekf import Belief, ExtendedKalmanFilter, NisSummary, nis_summary
from pumpfdi.diagnosis.mvm import MeanValueModel
from pumpfdi.diagnosis.windows import measurement_windows
from pumpfdi.errors import ConfigError
from pumpfdi.params import ParameterSet
from pumpfdi.prototype.model import ModelOptions
from pumpfdi.run import Run

Array = npt.NDArray[np.float64]

#: Version of the estimator (model equations, windows, settings defaults).
ESTIMATOR_VERSION: Final = "1.0.0"
#: Inputs the estimator cannot do without.
REQUIRED_INPUTS: Final = ("shaft_speed_rad_s",)
#: Citations of the model and filter (recorded in the provenance).
CITATIONS: Final = (
    "003_d91e7a90c08e2f43.txt eq. 3 (gap leakage and friction), eq. 4, eq. 1-2, sec. 3.1",
    "000_d20ade2252bb5709.txt eq. 3 (control volume); 002_32ae803d20fa2a0a.txt eq. 7, 17",
    "H. E. Merritt, Hydraulic Control Systems, Wiley 1967 (capacitance, bulk modulus)",
    "W. E. Wilson, Positive-displacement pumps and fluid motors, 1950 (loss torque model)",
    "D. Simon, Optimal State Estimation, Wiley 2006, sec. 13.2 (EKF); Joseph form",
    "Bar-Shalom, Li, Kirubarajan, Estimation with Applications to Tracking, 2001, 5.4 (NIS)",
)


@dataclass(frozen=True)
class EkfSettings:
    """Tuning of the estimator; every default is an assumption with its reason.

    Attributes
    ----------
    max_window_s : float
        Longest measurement window. Assumed 4 ms: a full piston pitch down to 2100 rpm (the
        pre-flight holds run at 3000-4000 rpm), about twice the 1.5-2 ms line time constant of
        the orifice load. [s]
    window_pitches : int
        Piston pitches per window. [-]
    substep_s : float
        Backward-Euler step of the model between updates; 0 = the run's sample interval. [s]
    prior_rel : float
        Prior standard deviation of conductances, friction and pre-charge, relative to the
        nominal value. Assumed 1: a worn pump may leak several times nominal, the data decide.
        [-]
    leak_area_sigma_m2 : float
        Prior standard deviation of each check-valve leak area. Assumed 0.02 mm2, the area at
        which ``faults/refeed_check_valve_leak.toml`` passes a leak like the pump's own. [m2]
    air_fraction_sigma : float
        Prior standard deviation of the free-air fraction. Assumed 0.01 (0 to 2 % is the
        range of ``faults/fluid_aeration.toml``). [-]
    bias_sigma_pa : float
        Prior standard deviation of the port A sensor offset. Assumed 5 bar, the range of
        ``faults/pressure_sensor_bias.toml``. [Pa]
    accumulator_rel : float
        Prior standard deviation of the accumulator gas capacitance relative to nominal.
        Assumed 0.25 (``faults/accumulator_precharge_loss.toml``'s 50 % pre-charge loss takes
        39 % off it). [-]
    load_area_rel_known : float
        Prior relative standard deviation of a load orifice area given by the run or the
        caller. Assumed 0.25 %: the test restrictor of a pre-flight check is part of the test
        set-up, flow-calibrated like its sensors. The leak of a re-feeding valve on the high
        line and the load orifice carry the same flow from that line (the low line sits at the
        charge pressure), so this prior sets how well a leak is told apart: at 1 % the leak
        estimates came out 13-29 % low (shrunk into the load, docs/validation.md). [-]
    load_area_rel_unknown : float
        The same when the area had to be taken from the shipped pre-flight profile. [-]
    random_walk_rel : float
        Random-walk rate of every parameter: standard deviation per square-root second,
        relative to its prior standard deviation. Assumed 0.01 (health drifts over flights, not
        within a 0.5 s check; a small rate keeps the filter from locking onto a model error).
        [-]
    flow_noise_m3_s : float
        Unmodelled flow at each node (process noise), as a white-noise level over
        ``flow_noise_time_s``. Assumed 1e-6 m3/s: five times the largest revolution-mean flow
        error of the mean-value model against the converged prototype on the nominal
        pre-flight profile (2e-7 m3/s, docs/validation.md), so that the pressure states follow
        their sensors and a model error is not forced into the parameters (the friction
        estimates, which read the pressure states through the torque, need this; tuned on the
        tuning cases of docs/validation.md). [m3/s]
    flow_noise_time_s : float
        Correlation time of that flow error. Assumed 1 ms, a revolution at 4000 rpm. [s]
    model_error : tuple of float
        Standard deviation of the model error of each window mean, in the order of
        :data:`pumpfdi.diagnosis.mvm.MEASUREMENTS`: the rms window-mean error of the
        mean-value model against the converged prototype on the nominal pre-flight profile
        at 40 degC (open loop, seed 11, the +-6000 rpm steps of issue 8: pressures
        0.24 / 0.50 / 0.0034 / 0.0010 bar, flows 2.3 / 3.4 / 2.6 e-7 m3/s; torque 5.4 mN m
        at the prototype's own pressures, the way the filter reads it;
        ``tests/diagnosis/test_mvm.py`` keeps them within 1.5 x). The +-4000 rpm profile
        before gave 0.06 / 0.12 / 0.0016 / 0.0003 bar, 2.2 / 1.9 / 1.5 e-7 m3/s and 2.2 mN m:
        the model's steady line pressure is 0.45 / 1 bar low at the 250 bar steps (0.2-0.4 %),
        the largest windows of the error. [SI]
    pressure_sigma0_pa : float
        Initial standard deviation of the node pressures. Assumed 1 bar. [Pa]
    nis_alpha : float
        Significance level of the NIS bounds. [-]
    nis_window : int
        Updates per sliding NIS window. [-]
    divergence_factor : float
        The filter is declared diverged when a sliding window's mean NIS per dof exceeds this
        many times its chi-square bound. Assumed 10: a consistent filter stays below 1, a
        model that does not fit the data (wrong load, wrong channel map, a fault the model
        cannot represent) exceeds it by orders of magnitude. [-]
    """

    max_window_s: float = 4e-3
    window_pitches: int = 1
    substep_s: float = 0.0
    prior_rel: float = 1.0
    leak_area_sigma_m2: float = 2e-8
    air_fraction_sigma: float = 0.01
    bias_sigma_pa: float = 5e5
    accumulator_rel: float = 0.25
    load_area_rel_known: float = 0.0025
    load_area_rel_unknown: float = 0.3
    random_walk_rel: float = 0.01
    flow_noise_m3_s: float = 1e-6
    flow_noise_time_s: float = 1e-3
    model_error: tuple[float, ...] = (2.4e4, 5.0e4, 340.0, 102.0, 2.3e-7, 3.4e-7, 2.6e-7, 5.4e-3)
    pressure_sigma0_pa: float = 1e5
    nis_alpha: float = 0.01
    nis_window: int = 25
    divergence_factor: float = 10.0
    model_form_rel: tuple[tuple[str, float], ...] = (
        ("drain_a_conductance_m3_s_pa", 0.02),
        ("drain_b_conductance_m3_s_pa", 0.02),
        ("accumulator_capacitance_m3_pa", 0.10),
    )
    model_form_abs: tuple[tuple[str, float], ...] = (
        ("piston_couette_m3_rad", 5e-10),
        ("check_a_leak_area_m2", 2e-9),
        ("check_b_leak_area_m2", 2e-9),
    )

    def __post_init__(self) -> None:
        from pumpfdi.diagnosis.health import PARAMETER_NAMES

        bad = [
            n for n, _ in (*self.model_form_rel, *self.model_form_abs) if n not in PARAMETER_NAMES
        ]
        if bad:
            raise ConfigError(f"EkfSettings.model_form_rel: unknown parameter {bad[0]!r}")
        if len(self.model_error) != K.NZ:
            raise ConfigError(f"EkfSettings.model_error: needs {K.NZ} values")
        for name, value in asdict(self).items():
            if name in ("model_form_rel", "model_form_abs"):
                value = tuple(v for _, v in value)
            vals = value if isinstance(value, tuple) else (value,)
            if any(not math.isfinite(float(v)) or float(v) < 0 for v in vals):
                raise ConfigError(f"EkfSettings.{name}: must be finite and >= 0, got {value!r}")
        if self.max_window_s <= 0 or self.nis_window < 2 or not 0 < self.nis_alpha < 1:
            raise ConfigError("EkfSettings: max_window_s > 0, nis_window >= 2, 0 < nis_alpha < 1")


@dataclass(frozen=True)
class Trajectory:
    """Estimates over time (one row per update).

    Attributes
    ----------
    t_s : ndarray
        Update times. [s]
    names : tuple of str
        Columns: the node pressures then the parameters.
    value : ndarray
        ``(k, len(names))`` posterior estimates. [SI]
    sigma : ndarray
        ``(k, len(names))`` posterior standard deviations. [SI]
    nis : ndarray
        NIS of each update (NaN without channels). [-]
    dof : ndarray
        Channels used at each update. [-]
    """

    t_s: Array
    names: tuple[str, ...]
    value: Array
    sigma: Array
    nis: Array
    dof: npt.NDArray[np.int64]

    def of(self, name: str) -> tuple[Array, Array]:
        """Estimate and sigma of one state over time. [SI]"""
        j = self.names.index(name)
        return self.value[:, j], self.sigma[:, j]


@dataclass(frozen=True)
class HealthEstimate:
    """Result of :func:`estimate_health`.

    Attributes
    ----------
    estimates : dict
        Final estimate of every parameter and ``bulk_modulus_eff_pa``. [SI]
    sigmas : dict
        Their standard deviations: the filter's posterior, with the systematic uncertainties
        of ``EkfSettings.model_form_rel`` and ``model_form_abs`` added in quadrature. [SI]
    nominal : dict
        Equivalents of the healthy pump at the run's conditions (the prior means). [SI]
    scales : dict
        Normalisation of each health parameter in :func:`health_features`. [SI]
    conditions : Conditions
        Reference conditions of the estimates.
    diverged : bool
        The filter failed or its innovations are inconsistent with the model.
    reason : str or None
        One line saying why (``None`` if not diverged).
    nis : NisSummary
        NIS statistics.
    channels_used : tuple of str
        Measured channels that entered at least one update.
    channels_skipped : dict
        Model channel -> why it was not used.
    samples_skipped : dict
        Channel -> non-finite samples left out.
    trajectory : Trajectory
        Estimates over time.
    provenance : dict
        What made it: versions, pump, run, settings, timing.
    sigmas_filter : dict
        The filter's posterior standard deviations alone. [SI]
    points : OperatingPoints or None
        The run's window-mean operating points, over which the friction equivalents are
        projected (pass them to :func:`pumpfdi.diagnosis.health.equivalent_health` to compute
        the equivalents of another parameter set at the same conditions).
    """

    estimates: dict[str, float]
    sigmas: dict[str, float]
    nominal: dict[str, float]
    scales: dict[str, float]
    conditions: hp.Conditions
    diverged: bool
    reason: str | None
    nis: NisSummary
    channels_used: tuple[str, ...]
    channels_skipped: dict[str, str]
    samples_skipped: dict[str, int]
    trajectory: Trajectory = field(repr=False)
    provenance: dict[str, Any] = field(repr=False)
    sigmas_filter: dict[str, float] = field(default_factory=dict, repr=False)
    points: hp.OperatingPoints | None = field(default=None, repr=False)

    def to_dict(self, trajectory: bool = True) -> dict[str, Any]:
        """JSON-ready dict (floats, lists, strings; NaN kept as float NaN).

        Parameters
        ----------
        trajectory : bool
            Include the per-update trajectories of the parameters.

        Returns
        -------
        dict
            ``estimates``, ``sigmas``, ``nominal``, ``scales``, ``conditions``, ``diverged``,
            ``reason``, ``nis``, channel lists, ``provenance`` and, optionally,
            ``trajectory``.
        """
        out: dict[str, Any] = {
            "estimates": dict(self.estimates),
            "sigmas": dict(self.sigmas),
            "sigmas_filter": dict(self.sigmas_filter),
            "nominal": dict(self.nominal),
            "scales": dict(self.scales),
            "conditions": asdict(self.conditions),
            "diverged": bool(self.diverged),
            "reason": self.reason,
            "nis": self.nis.as_dict(),
            "channels_used": list(self.channels_used),
            "channels_skipped": dict(self.channels_skipped),
            "samples_skipped": dict(self.samples_skipped),
            "provenance": dict(self.provenance),
        }
        if trajectory:
            tr = self.trajectory
            out["trajectory"] = {
                "t_s": tr.t_s.tolist(),
                **{
                    n: {"value": tr.value[:, j].tolist(), "sigma": tr.sigma[:, j].tolist()}
                    for j, n in enumerate(tr.names)
                    if n in hp.PARAMETER_NAMES
                },
                "nis": tr.nis.tolist(),
                "dof": tr.dof.tolist(),
            }
        return out


class _ScaledModel:
    """The MVM in scaled coordinates ``z = x / s`` for the filter (StateSpaceModel)."""

    def __init__(self, mvm: MeanValueModel, scale: Array, substep_s: float) -> None:
        self._m = mvm
        self._s = scale
        self._h = substep_s

    @property
    def n_states(self) -> int:
        return K.NX

    @property
    def measurement_names(self) -> tuple[str, ...]:
        return K.MEASUREMENTS

    def transition(self, z: Array, u0: Array, u1: Array, dt_s: float) -> tuple[Array, Array]:
        nsub = max(1, math.ceil(dt_s / self._h - 1e-9))
        x1, phi = self._m.propagate(z * self._s, u0, u1, dt_s, nsub)
        return x1 / self._s, phi * self._s[None, :] / self._s[:, None]

    def measurement(self, z: Array, u: Array) -> tuple[Array, Array]:
        h, hj = self._m.measure(z * self._s, u)
        return h, hj * self._s[None, :]


def _sensor_variance(run: Run, channel: str) -> float:
    """Per-sample noise variance of a channel: the run's sensor specs, else the typical
    transducer of ``pumpfdi.analysis.sensors`` (noise plus quantisation ``q^2/12``)."""
    specs = (run.meta.get("sensors") or {}).get("specs") or {}
    raw = specs.get(channel)
    spec = SensorSpec(**{k: float(v) for k, v in raw.items()}) if raw else TYPICAL.get(channel)
    if spec is None:
        return 0.0
    return float(spec.noise_std**2 + spec.resolution**2 / 12.0)


def _meta_float(meta: Mapping[str, Any], *path: str) -> float | None:
    node: Any = meta
    for key in path:
        if not isinstance(node, Mapping) or key not in node:
            return None
        node = node[key]
    try:
        v = float(node)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _preflight_orifice_m2() -> float:
    from pumpfdi.prototype.profiles import load_profile

    return float(load_profile("preflight").operating_point["orifice_area_m2"])


def estimate_health(
    run: Run,
    pump: ParameterSet,
    *,
    load: str | None = None,
    load_orifice_area_m2: float | None = None,
    temp_k: float | None = None,
    charge_pa: float | None = None,
    settings: EkfSettings | None = None,
    options: ModelOptions | None = None,
) -> HealthEstimate:
    """Estimate the health parameters of the pump that produced a Run.

    Parameters
    ----------
    run : Run
        Simulated or replayed run; needs ``shaft_speed_rad_s`` and at least one other model
        channel (pressures, flows, torque).
    pump : ParameterSet
        The pump's nominal parameter set (its design; the prior is the healthy pump).
    load : {"orifice", "ports"} or None
        Load of the test; default the run's ``meta["load"]``, else ``"orifice"``.
    load_orifice_area_m2 : float or None
        Area of the load orifice; default the run's profile, else the shipped pre-flight
        profile's (with a wide prior). [m2]
    temp_k : float or None
        Fluid temperature when the run has no ``temp_fluid_k`` channel. [K]
    charge_pa : float or None
        Charge pressure of the reference conditions; default the run's metadata, else the
        accumulator (or port B) pressure of the first windows. [Pa]
    settings : EkfSettings or None
        Estimator tuning.
    options : ModelOptions or None
        Prototype modelling choices the model shares.

    Returns
    -------
    HealthEstimate
        Estimates, sigmas, trajectories, NIS statistics, divergence flag and provenance.

    Raises
    ------
    ConfigError
        The run lacks the speed, any model channel, or a temperature; an unsupported load.
    """
    st = settings or EkfSettings()
    wall0 = time.perf_counter()
    meta = run.meta
    if run.time_s.size < 2:
        raise ConfigError("estimate_health: the run has fewer than two samples")
    missing = [c for c in REQUIRED_INPUTS if c not in run.channels]
    if missing:
        raise ConfigError(f"estimate_health: the run has no {', '.join(missing)} (an input)")
    load_name = load or str(meta.get("load") or "orifice")
    if load_name not in ("orifice", "ports"):
        raise ConfigError(
            f"estimate_health: load {load_name!r} is not in the mean-value model (orifice, ports)"
        )
    present = [c for c in K.MEASUREMENTS if c in run.channels]
    skipped: dict[str, str] = {c: "not in the run" for c in K.MEASUREMENTS if c not in present}
    if not present:
        raise ConfigError(
            f"estimate_health: the run has none of the model channels {', '.join(K.MEASUREMENTS)}"
        )
    n_pistons = pump.geometry.n_pistons
    chans = (*K.MEASUREMENTS, "shaft_speed_rad_s", "temp_fluid_k")
    win = measurement_windows(run, chans, n_pistons, st.max_window_s, pitches=st.window_pitches)
    for c in present:
        if not np.any(win.count[:, chans.index(c)] > 0):
            skipped[c] = "no finite sample"
    samples_skipped = {
        c: int(np.sum(~np.isfinite(run[c]))) for c in (*present, "shaft_speed_rad_s")
        if c in run.channels and np.any(~np.isfinite(run[c]))
    }  # fmt: skip
    speed = _fill(win.column("shaft_speed_rad_s"))
    if not np.all(np.isfinite(speed)):
        raise ConfigError("estimate_health: shaft_speed_rad_s has no finite sample")
    if "temp_fluid_k" in run.channels and np.any(np.isfinite(win.column("temp_fluid_k"))):
        temp = _fill(win.column("temp_fluid_k"))
    else:
        t_given = (
            temp_k
            if temp_k is not None
            else _meta_float(meta, "profile", "operating_point", "temp_k")
        )
        if t_given is None:
            raise ConfigError(
                "estimate_health: the run has no temp_fluid_k; pass temp_k= (fluid temperature)"
            )
        temp = np.full(speed.size, float(t_given))
    # reference conditions
    ref_t = float(np.mean(temp))
    ref_w = float(np.percentile(np.abs(speed), 95))
    ref_w = ref_w if ref_w > 1.0 else 1.0
    charge = charge_pa if charge_pa is not None else _meta_float(meta, "charge_pa")
    if charge is None:
        for c in ("p_acc_pa", "p_b_pa", "p_a_pa"):
            col = win.column(c) if c in present else np.array([np.nan])
            if np.any(np.isfinite(col[:10])):
                charge = float(np.nanmedian(col[:10]))
                break
    charge = float(charge if charge is not None else pump.circuit.charge_pressure_pa)
    cond = hp.Conditions(temp_k=ref_t, speed_rad_s=ref_w, charge_pa=charge)
    # load orifice
    area_known = True
    area = load_orifice_area_m2
    if area is None:
        area = _meta_float(meta, "profile", "operating_point", "orifice_area_m2")
    if area is None:
        area = _preflight_orifice_m2()
        area_known = False
    dp_win = np.abs(_fill(win.column("p_a_pa"), charge) - _fill(win.column("p_b_pa"), charge))
    fast = np.abs(speed) > 0.9 * ref_w
    ref_dp = float(np.median(dp_win[fast])) if np.any(fast) else 100e5
    mvm = MeanValueModel.for_pump(
        pump, load=load_name, reference_temp_k=ref_t, reference_speed_rad_s=ref_w,
        reference_dp_pa=ref_dp, charge_pa=charge, options=options,
        max_speed_rad_s=float(np.max(np.abs(speed))) * 1.1 + 1.0,
    )  # fmt: skip
    pts = hp.OperatingPoints(
        speed_rad_s=speed,
        p_a_pa=_fill(win.column("p_a_pa"), charge),
        p_b_pa=_fill(win.column("p_b_pa"), charge),
        p_case_pa=_fill(win.column("p_case_pa"), charge),
        temp_k=temp,
    )
    nominal = hp.equivalent_health(
        pump, cond, points=pts, load_orifice_area_m2=float(area), options=options
    )
    prior_sigma = _prior_sigma(nominal, st, area_known, load_name)
    theta0 = hp.as_vector(nominal)
    scale = np.concatenate([np.full(K.N_P, 1e5), np.where(prior_sigma > 0, prior_sigma, 1.0)])
    # filter
    dt_run = float(np.median(np.diff(run.time_s))) if run.time_s.size > 1 else 1e-3
    model = _ScaledModel(mvm, scale, st.substep_s or dt_run)
    u = mvm.inputs(speed, temp)
    caps = _node_capacitances(mvm, u[0], theta0, charge)
    q_rate = np.empty(K.NX)
    s_flow = st.flow_noise_m3_s**2 * st.flow_noise_time_s
    q_rate[: K.N_P] = s_flow / caps**2 / scale[: K.N_P] ** 2
    if load_name == "ports":  # ideal sources: the lines follow their sensors
        q_rate[[K.PA, K.PB]] = (100e5) ** 2 / scale[K.PA] ** 2
        q_rate[K.PS] = 0.0
    q_rate[K.N_P :] = (st.random_walk_rel * prior_sigma / scale[K.N_P :]) ** 2
    r_sample = np.array([_sensor_variance(run, c) for c in K.MEASUREMENTS])
    zc0 = [chans.index(c) for c in K.MEASUREMENTS]
    floor = np.asarray(st.model_error, dtype=float) ** 2
    # ripple beyond the sensor noise and the model-error floor, window by window
    scatter = np.maximum(_window_scatter(win.mean[:, zc0], win.count[:, zc0], r_sample) - floor, 0)
    ekf = ExtendedKalmanFilter(model, np.diag(q_rate), np.diag(r_sample), floor)
    zc = [chans.index(c) for c in K.MEASUREMENTS]
    z_all = win.mean[:, zc].copy()
    cnt_all = win.count[:, zc].astype(float)
    for c in skipped:
        j = K.MEASUREMENTS.index(c)
        z_all[:, j] = np.nan
        cnt_all[:, j] = 0.0
    x0 = np.empty(K.NX)
    for i in range(K.N_P):
        col = z_all[:, i]
        x0[i] = col[np.isfinite(col)][0] if np.any(np.isfinite(col)) else charge
    if load_name == "ports":
        x0[K.PS] = charge
    x0[K.N_P :] = theta0
    p0 = np.concatenate([np.full(K.N_P, st.pressure_sigma0_pa), prior_sigma]) / scale
    belief = Belief.of(float(win.t_s[0]), x0 / scale, np.diag(p0**2))
    nw = win.t_s.size
    values = np.full((nw, K.NX), np.nan)
    sig = np.full((nw, K.NX), np.nan)
    nis = np.full(nw, np.nan)
    dof = np.zeros(nw, dtype=np.int64)
    used = np.zeros(K.NZ, dtype=bool)
    reason: str | None = None
    last = -1
    for k in range(nw):
        try:
            if k:
                dt = float(win.t_s[k] - win.t_s[k - 1])
                belief = ekf.predict(belief, u[k - 1], u[k], dt).posterior
            step = ekf.update(belief, z_all[k], u[k], cnt_all[k], extra_variance=scatter[k])
        except (FloatingPointError, np.linalg.LinAlgError) as exc:
            reason = f"filter failed at t = {win.t_s[k]:.4f} s: {exc}"
            break
        belief = step.posterior
        if not (np.all(np.isfinite(belief.x)) and np.all(np.isfinite(belief.P))):
            reason = f"non-finite estimate at t = {win.t_s[k]:.4f} s"
            break
        if np.any(np.diag(belief.P) < 0):
            reason = f"covariance lost positive definiteness at t = {win.t_s[k]:.4f} s"
            break
        values[k] = belief.x * scale
        sig[k] = belief.sigma * scale
        nis[k] = step.nis
        dof[k] = step.dof
        for c in step.channels:
            used[K.MEASUREMENTS.index(c)] = True
        last = k
    summary = nis_summary(nis, dof, win.t_s, st.nis_alpha, st.nis_window)
    if reason is None:
        if summary.updates == 0:
            reason = "no update had a finite measurement"
        elif summary.worst_window_per_dof > st.divergence_factor * summary.window_bound_per_dof:
            t0, t1 = summary.worst_window_t_s
            reason = (
                f"NIS {summary.worst_window_per_dof:.3g} per dof over {t0:.3f}-{t1:.3f} s "
                f"exceeds {st.divergence_factor:g} x its chi-square bound "
                f"{summary.window_bound_per_dof:.3g}: the model does not fit the data"
            )
    diverged = reason is not None
    final_x = values[last] if last >= 0 else x0
    final_s = sig[last] if last >= 0 else np.full(K.NX, np.nan)
    names = hp.PARAMETER_NAMES
    estimates = {n: float(final_x[K.N_P + i]) for i, n in enumerate(names)}
    sigmas_filter = {n: float(final_s[K.N_P + i]) for i, n in enumerate(names)}
    form = dict(st.model_form_rel)
    form_abs = dict(st.model_form_abs)
    sigmas = {
        n: math.hypot(sigmas_filter[n], form.get(n, 0.0) * abs(estimates[n]), form_abs.get(n, 0.0))
        for n in names
    }
    # derived: effective bulk modulus at the charge pressure (delta method)
    air_i = K.N_P + names.index("air_fraction")
    estimates["bulk_modulus_eff_pa"] = hp.bulk_modulus_eff_pa(
        pump, estimates["air_fraction"], charge, ref_t, options
    )
    grad = hp.bulk_modulus_gradient(pump, estimates["air_fraction"], cond, options)
    sigmas["bulk_modulus_eff_pa"] = abs(grad) * float(final_s[air_i])
    sigmas_filter["bulk_modulus_eff_pa"] = sigmas["bulk_modulus_eff_pa"]
    for c, j in zip(K.MEASUREMENTS, range(K.NZ), strict=True):
        if c in present and not used[j] and c not in skipped:
            skipped[c] = "no finite sample"
    traj = Trajectory(
        t_s=win.t_s[: last + 1].copy(),
        names=(*("p_a_pa", "p_b_pa", "p_case_pa", "p_acc_pa"), *names),
        value=values[: last + 1],
        sigma=sig[: last + 1],
        nis=nis[: last + 1],
        dof=dof[: last + 1],
    )
    scales = _feature_scales(nominal, mvm, cond, pts)
    prov = {
        "estimator": "pumpfdi.diagnosis.estimate_health",
        "estimator_version": ESTIMATOR_VERSION,
        "pumpfdi_version": __version__,
        "model": "mean-value model, 4 nodes + 12 augmented parameters (pumpfdi.diagnosis.mvm)",
        "filter": "extended Kalman filter on filterpy (Joseph form), shaft-synchronous windows",
        "pump_id": pump.id,
        "pump_params_hash": pump.params_hash,
        "run_source": meta.get("source"),
        "run_params_hash": meta.get("params_hash"),
        "run_pump_id": meta.get("pump_id"),
        "load": load_name,
        "load_orifice_area_m2": float(area),
        "load_orifice_area_from": "given or run metadata" if area_known else "preflight profile",
        "windows": int(nw),
        "window_scatter_rms": {
            c: float(np.sqrt(np.mean(v))) for c, v in zip(K.MEASUREMENTS, scatter.T, strict=True)
        },
        "sample_rate_hz": run.sample_rate_hz,
        "settings": {k: _jsonable(v) for k, v in asdict(st).items()},
        "citations": list(CITATIONS),
        "wall_s": time.perf_counter() - wall0,
    }
    return HealthEstimate(
        estimates=estimates,
        sigmas=sigmas,
        nominal=nominal,
        scales=scales,
        conditions=cond,
        diverged=diverged,
        reason=reason,
        nis=summary,
        channels_used=tuple(c for c, j in zip(K.MEASUREMENTS, used, strict=True) if j),
        channels_skipped=skipped,
        samples_skipped=samples_skipped,
        trajectory=traj,
        provenance=prov,
        sigmas_filter=sigmas_filter,
        points=pts,
    )


def _window_scatter(
    mean: Array, count: npt.NDArray[np.int64], r_sample: Array, half: int = 3, span: int = 7
) -> Array:
    """Local variance of the window means about their trend, beyond what the sensor noise
    explains: ripple the pitch-synchronous mean does not remove (a single worn piston puts it
    on shaft order 1), added to the model-error floor of each channel at each window.

    Covariance matching (R. K. Mehra, "Approaches to adaptive filtering", IEEE Trans. Autom.
    Control 17(5), 1972, doi:10.1109/TAC.1972.1100100) on a proxy of the innovations: the
    deviation of each window from the mean of its ``2 half`` neighbours (exact for a linear
    trend), squared, robustly averaged (median / 0.455, the median of chi-square with one
    degree of freedom) over the ``2 span + 1`` windows around it. Returns ``(k, m)``.
    [measurement units^2]"""
    k, m = mean.shape
    out = np.zeros((k, m))
    if k < 2 * half + 3:
        return out
    ker = np.ones(2 * half + 1)
    ker[half] = 0.0
    from numpy.lib.stride_tricks import sliding_window_view

    for j in range(m):
        x = mean[:, j]
        ok = np.isfinite(x)
        if ok.sum() < 2 * half + 3:
            continue
        xf = np.where(ok, x, 0.0)
        n = np.convolve(ok.astype(float), ker, mode="same")
        trend = np.convolve(xf, ker, mode="same") / np.maximum(n, 1.0)
        d2 = np.where(ok & (n == 2 * half), (x - trend) ** 2, np.nan)
        expected = r_sample[j] / np.maximum(count[:, j], 1) * (1.0 + 1.0 / (2 * half))
        excess = d2 - expected
        pad = np.concatenate([np.full(span, np.nan), excess, np.full(span, np.nan)])
        win = sliding_window_view(pad, 2 * span + 1)
        with np.errstate(all="ignore"):
            import warnings

            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                med = np.nanmedian(win, axis=1)
        out[:, j] = np.where(np.isfinite(med), np.maximum(med / 0.455, 0.0), 0.0)
    return out


def _jsonable(v: Any) -> Any:
    if isinstance(v, tuple):
        return [_jsonable(x) for x in v]
    return v


def _fill(a: Array, default: float = math.nan) -> Array:
    """Missing window values bridged by linear interpolation (inputs only, never
    measurements); ``default`` where a column has no finite value at all."""
    ok = np.isfinite(a)
    if not ok.any():
        return np.full(a.size, default)
    idx = np.arange(a.size)
    return np.interp(idx, idx[ok], a[ok])


def _prior_sigma(
    nominal: Mapping[str, float], st: EkfSettings, area_known: bool, load: str
) -> Array:
    s = {
        "cross_port_conductance_m3_s_pa": st.prior_rel * nominal["cross_port_conductance_m3_s_pa"],
        "drain_a_conductance_m3_s_pa": st.prior_rel * nominal["drain_a_conductance_m3_s_pa"],
        "drain_b_conductance_m3_s_pa": st.prior_rel * nominal["drain_b_conductance_m3_s_pa"],
        "piston_couette_m3_rad": st.prior_rel * nominal["piston_couette_m3_rad"],
        "check_a_leak_area_m2": st.leak_area_sigma_m2,
        "check_b_leak_area_m2": st.leak_area_sigma_m2,
        "air_fraction": st.air_fraction_sigma,
        "viscous_friction_n_m_s_rad": st.prior_rel * abs(nominal["viscous_friction_n_m_s_rad"]),
        "coulomb_friction_coefficient": st.prior_rel * abs(nominal["coulomb_friction_coefficient"]),
        "p_a_bias_pa": st.bias_sigma_pa,
        "accumulator_capacitance_m3_pa": st.accumulator_rel
        * nominal["accumulator_capacitance_m3_pa"],
        "load_orifice_area_m2": (st.load_area_rel_known if area_known else st.load_area_rel_unknown)
        * nominal["load_orifice_area_m2"],
    }
    if load == "ports":  # the circuit is not part of the ports test: these stay at the prior
        for name in ("check_a_leak_area_m2", "check_b_leak_area_m2", "p_a_bias_pa",
                     "accumulator_capacitance_m3_pa", "load_orifice_area_m2"):  # fmt: skip
            s[name] = 0.0
    return np.array([float(s[n]) for n in hp.PARAMETER_NAMES])


def _node_capacitances(mvm: MeanValueModel, u: Array, theta: Array, p_pa: float) -> Array:
    """Capacitance of each node at ``p_pa`` (from the model's own rate of a unit inflow)."""
    x = np.concatenate([np.full(K.N_P, p_pa), theta])
    c = mvm.constants
    k0t = float(u[K.U_K0])
    from pumpfdi.diagnosis import _mvm_laws as lw

    ke, _, _ = lw.effective_modulus(p_pa, float(theta[K.X_AIR - K.N_P]), k0t, c[K.K_KP],
                                    c[K.K_PATM])  # fmt: skip
    ca = float(x[K.C_ACC]) * (c[K.K_ACCP] / p_pa) ** (1.0 + 1.0 / c[K.K_ACCN])
    return np.array([
        c[K.K_VLA] * (1 / ke + 1 / c[K.K_KW]) + c[K.K_VCHA] / ke,
        c[K.K_VLB] * (1 / ke + 1 / c[K.K_KW]) + c[K.K_VCHB] / ke,
        c[K.K_VCASE] / ke,
        ca + c[K.K_ACCVP] / ke,
    ])  # fmt: skip


def _feature_scales(
    nominal: Mapping[str, float], mvm: MeanValueModel, cond: hp.Conditions, pts: hp.OperatingPoints
) -> dict[str, float]:
    """Normalisation of each health parameter: its nominal value, or where that is zero a
    physical scale. Leak areas: the area whose orifice flow at the run's largest port pressure
    difference equals the nominal drain leakage there (a leak as large as the pump's own).
    Sensor bias: the largest port pressure difference of the run (bias as a fraction of the
    signal)."""
    dp = float(np.nanmax(np.abs(pts.p_a_pa - pts.p_b_pa))) if pts.p_a_pa.size else 0.0
    dp = max(dp, 1e5)
    rho = float(mvm.fluid.density_kg_m3(cond.temp_k))
    cd = float(mvm.constants[K.K_CD])
    out: dict[str, float] = {}
    for name in hp.HEALTH_NAMES:
        nom = float(nominal[name])
        if name in ("check_a_leak_area_m2", "check_b_leak_area_m2"):
            g = nominal["drain_a_conductance_m3_s_pa"]
            out[name] = g * dp / (cd * math.sqrt(2.0 * dp / rho))
        elif name == "p_a_bias_pa":
            out[name] = dp
        elif nom != 0.0:
            out[name] = abs(nom)
        else:
            out[name] = 1.0
    return out


def health_features(estimate: HealthEstimate) -> dict[str, float]:
    """Classifier features from an estimate (the EKF block of the diagnosis features).

    Parameters
    ----------
    estimate : HealthEstimate
        Output of :func:`estimate_health`.

    Returns
    -------
    dict
        ``ekf_<name>`` = ``(estimate - nominal) / scale`` for each of
        :data:`pumpfdi.diagnosis.health.HEALTH_NAMES` (0 for the healthy pump, 1 for a
        doubled conductance, a leak as large as the pump's own drain leakage, a bias as large
        as the run's pressure difference), ``ekf_nis_per_dof`` and ``ekf_diverged`` (0/1).
        Parameter features are NaN when the filter diverged.
    """
    out: dict[str, float] = {}
    for name in hp.HEALTH_NAMES:
        if estimate.diverged:
            out[f"ekf_{name}"] = math.nan
            continue
        out[f"ekf_{name}"] = (estimate.estimates[name] - estimate.nominal[name]) / estimate.scales[
            name
        ]
    out["ekf_nis_per_dof"] = float(estimate.nis.mean_per_dof)
    out["ekf_diverged"] = 1.0 if estimate.diverged else 0.0
    return out


__all__ = [
    "ESTIMATOR_VERSION",
    "EkfSettings",
    "HealthEstimate",
    "Trajectory",
    "estimate_health",
    "health_features",
]
