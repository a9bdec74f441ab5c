"""``pumpfdi.simulate``: run the virtual prototype along a test profile and return a Run.

Parameters, model options, solver settings and the run are separate objects (STYLE.md 1): a
:class:`~pumpfdi.params.ParameterSet` (or its id), a :class:`~.profiles.Profile` (or its id or
file), a load name, :class:`SolverSettings`, and sensor specifications. The Run's metadata
records everything that made it: parameter-set id and hash (and overrides), faults, profile,
load, operating point, solver settings and statistics, seed, sensors, citations, version.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any, Final

import numpy as np

from pumpfdi.analysis import sensors as sn
from pumpfdi.errors import ConfigError, SimulationError
from pumpfdi.params import ParameterSet, load_pump
from pumpfdi.physics.orifices import kidney_slot_area_m2
from pumpfdi.prototype import integrate as ig
from pumpfdi.prototype import layout as L
from pumpfdi.prototype.checks import mass_imbalance
from pumpfdi.prototype.model import (
    ActuatorSpec,
    ModelArrays,
    ModelOptions,
    build_arrays,
    slot_kinks_rad,
)
from pumpfdi.prototype.profiles import LOADS, Profile, load_profile
from pumpfdi.run import Run

#: Seed equations the prototype uses (recorded in Run.meta["citations"]).
CITATIONS: Final = (
    "003_d91e7a90c08e2f43.txt sec. II sub-models 1-7 (architecture), eq. 1-2 (SKF bearing "
    "friction), eq. 3 (eccentric annular gap), eq. 4 (barrel viscous moment), sec. 3.1 (charge "
    "circuit, re-feeding check valves)",
    "000_d20ade2252bb5709.txt eq. 3 (chamber control volume)",
    "002_32ae803d20fa2a0a.txt eq. 1-9 (kinematics), eq. 17 (orifice, Cd = 0.7)",
    "Rang & Angermann 2005, doi:10.1007/s10543-005-0035-y (ROS34PW2 integrator)",
)
_LOAD_CODE: Final = {"ports": L.LOAD_PORTS, "orifice": L.LOAD_ORIFICE, "actuator": L.LOAD_ACTUATOR}
#: Default pressure scale of the error control, and its bounds for a ``ports`` run (measured:
#: every shipped profile passes the 2 % tolerance test at 1e6 Pa; benchmarks/RESULTS.md,
#: "Tolerance independence"). [Pa]
PRESSURE_SCALE_MAX_PA: Final = 1e6
PRESSURE_SCALE_MIN_PA: Final = 1e5
#: Fraction of a ``ports`` run's largest prescribed ``|p_a - p_b|`` taken as its pressure
#: scale (measured on swash-9-71cc at 2 MPa: 0.17 of the span is at the 2 % limit, 0.1 passes
#: with margin; assumed to hold for other pumps, checked by bench_tolerance.py). [-]
PRESSURE_SCALE_FRACTION: Final = 0.1
#: Pressure scale of a run whose pressure is an outcome (``orifice``, ``actuator`` loads).
#: Measured on eha-mbd7's pre-flight profile against rtol 1e-6, in healthy seed-sigmas of the
#: diagnosis library (benchmarks/RESULTS.md, "Solver defaults of 2026-12-18"): 1e6 Pa left
#: ``q_a_order_k_amp_m3_s`` 0.5 sigma off at every condition and ``piston_bore_wear_all=1``
#: 230 sigma (131 %) off, its one slot transition per revolution in the 3000 rpm hold where
#: the slots' pressure drop is 12x smaller than at rated speed; 3e5 Pa (with the
#: chamber-difference factor 30) keeps every indicator within 0.4 sigma. [Pa]
PRESSURE_SCALE_OUTCOME_PA: Final = 3e5
#: Default ``chamber_difference_factor`` (see :class:`SolverSettings`). [-]
CHAMBER_DIFFERENCE_FACTOR: Final = 30.0
#: Default ``chamber_flow_factor`` (see :class:`SolverSettings`): the flow a chamber's
#: pressure error drives is held to ``rtol`` of one piston's peak displacement flow, the
#: same relative tolerance as every other state (no pump-specific constant). [-]
CHAMBER_FLOW_FACTOR: Final = 1.0
_CHUNK_S: Final = 0.02


@dataclass(frozen=True)
class SolverSettings:
    """Settings of the ROS34PW2 integrator (:mod:`pumpfdi.prototype.integrate`).

    The local error of state ``i`` is measured against ``atol_i + rtol_i |y_i|``
    (:meth:`tolerances`). Pressures get a purely absolute tolerance,
    ``rtol * pressure_scale_pa``: every flow of the model is driven by a pressure
    *difference* (a chamber sits 1-100 kPa above the port it delivers to, the case 0.1-0.3
    bar above the accumulator), so a relative tolerance on the absolute pressure (1.5 kPa at
    150 bar and rtol 1e-4) allowed flow errors of 5-20 % and made the indicators depend on the
    tolerance (issue 10, item 2). The other states are scaled by their range.

    The pressure scale follows the run's pressure range where it is known before the run: with
    the ``ports`` load the port pressures are inputs, and the default scale is
    ``PRESSURE_SCALE_FRACTION`` (0.1) of the largest prescribed ``|p_a - p_b|``, within
    ``[1e5, 1e6]`` Pa (:meth:`pressure_scale_for`). The flow ripple that compressibility makes
    at the port grows with that difference, so its absolute error must shrink with it: at
    swash-9-71cc's 2 MPa the fixed 1e6 Pa scale left ``q_a_ripple`` 3.4 % off its converged
    value (1.43 of the allowed difference), 1.8e5 Pa puts it inside (benchmarks/RESULTS.md,
    "Tolerance independence"). With the orifice and actuator loads the pressure is an outcome
    of the run: their default stays 1e6 Pa, the scale every shipped profile of those loads
    passes at. (Superseded 2026-12-18, with the chamber-difference factor: their default is
    ``PRESSURE_SCALE_OUTCOME_PA`` = 3e5 Pa, measured closer to the converged indicators at the
    same cost.)

    A chamber's flows are set by its pressure difference to the port it is connected to, so
    its error scale also grows with that difference: by ``chamber_difference_factor x rtol``
    times its distance to the nearer port pressure at the end of the step (at most half the
    port difference; the end state is the one the error estimate is of), where
    the chamber is not stiff over the step (the weight ``1 / (1 + |J_ii| h)``): a chamber
    crossing the dead zone between the kidneys, going 100 bar in a few degrees, is then held
    to the flow accuracy its 10-100 bar difference needs rather than to 100 Pa, which set
    the step count (benchmarks/RESULTS.md, "Real-time factor").

    Where a chamber is connected but not yet stiff (the end of a groove passage, 1 bar from
    the port), that bound is looser still: its error scale may grow to the pressure error
    whose flow through its openings, ``|J_ii| V / K_e`` times the error, is
    ``chamber_flow_factor x rtol`` of one piston's peak displacement flow, but at most the
    distance bound times ``1 + |J_ii| T_g`` (``T_g`` the time of one groove passage): a
    sealed chamber keeps the distance bound, its error is carried into the next port
    (``integrate._flow_scale``; benchmarks/RESULTS.md, "Branch rtf5").

    Attributes
    ----------
    rtol : float
        Relative tolerance of the local error. [-]
    pressure_scale_pa : float or None
        Pressure range whose ``rtol`` fraction is the absolute error allowed on every
        pressure state (chambers, lines, case, accumulator); ``None`` (default): from the
        run's prescribed port pressures (:meth:`pressure_scale_for`). [Pa]
    max_step_s : float
        Largest step. [s]
    max_port_fraction : float
        Largest shaft-angle advance per step as a fraction of the barrel-port width [-].
    max_steps_per_s : float
        Step cap per simulated second (accepted + rejected): the defaults
        need 1e5-3e5 per second, a broken model stops with the reason instead of running for
        minutes (at least 1e4 steps in all). [1/s]
    envelope_factor : float
        The run stops with a :class:`~pumpfdi.errors.SimulationError` when the shaft speed or a
        pressure exceeds this multiple of the set's rated maximum. [-]
    chamber_difference_factor : float
        Relative tolerance, in units of ``rtol``, on each chamber's pressure difference to the
        nearer port where the chamber is not stiff over the step; 0 gives the purely
        absolute pressure tolerance. The default 30 takes 1.5x fewer steps within the 2 % of
        the tolerance test (benchmarks/RESULTS.md, "Branch rtf2"); with the 1e6 Pa scale it
        moved pre-flight indicators by up to 1.3 healthy seed-sigmas from the rtol 1e-6
        reference, with ``PRESSURE_SCALE_OUTCOME_PA`` = 3e5 Pa by at most 0.4 (made the default
        together with a rebuild of the libraries, "Solver defaults of 2026-12-18"). [-]
    chamber_flow_factor : float
        Relative tolerance, in units of ``rtol``, on the flow a chamber's pressure error drives
        through its openings, against one piston's peak displacement flow ``A_p a |omega|``;
        acts only together with ``chamber_difference_factor`` (bounded by its distance term
        times ``1 + |J_ii| T_g``); 0 turns it off. The default 1: 10 % fewer right-hand-side
        calls on the RTF case, 0 of 27 sweep cases outside 2 % (benchmarks/RESULTS.md, "Branch
        rtf5"). [-]
    """

    rtol: float = 1e-4
    pressure_scale_pa: float | None = None
    max_step_s: float = 1e-3
    max_port_fraction: float = 0.5
    max_steps_per_s: float = 5e6
    envelope_factor: float = 2.0
    chamber_difference_factor: float = CHAMBER_DIFFERENCE_FACTOR
    chamber_flow_factor: float = CHAMBER_FLOW_FACTOR

    def __post_init__(self) -> None:
        checks = {
            "rtol": (self.rtol, 1e-12, 1e-2),
            "pressure_scale_pa": (
                PRESSURE_SCALE_MAX_PA if self.pressure_scale_pa is None else self.pressure_scale_pa,
                1.0,
                1e9,
            ),
            "max_step_s": (self.max_step_s, 1e-9, 1.0),
            "max_port_fraction": (self.max_port_fraction, 1e-3, 10.0),
            "max_steps_per_s": (self.max_steps_per_s, 1e3, 1e10),
            "envelope_factor": (self.envelope_factor, 1.0, 100.0),
            "chamber_difference_factor": (self.chamber_difference_factor, 0.0, 1e4),
            "chamber_flow_factor": (self.chamber_flow_factor, 0.0, 1e4),
        }
        for name, (value, lo, hi) in checks.items():
            if not (math.isfinite(value) and lo <= value <= hi):
                raise ConfigError(f"solver {name}: {value!r} is outside [{lo:g}, {hi:g}]")

    def limits(self, pump: ParameterSet, duration_s: float) -> np.ndarray:
        """``[max steps, max |speed|, max |pressure|]`` for the integrator (see ``integrate``).

        The envelope is ``envelope_factor`` times the set's ``shaft.max_speed_rad_s`` and
        ``limits.max_pressure_pa``: a run beyond it is no longer the pump the set describes
        (a runaway under an excessive torque, a blocked line). [-], [rad/s], [Pa]
        """
        steps = max(1e4, self.max_steps_per_s * duration_s)
        return np.array(
            [
                steps,
                self.envelope_factor * pump.shaft.max_speed_rad_s,
                self.envelope_factor * pump.limits.max_pressure_pa,
            ]
        )

    def pressure_scale_for(self, load: str, port_dp_pa: float | None = None) -> float:
        """The pressure scale of a run: the set value, else from its port pressures. [Pa]

        Parameters
        ----------
        load : str
            The run's load (``"ports"``, ``"orifice"``, ``"actuator"``).
        port_dp_pa : float or None
            Largest prescribed ``|p_a - p_b|`` of a ``ports`` run. [Pa]

        Returns
        -------
        float
            ``pressure_scale_pa`` when set; for ``ports``,
            ``clip(PRESSURE_SCALE_FRACTION * port_dp_pa, PRESSURE_SCALE_MIN_PA,
            PRESSURE_SCALE_MAX_PA)``; otherwise ``PRESSURE_SCALE_OUTCOME_PA``. [Pa]

        Examples
        --------
        >>> s = SolverSettings()
        >>> s.pressure_scale_for("ports", 103e5), s.pressure_scale_for("ports", 18e5)
        (1000000.0, 180000.0)
        >>> s.pressure_scale_for("orifice"), s.pressure_scale_for("ports", 0.0)
        (300000.0, 100000.0)
        >>> SolverSettings(pressure_scale_pa=3e5).pressure_scale_for("ports", 18e5)
        300000.0
        """
        if self.pressure_scale_pa is not None:
            return float(self.pressure_scale_pa)
        if load != "ports" or port_dp_pa is None:
            return PRESSURE_SCALE_OUTCOME_PA
        return float(
            np.clip(
                PRESSURE_SCALE_FRACTION * abs(port_dp_pa),
                PRESSURE_SCALE_MIN_PA,
                PRESSURE_SCALE_MAX_PA,
            )
        )

    def tolerances(
        self, n: int, pressure_scale_pa: float | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Absolute and relative tolerance per state (SI). [state units], [-]

        ``pressure_scale_pa`` is the run's scale (:meth:`pressure_scale_for`); ``None``: the
        set value, else ``PRESSURE_SCALE_OUTCOME_PA``.
        """
        _, _, _, _, i_xb, i_vb, i_xr, i_vr = L.offsets(n)
        ns = L.n_states(n)
        a = np.empty(ns)
        r = np.full(ns, self.rtol)
        scale = self.pressure_scale_for("") if pressure_scale_pa is None else pressure_scale_pa
        a[L.P0 : L.P0 + n + 4] = self.rtol * scale
        r[L.P0 : L.P0 + n + 4] = 0.0
        a[L.TH] = self.rtol  # 1 rad range
        a[L.OM] = self.rtol * 10.0
        # barrel: 1e-8 m on the lift at rtol 1e-4 (0.1 % of the film; its lightly damped axial
        # mode would otherwise set the step size without changing the port flows, measured)
        a[i_xb] = self.rtol * 1e-4
        a[i_vb] = self.rtol * 1e1
        a[i_xr] = self.rtol * 1e-3
        a[i_vr] = self.rtol * 1e-2
        return a, r

    def difference_tolerances(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Reference states and relative tolerance of the chamber-difference error scale
        (:func:`pumpfdi.prototype.integrate.integrate`): each chamber refers to the two port
        states. [-], [-]"""
        i_pa, i_pb = L.offsets(n)[:2]
        ns = L.n_states(n)
        ref = np.full((ns, 2), -1, dtype=np.int64)
        rel = np.zeros(ns)
        ref[L.P0 : L.P0 + n, 0] = i_pa
        ref[L.P0 : L.P0 + n, 1] = i_pb
        rel[L.P0 : L.P0 + n] = self.chamber_difference_factor * self.rtol
        return ref, rel

    def flow_tolerances(self, n: int) -> np.ndarray:
        """Relative tolerance, per state, of the flow a chamber's pressure error drives
        against one piston's peak displacement flow ``A_p a |omega|`` (0 elsewhere). [-]"""
        rel = np.zeros(L.n_states(n))
        rel[L.P0 : L.P0 + n] = self.chamber_flow_factor * self.rtol
        return rel

    def atol(self, n: int) -> np.ndarray:
        """Absolute tolerance per state (SI). [state units]"""
        return self.tolerances(n)[0]


def simulate(
    pump: ParameterSet | str,
    profile: Profile | str = "constant",
    load: str | None = None,
    *,
    duration_s: float | None = None,
    speed_rad_s: float | None = None,
    motor_torque_n_m: float | None = None,
    p_a_pa: float | None = None,
    p_b_pa: float | None = None,
    temp_k: float | None = None,
    orifice_area_m2: float | None = None,
    charge_pa: float | None = None,
    load_force_n: float | None = None,
    drive: str | None = None,
    sample_rate_hz: float = 20000.0,
    seed: int = 0,
    sensors: str = "typical",
    sensor_overrides: Mapping[str, Any] | None = None,
    solver: SolverSettings | None = None,
    options: ModelOptions | None = None,
    actuator: ActuatorSpec | None = None,
    faults: Sequence[Mapping[str, Any]] = (),
    progress: bool = False,
    antialias: int = 8,
    model_overrides: Mapping[str, float] | None = None,
) -> Run:
    """Simulate the pump in its circuit along a test profile.

    Parameters
    ----------
    pump : ParameterSet or str
        Parameter set or built-in id (e.g. ``"eha-mbd7"``).
    profile : Profile or str
        Profile id (``constant``, ``fig6-unloading``, ``preflight``, ...) or TOML file.
    load : {"ports", "orifice", "actuator"} or None
        Load; ``None`` takes the profile's.
    duration_s : float or None
        Simulated time; ``None`` takes the profile's. [s]
    speed_rad_s, motor_torque_n_m, p_a_pa, p_b_pa, temp_k, orifice_area_m2, charge_pa,
    load_force_n : float or None
        Operating-point constants replacing the profile's (and its knots of that quantity).
        [rad/s], [N m], [Pa], [Pa], [K], [m2], [Pa], [N]
    drive : {"speed", "torque"} or None
        Imposed speed or motor torque with shaft inertia; ``None`` takes the profile's.
    sample_rate_hz : float
        Output sample rate. [Hz]
    seed : int
        Seed of the sensor noise. [-]
    sensors : {"typical", "ideal"}
        Sensor set; ``sensor_overrides`` changes single channels.
    sensor_overrides : mapping or None
        Channel -> SensorSpec fields (see :func:`pumpfdi.analysis.sensors.sensor_specs`).
    solver : SolverSettings or None
        Integrator settings.
    options : ModelOptions or None
        Modelling choices of the prototype.
    actuator : ActuatorSpec or None
        Cylinder of the ``actuator`` load.
    faults : sequence of mapping
        Fault records to store in the metadata (faults are applied to ``pump`` beforehand).
    progress : bool
        Show a tqdm progress bar for runs taking more than about a second.
    antialias : int
        0: output samples are point values of the simulated signals. ``k >= 2``: the signals
        are computed at ``k`` times the sample rate and low-pass filtered (zero-phase FIR,
        ``scipy.signal.resample_poly``) before decimation, as an acquisition chain with an
        anti-aliasing filter does; slot-transition spikes then no longer fold high shaft
        orders onto low ones. The truth is the filtered, noise-free signal. Default 8: an
        acquisition chain always has an anti-aliasing filter, and point samples fold the
        slot-transition spikes onto the non-k orders (measured on ``fig6-unloading`` at 10 kHz:
        non-k order share 0.43 with point samples, 0.006 with k = 4, 0.0008 with k = 8, for
        +25 % CPU). [-]

    model_overrides : mapping or None
        Compiled-model parameter (:data:`pumpfdi.prototype.layout.PARAM_NAMES`) -> value in
        its SI unit, replacing the packed value after the parameter set is packed: for studies
        of the constants that are not fields of the inputs (the ``assumed:`` rows of
        :data:`pumpfdi.prototype.parameters.PARAMETERS`, e.g. ``bearing_k_rs``). Derived slots
        do not follow (use a ParameterSet field where one exists). Recorded in the Run's
        ``meta["model_overrides"]``.

    Returns
    -------
    Run
        Measured channels, noise-free truth and metadata.

    Raises
    ------
    ConfigError
        Bad input (unknown load/drive/profile, non-positive duration or sample rate).
    SimulationError
        The integrator failed (step-size underflow, non-finite state).

    Examples
    --------
    >>> import pumpfdi
    >>> run = pumpfdi.simulate("eha-mbd7", duration_s=0.002, sample_rate_hz=5000.0)
    >>> float(round(run.truth["p_a_pa"].iloc[-1] / 1e5, 1))
    153.0
    """
    pset = load_pump(pump) if isinstance(pump, str) else pump
    prof = load_profile(profile).with_operating_point(
        speed_rad_s=speed_rad_s,
        torque_n_m=motor_torque_n_m,
        p_a_pa=p_a_pa,
        p_b_pa=p_b_pa,
        temp_k=temp_k,
        orifice_area_m2=orifice_area_m2,
        charge_pa=charge_pa,
        load_force_n=load_force_n,
    )
    load_name = load or prof.load
    if load_name not in LOADS:
        raise ConfigError(f"load: {load_name!r} is not one of {', '.join(LOADS)}")
    drive_name = drive or prof.drive
    if drive_name not in ("speed", "torque"):
        raise ConfigError(f"drive: {drive_name!r} is not 'speed' or 'torque'")
    duration = prof.duration_s if duration_s is None else float(duration_s)
    if not (math.isfinite(duration) and duration > 0.0):
        raise ConfigError(f"duration_s: must be a positive number, got {duration_s!r}")
    if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0.0):
        raise ConfigError(f"sample_rate_hz: must be a positive number, got {sample_rate_hz!r}")
    n_samples = math.floor(duration * sample_rate_hz + 1e-9) + 1
    if n_samples > 50_000_000:
        raise ConfigError(f"sample_rate_hz x duration_s gives {n_samples} samples (max 5e7)")
    settings = solver or SolverSettings()
    opts = options or ModelOptions()
    model = build_arrays(pset, opts, actuator)
    if model_overrides:
        model = _override_slots(model, model_overrides)
    charge = prof.value("charge_pa", pset.circuit.charge_pressure_pa)
    pt, pv = prof.table(charge)
    _check_envelope(pset, prof, pv, settings, load_name)
    # the error control's pressure scale from the prescribed port pressures (recorded in meta)
    port_dp_pa = float(np.max(np.abs(pv[:, L.C_PA] - pv[:, L.C_PB])))
    scale_pa = settings.pressure_scale_for(load_name, port_dp_pa)
    settings = replace(settings, pressure_scale_pa=scale_pa)
    load_code = _LOAD_CODE[load_name]
    drive_code = L.DRIVE_TORQUE if drive_name == "torque" else L.DRIVE_SPEED
    y = initial_state(model, pset, pt, pv, load_code, charge)
    if drive_code == L.DRIVE_TORQUE and not _speed_given(prof, speed_rad_s):
        y[L.OM] = 0.0  # torque drive starts from rest unless an initial speed is given
    if antialias not in (0, 1) and not 2 <= antialias <= 64:
        raise ConfigError(
            f"antialias: oversampling factor must be 0 (off) or 2..64, got {antialias}"
        )
    over = max(int(antialias), 1)
    # With the anti-aliasing filter, simulate a little past the end and trim, as an
    # acquisition keeps recording: the FIR (resample_poly: 10 output samples either side)
    # would otherwise see a truncated signal in the last samples. The profile holds its last
    # value over the padding.
    # The padding is capped at 5 % of the duration: at a low output rate 16 output periods
    # would be seconds of extra simulation (a 1 Hz output took 36 s, issue 14); the FIR's
    # line padding covers what is not simulated.
    pad = min(_FILTER_PAD_SAMPLES, math.floor(0.05 * duration * sample_rate_hz)) if over > 1 else 0
    ts = np.arange((n_samples - 1 + pad) * over + 1) / (sample_rate_hz * over)
    t_wall = time.perf_counter()
    ys, outs, stats = _integrate(
        model, pset, settings, pt, pv, load_code, drive_code, y, ts, float(ts[-1]), progress
    )
    wall = time.perf_counter() - t_wall
    imbalance = mass_imbalance(ts, ys, outs, model.prm, model.n_pistons)
    truth = _channels(ts, ys, outs, model.n_pistons, load_name)
    if over > 1:
        truth = sn.antialias_decimate_columns(truth, over, n_samples)
    specs = sn.sensor_specs([c for c in truth if c != "time_s"], sensors, sensor_overrides)
    data = sn.measure_columns(truth, specs, seed)
    meta = {
        "source": "simulation",
        "pump_id": pset.id,
        "params_hash": pset.params_hash,
        # pump constants the indicators need (order k, volumetric/mechanical efficiency)
        "n_pistons": int(pset.geometry.n_pistons),
        "displacement_m3_rad": float(pset.geometry.displacement_m3_rad),
        "params_overrides": [[k, v] for k, v in pset.overrides],
        "faults": [dict(f) for f in faults],
        "profile": prof.describe(),
        "load": load_name,
        "drive": drive_name,
        "charge_pa": charge,
        "duration_s": duration,
        "sample_rate_hz": sample_rate_hz,
        "seed": int(seed),
        "antialias_oversampling": over,
        "simulated_s": float(ts[-1]),
        "sensors": {"set": sensors, "specs": sn.describe(specs)},
        "solver": {"method": "ROS34PW2 (Rosenbrock-W, L-stable, order 3(2))", **asdict(settings)},
        "solver_stats": {
            "steps": int(stats[0]),
            "rejected": int(stats[1]),
            "rhs_calls": int(stats[2]),
            "wall_s": wall,
            "real_time_factor": duration / wall if wall > 0 else math.inf,
            # sampled flows vs stored chamber mass, relative to the swept volume (checks.py)
            "mass_imbalance": imbalance,
        },
        "model_options": opts.as_dict(),
        "model_overrides": {str(k): float(v) for k, v in (model_overrides or {}).items()},
        "actuator": asdict(actuator or ActuatorSpec()) if load_name == "actuator" else None,
        "citations": list(CITATIONS),
    }
    # the Run builds its pandas tables when first used (start-up of ``pumpfdi simulate``)
    return Run.from_columns(data, meta, truth, copy=False)


def _override_slots(model: ModelArrays, values: Mapping[str, float]) -> ModelArrays:
    """The model with packed parameters replaced by name (``simulate(model_overrides=...)``).

    Raises
    ------
    ConfigError
        A name that is not a compiled-model parameter, or a value that is not finite.
    """
    prm = model.prm.copy()
    for name, value in values.items():
        if name not in L.PARAM_NAMES:
            raise ConfigError(
                f"model_overrides: {name!r} is not a compiled-model parameter "
                "(pumpfdi.prototype.layout.PARAM_NAMES)"
            )
        v = float(value)
        if not math.isfinite(v):
            raise ConfigError(f"model_overrides: {name} = {value!r} is not a finite number")
        prm[L.PARAM_NAMES.index(name)] = v
    return replace(model, prm=prm)


def _check_envelope(
    pump: ParameterSet, prof: Profile, pv: np.ndarray, settings: SolverSettings, load: str
) -> None:
    """The operating point against the parameter set's ratings and the fluid's validity.

    Raises
    ------
    ConfigError
        A speed or port pressure beyond ``envelope_factor`` times the rating, a temperature
        outside the fluid law's range (one line naming the quantity, the value and the limit).
    """
    from pumpfdi.physics.fluid import fluid_properties

    f = settings.envelope_factor
    top = float(np.max(np.abs(pv[:, L.C_SPEED])))
    limit = f * pump.shaft.max_speed_rad_s
    if top > limit:
        raise ConfigError(
            f"speed {top * 30 / math.pi:.6g} rpm (profile {prof.id}) exceeds {f:g} x the "
            f"rated maximum of {pump.id} ({pump.shaft.max_speed_rad_s * 30 / math.pi:.6g} rpm)"
        )
    if load == "ports":
        for col, name in ((L.C_PA, "p_a"), (L.C_PB, "p_b")):
            p = float(np.max(pv[:, col]))
            if p > f * pump.limits.max_pressure_pa:
                raise ConfigError(
                    f"{name} {p / 1e5:.6g} bar (profile {prof.id}) exceeds {f:g} x the rated "
                    f"maximum of {pump.id} ({pump.limits.max_pressure_pa / 1e5:.6g} bar)"
                )
    lo, hi = fluid_properties(pump.fluid.name).temp_range_k
    t_lo, t_hi = float(np.min(pv[:, L.C_TEMP])), float(np.max(pv[:, L.C_TEMP]))
    if t_lo < lo - 1e-6 or t_hi > hi + 1e-6:
        bad = t_lo if t_lo < lo - 1e-6 else t_hi
        raise ConfigError(
            f"temperature {bad - 273.15:.6g} degC (profile {prof.id}) is outside the validity "
            f"of the {pump.fluid.name} viscosity law ({lo - 273.15:g} to {hi - 273.15:g} degC)"
        )


def _speed_given(prof: Profile, speed_rad_s: float | None) -> bool:
    return (
        speed_rad_s is not None
        or "speed_rad_s" in prof.operating_point
        or ("speed_rad_s" in prof.knots)
    )


def initial_state(
    model: ModelArrays,
    pump: ParameterSet,
    pt: np.ndarray,
    pv: np.ndarray,
    load: int,
    charge_pa: float,
) -> np.ndarray:
    """A consistent starting state: pressures by kidney connection, barrel on its film.

    Parameters
    ----------
    model : ModelArrays
        Model arrays.
    pump : ParameterSet
        Parameter set (slot geometry).
    pt, pv : ndarray
        Profile knots and table. [s], [SI]
    load : int
        Load code.
    charge_pa : float
        Charge pressure (accumulator and case start there; lines too unless ideal sources). [Pa]

    Returns
    -------
    ndarray
        State vector. [SI]
    """
    n = model.n_pistons
    y = np.zeros(L.n_states(n))
    i_pa, i_pb, i_pc, i_acc, *_ = L.offsets(n)
    y[L.OM] = pv[0, L.C_SPEED]
    if load == L.LOAD_PORTS:
        pa, pb = pv[0, L.C_PA], pv[0, L.C_PB]
    else:
        pa = pb = charge_pa
    y[i_pa], y[i_pb], y[i_pc], y[i_acc] = pa, pb, charge_pa, charge_pa
    g = pump.geometry
    for i in range(n):
        phi = 2.0 * math.pi * i / n
        args = (g.port_width_rad, g.slot_full_area_m2, g.groove_angle_rad, g.groove_area_m2)
        aa = float(kidney_slot_area_m2(phi, g.slot_a_start_rad, g.slot_a_end_rad, *args))
        ab = float(kidney_slot_area_m2(phi, g.slot_b_start_rad, g.slot_b_end_rad, *args))
        y[L.P0 + i] = pa if aa > ab else pb if ab > aa else 0.5 * (pa + pb)
    return y


def _integrate(
    model: ModelArrays,
    pump: ParameterSet,
    settings: SolverSettings,
    pt: np.ndarray,
    pv: np.ndarray,
    load: int,
    drive: int,
    y: np.ndarray,
    ts: np.ndarray,
    duration: float,
    progress: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate in chunks (progress bar between chunks); return states, outputs, stats."""
    n = model.n_pistons
    ns = L.n_states(n)
    ys = np.empty((ts.size, ns))
    outs = np.empty((ts.size, L.N_OUT))
    stats = np.zeros(9)
    stats[8] = 0.0
    limits = settings.limits(pump, duration)
    cm = model.compiled(pt, pv, load, drive)
    kinks = slot_kinks_rad(pump)
    atol, rtol = settings.tolerances(n)
    max_angle = settings.max_port_fraction * pump.geometry.port_width_rad
    diff_ref, diff_rtol = settings.difference_tolerances(n)
    cfg = ig.stepper(rtol, atol, settings.max_step_s, max_angle, kinks, limits, diff_ref,
                     diff_rtol, settings.flow_tolerances(n))  # fmt: skip
    # sample 0: the initial state
    from pumpfdi.prototype.rhs import evaluate

    dy = np.empty(ns)
    jac = np.empty((ns, ns))
    out = np.empty(L.N_OUT)
    evaluate(0.0, y, cm, dy, jac, out, False)
    ys[0] = y
    outs[0] = out
    bar = None
    t0_wall = time.perf_counter()
    h = 1e-7
    t = 0.0
    k = 1
    while t < duration - 1e-15:
        t_end = min(duration, t + _CHUNK_S)
        k_end = int(np.searchsorted(ts, t_end + 1e-12, side="right"))
        h = ig.integrate(t, t_end, y, h, cm, cfg, ts[k:k_end], ys[k:k_end], outs[k:k_end], stats)
        if stats[3] != 0:
            raise SimulationError(_stop_reason(stats, n, limits, settings))
        k = k_end
        t = t_end
        if progress and bar is None and time.perf_counter() - t0_wall > 1.0 and t < duration:
            from tqdm import tqdm

            bar = tqdm(total=duration, unit="s", desc="simulate", leave=False, file=sys.stderr)
            bar.update(t)
        elif bar is not None:
            bar.update(t_end - bar.n)
    if bar is not None:
        bar.close()
    if not (np.all(np.isfinite(ys)) and np.all(np.isfinite(outs))):
        raise SimulationError("simulation produced non-finite values")
    return ys, outs, stats


def _stop_reason(stats: np.ndarray, n: int, limits: np.ndarray, settings: SolverSettings) -> str:
    """One line saying why and when the integrator stopped."""
    names = L.state_names(n)
    code = int(stats[3])
    t = float(stats[8])
    idx = int(stats[4])
    name = names[idx] if 0 <= idx < len(names) else "?"
    limiting = names[int(stats[7])] if 0 <= int(stats[7]) < len(names) else "?"
    if code == 5:
        value = float(stats[5])
        if idx == L.OM:
            rpm = 30.0 / math.pi
            what = f"shaft speed {value * rpm:.4g} rpm beyond +-{limits[1] * rpm:.4g}"
        else:
            what = f"{name} = {value / 1e5:.4g} bar beyond +-{limits[2] / 1e5:.4g} bar"
        return (
            f"simulation left the physical envelope at t = {t:.6g} s: {what} "
            f"(2x the parameter set's limits; check the load, torque and profile)"
        )
    if code == 4:
        return (
            f"integrator stopped at t = {t:.6g} s after {int(stats[0] + stats[1])} steps "
            f"(SolverSettings.max_steps_per_s = {settings.max_steps_per_s:g}): step size "
            f"{stats[6]:.3g} s, limited by the error of {limiting} (check the parameter values)"
        )
    reason = {1: "step size underflow", 2: f"non-finite {name}", 3: "singular matrix"}
    return (
        f"integrator stopped at t = {t:.6g} s: {reason.get(code, '?')} (error-limiting state "
        f"{limiting}; check the parameter values and the profile)"
    )


#: Output samples simulated past the end when the anti-aliasing filter is on (> the FIR's
#: half-length of 10 output samples in ``scipy.signal.resample_poly``).
_FILTER_PAD_SAMPLES = 16


def _channels(
    ts: np.ndarray, ys: np.ndarray, outs: np.ndarray, n: int, load: str
) -> dict[str, np.ndarray]:
    """Canonical channels (noise-free) from states and algebraic outputs, one contiguous
    float64 array each (the layout a pandas table gives its columns)."""
    _, _, i_pc, i_acc, _, _, i_xr, _ = L.offsets(n)
    cols: dict[str, np.ndarray] = {
        "time_s": ts,
        "shaft_angle_rad": np.mod(ys[:, L.TH], 2.0 * math.pi),
        "shaft_speed_rad_s": outs[:, L.O_OM],
        "p_a_pa": outs[:, L.O_PA],
        "p_b_pa": outs[:, L.O_PB],
        "p_acc_pa": ys[:, i_acc],
        "p_case_pa": ys[:, i_pc],
        "q_a_m3_s": outs[:, L.O_QA],
        "q_b_m3_s": outs[:, L.O_QB],
        "q_drain_m3_s": outs[:, L.O_QD],
        "torque_shaft_nm": outs[:, L.O_TQ],
        "temp_fluid_k": outs[:, L.O_TEMP],
    }
    if load == "actuator":
        cols["jack_pos_m"] = ys[:, i_xr]
    for i in range(n):
        cols[f"p_chamber_{i}_pa"] = ys[:, L.P0 + i]
    return {k: np.array(v, dtype=np.float64, order="C") for k, v in cols.items()}
