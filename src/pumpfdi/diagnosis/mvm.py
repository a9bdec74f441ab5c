"""Reduced-order mean-value model (MVM) of the EHA pump in its charge circuit, for the EKF.

Four pressure nodes instead of the prototype's ``n + 10`` states: power lines A and B (with
the chambers open to them), pump case and charge accumulator. The piston-level ripple is
averaged out (one value per shaft revolution), the leakage paths are lumped into the health
parameters of :mod:`pumpfdi.diagnosis.health`, which the EKF carries as augmented random-walk
states. Inputs: measured shaft speed and fluid temperature. Measurements: the four pressures,
the pump port flows, the case drain flow and the shaft torque. The right-hand side, its exact
Jacobian and the measurement model are compiled with numba
(:mod:`pumpfdi.diagnosis._mvm_kernel`); at the 20 kHz log rate it runs about 9x faster than
real time and 200x faster than the same code in plain Python (``benchmarks/bench_ekf.py``).

Equations (booked as mass over the reference density, with the mean density ratio ``r`` of the
two nodes of each path, exactly as the prototype books its flows so that both conserve mass
the same way):

* node ``i``: ``r_i C_i(p_i) dp_i/dt = sum of booked inflows`` (control volume, ``000`` eq. 3;
  Merritt 1967 sec. 5.2), ``C_A = V_la (1/K_e + 1/K_wall) + V_ch,A / K_e`` with the mean volume
  of the chambers open to A, ``C_C = V_case/K_e``, ``C_S`` = polytropic accumulator
  (``physics.components``) + port volume; ``K_e`` with free air (``physics.fluid``, Merritt);
* pump into A: ``r_A D w`` (kinematic flow, ``002`` eq. 7) minus the lumped drain leakage
  ``G_AD (p_A - p_C)`` and cross-port leakage ``G_AB (p_A - p_B)`` (laminar gap and land laws,
  ``003`` eq. 3 and sub-models 3 and 5), minus the compression flow of the chambers that open
  to A at a dead centre, ``n |w| / 2 pi * V_dc * int r/K_e dp`` (the pre-compression volume
  loss of Ivantysyn & Ivantysynova 2001 ch. 5), plus the Couette drag of the pistons
  (``003`` eq. 3, velocity term, averaged over a revolution); the same for B;
* circuit: case -> accumulator conductance, re-feeding check valves with their leak areas and
  relief valves (``physics.components`` opening laws, orifice law ``002`` eq. 17), the load
  orifice A -> B; with the ``ports`` load the lines are ideal sources (random walks that follow
  their sensors) and the case drains to a reservoir at the charge pressure;
* torque: ``D_t (p_A - p_B)`` plus the hydraulic loss of the kidney slots (a map from the
  piston-level chamber model, :func:`chamber_calibration`), plus Wilson's viscous and Coulomb
  friction
  ``c_v w + C_f D L sgn(w)`` (W. E. Wilson, *Positive-displacement pumps and fluid
  motors*, 1950; N. D. Manring, *Fluid Power Pumps and Motors*, McGraw-Hill 2013, ch. 3;
  McCandlish & Dorey, Proc. IMechE 198B, 1984, doi:10.1243/PIME_PROC_1984_198_070_02). The
  Coulomb load ``L = 2 (w_A (p_A - p_C) + w_B (p_B - p_C))`` (``_mvm_laws.coulomb_load_pa``)
  is what loads the prototype's friction kernels: the piston forces, i.e. every chamber's
  pressure above the case (SKF bearing loads ``003`` eq. 1-2, the gaps' pressure shear
  eq. 3). It is Wilson's ``|p_A - p_B|`` only while the low-pressure port sits at the case
  pressure; in a reversal both lines are pressurised and ``|p_A - p_B|`` missed up to 60 % of
  the loss torque (33 mN m of 48 at 108 rad/s, 88.5 / 76.6 bar on the pre-flight profile).

Discretisation: backward Euler with (backtracking) Newton iterations at the log sample interval
(the case and an open check valve are stiff, time constants of 10-30 us), so the discrete
transition and its Jacobian ``d x_{k+1} / d x_k = (I - h J)^-1`` are exact for the discrete map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Final

import numpy as np
import numpy.typing as npt

from pumpfdi.diagnosis import _mvm_kernel as K
from pumpfdi.errors import ConfigError
from pumpfdi.params import ParameterSet
from pumpfdi.physics.fluid import density_kg_m3, walther_kinematic_viscosity_m2_s
from pumpfdi.physics.kinematics import chamber_volume_m3
from pumpfdi.physics.orifices import kidney_slot_area_m2
from pumpfdi.prototype import leakage_conductances
from pumpfdi.prototype.conductances import LeakageConductances
from pumpfdi.prototype.layout import pidx
from pumpfdi.prototype.model import ModelArrays, ModelOptions, build_arrays

Array = npt.NDArray[np.float64]

#: Loads the mean-value model represents.
LOADS: Final = ("orifice", "ports")
#: Measured channels, in the order of the measurement vector.
MEASUREMENTS: Final = K.MEASUREMENTS
#: Node pressure state names.
NODE_NAMES: Final = ("p_a_pa", "p_b_pa", "p_case_pa", "p_acc_pa")
#: Width of the smooth magnitude of the Coulomb load (``_mvm_laws.coulomb_load_pa``). Assumed
#: 0.1 bar: below any pressure sensor's resolution that matters here, wide enough to keep the
#: torque Jacobian bounded. [Pa]
DP_SMOOTHING_PA: Final = 1e4
_ANGLE_POINTS: Final = 7200


def _p(prm: Array, name: str) -> float:
    return float(prm[pidx(name)])


_ARRAYS: dict[tuple[str, ModelOptions], ModelArrays] = {}


def model_arrays(pump: ParameterSet, options: ModelOptions | None = None) -> ModelArrays:
    """The prototype's parameter arrays of ``pump`` (``build_arrays``), cached by the
    parameter-set hash (an estimate asks for them many times)."""
    key = (pump.params_hash, options or ModelOptions())
    hit = _ARRAYS.get(key)
    if hit is None:
        hit = build_arrays(pump, options)
        if len(_ARRAYS) >= 32:
            _ARRAYS.pop(next(iter(_ARRAYS)))
        _ARRAYS[key] = hit
    return hit


@dataclass(frozen=True)
class SlotGeometry:
    """Revolution-mean quantities of the kidney-slot timing, from the physics kernels.

    Attributes
    ----------
    open_a, open_b : ndarray
        Whether piston 0 is open to port A / B at each angle of ``angle_rad`` (area > 0).
    angle_rad : ndarray
        Shaft angles of one revolution. [rad]
    sin_a, sin_b : float
        ``int sin(phi) dphi`` over the angles open to A / B (``2`` and ``-2`` for ideal
        timing). [-]
    chamber_a_m3, chamber_b_m3 : float
        Mean total volume of the chambers open to A / B. [m3]
    odc_m3, idc_m3 : float
        Chamber volume at the middle of the dead zone around the outer / inner dead centre
        (the volume that is compressed or expanded when a chamber changes port). [m3]
    open_sin3 : float
        ``int |sin(phi)|^3 dphi`` over the fully open part of both slots. [-]
    load_weight_a, load_weight_b : float
        Revolution-mean weight of port A / B in a chamber's pressure: its share of the open
        slot area where a slot is open, one half in a dead zone (the chamber pressure of
        :func:`pumpfdi.diagnosis.health.mechanical_loss_torque_n_m`); they add up to 1. [-]
    """

    angle_rad: Array
    open_a: npt.NDArray[np.bool_]
    open_b: npt.NDArray[np.bool_]
    sin_a: float
    sin_b: float
    chamber_a_m3: float
    chamber_b_m3: float
    odc_m3: float
    idc_m3: float
    open_sin3: float
    load_weight_a: float
    load_weight_b: float


def slot_geometry(pump: ParameterSet) -> SlotGeometry:
    """Revolution means of the slot timing of ``pump`` (kidney-slot and volume kernels).

    Parameters
    ----------
    pump : ParameterSet
        Parameter set.

    Returns
    -------
    SlotGeometry
        Open-angle masks, sine integrals, chamber volumes and dead-centre volumes.

    Examples
    --------
    >>> from pumpfdi.params import load_pump
    >>> s = slot_geometry(load_pump("eha-mbd7"))
    >>> round(s.sin_a, 2), round(s.sin_b, 2)
    (2.0, -2.0)
    """
    g = pump.geometry
    n = g.n_pistons
    th = np.linspace(0.0, 2.0 * math.pi, _ANGLE_POINTS, endpoint=False)
    dth = 2.0 * math.pi / _ANGLE_POINTS
    args = (g.port_width_rad, g.slot_full_area_m2, g.groove_angle_rad, g.groove_area_m2)
    area_a = np.asarray(kidney_slot_area_m2(th, g.slot_a_start_rad, g.slot_a_end_rad, *args))
    area_b = np.asarray(kidney_slot_area_m2(th, g.slot_b_start_rad, g.slot_b_end_rad, *args))
    open_a = area_a > 0.0
    open_b = area_b > 0.0
    vol = np.asarray(
        chamber_volume_m3(th, g.stroke_amplitude_m, g.piston_area_m2, g.dead_volume_m3)
    )
    s = np.sin(th)
    dead = ~(open_a | open_b)

    def dead_centre_volume(centre: float) -> float:
        # middle of the dead zone nearest to ``centre`` (the dead centre itself if none)
        near = np.abs(np.angle(np.exp(1j * (th - centre)))) < 0.5 * math.pi
        idx = np.flatnonzero(dead & near)
        if idx.size == 0:
            return float(
                chamber_volume_m3(centre, g.stroke_amplitude_m, g.piston_area_m2, g.dead_volume_m3)
            )
        ang = np.angle(np.mean(np.exp(1j * th[idx])))
        return float(
            chamber_volume_m3(ang, g.stroke_amplitude_m, g.piston_area_m2, g.dead_volume_m3)
        )

    tot = area_a + area_b
    weight_a = np.where(tot > 0.0, area_a / np.where(tot > 0.0, tot, 1.0), 0.5)
    full = (area_a >= g.slot_full_area_m2 * (1 - 1e-9)) | (
        area_b >= g.slot_full_area_m2 * (1 - 1e-9)
    )
    return SlotGeometry(
        angle_rad=th,
        open_a=open_a,
        open_b=open_b,
        sin_a=float(np.sum(s[open_a]) * dth),
        sin_b=float(np.sum(s[open_b]) * dth),
        chamber_a_m3=float(n * np.mean(vol * open_a)),
        chamber_b_m3=float(n * np.mean(vol * open_b)),
        odc_m3=dead_centre_volume(0.0),
        idc_m3=dead_centre_volume(math.pi),
        open_sin3=float(np.sum(np.abs(s[full]) ** 3) * dth),
        load_weight_a=float(np.mean(weight_a)),
        load_weight_b=float(1.0 - np.mean(weight_a)),
    )


@dataclass(frozen=True)
class Fluid:
    """Fluid constants of the prototype's laws (``physics.fluid``), from ``build_arrays``.

    Attributes
    ----------
    walther_a, walther_b : float
        Walther viscosity constants. [-]
    density_ref_kg_m3 : float
        Density at the reference temperature and atmospheric pressure. [kg/m3]
    temp_ref_k : float
        Reference temperature of the fluid data. [K]
    thermal_expansion_1_k : float
        Volumetric thermal expansion coefficient. [1/K]
    bulk_modulus_ref_pa : float
        Liquid bulk modulus at the reference temperature. [Pa]
    bulk_modulus_slope : float
        Pressure slope ``K'`` of the tangent modulus. [-]
    bulk_modulus_temp_coeff_1_k : float
        Temperature coefficient of the bulk modulus. [1/K]
    p_atm_pa : float
        Atmospheric (air reference) pressure. [Pa]
    """

    walther_a: float
    walther_b: float
    density_ref_kg_m3: float
    temp_ref_k: float
    thermal_expansion_1_k: float
    bulk_modulus_ref_pa: float
    bulk_modulus_slope: float
    bulk_modulus_temp_coeff_1_k: float
    p_atm_pa: float

    def density_kg_m3(self, temp_k: npt.ArrayLike) -> Array:
        """Liquid density at atmospheric pressure. [kg/m3]"""
        return np.asarray(
            density_kg_m3(
                self.p_atm_pa, np.asarray(temp_k, dtype=float), self.density_ref_kg_m3,
                self.p_atm_pa, self.temp_ref_k, self.thermal_expansion_1_k,
                self.bulk_modulus_ref_pa, self.bulk_modulus_slope,
                self.bulk_modulus_temp_coeff_1_k,
            ),
            dtype=float,
        )  # fmt: skip

    def viscosity_pa_s(self, temp_k: npt.ArrayLike) -> Array:
        """Dynamic viscosity at atmospheric pressure (Walther law x density). [Pa s]"""
        t = np.asarray(temp_k, dtype=float)
        nu = walther_kinematic_viscosity_m2_s(t, self.walther_a, self.walther_b)
        return np.asarray(nu * self.density_kg_m3(t), dtype=float)

    def liquid_modulus_pa(self, temp_k: npt.ArrayLike) -> Array:
        """Liquid bulk modulus at zero gauge pressure, ``K0 exp(-c (T - T0))``. [Pa]"""
        t = np.asarray(temp_k, dtype=float)
        return np.asarray(
            self.bulk_modulus_ref_pa
            * np.exp(-self.bulk_modulus_temp_coeff_1_k * (t - self.temp_ref_k)),
            dtype=float,
        )


def fluid_of(pump: ParameterSet, options: ModelOptions | None = None) -> Fluid:
    """The prototype's fluid constants for ``pump`` (same values its right-hand side uses).

    Parameters
    ----------
    pump : ParameterSet
        Parameter set.
    options : ModelOptions or None
        Prototype modelling choices.

    Returns
    -------
    Fluid
        Fluid constants.
    """
    prm = model_arrays(pump, options).prm
    return Fluid(
        walther_a=_p(prm, "walther_a"),
        walther_b=_p(prm, "walther_b"),
        density_ref_kg_m3=_p(prm, "density_ref_kg_m3"),
        temp_ref_k=_p(prm, "fluid_temp_ref_k"),
        thermal_expansion_1_k=_p(prm, "thermal_expansion_1_k"),
        bulk_modulus_ref_pa=_p(prm, "bulk_modulus_ref_pa"),
        bulk_modulus_slope=_p(prm, "bulk_modulus_slope"),
        bulk_modulus_temp_coeff_1_k=_p(prm, "bulk_modulus_temp_coeff_1_k"),
        p_atm_pa=_p(prm, "air_ref_pressure_pa"),
    )


@dataclass(frozen=True)
class ChamberCalibration:
    """Hydraulic torque of the pump from the piston-level chamber model.

    :func:`_mvm_kernel.chamber_revolution` solves one chamber between ports held at constant
    pressures (the prototype's ``ports`` test: the same kernels and chamber law, ``000``
    eq. 3, with the chamber's nominal leakage) for one periodic revolution. Its mean pressure
    torque, less the displacement torque ``D_t (p_A - p_B)``, is the hydraulic loss: throttling
    in the kidney slots (the ``rho w^2`` term of McCandlish & Dorey 1984,
    doi:10.1243/PIME_PROC_1984_198_070_02) and the compression and expansion at the slot
    ends, which grows with the pressure rise and depends on the direction of rotation because
    the relief grooves sit at one end of each slot. It is tabulated on a grid of speeds
    (``0, 1/4, ..., 5/4`` of ``speed_rad_s``) and pressure rises (``0`` and ``dp_pa``) in both
    directions.

    Attributes
    ----------
    torque_n_m : ndarray
        ``(2, 6, 2)``: direction (forward ``w > 0``, reverse), speed node, pressure node;
        magnitude of the hydraulic torque (its sign is the speed's). [N m]
    speed_rad_s, dp_pa, temp_k, charge_pa : float
        Map speed, map pressure rise, temperature and charge (suction and case) pressure.
        [rad/s], [Pa], [K], [Pa]
    """

    torque_n_m: Array
    speed_rad_s: float
    dp_pa: float
    temp_k: float
    charge_pa: float


def chamber_calibration(
    pump: ParameterSet,
    *,
    speed_rad_s: float,
    dp_pa: float,
    temp_k: float,
    charge_pa: float,
    options: ModelOptions | None = None,
    steps: int = 1800,
) -> ChamberCalibration:
    """Hydraulic torque map of the pump from the chamber model.

    Parameters
    ----------
    pump : ParameterSet
        Nominal parameter set.
    speed_rad_s : float
        Map speed (its magnitude; both directions are solved). [rad/s]
    dp_pa : float
        Map pressure rise of the delivering port over the charge pressure. [Pa]
    temp_k : float
        Fluid temperature. [K]
    charge_pa : float
        Pressure of the suction port and the case. [Pa]
    options : ModelOptions or None
        Prototype modelling choices.
    steps : int
        Backward-Euler steps per revolution of the chamber model (two revolutions each). At
        4000 rpm and 98.5 bar, 1800 steps give the forward torque within 1e-5 N m and the
        reverse torque (relief groove at the slot's far end: a sharper compression) within
        2e-4 N m of 7200 steps (measured; 0.2 % of the loss torque). [-]

    Returns
    -------
    ChamberCalibration
        The map.

    Examples
    --------
    >>> from pumpfdi.params import load_pump
    >>> cal = chamber_calibration(load_pump("eha-mbd7"), speed_rad_s=418.9, dp_pa=98.5e5,
    ...                           temp_k=313.15, charge_pa=50e5)
    >>> # prototype (ports load, 4000 rpm, 98.5 bar, rtol 1e-6; revolution-mean chamber
    >>> # pressure torque less D_t dp): 0.0205 (forward), 0.0134 N m (reverse)
    >>> [round(float(t), 3) for t in cal.torque_n_m[:, 4, 1]]
    [0.021, 0.012]
    """
    # the map is smooth in its reference point: round it so repeated runs at about the same
    # conditions (a fleet's pre-flight checks) share one computation
    key = (
        pump.params_hash,
        round(max(abs(float(speed_rad_s)), 10.0), 0),
        round(max(abs(float(dp_pa)), 1e6), -4),
        round(float(temp_k), 1),
        round(float(charge_pa), -4),
        options or ModelOptions(),
        int(steps),
    )
    hit = _CALIBRATIONS.get(key)
    if hit is None:
        hit = _chamber_calibration(pump, *key[1:])
        if len(_CALIBRATIONS) >= 64:
            _CALIBRATIONS.pop(next(iter(_CALIBRATIONS)))
        _CALIBRATIONS[key] = hit
    return hit


_CALIBRATIONS: dict[tuple[object, ...], ChamberCalibration] = {}


def _chamber_calibration(
    pump: ParameterSet,
    w: float,
    dp: float,
    temp_k: float,
    charge_pa: float,
    opt: ModelOptions,
    steps: int,
) -> ChamberCalibration:
    g = pump.geometry
    fl = fluid_of(pump, opt)
    rho = float(fl.density_kg_m3(temp_k))
    k0t = float(fl.liquid_modulus_pa(temp_k))
    lc = leakage_conductances(pump, temp_k, w, options=opt, angle_points=720)
    g_leak = float(np.mean(np.add(lc.piston_gap_m3_s_pa, lc.chamber_land_m3_s_pa)))
    geo = np.array(
        [
            g.piston_area_m2, g.stroke_amplitude_m, g.dead_volume_m3, g.slot_a_start_rad,
            g.slot_a_end_rad, g.slot_b_start_rad, g.slot_b_end_rad, g.port_width_rad,
            g.slot_full_area_m2, g.groove_angle_rad, g.groove_area_m2,
            opt.discharge_coefficient, opt.orifice_laminar_dp_pa, g_leak,
            fl.bulk_modulus_slope, fl.p_atm_pa,
        ],
        dtype=np.float64,
    )  # fmt: skip
    n = g.n_pistons
    x0 = float(pump.fluid.air_fraction)
    sg = slot_geometry(pump)
    dt = n * g.piston_area_m2 * g.stroke_amplitude_m * (sg.sin_a - sg.sin_b) / (4.0 * math.pi)
    table = np.zeros((2, K.TM_SPEEDS, 2))
    for i_dir, sgn in enumerate((1.0, -1.0)):
        for j in range(1, K.TM_SPEEDS):
            om = sgn * w * j / 4.0
            for k, rise in enumerate((0.0, dp)):
                pa, pb = (charge_pa + rise, charge_pa) if sgn > 0 else (charge_pa, charge_pa + rise)
                *_, tq = K.chamber_revolution(geo, om, pa, pb, charge_pa, rho, k0t, x0, steps, 2)
                table[i_dir, j, k] = sgn * (n * tq - dt * (pa - pb))
    return ChamberCalibration(
        torque_n_m=_readonly(table),
        speed_rad_s=w,
        dp_pa=dp,
        temp_k=float(temp_k),
        charge_pa=float(charge_pa),
    )


def model_constants(
    pump: ParameterSet,
    load: str,
    calibration: ChamberCalibration,
    options: ModelOptions | None = None,
    gap_ref_m3_s_pa: tuple[float, float] = (0.0, 0.0),
) -> Array:
    """The known design of pump and circuit as the MVM's constant vector.

    Parameters
    ----------
    pump : ParameterSet
        The pump's nominal parameter set (what the diagnosing side knows of its design).
    load : {"orifice", "ports"}
        Load of the run.
    calibration : ChamberCalibration
        Hydraulic torque map (:func:`chamber_calibration`).
    options : ModelOptions or None
        Prototype modelling choices (wall compliance, discharge coefficient, ...).
    gap_ref_m3_s_pa : tuple of float
        The nominal pump's piston-gap part of the port A and B drain conductances at the
        model's reference temperature and speed (:meth:`MeanValueModel.for_pump`). [m3/(s Pa)]

    Returns
    -------
    ndarray
        Constants in the order of ``_mvm_kernel.CONSTANT_NAMES``. [SI]
    """
    if load not in LOADS:
        raise ConfigError(f"load: the mean-value model represents {', '.join(LOADS)}, not {load!r}")
    opt = options or ModelOptions()
    arr = model_arrays(pump, opt)
    prm = arr.prm
    g = pump.geometry
    cir = pump.circuit
    sg = slot_geometry(pump)
    sa = g.piston_area_m2 * g.stroke_amplitude_m
    n = g.n_pistons
    cd = opt.discharge_coefficient
    values = {
        "displacement_m3_rad": g.displacement_m3_rad,
        "n_pistons": float(n),
        "line_a_volume_m3": cir.line_a_volume_m3,
        "line_b_volume_m3": cir.line_b_volume_m3,
        "chamber_a_volume_m3": sg.chamber_a_m3,
        "chamber_b_volume_m3": sg.chamber_b_m3,
        # forward: A gets chambers at the outer dead centre, B at the inner; reverse swaps
        "compression_a_fwd_m3": sg.odc_m3,
        "compression_b_fwd_m3": sg.idc_m3,
        "compression_a_rev_m3": sg.idc_m3,
        "compression_b_rev_m3": sg.odc_m3,
        "case_volume_m3": cir.case_volume_m3,
        "case_acc_conductance_m3_s_pa": cir.case_accumulator_conductance_m3_s_pa,
        "acc_ref_pressure_pa": calibration.charge_pa,
        "acc_polytropic_index": cir.polytropic_index,
        "acc_port_volume_m3": opt.accumulator_port_volume_m3,
        "cv_crack_dp_pa": cir.check_cracking_dp_pa,
        "cv_full_dp_pa": cir.check_full_open_dp_pa,
        "cv_area_m2": cir.check_area_m2,
        "rv_setting_pa": cir.relief_setting_pa,
        "rv_full_pa": cir.relief_full_open_dp_pa,
        "rv_area_m2": cir.relief_area_m2,
        "discharge_coefficient": cd,
        "orifice_laminar_dp_pa": opt.orifice_laminar_dp_pa,
        "wall_bulk_modulus_pa": opt.wall_bulk_modulus_pa,
        "bulk_modulus_slope": _p(prm, "bulk_modulus_slope"),
        "air_ref_pressure_pa": _p(prm, "air_ref_pressure_pa"),
        "torque_displacement_m3_rad": n * sa * (sg.sin_a - sg.sin_b) / (4.0 * math.pi),
        "speed_smoothing_rad_s": opt.speed_smoothing_rad_s,
        "dp_smoothing_pa": DP_SMOOTHING_PA,
        "load_code": float(K.LOAD_PORTS if load == "ports" else K.LOAD_ORIFICE),
        "torque_map_speed_rad_s": calibration.speed_rad_s,
        "torque_map_dp_pa": calibration.dp_pa,
    }
    tm = np.asarray(calibration.torque_n_m)
    for i, d in enumerate(("fwd", "rev")):
        for j in range(K.TM_SPEEDS):
            for k in range(2):
                values[f"torque_map_{d}_{j}_{k}_n_m"] = float(tm[i, j, k])
    values["load_weight_a"] = sg.load_weight_a
    values["load_weight_b"] = sg.load_weight_b
    values["gap_a_ref_m3_s_pa"] = float(gap_ref_m3_s_pa[0])
    values["gap_b_ref_m3_s_pa"] = float(gap_ref_m3_s_pa[1])
    values["couette_ref_m3_rad"] = piston_couette_m3_rad(pump, options)
    c = np.array([float(values[name]) for name in K.CONSTANT_NAMES], dtype=np.float64)
    if not np.all(np.isfinite(c)):
        bad = [k for k, v in zip(K.CONSTANT_NAMES, c, strict=True) if not math.isfinite(v)]
        raise ConfigError(f"mean-value model constants not finite: {', '.join(bad)}")
    return c


@dataclass(frozen=True)
class MeanValueModel:
    """The mean-value model of one pump, load and reference condition.

    Build it with :meth:`for_pump`. Health parameters that are conductances and the viscous
    friction are stated at ``reference_temp_k`` and ``reference_speed_rad_s``; the model scales
    them with the viscosity ratio and the speed dependence of the drain paths at other
    conditions: the plate lands' and the piston gaps' factors separately
    (``pumpfdi.prototype.leakage_conductances`` of the nominal pump), the gaps' share following
    the estimated clearance (``_mvm_kernel``, leakage block).

    Attributes
    ----------
    load : str
        ``"orifice"`` or ``"ports"``.
    constants : ndarray
        Constant vector (``_mvm_kernel.CONSTANT_NAMES``). [SI]
    fluid : Fluid
        Fluid constants.
    reference_temp_k : float
        Temperature at which the health parameters are stated. [K]
    reference_speed_rad_s : float
        Speed at which the drain conductances are stated. [rad/s]
    speed_grid_rad_s : ndarray
        Speeds of the tabulated drain-conductance speed factors. [rad/s]
    drain_factor_a, drain_factor_b : ndarray
        ``G_land(w) / G_land(w_ref)`` of the plate-land drain paths of port A / B on the grid
        (nominal pump). [-]
    gap_excess_a, gap_excess_b : ndarray
        ``G_gap(w) / G_gap(w_ref)`` of the piston gaps' drain of port A / B minus the land
        factor, on the grid (nominal pump): the drain at speed ``w`` is ``G_ref
        drain_factor + G_gap,ref gap_excess``, ``G_gap,ref`` following the estimated
        clearance (``_mvm_kernel``). [-]
    calibration : ChamberCalibration
        The chamber-model hydraulic torque map.
    """

    load: str
    constants: Array
    fluid: Fluid
    reference_temp_k: float
    reference_speed_rad_s: float
    speed_grid_rad_s: Array
    drain_factor_a: Array
    drain_factor_b: Array
    gap_excess_a: Array
    gap_excess_b: Array
    calibration: ChamberCalibration
    _frozen: npt.NDArray[np.bool_] = field(repr=False, default_factory=lambda: np.zeros(4, bool))

    @classmethod
    def for_pump(
        cls,
        pump: ParameterSet,
        *,
        load: str = "orifice",
        reference_temp_k: float,
        reference_speed_rad_s: float,
        reference_dp_pa: float = 100e5,
        charge_pa: float | None = None,
        options: ModelOptions | None = None,
        max_speed_rad_s: float | None = None,
    ) -> MeanValueModel:
        """Mean-value model of ``pump`` (its nominal design) for one load and reference.

        Parameters
        ----------
        pump : ParameterSet
            Nominal parameter set of the pump.
        load : {"orifice", "ports"}
            Load of the run.
        reference_temp_k : float
            Reference temperature of the health parameters. [K]
        reference_speed_rad_s : float
            Reference speed of the drain conductances. [rad/s]
        reference_dp_pa : float
            Port pressure difference of the chamber-model calibration. [Pa]
        charge_pa : float or None
            Charge pressure of the calibration (default the pump's). [Pa]
        options : ModelOptions or None
            Prototype modelling choices.
        max_speed_rad_s : float or None
            Highest speed to tabulate (default: the pump's maximum speed). [rad/s]

        Returns
        -------
        MeanValueModel
            The model.
        """
        cal = chamber_calibration(
            pump,
            speed_rad_s=reference_speed_rad_s,
            dp_pa=reference_dp_pa,
            temp_k=reference_temp_k,
            charge_pa=pump.circuit.charge_pressure_pa if charge_pa is None else charge_pa,
            options=options,
        )
        top = max_speed_rad_s or pump.shaft.max_speed_rad_s
        top = max(float(top), abs(reference_speed_rad_s), 1.0)
        grid = np.linspace(0.0, top * 1.05, 8)
        # each port's drain split into the piston gaps (their eccentricity grows with speed)
        # and the plate lands, on the speed grid and at the reference
        parts = [
            _drain_parts(
                leakage_conductances(pump, reference_temp_k, w, options=options, angle_points=720)
            )
            for w in (*(float(v) for v in grid), abs(reference_speed_rad_s))
        ]
        tab = np.asarray(parts[:-1])  # (speed, [gap a, land a, gap b, land b])
        ref = np.asarray(parts[-1])
        c = model_constants(pump, load, cal, options, (float(ref[0]), float(ref[2])))
        land_a = tab[:, 1] / ref[1]  # the lands' speed factor, and the gaps' excess over it
        land_b = tab[:, 3] / ref[3]
        excess_a = tab[:, 0] / ref[0] - land_a
        excess_b = tab[:, 2] / ref[2] - land_b
        frozen = np.array([load == "ports", load == "ports", False, load == "ports"])
        return cls(
            load=load,
            constants=_readonly(c),
            fluid=fluid_of(pump, options),
            reference_temp_k=float(reference_temp_k),
            reference_speed_rad_s=float(reference_speed_rad_s),
            speed_grid_rad_s=_readonly(grid),
            drain_factor_a=_readonly(land_a),
            drain_factor_b=_readonly(land_b),
            gap_excess_a=_readonly(excess_a),
            gap_excess_b=_readonly(excess_b),
            calibration=cal,
            _frozen=frozen,
        )

    @property
    def frozen_nodes(self) -> npt.NDArray[np.bool_]:
        """Nodes that are ideal sources (not integrated) for this load."""
        return self._frozen.copy()

    def inputs(self, speed_rad_s: npt.ArrayLike, temp_k: npt.ArrayLike) -> Array:
        """Input vectors for speeds and temperatures (broadcast), shape ``(k, NU)``.

        Parameters
        ----------
        speed_rad_s : array_like
            Shaft speed. [rad/s]
        temp_k : array_like
            Fluid temperature. [K]

        Returns
        -------
        ndarray
            Rows ``[w, mu/mu_ref, rho0, K0, G_A(w)/G_A(w_ref), G_B(w)/G_B(w_ref)]``. [SI]
        """
        w, t = np.broadcast_arrays(
            np.atleast_1d(np.asarray(speed_rad_s, dtype=float)),
            np.atleast_1d(np.asarray(temp_k, dtype=float)),
        )
        mu_ref = float(self.fluid.viscosity_pa_s(self.reference_temp_k))
        u = np.empty((w.size, K.NU))
        u[:, K.U_OM] = w
        u[:, K.U_MUR] = self.fluid.viscosity_pa_s(t) / mu_ref
        u[:, K.U_RHO] = self.fluid.density_kg_m3(t)
        u[:, K.U_K0] = self.fluid.liquid_modulus_pa(t)
        aw = np.abs(w)
        u[:, K.U_SA] = np.interp(aw, self.speed_grid_rad_s, self.drain_factor_a)
        u[:, K.U_SB] = np.interp(aw, self.speed_grid_rad_s, self.drain_factor_b)
        u[:, K.U_DA] = np.interp(aw, self.speed_grid_rad_s, self.gap_excess_a)
        u[:, K.U_DB] = np.interp(aw, self.speed_grid_rad_s, self.gap_excess_b)
        return u

    def rhs(self, x: npt.ArrayLike, u: npt.ArrayLike) -> tuple[Array, Array]:
        """Node pressure rates and their Jacobian.

        Parameters
        ----------
        x : array_like
            State (``NX``): node pressures then parameters. [SI]
        u : array_like
            Input vector (one row of :meth:`inputs`). [SI]

        Returns
        -------
        f : ndarray
            ``dp/dt`` of the four nodes. [Pa/s]
        jac : ndarray
            ``df/dx``, shape ``(4, NX)``. [SI]
        """
        f = np.empty(K.N_P)
        jac = np.empty((K.N_P, K.NX))
        hh = np.empty(K.NZ)
        hj = np.empty((K.NZ, K.NX))
        wk = np.empty((K.N_WORK, K.NX))
        K.evaluate(_vec(x, K.NX), _vec(u, K.NU), self.constants, f, jac, hh, hj, False, wk)
        return f, jac

    def measure(self, x: npt.ArrayLike, u: npt.ArrayLike) -> tuple[Array, Array]:
        """Predicted measurements (``MEASUREMENTS`` order) and their Jacobian.

        Parameters
        ----------
        x : array_like
            State. [SI]
        u : array_like
            Input vector. [SI]

        Returns
        -------
        h : ndarray
            Measurements. [SI]
        hj : ndarray
            ``dh/dx``, shape ``(NZ, NX)``. [SI]
        """
        f = np.empty(K.N_P)
        jac = np.empty((K.N_P, K.NX))
        hh = np.empty(K.NZ)
        hj = np.empty((K.NZ, K.NX))
        wk = np.empty((K.N_WORK, K.NX))
        K.evaluate(_vec(x, K.NX), _vec(u, K.NU), self.constants, f, jac, hh, hj, True, wk)
        return hh, hj

    def propagate(
        self, x: npt.ArrayLike, u0: npt.ArrayLike, u1: npt.ArrayLike, dt_s: float, substeps: int
    ) -> tuple[Array, Array]:
        """State after ``dt_s`` (backward Euler, ``substeps`` steps) and its Jacobian.

        Parameters
        ----------
        x : array_like
            State at the start. [SI]
        u0, u1 : array_like
            Inputs at the start and the end (linear in between). [SI]
        dt_s : float
            Interval. [s]
        substeps : int
            Number of backward-Euler steps. [-]

        Returns
        -------
        x_next : ndarray
            State at the end. [SI]
        phi : ndarray
            ``d x_next / d x``, shape ``(NX, NX)``. [SI]

        Raises
        ------
        FloatingPointError
            A singular Newton matrix (non-physical state).
        """
        xo = np.empty(K.NX)
        phi = np.empty((K.NX, K.NX))
        status = K.propagate(
            _vec(x, K.NX), _vec(u0, K.NU), _vec(u1, K.NU), self.constants, float(dt_s),
            max(int(substeps), 1), self._frozen, xo, phi,
        )  # fmt: skip
        if status < 0:
            raise FloatingPointError("mean-value model: singular Newton matrix")
        return xo, phi

    def simulate(
        self,
        x0: npt.ArrayLike,
        time_s: npt.ArrayLike,
        speed_rad_s: npt.ArrayLike,
        temp_k: npt.ArrayLike,
    ) -> tuple[Array, Array]:
        """Open-loop simulation at the given sample times (one backward-Euler step each).

        Parameters
        ----------
        x0 : array_like
            Initial state. [SI]
        time_s : array_like
            Sample times. [s]
        speed_rad_s, temp_k : array_like
            Inputs at the sample times. [rad/s], [K]

        Returns
        -------
        states : ndarray
            ``(k, NX)``. [SI]
        measurements : ndarray
            ``(k, NZ)``. [SI]
        """
        t = np.asarray(time_s, dtype=float)
        u = self.inputs(speed_rad_s, temp_k)
        if u.shape[0] == 1:
            u = np.repeat(u, t.size, axis=0)
        xs = np.empty((t.size, K.NX))
        zs = np.empty((t.size, K.NZ))
        x = _vec(x0, K.NX)
        for k in range(t.size):
            if k:
                x, _ = self.propagate(x, u[k - 1], u[k], t[k] - t[k - 1], 1)
            xs[k] = x
            zs[k] = self.measure(x, u[k])[0]
        return xs, zs


def _vec(a: npt.ArrayLike, n: int) -> Array:
    v = np.ascontiguousarray(np.asarray(a, dtype=np.float64).reshape(-1))
    if v.size != n:
        raise ValueError(f"expected a vector of {n} values, got {v.size}")
    return v


def _readonly(a: Array) -> Array:
    b = np.array(a, dtype=np.float64, copy=True)
    b.setflags(write=False)
    return b


def _drain_parts(lc: LeakageConductances) -> tuple[float, float, float, float]:
    """``(gap A, land A, gap B, land B)``: each port's revolution-mean drain conductance split
    into the pistons' gaps and the plate lands (``LeakageConductances.port_drain_m3_s_pa``).
    [m3/(s Pa)]"""
    out = []
    for port in ("a", "b"):
        frac = lc.port_a_fraction if port == "a" else lc.port_b_fraction
        gap = float(np.dot(frac, lc.piston_gap_m3_s_pa))
        out += [gap, lc.port_drain_m3_s_pa(port) - gap]
    return out[0], out[1], out[2], out[3]


def piston_couette_m3_rad(pump: ParameterSet, options: ModelOptions | None = None) -> float:
    """Revolution-mean Couette drag of the pistons per unit speed (case -> A, B -> case).

    Parameters
    ----------
    pump : ParameterSet
        Parameter set (its per-piston clearances).
    options : ModelOptions or None
        Prototype modelling choices.

    Returns
    -------
    float
        ``sum_i r h0_i a (S_A - S_B) / 4``. [m3/rad]

    Notes
    -----
    The velocity term ``pi r h0 v`` of ``003`` eq. 3 (first row), with the piston velocity
    ``a w sin(phi)``, averaged over the angles a chamber is open to A (``S_A = int sin``) and
    to B: it carries fluid from the case into the delivering chambers and from the sucking
    chambers into the case, so it raises both port flows by the same amount and leaves the
    drain flow unchanged. It grows with the clearance (piston wear), not with the plate film.

    Examples
    --------
    >>> from pumpfdi.params import load_pump
    >>> f"{piston_couette_m3_rad(load_pump('eha-mbd7')):.2e}"
    '1.47e-09'
    """
    arr = model_arrays(pump, options)
    sg = slot_geometry(pump)
    g = pump.geometry
    total = float(np.sum(g.piston_radius_m * np.asarray(arr.clearance_m)))
    return total * g.stroke_amplitude_m * 0.25 * (sg.sin_a - sg.sin_b)
