"""Compiled right-hand side, analytic Jacobian and measurement model of the mean-value model.

Slot layout (state, input and constant vectors) and the numba kernels behind
:mod:`pumpfdi.diagnosis.mvm`; read that module for the equations and their sources. All
kernels are ``numba.njit(cache=True)`` and work on plain float64 arrays.

State ``x`` (physical SI units): the four node pressures, then the augmented parameters
(:data:`pumpfdi.diagnosis.health.PARAMETER_NAMES` order). Input ``u``: shaft speed and the
fluid properties at the measured temperature. Constants ``c``: the known design of the pump
and circuit (:func:`pumpfdi.diagnosis.mvm.model_constants`).
"""

from __future__ import annotations

import math
from typing import Final

import numpy as np
from numba import njit

from pumpfdi.diagnosis import _mvm_laws as lw

# ---------------------------------------------------------------- state slots
PA: Final = 0
PB: Final = 1
PC: Final = 2
PS: Final = 3
N_P: Final = 4
G_AB: Final = 4
G_AD: Final = 5
G_BD: Final = 6
A_LA: Final = 7
A_LB: Final = 8
X_AIR: Final = 9
C_V: Final = 10
C_F: Final = 11
B_PA: Final = 12
P0_ACC: Final = 13
A_LOAD: Final = 14
NX: Final = 15

# ---------------------------------------------------------------- input slots
U_OM: Final = 0  # shaft speed [rad/s]
U_MUR: Final = 1  # viscosity over the viscosity at the reference temperature [-]
U_RHO: Final = 2  # liquid density at atmospheric pressure [kg/m3]
U_K0: Final = 3  # liquid bulk modulus at atmospheric pressure, this temperature [Pa]
U_SA: Final = 4  # drain conductance of port A at this speed over its value at the reference [-]
U_SB: Final = 5  # same for port B [-]
NU: Final = 6

# ---------------------------------------------------------------- constant slots
CONSTANT_NAMES: Final[tuple[str, ...]] = (
    "displacement_m3_rad",
    "n_pistons",
    "line_a_volume_m3",
    "line_b_volume_m3",
    "chamber_a_volume_m3",
    "chamber_b_volume_m3",
    "odc_volume_m3",
    "idc_volume_m3",
    "case_volume_m3",
    "case_acc_conductance_m3_s_pa",
    "acc_gas_volume_m3",
    "acc_polytropic_index",
    "acc_port_volume_m3",
    "cv_crack_dp_pa",
    "cv_full_dp_pa",
    "cv_area_m2",
    "rv_setting_pa",
    "rv_full_pa",
    "rv_area_m2",
    "discharge_coefficient",
    "orifice_laminar_dp_pa",
    "wall_bulk_modulus_pa",
    "bulk_modulus_slope",
    "air_ref_pressure_pa",
    "couette_m3_rad",
    "torque_displacement_m3_rad",
    "hydrodynamic_m5",
    "speed_smoothing_rad_s",
    "dp_smoothing_pa",
    "load_code",
)
K_D: Final = 0
K_NP: Final = 1
K_VLA: Final = 2
K_VLB: Final = 3
K_VCHA: Final = 4
K_VCHB: Final = 5
K_VODC: Final = 6
K_VIDC: Final = 7
K_VCASE: Final = 8
K_GCA: Final = 9
K_ACCV0: Final = 10
K_ACCN: Final = 11
K_ACCVP: Final = 12
K_CVCR: Final = 13
K_CVFU: Final = 14
K_CVAR: Final = 15
K_RVSET: Final = 16
K_RVFU: Final = 17
K_RVAR: Final = 18
K_CD: Final = 19
K_DPL: Final = 20
K_KW: Final = 21
K_KP: Final = 22
K_PATM: Final = 23
K_KCOU: Final = 24
K_DT: Final = 25
K_KH: Final = 26
K_OMS: Final = 27
K_DPS: Final = 28
K_LOAD: Final = 29
NC: Final = len(CONSTANT_NAMES)

LOAD_ORIFICE: Final = 0
LOAD_PORTS: Final = 1

#: Measured channels of the model, in the order of ``h``.
MEASUREMENTS: Final[tuple[str, ...]] = (
    "p_a_pa",
    "p_b_pa",
    "p_case_pa",
    "p_acc_pa",
    "q_a_m3_s",
    "q_b_m3_s",
    "q_drain_m3_s",
    "torque_shaft_nm",
)
NZ: Final = len(MEASUREMENTS)
#: Rows of the work array of :func:`evaluate`.
N_WORK: Final = 9
M_QA: Final = 4
M_QB: Final = 5
M_QD: Final = 6
M_TQ: Final = 7


@njit(cache=True, inline="always")
def _book(
    nn: np.ndarray,
    dn: np.ndarray,
    iu: int,
    idn: int,
    q: float,
    g: np.ndarray,
    ru: float,
    dru: float,
    rd: float,
    drd: float,
) -> None:
    """Book volume flow ``q`` (gradient ``g``) from node ``iu`` to ``idn`` as mass over the
    reference density with the mean density ratio of its nodes (the prototype's booking)."""
    f = 0.5 * (ru + rd)
    nn[iu] -= q * f
    nn[idn] += q * f
    for j in range(NX):
        gb = g[j] * f
        dn[iu, j] -= gb
        dn[idn, j] += gb
    dn[iu, iu] -= 0.5 * q * dru
    dn[idn, iu] += 0.5 * q * dru
    dn[iu, idn] -= 0.5 * q * drd
    dn[idn, idn] += 0.5 * q * drd


@njit(cache=True, inline="always")
def _check_valve(
    nn: np.ndarray,
    dn: np.ndarray,
    g: np.ndarray,
    x: np.ndarray,
    line: int,
    leak: int,
    rl: float,
    drl: float,
    r_s: float,
    dr_s: float,
    c: np.ndarray,
    rho: float,
) -> None:
    """Re-feeding check valve accumulator -> ``line`` with its leak area state ``leak``:
    ``physics.components`` opening and area law, orifice law (``002`` eq. 17)."""
    crk = c[K_CVCR]
    ful = c[K_CVFU]
    full = c[K_CVAR]
    dp = x[PS] - x[line]
    xv, dxv = lw.valve_opening(dp, crk, ful, 0.25 * (ful - crk))
    area = x[leak] + (full - x[leak]) * xv
    q, dq, dqa = lw.orifice(area, dp, rho, c[K_CD], c[K_DPL])
    tot = dq + dqa * (full - x[leak]) * dxv
    g[:] = 0.0
    g[PS] = tot
    g[line] = -tot
    g[leak] = dqa * (1.0 - xv)
    _book(nn, dn, PS, line, q, g, r_s, dr_s, rl, drl)


@njit(cache=True, inline="always")
def _relief_valve(
    nn: np.ndarray,
    dn: np.ndarray,
    g: np.ndarray,
    x: np.ndarray,
    line: int,
    rl: float,
    drl: float,
    r_s: float,
    dr_s: float,
    c: np.ndarray,
    rho: float,
) -> None:
    """Relief valve ``line`` -> accumulator on an absolute setting (``physics.components``)."""
    rset = c[K_RVSET]
    rful = rset + c[K_RVFU]
    pl = x[line]
    xv, dxv = lw.valve_opening(pl, rset, rful, 0.25 * (rful - rset))
    q, dq, dqa = lw.orifice(c[K_RVAR] * xv, pl - x[PS], rho, c[K_CD], c[K_DPL])
    g[:] = 0.0
    g[line] = dq + dqa * c[K_RVAR] * dxv
    g[PS] = -dq
    _book(nn, dn, line, PS, q, g, rl, drl, r_s, dr_s)


@njit(cache=True)
def evaluate(
    x: np.ndarray,
    u: np.ndarray,
    c: np.ndarray,
    f: np.ndarray,
    jac: np.ndarray,
    h: np.ndarray,
    hj: np.ndarray,
    want_h: bool,
    wk: np.ndarray,
) -> None:
    """``f = dp/dt`` of the four nodes with ``jac = df/dx`` (4 x NX); with ``want_h`` also
    the measurements ``h`` (NZ) and ``hj = dh/dx`` (NZ x NX). ``wk`` is a work array of
    shape ``(N_WORK, NX)`` (no allocation on the hot path)."""
    wk[:, :] = 0.0
    dn = wk[0:N_P]
    g = wk[4]
    dppa = wk[5]
    dppb = wk[6]
    nn = wk[7, 0:4]
    cap = wk[7, 4:8]
    dcap_p = wk[7, 8:12]  # d cap / d own pressure
    dcap_x = wk[8, 0:4]  # d cap / d air fraction
    pa = x[PA]
    pb = x[PB]
    pc = x[PC]
    ps = x[PS]
    om = u[U_OM]
    mur = u[U_MUR]
    rho = u[U_RHO]
    k0t = u[U_K0]
    kp = c[K_KP]
    patm = c[K_PATM]
    cd = c[K_CD]
    dpl = c[K_DPL]
    x0 = x[X_AIR]
    ports = c[K_LOAD] == LOAD_PORTS
    r_a, dr_a = lw.density_ratio(pa, k0t, kp, patm)
    r_b, dr_b = lw.density_ratio(pb, k0t, kp, patm)
    r_c, dr_c = lw.density_ratio(pc, k0t, kp, patm)
    r_s, dr_s = lw.density_ratio(ps, k0t, kp, patm)

    # ------------------------------------------------ pump: displacement, Couette, compression
    # booked flows out of the pump into A (ppa) and from B into the pump (ppb), with gradients
    ppa = r_a * c[K_D] * om
    ppb = r_b * c[K_D] * om
    dppa[PA] = dr_a * c[K_D] * om
    dppb[PB] = dr_b * c[K_D] * om
    nu_p = c[K_NP] * max(om, 0.0) / (2.0 * math.pi)
    nu_m = c[K_NP] * max(-om, 0.0) / (2.0 * math.pi)
    k_a = nu_p * c[K_VODC] + nu_m * c[K_VIDC]
    k_b = nu_p * c[K_VIDC] + nu_m * c[K_VODC]
    i_ba, d1, d2, dx = lw.compression_integral(pb, pa, x0, k0t, kp, patm)
    ppa -= k_a * i_ba
    dppa[PB] -= k_a * d1
    dppa[PA] -= k_a * d2
    dppa[X_AIR] -= k_a * dx
    # I(pa, pb) = -I(pb, pa)
    ppb -= k_b * i_ba
    dppb[PB] -= k_b * d1
    dppb[PA] -= k_b * d2
    dppb[X_AIR] -= k_b * dx
    nn[PA] += ppa
    nn[PB] -= ppb
    for j in range(NX):
        dn[PA, j] += dppa[j]
        dn[PB, j] -= dppb[j]
    # Couette drag of the pistons: case -> A and B -> case (003 eq. 3, first row, v term)
    qc = c[K_KCOU] * om
    g[:] = 0.0
    _book(nn, dn, PC, PA, qc, g, r_c, dr_c, r_a, dr_a)
    fca = 0.5 * (r_c + r_a)
    ppa += qc * fca
    dppa[PC] += 0.5 * qc * dr_c
    dppa[PA] += 0.5 * qc * dr_a
    _book(nn, dn, PB, PC, qc, g, r_b, dr_b, r_c, dr_c)
    fbc = 0.5 * (r_b + r_c)
    ppb += qc * fbc
    dppb[PB] += 0.5 * qc * dr_b
    dppb[PC] += 0.5 * qc * dr_c

    # ------------------------------------------------ leakage (health parameters)
    ga = x[G_AD] * u[U_SA] / mur
    q = ga * (pa - pc)
    g[:] = 0.0
    g[PA] = ga
    g[PC] = -ga
    g[G_AD] = u[U_SA] / mur * (pa - pc)
    _book(nn, dn, PA, PC, q, g, r_a, dr_a, r_c, dr_c)
    fac = 0.5 * (r_a + r_c)
    ppa -= q * fac
    for j in range(NX):
        dppa[j] -= g[j] * fac
    dppa[PA] -= 0.5 * q * dr_a
    dppa[PC] -= 0.5 * q * dr_c
    gb_ = x[G_BD] * u[U_SB] / mur
    q = gb_ * (pb - pc)
    g[:] = 0.0
    g[PB] = gb_
    g[PC] = -gb_
    g[G_BD] = u[U_SB] / mur * (pb - pc)
    _book(nn, dn, PB, PC, q, g, r_b, dr_b, r_c, dr_c)
    for j in range(NX):
        dppb[j] += g[j] * fbc
    ppb += q * fbc
    dppb[PB] += 0.5 * q * dr_b
    dppb[PC] += 0.5 * q * dr_c
    gx = x[G_AB] / mur
    q = gx * (pa - pb)
    g[:] = 0.0
    g[PA] = gx
    g[PB] = -gx
    g[G_AB] = (pa - pb) / mur
    _book(nn, dn, PA, PB, q, g, r_a, dr_a, r_b, dr_b)
    fab = 0.5 * (r_a + r_b)
    ppa -= q * fab
    ppb -= q * fab
    for j in range(NX):
        dppa[j] -= g[j] * fab
        dppb[j] -= g[j] * fab
    dppa[PA] -= 0.5 * q * dr_a
    dppa[PB] -= 0.5 * q * dr_b
    dppb[PA] -= 0.5 * q * dr_a
    dppb[PB] -= 0.5 * q * dr_b

    # ------------------------------------------------ circuit
    qca = c[K_GCA] * (pc - ps)
    g[:] = 0.0
    g[PC] = c[K_GCA]
    g[PS] = -c[K_GCA]
    _book(nn, dn, PC, PS, qca, g, r_c, dr_c, r_s, dr_s)
    if not ports:
        # load orifice A -> B (002 eq. 17)
        q, dq, dqa = lw.orifice(x[A_LOAD], pa - pb, rho, cd, dpl)
        g[:] = 0.0
        g[PA] = dq
        g[PB] = -dq
        g[A_LOAD] = dqa
        _book(nn, dn, PA, PB, q, g, r_a, dr_a, r_b, dr_b)
        # re-feeding check valves accumulator -> line (physics.components, orifice law)
        _check_valve(nn, dn, g, x, PA, A_LA, r_a, dr_a, r_s, dr_s, c, rho)
        _check_valve(nn, dn, g, x, PB, A_LB, r_b, dr_b, r_s, dr_s, c, rho)
        # relief valves line -> accumulator on an absolute setting
        _relief_valve(nn, dn, g, x, PA, r_a, dr_a, r_s, dr_s, c, rho)
        _relief_valve(nn, dn, g, x, PB, r_b, dr_b, r_s, dr_s, c, rho)

    # ------------------------------------------------ capacitances -> dp/dt
    kw = c[K_KW]
    ke_a, dke_a, dkx_a = lw.effective_modulus(pa, x0, k0t, kp, patm)
    ke_b, dke_b, dkx_b = lw.effective_modulus(pb, x0, k0t, kp, patm)
    ke_c, dke_c, dkx_c = lw.effective_modulus(pc, x0, k0t, kp, patm)
    ke_s, dke_s, dkx_s = lw.effective_modulus(ps, x0, k0t, kp, patm)
    vla = c[K_VLA]
    vlb = c[K_VLB]
    vca = c[K_VCHA]
    vcb = c[K_VCHB]
    cap[PA] = vla * (1.0 / ke_a + 1.0 / kw) + vca / ke_a
    dcap_p[PA] = -(vla + vca) * dke_a / (ke_a * ke_a)
    dcap_x[PA] = -(vla + vca) * dkx_a / (ke_a * ke_a)
    cap[PB] = vlb * (1.0 / ke_b + 1.0 / kw) + vcb / ke_b
    dcap_p[PB] = -(vlb + vcb) * dke_b / (ke_b * ke_b)
    dcap_x[PB] = -(vlb + vcb) * dkx_b / (ke_b * ke_b)
    cap[PC] = c[K_VCASE] / ke_c
    dcap_p[PC] = -c[K_VCASE] * dke_c / (ke_c * ke_c)
    dcap_x[PC] = -c[K_VCASE] * dkx_c / (ke_c * ke_c)
    ca, dca_p, dca_p0 = lw.accumulator_capacitance(ps, x[P0_ACC], c[K_ACCV0], c[K_ACCN])
    vp = c[K_ACCVP]
    cap[PS] = ca + vp / ke_s
    dcap_p[PS] = dca_p - vp * dke_s / (ke_s * ke_s)
    dcap_x[PS] = -vp * dkx_s / (ke_s * ke_s)
    rr = (r_a, r_b, r_c, r_s)
    drr = (dr_a, dr_b, dr_c, dr_s)
    for i in range(N_P):
        if ports and i != PC:
            f[i] = 0.0
            jac[i, :] = 0.0
            continue
        den = rr[i] * cap[i]
        f[i] = nn[i] / den
        for j in range(NX):
            jac[i, j] = dn[i, j] / den
        jac[i, i] -= f[i] * (drr[i] * cap[i] + rr[i] * dcap_p[i]) / den
        jac[i, X_AIR] -= f[i] * rr[i] * dcap_x[i] / den
        if i == PS:
            jac[i, P0_ACC] -= f[i] * rr[i] * dca_p0 / den
    if not want_h:
        return

    # ------------------------------------------------ measurements
    for i in range(NZ):
        h[i] = 0.0
        hj[i, :] = 0.0
    h[PA] = pa + x[B_PA]
    hj[PA, PA] = 1.0
    hj[PA, B_PA] = 1.0
    h[PB] = pb
    hj[PB, PB] = 1.0
    h[PC] = pc
    hj[PC, PC] = 1.0
    h[PS] = ps
    hj[PS, PS] = 1.0
    # pump port flows: the chambers open to a port store fluid when its pressure moves
    sa = vca / ke_a
    dsa = -vca * dke_a / (ke_a * ke_a)
    dsax = -vca * dkx_a / (ke_a * ke_a)
    h[M_QA] = ppa / r_a - sa * f[PA]
    for j in range(NX):
        hj[M_QA, j] = dppa[j] / r_a - sa * jac[PA, j]
    hj[M_QA, PA] += -ppa * dr_a / (r_a * r_a) - dsa * f[PA]
    hj[M_QA, X_AIR] -= dsax * f[PA]
    sb = vcb / ke_b
    dsb = -vcb * dke_b / (ke_b * ke_b)
    dsbx = -vcb * dkx_b / (ke_b * ke_b)
    h[M_QB] = ppb / r_b + sb * f[PB]
    for j in range(NX):
        hj[M_QB, j] = dppb[j] / r_b + sb * jac[PB, j]
    hj[M_QB, PB] += -ppb * dr_b / (r_b * r_b) + dsb * f[PB]
    hj[M_QB, X_AIR] += dsbx * f[PB]
    # case drain flow, as the prototype reports it (case -> accumulator, case density)
    fcs = 0.5 * (r_c + r_s)
    h[M_QD] = qca * fcs / r_c
    hj[M_QD, PC] = (c[K_GCA] * fcs + qca * 0.5 * dr_c) / r_c - qca * fcs * dr_c / (r_c * r_c)
    hj[M_QD, PS] = (-c[K_GCA] * fcs + qca * 0.5 * dr_s) / r_c
    # shaft torque: displacement torque, hydrodynamic loss, Wilson viscous + Coulomb friction
    dp = pa - pb
    eps = c[K_DPS]
    adp = math.sqrt(dp * dp + eps * eps)
    oms = c[K_OMS]
    sg = om / math.sqrt(om * om + oms * oms)
    d = c[K_D]
    h[M_TQ] = (
        c[K_DT] * dp + c[K_KH] * rho * om * abs(om) + x[C_V] * mur * om + x[C_F] * d * adp * sg
    )
    hj[M_TQ, PA] = c[K_DT] + x[C_F] * d * dp / adp * sg
    hj[M_TQ, PB] = -hj[M_TQ, PA]
    hj[M_TQ, C_V] = mur * om
    hj[M_TQ, C_F] = d * adp * sg


@njit(cache=True, inline="always")
def _solve4(a: np.ndarray, b: np.ndarray) -> bool:
    """Solve ``a y = b`` in place (``b`` <- ``y``, ``b`` may be 4 x k); ``a`` destroyed.
    Gaussian elimination with partial pivoting; ``False`` if singular."""
    n = 4
    k = b.shape[1]
    for col in range(n):
        piv = col
        big = abs(a[col, col])
        for r in range(col + 1, n):
            if abs(a[r, col]) > big:
                big = abs(a[r, col])
                piv = r
        if big == 0.0 or not math.isfinite(big):
            return False
        if piv != col:
            for j in range(n):
                a[col, j], a[piv, j] = a[piv, j], a[col, j]
            for j in range(k):
                b[col, j], b[piv, j] = b[piv, j], b[col, j]
        inv = 1.0 / a[col, col]
        for r in range(col + 1, n):
            m = a[r, col] * inv
            if m != 0.0:
                for j in range(col, n):
                    a[r, j] -= m * a[col, j]
                for j in range(k):
                    b[r, j] -= m * b[col, j]
    for col in range(n - 1, -1, -1):
        inv = 1.0 / a[col, col]
        for j in range(k):
            s = b[col, j]
            for r in range(col + 1, n):
                s -= a[col, r] * b[r, j]
            b[col, j] = s * inv
    return True


@njit(cache=True)
def propagate(
    x: np.ndarray,
    u0: np.ndarray,
    u1: np.ndarray,
    c: np.ndarray,
    dt: float,
    nsub: int,
    frozen: np.ndarray,
    x_out: np.ndarray,
    phi: np.ndarray,
) -> int:
    """Integrate the nodes over ``dt`` in ``nsub`` backward-Euler steps (Newton), inputs
    linear from ``u0`` to ``u1``; ``x_out`` the state at the end and ``phi = d x_out / d x``
    (NX x NX, the Jacobian of the discrete map at the converged Newton point). Nodes with
    ``frozen[i]`` keep their value (ideal sources of the ``ports`` load). Returns the number
    of steps whose Newton iteration did not converge (0 on success; -1 on a singular
    matrix)."""
    hstep = dt / nsub
    f = np.empty(N_P)
    jac = np.empty((N_P, NX))
    hh = np.empty(NZ)
    hj = np.empty((NZ, NX))
    wk = np.empty((N_WORK, NX))
    u = np.empty(NU)
    m = np.empty((N_P, N_P))
    rhs = np.empty((N_P, 1))
    b = np.empty((N_P, NX))
    xk = x.copy()
    y = x.copy()
    for i in range(NX):
        for j in range(NX):
            phi[i, j] = 1.0 if i == j else 0.0
    fails = 0
    for k in range(nsub):
        s = (k + 1.0) / nsub
        for j in range(NU):
            u[j] = u0[j] + s * (u1[j] - u0[j])
        # Newton on y - xk - h f(y) = 0 from y = xk (the first iteration is the linearly
        # implicit Euler step)
        for i in range(N_P):
            y[i] = xk[i]
        converged = False
        for _ in range(8):
            evaluate(y, u, c, f, jac, hh, hj, False, wk)
            for i in range(N_P):
                for j in range(N_P):
                    m[i, j] = (1.0 if i == j else 0.0) - hstep * jac[i, j]
                rhs[i, 0] = -(y[i] - xk[i] - hstep * f[i])
                if frozen[i]:
                    for j in range(N_P):
                        m[i, j] = 1.0 if i == j else 0.0
                    rhs[i, 0] = 0.0
            if not _solve4(m, rhs):
                return -1
            big = 0.0
            for i in range(N_P):
                y[i] += rhs[i, 0]
                big = max(big, abs(rhs[i, 0]))
            if big < 1e-2:  # Pa: far below any sensor resolution
                converged = True
                break
        if not converged:
            fails += 1
        # sensitivities with the last Newton matrix: (I - h J_pp) dy = dxk + h J_p,par dpar
        for i in range(N_P):
            for j in range(N_P):
                m[i, j] = (1.0 if i == j else 0.0) - hstep * jac[i, j]
            if frozen[i]:
                for j in range(N_P):
                    m[i, j] = 1.0 if i == j else 0.0
                for j in range(NX):
                    b[i, j] = phi[i, j]
                continue
            for j in range(NX):
                acc = phi[i, j]
                for q in range(N_P, NX):
                    acc += hstep * jac[i, q] * phi[q, j]
                b[i, j] = acc
        if not _solve4(m, b):
            return -1
        for i in range(N_P):
            for j in range(NX):
                phi[i, j] = b[i, j]
            xk[i] = y[i]
    for i in range(NX):
        x_out[i] = xk[i]
    return fails
