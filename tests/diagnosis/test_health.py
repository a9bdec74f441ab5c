"""The mapping from a prototype parameter set to the EKF's health parameters: physics laws."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pumpfdi.diagnosis import health as hp
from pumpfdi.diagnosis.mvm import fluid_of, piston_couette_m3_rad
from pumpfdi.faults import load_faults
from pumpfdi.faults.apply import FaultInstance
from pumpfdi.params import ParameterSet
from pumpfdi.prototype import leakage_conductances

COND = hp.Conditions(temp_k=313.15, speed_rad_s=418.9, charge_pa=50e5)


def _eq(pump: ParameterSet, cond: hp.Conditions = COND) -> dict[str, float]:
    return hp.equivalent_health(pump, cond, load_orifice_area_m2=1.5e-6)


def test_every_parameter_is_named_with_its_unit(pump: ParameterSet) -> None:
    eq = _eq(pump)
    assert set(eq) == set(hp.PARAMETER_NAMES) | set(hp.DERIVED_NAMES)
    assert all(math.isfinite(v) for v in eq.values())
    assert len(set(hp.PARAMETER_NAMES)) == len(hp.PARAMETER_NAMES)


def test_drain_conductance_is_the_prototypes_leakage_account(pump: ParameterSet) -> None:
    eq = _eq(pump)
    lc = leakage_conductances(pump, COND.temp_k, COND.speed_rad_s)
    assert eq["drain_a_conductance_m3_s_pa"] == pytest.approx(lc.port_drain_m3_s_pa("a"))
    assert eq["cross_port_conductance_m3_s_pa"] == pytest.approx(lc.port_port_land_m3_s_pa)


def test_plate_film_scales_the_land_part_with_its_cube(pump: ParameterSet) -> None:
    # lands: G ~ h^3 / (12 mu) (003 sub-model 3), piston gaps unchanged by the film
    g0 = leakage_conductances(pump, COND.temp_k, COND.speed_rad_s)
    worn = pump.with_overrides({"leakage.plate_film_m": 17e-6})
    gap = float(np.dot(g0.port_a_fraction, g0.piston_gap_m3_s_pa))
    lands0 = g0.port_drain_m3_s_pa("a") - gap
    expected = gap + lands0 * (17.0 / 12.0) ** 3  # film regularisation: below 1e-6 relative
    assert _eq(worn)["drain_a_conductance_m3_s_pa"] == pytest.approx(expected, rel=1e-5)


def test_worn_piston_adds_its_gap_share(pump: ParameterSet) -> None:
    # 003 eq. 3: G_gap ~ h0^3; one piston 12 -> 60 um adds f_i (G(60) - G(12)) to each port
    worn = pump.with_overrides({"leakage.piston_clearance_m[3]": 60e-6})
    g0 = leakage_conductances(pump, COND.temp_k, COND.speed_rad_s)
    f3 = g0.port_a_fraction[3]
    add = f3 * g0.piston_gap_m3_s_pa[3] * (125.0 - 1.0)  # (60/12)^3 - 1
    assert _eq(worn)["drain_a_conductance_m3_s_pa"] == pytest.approx(
        _eq(pump)["drain_a_conductance_m3_s_pa"] + add, rel=1e-9
    )


def test_couette_grows_linearly_with_clearance_not_with_the_film(pump: ParameterSet) -> None:
    base = piston_couette_m3_rad(pump)
    doubled = pump.with_overrides({"leakage.piston_clearance_m": (24e-6,) * 7})
    assert piston_couette_m3_rad(doubled) == pytest.approx(2.0 * base, rel=1e-12)
    assert piston_couette_m3_rad(pump.with_overrides({"leakage.plate_film_m": 20e-6})) == base
    g = pump.geometry
    # sum r h0 a (S_A - S_B)/4 with S = 2 for ideal timing: 7 r h0 a (1.998 here: 1 deg dead zones)
    assert base == pytest.approx(7 * g.piston_radius_m * 12e-6 * g.stroke_amplitude_m, rel=2e-3)


@pytest.mark.xfail(
    strict=True,
    reason="since the plate lands are derived from the plate geometry (issue 10), A <-> B leaks "
    "only through chamber bridges, so the direct port_port_land is 0; the cross-port equivalent "
    "must come from reducing the per-angle leakage network (pending, diagnosis)",
)
def test_conductances_scale_with_inverse_viscosity(pump: ParameterSet) -> None:
    hot = hp.Conditions(353.15, COND.speed_rad_s, COND.charge_pa)
    fl = fluid_of(pump)
    ratio = float(fl.viscosity_pa_s(313.15) / fl.viscosity_pa_s(353.15))
    # laminar laws (003 eq. 3, lands): G ~ 1/mu, eccentricity does not depend on temperature
    for name in ("drain_a_conductance_m3_s_pa", "cross_port_conductance_m3_s_pa"):
        assert _eq(pump, hot)[name] / _eq(pump)[name] == pytest.approx(ratio, rel=1e-9)


def test_check_valve_leak_area_per_valve(pump: ParameterSet) -> None:
    leaky = pump.with_overrides({"circuit.check_b_leak_area_m2": 0.02e-6})
    eq = _eq(leaky)
    assert eq["check_b_leak_area_m2"] == pytest.approx(0.02e-6)  # closed seat: the leak area
    assert eq["check_a_leak_area_m2"] == 0.0


def test_aeration_lowers_the_effective_modulus(pump: ParameterSet) -> None:
    aerated = pump.with_overrides({"fluid.air_fraction": 0.02})
    k0, k1 = _eq(pump)["bulk_modulus_eff_pa"], _eq(aerated)["bulk_modulus_eff_pa"]
    # isothermal air at 50 bar: 1/K_e ~ 1/K_l + x0 p_atm / p^2 (Merritt 1967 sec. 2.3)
    fl = fluid_of(pump)
    kl = float(fl.liquid_modulus_pa(313.15)) + fl.bulk_modulus_slope * 50e5
    approx = 1.0 / (1.0 / kl + 0.02 * fl.p_atm_pa / 50e5**2)
    assert k1 < k0
    assert k1 == pytest.approx(approx, rel=0.02)  # the series form neglects x0 in the weights


def test_accumulator_capacitance_follows_the_precharge(pump: ParameterSet) -> None:
    # polytropic gas above pre-charge: C = V0/n p0^(1/n) / p^(1 + 1/n) (Merritt 1967)
    low = pump.with_overrides({"circuit.accumulator_precharge_pa": 20e5})
    n = pump.circuit.polytropic_index
    ratio = _eq(low)["accumulator_capacitance_m3_pa"] / _eq(pump)["accumulator_capacitance_m3_pa"]
    # the kernel's smoothed corner (width 0.02 p0) shifts the pressure it sees by
    # ~ (0.02 p0)^2 / (4 (p - p0)) above the corner: 0.2 % for 40 vs 20 bar at 50 bar
    assert ratio == pytest.approx(0.5 ** (1.0 / n), rel=3e-3)


def test_friction_equivalents_are_linear_in_the_bearing_multiplier(pump: ParameterSet) -> None:
    # the SKF torque scales with the multiplier, the projection is linear: equal steps
    vals = [
        hp.friction_equivalent(
            pump.with_overrides({"bearings.friction_multiplier": m}),
            hp.OperatingPoints.default(COND), 313.15,
        )
        for m in (1.0, 2.0, 4.0)
    ]  # fmt: skip
    for j in range(2):
        assert vals[2][j] - vals[0][j] == pytest.approx(3.0 * (vals[1][j] - vals[0][j]), rel=1e-9)
    assert vals[1][1] > vals[0][1] > 0.0  # bearings add Coulomb (load) friction


def test_loss_torque_at_zero_pressure_is_viscous(pump: ParameterSet) -> None:
    # no pressure: no bearing load beyond the 1 N regularisation, no pressure shear; what is
    # left is the barrel film (003 eq. 4) and the piston gaps' viscous force (003 eq. 3)
    pts = hp.OperatingPoints(np.array([200.0]), np.array([50e5]), np.array([50e5]),
                             np.array([50e5]), np.array([313.15]))  # fmt: skip
    torque = hp.mechanical_loss_torque_n_m(pump, pts)[0]
    g = pump.geometry
    mu = float(fluid_of(pump).viscosity_pa_s(313.15))
    h = pump.leakage.plate_film_m
    barrel = math.pi * mu * 200.0 / (2 * h) * (g.r4_m**4 - g.r3_m**4 + g.r2_m**4 - g.r1_m**4)
    assert torque > barrel  # plus the pistons and the bearings' unloaded torque
    assert torque == pytest.approx(barrel, rel=0.6)  # the barrel film dominates (measured 0.7)


def test_sensor_bias_from_the_fault_file() -> None:
    spec = load_faults()["pressure_sensor_bias"]
    # faults/pressure_sensor_bias.toml: 0 to 5 bar, linear in severity
    assert hp.sensor_bias_pa([FaultInstance(spec, 0.4)]) == pytest.approx(2e5)
    pump_fault = load_faults()["piston_bore_wear"]
    assert hp.sensor_bias_pa([FaultInstance(pump_fault, 1.0)]) == 0.0
