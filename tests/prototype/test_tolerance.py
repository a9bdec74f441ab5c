"""Simulated results do not depend on the solver tolerance (issue 10, item 2).

Representative cases of ``benchmarks/bench_tolerance.py`` (which sweeps every shipped pump and
profile, every fault at severity 0 and 1, low pressure and 2 % air; its result is recorded in
benchmarks/RESULTS.md): at the default solver settings every indicator and the mean port and
drain flows lie within 2 % of an ``rtol = 1e-6`` reference (or within the absolute floors of
``_tolerance.FLOORS`` for values near zero). The cases include those the issue measured
failing before: ``preflight`` at 30 and 60 degC (flow ripple 0.745 / 0.417 against 0.147 /
0.153 converged, volumetric efficiency 5 % off) and ``swash-10`` at low pressure.
"""

from __future__ import annotations

import math

import pytest

import pumpfdi
from tests.prototype._tolerance import Case, compare, run_case

RPM = math.pi / 30.0
CASES = [
    Case("preflight 30 degC", kwargs=(("temp_k", 303.15),)),
    Case("preflight 60 degC", kwargs=(("temp_k", 333.15),)),
    Case("preflight piston_bore_wear=1", faults=(("piston_bore_wear", 1.0),)),
    Case("preflight distribution_plate_wear=1", faults=(("distribution_plate_wear", 1.0),)),
    # failed at the 1e6 Pa scale of the orifice load (q_a_order_k_amp_m3_s 131 % off, one slot
    # transition per revolution in the 3000 rpm hold); passes at PRESSURE_SCALE_OUTCOME_PA
    Case("preflight piston_bore_wear_all=1", faults=(("piston_bore_wear_all", 1.0),)),
    Case(
        "constant 2% air",
        profile="constant",
        overrides=(("fluid.air_fraction", 0.02),),
        kwargs=(("duration_s", 0.1),),
    ),
    # swash-9-71cc failed at the fixed 1e6 Pa pressure scale (q_a_ripple 0.0868 vs 0.0839,
    # 1.43 of the allowed difference); passes with the scale taken from the 18 bar port
    # difference
    *(
        Case(
            f"{pump} low pressure",
            pump=pump,
            profile="constant",
            kwargs=(
                ("speed_rad_s", 1500 * RPM),
                ("p_a_pa", 20e5),
                ("p_b_pa", 2e5),
                ("duration_s", 0.5),
            ),
        )
        for pump in ("swash-10", "swash-9-71cc")
    ),
    # the chamber-difference scale taken at the larger of the step's two distances to the
    # nearer port let swash-10's 30 MPa pre-compression overshoot off: q_a_ripple 0.16824 vs
    # 0.16431 (1.19 of allowed; 1e-6, 1e-7 and 1e-8 all give 0.16431, the reference is
    # converged); the end state's distance gives 0.16315 (benchmarks/RESULTS.md "Branch rtf4")
    Case(
        "swash-10 30 MPa",
        pump="swash-10",
        profile="constant",
        kwargs=(
            ("speed_rad_s", 1500 * RPM),
            ("p_a_pa", 300e5),
            ("p_b_pa", 2e5),
            ("duration_s", 0.5),
        ),
    ),
    # the flow-referred chamber scale without the sealed chambers' distance bound (only half
    # the port difference) put swash-9-71cc's q_b_ripple at 0.18738 vs 0.19141 (1.05 of
    # allowed); with the bound it passes (benchmarks/RESULTS.md "Branch rtf5")
    Case(
        "swash-9-71cc 30 MPa",
        pump="swash-9-71cc",
        profile="constant",
        kwargs=(
            ("speed_rad_s", 1500 * RPM),
            ("p_a_pa", 300e5),
            ("p_b_pa", 2e5),
            ("duration_s", 0.5),
        ),
    ),
]


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_indicators_within_2_percent_of_tight_reference(case):
    rows = compare(run_case(case, None), run_case(case, 1e-6))
    bad = [r for r in rows if not r[3] <= 1.0]
    assert not bad, "\n".join(f"{n}: {a:.6g} vs reference {b:.6g} ({x:.2f} of allowed)"
                              for n, a, b, x in bad)  # fmt: skip


def test_mass_balance_check_is_recorded():
    run = run_case(Case("constant", profile="constant", kwargs=(("duration_s", 0.05),)), None)
    mb = run.meta["solver_stats"]["mass_imbalance"]
    # whole-pump mass balance of the sampled flows and stored masses, relative to the
    # displacement flow: the sampled outputs are consistent with the integrated states to
    # 0.5 % (measured ~1e-4; issue 10 item 2 reported 0.47 L/min = 1.5 % on swash-10 before)
    assert abs(mb) < 5e-3, mb


def test_pressure_scale_follows_the_port_pressures():
    # ports load: 0.1 of the largest prescribed |p_a - p_b|, within [1e5, 1e6] Pa
    # (SolverSettings docstring); recorded in the Run's solver metadata
    low = run_case(
        Case(
            "lp",
            profile="constant",
            kwargs=(("p_a_pa", 20e5), ("p_b_pa", 2e5), ("duration_s", 0.002)),
        ),
        None,
    )
    high = run_case(Case("hp", profile="constant", kwargs=(("duration_s", 0.002),)), None)
    assert low.meta["solver"]["pressure_scale_pa"] == pytest.approx(1.8e5)
    assert high.meta["solver"]["pressure_scale_pa"] == pytest.approx(1e6)  # 153/50 bar: capped


def test_chamber_difference_tolerance_saves_steps():
    # The chamber-difference error scale (SolverSettings.chamber_difference_factor) exists to
    # cut the steps of the chambers crossing the dead zone; measured 1.47x fewer step attempts
    # on this case at 0.1 s (benchmarks/RESULTS.md, "Real-time factor"), asserted > 1.2x. Its
    # accuracy is what the tolerance cases above check.
    from pumpfdi.prototype import SolverSettings

    kw = dict(duration_s=0.03, sensors="ideal", antialias=0)
    new = pumpfdi.simulate("eha-mbd7", "constant", solver=SolverSettings(
        chamber_difference_factor=30.0), **kw).meta["solver_stats"]  # fmt: skip
    old = pumpfdi.simulate("eha-mbd7", "constant", solver=SolverSettings(
        chamber_difference_factor=0.0), **kw).meta["solver_stats"]  # fmt: skip
    attempts = (old["steps"] + old["rejected"]) / (new["steps"] + new["rejected"])
    assert attempts > 1.2, (old, new)
