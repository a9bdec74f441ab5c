"""Targets from measured Runs: means and uncertainties of steady points, bad data in one line."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from pumpfdi.calibration import extract_targets, parse_problem
from pumpfdi.errors import InputError
from pumpfdi.run import Run

D = 2.6996e-6 / (2 * math.pi)  # eha-mbd7 displacement [m3/rad] (tests/params: 2.6996 cm3/rev)
RATE = 10000.0
PROBLEM = parse_problem(
    """
[problem]
id = "t"
[[parameters]]
path = "leakage.plate_film_um"
lower = 8.0
upper = 20.0
[targets.steady]
min_points = 2
[targets.steady.detect]
min_speed_rpm = 1000.0
[targets.steady.delivered_flow]
sigma_rel = 0.0
[targets.steady.drain_flow]
sigma_rel = 0.0
[targets.steady.volumetric_efficiency]
sigma_rel = 0.0
[targets.steady.mechanical_efficiency]
sigma_rel = 0.0
""",
    "t.toml",
)
NOISE_Q = 1e-6  # flow noise per sample [m3/s]


def _bench(seed: int = 0, speeds: tuple[float, ...] = (400.0, 800.0)) -> Run:
    """Two 0.3 s holds (flow 0.9 D w, drain 2e-5, torque D dp / 0.9) joined by a 20 ms ramp."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 0.62 * len(speeds) / 2, 1.0 / RATE)
    knots_t, knots_w = [0.0], [speeds[0]]
    for k, w in enumerate(speeds):
        t0 = 0.31 * k
        knots_t += [t0 + 0.01, t0 + 0.31]
        knots_w += [w, w]
    w = np.interp(t, knots_t, knots_w)
    n = t.size
    dp = 150e5
    df = pd.DataFrame(
        {
            "time_s": t,
            "shaft_speed_rad_s": w + rng.normal(0, 0.5, n),
            "shaft_angle_rad": np.mod(np.cumsum(w) / RATE, 2 * math.pi),
            "p_a_pa": 200e5 + rng.normal(0, 0.4e5, n),
            "p_b_pa": 50e5 + rng.normal(0, 0.4e5, n),
            "p_acc_pa": np.full(n, 50.5e5),
            "temp_fluid_k": np.full(n, 313.15),
            "q_a_m3_s": 0.9 * D * w + rng.normal(0, NOISE_Q, n),
            "q_drain_m3_s": 2e-5 + rng.normal(0, 1e-7, n),
            "torque_shaft_nm": D * dp / 0.9 + rng.normal(0, 0.01, n),
        }
    )
    return Run(df)


def _extract(runs: list[Run], problem=PROBLEM):  # type: ignore[no-untyped-def]
    return extract_targets(
        runs,
        problem,
        displacement_m3_rad=D,
        charge_pa=50e5,
        sources=[f"bench{i}.parquet" for i in range(len(runs))],
    )


def test_steady_points_means_and_uncertainty() -> None:
    tg = _extract([_bench()])
    assert [round(p.speed_rad_s) for p in tg.steady] == [400, 800]
    for p in tg.steady:
        n = round((p.t1_s - p.t0_s) * RATE) + 1
        # known means: 0.9 D w delivered, eta_v 0.9, eta_m 0.9 (built into _bench)
        assert p.measured["delivered_flow"] == pytest.approx(0.9 * D * p.speed_rad_s, rel=1e-3)
        assert p.measured["volumetric_efficiency"] == pytest.approx(0.9, abs=2e-3)
        assert p.measured["mechanical_efficiency"] == pytest.approx(0.9, abs=2e-3)
        assert p.charge_pa == 50.5e5  # the measured accumulator pressure is the charge
        # batch-means standard error of white noise: NOISE_Q / sqrt(n); the scatter of an
        # 8-batch estimate is 1/sqrt(2 x 7) = 27 %: within a factor 2
        expected = NOISE_Q / math.sqrt(n)
        assert expected / 2 < p.sigma["delivered_flow"] < 2 * expected
        # averaged over whole revolutions
        turns = (p.t1_s - p.t0_s) * p.speed_rad_s / (2 * math.pi)
        assert turns == pytest.approx(round(turns), abs=0.02)


def test_the_charge_falls_back_to_the_pump_without_an_accumulator_channel() -> None:
    run = _bench()
    run = Run(run.data.drop(columns=["p_acc_pa"]))
    assert {p.charge_pa for p in _extract([run]).steady} == {50e5}


def test_missing_channel_is_one_line() -> None:
    run = Run(_bench().data.drop(columns=["q_drain_m3_s"]))
    with pytest.raises(InputError) as err:
        _extract([run])
    text = str(err.value)
    assert text.startswith("bench0.parquet: no channel q_drain_m3_s (targets.steady.drain_flow")
    assert "\n" not in text


def test_nan_is_one_line_with_count_and_time() -> None:
    df = _bench().data.copy()
    df.loc[1000:1009, "p_a_pa"] = np.nan
    with pytest.raises(
        InputError,
        match=r"channel p_a_pa holds 10 NaN/inf samples \(first at "
        r"t = 0\.1 s\)",
    ):
        _extract([Run(df)])


def test_too_few_points_names_the_setting() -> None:
    with pytest.raises(
        InputError,
        match=r"1 steady operating point\(s\) found above 1000 rpm, "
        r"the problem needs at least 2 \(targets.steady.min_",
    ):
        _extract([_bench(speeds=(400.0, 50.0))])  # 50 rad/s = 477 rpm: below min_speed_rpm


def test_several_runs_add_up() -> None:
    tg = _extract([_bench(0), _bench(1)])
    assert len(tg.steady) == 4 and tg.sources == ["bench0.parquet", "bench1.parquet"]


def test_missing_decay_is_one_line() -> None:
    problem = parse_problem(
        """
[problem]
id = "t"
[[parameters]]
path = "leakage.plate_film_um"
lower = 8.0
upper = 20.0
[targets.decay]
""",
        "t.toml",
    )
    with pytest.raises(
        InputError,
        match=r"0 decay transient\(s\) found, the problem needs at "
        r"least 1 \(targets.decay\)",
    ):
        _extract([_bench()], problem)
