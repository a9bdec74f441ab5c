"""``leakage_conductances`` agrees with the right-hand side, path by path.

The diagnosis EKF maps prototype parameters to lumped health parameters through
:func:`pumpfdi.prototype.leakage_conductances`; these tests make that function and
:func:`pumpfdi.prototype.rhs.evaluate` one model: each path's conductance is read back from the
right-hand side's algebraic outputs at standstill by pressurising one node at a time.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pumpfdi.physics.gaps import annular_gap_leakage_m3_s
from pumpfdi.prototype import layout as L
from pumpfdi.prototype.conductances import leakage_conductances
from pumpfdi.prototype.model import build_arrays
from pumpfdi.prototype.rhs import evaluate, hydrostatic_table

TEMP_K = 313.15
P_CASE = 101325.0  # the density reference: density ratios are 1 at the case node
DP = 1e3  # small enough that density ratios stay within 1e-6 of 1 (K ~ 1.5 GPa)


def _outputs(pump, chambers, pa, pb):
    m = build_arrays(pump)
    n = m.n_pistons
    ns = L.n_states(n)
    pt = np.array([0.0])
    pv = np.zeros((1, len(L.PROFILE_COLUMNS)))
    pv[0, [L.C_SPEED, L.C_PA, L.C_PB, L.C_TEMP]] = [0.0, pa, pb, TEMP_K]
    y = np.zeros(ns)
    i_pa, i_pb, i_pc, i_acc, *_ = L.offsets(n)
    y[L.P0 : L.P0 + n] = chambers
    y[[i_pa, i_pb, i_pc, i_acc]] = [pa, pb, P_CASE, P_CASE]
    out = np.zeros(L.N_OUT)
    evaluate(0.0, y, m.prm, m.clearance_m, m.eccentricity, pt, pv, L.LOAD_PORTS, L.DRIVE_SPEED,
             np.zeros(ns), np.zeros((ns, ns)), out, False, hydrostatic_table(m.prm, n))  # fmt: skip
    return out


@pytest.mark.parametrize("piston", [0, 3])
def test_chamber_paths_match_rhs(pump, piston):
    # one worn piston, so that the per-piston value is really per piston
    worn = pump.with_overrides({f"leakage.piston_clearance_m[{piston}]": 30e-6})
    g = leakage_conductances(worn, TEMP_K)
    ch = np.full(worn.geometry.n_pistons, P_CASE)
    ch[piston] += DP
    q = _outputs(worn, ch, P_CASE, P_CASE)[L.O_QL]
    want = g.piston_gap_m3_s_pa[piston] + g.chamber_land_m3_s_pa[piston]
    assert q / DP == pytest.approx(want, rel=1e-5)  # rel: density ratios 1 +- 1e-6
    assert g.piston_gap_m3_s_pa[piston] > 10 * g.piston_gap_m3_s_pa[(piston + 1) % 7]  # (30/12)^3


def test_port_paths_match_rhs(pump):
    g = leakage_conductances(pump, TEMP_K)
    n = pump.geometry.n_pistons
    # port A pressurised, everything else at the case pressure: only the port's land leaks
    out = _outputs(pump, np.full(n, P_CASE), P_CASE + DP, P_CASE)
    assert out[L.O_QL] / DP == pytest.approx(g.port_case_land_m3_s_pa, rel=1e-5)
    # chambers at port A's pressure (no slot flow from A): A loses its land flow to the case
    # and the bridge flow to B
    out = _outputs(pump, np.full(n, P_CASE + DP), P_CASE + DP, P_CASE)
    want = g.port_case_land_m3_s_pa + g.port_port_land_m3_s_pa
    assert -out[L.O_QA] / DP == pytest.approx(want, rel=1e-5)


def test_piston_gap_is_the_003_eq3_kernel(pump):
    # the conductance is the pressure slope of the 003 eq. 3 leakage kernel at zero velocity
    g = leakage_conductances(pump, TEMP_K)
    lk, geo = pump.leakage, pump.geometry
    e = lk.piston_eccentricity_ratio[0]
    q = annular_gap_leakage_m3_s(DP, 0.0, geo.piston_radius_m, lk.piston_clearance_m[0], e,
                                 geo.piston_length_m, g.viscosity_pa_s)  # fmt: skip
    assert g.piston_gap_m3_s_pa[0] == pytest.approx(q / DP, rel=1e-12)  # same law, linear


def test_port_fractions_cover_the_kidneys(pump):
    # each chamber is open to A and to B for about the kidney arc (plus port width and groove)
    # out of a revolution, never to both at once by more than the grooves' overlap
    g = leakage_conductances(pump, TEMP_K)
    geo = pump.geometry
    arc = (geo.slot_a_end_rad - geo.slot_a_start_rad + geo.port_width_rad) / (2 * math.pi)
    assert np.allclose(g.port_a_fraction, g.port_a_fraction[0], atol=2e-3)  # same per piston
    assert g.port_a_fraction[0] == pytest.approx(arc, abs=geo.groove_angle_rad / math.pi)
    assert g.port_drain_m3_s_pa("a") > g.port_case_land_m3_s_pa
    with pytest.raises(ValueError, match="port"):
        g.port_drain_m3_s_pa("c")
