"""Valve-plate land layout (physics.plate): every arc of the kidney ring counted once."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pumpfdi.params import load_pump
from pumpfdi.physics.plate import NODE_A, NODE_B, max_bridges, plate_land_layout

D = math.pi / 180.0


def _layout(pump, theta):
    g = pump.geometry
    n = g.n_pistons
    arc = np.zeros(n)
    bl = np.zeros(max_bridges(n), np.int64)
    br = np.zeros(max_bridges(n), np.int64)
    bw = np.zeros(max_bridges(n))
    a, b, m = plate_land_layout(theta, n, g.slot_a_start_rad, g.slot_a_end_rad,
                                g.slot_b_start_rad, g.slot_b_end_rad, g.groove_angle_rad,
                                g.port_width_rad, arc, bl, br, bw)  # fmt: skip
    return a, b, arc, list(zip(bl[:m], br[:m], bw[:m], strict=True))


@pytest.mark.parametrize("pid", ["eha-mbd7", "swash-10", "swash-9-71cc"])
@settings(max_examples=60, deadline=None)
@given(theta=st.floats(0.0, 2.0 * math.pi))
def test_arcs_cover_the_ring_once_at_any_angle(pid, theta):
    pump = load_pump(pid)
    g = pump.geometry
    a, b, arc, bridges = _layout(pump, theta)
    # the slot regions, the chambers' port parts and the bridges tile 2 pi exactly (round-off)
    assert a + b + arc.sum() == pytest.approx(2.0 * math.pi, abs=1e-12)
    # each slot region holds at least its slot + groove, at most that + its two dead zones
    slot_a = g.slot_a_end_rad - g.slot_a_start_rad + g.groove_angle_rad
    assert slot_a - 1e-12 <= a
    # a chamber's arc never exceeds its port width plus the bridges it borders
    dead = 2.0 * math.pi - slot_a - (g.slot_b_end_rad - g.slot_b_start_rad + g.groove_angle_rad)
    assert np.all(arc >= 0.0) and np.all(arc <= g.port_width_rad + dead)
    # bridges: two per dead zone plus one per port in it; lengths within the dead zones
    assert all(w >= 0.0 for *_, w in bridges)
    assert sum(w for *_, w in bridges) <= dead + 1e-12


def test_port_over_slot_has_no_land_of_its_own():
    pump = load_pump("eha-mbd7")  # slots 18-162 and 198-342 deg, 5 deg grooves, 30 deg ports
    _, _, arc, _ = _layout(pump, 90.0 * D)  # port 0 centred in slot A (75-105 deg)
    assert arc[0] == 0.0
    # port 0 centred at 180 deg: in the dead zone 162-193 deg, [165, 195] clipped at the groove
    _, _, arc, bridges = _layout(pump, 180.0 * D)
    bordering = [w for left, right, w in bridges if 0 in (left, right)]
    # 193 - 165 = 28 deg of port outside the slots + half of the 3 deg bridge to slot A
    assert arc[0] == pytest.approx((28.0 + 1.5) * D, abs=1e-12)
    assert sorted(bordering) == pytest.approx([0.0, 3.0 * D], abs=1e-12)
    # the dead zone without a port gives one direct A <-> B bridge: none here (port 0 in it)
    assert not any({left, right} == {NODE_A, NODE_B} and w > 30 * D for left, right, w in bridges)
