"""Regularised orifice (002 eq. 17) and kidney-slot opening area."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pumpfdi.physics import orifices as orf

CD = 0.7  # 002_32ae803d20fa2a0a.txt eq. 17
RHO = 850.0
AREA = 1.5e-6  # 003 Fig. 6 load orifice, 1.5 mm2
DPT = 1e4


def _turbulent(dp: float) -> float:
    # 002 eq. 17 written out by hand, signed
    return math.copysign(CD * AREA * math.sqrt(2.0 * abs(dp) / RHO), dp)


def test_orifice_is_odd() -> None:
    dp = np.array([1.0, 50.0, 1e4, 3e5, 2e7])
    q = orf.orifice_flow_m3_s(AREA, dp, RHO, CD, DPT)
    # oddness holds exactly in IEEE arithmetic (dp enters as dp and dp^2)
    np.testing.assert_array_equal(orf.orifice_flow_m3_s(AREA, -dp, RHO, CD, DPT), -q)
    assert float(orf.orifice_flow_m3_s(AREA, 0.0, RHO, CD, DPT)) == 0.0


@pytest.mark.parametrize("ratio", [5.0, 10.0, 100.0, 1e3])
def test_matches_turbulent_law_far_from_zero(ratio: float) -> None:
    # brief: within 1 % for |dp| >> transition; the ratio is (1 + (dpt/dp)^2)^(-1/4), i.e.
    # 0.99 at dp = 5 dpt
    for dp in (ratio * DPT, -ratio * DPT):
        q = float(orf.orifice_flow_m3_s(AREA, dp, RHO, CD, DPT))
        assert q == pytest.approx(_turbulent(dp), rel=0.01)


def test_finite_slope_at_zero() -> None:
    # analytic slope at 0: Cd A sqrt(2/(rho dpt)); central difference with h = 1e-3 dpt is
    # exact to O(h^2/dpt^2) ~ 1e-6
    h = 1e-3 * DPT
    slope = float(
        orf.orifice_flow_m3_s(AREA, h, RHO, CD, DPT) - orf.orifice_flow_m3_s(AREA, -h, RHO, CD, DPT)
    ) / (2 * h)
    expected = CD * AREA * math.sqrt(2.0 / (RHO * DPT))
    assert math.isfinite(slope)
    assert slope == pytest.approx(expected, rel=1e-5)


@given(
    dp1=st.floats(-3e7, 3e7),
    ddp=st.floats(1e-2, 1e7),
    dpt=st.floats(1.0, 1e5),
)
def test_orifice_monotonic(dp1: float, ddp: float, dpt: float) -> None:
    q1 = float(orf.orifice_flow_m3_s(AREA, dp1, RHO, CD, dpt))
    q2 = float(orf.orifice_flow_m3_s(AREA, dp1 + ddp, RHO, CD, dpt))
    assert q2 > q1


def test_laminar_transition_hand_value() -> None:
    # hand: D_h = sqrt(4*1.5e-6/pi) = 1.38198e-3 m; u = 12.25*14e-6/D_h = 0.124097 m/s;
    # dp = 850/2 * u^2 = 6.5451 Pa (5 digits)
    dpt = float(orf.laminar_transition_dp_pa(AREA, RHO, 14e-6, 12.25))
    assert dpt == pytest.approx(6.5451, rel=1e-4)


# kidney slot geometry used below (angles in rad): slot [0.3, 2.8], port 0.4 wide,
# full 20 mm2, groove 0.2 long, 2 mm2 at the slot start
S, E, W, AF, G, AG = 0.3, 2.8, 0.4, 20e-6, 0.2, 2e-6


def _area(phi: float | np.ndarray, ag: float = AG) -> np.ndarray:
    return np.asarray(orf.kidney_slot_area_m2(phi, S, E, W, AF, G, ag))


def test_kidney_full_partial_and_dead_zone() -> None:
    # full: port [1.3, 1.7] inside the slot (angle wrapping costs an ulp -> 1e-12)
    assert float(_area(1.5)) == pytest.approx(AF, rel=1e-12)
    # dead zones: port leading edge before the groove tip (lead < S - G = 0.1) and port
    # trailing edge past the slot end (trail > E): exactly closed
    for phi in (-0.2, -1.0, 3.1, 3.1 + 2 * np.pi, -2.5):
        assert float(_area(phi)) == 0.0
    # partial at the slot end: half the port over the slot -> half the area (linear overlap)
    assert float(_area(E)) == pytest.approx(0.5 * AF, rel=1e-12)
    # partial at the slot start, groove term vanishes as f -> 1: at phi = S (f = 1/2,
    # r_up = 1, r_down = (S - (S - W/2))/W = 1/2) A = AF/2 + AG * 1/2 * 1/2 (formula, hand)
    assert float(_area(S)) == pytest.approx(0.5 * AF + 0.25 * AG, rel=1e-12)


def test_kidney_relief_groove_ramp() -> None:
    # leading edge at the groove tip -> 0; halfway along the groove -> AG/2; at the slot start
    # -> AG (linear groove section, orifices.py Notes)
    tip = S - G - W / 2
    assert float(_area(tip)) == 0.0
    assert float(_area(tip + G / 2)) == pytest.approx(0.5 * AG, rel=1e-12)
    assert float(_area(S - W / 2)) == pytest.approx(AG, rel=1e-12)
    # without groove the port sees nothing until its leading edge reaches the slot
    assert float(_area(S - W / 2 - 1e-3, ag=0.0)) == 0.0


def test_kidney_continuity_and_bounds() -> None:
    # continuous: on a 1e-5 rad grid the largest jump is bounded by the steepest ramp
    # (AF/W per rad) times the step, with margin 2
    phi = np.arange(-np.pi, 3 * np.pi, 1e-5)
    a = _area(phi)
    assert np.max(np.abs(np.diff(a))) <= 2 * (AF / W + AG / G) * 1e-5
    assert a.min() >= 0.0 and a.max() <= AF
    # periodic in the shaft angle
    np.testing.assert_allclose(_area(phi[:1000] + 2 * np.pi), a[:1000], atol=1e-20)


@pytest.mark.parametrize("dp", [-3e7, -1e3, 0.0, 50.0, 2e5, 4e7])
def test_orifice_slope_kernel_is_the_derivative(dp):
    from pumpfdi.physics.orifices import orifice_flow_m3_s, orifice_flow_slope_m3_s_pa

    h = 1e-3 * max(abs(dp), 1e3)  # central difference, truncation ~ (h/dp)^2
    fd = (orifice_flow_m3_s(2e-5, dp + h, 850.0, 0.7, 1e3)
          - orifice_flow_m3_s(2e-5, dp - h, 850.0, 0.7, 1e3)) / (2 * h)  # fmt: skip
    assert orifice_flow_slope_m3_s_pa(2e-5, dp, 850.0, 0.7, 1e3) == pytest.approx(fd, rel=1e-5)
