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
from pumpfdi.physics.orifices import kidney_slot_area_m2

# ---------------------------------------------------------------- state slots
PA: Final = 0
PB: Final = 1
PC: Final = 2
PS: Final = 3
N_P: Final = 4
G_AB: Final = 4
G_AD: Final = 5
G_BD: Final = 6
K_COU: Final = 7
A_LA: Final = 8
A_LB: Final = 9
X_AIR: Final = 10
C_V: Final = 11
C_F: Final = 12
B_PA: Final = 13
C_ACC: Final = 14
A_LOAD: Final = 15
NX: Final = 16

# ---------------------------------------------------------------- input slots
U_OM: Final = 0  # shaft speed [rad/s]
U_MUR: Final = 1  # viscosity over the viscosity at the reference temperature [-]
U_RHO: Final = 2  # liquid density at atmospheric pressure [kg/m3]
U_K0: Final = 3  # liquid bulk modulus at atmospheric pressure, this temperature [Pa]
U_SA: Final = 4  # port A's land conductance at this speed over its value at the reference [-]
U_SB: Final = 5  # same for port B [-]
U_DA: Final = 6  # port A's piston-gap speed factor minus its land factor (U_SA) [-]
U_DB: Final = 7  # same for port B [-]
NU: Final = 8

# ---------------------------------------------------------------- constant slots
CONSTANT_NAMES: Final[tuple[str, ...]] = (
    "displacement_m3_rad",
    "n_pistons",
    "line_a_volume_m3",
    "line_b_volume_m3",
    "chamber_a_volume_m3",
    "chamber_b_volume_m3",
    "compression_a_fwd_m3",
    "compression_b_fwd_m3",
    "compression_a_rev_m3",
    "compression_b_rev_m3",
    "case_volume_m3",
    "case_acc_conductance_m3_s_pa",
    "acc_ref_pressure_pa",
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
    "torque_displacement_m3_rad",
    "speed_smoothing_rad_s",
    "dp_smoothing_pa",
    "load_code",
    "torque_map_speed_rad_s",
    "torque_map_dp_pa",
    *(f"torque_map_{d}_{j}_{k}_n_m" for d in ("fwd", "rev") for j in range(6) for k in range(2)),
    "load_weight_a",
    "load_weight_b",
    "gap_a_ref_m3_s_pa",
    "gap_b_ref_m3_s_pa",
    "couette_ref_m3_rad",
)
K_D: Final = 0
K_NP: Final = 1
K_VLA: Final = 2
K_VLB: Final = 3
K_VCHA: Final = 4
K_VCHB: Final = 5
K_VAF: Final = 6
K_VBF: Final = 7
K_VAR: Final = 8
K_VBR: Final = 9
K_VCASE: Final = 10
K_GCA: Final = 11
K_ACCP: Final = 12
K_ACCN: Final = 13
K_ACCVP: Final = 14
K_CVCR: Final = 15
K_CVFU: Final = 16
K_CVAR: Final = 17
K_RVSET: Final = 18
K_RVFU: Final = 19
K_RVAR: Final = 20
K_CD: Final = 21
K_DPL: Final = 22
K_KW: Final = 23
K_KP: Final = 24
K_PATM: Final = 25
K_DT: Final = 26
K_OMS: Final = 27
K_DPS: Final = 28
K_LOAD: Final = 29
K_TMW: Final = 30
K_TMP: Final = 31
K_TM: Final = 32
TM_SPEEDS: Final = 6  # torque map speed nodes 0, 1/4, ..., 5/4 of torque_map_speed_rad_s
K_LWA: Final = K_TM + 4 * TM_SPEEDS
K_LWB: Final = K_LWA + 1
K_GGA: Final = K_LWB + 1  # nominal pump's piston-gap conductance of port A's drain at the reference
K_GGB: Final = K_LWB + 2
K_COU0: Final = K_LWB + 3  # nominal pump's Couette coefficient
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
#: Newton step at which the backward-Euler iteration stops: 10 Pa, 1/60 of the 610 Pa
#: resolution of a 16-bit 400 bar pressure sensor (analysis.sensors). [Pa]
NEWTON_TOL_PA: Final = 10.0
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


@njit(cache=True, inline="always")
def _torque_map(c: np.ndarray, om: float, dp: float) -> tuple[float, float]:
    """Hydraulic torque (other than ``D_t dp``) from the chamber-model map: piecewise linear
    in ``|w|`` (nodes ``0 .. 5/4`` of the map speed, extrapolated beyond), linear in the
    pressure rise of the delivering port ``dp sgn(w)``; odd in ``w``. Returns the torque and
    its derivative w.r.t. ``p_A - p_B``. [N m], [N m/Pa]"""
    sgn = 1.0 if om >= 0.0 else -1.0
    base = K_TM + (0 if om >= 0.0 else 2 * TM_SPEEDS)
    s = abs(om) / (0.25 * c[K_TMW])
    j = min(int(s), TM_SPEEDS - 2)
    f = s - j
    i0 = base + 2 * j
    i1 = i0 + 2
    t0 = (1.0 - f) * c[i0] + f * c[i1]  # at zero pressure rise
    t1 = (1.0 - f) * c[i0 + 1] + f * c[i1 + 1]  # at the map's pressure rise
    u = dp * sgn / c[K_TMP]
    return sgn * ((1.0 - u) * t0 + u * t1), (t1 - t0) / c[K_TMP]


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
    k_a = nu_p * c[K_VAF] + nu_m * c[K_VAR]
    k_b = nu_p * c[K_VBF] + nu_m * c[K_VBR]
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
    qc = x[K_COU] * om
    g[:] = 0.0
    g[K_COU] = om
    _book(nn, dn, PC, PA, qc, g, r_c, dr_c, r_a, dr_a)
    fca = 0.5 * (r_c + r_a)
    ppa += qc * fca
    dppa[PC] += 0.5 * qc * dr_c
    dppa[PA] += 0.5 * qc * dr_a
    dppa[K_COU] += om * fca
    _book(nn, dn, PB, PC, qc, g, r_b, dr_b, r_c, dr_c)
    fbc = 0.5 * (r_b + r_c)
    ppb += qc * fbc
    dppb[PB] += 0.5 * qc * dr_b
    dppb[PC] += 0.5 * qc * dr_c
    dppb[K_COU] += om * fbc

    # ------------------------------------------------ leakage (health parameters)
    # drain conductance at this speed: the reference value G times the lands' speed factor,
    # plus the piston gaps' part Gg times their factor's excess over the lands' (the gaps'
    # eccentricity grows with speed, physics.gaps). Gg follows the estimated clearance through
    # the Couette coefficient C ~ sum h0: Gg = Gg_nom (C / C_nom)^3 (each gap ~ h0^3; exact for
    # uniform wear, assumed for one worn piston). Before 2026-12-18 the factor was the nominal
    # pump's whole drain, which put a worn pump's speed-dependent gap leakage into the Couette
    # term on the +-6000 rpm pre-flight steps (docs/validation.md, "Re-measured 2026-12-18").
    cr = x[K_COU] / c[K_COU0]
    gg_a = c[K_GGA] * cr * cr * cr
    ga = (x[G_AD] * u[U_SA] + gg_a * u[U_DA]) / mur
    q = ga * (pa - pc)
    g[:] = 0.0
    g[PA] = ga
    g[PC] = -ga
    g[G_AD] = u[U_SA] / mur * (pa - pc)
    g[K_COU] = 3.0 * c[K_GGA] * cr * cr / c[K_COU0] * u[U_DA] / mur * (pa - pc)
    _book(nn, dn, PA, PC, q, g, r_a, dr_a, r_c, dr_c)
    fac = 0.5 * (r_a + r_c)
    ppa -= q * fac
    for j in range(NX):
        dppa[j] -= g[j] * fac
    dppa[PA] -= 0.5 * q * dr_a
    dppa[PC] -= 0.5 * q * dr_c
    gg_b = c[K_GGB] * cr * cr * cr
    gb_ = (x[G_BD] * u[U_SB] + gg_b * u[U_DB]) / mur
    q = gb_ * (pb - pc)
    g[:] = 0.0
    g[PB] = gb_
    g[PC] = -gb_
    g[G_BD] = u[U_SB] / mur * (pb - pc)
    g[K_COU] = 3.0 * c[K_GGB] * cr * cr / c[K_COU0] * u[U_DB] / mur * (pb - pc)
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
    ca, dca_p, dca_c = lw.accumulator_capacitance_ref(ps, x[C_ACC], c[K_ACCP], c[K_ACCN])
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
            jac[i, C_ACC] -= f[i] * rr[i] * dca_c / den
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
    # shaft torque: displacement torque, hydraulic torque map (chamber model), Wilson viscous
    # and Coulomb friction, the Coulomb term loaded by the pistons' pressure above the case
    dp = pa - pb
    oms = c[K_OMS]
    sg = om / math.sqrt(om * om + oms * oms)
    d = c[K_D]
    th, dth = _torque_map(c, om, dp)
    ld, dla, dlb, dlc = lw.coulomb_load_pa(pa, pb, pc, c[K_LWA], c[K_LWB], c[K_DPS])
    h[M_TQ] = c[K_DT] * dp + th + x[C_V] * mur * om + x[C_F] * d * ld * sg
    hj[M_TQ, PA] = c[K_DT] + dth + x[C_F] * d * dla * sg
    hj[M_TQ, PB] = -c[K_DT] - dth + x[C_F] * d * dlb * sg
    hj[M_TQ, PC] = x[C_F] * d * dlc * sg
    hj[M_TQ, C_V] = mur * om
    hj[M_TQ, C_F] = d * ld * sg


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
    y0 = np.empty(N_P)
    for i in range(NX):
        for j in range(NX):
            phi[i, j] = 1.0 if i == j else 0.0
    fails = 0
    for k in range(nsub):
        s = (k + 1.0) / nsub
        for j in range(NU):
            u[j] = u0[j] + s * (u1[j] - u0[j])
        # Newton on r(y) = y - xk - h f(y) = 0 from y = xk (the first iteration is the
        # linearly implicit Euler step), with backtracking on |r| (a check valve at its
        # cracking corner otherwise makes the iteration cycle between open and shut)
        for i in range(N_P):
            y[i] = xk[i]
        evaluate(y, u, c, f, jac, hh, hj, False, wk)
        res = 0.0
        for i in range(N_P):
            if not frozen[i]:
                res += (y[i] - xk[i] - hstep * f[i]) ** 2
        converged = False
        for _ in range(12):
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
                big = max(big, abs(rhs[i, 0]))
                y0[i] = y[i]
            lam = 1.0
            for _ls in range(6):
                for i in range(N_P):
                    y[i] = y0[i] + lam * rhs[i, 0]
                evaluate(y, u, c, f, jac, hh, hj, False, wk)
                res_new = 0.0
                for i in range(N_P):
                    if not frozen[i]:
                        res_new += (y[i] - xk[i] - hstep * f[i]) ** 2
                if res_new < res or lam * big < NEWTON_TOL_PA:
                    break
                lam *= 0.5
            res = res_new
            if lam * big < NEWTON_TOL_PA:
                converged = True
                break
        if not converged:
            fails += 1
        # sensitivities at the last iterate (J evaluated there): (I - h J_pp) dy = dxk +
        # h J_p,par dpar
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


# ---------------------------------------------------------------- one chamber over a revolution
#: Slots of the geometry vector of :func:`chamber_revolution`.
CHAMBER_GEOMETRY: Final[tuple[str, ...]] = (
    "piston_area_m2",
    "stroke_amplitude_m",
    "dead_volume_m3",
    "slot_a_start_rad",
    "slot_a_end_rad",
    "slot_b_start_rad",
    "slot_b_end_rad",
    "port_width_rad",
    "slot_full_area_m2",
    "groove_angle_rad",
    "groove_area_m2",
    "slot_discharge_coefficient",
    "orifice_laminar_dp_pa",
    "leak_conductance_m3_s_pa",
    "bulk_modulus_slope",
    "air_ref_pressure_pa",
)


@njit(cache=True)
def chamber_revolution(
    geo: np.ndarray,
    om: float,
    pa: float,
    pb: float,
    pc: float,
    rho: float,
    k0t: float,
    x0: float,
    steps: int,
    turns: int,
) -> tuple[float, float, float, float]:
    """Periodic pressure of one chamber between ports held at ``pa``/``pb`` (the prototype's
    ``ports`` test), in the angle domain: ``dp/dphi = K_e/(V w) (Q_slots - Q_leak - dV/dt)``
    (``000`` eq. 3; kidney slots ``physics.orifices``, orifice law ``002`` eq. 17), backward
    Euler with ``steps`` per revolution (stiff: an open slot relaxes the chamber in
    microseconds). Returns the last of ``turns`` revolutions' means: booked flow into the
    chamber from A and from B, leakage to the case [m3/s], and the pressure torque
    ``(p - p_C) S a sin(phi)`` [N m] of one piston."""
    ap = geo[0]
    a = geo[1]
    v0 = geo[2]
    w = geo[7]
    full = geo[8]
    gang = geo[9]
    garea = geo[10]
    cd = geo[11]
    dpl = geo[12]
    gl = geo[13]
    kp = geo[14]
    patm = geo[15]
    dphi = 2.0 * math.pi / steps
    sgn = 1.0 if om >= 0.0 else -1.0
    dt = dphi / abs(om)
    p = 0.5 * (pa + pb)
    r_a, _ = lw.density_ratio(pa, k0t, kp, patm)
    r_b, _ = lw.density_ratio(pb, k0t, kp, patm)
    r_c, _ = lw.density_ratio(pc, k0t, kp, patm)
    qa = 0.0
    qb = 0.0
    ql = 0.0
    tq = 0.0
    for _turn in range(turns):
        qa = 0.0
        qb = 0.0
        ql = 0.0
        tq = 0.0
        for k in range(steps):
            phi = sgn * (k + 1) * dphi
            vol = v0 + ap * a * (1.0 + math.cos(phi))
            vrate = -ap * a * om * math.sin(phi)
            aa = kidney_slot_area_m2(phi, geo[3], geo[4], w, full, gang, garea)
            ab = kidney_slot_area_m2(phi, geo[5], geo[6], w, full, gang, garea)
            pn = p
            for _ in range(30):
                r_i, dr_i = lw.density_ratio(pn, k0t, kp, patm)
                q1, d1, _ = lw.orifice(aa, pa - pn, rho, cd, dpl)
                q2, d2, _ = lw.orifice(ab, pb - pn, rho, cd, dpl)
                f1 = 0.5 * (r_i + r_a)
                f2 = 0.5 * (r_i + r_b)
                f3 = 0.5 * (r_i + r_c)
                inflow = q1 * f1 + q2 * f2 - gl * (pn - pc) * f3
                dinfl = -d1 * f1 - d2 * f2 - gl * f3 + 0.5 * dr_i * (q1 + q2 - gl * (pn - pc))
                ke, dke, _ = lw.effective_modulus(pn, x0, k0t, kp, patm)
                cap = vol / ke
                res = cap * r_i * (pn - p) / dt - (inflow - r_i * vrate)
                dres = (cap * r_i / dt + (cap * dr_i - r_i * vol * dke / (ke * ke)) * (pn - p) / dt
                        - dinfl + dr_i * vrate)  # fmt: skip
                step = res / dres
                pn -= step
                if abs(step) < 1e-3:
                    break
            p = pn
            r_i, _ = lw.density_ratio(p, k0t, kp, patm)
            q1, _, _ = lw.orifice(aa, pa - p, rho, cd, dpl)
            q2, _, _ = lw.orifice(ab, pb - p, rho, cd, dpl)
            qa += q1 * 0.5 * (r_i + r_a)
            qb += q2 * 0.5 * (r_i + r_b)
            ql += gl * (p - pc) * 0.5 * (r_i + r_c)
            tq += (p - pc) * ap * a * math.sin(phi)
    return qa / steps, qb / steps, ql / steps, tq / steps
