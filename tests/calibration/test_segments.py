"""Steady segments, unloadings and reversals found in synthetic Runs with known timing."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pumpfdi.calibration.segments import block_means, reversals, steady_segments, unloadings
from pumpfdi.run import Run

RATE = 5000.0


def _staircase(seed: int = 0) -> Run:
    """Speed and pressure holds joined by 20 ms ramps, with white noise."""
    rng = np.random.default_rng(seed)
    levels = [(300.0, 150e5), (300.0, 250e5), (800.0, 250e5), (800.0, 100e5)]
    t, w, p = [], [], []
    now, prev = 0.0, (0.0, 50e5)  # the run starts from rest
    for lvl in levels:
        ramp = np.arange(0.0, 0.02, 1 / RATE)
        hold = np.arange(0.0, 0.2, 1 / RATE)
        for x in ramp:
            t.append(now + x)
            w.append(prev[0] + (lvl[0] - prev[0]) * x / 0.02)
            p.append(prev[1] + (lvl[1] - prev[1]) * x / 0.02)
        now += 0.02
        t += list(now + hold)
        w += [lvl[0]] * hold.size
        p += [lvl[1]] * hold.size
        now += 0.2
        prev = lvl
    n = len(t)
    df = pd.DataFrame(
        {
            "time_s": np.array(t),
            "shaft_speed_rad_s": np.array(w) + rng.normal(0, 0.5, n),  # analysis.sensors typical
            "p_a_pa": np.array(p) + rng.normal(0, 0.4e5, n),  # 0.1 % of 400 bar (typical)
        }
    )
    return Run(df)


def test_block_means_of_a_ramp() -> None:
    t = np.arange(0.0, 1.0, 0.001)
    b0, b1, m = block_means(t, 2.0 * t, 0.1)
    assert b0.size == 10 and np.allclose(b1 - b0, 0.1)
    # the mean of a ramp over a block is its value at the block centre (to the sampling step)
    assert np.allclose(m[:, 0], 2.0 * (b0 + 0.0495), atol=1e-12)


def test_steady_segments_of_a_staircase() -> None:
    run = _staircase()
    tol = {"shaft_speed_rad_s": 3.0, "p_a_pa": 3e5}
    segs = steady_segments(run, tol, block_s=0.005, min_duration_s=0.1, settle_s=0.01)
    assert len(segs) == 4
    for k, seg in enumerate(segs):
        hold_start = 0.02 + k * 0.22
        # a segment starts within one block of the hold (before it when the ramp's end is
        # within tolerance) plus the settling dropped, and ends at the hold's end
        assert hold_start - 0.005 <= seg.t0_s - 0.01 <= hold_start + 0.005
        assert seg.t1_s == pytest.approx(hold_start + 0.2, abs=0.006)


def test_tight_tolerance_finds_nothing_in_noise() -> None:
    run = _staircase()
    # block means of 25 samples scatter by 0.5/sqrt(25) = 0.1 rad/s: a 0.01 band never holds
    segs = steady_segments(run, {"shaft_speed_rad_s": 0.01}, block_s=0.005, min_duration_s=0.05)
    assert segs == []


def _speed_run(knots_t: list[float], knots_w: list[float], seed: int = 1) -> Run:
    t = np.arange(0.0, knots_t[-1], 1 / RATE)
    w = np.interp(t, knots_t, knots_w) + np.random.default_rng(seed).normal(0, 0.5, t.size)
    return Run(pd.DataFrame({"time_s": t, "shaft_speed_rad_s": w}))


def test_unloading_found_at_the_speed_drop() -> None:
    # 0 -> 420 rad/s, hold, 5 ms drop at 0.1 s, still 0.2 s (the acceptance decay test)
    run = _speed_run([0.0, 0.02, 0.1, 0.105, 0.3], [0.0, 420.0, 420.0, 0.0, 0.0])
    (ev,) = unloadings(
        run, moving_rad_s=100.0, still_rad_s=2.0, max_drop_s=0.05, min_still_s=0.06, block_s=0.002
    )
    assert ev.t0_s == pytest.approx(0.104, abs=0.002)  # last block above 100 rad/s ends
    assert ev.t_event_s == pytest.approx(0.105, abs=0.002)  # standstill reached
    assert ev.t1_s == pytest.approx(0.3, abs=0.002)


def test_start_from_rest_and_short_stops_are_not_unloadings() -> None:
    run = _speed_run(
        [0.0, 0.05, 0.2, 0.21, 0.23, 0.25, 0.4], [0.0, 0.0, 300.0, 0.0, 0.0, 300.0, 300.0]
    )
    assert (
        unloadings(
            run,
            moving_rad_s=100.0,
            still_rad_s=2.0,
            max_drop_s=0.05,
            min_still_s=0.06,
            block_s=0.002,
        )
        == []
    )


def test_slow_reversal_found_fast_one_and_standstill_noise_not() -> None:
    # slow: +52 -> -52 rad/s over 0.5 s (zero at 0.45 s); fast: -52 -> +300 in 20 ms at 0.8 s;
    # standstill noise (0.5 rad/s) crosses zero many times at the end
    run = _speed_run(
        [0.0, 0.2, 0.7, 0.8, 0.82, 1.0, 1.02, 1.4],
        [52.0, 52.0, -52.0, -52.0, 300.0, 300.0, 0.0, 0.0],
    )
    (ev,) = reversals(run, max_rad_s=63.0, min_rad_s=10.0, half_window_s=0.2, block_s=0.01)
    assert ev.t_event_s == pytest.approx(0.45, abs=0.005)
    assert (ev.t0_s, ev.t1_s) == pytest.approx((0.25, 0.65), abs=0.005)


def test_a_settling_block_does_not_cut_a_hold_in_two() -> None:
    # 180 bar, then a hold at 200 bar whose first block is still settling (197.5 bar) and which
    # drifts by 0.6 bar half-way: started on the settling block, the 3 bar band breaks at the
    # drift and the hold would be cut in two; starting one block later it holds to the end
    t = np.arange(0.0, 0.25, 1 / RATE)
    p = np.select([t < 0.05, t < 0.055, t < 0.15], [180e5, 197.5e5, 200e5], 200.6e5)
    run = Run(pd.DataFrame({"time_s": t, "p_a_pa": p}))
    segs = steady_segments(run, {"p_a_pa": 3e5}, block_s=0.005, min_duration_s=0.03, settle_s=0.01)
    assert len(segs) == 2  # the first level, then the whole hold
    assert segs[1].t0_s == pytest.approx(0.055 + 0.01) and segs[1].t1_s == pytest.approx(t[-1])
