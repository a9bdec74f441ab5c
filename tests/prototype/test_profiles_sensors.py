"""Profiles as data (shipped ids, user files, one-line errors) and the seeded sensor model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import pumpfdi
from pumpfdi.analysis.sensors import measure, sensor_specs
from pumpfdi.errors import ConfigError
from pumpfdi.prototype import builtin_profiles, load_profile


def test_shipped_profiles_load():
    ids = set(builtin_profiles())
    assert {"constant", "fig6-unloading", "preflight", "speed-ramp", "speed-step"} <= ids
    fig6 = load_profile("fig6-unloading")
    speed = fig6.knots["speed_rad_s"] * 30 / np.pi
    # 003 Fig. 6: between -8000 and +8000 rpm, 1.5 mm2 orifice, 50 bar charge, unloaded at 1.2 s
    assert speed.min() == pytest.approx(-8000.0) and speed.max() == pytest.approx(8000.0)
    assert fig6.operating_point["orifice_area_m2"] == pytest.approx(1.5e-6)
    assert fig6.operating_point["charge_pa"] == pytest.approx(50e5)
    t_zero = fig6.knots["time_s"][np.argmax((speed == 0.0) & (fig6.knots["time_s"] > 0.5))]
    assert t_zero == pytest.approx(1.2)
    pre = load_profile("preflight").knots["speed_rad_s"]
    assert pre.min() < 0.0 < pre.max() and pre[-1] == 0.0  # steps both ways, then unloading


@pytest.mark.parametrize(
    "text, key",
    [
        ("[profile]\nid = 'x'\nload = 'pipe'\n", "profile.load"),
        ("[profile]\nid = 'x'\n[knots]\nspeed_rpm = [1.0]\n", "knots.time_s"),
        (
            "[profile]\nid = 'x'\n[knots]\ntime_s = [0.0, 1.0]\nspeed_rpm = [1.0]\n",
            "knots.speed_rpm",
        ),
        (
            "[profile]\nid = 'x'\n[operating_point]\nspeed_furlongs = 3\n",
            "operating_point.speed_furlongs",
        ),
        ("[profile]\nid = 'x'\n[operating_point]\np_a_bar = -5\n", "operating_point.p_a_bar"),
        ("[profile]\nid = 'x'\nduration_s = 0\n", "profile.duration_s"),
        ("[profile\nid = 'x'", "not valid TOML"),
    ],
)
def test_bad_profile_file_gives_one_line(tmp_path: Path, text: str, key: str):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError) as err:
        load_profile(path)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg and key in msg


def test_unknown_profile_id():
    with pytest.raises(ConfigError, match="no such built-in profile"):
        load_profile("no-such-profile")


def test_sensor_model_is_seeded_and_keeps_truth():
    t = np.arange(1000) / 1000.0
    truth = pd.DataFrame({"time_s": t, "p_a_pa": np.full(t.size, 100e5)})
    specs = sensor_specs(["p_a_pa"], "typical", {"p_a_pa": {"bias": 2e5}})
    a, b, c = measure(truth, specs, 1), measure(truth, specs, 1), measure(truth, specs, 2)
    assert np.array_equal(a["p_a_pa"], b["p_a_pa"])  # same seed, same noise
    assert not np.array_equal(a["p_a_pa"], c["p_a_pa"])
    # bias 2 bar; noise 0.1 % of 400 bar FS (sensors.TYPICAL): mean within 4 sigma/sqrt(N)
    assert abs(a["p_a_pa"].mean() - 102e5) < 4 * 0.4e5 / np.sqrt(t.size)
    assert a["p_a_pa"].std() == pytest.approx(0.4e5, rel=0.15)
    held = measure(truth.assign(p_a_pa=t), sensor_specs(["p_a_pa"], "ideal",
                   {"p_a_pa": {"sample_rate_hz": 100.0}}), 0)  # fmt: skip
    assert len(np.unique(held["p_a_pa"])) == 100  # zero-order hold at 100 Hz over 1 s


def test_bad_sensor_override():
    with pytest.raises(ConfigError, match=r"sensors\.p_a_pa\.gain"):
        sensor_specs(["p_a_pa"], "typical", {"p_a_pa": {"gain": 2.0}})


def test_run_has_canonical_channels_truth_and_metadata(pump):
    run = pumpfdi.simulate(pump, "constant", duration_s=0.003, sample_rate_hz=10000.0, seed=7)
    chambers = [f"p_chamber_{i}_pa" for i in range(7)]
    expected = {"time_s", "shaft_angle_rad", "shaft_speed_rad_s", "p_a_pa", "p_b_pa",
                "p_acc_pa", "p_case_pa", "q_a_m3_s", "q_b_m3_s", "q_drain_m3_s",
                "torque_shaft_nm", "temp_fluid_k", *chambers}  # fmt: skip
    assert set(run.data.columns) == expected and run.truth is not None
    assert not run.data["p_a_pa"].equals(run.truth["p_a_pa"])  # typical sensors add noise
    m = run.meta
    assert m["pump_id"] == "eha-mbd7" and m["params_hash"] == pump.params_hash
    assert m["seed"] == 7 and m["faults"] == [] and m["profile"]["id"] == "constant"
    assert m["solver"]["rtol"] == 1e-4 and m["citations"] and m["pumpfdi_version"]
    again = pumpfdi.simulate(pump, "constant", duration_s=0.003, sample_rate_hz=10000.0, seed=7)
    pd.testing.assert_frame_equal(run.data, again.data)  # reproducible from the seed


def test_user_profile_file_and_actuator_and_torque_drive(tmp_path: Path, pump):
    path = tmp_path / "mine.toml"
    path.write_text(
        "[profile]\nid = 'mine'\nload = 'actuator'\nduration_s = 0.03\n"
        "[operating_point]\nload_force_n = 2000.0\n"
        "[knots]\ntime_s = [0.0, 0.01, 0.03]\nspeed_rpm = [0.0, 3000.0, -3000.0]\n",
        encoding="utf-8",
    )
    run = pumpfdi.simulate(pump, path, sample_rate_hz=5000.0, sensors="ideal")
    x = run.truth["jack_pos_m"].to_numpy()
    assert x.max() > 1e-4 and x[-1] < x.max()  # the rod moves out, then back (speed reversal)
    assert run.meta["profile"]["source"] == str(path)
    # Point samples (antialias=0): the first sample is the initial state itself, not the output
    # of the anti-aliasing FIR, whose leading edge extrapolates the start-up ramp.
    torque = pumpfdi.simulate(pump, "torque-start", duration_s=0.05, sample_rate_hz=5000.0,
                              sensors="ideal", antialias=0)  # fmt: skip
    w = torque.truth["shaft_speed_rad_s"].to_numpy()
    assert w[0] == 0.0 and w[-1] > 100.0  # 1 N m accelerates the shaft from rest


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"load": "pipe"}, "load"),
        ({"duration_s": -1.0}, "duration_s"),
        ({"sample_rate_hz": 0.0}, "sample_rate_hz"),
        ({"drive": "wind"}, "drive"),
    ],
)
def test_bad_arguments_one_line(pump, kwargs, match):
    with pytest.raises(ConfigError, match=match):
        pumpfdi.simulate(pump, "constant", **kwargs)


def test_antialias_filter_removes_folded_orders(pump):
    # 20 kHz at 10366 rpm is 115.8 samples per revolution: point samples fold high piston
    # harmonics (slot spikes) onto non-7k orders; the anti-aliasing option (8x oversampling,
    # zero-phase FIR) must remove most of that (measured 0.028 -> 0.004) and keep the mean.
    from pumpfdi.analysis import run_order_spectrum

    def non7(run):
        sp = run_order_spectrum(pumpfdi.Run(run.truth, run.meta), "q_a_m3_s", max_order=30)
        k = sp.orders.astype(int)
        a = sp.amplitude
        ok = k > 0
        return np.sqrt(np.sum(a[ok & (k % 7 != 0)] ** 2) / np.sum(a[ok & (k % 7 == 0)] ** 2))

    kw = {"duration_s": 0.12, "sample_rate_hz": 20000.0, "sensors": "ideal"}
    raw = pumpfdi.simulate(pump, "constant", antialias=0, **kw)
    filt = pumpfdi.simulate(pump, "constant", antialias=8, **kw)  # the default
    assert non7(filt) < 0.3 * non7(raw)
    sl = slice(500, None)  # past the start-up transient
    q_raw, q_filt = raw.truth["q_a_m3_s"][sl].mean(), filt.truth["q_a_m3_s"][sl].mean()
    assert abs(q_filt - q_raw) < 2e-3 * abs(q_raw)  # DC gain 1 (0.2 %: window-edge effects)
    assert filt.meta["antialias_oversampling"] == 8 and len(filt.data) == len(raw.data)


def test_preflight_profile_four_quadrants(pump):
    run = pumpfdi.simulate(pump, "preflight", sample_rate_hz=5000.0, sensors="ideal")
    d = run.truth
    t = d["time_s"].to_numpy()

    def at(ch, t0):
        return float(d[ch].to_numpy()[np.searchsorted(t, t0)])

    # +6000 rpm: A delivers into the orifice (~225 bar over the charge by 002 eq. 17 with the
    # delivered flow), B is fed by its re-feeding check valve near the 50 bar charge; -6000 rpm:
    # the roles reverse. The steps stay below the relief valve's setting (the profile's
    # comment: they are as high as it allows with margin, for the accumulator exchange)
    assert at("p_a_pa", 0.09) > at("p_b_pa", 0.09) + 50e5 and at("q_a_m3_s", 0.09) > 0.0
    assert at("p_b_pa", 0.19) > at("p_a_pa", 0.19) + 50e5 and at("q_a_m3_s", 0.19) < 0.0
    assert 45e5 < at("p_b_pa", 0.09) < 52e5 and 45e5 < at("p_a_pa", 0.19) < 52e5
    relief = pump.circuit.relief_setting_pa
    assert at("p_a_pa", 0.09) - 50e5 > 150e5 and d["p_a_pa"].max() < relief
    # pressure hold at 3000 rpm: settled (the two halves of its last 50 ms agree within 0.5 %)
    # with only the piston pulsation on top (measured 1.6 % peak to peak at 7 x 50 Hz)
    hold = d["p_a_pa"].to_numpy()[(t > 0.30) & (t < 0.35)]
    half = hold.size // 2
    assert abs(hold[:half].mean() - hold[half:].mean()) < 0.005 * hold.mean()
    assert np.ptp(hold) < 0.03 * hold.mean()
    # unloading: ports equal and back at the charge pressure at the end (003 sec. 3.1)
    assert abs(at("p_a_pa", 0.499) - at("p_b_pa", 0.499)) < 0.1e5
    assert abs(at("p_a_pa", 0.499) - 50e5) < 1e5
