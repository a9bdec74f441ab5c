"""Valve-plate land leakage from the plate geometry: every arc of the sealing ring counted once.

The barrel face seals on the plate over the ring ``R1..R4``: the kidney ring ``R2..R3`` holds
slots A and B (each preceded by its relief groove) and the barrel ports; the inner land
``R1..R2`` and the outer land ``R3..R4`` separate it from the case (``003_d91e7a90c08e2f43.txt``
sub-models 3, 5 and 6; the same ``R1..R4`` geometry as the hydrostatic force). At a shaft angle
the kidney ring is partitioned along its circumference into

* the slot regions A and B (slot plus groove), at the port pressures;
* the part of each barrel port that lies outside both slot regions (in a dead zone), at that
  chamber's pressure; a port over a slot adds no region of its own (its face is the slot's);
* bridges: the film between two neighbouring regions of a dead zone, whose pressure falls
  linearly from one neighbour to the other (circumferential Poiseuille flow).

Each region leaks radially to the case across the inner and outer lands over its arc, each
bridge over its arc at the mean of its two neighbours' pressures (half of the bridge's arc is
booked to each neighbour), and each bridge carries the circumferential flow between its
neighbours. The arcs add up to ``2 pi`` at every shaft angle: no arc is counted twice.

.. math::
    Q_{r,k} = \\frac{h^3}{12 \\mu}\\left(\\frac{1}{\\ln(R_2/R_1)} + \\frac{1}{\\ln(R_4/R_3)}
    \\right) \\varphi_k \\,(p_k - p_c),\\qquad
    Q_{b} = \\frac{h^3}{12 \\mu}\\,\\frac{\\ln(R_3/R_2)}{\\Delta\\varphi_b + \\delta}
    \\,(p_{left} - p_{right})

(radial flow in an annular sector, :func:`pumpfdi.physics.gaps.sector_land_shape_factor`;
circumferential flow across a bridge, :func:`pumpfdi.physics.gaps.bridge_land_shape_factor`).
``delta`` (assumed: the film height over the mean kidney radius) keeps a bridge that closes
to zero length finite: a land shorter than the film is thick is no lubrication land, and the
port's orifice opening takes over there (:func:`pumpfdi.physics.orifices.kidney_slot_area_m2`).

References
----------
.. [1] J.-C. Maré, G. Vinson, T. Prado, and M. Combacau, "Modelling and simulating the pump of
   an aerospace electro-hydrostatic module for fault detection and identification purposes,"
   in *Proc. FPMC2014*, Bath, U.K., 2014, doi: 10.1115/FPMC2014-7803.
.. [2] H. Ivantysyn and M. Ivantysynova, *Hydrostatic Pumps and Motors*. New Delhi, India:
   Academic Books International, 2001, ch. 4 (valve-plate lands).
"""

from __future__ import annotations

import math
from typing import Any, Final

import numpy as np

from pumpfdi.physics._smooth import jitable

__all__ = ["KERNELS", "NODE_A", "NODE_B", "max_bridges", "plate_land_layout"]

#: Node codes of the slot regions in the bridge arrays (chambers are 0..n-1).
NODE_A: Final = -1
NODE_B: Final = -2


def max_bridges(n_pistons: int) -> int:
    """Size of the bridge arrays :func:`plate_land_layout` needs.

    Parameters
    ----------
    n_pistons : int
        Number of pistons. [-]

    Returns
    -------
    int
        ``n + 2``: at most one bridge per port plus one per dead zone. [-]

    Examples
    --------
    >>> max_bridges(7)
    9
    """
    return n_pistons + 2


@jitable
def plate_land_layout(
    theta_rad: float,
    n_pistons: int,
    slot_a_start_rad: float,
    slot_a_end_rad: float,
    slot_b_start_rad: float,
    slot_b_end_rad: float,
    groove_angle_rad: float,
    port_width_rad: float,
    arc_rad: Any,
    bridge_left: Any,
    bridge_right: Any,
    bridge_rad: Any,
) -> tuple[float, float, int]:
    """Partition of the kidney ring into pressure regions and bridges at one shaft angle.

    Parameters
    ----------
    theta_rad : float
        Shaft angle (barrel port 0 centred at ``theta``, port ``k`` at
        ``theta + 2 pi k / n``). [rad]
    n_pistons : int
        Number of pistons and barrel ports. [-]
    slot_a_start_rad : float
        Start of kidney slot A (its groove precedes it). [rad]
    slot_a_end_rad : float
        End of slot A. [rad]
    slot_b_start_rad : float
        Start of slot B. [rad]
    slot_b_end_rad : float
        End of slot B. [rad]
    groove_angle_rad : float
        Angular length of each relief groove (part of its slot's region). [rad]
    port_width_rad : float
        Angular width of a barrel port. [rad]
    arc_rad : ndarray
        Output, length ``n``: arc of the ring each chamber leaks over radially (its port's
        part outside the slot regions plus half of its bridges). [rad]
    bridge_left : ndarray
        Output, int, length :func:`max_bridges`: the region on the low-angle side of each
        bridge (a chamber index, :data:`NODE_A` or :data:`NODE_B`). [-]
    bridge_right : ndarray
        Output, int: the region on the high-angle side. [-]
    bridge_rad : ndarray
        Output: the bridge's angular length. When ``bridge_rad`` has ``2 n`` and
        ``bridge_left`` ``n`` more slots than :func:`max_bridges`, those serve as scratch (no
        allocation per call: the prototype calls this once per right-hand side). [rad]

    Returns
    -------
    tuple
        ``(arc of region A, arc of region B, number of bridges)``; with the chambers' arcs
        they sum to ``2 pi``. [rad], [rad], [-]

    Notes
    -----
    The dead zones are ``(slot_a_end, slot_b_start - groove)`` and
    ``(slot_b_end, slot_a_start - groove + 2 pi)``; the parameter schema guarantees each is at
    least one port wide, so a port never spans two slots. Piecewise linear in ``theta`` with
    kinks where a port edge crosses a dead-zone end.

    Examples
    --------
    >>> import numpy as np
    >>> arc, br = np.zeros(7), np.zeros(9)
    >>> left, right = np.zeros(9, np.int64), np.zeros(9, np.int64)
    >>> d = np.pi / 180
    >>> a, b, m = plate_land_layout(0.0, 7, 18 * d, 162 * d, 198 * d, 342 * d, 5 * d, 30 * d,
    ...                             arc, left, right, br)
    >>> round(float((a + b + arc.sum()) / d), 9)  # the whole ring, once
    360.0
    """
    two_pi = 2.0 * math.pi
    w = port_width_rad
    step = two_pi / n_pistons
    for k in range(n_pistons):
        arc_rad[k] = 0.0
    arc_a = slot_a_end_rad - slot_a_start_rad + groove_angle_rad
    arc_b = slot_b_end_rad - slot_b_start_rad + groove_angle_rad
    count = 0
    nb = n_pistons + 2  # max_bridges
    if bridge_rad.size >= nb + 2 * n_pistons and bridge_left.size >= nb + n_pistons:
        lo_s = bridge_rad[nb : nb + n_pistons]
        hi_s = bridge_rad[nb + n_pistons : nb + 2 * n_pistons]
        who = bridge_left[nb : nb + n_pistons]
    else:
        lo_s = np.zeros(n_pistons)
        hi_s = np.zeros(n_pistons)
        who = np.zeros(n_pistons, dtype=np.int64)
    for zone in range(2):
        if zone == 0:
            d0 = slot_a_end_rad
            length = slot_b_start_rad - groove_angle_rad - slot_a_end_rad
            left_node = NODE_A
            right_node = NODE_B
        else:
            d0 = slot_b_end_rad
            length = slot_a_start_rad - groove_angle_rad + two_pi - slot_b_end_rad
            left_node = NODE_B
            right_node = NODE_A
        m = 0
        for k in range(n_pistons):
            u = theta_rad + step * k - d0 + math.pi
            u = u - two_pi * math.floor(u / two_pi) - math.pi  # port centre from d0, [-pi, pi)
            lo = max(u - 0.5 * w, 0.0)
            hi = min(u + 0.5 * w, length)
            if hi > lo:
                j = m  # insertion by start angle (at most a few ports per dead zone)
                while j > 0 and lo_s[j - 1] > lo:
                    lo_s[j] = lo_s[j - 1]
                    hi_s[j] = hi_s[j - 1]
                    who[j] = who[j - 1]
                    j -= 1
                lo_s[j] = lo
                hi_s[j] = hi
                who[j] = k
                m += 1
        prev = left_node
        end = 0.0
        for j in range(m + 1):
            if j < m:
                nxt = who[j]
                start = lo_s[j]
            else:
                nxt = right_node
                start = length
            gap = max(start - end, 0.0)
            bridge_left[count] = prev
            bridge_right[count] = nxt
            bridge_rad[count] = gap
            count += 1
            for node in (prev, nxt):  # half of the bridge's arc to each neighbour
                if node == NODE_A:
                    arc_a += 0.5 * gap
                elif node == NODE_B:
                    arc_b += 0.5 * gap
                else:
                    arc_rad[node] += 0.5 * gap
            if j < m:
                arc_rad[nxt] += hi_s[j] - lo_s[j]
                end = hi_s[j]
                prev = nxt
    return arc_a, arc_b, count


#: Kernels of this module (compiled by the prototype with ``numba.njit``).
KERNELS: Final = (plate_land_layout,)
