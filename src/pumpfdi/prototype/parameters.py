"""The compiled model's parameters, each defined once in :data:`PARAMETERS`.

One row per scalar parameter of the compiled right-hand side (:mod:`pumpfdi.prototype.rhs`):
the symbol the compiled code indexes with (``layout.<SYMBOL>``, a module-level int that numba
freezes as a compile-time constant), the SI-suffixed name, the unit, where the value comes
from and a doc line. Everything else is generated from the table:

* the slot constants and ``layout.PARAM_NAMES`` / ``layout.pidx`` (:mod:`.layout`);
* the packed float64 vector (:func:`pumpfdi.prototype.model.build_arrays`);
* the human-readable table of docs/prototype.md (:func:`markdown_table`, tested to be current);
* the names :func:`pumpfdi.prototype.model.parameter_jacobian` differentiates by (packed
  slots); :func:`pumpfdi.prototype.sensitivity.field_jacobian` differentiates by the
  ``source`` paths, packing each perturbed set again so derived rows follow.

Adding a parameter is one row here (and its use in ``rhs.py``).

Sources (``Parameter.source``): a dotted path into the objects the model is built from,
``pump.<section>.<field>`` (:class:`~pumpfdi.params.ParameterSet`), ``options.<field>``
(:class:`~pumpfdi.prototype.model.ModelOptions`), ``actuator.<field>``
(:class:`~pumpfdi.prototype.model.ActuatorSpec`), ``fluid.<field>``
(:class:`~pumpfdi.physics.fluid.FluidProperties` of the set's fluid) or ``bearing.<field>``
(:class:`~pumpfdi.physics.bearings.BearingType` of the set's bearings); or ``derived: ...``
/ ``assumed: ...`` with the law (``Parameter.law``) computing it from those objects.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final, NamedTuple


class Sources(NamedTuple):
    """The objects parameter values are read from (see the module docstring)."""

    pump: Any
    options: Any
    actuator: Any
    fluid: Any
    bearing: Any


@dataclass(frozen=True)
class Parameter:
    """One scalar parameter of the compiled model.

    Attributes
    ----------
    symbol : str
        Name of its slot constant in :mod:`pumpfdi.prototype.layout` (the compiled code
        indexes ``prm[L.<symbol>]``).
    name : str
        SI-suffixed name (``layout.PARAM_NAMES``, ``layout.pidx``); dimensionless names have
        no suffix.
    unit : str
        SI unit (``-`` dimensionless).
    source : str
        Dotted path of the value (``pump.geometry.piston_area_m2``), or ``derived: ...`` /
        ``assumed: ...`` describing ``law``.
    doc : str
        What it is.
    law : callable or None
        ``Sources -> float`` for derived and assumed values; ``None`` reads ``source``.
    """

    symbol: str
    name: str
    unit: str
    source: str
    doc: str
    law: Callable[[Sources], float] | None = None

    def value(self, src: Sources) -> float:
        """The parameter's value for the given sources. [unit]"""
        if self.law is not None:
            return float(self.law(src))
        obj: Any = src
        for part in self.source.split("."):
            obj = getattr(obj, part)
        return float(obj)


def _leak(side: str) -> Callable[[Sources], float]:
    """Closed-valve leak area of the check valve of line ``side``: the per-valve field
    ``check_{side}_leak_area_m2`` when the schema has one, else ``check_leak_area_m2``."""

    def law(s: Sources) -> float:
        value = getattr(s.pump.circuit, f"check_{side}_leak_area_m2", None)
        if value is None:
            value = s.pump.circuit.check_leak_area_m2
        return float(value)

    return law


def _kidney_sf(s: Sources) -> float:
    from pumpfdi.physics.gaps import kidney_land_shape_factor

    g = s.pump.geometry
    return float(kidney_land_shape_factor(1.0, g.r1_m, g.r2_m, g.r3_m, g.r4_m))


def _bridge_sf(s: Sources) -> float:
    from pumpfdi.physics.gaps import bridge_land_shape_factor

    g = s.pump.geometry
    return float(bridge_land_shape_factor(1.0, g.r2_m, g.r3_m))


def _c0(s: Sources) -> float:
    c0 = getattr(s.pump.bearings, "static_load_rating_n", None) or 0.0
    return float(c0) if c0 > 0.0 else 1.0


def _bearing_kind(s: Sources) -> float:
    return float({"deep-groove-ball": 0, "angular-contact-ball": 1, "tapered-roller": 2}[
        s.bearing.kind
    ])  # fmt: skip


_P = Parameter
#: The table: one row per parameter, in packing order.
PARAMETERS: Final[tuple[Parameter, ...]] = (
    # --------------------------------------------------------------- pistons and kidney slots
    _P("A_P", "piston_area_m2", "m2", "pump.geometry.piston_area_m2", "piston cross-section"),
    _P("R_P", "piston_radius_m", "m", "pump.geometry.piston_radius_m", "piston radius"),
    _P("STROKE", "stroke_amplitude_m", "m", "pump.geometry.stroke_amplitude_m",
       "half the piston stroke (002 eq. 1-9)"),
    _P("V_DEAD", "dead_volume_m3", "m3", "pump.geometry.dead_volume_m3",
       "chamber volume at the inner dead centre"),
    _P("L_GAP", "gap_length_m", "m", "pump.geometry.piston_length_m",
       "length of the annular piston gap (003 eq. 3)"),
    _P("TILT", "tilt_angle_rad", "rad", "pump.geometry.tilt_angle_rad",
       "bent-axis / swash angle"),
    _P("SA0", "slot_a_start_rad", "rad", "pump.geometry.slot_a_start_rad", "kidney A start"),
    _P("SA1", "slot_a_end_rad", "rad", "pump.geometry.slot_a_end_rad", "kidney A end"),
    _P("SB0", "slot_b_start_rad", "rad", "pump.geometry.slot_b_start_rad", "kidney B start"),
    _P("SB1", "slot_b_end_rad", "rad", "pump.geometry.slot_b_end_rad", "kidney B end"),
    _P("PORT_W", "port_width_rad", "rad", "pump.geometry.port_width_rad",
       "angular width of a barrel port"),
    _P("SLOT_AREA", "slot_full_area_m2", "m2", "pump.geometry.slot_full_area_m2",
       "fully open slot area"),
    _P("GROOVE_ANG", "groove_angle_rad", "rad", "pump.geometry.groove_angle_rad",
       "relief-groove length ahead of a kidney"),
    _P("GROOVE_AREA", "groove_area_m2", "m2", "pump.geometry.groove_area_m2",
       "relief-groove flow area"),
    _P("CD_SLOT", "slot_discharge_coefficient", "-", "options.discharge_coefficient",
       "discharge coefficient of the kidney slots (002 eq. 17)"),
    # --------------------------------------------------------------- valve plate and barrel
    _P("R1", "r1_m", "m", "pump.geometry.r1_m", "inner radius of the inner sealing land"),
    _P("R2", "r2_m", "m", "pump.geometry.r2_m", "inner radius of the kidneys"),
    _P("R3", "r3_m", "m", "pump.geometry.r3_m", "outer radius of the kidneys"),
    _P("R4", "r4_m", "m", "pump.geometry.r4_m", "outer radius of the outer sealing land"),
    _P("A_HOLE", "hole_area_m2", "m2", "pump.geometry.barrel_hole_area_m2",
       "barrel port (kidney-side hole) area"),
    _P("KIDNEY_ANG", "kidney_angle_rad", "rad", "pump.geometry.slot_a_angle_rad",
       "angular extent of a kidney (hydrostatic force)"),
    _P("SF_RAD", "radial_land_shape_factor_1_rad", "1/rad",
       "derived: physics.gaps.kidney_land_shape_factor(1, r1, r2, r3, r4)",
       "radial inner + outer land shape factor per radian of kidney ring", _kidney_sf),
    _P("SF_BR", "bridge_land_shape_factor_rad", "rad",
       "derived: physics.gaps.bridge_land_shape_factor(1, r2, r3)",
       "circumferential bridge factor ln(r3/r2) per radian of bridge length", _bridge_sf),
    _P("BR_MIN", "bridge_min_angle_rad", "rad",
       "derived: leakage.plate_film_m / ((r2 + r3) / 2)",
       "shortest bridge: the film height over the mean kidney radius",
       lambda s: s.pump.leakage.plate_film_m
       / (0.5 * (s.pump.geometry.r2_m + s.pump.geometry.r3_m))),
    _P("H_REF", "film_reference_m", "m", "pump.leakage.plate_film_m",
       "barrel/plate film at zero lift"),
    _P("H_MIN", "film_min_m", "m", "pump.barrel.contact_height_m",
       "film height where barrel/plate contact starts"),
    _P("K_CONTACT", "contact_stiffness_n_per_m", "N/m", "pump.barrel.contact_stiffness_n_per_m",
       "barrel/plate contact stiffness"),
    _P("M_BARREL", "barrel_mass_kg", "kg", "pump.barrel.mass_kg", "barrel mass (axial)"),
    _P("K_SPRING", "spring_stiffness_n_per_m", "N/m", "pump.barrel.spring_stiffness_n_per_m",
       "barrel preload spring stiffness"),
    _P("F_SPRING0", "spring_preload_n", "N", "pump.barrel.spring_preload_n",
       "barrel spring preload"),
    _P("K_FILM", "film_stiffness_n_per_m", "N/m", "options.film_stiffness_n_per_m",
       "linearised film stiffness (assumed, ModelOptions)"),
    # --------------------------------------------------------------- fluid
    _P("WAL_A", "walther_a", "-", "fluid.walther_a", "Walther viscosity constant A"),
    _P("WAL_B", "walther_b", "-", "fluid.walther_b", "Walther viscosity constant B"),
    _P("T_REF", "fluid_temp_ref_k", "K", "fluid.temp_ref_k",
       "reference temperature of density and bulk modulus"),
    _P("RHO_REF", "density_ref_kg_m3", "kg/m3",
       "derived: pump.fluid.density_kg_m3, else fluid.density_ref_kg_m3",
       "density at the reference temperature and atmospheric pressure",
       lambda s: s.pump.fluid.density_kg_m3 or s.fluid.density_ref_kg_m3),
    _P("RHO_TC", "thermal_expansion_1_k", "1/K", "fluid.thermal_expansion_1_k",
       "volumetric thermal expansion"),
    _P("BETA_L", "bulk_modulus_ref_pa", "Pa",
       "derived: pump.fluid.bulk_modulus_liquid_pa, else fluid.bulk_modulus_ref_pa",
       "tangent bulk modulus at the reference temperature and zero pressure",
       lambda s: s.pump.fluid.bulk_modulus_liquid_pa or s.fluid.bulk_modulus_ref_pa),
    _P("BETA_PC", "bulk_modulus_slope", "-", "fluid.bulk_modulus_slope",
       "dK/dp (Murnaghan K')"),
    _P("BETA_TC", "bulk_modulus_temp_coeff_1_k", "1/K", "fluid.bulk_modulus_temp_coeff_1_k",
       "-d ln K0 / dT"),
    _P("AIR_X", "air_fraction", "-", "pump.fluid.air_fraction",
       "free-air volume fraction at atmospheric pressure"),
    _P("AIR_N", "air_polytropic_index", "-",
       "assumed: 1 (isothermal: air bubbles exchange heat quickly)",
       "polytropic index of the free air", lambda s: 1.0),
    _P("P_ATM", "air_ref_pressure_pa", "Pa",
       "assumed: 101325 (the air fraction is stated at atmospheric pressure)",
       "reference pressure of the air fraction and the density", lambda s: 101325.0),
    # --------------------------------------------------------------- piston eccentricity
    _P("ECC_MAX", "eccentricity_max_ratio", "-", "pump.leakage.eccentricity_max_ratio",
       "largest piston eccentricity ratio"),
    _P("ECC_WREF", "eccentricity_ref_speed_rad_s", "rad/s",
       "pump.leakage.eccentricity_reference_speed_rad_s",
       "speed of half the eccentricity rise"),
    _P("M_PISTON", "piston_mass_kg", "kg", "pump.geometry.piston_mass_kg", "piston mass"),
    _P("PITCH_R", "pitch_radius_m", "m", "pump.geometry.pitch_radius_m",
       "pitch radius of the piston bores"),
    # --------------------------------------------------------------- circuit
    _P("V_LA", "line_a_volume_m3", "m3", "pump.circuit.line_a_volume_m3", "line A volume"),
    _P("V_LB", "line_b_volume_m3", "m3", "pump.circuit.line_b_volume_m3", "line B volume"),
    _P("BETA_WALL", "wall_bulk_modulus_pa", "Pa", "options.wall_bulk_modulus_pa",
       "line wall compliance as a bulk modulus (assumed, ModelOptions)"),
    _P("V_CASE", "case_volume_m3", "m3", "pump.circuit.case_volume_m3", "case volume"),
    _P("G_CA", "case_acc_conductance_m3_s_pa", "m3/(s Pa)",
       "pump.circuit.case_accumulator_conductance_m3_s_pa",
       "laminar conductance case -> accumulator (drain line)"),
    _P("ACC_P0", "acc_precharge_pa", "Pa", "pump.circuit.accumulator_precharge_pa",
       "accumulator gas precharge"),
    _P("ACC_VG", "acc_gas_volume_m3", "m3", "pump.circuit.accumulator_volume_m3",
       "accumulator gas volume at the precharge"),
    _P("ACC_N", "acc_polytropic_index", "-", "pump.circuit.polytropic_index",
       "accumulator gas polytropic index"),
    _P("ACC_VP", "acc_port_volume_m3", "m3", "options.accumulator_port_volume_m3",
       "accumulator port fluid volume (assumed, ModelOptions)"),
    _P("CV_CRACK", "cv_crack_dp_pa", "Pa", "pump.circuit.check_cracking_dp_pa",
       "re-feeding check valve cracking pressure difference"),
    _P("CV_FULL", "cv_full_dp_pa", "Pa", "pump.circuit.check_full_open_dp_pa",
       "check valve fully-open pressure difference"),
    _P("CV_AREA", "cv_area_m2", "m2", "pump.circuit.check_area_m2", "check valve full area"),
    _P("CV_LEAK_A", "cv_a_leak_area_m2", "m2",
       "derived: pump.circuit.check_a_leak_area_m2, else check_leak_area_m2",
       "closed leak area of the line-A check valve", _leak("a")),
    _P("CV_LEAK_B", "cv_b_leak_area_m2", "m2",
       "derived: pump.circuit.check_b_leak_area_m2, else check_leak_area_m2",
       "closed leak area of the line-B check valve", _leak("b")),
    _P("RV_SET", "rv_setting_pa", "Pa", "pump.circuit.relief_setting_pa",
       "relief valve setting (absolute line pressure)"),
    _P("RV_FULL", "rv_full_dp_pa", "Pa", "pump.circuit.relief_full_open_dp_pa",
       "relief valve override to full opening"),
    _P("RV_AREA", "rv_area_m2", "m2", "pump.circuit.relief_area_m2", "relief valve full area"),
    _P("CD", "discharge_coefficient", "-", "options.discharge_coefficient",
       "discharge coefficient of valves and the load orifice (002 eq. 17)"),
    _P("DP_LAM", "orifice_laminar_dp_pa", "Pa", "options.orifice_laminar_dp_pa",
       "laminar-turbulent transition of the orifice law (assumed, ModelOptions)"),
    # --------------------------------------------------------------- actuator load
    _P("ACT_AA", "act_area_a_m2", "m2", "actuator.area_a_m2", "cylinder area, A side"),
    _P("ACT_AB", "act_area_b_m2", "m2", "actuator.area_b_m2", "cylinder area, B side"),
    _P("ACT_HS", "act_half_stroke_m", "m", "actuator.half_stroke_m", "cylinder half stroke"),
    _P("ACT_M", "act_mass_kg", "kg", "actuator.mass_kg", "moving mass"),
    _P("ACT_C", "act_viscous_n_s_m", "N s/m", "actuator.viscous_n_s_m", "viscous friction"),
    _P("ACT_FC", "act_coulomb_n", "N", "actuator.coulomb_n", "Coulomb (seal) friction"),
    _P("ACT_KS", "act_stop_stiffness_n_per_m", "N/m", "actuator.stop_stiffness_n_per_m",
       "end-stop stiffness"),
    # --------------------------------------------------------------- shaft and bearings
    _P("J_SHAFT", "shaft_inertia_kg_m2", "kg m2", "pump.shaft.inertia_kg_m2",
       "rotating inertia (torque drive)"),
    _P("BR_KIND", "bearing_kind", "-", "derived: 0/1/2 = deep-groove / angular-contact / "
       "tapered-roller (bearing.kind)", "bearing moment kernel selector", _bearing_kind),
    _P("BR_N", "bearing_count", "-", "pump.bearings.n_bearings", "number of shaft bearings"),
    _P("BR_D", "bearing_bore_m", "m", "pump.bearings.bore_m", "bearing bore"),
    _P("BR_DO", "bearing_outer_diameter_m", "m", "pump.bearings.outer_diameter_m",
       "bearing outer diameter"),
    _P("BR_DM", "bearing_mean_diameter_m", "m", "pump.bearings.mean_diameter_m",
       "bearing mean diameter (d + D) / 2 of the SKF model"),
    _P("BR_C0", "bearing_static_load_rating_n", "N",
       "derived: pump.bearings.static_load_rating_n, 1 when absent (unused then)",
       "static load rating C0 (deep groove ball bearings)", _c0),
    _P("BR_Y", "bearing_axial_load_factor", "-",
       "derived: pump.bearings.axial_load_factor, 1 when absent",
       "axial load factor Y",
       lambda s: getattr(s.pump.bearings, "axial_load_factor", None) or 1.0),
    _P("BR_R1", "bearing_r1", "-", "bearing.r1", "SKF geometry constant R1"),
    _P("BR_R2", "bearing_r2", "-", "bearing.r2", "SKF geometry constant R2"),
    _P("BR_R3", "bearing_r3", "-", "bearing.r3", "SKF geometry constant R3"),
    _P("BR_S1", "bearing_s1", "-", "bearing.s1", "SKF geometry constant S1"),
    _P("BR_S2", "bearing_s2", "-", "bearing.s2", "SKF geometry constant S2"),
    _P("BR_S3", "bearing_s3", "-", "bearing.s3", "SKF geometry constant S3"),
    _P("BR_KZ", "bearing_k_z", "-", "bearing.k_z", "SKF bearing-type constant K_Z"),
    _P("BR_KRS", "bearing_k_rs", "-", "assumed: 3e-8 (SKF catalogue, oil bath / flooded)",
       "SKF replenishment/starvation constant K_rs", lambda s: 3e-8),
    _P("BR_MUBL", "bearing_mu_bl", "-", "assumed: 0.15 (SKF catalogue boundary friction)",
       "boundary friction coefficient", lambda s: 0.15),
    _P("BR_MUEHL", "bearing_mu_ehl", "-", "bearing.mu_ehl", "full-film friction coefficient"),
    _P("BR_MULT", "bearing_multiplier", "-", "pump.bearings.friction_multiplier",
       "bearing friction multiplier (fault / calibration)"),
    _P("BR_NEAR", "bearing_near_share", "-", "derived: 1 + load_offset_m / bearing_span_m",
       "share of the radial load on the near bearing",
       lambda s: 1.0 + s.pump.bearings.load_offset_m / s.pump.bearings.bearing_span_m),
    _P("BR_FAR", "bearing_far_share", "-", "derived: load_offset_m / bearing_span_m",
       "share of the radial load on the far bearing(s)",
       lambda s: s.pump.bearings.load_offset_m / s.pump.bearings.bearing_span_m),
    _P("BR_SPAN", "bearing_span_m", "m", "pump.bearings.bearing_span_m",
       "distance between the shaft bearing centres"),
    _P("BR_OFFSET", "bearing_load_offset_m", "m", "pump.bearings.load_offset_m",
       "distance from the near bearing to the piston-load plane (drive flange)"),
    _P("EPS_OM", "speed_smoothing_rad_s", "rad/s", "options.speed_smoothing_rad_s",
       "regularisation width of friction laws through zero speed (assumed, ModelOptions)"),
    _P("SWASH", "swash_plate", "-",
       "derived: 1 if pump.geometry.kinematics == 'swash-plate' else 0",
       "pump type: where the piston thrust goes (physics.bearings shaft-bearing loads)",
       lambda s: 1.0 if s.pump.geometry.kinematics == "swash-plate" else 0.0),
)  # fmt: skip


def markdown_table() -> str:
    """The parameter table as Markdown (docs/prototype.md carries it; a test keeps it
    current)."""
    rows = ["| name | unit | source | meaning |", "|---|---|---|---|"]
    for p in PARAMETERS:
        rows.append(f"| `{p.name}` | {p.unit} | {p.source} | {p.doc} |")
    return "\n".join(rows) + "\n"


def _check() -> None:
    names = [p.name for p in PARAMETERS]
    symbols = [p.symbol for p in PARAMETERS]
    if len(set(names)) != len(names) or len(set(symbols)) != len(symbols):
        raise RuntimeError("parameters: duplicate name or symbol in PARAMETERS")
    if not all(s.isidentifier() and s.isupper() for s in symbols):
        raise RuntimeError("parameters: a symbol is not an upper-case identifier")


_check()
