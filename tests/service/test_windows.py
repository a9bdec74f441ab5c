"""Windows of a sample stream (pumpfdi.service.windows): detected test phases and time."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.run import Run
from pumpfdi.service.windows import Windower, WindowSpec, window_run

from .conftest import PROFILE, RATE_HZ, check_samples

SPEC = WindowSpec.from_profile(PROFILE)


def feed(w: Windower, t: np.ndarray, cols: dict[str, np.ndarray], chunk: int = 37) -> list:
    out = []
    for i in range(0, t.size, chunk):
        out += w.add({c: (t[i : i + chunk], v[i : i + chunk]) for c, v in cols.items()})
    return out


def test_profile_spec_from_the_knots():
    # 5 % of the 400 rad/s top speed is 20 rad/s, reached 1 ms into the 20 ms ramp
    assert SPEC.start_speed_rad_s == pytest.approx(20.0)
    assert SPEC.lead_s == pytest.approx(0.001)
    assert SPEC.duration_s == 0.5


def test_a_check_is_found_where_it_starts():
    t, cols = check_samples(100.0, 0.3)
    w = Windower(SPEC)
    wins = feed(w, t, cols)
    assert len(wins) == 1
    # the start is interpolated on the ramp: exact to floating point on a linear ramp
    assert wins[0].t_start_s == pytest.approx(100.0, abs=1e-9)
    assert wins[0].t_end_s == pytest.approx(100.5, abs=1e-9)
    run, notes = window_run(wins[0], RATE_HZ)
    assert notes == [] and len(run.data) == 501  # 0.5 s at 1 kHz, both ends
    assert run["shaft_speed_rad_s"][0] == 0.0 and run.time_s[0] == 0.0
    np.testing.assert_allclose(run["shaft_speed_rad_s"], cols["shaft_speed_rad_s"][200:701])


def test_window_run_takes_the_source_instants_without_interpolation():
    t, cols = check_samples(5.0, 0.3)
    cols["p_a_pa"] = np.sin(t * 37.0)  # any signal: taken at its own instants
    (win,) = feed(Windower(SPEC), t, cols)
    run, _ = window_run(win, RATE_HZ)
    np.testing.assert_array_equal(run["p_a_pa"], cols["p_a_pa"][200:701])


def test_no_start_without_rest_before_it():
    # the stream starts already moving: the first "start" has no rest before it
    t, cols = check_samples(10.0, 0.3)
    moving = t < 10.0
    cols["shaft_speed_rad_s"] = np.where(moving, 100.0, cols["shaft_speed_rad_s"])
    wins = feed(Windower(SPEC), t, cols)
    assert wins == []  # 100 rad/s until the ramp: never at rest before it


def test_rest_shorter_than_min_rest_is_not_a_start():
    t = np.arange(0, 2000) / RATE_HZ
    speed = np.where(t < 0.5, 300.0, 0.0)
    speed[(t > 0.52)] = 300.0  # 20 ms at rest (< 50 ms), then moving again
    wins = feed(Windower(SPEC), t, {"shaft_speed_rad_s": speed})
    assert wins == []


def test_reversal_inside_a_check_is_not_a_new_start_and_two_checks_give_two_windows():
    t1, c1 = check_samples(10.0, 0.3)
    t2, c2 = check_samples(12.0, 0.5)
    t = np.concatenate((t1, t2))
    cols = {k: np.concatenate((c1[k], c2[k])) for k in c1}
    wins = feed(Windower(SPEC), t, cols)
    assert [round(w.t_start_s, 6) for w in wins] == [10.0, 12.0]


def test_recordings_that_begin_on_the_ramp_are_each_found_after_a_flush():
    # each file holds one check from its profile's time 0 (no rest before the ramp), as a
    # simulated run or a recorder started by the check does; the end of a file is a flush
    w = Windower(SPEC)
    starts = []
    for k in range(3):
        t, cols = check_samples(10.0 * k, 0.3, rest_s=0.0)
        starts += [x.t_start_s for x in feed(w, t, cols)]
        starts += [x.t_start_s for x in w.flush()]
    assert starts == pytest.approx([0.0, 10.0, 20.0], abs=1e-9)


def test_time_windows_are_consecutive():
    t = np.arange(0, 3500) / RATE_HZ
    wins = feed(Windower(WindowSpec.fixed(1.0)), t, {"p_a_pa": t})
    assert [(w.t_start_s, w.t_end_s) for w in wins] == [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)]
    runs = [window_run(w, RATE_HZ)[0] for w in wins]
    assert [len(r.data) for r in runs] == [1001, 1001, 1001]
    assert runs[1]["p_a_pa"][0] == pytest.approx(1.0)  # window 2 starts at t = 1 s


def test_backward_and_repeated_stamps_are_dropped_and_counted():
    w = Windower(WindowSpec.fixed(1.0))
    w.add({"p_a_pa": (np.array([0.0, 0.1, 0.2]), np.ones(3))})
    w.add({"p_a_pa": (np.array([0.15, 0.2, 0.3]), np.ones(3))})  # 0.15 back, 0.2 repeated
    assert w.counts["backward"] == 1 and w.counts["duplicate"] == 1
    assert w.counts["samples"] == 4


def test_a_long_step_back_is_a_clock_reset_that_abandons_the_open_window():
    t, cols = check_samples(50.0, 0.3)
    w = Windower(SPEC)
    half = t < 50.3
    feed(w, t[half], {k: v[half] for k, v in cols.items()})
    assert w.open_window is not None
    t2, c2 = check_samples(1.0, 0.4)  # a log replayed again from its start
    wins = feed(w, t2, c2)
    assert w.counts["resets"] == 1 and w.counts["abandoned"] == 1
    assert [round(x.t_start_s, 6) for x in wins] == [1.0]  # the new clock's check is found


def test_memory_is_bounded_by_the_rate_cap():
    spec = WindowSpec.fixed(1.0, max_rate_hz=500.0)
    w = Windower(spec)
    t = np.arange(0, 1500) / RATE_HZ  # 1 kHz: twice the cap
    wins = feed(w, t, {"p_a_pa": t})
    assert w.counts["overflow"] > 0
    assert wins[0].channels["p_a_pa"][0].size <= 1.0 * 500.0 + 16
    assert "truncated" in wins[0].notes[0]
    # waiting for a start, only the pre-roll is held: flat whatever the stream length
    idle = Windower(SPEC)
    for k in range(50):
        tt = np.arange(k * 1000, (k + 1) * 1000) / RATE_HZ
        idle.add({"shaft_speed_rad_s": (tt, np.full(tt.size, 500.0))})
    assert idle.held <= SPEC.pre_roll_s * RATE_HZ + 1000


def test_flush_closes_a_complete_window_and_drops_an_incomplete_one():
    t, cols = check_samples(3.0, 0.3, rest_s=0.2)
    end = t <= 3.5  # the stream stops right at the window's end: no sample past it
    w = Windower(SPEC)
    assert feed(w, t[end], {k: v[end] for k, v in cols.items()}) == []
    assert len(w.flush()) == 1
    w2 = Windower(SPEC)
    part = t <= 3.3
    feed(w2, t[part], {k: v[part] for k, v in cols.items()})
    assert w2.flush() == [] and w2.counts["incomplete"] == 1


def test_gaps_become_nan_and_a_mostly_empty_channel_is_left_out():
    t, cols = check_samples(7.0, 0.3)
    keep = ~((t > 7.1) & (t < 7.2))  # 100 ms hole in every channel
    cols["q_drain_m3_s"] = np.where(t < 7.05, 1e-6, np.nan)  # then only NaN
    (win,) = feed(Windower(SPEC), t[keep], {k: v[keep] for k, v in cols.items()})
    run, notes = window_run(win, RATE_HZ)
    p = run["p_a_pa"]
    assert np.isnan(p[(run.time_s > 0.101) & (run.time_s < 0.199)]).all()
    assert np.isfinite(p[run.time_s < 0.1]).all()
    assert "q_drain_m3_s" not in run.channels and "q_drain_m3_s" in notes[0]


def test_wrapped_angles_are_unwrapped_before_interpolation():
    t = np.arange(0, 2000) / RATE_HZ
    theta = (50.0 * t) % (2 * np.pi)  # a CAN angle: wrapped to one turn
    wins = feed(Windower(WindowSpec.fixed(1.0)), t + 0.0004, {"shaft_angle_rad": theta})
    run, _ = window_run(wins[0], RATE_HZ)  # the grid falls between the samples
    assert np.all(np.diff(run["shaft_angle_rad"]) > 0)  # no interpolation across a wrap


def test_bad_specs_are_one_line_errors():
    with pytest.raises(ConfigError, match="does not start from rest"):
        WindowSpec.from_profile({"id": "x", "knots": {"time_s": [0, 1], "speed_rad_s": [300, 300]}})
    with pytest.raises(ConfigError, match="no speed knots"):
        WindowSpec.from_profile({"id": "x"})
    with pytest.raises(ConfigError, match="duration_s"):
        WindowSpec.fixed(-1.0)


def test_window_run_is_a_run():
    t, cols = check_samples(1.0, 0.2)
    (win,) = feed(Windower(SPEC), t, cols)
    run, _ = window_run(win, RATE_HZ, {"monitor": "m"})
    assert isinstance(run, Run) and run.meta["monitor"] == "m"
    assert isinstance(run.data, pd.DataFrame)
