"""The flow-referred chamber error scale of the integrator (``integrate._flow_scale``;
benchmarks/RESULTS.md, "Branch rtf5").

A chamber connected through a groove but not stiff over the step may be held to the flow its
pressure error drives (``|J_ii| C`` times the error against ``rtol`` of one piston's peak
displacement flow) instead of ``30 rtol`` of its distance to the port; a sealed chamber must
keep the distance bound: its error is not driven off but carried into the port it opens to
(without that bound the tolerance sweep put ``swash-9-71cc 1500 rpm 30 MPa`` at 1.05 of the
allowed 2 %, measured).
"""

from __future__ import annotations

import math

import pumpfdi
from pumpfdi.prototype import SolverSettings
from pumpfdi.prototype.integrate import _flow_scale

# Magnitudes of eha-mbd7 at the issue-10 point (10366 rpm): one piston's peak displacement
# flow ~1e-4 m3/s, a chamber's capacitance V / K_e ~1e-15 m3/Pa, a 5 deg groove passed in
# ~80 us; the distance term at rtol 1e-4 and factor 30 for a chamber 1 bar from the port.
OM = 10366 * math.pi / 30
GROOVE = math.radians(5.0)
QREF = 1e-4
CAP = 1e-15
FRTOL = 1e-4
DIST = 30 * 1e-4 * 1e5  # 300 Pa


def test_sealed_chamber_keeps_the_distance_bound():
    # sealed: only the piston gap connects it (|J_ii| of order 10 1/s, relaxation over
    # revolutions); the flow term alone would allow 1e7 Pa, the bound keeps the distance term
    for jii in (0.0, 1e-3, 10.0):
        sc = _flow_scale(FRTOL, QREF, jii, CAP, DIST, GROOVE, OM)
        assert sc <= DIST * (1.0 + 1e-2), (jii, sc)
        assert sc >= DIST * (1.0 - 1e-12), (jii, sc)
    # at standstill no groove passage damps the error: at most the distance term (and no
    # flow reference: one piston's displacement flow is 0 there)
    assert _flow_scale(FRTOL, QREF, 1e5, CAP, DIST, GROOVE, 0.0) <= DIST
    assert _flow_scale(FRTOL, 0.0, 1e5, CAP, DIST, GROOVE, 0.0) == 0.0


def test_connected_chamber_gets_the_flow_referred_scale():
    # groove-connected, not stiff over a ~1.4 us step: |J_ii| = 2e4 1/s, g = 2e-11 m3/(s Pa):
    # the flow-referred 500 Pa, above the 300 Pa distance term, below the bound (780 Pa)
    jii = 2e4
    flow = FRTOL * QREF / (jii * CAP)
    bound = DIST * (1.0 + jii * GROOVE / OM)
    sc = _flow_scale(FRTOL, QREF, jii, CAP, DIST, GROOVE, OM)
    assert DIST < sc == flow < bound
    # a tenth the conductance: ten times the flow-referred error would be allowed, the bound
    # (the distance term times 1 + |J_ii| T_g, the damping over one groove passage) decides
    sc2 = _flow_scale(FRTOL, QREF, jii / 10.0, CAP, DIST, GROOVE, OM)
    assert sc2 == DIST * (1.0 + jii / 10.0 * GROOVE / OM) < 10.0 * flow
    # a chamber open to a slot (|J_ii| ~1e7 1/s): the flow term is far below the distance
    # term, so the caller's max() leaves the distance term (itself weighted to ~0 there)
    assert _flow_scale(FRTOL, QREF, 1e7, CAP, DIST, GROOVE, OM) < 10.0


def test_flow_scale_saves_steps_and_is_off_at_factor_0():
    # 0.1 s of the RTF case: 66 050 -> 59 409 RHS calls (benchmarks/RESULTS.md, "Branch
    # rtf5"); on 0.03 s 3889 -> 3442 attempts (1.13x), asserted > 1.08x
    kw = dict(duration_s=0.03, sensors="ideal", antialias=0)
    new = pumpfdi.simulate("eha-mbd7", "constant", solver=SolverSettings(
        chamber_flow_factor=1.0), **kw).meta["solver_stats"]  # fmt: skip
    old = pumpfdi.simulate("eha-mbd7", "constant", solver=SolverSettings(
        chamber_flow_factor=0.0), **kw).meta["solver_stats"]  # fmt: skip
    attempts = (old["steps"] + old["rejected"]) / (new["steps"] + new["rejected"])
    assert attempts > 1.08, (old, new)
    assert SolverSettings().chamber_flow_factor == 1.0
