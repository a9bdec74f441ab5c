"""The physical groups of a parameter set (pydantic v2 models, SI, suffix-named fields).

Each group is ``frozen`` and ``extra="forbid"``; bounds sit on the fields (:class:`Interval`),
cross-field rules inside a group are its model validator and name the offending key.
:class:`pumpfdi.params.schema.ParameterSet` assembles them and checks the rules between groups.

Angle convention (docs/physics_api.md, kinematics): shaft angle 0 is the outer dead centre of
piston 0 and angles grow in the direction of positive rotation; for angles in (0, pi) the chamber
shrinks and delivers to port A. Kidney-slot angles are given in [0, 2 pi] in that frame.
"""

from __future__ import annotations

import itertools
import math
from typing import Annotated, Literal

from pydantic import BaseModel, BeforeValidator, Field, model_validator

from pumpfdi.params.base import (
    _CFG,
    _DEG,
    _TWO_PI,
    SCHEMA_VERSION,
    Interval,
    _as_tuple,
    _f,
    _fmt,
    _opt,
    _rule,
    bearing_names,
    fluid_names,
)

# ---------------------------------------------------------------------------------------------
# Groups


class Reference(BaseModel):
    """One bibliographic source of a parameter set; provenance entries cite its ``key``."""

    model_config = _CFG

    key: Annotated[str, Field(pattern=r"^[A-Za-z0-9\[\]_.-]+$")] = _f(
        "Short citation key used in [provenance], e.g. '003' or '[1]'."
    )
    citation: Annotated[str, Field(min_length=10)] = _f("IEEE-style citation.")
    doi: Annotated[str, Field(pattern=r"^10\.\d{4,9}/\S+$")] | None = _opt(
        "DOI, when the source has one (never guessed)."
    )
    seed: str | None = _opt("Seed file in ../shared/seeds, e.g. '003_d91e7a90c08e2f43.txt'.")


class Meta(BaseModel):
    """Identity of the set."""

    model_config = _CFG

    id: Annotated[str, Field(pattern=r"^[a-z0-9][a-z0-9.-]*$")] = _f(
        "What users type: pumpfdi params show ID."
    )
    schema_version: int = _f("Schema version the file is written for [-].")
    description: str = _f("One or two sentences: which pump, from which source.")
    references: Annotated[tuple[Reference, ...], BeforeValidator(_as_tuple)] = _f(
        "Sources cited by [provenance]."
    )

    @model_validator(mode="after")
    def _check(self) -> Meta:
        if self.schema_version != SCHEMA_VERSION:
            raise _rule(
                "schema_version",
                f"must be {SCHEMA_VERSION} (this pumpfdi reads schema version {SCHEMA_VERSION})",
            )
        keys = [r.key for r in self.references]
        if len(set(keys)) != len(keys):
            raise _rule("references", f"duplicate reference keys in {keys}")
        return self


#: Allowed relative mismatch of port_width_rad and the port footprint of the hole area.
_PORT_TOLERANCE = 0.10


class Geometry(BaseModel):
    """Rotating group and distribution (valve) plate geometry.

    The kidney slots A and B sit on the plate between radii ``r2_m`` and ``r3_m``; the barrel
    face seals on the inner land ``r1_m``..``r2_m`` and the outer land ``r3_m``..``r4_m``
    (`003` sub-model 6: F = f(P0, P1, P2, alpha, A, theta, R1..R4)). Each barrel port (the
    hole of area ``barrel_hole_area_m2`` joining a chamber to the face) spans the kidney ring
    radially and ``port_width_rad`` angularly, so A = (R3^2 - R2^2)/2 x port width (the port
    model of :func:`pumpfdi.physics.barrel.barrel_hydrostatic_force_n`; checked to 10 %). A
    relief groove of ``groove_angle_rad`` precedes each slot start, its opening ramping to
    ``groove_area_m2`` (docs/physics_api.md ``kidney_slot_area_m2``).
    """

    model_config = _CFG

    kinematics: Literal["bent-axis", "swash-plate"] = _f(
        "Kinematics kind (pumpfdi.physics.kinematics.kinematics_methods())."
    )
    n_pistons: Annotated[int, Interval(3, 15)] = _f("Number of pistons [-].")
    piston_diameter_m: Annotated[float, Interval(5e-4, 0.1)] = _f("Piston diameter. [m]")
    pitch_radius_m: Annotated[float, Interval(1e-3, 0.3)] = _f(
        "Radius of the circle of piston axes in the barrel. [m]"
    )
    tilt_angle_rad: Annotated[float, Interval(0.0, 40 * _DEG, closed="right")] = _f(
        "Barrel tilt (bent-axis) or swash-plate angle. [rad]"
    )
    dead_volume_m3: Annotated[float, Interval(0.0, 1e-3, closed="right")] = _f(
        "Chamber volume at the inner dead centre (minimum chamber volume). [m3]"
    )
    piston_length_m: Annotated[float, Interval(5e-4, 0.2)] = _f(
        "Guided piston length in the bore: gap length L of 003 eq. 3. [m]"
    )
    piston_mass_kg: Annotated[float, Interval(0.0, 5.0, closed="right")] = _f(
        "Mass of one piston (with its rod/slipper), for its centrifugal load. [kg]"
    )
    port_width_rad: Annotated[float, Interval(0.0, math.pi, closed="neither")] = _f(
        "Angular width of a barrel port at the plate face. [rad]"
    )
    slot_a_start_rad: Annotated[float, Interval(0.0, _TWO_PI)] = _f(
        "Angle where kidney slot A (delivery for positive speed) starts. [rad]"
    )
    slot_a_end_rad: Annotated[float, Interval(0.0, _TWO_PI)] = _f(
        "Angle where kidney slot A ends. [rad]"
    )
    slot_b_start_rad: Annotated[float, Interval(0.0, _TWO_PI)] = _f(
        "Angle where kidney slot B starts. [rad]"
    )
    slot_b_end_rad: Annotated[float, Interval(0.0, _TWO_PI)] = _f(
        "Angle where kidney slot B ends. [rad]"
    )
    slot_full_area_m2: Annotated[float, Interval(0.0, 1e-2, closed="right")] = _f(
        "Opening area with the barrel port wholly inside a slot. [m2]"
    )
    groove_angle_rad: Annotated[float, Interval(0.0, math.pi / 2)] = _f(
        "Angular length of the relief groove before each slot start. [rad]"
    )
    groove_area_m2: Annotated[float, Interval(0.0, 1e-2)] = _f(
        "Opening area through the relief groove where it meets the slot. [m2]"
    )
    barrel_hole_area_m2: Annotated[float, Interval(0.0, 1e-2, closed="right")] = _f(
        "Area A of the barrel hole joining a chamber to the face (003 sub-model 6). [m2]"
    )
    r1_m: Annotated[float, Interval(0.0, 0.5, closed="right")] = _f(
        "Barrel face inner radius R1. [m]"
    )
    r2_m: Annotated[float, Interval(0.0, 0.5, closed="right")] = _f(
        "Kidney slot inner radius R2. [m]"
    )
    r3_m: Annotated[float, Interval(0.0, 0.5, closed="right")] = _f(
        "Kidney slot outer radius R3. [m]"
    )
    r4_m: Annotated[float, Interval(0.0, 0.5, closed="right")] = _f(
        "Barrel face outer radius R4. [m]"
    )

    # derived quantities -------------------------------------------------------------------
    @property
    def piston_radius_m(self) -> float:
        """Piston radius. [m]"""
        return 0.5 * self.piston_diameter_m

    @property
    def piston_area_m2(self) -> float:
        """Piston cross-section. [m2]"""
        return math.pi / 4.0 * self.piston_diameter_m**2

    @property
    def stroke_amplitude_m(self) -> float:
        """Half stroke a: R sin(alpha) (bent-axis) or R tan(alpha) (swash-plate). [m]"""
        from pumpfdi.physics.kinematics import stroke_amplitude_m

        return float(stroke_amplitude_m(self.pitch_radius_m, self.tilt_angle_rad, self.kinematics))

    @property
    def displacement_m3_rad(self) -> float:
        """Geometric displacement per radian, n A 2a / (2 pi). [m3/rad]"""
        from pumpfdi.physics.kinematics import displacement_m3_rad

        return float(
            displacement_m3_rad(self.n_pistons, self.piston_area_m2, self.stroke_amplitude_m)
        )

    @property
    def port_footprint_rad(self) -> float:
        """Angular width of a barrel port spanning the kidney ring, 2 A / (R3^2 - R2^2). [rad]"""
        return 2.0 * self.barrel_hole_area_m2 / (self.r3_m**2 - self.r2_m**2)

    @property
    def slot_a_angle_rad(self) -> float:
        """Angular width alpha of kidney slot A (003 sub-model 6). [rad]"""
        return self.slot_a_end_rad - self.slot_a_start_rad

    @property
    def slot_b_angle_rad(self) -> float:
        """Angular width alpha of kidney slot B. [rad]"""
        return self.slot_b_end_rad - self.slot_b_start_rad

    @model_validator(mode="after")
    def _check(self) -> Geometry:
        radii = [("r1_m", self.r1_m), ("r2_m", self.r2_m), ("r3_m", self.r3_m)]
        radii.append(("r4_m", self.r4_m))
        for (lo_name, lo), (hi_name, hi) in itertools.pairwise(radii):
            if not hi > lo:
                raise _rule(
                    hi_name, f"must be > {lo_name} ({_fmt(hi_name, hi)} <= {_fmt(lo_name, lo)})"
                )
        if not self.r2_m < self.pitch_radius_m < self.r3_m:
            raise _rule(
                "pitch_radius_m",
                f"must lie between r2_m and r3_m (the kidney slots straddle the pitch circle): "
                f"{_fmt('pitch_radius_m', self.pitch_radius_m)} not in "
                f"({_fmt('r2_m', self.r2_m)}, {_fmt('r3_m', self.r3_m)})",
            )
        pitch = 2.0 * math.pi / self.n_pistons
        wall = 2.0 * self.pitch_radius_m * math.sin(pitch / 2.0)
        if not self.piston_diameter_m < wall:
            raise _rule(
                "piston_diameter_m",
                f"must be < the distance between neighbouring bores 2 R sin(pi/n) = "
                f"{_fmt('x_m', wall)} (bores would intersect)",
            )
        if not self.port_width_rad < pitch:
            raise _rule(
                "port_width_rad",
                f"must be < 2 pi / n_pistons = {_fmt('x_rad', pitch)} (neighbouring ports overlap)",
            )
        order = [
            ("slot_a_start_rad", self.slot_a_start_rad - self.groove_angle_rad),
            ("slot_a_end_rad", self.slot_a_end_rad),
            ("slot_b_start_rad", self.slot_b_start_rad - self.groove_angle_rad),
            ("slot_b_end_rad", self.slot_b_end_rad),
        ]
        if order[0][1] < 0.0:
            raise _rule(
                "slot_a_start_rad",
                "minus groove_angle_rad must be >= 0 (slot A lies after the outer dead centre)",
            )
        for (lo_name, lo), (hi_name, hi) in itertools.pairwise(order):
            if not hi > lo:
                raise _rule(
                    hi_name,
                    f"slots must be ordered A start < A end < B start < B end (groove included): "
                    f"{hi_name} {_fmt(hi_name, hi)} <= {lo_name} {_fmt(lo_name, lo)}",
                )
        lands = {
            "slot_b_start_rad": (self.slot_b_start_rad - self.groove_angle_rad)
            - self.slot_a_end_rad,
            "slot_a_start_rad": (self.slot_a_start_rad - self.groove_angle_rad + _TWO_PI)
            - self.slot_b_end_rad,
        }
        for key, land in lands.items():
            if land < self.port_width_rad - 1e-12:
                raise _rule(
                    key,
                    f"dead-zone land {_fmt('x_rad', land)} (groove included) is narrower than "
                    f"port_width_rad {_fmt('x_rad', self.port_width_rad)}: a barrel port would "
                    f"join slots A and B",
                )
        if not self.groove_area_m2 < self.slot_full_area_m2:
            raise _rule("groove_area_m2", "must be < slot_full_area_m2")
        if not self.slot_full_area_m2 <= self.barrel_hole_area_m2:
            raise _rule(
                "slot_full_area_m2",
                f"must be <= barrel_hole_area_m2 {_fmt('x_m2', self.barrel_hole_area_m2)}",
            )
        if not self.barrel_hole_area_m2 < self.piston_area_m2:
            raise _rule(
                "barrel_hole_area_m2",
                f"must be < the piston area {_fmt('x_m2', self.piston_area_m2)}",
            )
        footprint = self.port_footprint_rad
        if abs(footprint / self.port_width_rad - 1.0) > _PORT_TOLERANCE:
            raise _rule(
                "barrel_hole_area_m2",
                f"implies a port {_fmt('x_rad', footprint)} wide across the kidney ring "
                f"(2 A / (r3^2 - r2^2), the port model of pumpfdi.physics.barrel), "
                f"port_width_rad is {_fmt('x_rad', self.port_width_rad)}: they must agree "
                f"within {_PORT_TOLERANCE:.0%}",
            )
        return self


class Fluid(BaseModel):
    """Hydraulic fluid: a registry entry plus optional overrides."""

    model_config = _CFG

    name: str = _f("Fluid of pumpfdi.physics.fluid.fluid_methods(), e.g. 'MIL-PRF-83282'.")
    reference_temp_k: Annotated[float, Interval(200.0, 450.0)] = _f(
        "Default operating temperature of the set. [K]"
    )
    air_fraction: Annotated[float, Interval(0.0, 0.2)] = _f(
        "Entrained (undissolved) air volume fraction at atmospheric pressure [-]."
    )
    bulk_modulus_liquid_pa: Annotated[float, Interval(1e8, 5e9)] | None = _opt(
        "Isothermal tangent bulk modulus of the liquid at the registry reference state "
        "(FluidProperties.temp_ref_k, zero pressure), replacing bulk_modulus_ref_pa; omitted = "
        "from the fluid registry. [Pa]"
    )
    density_kg_m3: Annotated[float, Interval(500.0, 2000.0)] | None = _opt(
        "Density at the registry reference state (FluidProperties.temp_ref_k, atmospheric), "
        "replacing density_ref_kg_m3; omitted = from the fluid registry. [kg/m3]"
    )

    @model_validator(mode="after")
    def _check(self) -> Fluid:
        known = fluid_names()
        if known and self.name not in known:
            raise _rule("name", f"unknown fluid {self.name!r} (known: {', '.join(known)})")
        return self


class Leakage(BaseModel):
    """Gaps: piston/bore annuli (per piston) and the barrel/plate film with its lands.

    The valve-plate lands (film height ``plate_film_m``, `003` sub-models 3 and 5) follow from
    the plate geometry of :class:`Geometry` (``pumpfdi.physics.plate``: slot regions, the
    chamber ports' parts outside them and the bridges between them, each arc of the kidney
    ring counted once; docs/prototype.md).
    """

    model_config = _CFG

    piston_clearance_m: Annotated[
        tuple[Annotated[float, Interval(0.0, 5e-4, closed="right")], ...],
        BeforeValidator(_as_tuple),
    ] = _f("Radial clearance h0 of each piston in its bore (003 eq. 3), one per piston. [m]")
    piston_eccentricity_ratio: Annotated[
        tuple[Annotated[float, Interval(0.0, 0.99)], ...], BeforeValidator(_as_tuple)
    ] = _f("Base eccentricity ratio e/h0 of each piston at rest (003 eq. 3), one per piston [-].")
    eccentricity_max_ratio: Annotated[float, Interval(0.0, 0.99)] = _f(
        "Eccentricity ratio approached as the centrifugal load grows [-]."
    )
    eccentricity_reference_speed_rad_s: Annotated[float, Interval(0.0, 1e4, closed="right")] = _f(
        "Shaft speed at which the centrifugal load has moved the eccentricity halfway from "
        "its base value to the maximum. [rad/s]"
    )
    plate_film_m: Annotated[float, Interval(5e-7, 2e-4)] = _f(
        "Nominal barrel/plate film height (003 Fig. 6: 12 um new, 17 um worn). [m]"
    )


class Barrel(BaseModel):
    """The axially floating barrel (cylinder block) on its preload spring (003 sub-model 6)."""

    model_config = _CFG

    mass_kg: Annotated[float, Interval(0.0, 50.0, closed="right")] = _f(
        "Barrel mass (axial degree of freedom). [kg]"
    )
    spring_stiffness_n_per_m: Annotated[float, Interval(0.0, 1e8)] = _f(
        "Axial preload spring stiffness. [N/m]"
    )
    spring_preload_n: Annotated[float, Interval(0.0, 1e5)] = _f(
        "Spring force pressing the barrel on the plate at the nominal film. [N]"
    )
    contact_height_m: Annotated[float, Interval(0.0, 5e-5, closed="right")] = _f(
        "Film height at which barrel and plate touch (roughness), the contact limit. [m]"
    )
    contact_stiffness_n_per_m: Annotated[float, Interval(0.0, 1e12, closed="right")] = _f(
        "Stiffness of the barrel/plate contact below contact_height_m. [N/m]"
    )


class Bearings(BaseModel):
    """Shaft rolling bearings for the SKF friction model (003 eq. 1-2)."""

    model_config = _CFG

    type: str = _f("Bearing type of pumpfdi.physics.bearings.bearing_methods().")
    n_bearings: Annotated[int, Interval(1, 4)] = _f("Number of identical bearings [-].")
    bore_m: Annotated[float, Interval(0.0, 0.3, closed="right")] = _f("Bearing bore d. [m]")
    outer_diameter_m: Annotated[float, Interval(0.0, 0.5, closed="right")] = _f(
        "Bearing outer diameter D. [m]"
    )
    static_load_rating_n: Annotated[float, Interval(0.0, 1e7, closed="right")] | None = _opt(
        "Basic static load rating C0 (SKF model; required for deep groove ball bearings). [N]"
    )
    axial_load_factor: Annotated[float, Interval(0.0, 10.0, closed="right")] | None = _opt(
        "Axial load factor Y (SKF model; required for tapered roller bearings) [-]."
    )
    friction_multiplier: Annotated[float, Interval(0.0, 100.0)] = _f(
        "Scale on the SKF friction torque (1 = nominal; a fault knob) [-]."
    )
    bearing_span_m: Annotated[float, Interval(0.0, 1.0, closed="right")] = _f(
        "Axial distance between the two bearing centres. [m]"
    )
    load_offset_m: Annotated[float, Interval(0.0, 1.0)] = _f(
        "Axial distance from the nearer bearing to the plane where the piston forces act "
        "on the shaft (overhung load). [m]"
    )
    # vibroacoustic chain (pumpfdi.vibro): localised defects of the near shaft bearing
    outer_race_defect_m: Annotated[float, Interval(0.0, 0.02)] | None = _opt(
        "Circumferential width of a localised outer-race defect of the near bearing "
        "(omitted = none; a fault knob). [m]"
    )
    inner_race_defect_m: Annotated[float, Interval(0.0, 0.02)] | None = _opt(
        "Width of a localised inner-race defect of the near bearing (a fault knob). [m]"
    )
    ball_defect_m: Annotated[float, Interval(0.0, 0.02)] | None = _opt(
        "Width of a localised defect on one ball of the near bearing (a fault knob). [m]"
    )

    @model_validator(mode="after")
    def _check(self) -> Bearings:
        known = bearing_names()
        if known and self.type not in known:
            raise _rule("type", f"unknown bearing type {self.type!r} (known: {', '.join(known)})")
        if not self.outer_diameter_m > self.bore_m:
            raise _rule("outer_diameter_m", f"must be > bore_m {_fmt('bore_m', self.bore_m)}")
        if self.type.startswith("deep-groove-ball") and self.static_load_rating_n is None:
            raise _rule("static_load_rating_n", "is required for deep groove ball bearings")
        if self.type.startswith("tapered-roller") and self.axial_load_factor is None:
            raise _rule("axial_load_factor", "is required for tapered roller bearings")
        return self

    @property
    def mean_diameter_m(self) -> float:
        """Mean diameter dm = (d + D)/2 of the SKF model. [m]"""
        return 0.5 * (self.bore_m + self.outer_diameter_m)


class Circuit(BaseModel):
    """Charge circuit of the EHA: accumulator, re-feeding check valves, relief valves, volumes.

    Pressures are absolute. The re-feeding check valves join the accumulator to each power
    line; the relief valves vent each power line to the charge (accumulator) side.
    """

    model_config = _CFG

    accumulator_volume_m3: Annotated[float, Interval(0.0, 0.1, closed="right")] = _f(
        "Gas volume of the empty accumulator at its pre-charge. [m3]"
    )
    accumulator_precharge_pa: Annotated[float, Interval(1e4, 1e8)] = _f(
        "Gas pre-charge pressure of the empty accumulator. [Pa]"
    )
    charge_pressure_pa: Annotated[float, Interval(1e4, 1e8)] = _f(
        "Nominal charge (boost) pressure of the circuit: the accumulator's initial state. [Pa]"
    )
    polytropic_index: Annotated[float, Interval(1.0, 1.67)] = _f(
        "Polytropic index of the accumulator gas [-]."
    )
    check_cracking_dp_pa: Annotated[float, Interval(0.0, 5e6)] = _f(
        "Re-feeding check valve cracking pressure difference. [Pa]"
    )
    check_full_open_dp_pa: Annotated[float, Interval(0.0, 1e7, closed="right")] = _f(
        "Pressure difference at which the check valve is fully open. [Pa]"
    )
    check_area_m2: Annotated[float, Interval(0.0, 1e-2, closed="right")] = _f(
        "Check valve fully open flow area. [m2]"
    )
    check_leak_area_m2: Annotated[float, Interval(0.0, 1e-2)] = _f(
        "Check valve closed (leak) area. [m2]"
    )
    check_a_leak_area_m2: Annotated[float, Interval(0.0, 1e-2)] | None = _opt(
        "Closed (leak) area of the line-A re-feeding check valve alone (a fault knob: one "
        "leaking valve); omitted = check_leak_area_m2. [m2]"
    )
    check_b_leak_area_m2: Annotated[float, Interval(0.0, 1e-2)] | None = _opt(
        "Closed (leak) area of the line-B re-feeding check valve alone; omitted = "
        "check_leak_area_m2. [m2]"
    )
    relief_setting_pa: Annotated[float, Interval(1e5, 1e8)] = _f(
        "Relief valve cracking pressure (line pressure). [Pa]"
    )
    relief_full_open_dp_pa: Annotated[float, Interval(0.0, 1e7, closed="right")] = _f(
        "Pressure rise above the setting at which the relief valve is fully open. [Pa]"
    )
    relief_area_m2: Annotated[float, Interval(0.0, 1e-2, closed="right")] = _f(
        "Relief valve fully open flow area. [m2]"
    )
    line_a_volume_m3: Annotated[float, Interval(0.0, 1e-2, closed="right")] = _f(
        "Fluid volume of power line A (port, manifold and pipe). [m3]"
    )
    line_b_volume_m3: Annotated[float, Interval(0.0, 1e-2, closed="right")] = _f(
        "Fluid volume of power line B. [m3]"
    )
    case_volume_m3: Annotated[float, Interval(0.0, 1e-2, closed="right")] = _f(
        "Fluid volume of the pump case (drain). [m3]"
    )
    case_accumulator_conductance_m3_s_pa: Annotated[float, Interval(0.0, 1e-6, closed="right")] = (
        _f("Laminar conductance of the case -> accumulator drain path. [m3/(s Pa)]")
    )

    @model_validator(mode="after")
    def _check(self) -> Circuit:
        if not self.accumulator_precharge_pa <= self.charge_pressure_pa:
            raise _rule(
                "accumulator_precharge_pa",
                f"must be <= charge_pressure_pa {_fmt('x_pa', self.charge_pressure_pa)} "
                f"(the accumulator would hold no fluid)",
            )
        if not self.charge_pressure_pa < self.relief_setting_pa:
            raise _rule(
                "relief_setting_pa",
                f"must be > charge_pressure_pa {_fmt('x_pa', self.charge_pressure_pa)}",
            )
        if not self.check_full_open_dp_pa > self.check_cracking_dp_pa:
            raise _rule(
                "check_full_open_dp_pa",
                f"must be > check_cracking_dp_pa {_fmt('x_pa', self.check_cracking_dp_pa)}",
            )
        if not self.check_leak_area_m2 < self.check_area_m2:
            raise _rule("check_leak_area_m2", "must be < check_area_m2")
        return self


class Shaft(BaseModel):
    """Drive shaft."""

    model_config = _CFG

    inertia_kg_m2: Annotated[float, Interval(0.0, 10.0, closed="right")] = _f(
        "Rotating-group inertia about the shaft axis (motor rotor excluded). [kg m2]"
    )
    max_speed_rad_s: Annotated[float, Interval(0.0, 5e3, closed="right")] = _f(
        "Maximum shaft speed either way. [rad/s]"
    )


class Limits(BaseModel):
    """Operating envelope the set is stated for."""

    model_config = _CFG

    max_pressure_pa: Annotated[float, Interval(1e5, 1e8, closed="right")] = _f(
        "Maximum (rated) working pressure. [Pa]"
    )
    min_fluid_temp_k: Annotated[float, Interval(150.0, 500.0)] = _f(
        "Lowest fluid temperature of the envelope. [K]"
    )
    max_fluid_temp_k: Annotated[float, Interval(150.0, 500.0)] = _f(
        "Highest fluid temperature of the envelope. [K]"
    )

    @model_validator(mode="after")
    def _check(self) -> Limits:
        if not self.max_fluid_temp_k > self.min_fluid_temp_k:
            raise _rule("max_fluid_temp_k", "must be > min_fluid_temp_k")
        return self


#: Physical groups, in file order.
