"""Element laws of the mean-value model with their analytic derivatives.

The physics library (:mod:`pumpfdi.physics`) owns the laws and returns values only; the EKF
needs the exact Jacobian of the mean-value model, so each law used here is written once more as
``value, d value / d argument`` in the same form as the kernel it mirrors (as
``pumpfdi.prototype._laws`` does for the stiff integrator). ``tests/diagnosis/test_mvm.py``
checks every value against its physics kernel and every derivative against finite differences.

All functions are numba ``register_jitable``: plain Python on floats, inlined into the compiled
mean-value model.
"""

from __future__ import annotations

import math

from numba.core.extending import register_jitable

#: Floor of the effective-bulk-modulus kernel (``physics.fluid``: smooth maximum at 1 kPa). [Pa]
P_FLOOR_PA = 1e3

# 4-point Gauss-Legendre nodes and weights on [-1, 1] (Abramowitz & Stegun 25.4.30)
_GL_X = (-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526)
_GL_W = (0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538)


@register_jitable
def density_ratio(p: float, k0t: float, kp: float, p_atm: float) -> tuple[float, float]:
    """Liquid density at ``p`` over its density at ``p_atm`` (Murnaghan law) and ``d/dp``.

    ``r = ((K0 + K' p) / (K0 + K' p_atm))^(1/K')``, the integral of the tangent modulus
    ``K0 + K' p`` of ``physics.fluid.liquid_bulk_modulus_pa`` (the prototype's mass booking).
    Returns ``(r, dr/dp)`` in [-], [1/Pa].
    """
    kl = k0t + kp * p
    r = math.exp(math.log(kl / (k0t + kp * p_atm)) / kp)
    return r, r / kl


@register_jitable
def effective_modulus(
    p: float, x0: float, k0t: float, kp: float, p_atm: float
) -> tuple[float, float, float]:
    """Effective bulk modulus with free air, isothermal, and its derivatives.

    Same law as ``physics.fluid.effective_bulk_modulus_pa`` with the liquid tangent modulus
    ``K0(T) + K' p`` and polytropic index 1 (the prototype's choice): series compliance of
    liquid and air (Merritt 1967 sec. 2.3), ``x(p) = x0 p_atm / p_s``,
    ``K_e = ((1 - x0) + x) / ((1 - x0)/K_l + x/p_s)``, ``p_s`` = smooth max(p, 1 kPa).

    Returns ``(K_e, dK_e/dp, dK_e/dx0)`` in [Pa], [-], [Pa].
    """
    kl = k0t + kp * p
    f = P_FLOOR_PA
    s = math.sqrt((p - f) * (p - f) + f * f)
    ps = 0.5 * (p + f + s)
    dps = 0.5 * (1.0 + (p - f) / s)
    x = x0 * p_atm / ps
    dx_dp = -x / ps * dps
    dx_dx0 = p_atm / ps
    liq = 1.0 - x0
    num = liq + x
    den = liq / kl + x / ps
    ke = num / den
    dnum_dp = dx_dp
    dden_dp = -liq * kp / (kl * kl) + dx_dp / ps - x / (ps * ps) * dps
    dnum_dx0 = -1.0 + dx_dx0
    dden_dx0 = -1.0 / kl + dx_dx0 / ps
    return (
        ke,
        (dnum_dp * den - num * dden_dp) / (den * den),
        (dnum_dx0 * den - num * dden_dx0) / (den * den),
    )


@register_jitable
def _g(p: float, x0: float, k0t: float, kp: float, p_atm: float) -> tuple[float, float, float]:
    """Integrand ``r(p) / K_e(p)`` of :func:`compression_integral` and its derivatives."""
    r, dr = density_ratio(p, k0t, kp, p_atm)
    ke, dke, dkx = effective_modulus(p, x0, k0t, kp, p_atm)
    g = r / ke
    return g, dr / ke - r * dke / (ke * ke), -r * dkx / (ke * ke)


@register_jitable
def compression_integral(
    p1: float, p2: float, x0: float, k0t: float, kp: float, p_atm: float
) -> tuple[float, float, float, float]:
    """Booked mass (per unit chamber volume) to raise a closed volume from ``p1`` to ``p2``.

    ``I = int_{p1}^{p2} r(p) / K_e(p) dp``: the chamber equation of ``000`` eq. 3
    (``dp/dt = K_e / V (Q - dV/dt)``) at constant volume, with the flow booked as mass over the
    reference density as the prototype books it. 4-point Gauss-Legendre quadrature (the
    integrand is smooth and monotone over a line pressure range).

    Returns ``(I, dI/dp1, dI/dp2, dI/dx0)`` in [-], [1/Pa], [1/Pa], [-].
    """
    m = 0.5 * (p1 + p2)
    h = 0.5 * (p2 - p1)
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    sx = 0.0
    for k in range(4):
        g, dg, dgx = _g(m + h * _GL_X[k], x0, k0t, kp, p_atm)
        w = _GL_W[k]
        s0 += w * g
        s1 += w * dg * (1.0 - _GL_X[k]) * 0.5
        s2 += w * dg * (1.0 + _GL_X[k]) * 0.5
        sx += w * dgx
    return h * s0, -0.5 * s0 + h * s1, 0.5 * s0 + h * s2, h * sx


@register_jitable
def coulomb_load_pa(
    pa: float, pb: float, pc: float, wa: float, wb: float, eps: float
) -> tuple[float, float, float, float]:
    """Pressure that loads the Coulomb friction: the pistons' mean pressure above the case.

    ``L = sqrt(s^2 + eps^2)``, ``s = 2 (w_A (p_A - p_C) + w_B (p_B - p_C))``: the load-dependent
    losses of the prototype are driven by the piston forces ``(p_i - p_C)(A_p + pi r h0)`` of
    every chamber (SKF bearing loads ``003`` eq. 1-2 and the gaps' pressure shear, eq. 3
    second row; :func:`pumpfdi.diagnosis.health.mechanical_loss_torque_n_m`), i.e. by the
    pressure of both ports above the case, not by ``p_A - p_B``. ``w_A, w_B`` are the
    revolution-mean weights of the ports in a chamber's pressure (``w_A + w_B = 1``,
    :class:`pumpfdi.diagnosis.mvm.SlotGeometry`); the factor 2 makes ``L = p_A - p_B`` for a
    pump whose low-pressure port sits at the case pressure (Wilson's ``|dp|``). ``eps`` keeps
    the Jacobian bounded at ``s = 0``.

    Returns ``(L, dL/dp_A, dL/dp_B, dL/dp_C)`` in [Pa], [-], [-], [-].
    """
    s = 2.0 * (wa * (pa - pc) + wb * (pb - pc))
    m = math.sqrt(s * s + eps * eps)
    ds = s / m
    return m, 2.0 * wa * ds, 2.0 * wb * ds, -2.0 * (wa + wb) * ds


@register_jitable
def orifice(
    area: float, dp: float, rho: float, cd: float, dpl: float
) -> tuple[float, float, float]:
    """Orifice flow (``002`` eq. 17, laminar-regularised as ``physics.orifices``).

    ``q = Cd A sqrt(2/rho) dp (dp^2 + dpl^2)^(-1/4)``. Returns ``(q, dq/d dp, dq/d area)`` in
    [m3/s], [m3/(s Pa)], [m/s].
    """
    k = cd * math.sqrt(2.0 / rho)
    s = dp * dp + dpl * dpl
    s4 = 1.0 / math.sqrt(math.sqrt(s))
    q = k * area * dp * s4
    return q, k * area * (0.5 * dp * dp + dpl * dpl) * s4 / s, k * dp * s4


@register_jitable
def _ramp(x: float, w: float) -> tuple[float, float]:
    """C1 ramp of ``physics.components`` (0 below -w, x above w, quadratic between)."""
    if x <= -w:
        return 0.0, 0.0
    if x >= w:
        return x, 1.0
    return (x + w) * (x + w) / (4.0 * w), (x + w) / (2.0 * w)


@register_jitable
def valve_opening(dp: float, crack: float, full: float, w: float) -> tuple[float, float]:
    """Opening of a spring-loaded valve (``physics.components.check_valve_opening``) and
    ``d/d dp``: ``(R_w(dp - p_cr) - R_w(dp - p_fo + w)) / (p_fo - w - p_cr)``. [-], [1/Pa]"""
    span = full - w - crack
    lo, dlo = _ramp(dp - crack, w)
    up, dup = _ramp(dp - full + w, w)
    return (lo - up) / span, (dlo - dup) / span


@register_jitable
def accumulator_capacitance(p: float, p0: float, v0: float, n: float) -> tuple[float, float, float]:
    """Accumulator capacitance ``dV_f/dp`` (``physics.components.accumulator_capacitance_m3_pa``
    with the prototype's corner width ``0.02 p0``) and its derivatives w.r.t. ``p`` and the
    pre-charge ``p0``. Polytropic gas (Merritt 1967). [m3/Pa], [m3/Pa2], [m3/Pa2]"""
    d = 0.02 * p0
    x = p - p0
    s = math.sqrt(x * x + d * d)
    ps = p0 + 0.5 * (x + s)
    q = 0.5 * (1.0 + x / s)
    inv = 1.0 / n
    a = v0 * inv
    p0n = p0**inv
    psn = ps ** (-inv - 1.0)
    c = a * p0n * psn * q
    # d/dp
    dq_dp = 0.5 * d * d / (s * s * s)
    dc_dp = a * p0n * ((-inv - 1.0) * psn / ps * q * q + psn * dq_dp)
    # d/dp0
    ds0 = (-x + 0.02 * d) / s
    dps0 = 1.0 + 0.5 * (-1.0 + ds0)
    dq0 = 0.5 * (-s - x * ds0) / (s * s)
    dc_dp0 = a * (
        inv * p0n / p0 * psn * q + p0n * (-inv - 1.0) * psn / ps * dps0 * q + p0n * psn * dq0
    )
    return c, dc_dp, dc_dp0


@register_jitable
def accumulator_capacitance_ref(
    p: float, c_ref: float, p_ref: float, n: float
) -> tuple[float, float, float]:
    """Accumulator gas capacitance from its value ``c_ref`` at ``p_ref``, polytropic gas above
    the pre-charge: ``C = c_ref (p_ref / p)^(1 + 1/n)`` (the ratio of
    ``physics.components.accumulator_capacitance_m3_pa`` at two pressures above its corner,
    Merritt 1967). Returns ``(C, dC/dp, dC/dc_ref)`` in [m3/Pa], [m3/Pa2], [-]."""
    e = 1.0 + 1.0 / n
    ratio = (p_ref / p) ** e
    c = c_ref * ratio
    return c, -e * c / p, ratio
