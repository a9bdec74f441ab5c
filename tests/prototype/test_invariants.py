"""Physical invariants of the prototype (STYLE.md 8: mass balance, zero speed, losses >= 0,
a leak-free pump delivers displacement x speed)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pumpfdi
from pumpfdi.physics.fluid import fluid_properties, liquid_bulk_modulus_pa
from pumpfdi.prototype.conductances import leakage_conductances
from tests.prototype._common import FREV, RPM_FIG7, steady

OMEGA = RPM_FIG7 * math.pi / 30.0


def _mean(run, ch):
    return float(steady(run, ch).mean())


def test_mass_balance(fig7_run, pump):
    run = fig7_run(12.0, 1e-4)  # 153 / 50 bar, 10366 rpm, 16 um film (003 Fig. 7 point)
    p16 = pump.with_overrides({"leakage.plate_film_m": 16e-6})
    disp_flow = p16.geometry.displacement_m3_rad * OMEGA
    q_a, q_d = _mean(run, "q_a_m3_s"), _mean(run, "q_drain_m3_s")
    pa, pb = 153e5, 50e5
    # Independent estimates of what does not reach port A (physics kernels, not the model):
    # A -> B across the direct plate bridges (003 sub-model 5; revolution mean: with 7 ports a
    # dead zone is almost never free of a port, so this is small; a sealed chamber's bridges
    # to A and B exchange fluid with it, which shows up in its pre-compression) ...
    g = p16.geometry
    fl = fluid_properties(p16.fluid.name)
    c = leakage_conductances(p16, 313.15)
    q_ab = c.port_port_land_m3_s_pa * (pa - pb)
    # ... and the pre-compression of each chamber arriving at A with its largest volume
    # (V0 + 2 S a) filled at p_B: it takes back V_max (p_A - p_B) / K from port A (000 eq. 3).
    k = float(liquid_bulk_modulus_pa(0.5 * (pa + pb), 313.15, fl.bulk_modulus_ref_pa,
                                     fl.bulk_modulus_slope, fl.bulk_modulus_temp_coeff_1_k,
                                     fl.temp_ref_k))  # fmt: skip
    v_max = g.dead_volume_m3 + 2.0 * g.piston_area_m2 * g.stroke_amplitude_m
    q_comp = g.n_pistons * FREV * v_max * (pa - pb) / k
    # Issue 3: delivered = displacement x speed - internal leakage - compressibility, within
    # 1 % of the displacement flow. Internal leakage = the drain flow (nearly all from the
    # 103 bar side; the case sits 0.4 bar above p_B) + the A -> B bridge leakage.
    expected = disp_flow - q_d - q_ab - q_comp
    print(
        f"q_a {q_a * 6e4:.4f} expected {expected * 6e4:.4f} L/min (D w {disp_flow * 6e4:.4f}, "
        f"drain {q_d * 6e4:.4f}, A->B {q_ab * 6e4:.4f}, compression {q_comp * 6e4:.4f})"
    )
    assert abs(q_a - expected) < 0.01 * disp_flow, (q_a, expected, q_d, q_ab, q_comp)
    # Mass conservation of the whole pump (exact in the model up to the integration error):
    # what enters at B leaves at A or through the drain (densities: Murnaghan law of the fluid)
    q_b = _mean(run, "q_b_m3_s")
    pc = _mean(run, "p_case_pa")
    kp, k0 = fl.bulk_modulus_slope, fl.bulk_modulus_ref_pa  # fluid reference is 40 degC

    def rho(p: float) -> float:
        return (1.0 + kp * (p - 101325.0) / k0) ** (1.0 / kp)

    imbalance = rho(pb) * q_b - rho(pa) * q_a - rho(pc) * q_d
    print(f"mass imbalance {imbalance / disp_flow:.2e} of D w")
    assert abs(imbalance) < 1e-3 * disp_flow, imbalance


def test_leak_free_pump_delivers_displacement_times_speed(pump):
    tight = pump.with_overrides(
        {
            "leakage.piston_clearance_m": [1e-7] * 7,  # leakage ~ h^3: 1e-6 of the 12 um value
            "leakage.plate_film_m": 1e-6,
            "barrel.contact_height_m": 0.5e-6,
            "fluid.bulk_modulus_liquid_pa": 5e9,  # upper bound of the schema: ~stiff fluid
            "fluid.air_fraction": 0.0,
        }
    )
    run = pumpfdi.simulate(tight, "constant", duration_s=13 / FREV, sample_rate_hz=FREV * 140,
                           sensors="ideal")  # fmt: skip
    q_a = _mean(run, "q_a_m3_s")
    disp_flow = tight.geometry.displacement_m3_rad * OMEGA
    # remaining shortfall is the 103 bar pre-compression at K = 5 GPa, ~0.3 %: 1 % allowed
    assert abs(q_a - disp_flow) < 0.01 * disp_flow, (q_a, disp_flow)


def test_zero_speed_gives_zero_flow(pump):
    run = pumpfdi.simulate(pump, "constant", load="orifice", speed_rad_s=0.0, duration_s=0.02,
                           sample_rate_hz=5000.0, sensors="ideal")  # fmt: skip
    d = run.truth
    q_ref = pump.geometry.displacement_m3_rad * OMEGA
    for ch in ("q_a_m3_s", "q_b_m3_s", "q_drain_m3_s"):
        # nothing moves: flows vanish to 1e-9 of the 10366 rpm displacement flow
        assert np.max(np.abs(d[ch].to_numpy())) < 1e-9 * q_ref, ch
    # and the circuit stays at its charge pressure (50 bar, eha-mbd7 circuit) within 1 Pa
    assert np.max(np.abs(d["p_a_pa"].to_numpy() - 50e5)) < 1.0


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["pumping", "motoring"])
def test_shaft_power_covers_hydraulic_power(pump, sign):
    # Pumping: +speed with A high. Motoring (4th quadrant): -speed with A still high, the
    # fluid drives the shaft. In both, losses = shaft power - hydraulic power >= 0.
    run = pumpfdi.simulate(pump, "constant", speed_rad_s=sign * OMEGA, duration_s=13 / FREV,
                           sample_rate_hz=FREV * 140, sensors="ideal")  # fmt: skip
    d = run.truth
    sl = slice(3 * 140, 13 * 140)
    shaft = np.mean((d["torque_shaft_nm"] * d["shaft_speed_rad_s"]).to_numpy()[sl])
    hyd = np.mean(
        (d["p_a_pa"] * d["q_a_m3_s"] - d["p_b_pa"] * d["q_b_m3_s"]
         + d["p_case_pa"] * d["q_drain_m3_s"]).to_numpy()[sl]
    )  # fmt: skip
    assert shaft - hyd > 0.0, (shaft, hyd)
    if sign > 0:
        # a sane pump: overall efficiency between 50 % and 100 % at its rated point
        assert 0.5 < hyd / shaft < 1.0
    else:
        assert shaft < 0.0 < -hyd  # power flows from the fluid to the shaft
