"""Checks of a simulated run against conservation laws (issue 10, item 2: the mass balance).

:func:`mass_imbalance` closes the mass balance of the pump's chambers over a run from the
*sampled* outputs: what enters at port B, minus what leaves at port A and into the case,
must equal what the chambers stored (their volume change and the compression of their
fluid). The integrator conserves mass exactly (every flow is booked at both of its nodes,
:func:`pumpfdi.prototype.rhs._flow`), so a non-zero imbalance measures how far the sampled
flows (dense output and algebraic outputs) are from the integrated ones: a tolerance-dependent
output error, which this check exposes.
"""

from __future__ import annotations

import math

import numpy as np

from pumpfdi.physics.fluid import (
    bulk_modulus_at_temperature_pa,
    effective_bulk_modulus_pa,
    liquid_density_ratio,
    tangent_bulk_modulus_pa,
)
from pumpfdi.physics.kinematics import chamber_volume_m3
from pumpfdi.prototype import layout as L


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def mass_imbalance(
    ts: np.ndarray, ys: np.ndarray, outs: np.ndarray, prm: np.ndarray, n: int
) -> float:
    """Mass imbalance of the pump over a run, relative to the displaced volume.

    Parameters
    ----------
    ts : ndarray
        Sample times. [s]
    ys : ndarray
        States at the samples, shape ``(samples, n_states)``. [SI]
    outs : ndarray
        Algebraic outputs at the samples (``layout.OUT_NAMES``). [SI]
    prm : ndarray
        Packed model parameters (``layout.PARAM_NAMES``). [SI]
    n : int
        Number of pistons. [-]

    Returns
    -------
    float
        ``(in_B - out_A - out_case - stored) / displaced`` with masses in reference-density
        volumes and ``displaced = sum_i int |dV_i/dt| dt / 2`` (the swept volume); NaN when
        nothing was displaced. [-]

    Notes
    -----
    With ``r = rho / rho_atm`` (:func:`~pumpfdi.physics.fluid.liquid_density_ratio`) and the
    chamber capacitance ``C = V / K_e``:

    .. math:: \\int (r_B Q_B - r_A Q_A - r_c Q_{leak})\\,dt
        = \\sum_i \\int r_i \\left(\\dot V_i + C_i \\dot p_i\\right) dt
    """
    if ts.size < 3:
        return math.nan
    temp = outs[:, L.O_TEMP]
    k0t = bulk_modulus_at_temperature_pa(temp, prm[L.BETA_L], prm[L.BETA_TC], prm[L.T_REF])
    kp, p_atm = prm[L.BETA_PC], prm[L.P_ATM]

    def ratio(p: np.ndarray) -> np.ndarray:
        r: np.ndarray = liquid_density_ratio(p, p_atm, k0t, kp)
        return r

    _, _, i_pc, _, _, _, _, _ = L.offsets(n)
    flow = (
        ratio(outs[:, L.O_PB]) * outs[:, L.O_QB]
        - ratio(outs[:, L.O_PA]) * outs[:, L.O_QA]
        - ratio(ys[:, i_pc]) * outs[:, L.O_QL]
    )
    net_in = _trapz(flow, ts)
    stored = 0.0
    swept = 0.0
    for i in range(n):
        phi = ys[:, L.TH] + 2.0 * math.pi * i / n
        vol = np.asarray(chamber_volume_m3(phi, prm[L.STROKE], prm[L.A_P], prm[L.V_DEAD]))
        p = ys[:, L.P0 + i]
        kl = tangent_bulk_modulus_pa(p, k0t, kp)
        cap = vol / effective_bulk_modulus_pa(p, kl, prm[L.AIR_X], p_atm, prm[L.AIR_N])
        r = ratio(p)
        rm = 0.5 * (r[1:] + r[:-1])
        cm = 0.5 * (cap[1:] + cap[:-1])
        stored += float(np.sum(rm * (np.diff(vol) + cm * np.diff(p))))
        swept += 0.5 * float(np.sum(np.abs(np.diff(vol))))
    if not swept > 0.0:
        return math.nan
    return (net_in - stored) / swept
