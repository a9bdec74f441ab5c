"""Reduced-order mean-value model (MVM) of the EHA pump in its charge circuit, for the EKF.

Four pressure nodes instead of the prototype's ``n + 10`` states: power lines A and B (with
the chambers open to them), pump case and charge accumulator. The piston-level ripple is
averaged out (one value per shaft revolution), the leakage paths are lumped into the health
parameters of :mod:`pumpfdi.diagnosis.health`, which the EKF carries as augmented random-walk
states. Inputs: measured shaft speed and fluid temperature. Measurements: the four pressures,
the pump port flows, the case drain flow and the shaft torque. The right-hand side, its exact
Jacobian and the measurement model are compiled with numba
(:mod:`pumpfdi.diagnosis._mvm_kernel`); one 0.5 s pre-flight run at the 20 kHz log rate is
integrated in a few tens of milliseconds (``benchmarks/bench_ekf.py``).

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
* torque: ``D_t (p_A - p_B)`` plus the hydrodynamic loss ``k_h rho w |w|`` of the flow through
  the kidney slots, plus Wilson's viscous and Coulomb friction
  ``c_v w + C_f D |p_A - p_B| sgn(w)`` (W. E. Wilson, *Positive-displacement pumps and fluid
  motors*, 1950; N. D. Manring, *Fluid Power Pumps and Motors*, McGraw-Hill 2013, ch. 3;
  McCandlish & Dorey, Proc. IMechE 198B, 1984, doi:10.1243/PIME_PROC_1984_198_070_02).

Discretisation: backward Euler with Newton iterations at the log sample interval (the case and
an open check valve are stiff, time constants of 10-30 us), so the discrete transition and its
Jacobian ``d x_{k+1} / d x_k = (I - h J)^-1`` are exact for the discrete map.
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
from pumpfdi.prototype.layout import pidx
from pumpfdi.prototype.model import ModelOptions, build_arrays

Array = npt.NDArray[np.float64]

#: Loads the mean-value model represents.
LOADS: Final = ("orifice", "ports")
#: Measured channels, in the order of the measurement vector.
MEASUREMENTS: Final = K.MEASUREMENTS
#: Node pressure state names.
NODE_NAMES: Final = ("p_a_pa", "p_b_pa", "p_case_pa", "p_acc_pa")
#: Width of the smooth |p_A - p_B| of the Coulomb term. Assumed 0.1 bar: below any pressure
#: sensor's resolution that matters here, wide enough to keep the torque Jacobian bounded. [Pa]
DP_SMOOTHING_PA: Final = 1e4
_ANGLE_POINTS: Final = 7200


def _p(prm: Array, name: str) -> float:
    return float(prm[pidx(name)])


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
    prm = build_arrays(pump, options).prm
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


def model_constants(
    pump: ParameterSet, load: str = "orifice", options: ModelOptions | None = None
) -> Array:
    """The known design of pump and circuit as the MVM's constant vector.

    Parameters
    ----------
    pump : ParameterSet
        The pump's nominal parameter set (what the diagnosing side knows of its design).
    load : {"orifice", "ports"}
        Load of the run.
    options : ModelOptions or None
        Prototype modelling choices (wall compliance, discharge coefficient, ...).

    Returns
    -------
    ndarray
        Constants in the order of ``_mvm_kernel.CONSTANT_NAMES``. [SI]

    Notes
    -----
    The hydrodynamic torque coefficient is the slot-throttling loss of the flow through the
    fully open kidney slots, ``Delta p = rho/2 (q / (C_d A))^2`` per chamber with the piston
    flow ``q = S a w sin(phi)``, summed over the chambers:
    ``k_h = n (S a)^3 / (4 pi C_d^2 A^2) int |sin phi|^3 dphi`` (the open arcs; the partly
    open slot ends, where the chamber's compressibility and not the orifice sets the pressure,
    are left out, so it is a lower bound).
    """
    if load not in LOADS:
        raise ConfigError(f"load: the mean-value model represents {', '.join(LOADS)}, not {load!r}")
    opt = options or ModelOptions()
    arr = build_arrays(pump, opt)
    prm = arr.prm
    g = pump.geometry
    cir = pump.circuit
    sg = slot_geometry(pump)
    sa = g.piston_area_m2 * g.stroke_amplitude_m
    n = g.n_pistons
    k_cou = float(np.sum(g.piston_radius_m * np.asarray(arr.clearance_m))) * g.stroke_amplitude_m
    k_cou *= 0.25 * (sg.sin_a - sg.sin_b)
    cd = opt.discharge_coefficient
    k_h = n * sa**3 / (4.0 * math.pi * cd * cd * g.slot_full_area_m2**2) * sg.open_sin3
    values = {
        "displacement_m3_rad": g.displacement_m3_rad,
        "n_pistons": float(n),
        "line_a_volume_m3": cir.line_a_volume_m3,
        "line_b_volume_m3": cir.line_b_volume_m3,
        "chamber_a_volume_m3": sg.chamber_a_m3,
        "chamber_b_volume_m3": sg.chamber_b_m3,
        "odc_volume_m3": sg.odc_m3,
        "idc_volume_m3": sg.idc_m3,
        "case_volume_m3": cir.case_volume_m3,
        "case_acc_conductance_m3_s_pa": cir.case_accumulator_conductance_m3_s_pa,
        "acc_gas_volume_m3": cir.accumulator_volume_m3,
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
        "couette_m3_rad": k_cou,
        "torque_displacement_m3_rad": n * sa * (sg.sin_a - sg.sin_b) / (4.0 * math.pi),
        "hydrodynamic_m5": k_h,
        "speed_smoothing_rad_s": opt.speed_smoothing_rad_s,
        "dp_smoothing_pa": DP_SMOOTHING_PA,
        "load_code": float(K.LOAD_PORTS if load == "ports" else K.LOAD_ORIFICE),
    }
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
    them with the viscosity ratio and the nominal speed dependence of the drain paths
    (``pumpfdi.prototype.leakage_conductances``) at other conditions.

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
        Nominal ``G(w) / G(w_ref)`` of the drain paths of port A / B on the grid. [-]
    """

    load: str
    constants: Array
    fluid: Fluid
    reference_temp_k: float
    reference_speed_rad_s: float
    speed_grid_rad_s: Array
    drain_factor_a: Array
    drain_factor_b: Array
    _frozen: npt.NDArray[np.bool_] = field(repr=False, default_factory=lambda: np.zeros(4, bool))

    @classmethod
    def for_pump(
        cls,
        pump: ParameterSet,
        *,
        load: str = "orifice",
        reference_temp_k: float,
        reference_speed_rad_s: float,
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
        options : ModelOptions or None
            Prototype modelling choices.
        max_speed_rad_s : float or None
            Highest speed to tabulate (default: the pump's maximum speed). [rad/s]

        Returns
        -------
        MeanValueModel
            The model.
        """
        c = model_constants(pump, load, options)
        top = max_speed_rad_s or pump.shaft.max_speed_rad_s
        top = max(float(top), abs(reference_speed_rad_s), 1.0)
        grid = np.linspace(0.0, top * 1.05, 8)
        ga = []
        gb = []
        for w in grid:
            lc = leakage_conductances(
                pump, reference_temp_k, float(w), options=options, angle_points=720
            )
            ga.append(lc.port_drain_m3_s_pa("a"))
            gb.append(lc.port_drain_m3_s_pa("b"))
        ref = leakage_conductances(
            pump, reference_temp_k, abs(reference_speed_rad_s), options=options, angle_points=720
        )
        fa = np.asarray(ga) / ref.port_drain_m3_s_pa("a")
        fb = np.asarray(gb) / ref.port_drain_m3_s_pa("b")
        frozen = np.array([load == "ports", load == "ports", False, load == "ports"])
        return cls(
            load=load,
            constants=_readonly(c),
            fluid=fluid_of(pump, options),
            reference_temp_k=float(reference_temp_k),
            reference_speed_rad_s=float(reference_speed_rad_s),
            speed_grid_rad_s=_readonly(grid),
            drain_factor_a=_readonly(fa),
            drain_factor_b=_readonly(fb),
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
