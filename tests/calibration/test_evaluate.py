"""The simulated side: a steady point replays what a ports-load run measured; the acceptance
profile holds the grid of steady points, the decay and the reversal."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pumpfdi
from pumpfdi.calibration import extract_targets, load_problem, parse_problem
from pumpfdi.calibration.evaluate import build_cases, simulate_case
from pumpfdi.prototype import SolverSettings
from pumpfdi.run import Run

pytestmark = pytest.mark.slow
PUMP = pumpfdi.load_pump("eha-mbd7")
PROBLEM = parse_problem(
    """
[problem]
id = "t"
[[parameters]]
path = "leakage.plate_film_um"
lower = 8.0
upper = 20.0
[targets.steady]
min_points = 1
[targets.steady.delivered_flow]
[targets.steady.drain_flow]
[targets.steady.shaft_torque]
""",
    "t.toml",
)


def test_steady_point_reproduces_a_ports_load_run() -> None:
    # the test-bench load of 003 Fig. 7 (ideal pressure sources) at 6000 rpm, 200 bar: a long
    # run at rtol 1e-7 is the "measurement"; the calibration's short replay of the same point
    # at its rtol 1e-5 must give the same means (tolerance 3e-4: delivered flow at rtol 1e-5
    # within 0.03 % of 1e-7, measured from 1000 to 11000 rpm, docs/calibration.md)
    w = 6000 * math.pi / 30
    run = pumpfdi.simulate(
        PUMP,
        "constant",
        duration_s=0.06,
        speed_rad_s=w,
        p_a_pa=250e5,
        p_b_pa=50e5,
        sensors="ideal",
        antialias=0,
        sample_rate_hz=50000.0,
        solver=SolverSettings(rtol=1e-7),
    )
    measured = Run(run.data, run.meta)
    tg = extract_targets(
        [measured], PROBLEM, displacement_m3_rad=PUMP.geometry.displacement_m3_rad, charge_pa=50e5
    )
    (point,) = tg.steady
    (case,) = build_cases(
        tg, settle_revs=0.5, average_revs=1, steady_rtol=1e-5, transient_rtol=1e-5
    )
    sim = simulate_case((PUMP, case))
    for q in ("delivered_flow", "drain_flow", "shaft_torque"):
        assert sim[q][0] == pytest.approx(point.measured[q], rel=3e-4), q
    # settling: half a revolution is enough (3 revolutions agree to 1e-4)
    longer = simulate_case((PUMP, {**case, "settle_revs": 3.0, "average_revs": 2}))
    for q in ("delivered_flow", "drain_flow", "shaft_torque"):
        assert longer[q][0] == pytest.approx(sim[q][0], rel=1e-4), q


def test_acceptance_profile_holds_the_map_the_decay_and_the_reversal() -> None:
    # the shipped profile (prototype/profiles/acceptance.toml): 5 speeds x 3 pressure
    # differences x 2 temperatures = 30 steady points, one unloading, one slow reversal; the
    # detection needs only speed, pressures and temperature (states: rtol 1e-4 is enough)
    run = pumpfdi.simulate(PUMP, "acceptance", sample_rate_hz=5000.0, antialias=0, seed=2)
    problem, _ = load_problem("eha-mbd7-acceptance")
    tg = extract_targets(
        [run], problem, displacement_m3_rad=PUMP.geometry.displacement_m3_rad, charge_pa=50e5
    )
    assert len(tg.steady) == 30
    rpm = sorted({round(p.speed_rad_s * 30 / math.pi, -2) for p in tg.steady})
    assert rpm == [3000, 5000, 7000, 9000, 11000]
    temps = sorted({round(p.temp_k - 273.15) for p in tg.steady})
    assert temps == [40, 70]
    dp = np.array([(p.p_a_pa - p.p_b_pa) / 1e5 for p in tg.steady])
    # orifice areas sized for 50 / 150 / 250 bar with the nominal pump (profile header)
    for target in (50.0, 150.0, 250.0):
        assert np.sum(np.abs(dp - target) < 0.05 * target) == 10
    assert sorted(t.kind for t in tg.transients) == ["decay", "reversal"]
