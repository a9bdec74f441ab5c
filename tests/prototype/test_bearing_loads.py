"""The shaft-bearing loads follow the pump type (issue 10 item 4): a swash plate takes the piston
thrust, a bent axis passes it to the shaft.

References: ``000_d20ade2252bb5709.txt`` eq. 2 (swash-plate reaction ``F_Z2 = sum A p_i``,
``F_Y2 = -tan(beta) sum A p_i``); physics/bearings.py for the two load kernels.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import pumpfdi
from pumpfdi.physics.bearings import (
    bent_axis_shaft_bearing_loads_n,
    overhung_shaft_reactions_n,
    swash_plate_shaft_bearing_loads_n,
)
from pumpfdi.physics.fluid import walther_kinematic_viscosity_m2_s
from pumpfdi.prototype import layout as L
from pumpfdi.prototype import piston_thrust_loads
from pumpfdi.prototype.model import build_arrays
from pumpfdi.prototype.rhs import _bearings, evaluate
from tests.prototype.test_laws import test_jacobian_matches_finite_differences as jacobian_check

BETA = math.radians(12.5)  # 002 Table 1 swash-plate angle


def test_swash_plate_axial_shaft_load_is_independent_of_the_piston_thrust() -> None:
    # the thrust goes to the swash plate (000 eq. 2): exactly zero for any thrust and angle
    for thrust in (-5e4, 0.0, 1.0, 2.48e4, 3e5):
        for beta in (0.05, BETA, 0.35):
            axial, _ = swash_plate_shaft_bearing_loads_n(thrust, beta)
            assert axial == 0.0


def test_swash_plate_radial_shaft_load_is_the_sum_of_the_side_forces() -> None:
    # hand value: 5 of the 10 swash-10 pistons (d = 14.5 mm, 20 um clearance) at 30 MPa above
    # the case, F_i = 30e6 * (pi/4 * 14.5e-3^2 + pi * 7.25e-3 * 20e-6) = 4967.56 N, so
    # |sum F_i tan(beta)| = 5 * 4967.56 * tan(12.5 deg) = 5506.41 N. Tolerance 1e-6: the only
    # deviation is the 1 N^2 regularisation under the root (1e-9 relative at 2.5e4 N).
    sw = pumpfdi.load_pump("swash-10")
    p = np.array([[30e6] * 5 + [0.0] * 5, [0.0] * 5 + [30e6] * 5])
    out = piston_thrust_loads(sw, [0.3, 1.9], p, 0.0)
    np.testing.assert_allclose(out["piston_thrust_n"], 24837.82, rtol=1e-6)
    np.testing.assert_allclose(out["shaft_radial_n"], 5506.41, rtol=1e-6)
    np.testing.assert_allclose(out["swash_plate_transverse_n"], 5506.41, rtol=1e-6)
    np.testing.assert_array_equal(out["shaft_axial_n"], 0.0)
    np.testing.assert_allclose(out["swash_plate_axial_n"], 24837.82, rtol=1e-6)
    # which pistons carry the pressure does not matter (all side forces are parallel)
    assert out["shaft_radial_n"][0] == pytest.approx(out["shaft_radial_n"][1], rel=1e-12)


def test_bent_axis_bearing_loads_equal_the_vibro_statics_of_the_drive_flange() -> None:
    # one resolution of the rod forces: the prototype's kernel (ODC-referenced angles, sums
    # of F_i) against the vibroacoustic chain's drive_flange_loads + shaft_bearing_reactions_n
    # (its frame has the outer dead centre at theta = phi + pi/2, vibro/excitation.py) on
    # random chamber pressures; only the 1 N^2 regularisation differs (it adds 1/(2|F|) N:
    # below 5e-3 N at |F| >= 100 N)
    from pumpfdi.physics.vibroacoustics import drive_flange_loads, shaft_bearing_reactions_n

    eha = pumpfdi.load_pump("eha-mbd7")
    g, b = eha.geometry, eha.bearings
    n = g.n_pistons
    rng = np.random.default_rng(11)
    for _ in range(20):
        th = rng.uniform(0.0, 2 * math.pi)
        p = rng.uniform(0.0, 300e5, n)
        phi = th + 2 * math.pi * np.arange(n) / n
        f = p * g.piston_area_m2
        ax, near, far = bent_axis_shaft_bearing_loads_n(
            f.sum(), (f * np.cos(phi)).sum(), (f * np.sin(phi)).sum(), g.tilt_angle_rad,
            g.pitch_radius_m, b.bearing_span_m, b.load_offset_m,
        )  # fmt: skip
        fy, fz, mx, my, _ = drive_flange_loads(
            p, g.piston_area_m2, g.pitch_radius_m, phi + 0.5 * math.pi, g.tilt_angle_rad
        )
        nx, ny, fx2, fy2 = shaft_bearing_reactions_n(0.0, fy, mx, my, b.bearing_span_m,
                                                     b.load_offset_m)  # fmt: skip
        assert ax == pytest.approx(float(fz), rel=1e-12)
        assert near == pytest.approx(math.hypot(nx, ny), rel=1e-9, abs=5e-3)
        assert far == pytest.approx(math.hypot(fx2, fy2), rel=1e-9, abs=5e-3)
        assert min(near, far) > 100.0


def test_bent_axis_bearing_reactions_balance_force_and_moment() -> None:
    # statics of the overhung shaft: the two reactions (vectors, unregularised) balance the
    # lateral force sin(alpha) S and the moment about the near bearing, for any thrust
    a_tilt, r, span, off = 0.35, 0.0147, 0.025, 0.010
    rng = np.random.default_rng(5)
    for s, tx, ty in rng.uniform(-5e4, 5e4, (50, 3)):
        f_y = math.sin(a_tilt) * s
        m_x = math.cos(a_tilt) * r * tx
        m_y = math.cos(a_tilt) * r * ty
        nx, ny, fx, fy = overhung_shaft_reactions_n(0.0, f_y, m_x, m_y, span, off)
        # force balance: the housing receives the applied load
        assert nx + fx == pytest.approx(0.0, abs=1e-9 * abs(s) + 1e-9)
        assert ny + fy == pytest.approx(f_y, rel=1e-12, abs=1e-9)
        # moment balance about the near bearing (z = 0; far bearing at z = -L, load at +a):
        # the far reaction on the shaft, R2 = -far, satisfies L R2y = a F_y - M_x and
        # L R2x = a F_x + M_y (the kernel's Notes; Shigley ch. 3)
        assert -span * fy == pytest.approx(off * f_y - m_x, rel=1e-9, abs=1e-6)
        assert -span * fx == pytest.approx(m_y, rel=1e-9, abs=1e-6)
    # with no moment arm (R = 0) the bearings share the lateral force by the levers of an
    # overhung load, 1 + a/L and a/L (abs 1e-3 N: the 1 N^2 regularisation adds 1/(2|F|) N)
    _, near, far = bent_axis_shaft_bearing_loads_n(1e4, 3e3, 4e3, a_tilt, 0.0, span, off)
    assert near == pytest.approx(math.sin(a_tilt) * 1e4 * (1 + off / span), abs=1e-3)
    assert far == pytest.approx(math.sin(a_tilt) * 1e4 * off / span, abs=1e-3)


def test_eha_bearings_carry_the_moment_couple_at_the_test_point() -> None:
    # hand value, eha-mbd7 (R = 14.65 mm, alpha = 20 deg, L = 25 mm, a = 10 mm): pistons
    # 0-2 (phi = 0, 51.4, 102.9 deg) at 200 bar above the case, A = 38.48 mm2 -> F = 769.7 N
    # each, S = 2309 N, sum F cos = 769.7 (1 + 0.6235 - 0.2225) = 1078.3 N, sum F sin =
    # 769.7 (0 + 0.7818 + 0.9749) = 1352.1 N. F_Y = 0.3420 S = 789.8 N; k = cos(alpha) R / L
    # = 0.5506; near = (k 1352.1, 789.8 * 1.4 - k 1078.3) = (744.5, 512.0) -> 903.5 N;
    # far = (-744.5, -(789.8 * 0.4 - k 1078.3)) = (-744.5, 277.8) -> 794.6 N. The old model
    # gave sin(alpha) |T| = 0.342 * 1730.4 = 591.9 N x (1.4, 0.4) = (828.6, 236.8) N.
    eha = pumpfdi.load_pump("eha-mbd7")
    g = eha.geometry
    p = np.array([[200e5] * 3 + [0.0] * (g.n_pistons - 3)])
    out = piston_thrust_loads(eha, [0.0], p, 0.0)
    f = 200e5 * (g.piston_area_m2 + math.pi * g.piston_radius_m
                 * np.asarray(eha.leakage.piston_clearance_m))  # fmt: skip
    assert f[0] == pytest.approx(769.7, rel=1e-2)  # the gap annulus adds 0.3 %
    scale = f[:3].sum() / (3 * 769.7)
    assert out["bearing_near_radial_n"][0] == pytest.approx(903.5 * scale, rel=2e-3)
    assert out["bearing_far_radial_n"][0] == pytest.approx(794.6 * scale, rel=2e-3)


def _torque(pump: pumpfdi.ParameterSet, swash: float) -> tuple[float, np.ndarray, np.ndarray]:
    m = build_arrays(pump)
    prm = m.prm.copy()
    prm[L.SWASH] = swash
    n = m.n_pistons
    ns = L.n_states(n)
    pt = np.array([0.0])
    pv = np.zeros((1, len(L.PROFILE_COLUMNS)))
    pv[0, [L.C_SPEED, L.C_PA, L.C_PB, L.C_TEMP]] = [157.0, 302e5, 2e5, 313.15]
    y = np.zeros(ns)
    i_pa, i_pb, i_pc, i_acc, *_ = L.offsets(n)
    y[L.TH], y[L.OM] = 0.21, 157.0
    y[L.P0 : L.P0 + n] = [302e5] * 5 + [2e5] * 5
    y[[i_pa, i_pb, i_pc, i_acc]] = [302e5, 2e5, 2e5, 2e5]
    out = np.zeros(L.N_OUT)
    cm = m.compiled(pt, pv, L.LOAD_PORTS, L.DRIVE_SPEED, prm=prm)
    evaluate(0.0, y, cm, np.zeros(ns), np.zeros((ns, ns)), out, False)
    return float(out[L.O_TQ]), prm, y


def test_assembled_model_loads_the_bearings_by_pump_type() -> None:
    sw = pumpfdi.load_pump("swash-10")
    assert build_arrays(sw).prm[L.SWASH] == 1.0
    assert build_arrays(pumpfdi.load_pump("eha-mbd7")).prm[L.SWASH] == 0.0
    tq_swash, prm, y = _torque(sw, 1.0)
    tq_bent, _, _ = _torque(sw, 0.0)
    # everything but the bearing friction is the same in both: the difference is the SKF
    # torque at the swash-plate loads minus that at the bent-axis loads of the same thrust
    n = sw.geometry.n_pistons
    p = y[L.P0 : L.P0 + n][None, :]
    loads = piston_thrust_loads(sw, [y[L.TH]], p, 2e5)
    nu = walther_kinematic_viscosity_m2_s(313.15, prm[L.WAL_A], prm[L.WAL_B])
    fa_s = 0.0
    fn_s = float(loads["bearing_near_radial_n"][0])
    ff_s = float(loads["bearing_far_radial_n"][0])
    phi = y[L.TH] + 2 * math.pi * np.arange(n) / n
    f = (p[0] - 2e5) * (prm[L.A_P] + math.pi * prm[L.R_P] * build_arrays(sw).clearance_m)
    b = sw.bearings
    fa_b, fn_b, ff_b = bent_axis_shaft_bearing_loads_n(
        f.sum(), (f * np.cos(phi)).sum(), (f * np.sin(phi)).sum(), BETA,
        sw.geometry.pitch_radius_m, b.bearing_span_m, b.load_offset_m,
    )  # fmt: skip
    expected = (_bearings(157.0, nu, fn_s, ff_s, fa_s, prm)
                - _bearings(157.0, nu, fn_b, ff_b, fa_b, prm))  # fmt: skip
    # same compiled laws on the same inputs: round-off only (1e-9 of the torque difference)
    assert tq_swash - tq_bent == pytest.approx(expected, rel=1e-6, abs=1e-12)
    assert abs(expected) > 1e-4  # the swash plate removes the 24.8 kN axial load: not zero


def test_swash_plate_jacobian_matches_finite_differences() -> None:
    # the torque-drive Jacobian of the swash-plate bearing loads (d f_radial / d p_i), every
    # column, by the same check as the eha-mbd7 one (tests/prototype/test_laws.py)
    jacobian_check(pumpfdi.load_pump("swash-10"), L.LOAD_ORIFICE, L.DRIVE_TORQUE, 50e5)


def _bearing_terms_vs_fd(
    pump_id: str,
    profile: tuple[float, float, float, float],
    theta: float,
    chambers: tuple[float, float, int],
    ports: tuple[float, float, float, float],
    toggle: int,
    h_theta: float,
) -> tuple[np.ndarray, dict[int, float], list[int]]:
    """The bearing terms of the torque-drive Jacobian row, isolated as the difference between
    parameter ``toggle`` at 1 and at 0 (every other term identical), and central differences
    of that difference of the residual, for the columns p_i, p_c and theta.

    ``profile`` is (speed, torque, temperature, orifice area), ``chambers`` (mean, spread,
    seed) of the chamber pressures, ``ports`` (p_a, p_b, p_c, p_acc)."""
    m = build_arrays(pumpfdi.load_pump(pump_id))
    n = m.n_pistons
    ns = L.n_states(n)
    pt = np.array([0.0])
    pv = np.zeros((1, len(L.PROFILE_COLUMNS)))
    pv[0, [L.C_SPEED, L.C_TORQUE, L.C_TEMP, L.C_ORIF]] = profile
    rng = np.random.default_rng(chambers[2])
    y = np.zeros(ns)
    i_pa, i_pb, i_pc, i_acc, *_ = L.offsets(n)
    y[L.TH], y[L.OM] = theta, profile[0]
    y[L.P0 : L.P0 + n] = chambers[0] + chambers[1] * rng.standard_normal(n)
    y[[i_pa, i_pb, i_pc, i_acc]] = ports

    def row(yy: np.ndarray, on: float, wj: bool) -> tuple[float, np.ndarray]:
        prm = m.prm.copy()
        prm[toggle] = on
        f, jac = np.zeros(ns), np.zeros((ns, ns))
        cm = m.compiled(pt, pv, L.LOAD_ORIFICE, L.DRIVE_TORQUE, prm=prm)
        evaluate(0.0, yy, cm, f, jac, np.zeros(L.N_OUT), wj)
        return float(f[L.OM]), jac[L.OM].copy()

    diff_jac = row(y, 1.0, True)[1] - row(y, 0.0, True)[1]
    cols = [*range(L.P0, L.P0 + n), i_pc, L.TH]
    fd = {}
    for j in cols:
        h = h_theta if j == L.TH else 1e2
        up, dn = y.copy(), y.copy()
        up[j] += h
        dn[j] -= h
        fd[j] = ((row(up, 1.0, False)[0] - row(up, 0.0, False)[0])
                 - (row(dn, 1.0, False)[0] - row(dn, 0.0, False)[0])) / (2 * h)  # fmt: skip
    return diff_jac, fd, cols


def test_swash_plate_bearing_torque_jacobian_terms_match_finite_differences() -> None:
    # The bearing terms are ~1e-3 of the torque row, below the whole-row check's resolution:
    # isolate them as the difference between the swash-plate and the bent-axis law (all other
    # terms are identical) and check d(torque row)/d(p_i, p_c, theta) of that difference.
    diff_jac, fd, cols = _bearing_terms_vs_fd(
        "swash-10", (157.0, 40.0, 313.15, 2.8e-6), 0.37, (150e5, 100e5, 3),
        (302e5, 2e5, 2.2e5, 2e5), L.SWASH, 1e-3,
    )  # fmt: skip
    # central differences of a smooth law: 1e-4 relative, or 1e-6 of the largest bearing
    # term of the pressure columns where the difference itself is ~0; the angle column is
    # 0 in both laws (a rotating vector's magnitude), its FD is round-off: the row
    # (~1e4 1/s2) x 1e-16 / 2e-3 rad ~ 1e-9, so 1e-8 absolute
    scale = np.max(np.abs(diff_jac[cols[:-2]]))
    for j in cols:
        tol = 1e-8 if j == L.TH else 1e-6 * scale
        assert diff_jac[j] == pytest.approx(fd[j], rel=1e-4, abs=tol), j
    assert scale > 0.0  # the terms exist


def test_run_piston_thrust_loads_of_a_swash_plate_run() -> None:
    from pumpfdi.errors import ConfigError
    from pumpfdi.prototype import run_piston_thrust_loads

    sw = pumpfdi.load_pump("swash-10")
    run = pumpfdi.simulate(sw, "constant", speed_rad_s=157.08, p_a_pa=30.2e6, p_b_pa=0.2e6,
                           duration_s=0.08, sample_rate_hz=10000.0, sensors="ideal")  # fmt: skip
    loads = run_piston_thrust_loads(run, sw)
    assert len(loads) == len(run.time_s)
    np.testing.assert_array_equal(loads["shaft_axial_n"], 0.0)  # the swash plate takes it
    np.testing.assert_allclose(
        loads["shaft_radial_n"], math.tan(BETA) * np.abs(loads["piston_thrust_n"]), rtol=1e-6
    )
    # piston-thrust scale: one piston at 30 MPa is 4967.6 N (hand value above); the plate
    # keeps a chamber at the delivery pressure from the 18 deg pre-compression to 11 deg past
    # the inner dead centre, 4.8 of the 10 pistons (plus the transitions): between 4 and 6
    share = loads["piston_thrust_n"].to_numpy()[400:].mean() / 4967.56
    assert 4.0 < share < 6.0, share
    with pytest.raises(ConfigError, match="p_chamber_10_pa missing"):
        run_piston_thrust_loads(run, pumpfdi.load_pump("swash-10").with_overrides(
            {"geometry.n_pistons": 11, "leakage.piston_clearance_m": [20e-6] * 11,
             "leakage.piston_eccentricity_ratio": [0.2] * 11}))  # fmt: skip


def test_bent_axis_bearing_torque_jacobian_terms_match_finite_differences() -> None:
    # the bent-axis bearing reactions (force and moment couple) in the torque-drive Jacobian:
    # isolated as the difference between the bearing multiplier 1 and 0
    diff_jac, fd, cols = _bearing_terms_vs_fd(
        "eha-mbd7", (628.0, 3.0, 313.15, 1.5e-6), 0.53, (120e5, 80e5, 4),
        (200e5, 50e5, 2.2e5, 50e5), L.BR_MULT, 1e-4,
    )  # fmt: skip
    scale = np.max(np.abs(diff_jac[cols[:-2]]))
    assert scale > 0.0  # the terms exist
    for j in cols:
        # the Jacobian's bearing slopes are central differences of the SKF kernels (step 1e-4
        # of the load): 1e-3 relative, or 1e-5 of the largest pressure term where ~0
        assert diff_jac[j] == pytest.approx(fd[j], rel=1e-3, abs=1e-5 * scale), j
    # the reactions turn with the shaft (the moment couple): the angle column is not small,
    # measured 2.8e6 x the largest pressure term (Pa/rad), i.e. ~28 bar per radian
    assert abs(diff_jac[L.TH]) > 1e5 * scale
