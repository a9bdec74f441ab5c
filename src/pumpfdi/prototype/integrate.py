"""Compiled stiff integrator: the Rosenbrock-W method ROS34PW2 with step-size control.

Why this method (measured, see benchmarks/RESULTS.md "Simulator"): the pump model is strongly
stiff (chamber/slot eigenvalues about 1e7 1/s, barrel squeeze film about 2e7 1/s, line decay
down to about 10 1/s) and is forced at the piston-passing frequency, so a one-step, linearly
implicit method that needs no Newton iteration and re-factorises a small dense matrix each step
is the cheapest robust choice. ROS34PW2 (Rang & Angermann 2005) is L-stable, stiffly accurate, of
order 3 with an embedded order-2 solution for the error estimate, and is a *W-method*: it keeps
its order with an approximate Jacobian, which the analytic Jacobian of
:mod:`pumpfdi.prototype.rhs` is (capacitance derivatives are dropped). Everything (RHS,
Jacobian, LU, step control, dense output) runs inside numba, with no Python call per step.

Dense output between accepted steps, at the requested sample times: cubic Hermite for the
non-stiff components, linear for the components that are stiff over the step (:func:`_dense`:
a stiff chamber pressure's end-point derivative carries no information about its path); the
algebraic outputs are evaluated at the interpolated states.

References
----------
.. [1] J. Rang and L. Angermann, "New Rosenbrock W-methods of order 3 for partial differential
   algebraic equations of index 1," *BIT Numer. Math.*, vol. 45, pp. 761-787, 2005,
   doi: 10.1007/s10543-005-0035-y.
.. [2] E. Hairer and G. Wanner, *Solving Ordinary Differential Equations II*, 2nd ed.,
   Springer, 1996, sec. IV.7 (transformed Rosenbrock formulation), doi: 10.1007/978-3-642-05221-7.
.. [3] E. Hairer, S. P. Norsett and G. Wanner, *Solving Ordinary Differential Equations I*, 2nd
   ed., Springer, 1993, sec. II.4 (automatic step size control: ``facmax = 1`` right after a
   rejected step), doi: 10.1007/978-3-540-78862-1.
"""

from __future__ import annotations

import math
from typing import Final, NamedTuple

import numpy as np
from numba import njit

from pumpfdi.prototype import layout as L
from pumpfdi.prototype.layout import N_OUT, CompiledModel
from pumpfdi.prototype.rhs import evaluate_at

# ROS34PW2 coefficients in the classical form [1] (alpha_ij, gamma_ij, b, b_hat).
_GAMMA: Final = 4.3586652150845900e-01
_ALPHA = np.array(
    [
        [0.0, 0.0, 0.0, 0.0],
        [8.7173304301691801e-01, 0.0, 0.0, 0.0],
        [8.4457060015369423e-01, -1.1299064236484185e-01, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ]
)
_GAM = np.array(
    [
        [_GAMMA, 0.0, 0.0, 0.0],
        [-8.7173304301691801e-01, _GAMMA, 0.0, 0.0],
        [-9.0338057013044082e-01, 5.4180672388095326e-02, _GAMMA, 0.0],
        [2.4212380706095346e-01, -1.2232505839045147e00, 5.4526025533510214e-01, _GAMMA],
    ]
)
_B = np.array([2.4212380706095346e-01, -1.2232505839045147e00, 1.5452602553351020e00, _GAMMA])
_BHAT = np.array([3.7810903145819369e-01, -9.6042292212423178e-02, 0.5, 2.1793326075422950e-01])


def transformed_coefficients() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """Coefficients of the transformed formulation [2]: ``A = alpha Gamma^-1``,
    ``C = diag(1/gamma) - Gamma^-1``, ``m = b Gamma^-1``, ``e = (b - b_hat) Gamma^-1``,
    stage times ``c = sum_j alpha_ij``.

    Returns
    -------
    tuple
        ``(A, C, m, e, gamma)`` with ``c`` folded into row sums of ``alpha``.
    """
    ginv = np.linalg.inv(_GAM)
    a = _ALPHA @ ginv
    c = np.diag(1.0 / np.diag(_GAM)) - ginv
    m = _B @ ginv
    e = (_B - _BHAT) @ ginv
    return a, c, m, e, _GAMMA


TA, TC, TM, TE, GAMMA = transformed_coefficients()
STAGE_T = _ALPHA.sum(axis=1)


class Stepper(NamedTuple):
    """Tolerances, step limits and method coefficients of :func:`integrate` (one argument).

    Attributes
    ----------
    rtol, atol : ndarray
        Relative [-] and absolute [state units] tolerance per state.
    h_max : float
        Largest step. [s]
    max_angle_step : float
        Largest shaft-angle advance per step. [rad]
    kinks : ndarray
        Sorted shaft angles where a step must end (``model.slot_kinks_rad``). [rad]
    coef_a, coef_c, coef_m, coef_e, stage_t : ndarray
        Transformed ROS34PW2 coefficients (:func:`transformed_coefficients`). [-]
    gamma : float
        Diagonal coefficient of the method. [-]
    limits : ndarray
        ``[max steps, max |speed|, max |pressure|]``. [-], [rad/s], [Pa]
    diff_ref : ndarray
        Int, shape ``(n_states, 2)``: two reference states per state (a chamber's two ports;
        unused where ``diff_rtol`` is 0). [-]
    diff_rtol : ndarray
        Relative tolerance on each state's distance to the nearer of its references at the
        step's end, applied where the state is not stiff over the step (:func:`integrate`). [-]
    """

    rtol: np.ndarray
    atol: np.ndarray
    h_max: float
    max_angle_step: float
    kinks: np.ndarray
    coef_a: np.ndarray
    coef_c: np.ndarray
    coef_m: np.ndarray
    coef_e: np.ndarray
    stage_t: np.ndarray
    gamma: float
    limits: np.ndarray
    diff_ref: np.ndarray
    diff_rtol: np.ndarray
    flow_rtol: np.ndarray


def stepper(
    rtol: np.ndarray,
    atol: np.ndarray,
    h_max: float,
    max_angle_step: float,
    kinks: np.ndarray,
    limits: np.ndarray,
    diff_ref: np.ndarray | None = None,
    diff_rtol: np.ndarray | None = None,
    flow_rtol: np.ndarray | None = None,
) -> Stepper:
    """A :class:`Stepper` with the ROS34PW2 coefficients of this module (no difference
    tolerance unless ``diff_ref`` and ``diff_rtol`` are given, no flow-referred chamber
    tolerance unless ``flow_rtol`` is)."""
    if diff_ref is None or diff_rtol is None:
        diff_ref = np.full((rtol.size, 2), -1, dtype=np.int64)
        diff_rtol = np.zeros(rtol.size)
    if flow_rtol is None:
        flow_rtol = np.zeros(rtol.size)
    return Stepper(rtol, atol, float(h_max), float(max_angle_step), kinks, TA, TC, TM, TE,
                   STAGE_T, float(GAMMA), limits, np.ascontiguousarray(diff_ref, np.int64),
                   np.ascontiguousarray(diff_rtol, np.float64),
                   np.ascontiguousarray(flow_rtol, np.float64))  # fmt: skip


@njit(cache=True)
def _lu(a: np.ndarray, piv: np.ndarray) -> bool:
    """In-place LU factorisation with partial pivoting; False if singular."""
    n = a.shape[0]
    for k in range(n):
        p = k
        big = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > big:
                big = abs(a[i, k])
                p = i
        if big == 0.0 or not math.isfinite(big):
            return False
        piv[k] = p
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            f = a[i, k] * inv
            if f != 0.0:
                a[i, k] = f
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]
            else:
                a[i, k] = 0.0
    return True


@njit(cache=True)
def _solve(a: np.ndarray, piv: np.ndarray, b: np.ndarray) -> None:
    """Solve ``LU x = b`` in place (factors from :func:`_lu`)."""
    n = a.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= a[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= a[i, j] * b[j]
        b[i] = s / a[i, i]


@njit(cache=True)
def _factor(
    w: np.ndarray, nc: int, d: np.ndarray, sch: np.ndarray, piv: np.ndarray, oth: np.ndarray
) -> bool:
    """Factorise ``W`` exploiting its arrow structure (chambers + circuit).

    The chamber rows ``2 .. 2+nc-1`` of ``W`` couple only to themselves (diagonal) and to the
    circuit states (ports, case, barrel, shaft); the circuit block is small and dense. With
    ``D = diag(W_cc)`` the Schur complement ``S = W_oo - W_oc D^-1 W_co`` is LU-factorised;
    ``oth`` lists the circuit-state slots; ``d`` receives ``1 / diag(W_cc)``. False if singular.
    """
    no = oth.size
    for i in range(nc):
        di = w[2 + i, 2 + i]
        if di == 0.0 or not math.isfinite(di):
            return False
        d[i] = 1.0 / di  # stored inverted: multiplications in the loops below
    for k in range(no):
        rk = oth[k]
        for m in range(no):
            sch[k, m] = w[rk, oth[m]]
        for i in range(nc):
            c = w[rk, 2 + i]
            if c != 0.0:  # most circuit rows do not see the chambers
                c *= d[i]
                for m in range(no):
                    sch[k, m] -= c * w[2 + i, oth[m]]
    return _lu(sch, piv)


@njit(cache=True)
def _block_solve(
    w: np.ndarray,
    nc: int,
    d: np.ndarray,
    sch: np.ndarray,
    piv: np.ndarray,
    oth: np.ndarray,
    b: np.ndarray,
    tmp: np.ndarray,
) -> None:
    """Solve ``W x = b`` in place with the factors of :func:`_factor`."""
    no = oth.size
    for k in range(no):
        rk = oth[k]
        acc = b[rk]
        for i in range(nc):
            acc -= w[rk, 2 + i] * b[2 + i] * d[i]
        tmp[k] = acc
    _solve(sch, piv, tmp)
    for i in range(nc):
        r = 2 + i
        acc = b[r]
        for k in range(no):
            acc -= w[r, oth[k]] * tmp[k]
        b[r] = acc * d[i]
    for k in range(no):
        b[oth[k]] = tmp[k]


@njit(cache=True)
def _dense(
    y0: np.ndarray,
    f0: np.ndarray,
    s0: np.ndarray,
    y1: np.ndarray,
    f1: np.ndarray,
    s1: np.ndarray,
    dt: float,
    x: float,
    out: np.ndarray,
) -> None:
    """Dense output at ``t0 + x dt`` between two accepted steps, component by component.

    A component that is stiff at either end of the step (``|J_ii| dt > 1``; ``s0``/``s1`` hold
    ``|J_ii|`` there) is interpolated linearly; the others by the cubic Hermite interpolant of
    their end values and end slopes ``dt f``.

    Why: a chamber pressure with an open slot is a stiff state (``J_ii`` about -1e7 1/s) that
    sits on its quasi-static value; its end-point derivative ``f = J_ii (y - y_qs)`` multiplies
    the step's small distance from that value by ``|J_ii| dt`` (1e2 or more) and says nothing
    about how the quasi-static value moves, so a Hermite interpolant through it swings far
    outside the step's end values. The sampled port flow, an orifice law of the 10-100 kPa
    chamber-to-port pressure difference, then carried spurious spikes: with Hermite output the
    ``preflight`` flow ripple was 2.5-5x and the volumetric efficiency 2-5 % off their
    converged values at the default tolerance (issue 10, item 2; a monotone-limited Hermite
    was tried and was still 2.4x off). Linear interpolation of the quasi-static value is
    second order in the step; the non-stiff states (angle, speed, closed chambers, lines) keep
    the third-order Hermite output.
    """
    h00 = (1.0 + 2.0 * x) * (1.0 - x) ** 2
    h10 = x * (1.0 - x) ** 2
    h01 = x * x * (3.0 - 2.0 * x)
    h11 = x * x * (x - 1.0)
    for i in range(y0.size):
        if max(s0[i], s1[i]) * dt > 1.0:
            out[i] = (1.0 - x) * y0[i] + x * y1[i]
        else:
            out[i] = h00 * y0[i] + h10 * dt * f0[i] + h01 * y1[i] + h11 * dt * f1[i]


@njit(cache=True)
def _to_next_kink(theta: float, om: float, kinks: np.ndarray) -> float:
    """Angle to travel (> 0) to the next breakpoint in the direction of rotation. [rad]"""
    two_pi = 2.0 * math.pi
    x = theta % two_pi
    k = kinks.size
    eps = 1e-9
    if om > 0.0:
        for i in range(k):
            if kinks[i] > x + eps:
                return float(kinks[i] - x + eps)
        return float(kinks[0] + two_pi - x + eps)
    for i in range(k - 1, -1, -1):
        if kinks[i] < x - eps:
            return float(x - kinks[i] + eps)
    return float(x + two_pi - kinks[k - 1] + eps)


@njit(cache=True, inline="always")
def _flow_scale(
    frtol: float, qref: float, jii: float, cap: float, dist: float, groove: float, om: float
) -> float:
    """Flow-referred error scale of a chamber pressure (benchmarks/RESULTS.md "Branch rtf5").

    A chamber's pressure error ``e`` changes the flow it drives through its openings by
    ``g e``, ``g = |J_ii| C`` (``C = V / K_e``, ``J_ii`` its diagonal Jacobian entry: the
    linearised conductance of its slot, groove and gap over its capacitance); that flow error
    is held to ``frtol`` times ``qref``, one piston's peak displacement flow ``A_p a |omega|``:
    ``frtol qref / g``. That alone would loosen a sealed chamber without bound (``g -> 0``:
    only the gap), whose error is not driven off but carried into the next port (Branch rtf4,
    item 2; with no such bound the sweep put swash-9-71cc 30 MPa outside), so the scale is at
    most the end-state distance bound ``dist`` (``chamber_difference_factor x rtol`` x the
    distance to the nearer port) times ``1 + |J_ii| T_g``: the fraction of the error the
    chamber's opening damps before it opens further, over ``T_g = groove / |omega|``, the time
    of one relief-groove passage. (Assumed: that the carried error decays over at most one
    groove passage; the window is the geometry's, no pump-specific constant; measured by the
    tolerance sweep only.) The result is never below the distance term (the caller takes the
    larger). [Pa]
    """
    g = jii * cap
    tg = groove / om if om > 0.0 else 0.0
    bound = dist * (1.0 + jii * tg)
    if g <= 0.0:
        return dist
    return min(frtol * qref / g, bound)


@njit(cache=True)
def integrate(
    t0: float,
    t1: float,
    y: np.ndarray,
    h: float,
    model: CompiledModel,
    cfg: Stepper,
    ts: np.ndarray,
    ys: np.ndarray,
    outs: np.ndarray,
    stats: np.ndarray,
) -> float:
    """Advance ``y`` (in place) from ``t0`` to ``t1``; fill samples at ``ts`` in (t0, t1].

    ``model``: the compiled model (:class:`pumpfdi.prototype.layout.CompiledModel`);
    ``cfg``: tolerances, step limits and method coefficients (:class:`Stepper`).
    ``ts``: sample times (strictly inside ``(t0, t1]``, increasing); ``ys``/``outs``: their
    states and algebraic outputs. ``stats`` (length 9) accumulates ``[steps, rejected, rhs
    calls, status, state index, state value, last step size, error-limiting state, time]``;
    status 0 =
    ok, 1 = step size underflow, 2 = non-finite state, 3 = singular matrix, 4 = step cap
    reached, 5 = a state left the physical envelope (index and value in ``stats[4:6]``).
    ``cfg.limits``: ``[max steps (accepted + rejected), max |shaft speed|, max |pressure|]``
    (issue 14: a runaway stops with a reason instead of integrating for minutes).
    Returns the step size to continue with. [s]
    """
    rtol = cfg.rtol
    atol = cfg.atol
    h_max = cfg.h_max
    max_angle_step = cfg.max_angle_step
    kinks = cfg.kinks
    coef_a = cfg.coef_a
    coef_c = cfg.coef_c
    coef_m = cfg.coef_m
    coef_e = cfg.coef_e
    stage_t = cfg.stage_t
    gamma = cfg.gamma
    limits = cfg.limits
    diff_ref = cfg.diff_ref
    diff_rtol = cfg.diff_rtol
    flow_rtol = cfg.flow_rtol
    use_flow = flow_rtol.size > 0 and flow_rtol.max() > 0.0
    groove = model.prm[L.GROOVE_ANG]
    clr = model.clr
    ns = y.size
    s = coef_m.size
    f0 = np.empty(ns)
    jac = np.empty((ns, ns))
    w = np.empty((ns, ns))
    nc = clr.size
    oth = np.empty(ns - nc, dtype=np.int64)
    oth[0] = 0
    oth[1] = 1
    for k in range(2 + nc, ns):
        oth[k - nc] = k
    no = oth.size
    piv = np.zeros(no, dtype=np.int64)
    dgl = np.empty(nc)
    sch = np.empty((no, no))
    tmp = np.empty(no)
    u = np.empty((s, ns))
    yi = np.empty(ns)
    fi = np.empty(ns)
    rhs = np.empty(ns)
    ynew = np.empty(ns)
    ev = np.empty(ns)  # embedded error estimate of the step
    yprev = y.copy()
    fprev = np.empty(ns)
    sprev = np.empty(ns)  # |J_ii| at the previous / current accepted point (dense output)
    snow = np.empty(ns)
    dummy = np.empty(0)
    out = np.empty(N_OUT)
    t = t0
    capn = np.zeros(nc)  # chamber capacitances at the step's start (flow-referred scale)
    capw = capn if use_flow else dummy
    # one piston's peak displacement flow A_p a |omega| (dy[TH] = omega): the flow reference
    qpk = model.prm[L.A_P] * model.prm[L.STROKE]
    evaluate_at(t, y, model, fprev, jac, dummy, True, capw)
    stats[2] += 1
    qref = qpk * abs(fprev[0])
    f0[:] = fprev
    for i in range(ns):
        snow[i] = abs(jac[i, i])
    sprev[:] = snow
    tprev = t
    k_out = 0
    n_out = ts.size
    while True:
        # emit samples in (tprev, t]
        while k_out < n_out and ts[k_out] <= t + 1e-12:
            dt = t - tprev
            if dt <= 0.0:
                yi[:] = y
            else:
                _dense(yprev, fprev, sprev, y, f0, snow, dt, (ts[k_out] - tprev) / dt, yi)
            ys[k_out, :] = yi
            evaluate_at(ts[k_out], yi, model, fi, jac, out, False, dummy)
            outs[k_out, :] = out
            stats[2] += 1
            k_out += 1
        if t >= t1:
            break
        # step-size limits: physics guard (angle per step), user maximum, and breakpoints:
        # steps end on the shaft angles where a slot opening has a kink (a port edge meets a
        # slot or groove edge), so no step straddles a derivative discontinuity.
        om_s = f0[0]
        om = abs(om_s)
        hh = min(h, h_max)
        limited = False
        if om > 0.0 and max_angle_step > 0.0 and max_angle_step / om < hh:
            hh = max_angle_step / om
            limited = True
        if om > 1e-9 and kinks.size > 0:
            da = _to_next_kink(y[0], om_s, kinks)
            if da / om < hh:
                hh = da / om
                limited = True
        # the last step lands exactly on t1 (no sliver steps from rounding)
        if t + hh >= t1 - 1e-12 * max(1.0, abs(t1)):
            hh = t1 - t
            limited = True
        accepted = False
        retried = False  # a rejected attempt of this step before
        while not accepted:
            last = t + hh >= t1
            if hh < 1e-14 and not last:
                stats[3] = 1
                return hh
            if stats[0] + stats[1] >= limits[0]:
                stats[3] = 4
                stats[6] = hh
                return hh
            for i in range(ns):
                for j in range(ns):
                    w[i, j] = -jac[i, j]
                w[i, i] += 1.0 / (gamma * hh)
            if not _factor(w, nc, dgl, sch, piv, oth):
                stats[3] = 3
                return hh
            for st in range(s):
                if st == 0:
                    rhs[:] = f0
                else:
                    for i in range(ns):
                        acc = y[i]
                        for j in range(st):
                            acc += coef_a[st, j] * u[j, i]
                        yi[i] = acc
                    evaluate_at(t + stage_t[st] * hh, yi, model, fi, jac, dummy, False, dummy)
                    stats[2] += 1
                    for i in range(ns):
                        acc = fi[i]
                        for j in range(st):
                            acc += coef_c[st, j] * u[j, i] / hh
                        rhs[i] = acc
                _block_solve(w, nc, dgl, sch, piv, oth, rhs, tmp)
                u[st, :] = rhs
            err = 0.0
            emax = -1.0
            finite = True
            for i in range(ns):
                yn = y[i]
                ei = 0.0
                for j in range(s):
                    yn += coef_m[j] * u[j, i]
                    ei += coef_e[j] * u[j, i]
                ynew[i] = yn
                ev[i] = ei
                if not math.isfinite(yn):
                    finite = False
            for i in range(ns):  # after the loop above: the norm reads other states' ynew
                yn = ynew[i]
                ei = ev[i]
                sc = atol[i] + rtol[i] * max(abs(y[i]), abs(yn))
                if diff_rtol[i] > 0.0:
                    # distance to the nearer reference (a chamber: to the nearer port), at most
                    # half the references' own difference (a diverging state must not loosen
                    # its own tolerance), weighted by 1 / (1 + |J_ii| h): it acts only where the
                    # state is not stiff over the step (a chamber crossing the dead zone; for a
                    # chamber open to a slot the looser scale let the step go unstable, measured).
                    # The distance of the step's END state, whose error ``ei`` is: a sealed
                    # chamber carries its error undamped to the port it meets, so a step
                    # approaching a port must be held to the distance it arrives at, not the
                    # larger one it left (the larger of the two let swash-10's pre-compression
                    # overshoot at 30 MPa off by 2.4 % in q_a_ripple; benchmarks/RESULTS.md,
                    # "Branch rtf4")
                    r0 = diff_ref[i, 0]
                    r1 = diff_ref[i, 1]
                    d1 = min(abs(yn - ynew[r0]), abs(yn - ynew[r1]),
                             0.5 * abs(ynew[r0] - ynew[r1]))  # fmt: skip
                    dterm = diff_rtol[i] * d1 / (1.0 + snow[i] * hh)
                    if flow_rtol[i] > 0.0:
                        dterm = max(dterm, _flow_scale(flow_rtol[i], qref, snow[i],
                                                       capn[i - L.P0], diff_rtol[i] * d1,
                                                       groove, om))  # fmt: skip
                    sc += dterm
                ri = (ei / sc) ** 2
                err += ri
                if ri > emax:
                    emax = ri
                    stats[7] = i
            err = math.sqrt(err / ns)
            if not finite or not math.isfinite(err):
                err = 1e10
            fac = 0.8 * (max(err, 1e-10)) ** (-1.0 / 3.0)
            if err <= 1.0:
                accepted = True
                yprev[:] = y
                fprev[:] = f0
                sprev[:] = snow
                tprev = t
                t = t1 if last else t + hh
                y[:] = ynew
                stats[0] += 1
                if retried:
                    # no growth right after a rejection ([3] sec. II.4, after Shampine & Watts
                    # 1979): the error grows along the sealed dead-zone stretch, so the
                    # controller's proposal after an accepted step was rejected every second
                    # time; 37 % fewer rejections on the RTF case (benchmarks/RESULTS.md, "Branch
                    # rtf4")
                    fac = min(fac, 1.0)
                if not (limited and fac >= 1.0):
                    h = hh * min(4.0, max(0.2, fac))
            else:
                stats[1] += 1
                retried = True
                hh = hh * min(0.9, max(0.1, fac))
        evaluate_at(t, y, model, f0, jac, dummy, True, capw)
        stats[2] += 1
        qref = qpk * abs(f0[0])
        for i in range(ns):
            snow[i] = abs(jac[i, i])
        for i in range(ns):
            if not math.isfinite(y[i]):
                stats[3] = 2
                stats[4] = i
                return h
        stats[6] = hh
        stats[8] = t
        if abs(y[1]) > limits[1]:
            stats[3] = 5
            stats[4] = 1
            stats[5] = y[1]
            return h
        for i in range(2, 2 + nc + 4):
            if abs(y[i]) > limits[2]:
                stats[3] = 5
                stats[4] = i
                stats[5] = y[i]
                return h
    return h
