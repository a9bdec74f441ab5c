"""Health parameters of the EKF and their equivalents for a prototype parameter set.

The EKF (:mod:`pumpfdi.diagnosis.ekf`) estimates a few lumped parameters of the mean-value model
(:mod:`pumpfdi.diagnosis.mvm`). Each one has a definition in terms of the piston-level
prototype, computed here by code from a :class:`~pumpfdi.params.ParameterSet` (faults applied,
if any), a fluid temperature and a speed, with the same kernels and parameter vector the
prototype's right-hand side uses. This is what makes an estimate checkable: for a drifted pump,
:func:`equivalent_health` says what the EKF should find.

================================== ============================================================
parameter                          equivalent in the prototype
================================== ============================================================
``cross_port_conductance_m3_s_pa`` plate lands between the ports (both dead-zone bridges):
                                   ``leakage_conductances(...).port_port_land_m3_s_pa``
``drain_a_conductance_m3_s_pa``    port A -> case: its plate land plus each chamber's piston gap
                                   (``003`` eq. 3) and land, weighted by the fraction of a
                                   revolution it is open to A (``port_drain_m3_s_pa("a")``)
``drain_b_conductance_m3_s_pa``    the same for port B
``piston_couette_m3_rad``          Couette drag of the pistons, ``sum r h0 a (S_A - S_B) / 4``
                                   (``003`` eq. 3 velocity term; ``mvm.piston_couette_m3_rad``)
``check_a_leak_area_m2``           closed-seat leak area of line A's re-feeding check valve
                                   (``physics.components.check_valve_area_m2``, opening 0)
``check_b_leak_area_m2``           the same for line B
``air_fraction``                   free-air volume fraction at atmospheric pressure, the parameter
                                   of ``physics.fluid.effective_bulk_modulus_pa``; the modulus is
                                   reported as ``bulk_modulus_eff_pa`` (at the charge pressure)
``viscous_friction_n_m_s_rad``     Wilson viscous term ``c_v`` of the mechanical loss torque
``coulomb_friction_coefficient``   Wilson Coulomb term ``C_f``: loss torque per unit displacement
                                   torque ``D L`` of the pistons' load pressure ``L`` above the
                                   case (``_mvm_laws.coulomb_load_pa``; ``|p_A - p_B|`` when the
                                   low port is at the case pressure)
``p_a_bias_pa``                    offset of the port A pressure sensor (0 when healthy; the
                                   offset of a ``pressure_sensor_bias`` fault)
``accumulator_capacitance_m3_pa``  gas capacitance ``dV/dp`` of the charge accumulator at the
                                   charge pressure (``physics.components``; falls with the
                                   pre-charge)
``load_orifice_area_m2``           (nuisance) area of the test load orifice
================================== ============================================================

Conductances and ``c_v`` are stated at a reference temperature and speed (the run's, see
:class:`Conditions`): a conductance scales as ``1/mu``, so comparing estimates across runs at
different temperatures is done on :func:`pumpfdi.diagnosis.estimate.health_features`, relative
to the nominal pump at the run's own conditions.

The friction equivalents are the least-squares projection, over the run's operating points, of
the mechanical loss torque that the physics kernels give for the parameter set (piston gap
viscous and pressure-shear forces, ``003`` eq. 3 second row; barrel viscous moment, ``003``
eq. 4; SKF bearing friction with the piston-force loads, ``003`` eq. 1-2) onto the Wilson basis
``[c_v w, C_f D L sgn(w)]`` of the mean-value model (W. E. Wilson, *Positive-displacement
pumps and fluid motors*, Pitman 1950; N. D. Manring, *Fluid Power Pumps and Motors*,
McGraw-Hill 2013, ch. 3).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Final

import numpy as np
import numpy.typing as npt

from pumpfdi.diagnosis import _mvm_laws as lw
from pumpfdi.diagnosis.mvm import (
    DP_SMOOTHING_PA,
    fluid_of,
    model_arrays,
    piston_couette_m3_rad,
    slot_geometry,
)
from pumpfdi.params import ParameterSet
from pumpfdi.physics.bearings import (
    bearing_friction_torque_n_m,
    bent_axis_shaft_bearing_loads_n,
    swash_plate_shaft_bearing_loads_n,
)
from pumpfdi.physics.components import accumulator_capacitance_m3_pa, check_valve_area_m2
from pumpfdi.physics.fluid import effective_bulk_modulus_pa, walther_kinematic_viscosity_m2_s
from pumpfdi.physics.gaps import (
    annular_gap_friction_force_n,
    barrel_viscous_moment_n_m,
    piston_eccentricity_ratio,
)
from pumpfdi.physics.orifices import kidney_slot_area_m2
from pumpfdi.prototype import leakage_conductances
from pumpfdi.prototype.layout import pidx
from pumpfdi.prototype.model import ModelOptions

if TYPE_CHECKING:
    from pumpfdi.faults import FaultInstance

Array = npt.NDArray[np.float64]


@dataclass(frozen=True)
class HealthParameter:
    """One augmented parameter of the EKF.

    Attributes
    ----------
    name : str
        Boundary name with its unit suffix.
    unit : str
        SI unit (``-`` for dimensionless).
    kind : str
        ``"health"`` (reported to the classifier) or ``"nuisance"`` (a test-set-up value the
        filter must estimate too).
    description : str
        What it is.
    """

    name: str
    unit: str
    kind: str
    description: str


#: The augmented parameters, in the order of the EKF state after the four node pressures.
PARAMETERS: Final[tuple[HealthParameter, ...]] = (
    HealthParameter(
        "cross_port_conductance_m3_s_pa", "m3/(s Pa)", "health",
        "internal leakage A <-> B (plate lands between the kidney slots)",
    ),
    HealthParameter(
        "drain_a_conductance_m3_s_pa", "m3/(s Pa)", "health",
        "leakage port A -> case (piston gaps and lands of the chambers open to A, port land)",
    ),
    HealthParameter(
        "drain_b_conductance_m3_s_pa", "m3/(s Pa)", "health",
        "leakage port B -> case",
    ),
    HealthParameter(
        "piston_couette_m3_rad", "m3/rad", "health",
        "Couette drag of the pistons in their bores per unit speed (grows with the clearance)",
    ),
    HealthParameter(
        "check_a_leak_area_m2", "m2", "health",
        "closed-seat leak area of the re-feeding check valve of line A",
    ),
    HealthParameter(
        "check_b_leak_area_m2", "m2", "health",
        "closed-seat leak area of the re-feeding check valve of line B",
    ),
    HealthParameter(
        "air_fraction", "-", "health",
        "free-air volume fraction at atmospheric pressure (aeration; effective bulk modulus)",
    ),
    HealthParameter(
        "viscous_friction_n_m_s_rad", "N m s/rad", "health",
        "viscous loss torque per unit speed (Wilson c_v)",
    ),
    HealthParameter(
        "coulomb_friction_coefficient", "-", "health",
        "Coulomb loss torque per unit displacement torque D|dp| (Wilson C_f)",
    ),
    HealthParameter("p_a_bias_pa", "Pa", "health", "offset of the port A pressure sensor"),
    HealthParameter(
        "accumulator_capacitance_m3_pa", "m3/Pa", "health",
        "gas capacitance dV/dp of the charge accumulator at the charge pressure (pre-charge)",
    ),
    HealthParameter(
        "load_orifice_area_m2", "m2", "nuisance", "area of the test load orifice A -> B"
    ),
)  # fmt: skip
PARAMETER_NAMES: Final[tuple[str, ...]] = tuple(p.name for p in PARAMETERS)
#: Health (non-nuisance) parameter names, the EKF block of the classifier features.
HEALTH_NAMES: Final[tuple[str, ...]] = tuple(p.name for p in PARAMETERS if p.kind == "health")
#: Derived outputs reported beside the parameters.
DERIVED_NAMES: Final[tuple[str, ...]] = ("bulk_modulus_eff_pa",)


@dataclass(frozen=True)
class Conditions:
    """Reference conditions at which the health parameters are stated.

    Attributes
    ----------
    temp_k : float
        Fluid temperature. [K]
    speed_rad_s : float
        Shaft speed of the drain conductances (its magnitude counts). [rad/s]
    charge_pa : float
        Charge pressure at which ``bulk_modulus_eff_pa`` is stated. [Pa]
    """

    temp_k: float
    speed_rad_s: float
    charge_pa: float


@dataclass(frozen=True)
class OperatingPoints:
    """Operating points over which the friction equivalents are projected.

    Attributes
    ----------
    speed_rad_s : ndarray
        Shaft speeds. [rad/s]
    p_a_pa, p_b_pa, p_case_pa : ndarray
        Port and case pressures. [Pa]
    temp_k : ndarray
        Fluid temperatures. [K]
    """

    speed_rad_s: Array
    p_a_pa: Array
    p_b_pa: Array
    p_case_pa: Array
    temp_k: Array

    @classmethod
    def default(cls, conditions: Conditions, dp_pa: float = 100e5) -> OperatingPoints:
        """A pre-flight-like set: +-speed at ``dp_pa`` and 3/4 speed at 9/16 of it (an orifice
        load line, ``dp ~ w^2``), port pressures above the charge pressure. [SI]"""
        w = abs(conditions.speed_rad_s)
        pc = conditions.charge_pa
        speeds = np.array([w, -w, 0.75 * w])
        dps = np.array([dp_pa, -dp_pa, 0.5625 * dp_pa])
        pa = pc + np.maximum(dps, 0.0)
        pb = pc + np.maximum(-dps, 0.0)
        t = np.full(3, conditions.temp_k)
        return cls(speeds, pa, pb, np.full(3, pc), t)


def _p(prm: Array, name: str) -> float:
    return float(prm[pidx(name)])


def mechanical_loss_torque_n_m(
    pump: ParameterSet,
    points: OperatingPoints,
    options: ModelOptions | None = None,
    angles: int = 16,
) -> Array:
    """Revolution-mean mechanical loss torque of the prototype at operating points.

    Parameters
    ----------
    pump : ParameterSet
        Parameter set (faults applied).
    points : OperatingPoints
        Speeds, pressures, temperatures.
    options : ModelOptions or None
        Prototype modelling choices.
    angles : int
        Shaft angles per piston pitch averaged over. [-]

    Returns
    -------
    ndarray
        Loss torque the motor supplies on top of the displacement torque, per point. [N m]

    Notes
    -----
    The prototype's torque terms other than the chamber pressure torque, with the kernels it
    uses: piston gap force ``003`` eq. 3 (viscous ``c v`` and pressure shear ``pi r h0 dp``,
    per-piston clearance and speed-dependent eccentricity), barrel viscous moment ``003`` eq. 4
    (fourth powers), SKF bearing friction (``003`` eq. 1-2; ``physics.bearings``) with the axial
    and radial loads of the piston forces. Each chamber's pressure is its port's while its
    kidney slot is open (area-weighted when both, the mean in a dead zone).
    """
    arr = model_arrays(pump, options)
    prm = arr.prm
    n = arr.n_pistons
    w = np.asarray(points.speed_rad_s, dtype=float)[:, None]
    pa = np.asarray(points.p_a_pa, dtype=float)[:, None]
    pb = np.asarray(points.p_b_pa, dtype=float)[:, None]
    pc = np.asarray(points.p_case_pa, dtype=float)[:, None]
    t = np.asarray(points.temp_k, dtype=float)[:, None]
    fl = fluid_of(pump, options)
    nu = walther_kinematic_viscosity_m2_s(t, fl.walther_a, fl.walther_b)
    mu = fl.viscosity_pa_s(t)
    th = np.linspace(0.0, 2.0 * math.pi / n, angles, endpoint=False)[None, :]
    a = _p(prm, "stroke_amplitude_m")
    rp = _p(prm, "piston_radius_m")
    ap = _p(prm, "piston_area_m2")
    lgap = _p(prm, "gap_length_m")
    mp = _p(prm, "piston_mass_kg")
    rpitch = _p(prm, "pitch_radius_m")
    f_ref = mp * rpitch * _p(prm, "eccentricity_ref_speed_rad_s") ** 2
    slot = (
        _p(prm, "port_width_rad"), _p(prm, "slot_full_area_m2"), _p(prm, "groove_angle_rad"),
        _p(prm, "groove_area_m2"),
    )  # fmt: skip
    loss = np.zeros(np.broadcast_shapes(w.shape, th.shape))
    fax = np.zeros_like(loss)
    frx = np.zeros_like(loss)
    fry = np.zeros_like(loss)
    for i in range(n):
        phi = th + 2.0 * math.pi * i / n
        aa = kidney_slot_area_m2(phi, _p(prm, "slot_a_start_rad"), _p(prm, "slot_a_end_rad"),
                                 *slot)  # fmt: skip
        ab = kidney_slot_area_m2(phi, _p(prm, "slot_b_start_rad"), _p(prm, "slot_b_end_rad"),
                                 *slot)  # fmt: skip
        tot = aa + ab
        weighted = (aa * pa + ab * pb) / np.where(tot > 0.0, tot, 1.0)
        p = np.where(tot > 0.0, weighted, 0.5 * (pa + pb))
        dpc = p - pc
        s = np.sin(phi)
        v_in = a * w * s
        h0 = float(arr.clearance_m[i])
        e = piston_eccentricity_ratio(w, mp, rpitch, float(arr.eccentricity[i]),
                                      _p(prm, "eccentricity_max_ratio"), f_ref)  # fmt: skip
        f_gap = annular_gap_friction_force_n(dpc, -v_in, rp, h0, e, lgap, mu)
        loss += -f_gap * a * s
        f_ax = dpc * (ap + math.pi * rp * h0)
        fax += f_ax
        frx += f_ax * np.cos(phi)
        fry += f_ax * s
    lc = leakage_conductances(pump, float(np.mean(t)), 0.0, options=options, angle_points=360)
    m_visc = barrel_viscous_moment_n_m(
        w, lc.film_m, mu, _p(prm, "r1_m"), _p(prm, "r2_m"), _p(prm, "r3_m"), _p(prm, "r4_m")
    )
    tilt = _p(prm, "tilt_angle_rad")
    # the bearing loads by pump type, the kernels the right-hand side calls (prototype/rhs.py)
    if _p(prm, "swash_plate") > 0.5:
        f_axial, f_lat = swash_plate_shaft_bearing_loads_n(fax, tilt)
        f_near = _p(prm, "bearing_near_share") * f_lat
        f_far = _p(prm, "bearing_far_share") * f_lat
    else:
        f_axial, f_near, f_far = bent_axis_shaft_bearing_loads_n(
            fax, frx, fry, tilt, rpitch, _p(prm, "bearing_span_m"),
            _p(prm, "bearing_load_offset_m"),
        )  # fmt: skip
    kw = {
        "static_load_rating_n": _p(prm, "bearing_static_load_rating_n"),
        "axial_load_factor": _p(prm, "bearing_axial_load_factor"),
        "k_rs": _p(prm, "bearing_k_rs"),
        "mu_bl": _p(prm, "bearing_mu_bl"),
        "mu_ehl": _p(prm, "bearing_mu_ehl"),
        "speed_smoothing_rad_s": _p(prm, "speed_smoothing_rad_s"),
    }
    bt = pump.bearings.type
    d_in = _p(prm, "bearing_bore_m")
    d_out = _p(prm, "bearing_outer_diameter_m")
    near = bearing_friction_torque_n_m(w, nu, f_near, f_axial, bt, d_in, d_out, **kw)
    far = bearing_friction_torque_n_m(w, nu, f_far, 0.0, bt, d_in, d_out, **kw)
    m_bear = -_p(prm, "bearing_multiplier") * (near + (_p(prm, "bearing_count") - 1.0) * far)
    total = loss + m_visc + m_bear
    return np.asarray(np.mean(total, axis=1), dtype=float)


def friction_basis(
    pump: ParameterSet,
    points: OperatingPoints,
    reference_temp_k: float,
    options: ModelOptions | None = None,
) -> Array:
    """Wilson basis of the mean-value model's friction torque at operating points.

    Parameters
    ----------
    pump : ParameterSet
        Parameter set (its displacement and speed smoothing).
    points : OperatingPoints
        Operating points.
    reference_temp_k : float
        Temperature at which ``c_v`` is stated. [K]
    options : ModelOptions or None
        Prototype modelling choices.

    Returns
    -------
    ndarray
        ``(k, 2)``: ``mu/mu_ref w`` and ``D L w / sqrt(w^2 + w_s^2)`` with the Coulomb load
        ``L`` of ``_mvm_laws.coulomb_load_pa`` (the mean-value model's own law). [SI]
    """
    opt = options or ModelOptions()
    fl = fluid_of(pump, opt)
    sgeo = slot_geometry(pump)
    w = np.asarray(points.speed_rad_s, dtype=float)
    mur = fl.viscosity_pa_s(points.temp_k) / float(fl.viscosity_pa_s(reference_temp_k))
    pa, pb, pc = np.broadcast_arrays(
        np.asarray(points.p_a_pa, dtype=float),
        np.asarray(points.p_b_pa, dtype=float),
        np.asarray(points.p_case_pa, dtype=float),
    )
    load = np.array(
        [
            lw.coulomb_load_pa(float(a), float(b), float(c), sgeo.load_weight_a,
                               sgeo.load_weight_b, DP_SMOOTHING_PA)[0]
            for a, b, c in zip(pa.ravel(), pb.ravel(), pc.ravel(), strict=True)
        ]
    ).reshape(pa.shape)  # fmt: skip
    sg = w / np.sqrt(w * w + opt.speed_smoothing_rad_s**2)
    d = pump.geometry.displacement_m3_rad
    return np.stack([mur * w, d * load * sg], axis=1)


def friction_equivalent(
    pump: ParameterSet,
    points: OperatingPoints,
    reference_temp_k: float,
    options: ModelOptions | None = None,
) -> tuple[float, float]:
    """Wilson viscous and Coulomb coefficients equivalent to the prototype's friction.

    Parameters
    ----------
    pump : ParameterSet
        Parameter set (faults applied).
    points : OperatingPoints
        Operating points of the projection (the run's; at least two distinct speeds).
    reference_temp_k : float
        Temperature at which ``c_v`` is stated. [K]
    options : ModelOptions or None
        Prototype modelling choices.

    Returns
    -------
    viscous_friction_n_m_s_rad : float
        ``c_v``. [N m s/rad]
    coulomb_friction_coefficient : float
        ``C_f``. [-]

    Notes
    -----
    Unweighted least squares of :func:`mechanical_loss_torque_n_m` on
    :func:`friction_basis` over the points (the EKF weights its torque innovations equally
    too). Points at standstill carry no information and do not change the result.
    """
    y = mechanical_loss_torque_n_m(pump, points, options)
    b = friction_basis(pump, points, reference_temp_k, options)
    coef, *_ = np.linalg.lstsq(b, y, rcond=None)
    return float(coef[0]), float(coef[1])


def sensor_bias_pa(faults: Iterable[FaultInstance] = ()) -> float:
    """Offset of the port A pressure sensor that a list of faults applies.

    Parameters
    ----------
    faults : iterable of FaultInstance
        Faults (pump faults are ignored).

    Returns
    -------
    float
        Sum of the ``add`` drifts of sensor faults on ``p_a_pa``. [Pa]
    """
    total = 0.0
    for f in faults:
        if f.spec.kind != "sensor":
            continue
        for drift, channel in zip(f.spec.drifts, f.spec.targets(), strict=True):
            if channel == "p_a_pa" and drift.op == "add":
                total += float(drift.quantity(f.severity, 0.0))
    return total


def bulk_modulus_eff_pa(
    pump: ParameterSet,
    air_fraction: float,
    p_pa: float,
    temp_k: float,
    options: ModelOptions | None = None,
) -> float:
    """Effective bulk modulus of the pump's fluid with free air (``physics.fluid``).

    Parameters
    ----------
    pump : ParameterSet
        Parameter set (its fluid).
    air_fraction : float
        Free-air volume fraction at atmospheric pressure. [-]
    p_pa : float
        Pressure. [Pa]
    temp_k : float
        Temperature. [K]
    options : ModelOptions or None
        Prototype modelling choices.

    Returns
    -------
    float
        Tangent modulus ``K_e``, isothermal air (the prototype's choice). [Pa]
    """
    fl = fluid_of(pump, options)
    kl = float(fl.liquid_modulus_pa(temp_k)) + fl.bulk_modulus_slope * p_pa
    return float(effective_bulk_modulus_pa(p_pa, kl, air_fraction, fl.p_atm_pa, 1.0))


def equivalent_health(
    pump: ParameterSet,
    conditions: Conditions,
    *,
    points: OperatingPoints | None = None,
    faults: Iterable[FaultInstance] = (),
    load_orifice_area_m2: float = math.nan,
    options: ModelOptions | None = None,
) -> dict[str, float]:
    """The health parameters equivalent to a prototype parameter set.

    Parameters
    ----------
    pump : ParameterSet
        Parameter set, faults applied (the nominal one gives the healthy values).
    conditions : Conditions
        Reference temperature, speed and charge pressure.
    points : OperatingPoints or None
        Operating points of the friction projection (default :meth:`OperatingPoints.default`).
    faults : iterable of FaultInstance
        Faults of the run; only sensor faults matter here (``p_a_bias_pa``).
    load_orifice_area_m2 : float
        Test load orifice area, reported as the nuisance parameter (NaN if unknown). [m2]
    options : ModelOptions or None
        Prototype modelling choices.

    Returns
    -------
    dict
        Every name of :data:`PARAMETER_NAMES` and :data:`DERIVED_NAMES`. [SI]

    Examples
    --------
    >>> from pumpfdi.params import load_pump
    >>> h = equivalent_health(load_pump("eha-mbd7"), Conditions(313.15, 418.9, 50e5))
    >>> f"{h['drain_a_conductance_m3_s_pa']:.3e}", h["check_a_leak_area_m2"]
    ('1.057e-12', 0.0)
    """
    lc = leakage_conductances(pump, conditions.temp_k, abs(conditions.speed_rad_s), options=options)
    pts = points or OperatingPoints.default(conditions)
    c_v, c_f = friction_equivalent(pump, pts, conditions.temp_k, options)
    cir = pump.circuit
    leak_a = getattr(cir, "check_a_leak_area_m2", None)
    leak_b = getattr(cir, "check_b_leak_area_m2", None)
    common = float(getattr(cir, "check_leak_area_m2", 0.0) or 0.0)
    air = float(pump.fluid.air_fraction)
    out = {
        "cross_port_conductance_m3_s_pa": lc.port_port_land_m3_s_pa,
        "drain_a_conductance_m3_s_pa": lc.port_drain_m3_s_pa("a"),
        "drain_b_conductance_m3_s_pa": lc.port_drain_m3_s_pa("b"),
        "piston_couette_m3_rad": piston_couette_m3_rad(pump, options),
        # closed valve: opening 0 -> area = leak area (physics.components)
        "check_a_leak_area_m2": float(
            check_valve_area_m2(0.0, cir.check_area_m2, common if leak_a is None else leak_a)
        ),
        "check_b_leak_area_m2": float(
            check_valve_area_m2(0.0, cir.check_area_m2, common if leak_b is None else leak_b)
        ),
        "air_fraction": air,
        "viscous_friction_n_m_s_rad": c_v,
        "coulomb_friction_coefficient": c_f,
        "p_a_bias_pa": sensor_bias_pa(faults),
        "accumulator_capacitance_m3_pa": float(
            accumulator_capacitance_m3_pa(
                conditions.charge_pa,
                cir.accumulator_precharge_pa,
                cir.accumulator_volume_m3,
                cir.polytropic_index,
                0.02 * cir.accumulator_precharge_pa,
            )
        ),
        "load_orifice_area_m2": float(load_orifice_area_m2),
        "bulk_modulus_eff_pa": bulk_modulus_eff_pa(
            pump, air, conditions.charge_pa, conditions.temp_k, options
        ),
    }
    return out


def bulk_modulus_gradient(
    pump: ParameterSet, air_fraction: float, conditions: Conditions, options: ModelOptions | None
) -> float:
    """``d bulk_modulus_eff_pa / d air_fraction`` at the reference conditions. [Pa]"""
    fl = fluid_of(pump, options)
    k0t = float(fl.liquid_modulus_pa(conditions.temp_k))
    _, _, dkx = lw.effective_modulus(
        conditions.charge_pa, air_fraction, k0t, fl.bulk_modulus_slope, fl.p_atm_pa
    )
    return float(dkx)


def as_vector(values: Mapping[str, float]) -> Array:
    """Parameter values in :data:`PARAMETER_NAMES` order. [SI]"""
    return np.array([float(values[name]) for name in PARAMETER_NAMES], dtype=np.float64)
