"""Options get the checks profile files get; a run that leaves the physical envelope stops with
a reason; the integrator's steps are capped (issue 14, items 5 and 6)."""

from __future__ import annotations

import math
import time

import pytest

import pumpfdi
from pumpfdi.cli import main
from pumpfdi.errors import ConfigError, SimulationError
from pumpfdi.prototype import SolverSettings


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--p-a-bar", "-10"], "--p-a-bar -10: outside"),
        (["--speed-rpm", "1e6"], "--speed-rpm 1e+06: outside"),
        (["--temp-c", "500"], "--temp-c 500: outside"),
        (["--temp-c", "-300"], "--temp-c -300: outside"),
        (["--rtol", "1"], "--rtol 1: outside"),
    ],
)
def test_cli_operating_point_refused_like_a_profile_file(capsys, argv, message):
    # issue 14 item 5: each of these ran (or failed late) at exit 0 before
    assert main(["simulate", *argv, "--duration-s", "0.001", "--quiet"]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


@pytest.mark.parametrize(
    "kwargs",
    [
        {"p_a_pa": -1e6},
        {"speed_rad_s": 1e5},
        {"temp_k": 800.0},
        {"speed_rad_s": 3.0 * 15000 * math.pi / 30},  # 3x the rated 15000 rpm of eha-mbd7
        {"temp_k": 273.15 + 200.0},  # outside the MIL-PRF-83282 viscosity law (-40..135 degC)
    ],
)
def test_api_operating_point_refused(kwargs):
    with pytest.raises(ConfigError):
        pumpfdi.simulate("eha-mbd7", duration_s=0.001, **kwargs)


def test_solver_settings_validated():
    with pytest.raises(ConfigError, match="rtol"):
        SolverSettings(rtol=1.0)
    with pytest.raises(ConfigError, match="chamber_difference_factor"):
        SolverSettings(chamber_difference_factor=-1.0)


def test_runaway_stops_with_quantity_and_time():
    # 1000 N m on the free shaft (no load torque of that size): the speed runs away; it must
    # stop at 2x the rated 15000 rpm, naming the speed and the time, within seconds
    pumpfdi.simulate("eha-mbd7", "torque-start", duration_s=1e-3, sensors="ideal")  # compiled
    t0 = time.perf_counter()
    with pytest.raises(SimulationError, match=r"envelope at t = .* s: shaft speed"):
        pumpfdi.simulate("eha-mbd7", "torque-start", motor_torque_n_m=1000.0, duration_s=1.0,
                         sensors="ideal", antialias=0)  # fmt: skip
    assert time.perf_counter() - t0 < 60.0  # (it took minutes and reached 687000 rad/s)


def test_step_cap_says_why():
    with pytest.raises(SimulationError, match=r"after \d+ steps .*max_steps_per_s.*limited by"):
        # 0.1 s at 10366 rpm needs ~1.7e4 step attempts (benchmarks/RESULTS.md, "Real-time
        # factor"); the cap is max(1e4, 1e3 x 0.1)
        pumpfdi.simulate("eha-mbd7", duration_s=0.1, sensors="ideal", antialias=0,
                         solver=SolverSettings(max_steps_per_s=1e3))  # fmt: skip


def test_low_rate_output_does_not_simulate_long_filter_padding():
    # issue 14 item 5: a 1 Hz output with the 8x filter simulated 16 extra output periods
    run = pumpfdi.simulate("eha-mbd7", duration_s=0.05, sample_rate_hz=20.0, sensors="ideal")
    assert run.meta["simulated_s"] <= 0.05 * 1.06 + 1e-9  # padding <= 5 % of the duration


def test_model_overrides_replace_a_packed_constant_and_are_recorded():
    # bearing_k_rs is an "assumed:" row of the parameter table (no input field): the override
    # must reach the compiled model and be recorded in the Run for traceability. K_rs is the
    # SKF replenishment/starvation constant: phi_rs = exp(-K_rs nu n (d + D) sqrt(K_Z /
    # (2 (D - d)))) scales the rolling moment down (SKF General Catalogue 6000/I EN, 2008,
    # p. 98; physics.bearings.kinematic_replenishment_factor), so a larger K_rs lowers the
    # mean shaft torque of the turning pump
    kw = dict(duration_s=0.01, sensors="ideal", antialias=0)
    base = pumpfdi.simulate("eha-mbd7", "constant", **kw)
    k_rs = 10.0 * 3e-8  # 10x the table's 3e-8
    more = pumpfdi.simulate("eha-mbd7", "constant", model_overrides={"bearing_k_rs": k_rs}, **kw)
    assert more.meta["model_overrides"] == {"bearing_k_rs": k_rs}
    assert base.meta["model_overrides"] == {}
    assert more["torque_shaft_nm"].mean() < base["torque_shaft_nm"].mean()


@pytest.mark.parametrize(
    ("overrides", "message"),
    [({"no_such_slot": 1.0}, "not a compiled-model parameter"),
     ({"bearing_k_rs": float("nan")}, "not a finite number")],
)  # fmt: skip
def test_model_overrides_refused_with_one_line(overrides, message):
    with pytest.raises(ConfigError, match=message):
        pumpfdi.simulate("eha-mbd7", duration_s=0.001, model_overrides=overrides)
