"""Mean-value model: its laws against the physics kernels, its Jacobians against finite
differences (column by column), invariants, and its fidelity against the prototype."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from pumpfdi.diagnosis import _mvm_kernel as K
from pumpfdi.diagnosis import _mvm_laws as lw
from pumpfdi.diagnosis import health as hp
from pumpfdi.diagnosis.estimate import EkfSettings
from pumpfdi.diagnosis.mvm import MeanValueModel, fluid_of, slot_geometry
from pumpfdi.diagnosis.windows import measurement_windows
from pumpfdi.params import ParameterSet
from pumpfdi.physics.components import (
    accumulator_capacitance_m3_pa,
    check_valve_opening,
)
from pumpfdi.physics.fluid import density_kg_m3, effective_bulk_modulus_pa
from pumpfdi.physics.orifices import kidney_slot_area_m2, orifice_flow_m3_s
from pumpfdi.run import Run

K0, KP, PATM = 1.6e9, 8.0, 101325.0


def _fd(fun, x, i, rel=1e-6, abs_=1e-9):  # central difference of a vector function
    h = max(abs(x[i]) * rel, abs_)
    xp = np.array(x, dtype=float)
    xm = np.array(x, dtype=float)
    xp[i] += h
    xm[i] -= h
    return (np.asarray(fun(xp)) - np.asarray(fun(xm))) / (2 * h)


# ---------------------------------------------------------------- laws vs kernels
@pytest.mark.parametrize("p", [1e5, 50e5, 150e5, 350e5])
def test_density_ratio_is_the_kernels_murnaghan_density(p: float) -> None:
    args = (313.15, 850.0, PATM, 313.15, 7e-4, K0, KP, 0.0)
    ref = density_kg_m3(p, *args) / density_kg_m3(PATM, *args)
    r, dr = lw.density_ratio(p, K0, KP, PATM)
    assert r == pytest.approx(ref, rel=1e-12)  # same law, rounding only
    fd = (
        lw.density_ratio(p + 10, K0, KP, PATM)[0] - lw.density_ratio(p - 10, K0, KP, PATM)[0]
    ) / 20
    assert dr == pytest.approx(fd, rel=1e-6)  # central difference, 10 Pa step


@pytest.mark.parametrize("p,x0", [(50e5, 0.002), (150e5, 0.02), (2e5, 0.01), (80e5, 0.0)])
def test_effective_modulus_matches_physics_and_its_derivatives(p: float, x0: float) -> None:
    ke, dkp, dkx = lw.effective_modulus(p, x0, K0, KP, PATM)
    ref = effective_bulk_modulus_pa(p, K0 + KP * p, x0, PATM, 1.0)
    assert ke == pytest.approx(float(ref), rel=1e-9)  # smooth floor identical to the kernel
    fp = _fd(lambda v: lw.effective_modulus(v[0], x0, K0, KP, PATM)[0], [p], 0, abs_=1.0)
    fx = _fd(lambda v: lw.effective_modulus(p, v[0], K0, KP, PATM)[0], [x0], 0, abs_=1e-6)
    assert dkp == pytest.approx(fp, rel=1e-5)
    assert dkx == pytest.approx(fx, rel=1e-5)


def test_compression_integral_against_quadrature() -> None:
    for p1, p2, x0 in ((50e5, 150e5, 0.02), (150e5, 50e5, 0.002), (49e5, 51e5, 0.0)):

        def integrand(p: float, x0: float = x0) -> float:
            r = lw.density_ratio(p, K0, KP, PATM)[0]
            return float(r / lw.effective_modulus(p, x0, K0, KP, PATM)[0])

        exact, _ = quad(integrand, p1, p2, epsabs=0, epsrel=1e-12)
        val, d1, d2, dx = lw.compression_integral(p1, p2, x0, K0, KP, PATM)
        assert val == pytest.approx(exact, rel=2e-5)  # 4-point Gauss-Legendre over 1/p^2
        f = lambda v: lw.compression_integral(v[0], v[1], v[2], K0, KP, PATM)[0]  # noqa: E731
        assert d1 == pytest.approx(_fd(f, [p1, p2, x0], 0, abs_=1.0), rel=1e-5)
        assert d2 == pytest.approx(_fd(f, [p1, p2, x0], 1, abs_=1.0), rel=1e-5)
        if x0 > 0:
            assert dx == pytest.approx(_fd(f, [p1, p2, x0], 2, abs_=1e-6), rel=1e-5)


def test_air_free_compression_integral_is_the_density_difference() -> None:
    # dr/dp = r / K_l for the Murnaghan law: int r/K_l dp = r(p2) - r(p1) exactly
    val, *_ = lw.compression_integral(50e5, 150e5, 0.0, K0, KP, PATM)
    diff = lw.density_ratio(150e5, K0, KP, PATM)[0] - lw.density_ratio(50e5, K0, KP, PATM)[0]
    assert val == pytest.approx(diff, rel=1e-9)  # quadrature error of a smooth integrand


@pytest.mark.parametrize("dp", [-5e5, 0.0, 2e4, 3e4, 5e4, 8e4, 2e5])
def test_valve_opening_matches_kernel(dp: float) -> None:
    crk, ful = 0.3e5, 1e5
    w = 0.25 * (ful - crk)
    xv, dxv = lw.valve_opening(dp, crk, ful, w)
    assert xv == pytest.approx(float(check_valve_opening(dp, crk, ful, w)), abs=1e-14)
    fd = (lw.valve_opening(dp + 1, crk, ful, w)[0] - lw.valve_opening(dp - 1, crk, ful, w)[0]) / 2
    assert dxv == pytest.approx(fd, abs=1e-8)  # piecewise quadratic: exact away from kinks


@pytest.mark.parametrize("dp", [-1e7, -10.0, 0.0, 500.0, 1e5, 1e7])
def test_orifice_matches_kernel(dp: float) -> None:
    q, dq, da = lw.orifice(1.5e-6, dp, 850.0, 0.7, 1e3)
    assert q == pytest.approx(float(orifice_flow_m3_s(1.5e-6, dp, 850.0, 0.7, 1e3)), rel=1e-12)
    step = max(abs(dp) * 1e-6, 1e-3)
    fd = (lw.orifice(1.5e-6, dp + step, 850.0, 0.7, 1e3)[0]
          - lw.orifice(1.5e-6, dp - step, 850.0, 0.7, 1e3)[0]) / (2 * step)  # fmt: skip
    assert dq == pytest.approx(fd, rel=1e-6)
    assert da == pytest.approx(q / 1.5e-6, rel=1e-12)  # linear in the area


@pytest.mark.parametrize("p", [45e5, 50e5, 60e5])
def test_accumulator_reference_law_is_the_kernels_ratio(p: float) -> None:
    p0, v0, n, pref = 40e5, 1e-4, 1.4, 50e5
    cref = float(accumulator_capacitance_m3_pa(pref, p0, v0, n, 0.02 * p0))
    c, dcp, dcc = lw.accumulator_capacitance_ref(p, cref, pref, n)
    # above the smoothed pre-charge corner (0.02 p0 wide) the kernel is a pure power law
    assert c == pytest.approx(float(accumulator_capacitance_m3_pa(p, p0, v0, n, 0.02 * p0)),
                              rel=1e-5)  # fmt: skip
    f = lambda v: lw.accumulator_capacitance_ref(v[0], cref, pref, n)[0]  # noqa: E731
    assert dcp == pytest.approx(_fd(f, [p], 0, abs_=1.0), rel=1e-6)
    assert dcc == pytest.approx(c / cref, rel=1e-12)


# ---------------------------------------------------------------- the assembled model
@pytest.fixture(scope="module")
def model(pump: ParameterSet) -> MeanValueModel:
    return MeanValueModel.for_pump(pump, reference_temp_k=313.15, reference_speed_rad_s=418.9)


@pytest.fixture(scope="module")
def theta(pump: ParameterSet) -> np.ndarray:
    eq = hp.equivalent_health(pump, hp.Conditions(313.15, 418.9, 50e5), load_orifice_area_m2=1.5e-6)
    th = hp.as_vector(eq)
    th[hp.PARAMETER_NAMES.index("check_a_leak_area_m2")] = 1e-8  # exercise the leak columns
    th[hp.PARAMETER_NAMES.index("check_b_leak_area_m2")] = 5e-9
    return th


STATES = {
    "pumping A high": ([148e5, 49.53e5, 50.05e5, 49.88e5], 418.9),
    "pumping B high, reverse": ([49.5e5, 148e5, 50.05e5, 49.88e5], -418.9),
    "check valve cracking": ([120e5, 49.72e5, 50.02e5, 50.0e5], 300.0),
    "standstill, lines above charge": ([55e5, 54e5, 50e5, 50e5], 0.0),
    "relief open": ([384e5, 49.5e5, 50.1e5, 49.9e5], 800.0),
}


#: Smallest finite-difference step of each state (about 1e-6 of its typical size).
_FLOOR = np.array([1.0, 1.0, 1.0, 1.0, 1e-20, 1e-18, 1e-18, 1e-15, 1e-14, 1e-14, 1e-8, 1e-10,
                   1e-8, 1.0, 1e-17, 1e-12])  # fmt: skip


def _scales(x: np.ndarray) -> np.ndarray:
    return np.maximum(np.abs(x) * 1e-6, _FLOOR)


@pytest.mark.parametrize("case", list(STATES))
def test_rhs_jacobian_column_by_column(model: MeanValueModel, theta: np.ndarray, case: str) -> None:
    p, w = STATES[case]
    x = np.concatenate([p, theta])
    u = model.inputs(w, 313.15)[0]
    f, jac = model.rhs(x, u)
    for j in range(K.NX):
        h = _scales(x)[j]
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        fd = (model.rhs(xp, u)[0] - model.rhs(xm, u)[0]) / (2 * h)
        tol = 1e-5 * np.max(np.abs(jac[:, j])) + 1e-9 * np.max(np.abs(f)) / max(abs(x[j]), 1.0)
        np.testing.assert_allclose(jac[:, j], fd, rtol=2e-5, atol=tol,
                                   err_msg=f"{case}: column {j}")  # fmt: skip


@pytest.mark.parametrize("case", list(STATES))
def test_measurement_jacobian_column_by_column(
    model: MeanValueModel, theta: np.ndarray, case: str
) -> None:
    p, w = STATES[case]
    x = np.concatenate([p, theta])
    u = model.inputs(w, 313.15)[0]
    h0, hj = model.measure(x, u)
    for j in range(K.NX):
        h = _scales(x)[j]
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        fd = (model.measure(xp, u)[0] - model.measure(xm, u)[0]) / (2 * h)
        for i in range(K.NZ):
            # rounding of h(x) over the step: ~1e-13 of |h| / step
            tol = 1e-12 * abs(h0[i]) / h + 1e-9 * np.max(np.abs(hj[i]) * _scales(x) / h)
            assert hj[i, j] == pytest.approx(fd[i], rel=2e-5, abs=tol), (case, i, j)


def test_transition_jacobian_against_finite_differences(
    model: MeanValueModel, theta: np.ndarray
) -> None:
    x = np.concatenate([[120e5, 49.8e5, 50.02e5, 49.95e5], theta])
    u0 = model.inputs(300.0, 313.15)[0]
    u1 = model.inputs(330.0, 313.15)[0]
    _, phi = model.propagate(x, u0, u1, 2e-3, 40)
    for j in range(K.NX):
        h = _scales(x)[j] * 10
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        fd = model.propagate(xp, u0, u1, 2e-3, 40)[0] - model.propagate(xm, u0, u1, 2e-3, 40)[0]
        fd /= 2 * h
        np.testing.assert_allclose(phi[:, j], fd, rtol=1e-4,
                                   atol=1e-6 * np.max(np.abs(phi[:, j])) + 1e-12,
                                   err_msg=f"column {j}")  # fmt: skip


def test_standstill_internal_flows_conserve_mass(model: MeanValueModel, theta: np.ndarray) -> None:
    # at zero speed every flow runs between nodes of the model: sum_i r_i C_i dp_i/dt = 0
    x = np.concatenate([[60e5, 52e5, 50.5e5, 49e5], theta])
    u = model.inputs(0.0, 313.15)[0]
    f, _ = model.rhs(x, u)
    c = model.constants
    kt = float(u[K.U_K0])
    x0 = float(theta[K.X_AIR - K.N_P])
    tot = 0.0
    flows = 0.0
    vols = (c[K.K_VLA], c[K.K_VLB])
    for i in range(4):
        r = lw.density_ratio(x[i], kt, KP, PATM)[0]
        ke = lw.effective_modulus(x[i], x0, kt, KP, PATM)[0]
        if i < 2:
            cap = vols[i] * (1 / ke + 1 / c[K.K_KW]) + c[K.K_VCHA + i] / ke
        elif i == 2:
            cap = c[K.K_VCASE] / ke
        else:
            cap = lw.accumulator_capacitance_ref(x[3], x[K.C_ACC], c[K.K_ACCP], c[K.K_ACCN])[0]
            cap += c[K.K_ACCVP] / ke
        tot += r * cap * f[i]
        flows += abs(r * cap * f[i])
    assert abs(tot) < 1e-12 * flows  # booked pairs cancel to rounding


def test_zero_speed_equal_pressures_is_at_rest(model: MeanValueModel, theta: np.ndarray) -> None:
    th = theta.copy()
    th[K.A_LA - K.N_P] = th[K.A_LB - K.N_P] = 0.0
    x = np.concatenate([[50e5] * 4, th])
    f, _ = model.rhs(x, model.inputs(0.0, 313.15)[0])
    np.testing.assert_allclose(f, 0.0, atol=1e-6)  # Pa/s: no flow anywhere


def test_leak_free_pump_delivers_displacement_times_speed(pump: ParameterSet) -> None:
    # STYLE.md 8 invariant: no leakage, no compression (equal port pressures held by ideal
    # sources, so no line is filling) -> q = D w plus the pistons' Couette drag
    m = MeanValueModel.for_pump(
        pump, load="ports", reference_temp_k=313.15, reference_speed_rad_s=400.0
    )
    th = np.zeros(len(hp.PARAMETER_NAMES))
    th[K.C_ACC - K.N_P] = 1.2e-11
    th[K.K_COU - K.N_P] = 1e-9
    th[K.A_LOAD - K.N_P] = 1.5e-6
    x = np.concatenate([[50e5] * 4, th])
    h, _ = m.measure(x, m.inputs(400.0, 313.15)[0])
    d = pump.geometry.displacement_m3_rad
    couette = 1e-9 * 400.0
    assert h[K.M_QA] == pytest.approx(d * 400.0 + couette, rel=1e-9)
    assert h[K.M_QB] == pytest.approx(d * 400.0 + couette, rel=1e-9)


def test_coulomb_load_is_the_pistons_pressure_above_the_case(pump: ParameterSet) -> None:
    # the load of the prototype's friction kernels is every chamber's pressure above the case
    # (piston forces: SKF bearing loads 003 eq. 1-2, gap pressure shear eq. 3); a chamber is at
    # its port's pressure while its slot is open (area-weighted when both are), at the mean in
    # a dead zone, as health.mechanical_loss_torque_n_m takes it
    g = pump.geometry
    s = slot_geometry(pump)
    n = g.n_pistons
    pa, pb, pc = 88.5e5, 76.6e5, 50e5  # a pre-flight reversal: both lines pressurised
    th = np.linspace(0.0, 2 * math.pi, 3600, endpoint=False)
    args = (g.port_width_rad, g.slot_full_area_m2, g.groove_angle_rad, g.groove_area_m2)
    total = np.zeros_like(th)
    for i in range(n):
        phi = th + 2 * math.pi * i / n
        aa = np.asarray(kidney_slot_area_m2(phi, g.slot_a_start_rad, g.slot_a_end_rad, *args))
        ab = np.asarray(kidney_slot_area_m2(phi, g.slot_b_start_rad, g.slot_b_end_rad, *args))
        tot = aa + ab
        p = np.where(tot > 0, (aa * pa + ab * pb) / np.where(tot > 0, tot, 1.0), 0.5 * (pa + pb))
        total += p - pc
    load, dla, dlb, dlc = lw.coulomb_load_pa(pa, pb, pc, s.load_weight_a, s.load_weight_b, 1e4)
    # 2/n x the revolution-mean sum; a 3600-point grid against slot_geometry's 7200 points
    # resolves the slot edges to 1e-4 of the load (measured 1.9e-5)
    assert load == pytest.approx(2.0 / n * float(np.mean(total)), rel=1e-4)
    assert s.load_weight_a + s.load_weight_b == pytest.approx(1.0, abs=1e-12)
    # Wilson's |p_A - p_B| only when the low port sits at the case pressure
    # (to the smoothing, eps^2 / 2 L^2 = 5e-7 here)
    assert lw.coulomb_load_pa(150e5, pc, pc, 0.5, 0.5, 1e4)[0] == pytest.approx(100e5, rel=1e-6)

    def load_at(v: np.ndarray) -> float:
        return lw.coulomb_load_pa(v[0], v[1], v[2], s.load_weight_a, s.load_weight_b, 1e4)[0]

    fd = [_fd(load_at, [pa, pb, pc], k, abs_=50.0) for k in range(3)]
    np.testing.assert_allclose([dla, dlb, dlc], fd, rtol=1e-8)  # linear away from s = 0


def test_friction_torque_follows_the_kernels_in_a_reversal(
    model: MeanValueModel, pump: ParameterSet, theta: np.ndarray
) -> None:
    # at a pre-flight reversal (108 rad/s, 88.5 / 76.6 bar over a 50 bar case) the prototype's
    # loss torque from its kernels is 48 mN m; a Coulomb term on |p_A - p_B| gave 15 mN m
    # (-68 %). Loaded by the pistons' pressure above the case it gives 37 mN m: the rest is the
    # speed law (SKF rolling torque ~ (nu n)^0.6 against Wilson's linear c_v w, fitted at
    # 3/4 and full speed), hence 25 %; at full speed the two agree within 2 % (measured 0.8 %)
    w, pa, pb = np.array([107.9, 418.9]), np.array([88.5e5, 156e5]), np.array([76.6e5, 50e5])
    pts = hp.OperatingPoints(w, pa, pb, np.full(2, 50e5), np.full(2, 313.15))
    kernel = hp.mechanical_loss_torque_n_m(pump, pts)
    for k, rel in ((0, 0.25), (1, 0.02)):
        x = np.concatenate([[pts.p_a_pa[k], pts.p_b_pa[k], 50e5, 50e5], theta])
        u = model.inputs(pts.speed_rad_s[k], 313.15)[0]
        x0 = x.copy()
        x0[K.C_V] = x0[K.C_F] = 0.0
        friction = model.measure(x, u)[0][K.M_TQ] - model.measure(x0, u)[0][K.M_TQ]
        assert friction == pytest.approx(kernel[k], rel=rel), k


def test_slot_geometry_of_the_eha_pump(pump: ParameterSet) -> None:
    s = slot_geometry(pump)
    g = pump.geometry
    swept = 2 * g.piston_area_m2 * g.stroke_amplitude_m
    # dead zones 1 degree wide at 357.5 and 177.5 deg (slot ends +- half port width, groove)
    assert s.odc_m3 == pytest.approx(g.dead_volume_m3 + swept, rel=1e-3)
    assert s.idc_m3 == pytest.approx(g.dead_volume_m3, rel=1e-2)
    # about half of the 7 chambers open to each port, at their mean volume
    mean_v = g.dead_volume_m3 + 0.5 * swept
    assert s.chamber_a_m3 == pytest.approx(3.5 * mean_v, rel=0.03)


def test_fluid_constants_are_the_prototypes(pump: ParameterSet) -> None:
    fl = fluid_of(pump)
    # MIL-PRF-83282 at 40 degC: about 14 cSt x 845 kg/m3 (physics.fluid registry, +-5 %)
    assert 0.010 < float(fl.viscosity_pa_s(313.15)) < 0.013


@pytest.mark.slow
def test_open_loop_fidelity_against_the_prototype(
    preflight_run: Run, pump: ParameterSet, theta: np.ndarray
) -> None:
    """The MVM with the nominal equivalents follows the converged prototype's window means
    (open loop) within the model-error levels the filter assumes (EkfSettings.model_error)."""
    tr = preflight_run.truth
    assert tr is not None
    truth = Run(tr, preflight_run.meta)
    m = MeanValueModel.for_pump(pump, reference_temp_k=313.15, reference_speed_rad_s=418.879)
    w = tr["shaft_speed_rad_s"].to_numpy()
    th = theta.copy()
    th[K.A_LA - K.N_P] = th[K.A_LB - K.N_P] = 0.0
    x0 = np.concatenate([[50e5] * 4, th])
    _, zs = m.simulate(x0, tr["time_s"].to_numpy(), w, tr["temp_fluid_k"].to_numpy())
    model_run = Run(
        tr[["time_s", "shaft_speed_rad_s"]].assign(
            **{n: zs[:, i] for i, n in enumerate(K.MEASUREMENTS)}
        ),
        {},
    )
    win_p = measurement_windows(truth, (*K.MEASUREMENTS, "shaft_speed_rad_s"), 7, 4e-3)
    win_m = measurement_windows(model_run, K.MEASUREMENTS, 7, 4e-3)
    err = win_m.mean - win_p.mean[:, : K.NZ]
    rms = np.sqrt(np.mean(err**2, axis=0))
    # torque: the filter reads it at its pressure states, which follow the pressure sensors,
    # so its model error is the torque at the prototype's own window-mean pressures
    c_pa, c_pb = win_p.column("p_a_pa"), win_p.column("p_b_pa")
    tq = []
    for k in range(win_p.t_s.size):
        x = x0.copy()
        x[: K.N_P] = [c_pa[k], c_pb[k], win_p.column("p_case_pa")[k], win_p.column("p_acc_pa")[k]]
        u = m.inputs(win_p.column("shaft_speed_rad_s")[k], 313.15)[0]
        tq.append(m.measure(x, u)[0][K.M_TQ])
    rms[K.M_TQ] = np.sqrt(np.mean((np.asarray(tq) - win_p.column("torque_shaft_nm")) ** 2))
    limit = 1.5 * np.asarray(EkfSettings().model_error)  # the floors were set from this rms
    for name, e, lim in zip(K.MEASUREMENTS, rms, limit, strict=True):
        assert e < lim, (name, e, lim)
    assert math.isfinite(float(rms.sum()))


@pytest.mark.parametrize("wear", ["piston_bore_wear_all=0.8", "distribution_plate_wear=0.8"])
def test_drain_speed_dependence_follows_the_worn_pumps_gaps(pump: ParameterSet, wear: str) -> None:
    # the prototype's drain conductance at speed w (prototype.leakage_conductances of the worn
    # pump itself) against the model's: G_ref x the lands' factor + the gaps' part at the
    # reference, Gg_nom (C / C_nom)^3, x their excess factor; G_ref and C the worn pump's
    # equivalents at the reference speed (what the EKF estimates). Within 1 % from standstill
    # to 1.3x the reference, where the nominal pump's whole-drain factor (the model before
    # 2026-12-18) is off by more than 5 % for worn pistons
    from pumpfdi.diagnosis.mvm import piston_couette_m3_rad
    from pumpfdi.faults import apply_faults, parse_fault_args
    from pumpfdi.prototype import leakage_conductances

    t_k, w_ref = 313.15, 628.3  # 6000 rpm, the pre-flight steps
    model = MeanValueModel.for_pump(pump, reference_temp_k=t_k, reference_speed_rad_s=w_ref)
    worn = apply_faults(pump, parse_fault_args([wear]))
    g_ref = leakage_conductances(worn, t_k, w_ref, angle_points=720).port_drain_m3_s_pa("a")
    g_nom_ref = leakage_conductances(pump, t_k, w_ref, angle_points=720).port_drain_m3_s_pa("a")
    cr = piston_couette_m3_rad(worn) / model.constants[K.K_COU0]
    worst_old = 0.0
    for w in (0.0, 200.0, 419.0, 800.0):
        truth = leakage_conductances(worn, t_k, w, angle_points=720).port_drain_m3_s_pa("a")
        u = model.inputs(w, t_k)[0]
        got = g_ref * u[K.U_SA] + model.constants[K.K_GGA] * cr**3 * u[K.U_DA]
        assert got == pytest.approx(truth, rel=0.01), f"{wear} at {w} rad/s"
        nominal = leakage_conductances(pump, t_k, w, angle_points=720).port_drain_m3_s_pa("a")
        worst_old = max(worst_old, abs(g_ref * nominal / g_nom_ref / truth - 1.0))
    if wear.startswith("piston"):
        assert worst_old > 0.05  # the whole-drain factor of the nominal pump missed it
