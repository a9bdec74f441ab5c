"""Compiled right-hand side, analytic Jacobian and algebraic outputs of the virtual prototype.

One function, :func:`evaluate`, computes ``dy/dt`` and (on request) the Jacobian ``J = df/dy``
and the algebraic outputs (port flows, drain flow, shaft torque, film height) for the state layout
of :mod:`pumpfdi.prototype.layout`. It is compiled once with ``numba.njit(cache=True)`` (no array
default arguments, so the on-disk cache works) and called by the integrator.

Model (``003_d91e7a90c08e2f43.txt`` section II, sub-models 1-7 of its Fig. 3):

* each chamber is a control volume, ``dp/dt = K_e / V (Q_in - dV/dt)`` (``000`` eq. 3) with the
  effective bulk modulus of the fluid with free air;
* chamber <-> port A/B through the kidney slots (orifice law ``002`` eq. 17, opening area vs.
  angle); chamber -> case through the eccentric annular piston gap (``003`` eq. 3, Poiseuille +
  Couette, per-piston clearance) and the barrel/plate lands (``h^3`` law, sub-model 3);
  port -> case and port -> port through the plate lands (sub-model 5);
* circuit: lines A and B (fluid + wall compliance), case volume, case -> accumulator, accumulator
  -> lines through the re-feeding check valves, relief valves lines -> accumulator (``003``
  3.1); load ``ports`` (ideal pressure sources), ``orifice`` (A <-> B) or ``actuator``
  (double-acting cylinder, mass, viscous + Coulomb friction, end stops, external force);
* barrel axial dynamics (sub-models 6-7): kidney hydrostatic force, chamber pressure (clamping)
  force, preload spring, linearised film stiffness about the reference film (assumed: the
  hydrodynamic support the paper does not model either), squeeze-film damping and a contact
  limit;
* shaft torque = piston pressure torque + piston viscous friction (``003`` eq. 3) + barrel viscous
  moment (``003`` eq. 4, fourth powers) + bearing friction (``003`` eq. 1-2 structure).

The Jacobian is exact for every flow and force except the pressure dependence of the
capacitances (bulk modulus, accumulator gas volume) and the angle dependence of friction terms;
the integrator is a Rosenbrock-W method, which keeps its order with an approximate Jacobian.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from pumpfdi.physics._smooth import smooth_positive, smooth_positive_slope
from pumpfdi.physics.barrel import (
    barrel_hydrostatic_force_n,
    barrel_squeeze_film_damping_n_s_m,
    chamber_pressure_force_n,
)
from pumpfdi.physics.bearings import (
    angular_contact_ball_moments_n_m,
    bent_axis_shaft_bearing_loads_n,
    deep_groove_ball_moments_n_m,
    skf_friction_torque_n_m,
    swash_plate_shaft_bearing_loads_n,
    tapered_roller_moments_n_m,
)
from pumpfdi.physics.components import (
    accumulator_capacitance_m3_pa,
    check_valve_area_m2,
    check_valve_opening,
    relief_valve_opening,
)
from pumpfdi.physics.fluid import (
    bulk_modulus_at_temperature_pa,
    density_kg_m3,
    effective_bulk_modulus_pa,
    liquid_density_ratio,
    tangent_bulk_modulus_pa,
    walther_kinematic_viscosity_m2_s,
)
from pumpfdi.physics.gaps import (
    annular_gap_conductance_m3_s_pa,
    annular_gap_damping_n_s_m,
    annular_gap_friction_force_n,
    annular_gap_leakage_m3_s,
    barrel_viscous_moment_n_m,
    piston_eccentricity_ratio,
)
from pumpfdi.physics.kinematics import (
    chamber_volume_from_cos_m3,
    chamber_volume_rate_from_sin_m3_s,
    piston_velocity_from_sin_m_s,
)
from pumpfdi.physics.orifices import (
    kidney_slot_area_m2,
    orifice_flow_m3_s,
    orifice_flow_slope_m3_s_pa,
)
from pumpfdi.physics.plate import NODE_A, NODE_B, plate_land_layout
from pumpfdi.prototype import _cache
from pumpfdi.prototype import layout as L
from pumpfdi.prototype.layout import CompiledModel

_cache.install()  # before any cache=True function of the package is defined
TWO_PI = 2.0 * math.pi


@njit(cache=True)
def profile_at(pt: np.ndarray, pv: np.ndarray, t: float, col: int) -> tuple[float, float]:
    """Piecewise-linear profile value and slope at ``t`` (held constant outside the knots)."""
    k = pt.size
    if k == 1 or t <= pt[0]:
        return pv[0, col], 0.0
    if t >= pt[k - 1]:
        return pv[k - 1, col], 0.0
    lo = 0
    hi = k - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if pt[mid] <= t:
            lo = mid
        else:
            hi = mid
    dt = pt[hi] - pt[lo]
    slope = (pv[hi, col] - pv[lo, col]) / dt
    return pv[lo, col] + slope * (t - pt[lo]), slope


@njit(cache=True, inline="always")
def _flow(
    dy: np.ndarray,
    jac: np.ndarray,
    wj: bool,
    u: int,
    d: int,
    q: float,
    g: float,
    col: int,
    dqc: float,
    ru: float,
    rd: float,
    su: float,
    sd: float,
) -> float:
    """Book a flow ``q`` from node ``u`` to node ``d`` (``-1``: not a state) into ``dy``/``jac``.

    ``q`` is a volume flow; it is booked as a mass flow divided by the reference density, with
    the mean density of the two nodes (``q * (ru + rd) / 2``, ``ru``/``rd`` = density ratios;
    the mean rather than the upstream value keeps the law smooth where ``q`` reverses), so
    every node gains exactly what the other loses: the circuit conserves mass when
    fluid is compressed in a chamber and expands through an orifice. ``g = dq/dp_u = -dq/dp_d``;
    ``dqc = dq/dy[col]`` for one extra dependency (``col`` >= 0). Rows hold the net inflow and
    its derivatives until scaled by the node's density ratio and capacitance; ``su``/``sd`` are
    the density ratios' pressure slopes ``r / K`` (:func:`_rslope`). Returns the booked
    (mass / reference density) flow.
    """
    f = 0.5 * (ru + rd)
    qv = q
    q = q * f
    gu = g * f + 0.5 * qv * su  # d(q f)/dp_u, density of the mean included
    gd = g * f - 0.5 * qv * sd  # -d(q f)/dp_d
    dqc = dqc * f
    if u >= 0:
        dy[u] -= q
    if d >= 0:
        dy[d] += q
    if not wj:
        return q
    if u >= 0:
        jac[u, u] -= gu
        if d >= 0:
            jac[u, d] += gd
        if col >= 0:
            jac[u, col] -= dqc
    if d >= 0:
        jac[d, d] -= gd
        if u >= 0:
            jac[d, u] += gu
        if col >= 0:
            jac[d, col] += dqc
    return q


@njit(cache=True, inline="always")
def _rslope(r: float, p: float, k0t: float, prm: np.ndarray) -> float:
    """Pressure slope of a density ratio, ``d r / d p = r / K(p)`` (tangent modulus). [1/Pa]"""
    k: float = tangent_bulk_modulus_pa(p, k0t, prm[L.BETA_PC])
    return r / k


@njit(cache=True, inline="always")
def _dep(jac: np.ndarray, u: int, d: int, col: int, dq: float, ru: float, rd: float) -> None:
    """Add one more dependency ``dq = d q / d y[col]`` of a flow booked by :func:`_flow`
    from node ``u`` to node ``d`` (same mean-density booking)."""
    f = 0.5 * (ru + rd) * dq
    if u >= 0:
        jac[u, col] -= f
    if d >= 0:
        jac[d, col] += f


@njit(cache=True)
def _plate_lands(
    th: float,
    om: float,
    y: np.ndarray,
    prm: np.ndarray,
    n: int,
    pa: float,
    pb: float,
    pc: float,
    na: int,
    nb: int,
    i_pc: int,
    i_xb: int,
    land: float,
    h: float,
    dh: float,
    rr: np.ndarray,
    r_a: float,
    r_b: float,
    r_c: float,
    ss: np.ndarray,
    s_a: float,
    s_b: float,
    s_c: float,
    dy: np.ndarray,
    jac: np.ndarray,
    wj: bool,
) -> tuple[float, float, float]:
    """Book the valve-plate land flows (``physics.plate.plate_land_layout``): radial leakage of
    every region of the kidney ring to the case over its arc, circumferential flow across
    every bridge. ``land = h^3 / (12 mu)``. Returns the changes of the port-A outflow, the
    port-B inflow and the case inflow (booked flows). [m3/s]

    The angle derivatives of the arcs and bridge lengths (Jacobian column of the shaft angle)
    are one-sided, in the direction of rotation ``sign(om)``: the layout is piecewise linear in
    the angle, so the difference is exact on the piece the step is about to travel, while a
    central difference at a step that starts on a kink (the integrator ends steps on them)
    averaged the slopes of both pieces, or dropped the bridge terms where the number of
    bridges changes there (benchmarks/RESULTS.md, "Branch rtf3": 16 % fewer step attempts
    with the chamber-difference tolerance)."""
    nb_max = n + 2
    # one float and one integer work array, sliced (an allocation per array and call was
    # about a tenth of the integration time, benchmarks/RESULTS.md); the bridge-length and
    # left-region arrays carry the layout's scratch in their tails (physics.plate)
    nfb = nb_max + 2 * n
    nib = nb_max + n
    fw = np.empty(2 * (n + nfb))
    iw = np.empty(2 * (nib + nb_max), dtype=np.int64)
    arc = fw[:n]
    bw = fw[n : n + nfb]
    bl = iw[:nib]
    br = iw[nib : nib + nb_max]
    args = (prm[L.SA0], prm[L.SA1], prm[L.SB0], prm[L.SB1], prm[L.GROOVE_ANG], prm[L.PORT_W])
    arc_a, arc_b, m = plate_land_layout(th, n, *args, arc, bl, br, bw)
    # rad, signed: the layout is piecewise linear in the angle (kinks are step ends), so a
    # one-sided difference ahead of the rotation is exact on the piece the step travels
    d = 1e-7 if om >= 0.0 else -1e-7
    if wj:
        o = n + nfb
        arc_p = fw[o : o + n]
        bwp = fw[o + n :]
        blp = iw[nib + nb_max : 2 * nib + nb_max]
        brp = iw[2 * nib + nb_max :]
        ap_, bp_, mp = plate_land_layout(th + d, n, *args, arc_p, blp, brp, bwp)
        same = mp == m
    else:
        arc_p = arc
        ap_ = bp_ = 0.0
        bwp = bw
        same = False
    g_rad = prm[L.SF_RAD] * land  # radial conductance per radian of arc
    dgh = 3.0 * g_rad / h * dh  # its derivative w.r.t. the barrel lift
    q_a = 0.0
    q_b = 0.0
    q_l = 0.0
    for k in range(n):
        r = L.P0 + k
        dp = y[r] - pc
        q = g_rad * arc[k] * dp
        qb = _flow(
            dy, jac, wj, r, i_pc, q, g_rad * arc[k], i_xb, dgh * arc[k] * dp, rr[k], r_c, ss[k], s_c
        )
        if wj:
            _dep(jac, r, i_pc, L.TH, g_rad * (arc_p[k] - arc[k]) / d * dp, rr[k], r_c)
        q_l += qb
    for side in range(2):
        if side == 0:
            node, p, arc_s, rs, sn, dads = na, pa, arc_a, r_a, s_a, (ap_ - arc_a) / d
        else:
            node, p, arc_s, rs, sn, dads = nb, pb, arc_b, r_b, s_b, (bp_ - arc_b) / d
        dp = p - pc
        q = g_rad * arc_s * dp
        qb = _flow(
            dy, jac, wj, node, i_pc, q, g_rad * arc_s, i_xb, dgh * arc_s * dp, rs, r_c, sn, s_c
        )
        if wj:
            _dep(jac, node, i_pc, L.TH, g_rad * dads * dp, rs, r_c)
        q_l += qb
        if side == 0:
            q_a -= qb
        else:
            q_b += qb
    g_c = prm[L.SF_BR] * land
    dmin = prm[L.BR_MIN]
    for j in range(m):
        left = bl[j]
        right = br[j]
        if left == NODE_A:
            ul, pl, rl, sl = na, pa, r_a, s_a
        elif left == NODE_B:
            ul, pl, rl, sl = nb, pb, r_b, s_b
        else:
            ul, pl, rl, sl = L.P0 + left, y[L.P0 + left], rr[left], ss[left]
        if right == NODE_A:
            ur, pr, rrt, srt = na, pa, r_a, s_a
        elif right == NODE_B:
            ur, pr, rrt, srt = nb, pb, r_b, s_b
        else:
            ur, pr, rrt, srt = L.P0 + right, y[L.P0 + right], rr[right], ss[right]
        inv = 1.0 / (bw[j] + dmin)
        g = g_c * inv
        dp = pl - pr
        qb = _flow(dy, jac, wj, ul, ur, g * dp, g, i_xb, 3.0 * g * dp / h * dh, rl, rrt, sl, srt)
        if wj and same:
            dlen = (bwp[j] - bw[j]) / d
            _dep(jac, ul, ur, L.TH, -g * inv * dlen * dp, rl, rrt)
        if left == NODE_A:
            q_a -= qb
        elif right == NODE_A:
            q_a += qb
        if left == NODE_B:
            q_b += qb
        elif right == NODE_B:
            q_b -= qb
    return q_a, q_b, q_l


@njit(cache=True)
def evaluate(
    t: float,
    y: np.ndarray,
    model: CompiledModel,
    dy: np.ndarray,
    jac: np.ndarray,
    out: np.ndarray,
    wj: bool,
) -> None:
    """Right-hand side ``dy``; Jacobian ``jac`` when ``wj``; algebraic outputs ``out``
    (:func:`evaluate_at` without the chamber capacitances)."""
    evaluate_at(t, y, model, dy, jac, out, wj, out[:0])


@njit(cache=True)
def evaluate_at(
    t: float,
    y: np.ndarray,
    model: CompiledModel,
    dy: np.ndarray,
    jac: np.ndarray,
    out: np.ndarray,
    wj: bool,
    cap: np.ndarray,
) -> None:
    """Right-hand side ``dy``; Jacobian ``jac`` when ``wj``; algebraic outputs ``out``; each
    chamber's capacitance ``V / K_e`` into ``cap`` when it is not empty (the integrator's
    flow-referred chamber error scale, :func:`pumpfdi.prototype.integrate.integrate`). [m3/Pa]

    ``model`` (:class:`pumpfdi.prototype.layout.CompiledModel`): the packed parameters
    ``prm`` (``layout.PARAM_NAMES``), per-piston radial clearance ``clr`` [m] and
    eccentricity ratio ``ecc`` [-], ``hs_tab`` (``d F_hs / d p_A`` and ``d F_hs / d p_B``
    over one piston pitch, :func:`hydrostatic_table`), the profile knots ``pt`` [s] and table
    ``pv`` (columns of ``layout.PROFILE_COLUMNS``, SI), the load and drive codes.

    The sub-models of the module docstring, in booking order: inputs, fluid and film height
    here; :func:`_chamber_flows` (kinematics, kidney slots, piston gaps), :func:`_plate_lands`,
    :func:`_chamber_pressures` (the chamber equations), :func:`_piston_forces` (piston
    forces and torque), :func:`_valves` (charge circuit), :func:`_load`,
    :func:`_node_pressures` (line, case and accumulator capacitances), :func:`_barrel`,
    :func:`_shaft`. Each books its flows into ``dy``/``jac``; the order is the one of the
    single function they were split from (issue 10, item 3), so results are bit-identical.
    """
    prm = model.prm
    pt = model.pt
    pv = model.pv
    load = model.load
    drive = model.drive
    n = model.clr.size
    i_pa, i_pb, i_pc, i_acc, i_xb, i_vb, i_xr, i_vr = L.offsets(n)
    dy[:] = 0.0
    if wj:
        jac[:, :] = 0.0

    # ---------------------------------------------------------------- inputs
    om_ref, om_slope = profile_at(pt, pv, t, L.C_SPEED)
    temp, _ = profile_at(pt, pv, t, L.C_TEMP)
    th = y[L.TH]
    om = y[L.OM] if drive == L.DRIVE_TORQUE else om_ref
    ports = load == L.LOAD_PORTS
    if ports:
        pa, pa_slope = profile_at(pt, pv, t, L.C_PA)
        pb, pb_slope = profile_at(pt, pv, t, L.C_PB)
        na = -1
        nb = -1
    else:
        pa = y[i_pa]
        pb = y[i_pb]
        pa_slope = 0.0
        pb_slope = 0.0
        na = i_pa
        nb = i_pb
    pc = y[i_pc]
    pacc = y[i_acc]

    # ---------------------------------------------------------------- fluid at temperature
    nu = walther_kinematic_viscosity_m2_s(temp, prm[L.WAL_A], prm[L.WAL_B])
    rho = density_kg_m3(
        prm[L.P_ATM],
        temp,
        prm[L.RHO_REF],
        prm[L.P_ATM],
        prm[L.T_REF],
        prm[L.RHO_TC],
        prm[L.BETA_L],
        prm[L.BETA_PC],
        prm[L.BETA_TC],
    )
    mu = nu * rho
    k0t = bulk_modulus_at_temperature_pa(temp, prm[L.BETA_L], prm[L.BETA_TC], prm[L.T_REF])

    # ---------------------------------------------------------------- film height
    h_raw = prm[L.H_REF] + y[i_xb]
    hmin = prm[L.H_MIN]
    h, dh = _ramp(h_raw - 0.2 * hmin, 0.2 * hmin)  # stays > 0.2 h_min (regularised)
    h += 0.2 * hmin
    h3 = h * h * h
    land = h3 / (12.0 * mu)

    # ---------------------------------------------------------------- node densities
    r_a = _rho_ratio(pa, k0t, prm)
    r_b = _rho_ratio(pb, k0t, prm)
    r_c = _rho_ratio(pc, k0t, prm)
    r_acc = _rho_ratio(pacc, k0t, prm)
    s_a = _rslope(r_a, pa, k0t, prm)
    s_b = _rslope(r_b, pb, k0t, prm)
    s_c = _rslope(r_c, pc, k0t, prm)
    s_acc = _rslope(r_acc, pacc, k0t, prm)
    nodes = (na, nb, i_pc, i_acc, i_xb, i_vb, i_xr, i_vr)  # -1: an ideal source, not a state
    ps = (pa, pb, pc, pacc)
    rs = (r_a, r_b, r_c, r_acc)
    sl = (s_a, s_b, s_c, s_acc)
    work = np.zeros(7 * n)  # one allocation per call, sliced (see _plate_lands)
    rr = work[:n]  # chamber density ratios
    ss = work[n : 2 * n]  # chamber density-ratio slopes
    need_tq = drive == L.DRIVE_TORQUE or out.size >= L.N_OUT
    kfs = work[2 * n : 3 * n]  # torque-drive Jacobian: d f_ax / d p and f_ax per piston
    fas = work[3 * n : 4 * n]
    sins = work[4 * n : 5 * n]  # sin and cos of each chamber's angle (below) and its piston
    coss = work[6 * n :]  # eccentricity ratio (_chamber_flows), used by several sub-models
    eccs = work[5 * n : 6 * n]
    # sin and cos of every chamber angle th + i 2 pi / n by the rotation recurrence (two
    # trigonometric pairs per call instead of one per chamber and sub-model)
    sn = math.sin(th)
    cn = math.cos(th)
    sd = math.sin(TWO_PI / n)
    cd = math.cos(TWO_PI / n)
    for i in range(n):
        sins[i] = sn
        coss[i] = cn
        sn, cn = sn * cd + cn * sd, cn * cd - sn * sd

    # ---------------------------------------------------------------- the sub-models
    q_a, q_b, q_leak = _chamber_flows(
        th, om, y, model, rho, mu, k0t, nodes, ps, rs, sl, rr, ss, sins, eccs, dy, jac, wj
    )
    # valve-plate lands (sub-models 3 and 5): the kidney ring partitioned into slot regions,
    # the chamber ports' parts outside the slots and the bridges between them (physics.plate,
    # every arc once)
    dqa, dqb, dql = _plate_lands(th, om, y, prm, n, pa, pb, pc, na, nb, i_pc, i_xb, land, h, dh,
                                 rr, r_a, r_b, r_c, ss, s_a, s_b, s_c, dy, jac, wj)  # fmt: skip
    q_a += dqa
    q_b += dqb
    q_leak += dql
    _chamber_pressures(th, om, y, model, k0t, rr, sins, coss, dy, jac, wj, cap)
    torque, dtq_dom, f_clamp, f_ax_sum, f_rx, f_ry = _piston_forces(
        th, om, y, model, mu, pc, i_pc, i_vb, need_tq, sins, coss, eccs, kfs, fas, jac, wj
    )
    q_ca = _valves(prm, ports, rho, nodes, ps, rs, sl, dy, jac, wj)
    act_a, act_b, vol_a, vol_b = _load(t, y, model, rho, nodes, ps, rs, sl, dy, jac, wj)
    _node_pressures(
        prm, load, n, k0t, nodes, ps, rs, pa_slope, pb_slope, act_a, act_b, vol_a, vol_b, dy,
        jac, wj,
    )  # fmt: skip
    _barrel(th, y, model, mu, h, dh, f_clamp, nodes, ps, dy, jac, wj)
    torque = _shaft(
        t, th, om, om_slope, model, nu, mu, h, dh, torque, dtq_dom, f_ax_sum, f_rx, f_ry, kfs,
        fas, need_tq, i_pc, i_xb, dy, jac, wj,
    )  # fmt: skip

    if out.size >= L.N_OUT:
        out[L.O_QA] = q_a / r_a
        out[L.O_QB] = q_b / r_b
        out[L.O_QD] = q_ca / r_c
        out[L.O_TQ] = torque
        out[L.O_H] = h
        out[L.O_QL] = q_leak / r_c
        out[L.O_TEMP] = temp
        out[L.O_OM] = om
        out[L.O_PA] = pa
        out[L.O_PB] = pb


@njit(cache=True, inline="always")
def _chamber_flows(
    th: float,
    om: float,
    y: np.ndarray,
    model: CompiledModel,
    rho: float,
    mu: float,
    k0t: float,
    nodes: tuple[int, int, int, int, int, int, int, int],
    ps: tuple[float, float, float, float],
    rs: tuple[float, float, float, float],
    sl: tuple[float, float, float, float],
    rr: np.ndarray,
    ss: np.ndarray,
    sins: np.ndarray,
    eccs: np.ndarray,
    dy: np.ndarray,
    jac: np.ndarray,
    wj: bool,
) -> tuple[float, float, float]:
    """Kinematics and the chambers' flows (sub-models 1-2): chamber <-> port A/B through the
    kidney slots (orifice law, ``002`` eq. 17, opening area vs. angle) and chamber -> case
    through the eccentric annular piston gap (``003`` eq. 3, Poiseuille + Couette). Fills the
    chamber density ratios ``rr`` and their slopes ``ss`` and the piston eccentricity ratios
    ``eccs`` (used by the later sub-models); reads the chamber angles' sines ``sins``.
    Returns the port-A outflow, the port-B inflow and the gap leakage (booked flows). [m3/s]"""
    prm = model.prm
    clr = model.clr
    ecc = model.ecc
    drive = model.drive
    na, nb, i_pc = nodes[0], nodes[1], nodes[2]
    pa, pb, pc = ps[0], ps[1], ps[2]
    r_a, r_b, r_c = rs[0], rs[1], rs[2]
    s_a, s_b, s_c = sl[0], sl[1], sl[2]
    n = clr.size
    dpl = prm[L.DP_LAM]
    rp = prm[L.R_P]
    a = prm[L.STROKE]
    lgap = prm[L.L_GAP]
    cdslot = prm[L.CD_SLOT]
    q_a = 0.0  # flow out of pump port A
    q_b = 0.0  # flow into pump port B
    q_leak = 0.0
    step = TWO_PI / n
    f_ref = prm[L.M_PISTON] * prm[L.PITCH_R] * prm[L.ECC_WREF] ** 2
    for i in range(n):
        r = L.P0 + i
        p = y[r]
        phi = th + step * i
        s = sins[i]
        # kidney slots (physics kernel; angle derivative by central difference)
        aa, daa = _slot(phi, prm[L.SA0], prm[L.SA1], prm, wj)
        ab, dab = _slot(phi, prm[L.SB0], prm[L.SB1], prm, wj)
        qa_i, ga, qaa = _orifice_at(aa, daa, p - pa, rho, cdslot, dpl, wj)
        qb_i, gb, qbb = _orifice_at(ab, dab, p - pb, rho, cdslot, dpl, wj)
        ri = _rho_ratio(p, k0t, prm)
        rr[i] = ri
        si_ = _rslope(ri, p, k0t, prm)
        ss[i] = si_
        q_a += _flow(dy, jac, wj, r, na, qa_i, ga, L.TH, qaa * daa, ri, r_a, si_, s_a)
        q_b -= _flow(dy, jac, wj, r, nb, qb_i, gb, L.TH, qbb * dab, ri, r_b, si_, s_b)
        # annular piston gap (003 eq. 3): Poiseuille with eccentricity + Couette drag
        h0 = clr[i]
        e = piston_eccentricity_ratio(
            om, prm[L.M_PISTON], prm[L.PITCH_R], ecc[i], prm[L.ECC_MAX], f_ref
        )
        eccs[i] = e
        v_in = piston_velocity_from_sin_m_s(s, om, a)  # into the bore (chamber shrinking)
        g_gap = annular_gap_conductance_m3_s_pa(rp, h0, e, lgap, mu)
        q_gap = annular_gap_leakage_m3_s(p - pc, -v_in, rp, h0, e, lgap, mu)
        q_gap = _flow(dy, jac, wj, r, i_pc, q_gap, g_gap, -1, 0.0, ri, r_c, si_, s_c)
        q_leak += q_gap
        if wj and drive == L.DRIVE_TORQUE:
            # speed dependence of the gap flow: Couette term and eccentricity (kernels)
            de = _ecc_slope(om, ecc[i], prm, f_ref)
            dg = (
                annular_gap_conductance_m3_s_pa(rp, h0, e + 1e-6, lgap, mu)
                - annular_gap_conductance_m3_s_pa(rp, h0, e - 1e-6, lgap, mu)
            ) / 2e-6
            dq_dom = -math.pi * rp * h0 * a * s + dg * de * (p - pc)
            _dep(jac, r, i_pc, L.OM, dq_dom, ri, r_c)
    return q_a, q_b, q_leak


@njit(cache=True, inline="always")
def _chamber_pressures(
    th: float,
    om: float,
    y: np.ndarray,
    model: CompiledModel,
    k0t: float,
    rr: np.ndarray,
    sins: np.ndarray,
    coss: np.ndarray,
    dy: np.ndarray,
    jac: np.ndarray,
    wj: bool,
    caps: np.ndarray,
) -> None:
    """The chamber equations (``000`` eq. 3): each chamber row of ``dy``/``jac`` holds its net
    booked inflow; it becomes ``dp/dt = K_e / V (Q_in / r - dV/dt)`` with the effective bulk
    modulus and the kinematic volume ``V = V_0 + A a (1 + cos phi)``; each capacitance
    ``V / K_e`` into ``caps`` when it is not empty."""
    prm = model.prm
    drive = model.drive
    n = model.clr.size
    ap = prm[L.A_P]
    a = prm[L.STROKE]
    for i in range(n):
        r = L.P0 + i
        p = y[r]
        ri = rr[i]
        s = sins[i]  # sin and cos of the chamber angle th + i 2 pi / n (evaluate)
        c = coss[i]
        vol = chamber_volume_from_cos_m3(c, a, ap, prm[L.V_DEAD])
        vrate = chamber_volume_rate_from_sin_m3_s(s, om, a, ap)
        # volume change and capacitance
        beta = _beta(p, k0t, prm)
        cap = vol / beta
        if caps.size > 0:
            caps[i] = cap
        net = dy[r]
        dy[r] = (net / ri - vrate) / cap
        if wj:
            # exact row: d/dy of (N / r(p) - dV/dt) / (V / beta(p)), N = net booked inflow
            dpb = _dp(p)
            dbeta = (_beta(p + dpb, k0t, prm) - _beta(p - dpb, k0t, prm)) / (2.0 * dpb)
            kl = tangent_bulk_modulus_pa(p, k0t, prm[L.BETA_PC])
            for k in range(jac.shape[1]):
                jac[r, k] /= ri * cap
            jac[r, r] += -net / (ri * kl * cap) + dy[r] * dbeta / beta  # d(1/r)/dp, d(beta)/dp
            jac[r, L.TH] += ap * a * om * c / cap  # -d(dV/dt)/d theta
            jac[r, L.TH] += dy[r] * ap * a * s / vol  # -dy * (dV/d theta) / V
            if drive == L.DRIVE_TORQUE:
                jac[r, L.OM] += ap * a * s / cap  # -d(dV/dt)/d omega


@njit(cache=True, inline="always")
def _piston_forces(
    th: float,
    om: float,
    y: np.ndarray,
    model: CompiledModel,
    mu: float,
    pc: float,
    i_pc: int,
    i_vb: int,
    need_tq: bool,
    sins: np.ndarray,
    coss: np.ndarray,
    eccs: np.ndarray,
    kfs: np.ndarray,
    fas: np.ndarray,
    jac: np.ndarray,
    wj: bool,
) -> tuple[float, float, float, float, float, float]:
    """Piston forces: the chambers' clamping force on the barrel (sub-model 6) and, when the
    torque matters (torque drive or an output sample; in speed drive it does not feed back
    into the states), the piston pressure torque and gap friction (``003`` eq. 3 second row)
    and the axial/radial piston forces on the flange for the bearings. Fills ``kfs``/``fas``
    (``d f_ax / d p`` and ``f_ax`` per piston, torque-drive Jacobian). Returns ``(torque,
    d torque / d omega, clamping force, sum f_ax, f_rx, f_ry)``. [N m], [N m s], [N], [N],
    [N], [N]"""
    prm = model.prm
    clr = model.clr
    ecc = model.ecc
    drive = model.drive
    n = clr.size
    ap = prm[L.A_P]
    rp = prm[L.R_P]
    a = prm[L.STROKE]
    lgap = prm[L.L_GAP]
    torque = 0.0
    dtq_dom = 0.0
    f_clamp = 0.0
    f_ax_sum = 0.0
    f_rx = 0.0
    f_ry = 0.0
    f_ref = prm[L.M_PISTON] * prm[L.PITCH_R] * prm[L.ECC_WREF] ** 2
    for i in range(n):
        r = L.P0 + i
        p = y[r]
        # forces and torque (the torque only when it matters: torque drive or an output
        # sample; in speed drive it does not feed back into the states)
        dpc = p - pc
        f_clamp += chamber_pressure_force_n(p, pc, ap, prm[L.A_HOLE])
        if need_tq:
            s = sins[i]  # sin, cos (evaluate) and the eccentricity ratio (_chamber_flows)
            c = coss[i]
            h0 = clr[i]
            e = eccs[i]
            v_in = piston_velocity_from_sin_m_s(s, om, a)
            arm = a * s
            f_ax = dpc * (ap + math.pi * rp * h0)
            c_fric = annular_gap_damping_n_s_m(rp, h0, e, lgap, mu)
            # pressure force on the piston + gap viscous force (003 eq. 3 second row, v = -v_in)
            f_gap = annular_gap_friction_force_n(dpc, -v_in, rp, h0, e, lgap, mu)
            torque += (dpc * ap - f_gap) * arm
            dtq_dom += c_fric * arm * arm
            f_ax_sum += f_ax
            f_rx += f_ax * c
            f_ry += f_ax * s
            if wj and drive == L.DRIVE_TORQUE:
                kf = ap + math.pi * rp * h0  # d f_ax / d p
                kfs[i] = kf
                fas[i] = f_ax
                jac[L.OM, r] -= kf * arm / prm[L.J_SHAFT]
                jac[L.OM, i_pc] += kf * arm / prm[L.J_SHAFT]
                jac[L.OM, L.TH] -= (f_ax * a * c + 2.0 * c_fric * a * a * om * s * c) / prm[
                    L.J_SHAFT
                ]
                de = _ecc_slope(om, ecc[i], prm, f_ref)
                dc = (
                    annular_gap_damping_n_s_m(rp, h0, e + 1e-6, lgap, mu)
                    - annular_gap_damping_n_s_m(rp, h0, e - 1e-6, lgap, mu)
                ) / 2e-6
                dtq_dom += dc * de * om * arm * arm
        if wj:
            jac[i_vb, r] -= (ap - prm[L.A_HOLE]) / prm[L.M_BARREL]
            jac[i_vb, i_pc] += (ap - prm[L.A_HOLE]) / prm[L.M_BARREL]
    return torque, dtq_dom, f_clamp, f_ax_sum, f_rx, f_ry


@njit(cache=True, inline="always")
def _valves(
    prm: np.ndarray,
    ports: bool,
    rho: float,
    nodes: tuple[int, int, int, int, int, int, int, int],
    ps: tuple[float, float, float, float],
    rs: tuple[float, float, float, float],
    sl: tuple[float, float, float, float],
    dy: np.ndarray,
    jac: np.ndarray,
    wj: bool,
) -> float:
    """Charge circuit (``003`` 3.1): case -> accumulator (laminar drain conductance; a
    reservoir at the charge pressure for the ``ports`` test bench), the re-feeding check
    valves accumulator -> lines and the relief valves lines -> accumulator. Returns the
    booked case drain flow. [m3/s]"""
    na, nb, i_pc, i_acc = nodes[0], nodes[1], nodes[2], nodes[3]
    pa, pb, pc, pacc = ps
    r_a, r_b, r_c, r_acc = rs
    s_a, s_b, s_c, s_acc = sl
    cd = prm[L.CD]
    dpl = prm[L.DP_LAM]
    q_ca = prm[L.G_CA] * (pc - pacc)
    # ports load (test bench, 003 Fig. 7): the case drains to a reservoir held at the charge
    # pressure; otherwise to the EHA charge accumulator, which re-feeds the lines.
    nacc = -1 if ports else i_acc
    q_ca = _flow(dy, jac, wj, i_pc, nacc, q_ca, prm[L.G_CA], -1, 0.0, r_c, r_acc, s_c, s_acc)
    if wj and ports:  # the reservoir held at the accumulator state's (charge) pressure
        _dep(jac, i_pc, -1, i_acc, -prm[L.G_CA], r_c, r_acc)
    if not ports:
        crk = prm[L.CV_CRACK]
        ful = prm[L.CV_FULL]
        q1, g1, x1 = _check(pacc - pa, crk, ful, prm[L.CV_AREA], prm[L.CV_LEAK_A], rho, cd, dpl, wj)
        _flow(dy, jac, wj, i_acc, na, q1, g1 + x1, -1, 0.0, r_acc, r_a, s_acc, s_a)
        q2, g2, x2 = _check(pacc - pb, crk, ful, prm[L.CV_AREA], prm[L.CV_LEAK_B], rho, cd, dpl, wj)
        _flow(dy, jac, wj, i_acc, nb, q2, g2 + x2, -1, 0.0, r_acc, r_b, s_acc, s_b)
        # relief valves: the setting is an absolute line pressure (schema), outlet to charge
        rset = prm[L.RV_SET]
        rful = rset + prm[L.RV_FULL]
        q3, g3, x3 = _relief(pa, pacc, rset, rful, prm[L.RV_AREA], rho, cd, dpl, wj)
        _flow(dy, jac, wj, na, i_acc, q3, g3, na, x3, r_a, r_acc, s_a, s_acc)
        q4, g4, x4 = _relief(pb, pacc, rset, rful, prm[L.RV_AREA], rho, cd, dpl, wj)
        _flow(dy, jac, wj, nb, i_acc, q4, g4, nb, x4, r_b, r_acc, s_b, s_acc)
    return q_ca


@njit(cache=True, inline="always")
def _load(
    t: float,
    y: np.ndarray,
    model: CompiledModel,
    rho: float,
    nodes: tuple[int, int, int, int, int, int, int, int],
    ps: tuple[float, float, float, float],
    rs: tuple[float, float, float, float],
    sl: tuple[float, float, float, float],
    dy: np.ndarray,
    jac: np.ndarray,
    wj: bool,
) -> tuple[float, float, float, float]:
    """The load: ``orifice`` (A <-> B, ``002`` eq. 17) or ``actuator`` (double-acting
    cylinder: mass, viscous + Coulomb friction, end stops, external force); ``ports`` books
    nothing here. Returns the rod-velocity flows into lines A and B and the line volumes
    (cylinder chambers included). [m3/s], [m3/s], [m3], [m3]"""
    prm = model.prm
    pt = model.pt
    pv = model.pv
    load = model.load
    na, nb = nodes[0], nodes[1]
    i_pa, i_pb, _, _, _, _, i_xr, i_vr = L.offsets(model.clr.size)
    pa, pb = ps[0], ps[1]
    r_a, r_b = rs[0], rs[1]
    s_a, s_b = sl[0], sl[1]
    cd = prm[L.CD]
    dpl = prm[L.DP_LAM]
    if load == L.LOAD_ORIFICE:
        area, _ = profile_at(pt, pv, t, L.C_ORIF)
        qo, go, _ = _orifice(area, pa - pb, rho, cd, dpl)  # 002 eq. 17 (load orifice)
        _flow(dy, jac, wj, na, nb, qo, go, -1, 0.0, r_a, r_b, s_a, s_b)
    act_a = 0.0
    act_b = 0.0
    vol_a = prm[L.V_LA]
    vol_b = prm[L.V_LB]
    if load == L.LOAD_ACTUATOR:
        xr = y[i_xr]
        vr = y[i_vr]
        aaa = prm[L.ACT_AA]
        abb = prm[L.ACT_AB]
        # cylinder chambers add to the lines: A side from its end of stroke at x = -half stroke
        vol_a += aaa * (prm[L.ACT_HS] + xr)
        vol_b += abb * (prm[L.ACT_HS] - xr)
        act_a = -aaa * vr
        act_b = abb * vr
        force, _ = profile_at(pt, pv, t, L.C_FORCE)
        hs = prm[L.ACT_HS]
        ks = prm[L.ACT_KS]
        eps_x = 1e-4 * hs
        s1, ds1 = _ramp(xr - hs, eps_x)
        s2, ds2 = _ramp(-xr - hs, eps_x)
        vt = 1e-4  # Coulomb friction regularisation velocity (assumed) [m/s]
        th_v = math.tanh(vr / vt)
        m = prm[L.ACT_M]
        dy[i_xr] = vr
        dy[i_vr] = (
            pa * aaa - pb * abb - force - prm[L.ACT_C] * vr - prm[L.ACT_FC] * th_v - ks * (s1 - s2)
        ) / m
        if wj:
            jac[i_pa, i_vr] -= aaa
            jac[i_pb, i_vr] += abb
            jac[i_xr, i_vr] = 1.0
            jac[i_vr, i_pa] = aaa / m
            jac[i_vr, i_pb] = -abb / m
            jac[i_vr, i_xr] = -ks * (ds1 + ds2) / m
            jac[i_vr, i_vr] = -(prm[L.ACT_C] + prm[L.ACT_FC] * (1.0 - th_v * th_v) / vt) / m
    return act_a, act_b, vol_a, vol_b


@njit(cache=True, inline="always")
def _node_pressures(
    prm: np.ndarray,
    load: int,
    n: int,
    k0t: float,
    nodes: tuple[int, int, int, int, int, int, int, int],
    ps: tuple[float, float, float, float],
    rs: tuple[float, float, float, float],
    pa_slope: float,
    pb_slope: float,
    act_a: float,
    act_b: float,
    vol_a: float,
    vol_b: float,
    dy: np.ndarray,
    jac: np.ndarray,
    wj: bool,
) -> None:
    """Capacitances of the circuit nodes: lines A/B (fluid + wall compliance; the profile's
    slopes for the ideal ``ports`` sources), case, and accumulator (polytropic gas volume,
    empty below the precharge). Turns the nodes' net booked inflows into ``dp/dt``."""
    ports = load == L.LOAD_PORTS
    i_pa, i_pb, i_pc, i_acc, _, _, i_xr, i_vr = L.offsets(n)
    pa, pb, pc, pacc = ps
    r_a, r_b, r_c, r_acc = rs
    if ports:
        dy[i_pa] = pa_slope
        dy[i_pb] = pb_slope
        if wj:
            jac[i_pa, :] = 0.0
            jac[i_pb, :] = 0.0
    else:
        ba = _beta(pa, k0t, prm)
        bb = _beta(pb, k0t, prm)
        cap_a = vol_a * (1.0 / ba + 1.0 / prm[L.BETA_WALL])
        cap_b = vol_b * (1.0 / bb + 1.0 / prm[L.BETA_WALL])
        net_a = dy[i_pa]
        net_b = dy[i_pb]
        dy[i_pa] = (net_a / r_a + act_a) / cap_a
        dy[i_pb] = (net_b / r_b + act_b) / cap_b
        if wj:
            for node, net, rn, pn, cn, vn, bn in (
                (i_pa, net_a, r_a, pa, cap_a, vol_a, ba),
                (i_pb, net_b, r_b, pb, cap_b, vol_b, bb),
            ):
                jac[node, :] /= rn * cn
                if load == L.LOAD_ACTUATOR:  # the rod velocity term is not a booked flow
                    jac[node, i_vr] *= rn
                dpn = _dp(pn)
                dbn = (_beta(pn + dpn, k0t, prm) - _beta(pn - dpn, k0t, prm)) / (2.0 * dpn)
                kl = tangent_bulk_modulus_pa(pn, k0t, prm[L.BETA_PC])
                dcap = -vn * dbn / (bn * bn)
                jac[node, node] += -net / (rn * kl * cn) - dy[node] * dcap / cn
            if load == L.LOAD_ACTUATOR:  # line volumes change with the rod position
                jac[i_pa, i_xr] -= dy[i_pa] * prm[L.ACT_AA] / vol_a
                jac[i_pb, i_xr] += dy[i_pb] * prm[L.ACT_AB] / vol_b
    bc = _beta(pc, k0t, prm)
    cap_c = prm[L.V_CASE] / bc
    # accumulator: polytropic gas volume, empty below the precharge (smooth)
    cap_acc = 1.0 if ports else _cap_acc(pacc, k0t, prm)  # ports: a held reservoir, unused
    net_c = dy[i_pc]
    net_acc = dy[i_acc]
    dy[i_pc] = net_c / r_c / cap_c
    dy[i_acc] = 0.0 if ports else net_acc / r_acc / cap_acc
    if wj:
        jac[i_pc, :] /= r_c * cap_c
        dpn = _dp(pc)
        dbn = (_beta(pc + dpn, k0t, prm) - _beta(pc - dpn, k0t, prm)) / (2.0 * dpn)
        kl = tangent_bulk_modulus_pa(pc, k0t, prm[L.BETA_PC])
        jac[i_pc, i_pc] += -net_c / (r_c * kl * cap_c) + dy[i_pc] * dbn / bc
        if ports:
            jac[i_acc, :] = 0.0
        else:
            jac[i_acc, :] /= r_acc * cap_acc
            dpn = _dp(pacc)
            cp = _cap_acc(pacc + dpn, k0t, prm)
            cm = _cap_acc(pacc - dpn, k0t, prm)
            kl = tangent_bulk_modulus_pa(pacc, k0t, prm[L.BETA_PC])
            jac[i_acc, i_acc] += -net_acc / (r_acc * kl * cap_acc) - dy[i_acc] * (cp - cm) / (
                2.0 * dpn * cap_acc
            )


@njit(cache=True, inline="always")
def _barrel(
    th: float,
    y: np.ndarray,
    model: CompiledModel,
    mu: float,
    h: float,
    dh: float,
    f_clamp: float,
    nodes: tuple[int, int, int, int, int, int, int, int],
    ps: tuple[float, float, float, float],
    dy: np.ndarray,
    jac: np.ndarray,
    wj: bool,
) -> None:
    """Barrel axial dynamics (sub-models 6-7): kidney hydrostatic force, chamber clamping
    force, preload spring, linearised film stiffness, squeeze-film damping, contact limit."""
    prm = model.prm
    hs_tab = model.hs_tab
    n = model.clr.size
    ports = model.load == L.LOAD_PORTS
    i_pa, i_pb, i_pc, _, i_xb, i_vb, _, _ = L.offsets(n)
    pa, pb, pc = ps[0], ps[1], ps[2]
    hmin = prm[L.H_MIN]
    r1 = prm[L.R1]
    r2 = prm[L.R2]
    r3 = prm[L.R3]
    r4 = prm[L.R4]
    ka, kb = _hs_coeff(th, hs_tab, n)
    f_hs = ka * (pa - pc) + kb * (pb - pc)
    xb = y[i_xb]
    vb = y[i_vb]
    c_sq = barrel_squeeze_film_damping_n_s_m(mu, h, r1, r2, r3, r4)
    fcont, dfcont = _ramp(hmin - h, 0.05 * hmin)
    mb = prm[L.M_BARREL]
    f_net = (
        f_hs
        - f_clamp
        - prm[L.F_SPRING0]
        - (prm[L.K_SPRING] + prm[L.K_FILM]) * xb
        + prm[L.K_CONTACT] * fcont
        - c_sq * vb
    )
    dy[i_xb] = vb
    dy[i_vb] = f_net / mb
    if wj:
        jac[i_xb, i_vb] = 1.0
        if not ports:
            jac[i_vb, i_pa] += ka / mb
            jac[i_vb, i_pb] += kb / mb
        jac[i_vb, i_pc] -= (ka + kb) / mb
        dka, dkb = _hs_coeff_slope(th, hs_tab, n)
        jac[i_vb, L.TH] += (dka * (pa - pc) + dkb * (pb - pc)) / mb
        jac[i_vb, i_xb] = (
            -(prm[L.K_SPRING] + prm[L.K_FILM])
            - prm[L.K_CONTACT] * dfcont * dh
            + 3.0 * c_sq * vb / h * dh
        ) / mb
        jac[i_vb, i_vb] = -c_sq / mb


@njit(cache=True, inline="always")
def _shaft(
    t: float,
    th: float,
    om: float,
    om_slope: float,
    model: CompiledModel,
    nu: float,
    mu: float,
    h: float,
    dh: float,
    torque: float,
    dtq_dom: float,
    f_ax_sum: float,
    f_rx: float,
    f_ry: float,
    kfs: np.ndarray,
    fas: np.ndarray,
    need_tq: bool,
    i_pc: int,
    i_xb: int,
    dy: np.ndarray,
    jac: np.ndarray,
    wj: bool,
) -> float:
    """Shaft torque and drive: the pistons' torque plus the barrel viscous moment (``003``
    eq. 4, fourth powers) and the SKF bearing friction (``003`` eq. 1-2) under the piston
    loads; the angle and (torque drive) the speed equation. Returns the shaft torque. [N m]"""
    prm = model.prm
    pt = model.pt
    pv = model.pv
    drive = model.drive
    n = model.clr.size
    step = TWO_PI / n
    r1 = prm[L.R1]
    r2 = prm[L.R2]
    r3 = prm[L.R3]
    r4 = prm[L.R4]
    if need_tq:
        m_visc = barrel_viscous_moment_n_m(om, h, mu, r1, r2, r3, r4)  # 003 eq. 4, 4th powers
        dtq_dom += barrel_viscous_moment_n_m(1.0, h, mu, r1, r2, r3, r4)  # linear in the speed
        # bearing friction, SKF model (003 eq. 1-2): the loads the piston thrust puts on the
        # shaft follow the pump type (physics.bearings): a bent axis passes it through the
        # drive flange, a swash plate reacts it and passes only tan(beta) sum F_i to the shaft
        swash = prm[L.SWASH] > 0.5
        if swash:
            f_axial, f_lat = swash_plate_shaft_bearing_loads_n(f_ax_sum, prm[L.TILT])
            f_near = prm[L.BR_NEAR] * f_lat
            f_far = prm[L.BR_FAR] * f_lat
        else:
            f_axial, f_near, f_far = bent_axis_shaft_bearing_loads_n(
                f_ax_sum, f_rx, f_ry, prm[L.TILT], prm[L.PITCH_R], prm[L.BR_SPAN],
                prm[L.BR_OFFSET],
            )  # fmt: skip
        m_bear = _bearings(om, nu, f_near, f_far, f_axial, prm)  # as the motor sees it
        torque += m_visc + m_bear
        if wj and drive == L.DRIVE_TORQUE:
            # bearing torque through its speed and its loads (central differences of the SKF
            # kernels; the loads follow the piston forces)
            dw = 1e-4 * max(abs(om), 1.0)
            dfn = 1e-4 * max(f_near, 1.0)
            dff = 1e-4 * max(f_far, 1.0)
            dfa = 1e-4 * max(abs(f_axial), 1.0)
            bw = (_bearings(om + dw, nu, f_near, f_far, f_axial, prm)
                  - _bearings(om - dw, nu, f_near, f_far, f_axial, prm)) / (2.0 * dw)  # fmt: skip
            bn = (_bearings(om, nu, f_near + dfn, f_far, f_axial, prm)
                  - _bearings(om, nu, f_near - dfn, f_far, f_axial, prm)) / (2.0 * dfn)  # fmt: skip
            bf = (_bearings(om, nu, f_near, f_far + dff, f_axial, prm)
                  - _bearings(om, nu, f_near, f_far - dff, f_axial, prm)) / (2.0 * dff)  # fmt: skip
            ba = (_bearings(om, nu, f_near, f_far, f_axial + dfa, prm)
                  - _bearings(om, nu, f_near, f_far, f_axial - dfa, prm)) / (2.0 * dfa)  # fmt: skip
            dtq_dom += bw
            if swash:  # d f_lat / d F_i = tan(beta) S / sqrt(S^2 + 1); no angle dependence
                br = bn * prm[L.BR_NEAR] + bf * prm[L.BR_FAR]
                gain = br * math.tan(prm[L.TILT]) * f_ax_sum / math.sqrt(f_ax_sum * f_ax_sum + 1.0)
                for i in range(n):
                    jac[L.OM, L.P0 + i] -= gain * kfs[i] / prm[L.J_SHAFT]
                    jac[L.OM, i_pc] += gain * kfs[i] / prm[L.J_SHAFT]
            else:
                # the bearing reactions of physics.bearings.bent_axis_shaft_bearing_loads_n,
                # differentiated: near = (k Ty, sa S (1 + a/L) - k Tx), far = -(k Ty,
                # sa S a/L - k Tx), k = cos(alpha) R / L, T = sum F_i (cos, sin)(phi_i)
                ct = math.cos(prm[L.TILT])
                st = math.sin(prm[L.TILT])
                span = prm[L.BR_SPAN]
                k = ct * prm[L.PITCH_R] / span
                lev = prm[L.BR_OFFSET] / span
                nx = k * f_ry
                ny = st * f_ax_sum * (1.0 + lev) - k * f_rx
                fy = -(st * f_ax_sum * lev - k * f_rx)
                drx = 0.0
                dry = 0.0
                for i in range(n):
                    phi = th + step * i
                    ci = math.cos(phi)
                    si = math.sin(phi)
                    d_near = (nx * k * si + ny * (st * (1.0 + lev) - k * ci)) / f_near
                    d_far = (nx * k * si - fy * (st * lev - k * ci)) / f_far
                    dt_dp = (ba * ct + bn * d_near + bf * d_far) * kfs[i]
                    jac[L.OM, L.P0 + i] -= dt_dp / prm[L.J_SHAFT]
                    jac[L.OM, i_pc] += dt_dp / prm[L.J_SHAFT]
                    drx -= fas[i] * si
                    dry += fas[i] * ci
                # d/d theta at fixed forces: d Tx = drx, d Ty = dry
                dn_th = (nx * k * dry - ny * k * drx) / f_near
                df_th = (nx * k * dry + fy * k * drx) / f_far
                jac[L.OM, L.TH] -= (bn * dn_th + bf * df_th) / prm[L.J_SHAFT]
    else:
        m_visc = 0.0
    dy[L.TH] = om
    if drive == L.DRIVE_TORQUE:
        tm, _ = profile_at(pt, pv, t, L.C_TORQUE)
        dy[L.OM] = (tm - torque) / prm[L.J_SHAFT]
        if wj:
            jac[L.TH, L.OM] = 1.0
            jac[L.OM, L.OM] -= dtq_dom / prm[L.J_SHAFT]
            jac[L.OM, i_xb] += m_visc / h * dh / prm[L.J_SHAFT]
    else:
        dy[L.OM] = om_slope
    return torque


@njit(cache=True, inline="always")
def _hs_coeff(th: float, tab: np.ndarray, n: int) -> tuple[float, float]:
    """Hydrostatic force coefficients at shaft angle ``th``: C1 cubic (Catmull-Rom)
    interpolation of the periodic table, so the barrel force has no slope jumps at the table
    nodes. [m2]"""
    m = tab.shape[0] - 1
    pitch = TWO_PI / n
    x = (th / pitch - math.floor(th / pitch)) * m
    k = min(int(x), m - 1)
    f = x - k
    km = (k - 1) % m
    kp = k + 1
    kpp = (k + 2) % m
    f2 = f * f
    f3 = f2 * f
    w0 = -0.5 * f3 + f2 - 0.5 * f
    w1 = 1.5 * f3 - 2.5 * f2 + 1.0
    w2 = -1.5 * f3 + 2.0 * f2 + 0.5 * f
    w3 = 0.5 * f3 - 0.5 * f2
    return (
        w0 * tab[km, 0] + w1 * tab[k, 0] + w2 * tab[kp, 0] + w3 * tab[kpp, 0],
        w0 * tab[km, 1] + w1 * tab[k, 1] + w2 * tab[kp, 1] + w3 * tab[kpp, 1],
    )


@njit(cache=True, inline="always")
def _hs_coeff_slope(th: float, tab: np.ndarray, n: int) -> tuple[float, float]:
    """Shaft-angle derivative of :func:`_hs_coeff` (derivative of the same Catmull-Rom
    interpolant). [m2/rad]"""
    m = tab.shape[0] - 1
    pitch = TWO_PI / n
    x = (th / pitch - math.floor(th / pitch)) * m
    k = min(int(x), m - 1)
    f = x - k
    km = (k - 1) % m
    kp = k + 1
    kpp = (k + 2) % m
    f2 = f * f
    w0 = -1.5 * f2 + 2.0 * f - 0.5
    w1 = 4.5 * f2 - 5.0 * f
    w2 = -4.5 * f2 + 4.0 * f + 0.5
    w3 = 1.5 * f2 - f
    sc = m / pitch
    return (
        sc * (w0 * tab[km, 0] + w1 * tab[k, 0] + w2 * tab[kp, 0] + w3 * tab[kpp, 0]),
        sc * (w0 * tab[km, 1] + w1 * tab[k, 1] + w2 * tab[kp, 1] + w3 * tab[kpp, 1]),
    )


def hydrostatic_table(prm: np.ndarray, n: int, points: int = 128) -> np.ndarray:
    """Tabulate ``physics.barrel.barrel_hydrostatic_force_n`` per unit gauge pressure of port A
    and port B over one piston pitch (the force is linear in the gauge pressures and periodic
    in the shaft angle with period ``2 pi / n``); shape ``(points + 1, 2)``. [m2]"""
    th = np.linspace(0.0, TWO_PI / n, points + 1)
    args = (prm[L.KIDNEY_ANG], prm[L.A_HOLE], th, prm[L.R1], prm[L.R2], prm[L.R3], prm[L.R4], n)
    ka = barrel_hydrostatic_force_n(0.0, 1.0, 0.0, *args)
    kb = barrel_hydrostatic_force_n(0.0, 0.0, 1.0, *args)
    return np.ascontiguousarray(np.stack([ka, kb], axis=1), dtype=np.float64)


@njit(cache=True, inline="always")
def _slot(phi: float, s0: float, s1: float, prm: np.ndarray, wj: bool) -> tuple[float, float]:
    """Kidney-slot opening area and its angle derivative (central difference). [m2], [m2/rad]"""
    w = prm[L.PORT_W]
    g = prm[L.GROOVE_ANG]
    full = prm[L.SLOT_AREA]
    ag = prm[L.GROOVE_AREA]
    # far from the slot (beyond its ends, the port width and the groove) the opening is zero:
    # skip the kernel (half of all calls)
    centre = 0.5 * (s0 + s1)
    u = phi - centre + math.pi
    dist = abs(u - TWO_PI * math.floor(u / TWO_PI) - math.pi)  # wrapped, no fmod call
    if dist > 0.5 * (s1 - s0) + 0.5 * w + g + 1e-3:
        return 0.0, 0.0
    area = kidney_slot_area_m2(phi, s0, s1, w, full, g, ag)
    if not wj:
        return area, 0.0
    d = 1e-6
    up = kidney_slot_area_m2(phi + d, s0, s1, w, full, g, ag)
    dn = kidney_slot_area_m2(phi - d, s0, s1, w, full, g, ag)
    return area, (up - dn) / (2.0 * d)


@njit(cache=True, inline="always")
def _check(
    dp: float,
    crack: float,
    full: float,
    area: float,
    leak: float,
    rho: float,
    cd: float,
    dpl: float,
    wj: bool,
) -> tuple[float, float, float]:
    """Re-feeding check valve (physics.components opening and area, orifice law): flow and
    its derivatives w.r.t. the flow pressure difference and the opening pressure difference
    (central difference of the opening; only for the Jacobian, ``wj``, else zeros). [m3/s],
    [m3/(s Pa)], [m3/(s Pa)]"""
    w = 0.25 * (full - crack)
    a = check_valve_area_m2(check_valve_opening(dp, crack, full, w), area, leak)
    if not wj:
        q0: float = orifice_flow_m3_s(a, dp, rho, cd, dpl)
        return q0, 0.0, 0.0
    q, dq, dqa = _orifice(a, dp, rho, cd, dpl)
    d = 1e-3 * (full - crack)
    up = check_valve_area_m2(check_valve_opening(dp + d, crack, full, w), area, leak)
    dn = check_valve_area_m2(check_valve_opening(dp - d, crack, full, w), area, leak)
    return q, dq, dqa * (up - dn) / (2.0 * d)


@njit(cache=True, inline="always")
def _relief(
    p: float,
    p_out: float,
    setting: float,
    full: float,
    area: float,
    rho: float,
    cd: float,
    dpl: float,
    wj: bool,
) -> tuple[float, float, float]:
    """Relief valve on an absolute setting (physics.components opening, orifice law) to an
    outlet at ``p_out``: flow, d q / d(p - p_out), d q / d p through the opening (the slopes
    only for the Jacobian, ``wj``, else zeros). [m3/s], [m3/(s Pa)], [m3/(s Pa)]"""
    w = 0.25 * (full - setting)
    a = area * relief_valve_opening(p, 0.0, setting, full, w)
    if not wj:
        q0: float = orifice_flow_m3_s(a, p - p_out, rho, cd, dpl)
        return q0, 0.0, 0.0
    q, dq, dqa = _orifice(a, p - p_out, rho, cd, dpl)
    d = 1e-3 * (full - setting)
    up = area * relief_valve_opening(p + d, 0.0, setting, full, w)
    dn = area * relief_valve_opening(p - d, 0.0, setting, full, w)
    return q, dq, dqa * (up - dn) / (2.0 * d)


@njit(cache=True, inline="always")
def _rho_ratio(p: float, k0t: float, prm: np.ndarray) -> float:
    """Liquid density at ``p`` over its density at atmospheric pressure (same temperature),
    ``physics.fluid.liquid_density_ratio``; ``k0t`` from ``bulk_modulus_at_temperature_pa``. [-]"""
    r: float = liquid_density_ratio(p, prm[L.P_ATM], k0t, prm[L.BETA_PC])
    return r


@njit(cache=True, inline="always")
def _ramp(x: float, eps: float) -> tuple[float, float]:
    """``physics._smooth.smooth_positive`` and its slope. [unit of x], [-]"""
    v: float = smooth_positive(x, eps)
    d: float = smooth_positive_slope(x, eps)
    return v, d


@njit(cache=True, inline="always")
def _orifice(
    area: float, dp: float, rho: float, cd: float, dpl: float
) -> tuple[float, float, float]:
    """Orifice flow (``physics.orifices``, ``002`` eq. 17 regularised) with its slopes
    ``dq/d dp`` and ``dq/d area`` (the law is linear in the area). [m3/s], [m3/(s Pa)], [m/s]"""
    q: float = orifice_flow_m3_s(area, dp, rho, cd, dpl)
    g: float = orifice_flow_slope_m3_s_pa(area, dp, rho, cd, dpl)
    qa: float = orifice_flow_m3_s(1.0, dp, rho, cd, dpl)
    return q, g, qa


@njit(cache=True, inline="always")
def _orifice_at(
    area: float, darea: float, dp: float, rho: float, cd: float, dpl: float, wj: bool
) -> tuple[float, float, float]:
    """:func:`_orifice` where only what is used is evaluated: no flow through a closed slot
    (``area = 0`` with no slope: the law is linear in the area, so every term is zero), and
    the slopes only for the Jacobian. [m3/s], [m3/(s Pa)], [m/s]"""
    if area == 0.0 and darea == 0.0:
        return 0.0, 0.0, 0.0
    if not wj:
        q: float = orifice_flow_m3_s(area, dp, rho, cd, dpl)
        return q, 0.0, 0.0
    return _orifice(area, dp, rho, cd, dpl)


@njit(cache=True, inline="always")
def _dp(p: float) -> float:
    """Pressure step of the central differences of the capacitance laws. [Pa]"""
    return 1e-5 * max(abs(p), 1e5)


@njit(cache=True, inline="always")
def _cap_acc(p: float, k0t: float, prm: np.ndarray) -> float:
    """Capacitance of the accumulator node: port fluid volume + polytropic gas volume, empty
    below the precharge (smooth; ``physics.components.accumulator_capacitance_m3_pa``). [m3/Pa]"""
    p0 = prm[L.ACC_P0]
    c: float = prm[L.ACC_VP] / _beta(p, k0t, prm) + accumulator_capacitance_m3_pa(
        p, p0, prm[L.ACC_VG], prm[L.ACC_N], 0.02 * p0
    )
    return c


@njit(cache=True, inline="always")
def _beta(p: float, k0t: float, prm: np.ndarray) -> float:
    """Effective bulk modulus at ``p`` (``physics.fluid.effective_bulk_modulus_pa`` of the
    tangent modulus ``tangent_bulk_modulus_pa``). [Pa]"""
    kl = tangent_bulk_modulus_pa(p, k0t, prm[L.BETA_PC])
    b: float = effective_bulk_modulus_pa(p, kl, prm[L.AIR_X], prm[L.P_ATM], prm[L.AIR_N])
    return b


@njit(cache=True)
def _bearings(
    om: float, nu: float, f_near: float, f_far: float, f_axial: float, prm: np.ndarray
) -> float:
    """Friction torque of all shaft bearings on the shaft (the near one takes the axial load,
    the far one(s) ``f_far`` each), as the motor sees it (positive opposes positive speed).
    [N m]"""
    m: float = prm[L.BR_MULT] * (
        _bearing(om, nu, f_near, f_axial, prm)
        + (prm[L.BR_N] - 1.0) * _bearing(om, nu, f_far, 0.0, prm)
    )
    return -m


@njit(cache=True, inline="always")
def _ecc_slope(om: float, ecc0: float, prm: np.ndarray, f_ref: float) -> float:
    """d eccentricity / d speed of ``physics.gaps.piston_eccentricity_ratio`` (central
    difference). [s/rad]"""
    d = 1e-4 * max(abs(om), 1.0)
    up = piston_eccentricity_ratio(
        om + d, prm[L.M_PISTON], prm[L.PITCH_R], ecc0, prm[L.ECC_MAX], f_ref
    )
    dn = piston_eccentricity_ratio(
        om - d, prm[L.M_PISTON], prm[L.PITCH_R], ecc0, prm[L.ECC_MAX], f_ref
    )
    r: float = (up - dn) / (2.0 * d)
    return r


@njit(cache=True)
def _bearing(om: float, nu: float, fr: float, fa: float, prm: np.ndarray) -> float:
    """Signed SKF friction torque of one bearing on the shaft (physics.bearings). [N m]"""
    kind = int(prm[L.BR_KIND])
    args = (
        prm[L.BR_C0],
        prm[L.BR_Y],
        prm[L.BR_R1],
        prm[L.BR_R2],
        prm[L.BR_R3],
        prm[L.BR_S1],
        prm[L.BR_S2],
        prm[L.BR_S3],
        prm[L.EPS_OM],
    )
    if kind == 0:
        m_rr, g_sl = deep_groove_ball_moments_n_m(om, nu, fr, fa, prm[L.BR_DM], *args)
    elif kind == 1:
        m_rr, g_sl = angular_contact_ball_moments_n_m(om, nu, fr, fa, prm[L.BR_DM], *args)
    else:
        m_rr, g_sl = tapered_roller_moments_n_m(om, nu, fr, fa, prm[L.BR_DM], *args)
    torque: float = skf_friction_torque_n_m(
        om,
        nu,
        m_rr,
        g_sl,
        prm[L.BR_D],
        prm[L.BR_DO],
        prm[L.BR_KRS],
        prm[L.BR_KZ],
        prm[L.BR_MUBL],
        prm[L.BR_MUEHL],
        prm[L.EPS_OM],
    )
    return torque
