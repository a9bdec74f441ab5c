"""The prototype's hot-path laws agree with the physics library, and the analytic Jacobian
agrees with finite differences (STYLE.md 8: analytic Jacobian vs. finite differences)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pumpfdi.physics.fluid import (
    density_kg_m3,
    effective_bulk_modulus_pa,
    fluid_properties,
    liquid_bulk_modulus_pa,
)
from pumpfdi.prototype import layout as L
from pumpfdi.prototype.model import build_arrays
from pumpfdi.prototype.rhs import _beta, _rho_ratio, evaluate


@pytest.mark.parametrize("p", [2e3, 1e5, 5e6, 3.5e7])
@pytest.mark.parametrize("air", [0.0, 0.002, 0.02])
def test_bulk_modulus_and_density_match_physics(pump, p, air):
    m = build_arrays(pump.with_overrides({"fluid.air_fraction": air}))
    prm = m.prm
    temp = 330.0
    k0t = prm[L.BETA_L] * math.exp(-prm[L.BETA_TC] * (temp - prm[L.T_REF]))
    fl = fluid_properties(pump.fluid.name)
    kl = liquid_bulk_modulus_pa(p, temp, fl.bulk_modulus_ref_pa, fl.bulk_modulus_slope,
                                fl.bulk_modulus_temp_coeff_1_k, fl.temp_ref_k)  # fmt: skip
    ref = float(effective_bulk_modulus_pa(p, kl, air, 101325.0, 1.0))
    assert _beta(p, k0t, prm) == pytest.approx(ref, rel=1e-9)
    args = (
        330.0,
        fl.density_ref_kg_m3,
        101325.0,
        fl.temp_ref_k,
        fl.thermal_expansion_1_k,
        fl.bulk_modulus_ref_pa,
        fl.bulk_modulus_slope,
        fl.bulk_modulus_temp_coeff_1_k,
    )
    ratio = float(density_kg_m3(p, *args) / density_kg_m3(101325.0, *args))
    assert _rho_ratio(p, k0t, prm) == pytest.approx(ratio, rel=1e-6)


@pytest.mark.parametrize("load", [L.LOAD_PORTS, L.LOAD_ORIFICE, L.LOAD_ACTUATOR])
@pytest.mark.parametrize("drive", [L.DRIVE_SPEED, L.DRIVE_TORQUE])
@pytest.mark.parametrize("p_b", [50e5, 49.4e5], ids=["valves-closed", "check-b-opening"])
def test_jacobian_matches_finite_differences(pump, load, drive, p_b):
    # p_b = 49.4 bar: the accumulator (50 bar) is 0.6 bar above line B, inside the re-feeding
    # check valve's 0.3-1 bar opening band (eha-mbd7), so its opening law and slope are live
    m = build_arrays(pump)
    n = m.n_pistons
    ns = L.n_states(n)
    pt = np.array([0.0])
    pv = np.zeros((1, len(L.PROFILE_COLUMNS)))
    pv[0, [L.C_SPEED, L.C_PA, L.C_PB, L.C_TEMP, L.C_ORIF]] = [900.0, 153e5, 50e5, 313.15, 1.5e-6]
    pv[0, L.C_TORQUE] = 2.0
    rng = np.random.default_rng(1)
    y = np.zeros(ns)
    i_pa, i_pb, i_pc, i_acc, i_xb, i_vb, i_xr, i_vr = L.offsets(n)
    y[L.TH], y[L.OM] = 0.37, 900.0
    y[L.P0 : L.P0 + n] = 100e5 + 30e5 * rng.standard_normal(n)
    y[[i_pa, i_pb, i_pc, i_acc]] = [153e5, p_b, 50.2e5, 50e5]
    y[[i_xb, i_vb, i_xr, i_vr]] = [0.1e-6, 1e-4, 0.01, 0.05]
    f0, jac, out = np.zeros(ns), np.zeros((ns, ns)), np.zeros(L.N_OUT)
    cm = m.compiled(pt, pv, load, drive)
    evaluate(0.0, y, cm, f0, jac, out, True)
    scale = np.full(ns, 1e5)
    scale[[L.TH, L.OM, i_xb, i_vb, i_xr, i_vr]] = [1e-3, 1.0, 1e-8, 1e-4, 1e-5, 1e-4]
    fd = np.zeros((ns, ns))
    for j in range(ns):
        h = 1e-4 * scale[j]
        f1, f2 = np.zeros(ns), np.zeros(ns)
        for f, s in ((f1, 1.0), (f2, -1.0)):
            yy = y.copy()
            yy[j] += s * h
            evaluate(0.0, yy, cm, f, np.zeros((ns, ns)), out, False)
        fd[:, j] = (f1 - f2) / (2 * h)
    # Every entry, every column (issue 10 item 5): the analytic Jacobian of the assembled model
    # against central differences, each column weighted by a typical excursion of its state
    # (10 MPa, 1 rad, 1000 rad/s, 1 um, 1 cm/s, 1 cm, 0.1 m/s) so that the entries of a row
    # are comparable. Tolerance: 1e-3 of the row's largest weighted entry (central-difference
    # truncation ~1e-6; the one approximation left is the density-ratio derivative of booked
    # flows, p / K ~ 1e-2 of q / (g dp), below 1e-3).
    names = L.state_names(n)
    w = np.full(ns, 1e7)
    w[[L.TH, L.OM, i_xb, i_vb, i_xr, i_vr]] = [1.0, 1e3, 1e-6, 1e-2, 1e-2, 1e-1]
    bad = []
    for i in range(ns):
        row = np.max(np.abs(fd[i] * w)) + 1e-300
        for j in range(ns):
            err = abs(jac[i, j] - fd[i, j]) * w[j] / row
            if err > 1e-3:
                bad.append(f"d {names[i]} / d {names[j]}: {jac[i, j]:.6g} vs fd {fd[i, j]:.6g}")
    assert not bad, "\n".join(bad)


def test_angle_column_at_a_land_layout_kink_is_the_one_ahead_of_the_rotation(pump):
    # The integrator ends steps on the slot/land kinks and starts the next step 1e-9 rad past
    # one (integrate._to_next_kink), with the Jacobian evaluated there. At the kink where a
    # port's trailing edge leaves the groove start of slot B (s - g + w/2, a kink of the
    # valve-plate land layout only), the right-hand side's angle slope ahead of the rotation
    # differs from the one behind it by five orders of magnitude in the chamber at the kink
    # (a bridge of the layout vanishes there). The Jacobian must carry the slope of the piece
    # the step travels: a central difference gave their mean (1.5e16 against -1.6e13 1/s
    # for that chamber, wrong sign; measured, benchmarks/RESULTS.md "Branch rtf3").
    # Reference: a forward difference of the right-hand side, 1e-7 rad (the layout is
    # piecewise linear, the other terms smooth: truncation ~1e-6 relative); tolerance 3e-3,
    # the density-ratio approximation of the Jacobian (test above: below 1e-3 of a row).
    m = build_arrays(pump)
    g = pump.geometry
    n = m.n_pistons
    ns = L.n_states(n)
    pt = np.array([0.0])
    pv = np.zeros((1, len(L.PROFILE_COLUMNS)))
    pv[0, [L.C_SPEED, L.C_PA, L.C_PB, L.C_TEMP, L.C_ORIF]] = [900.0, 153e5, 50e5, 313.15, 1.5e-6]
    cm = m.compiled(pt, pv, L.LOAD_PORTS, L.DRIVE_SPEED)
    i_pa, i_pb, i_pc, i_acc, i_xb, i_vb, _, _ = L.offsets(n)
    y = np.zeros(ns)
    y[L.TH] = g.slot_b_start_rad - g.groove_angle_rad + 0.5 * g.port_width_rad + 1e-9
    y[L.OM] = 900.0
    y[L.P0 : L.P0 + n] = 100e5 + 30e5 * np.random.default_rng(1).standard_normal(n)
    y[[i_pa, i_pb, i_pc, i_acc]] = [153e5, 50e5, 50.2e5, 50e5]
    y[[i_xb, i_vb]] = [0.1e-6, 1e-4]
    f0, jac, out = np.zeros(ns), np.zeros((ns, ns)), np.zeros(L.N_OUT)
    evaluate(0.0, y, cm, f0, jac, out, True)

    def rhs_at(theta: float) -> np.ndarray:
        yy = y.copy()
        yy[L.TH] = theta
        f = np.zeros(ns)
        evaluate(0.0, yy, cm, f, np.zeros((ns, ns)), out, False)
        return f

    d = 1e-7
    ahead = (rhs_at(y[L.TH] + d) - f0) / d
    behind = (f0 - rhs_at(y[L.TH] - d)) / d
    # the kink is real: chamber 0's slopes on the two sides differ by > 1e4
    assert abs(behind[L.P0]) > 1e4 * abs(ahead[L.P0])
    np.testing.assert_allclose(jac[:, L.TH], ahead, rtol=3e-3, atol=1e-9 * np.abs(ahead).max())
