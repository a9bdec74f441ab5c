"""Term-level tests of the assembled right-hand side against analytic references (issue 10,
item 5): a sign or a factor wrong in ``rhs.evaluate`` must fail here, not only in a kernel test.

At equal pressures everywhere no pressure-driven flow exists, so what the model books must be
exactly the per-piston Couette terms of ``003`` eq. 3 (drain flow) and the friction terms
(shaft torque), computed here by hand from the geometry.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pumpfdi.physics.fluid import dynamic_viscosity_pa_s
from pumpfdi.physics.gaps import barrel_viscous_moment_n_m, piston_eccentricity_ratio
from pumpfdi.prototype import layout as L
from pumpfdi.prototype.conductances import leakage_conductances
from pumpfdi.prototype.model import build_arrays
from pumpfdi.prototype.rhs import _bearings, evaluate

TEMP_K = 313.15
P0 = 101325.0  # every node at the density reference: density ratios are exactly 1


def _evaluate(pump, theta, omega, p=P0):
    m = build_arrays(pump)
    n = m.n_pistons
    ns = L.n_states(n)
    pt = np.array([0.0])
    pv = np.zeros((1, len(L.PROFILE_COLUMNS)))
    pv[0, [L.C_SPEED, L.C_PA, L.C_PB, L.C_TEMP]] = [omega, p, p, TEMP_K]
    y = np.zeros(ns)
    i_pa, i_pb, i_pc, i_acc, *_ = L.offsets(n)
    y[L.TH], y[L.OM] = theta, omega
    y[L.P0 : L.P0 + n] = p
    y[[i_pa, i_pb, i_pc, i_acc]] = p
    dy, out = np.zeros(ns), np.zeros(L.N_OUT)
    cm = m.compiled(pt, pv, L.LOAD_PORTS, L.DRIVE_SPEED)
    evaluate(0.0, y, cm, dy, np.zeros((ns, ns)), out, False)
    return m, dy, out


def _geometry(pump):
    g, lk = pump.geometry, pump.leakage
    mu = float(dynamic_viscosity_pa_s(TEMP_K, pump.fluid.name))
    return g, lk, mu


@pytest.mark.parametrize("theta", [0.2, 1.3, 2.9, 4.4])
@pytest.mark.parametrize("omega", [500.0, -1085.5])
def test_drain_flow_at_equal_pressures_is_the_couette_drag(pump, theta, omega):
    # 003 eq. 3 first row with dp = 0: Q = pi r h0 v per piston, v the piston velocity
    # chamber -> case (out of its bore). The chamber volume is V0 + A a (1 + cos phi)
    # (physics.kinematics), so the piston leaves its bore at v = -a omega sin(phi). One worn
    # piston (30 um): with equal clearances the seven drag flows sum to zero
    pump = pump.with_overrides({"leakage.piston_clearance_m[3]": 30e-6})
    g, lk, _ = _geometry(pump)
    _, _, out = _evaluate(pump, theta, omega)
    a = g.stroke_amplitude_m
    want = 0.0
    for i, h0 in enumerate(lk.piston_clearance_m):
        phi = theta + 2 * math.pi * i / g.n_pistons
        v = -a * omega * math.sin(phi)
        want += math.pi * g.piston_radius_m * h0 * v
    # relative 1e-12: same arithmetic; the land and bridge terms are exactly zero at dp = 0
    assert out[L.O_QL] == pytest.approx(want, rel=1e-12, abs=1e-18)
    assert abs(want) > 1e-9  # a non-trivial reference (~1e-7 m3/s at 500 rad/s)


@pytest.mark.parametrize("theta", [0.2, 2.9])
@pytest.mark.parametrize("omega", [500.0, -1085.5])
def test_torque_at_equal_pressures_is_friction_only(pump, theta, omega):
    # no pressure torque: the shaft torque is the pistons' viscous drag (003 eq. 3 second row,
    # F = C v, lever a sin(phi)), the barrel film moment (003 eq. 4, fourth powers) and the
    # SKF bearing torque at the (zero) piston loads: hand sum of the three
    g, lk, mu = _geometry(pump)
    m, _, out = _evaluate(pump, theta, omega)
    a = g.stroke_amplitude_m
    prm = m.prm
    f_ref = g.piston_mass_kg * g.pitch_radius_m * lk.eccentricity_reference_speed_rad_s**2
    drag = 0.0
    for i, h0 in enumerate(lk.piston_clearance_m):
        phi = theta + 2 * math.pi * i / g.n_pistons
        e = float(piston_eccentricity_ratio(omega, g.piston_mass_kg, g.pitch_radius_m,
                                            lk.piston_eccentricity_ratio[i],
                                            lk.eccentricity_max_ratio, f_ref))  # fmt: skip
        c = 2 * math.pi * g.piston_radius_m * mu * g.piston_length_m / (h0 * math.sqrt(1 - e * e))
        drag += c * (a * omega * math.sin(phi)) * a * math.sin(phi)  # F v-aligned x lever
    film = leakage_conductances(pump, TEMP_K).film_m
    barrel = float(barrel_viscous_moment_n_m(omega, film, mu, g.r1_m, g.r2_m, g.r3_m, g.r4_m))
    nu = mu / float(prm[L.RHO_REF])  # kinematic viscosity at the reference density (40 degC)
    # zero thrust: each bearing's regularised radial load is sqrt(0 + 0 + 1) = 1 N
    bearings = float(_bearings(omega, nu, 1.0, 1.0, 0.0, prm))
    want = drag + barrel + bearings
    # rel 1e-6: nu here uses the reference density (the model's density at 40 degC and 1 atm
    # equals it to 1e-9); drag and the barrel moment dominate, each > 10x the tolerance
    assert out[L.O_TQ] == pytest.approx(want, rel=1e-6)
    assert drag * omega > 0 and barrel * omega > 0  # both oppose the motion


@pytest.mark.parametrize("theta", [0.2, 2.9])
def test_capacitances_out_of_the_rhs_are_the_chamber_law(pump, theta):
    # the integrator's flow-referred error scale reads each chamber's capacitance V / K_e out
    # of the right-hand side (evaluate_at): V from the kinematic volume law (physics.kinematics)
    # at that chamber's angle, K_e the effective modulus at its pressure; the right-hand side is
    # the same with and without them
    from pumpfdi.physics.fluid import (
        bulk_modulus_at_temperature_pa,
        effective_bulk_modulus_pa,
        tangent_bulk_modulus_pa,
    )
    from pumpfdi.physics.kinematics import chamber_volume_m3
    from pumpfdi.prototype.rhs import evaluate_at

    m = build_arrays(pump)
    n = m.n_pistons
    ns = L.n_states(n)
    pt = np.array([0.0])
    pv = np.zeros((1, len(L.PROFILE_COLUMNS)))
    pv[0, [L.C_SPEED, L.C_PA, L.C_PB, L.C_TEMP]] = [1085.5, 153e5, 50e5, TEMP_K]
    y = np.zeros(ns)
    i_pa, i_pb, i_pc, i_acc, *_ = L.offsets(n)
    y[L.TH], y[L.OM] = theta, 1085.5
    p_ch = np.linspace(2e5, 300e5, n)  # a spread of chamber pressures: K_e differs per chamber
    y[L.P0 : L.P0 + n] = p_ch
    y[[i_pa, i_pb, i_pc, i_acc]] = [153e5, 50e5, 3e5, 50e5]
    cm = m.compiled(pt, pv, L.LOAD_PORTS, L.DRIVE_SPEED)
    dy0, dy1 = np.zeros(ns), np.zeros(ns)
    jac0, jac1 = np.zeros((ns, ns)), np.zeros((ns, ns))
    cap = np.full(n, np.nan)
    evaluate(0.0, y, cm, dy0, jac0, np.zeros(0), True)
    evaluate_at(0.0, y, cm, dy1, jac1, np.zeros(0), True, cap)
    np.testing.assert_array_equal(dy0, dy1)
    np.testing.assert_array_equal(jac0, jac1)
    prm = m.prm
    k0t = bulk_modulus_at_temperature_pa(TEMP_K, prm[L.BETA_L], prm[L.BETA_TC], prm[L.T_REF])
    kl = tangent_bulk_modulus_pa(p_ch, k0t, prm[L.BETA_PC])
    ke = effective_bulk_modulus_pa(p_ch, kl, prm[L.AIR_X], prm[L.P_ATM], prm[L.AIR_N])
    phi = theta + 2 * math.pi * np.arange(n) / n
    vol = chamber_volume_m3(phi, prm[L.STROKE], prm[L.A_P], prm[L.V_DEAD])
    # 1e-12: the right-hand side's cosines come from a rotation recurrence
    np.testing.assert_allclose(cap, vol / ke, rtol=1e-12)
