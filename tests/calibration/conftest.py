"""Simulated acceptance-test data with hidden parameter changes (cached per session).

A short bench test in the circuit of the shipped ``acceptance`` profile (orifice load, 50 bar
charge, 40 degC): the 003 Fig. 6 unloading decay, a blocked-port reversal +-500 rpm, then four
steady points (4000 and 8000 rpm, orifice areas for about 150 / 250 and 100 / 250 bar with the
nominal pump). The "measured" pump
has a worn plate film (13.5 um instead of 12, 003 Fig. 6 goes to 17) and 1.4 x the bearing
friction; the data are recorded with the typical sensors (noise, 16-bit resolution) and the
anti-aliasing filter. Drain flow and torque are compared (pressure-state quantities, converged
at rtol 1e-5, docs/calibration.md), so the data are simulated at rtol 1e-5.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import pumpfdi
from pumpfdi.prototype import SolverSettings
from pumpfdi.prototype.profiles import parse_profile
from pumpfdi.run import Run

HIDDEN = {"leakage.plate_film_m": 13.5e-6, "bearings.friction_multiplier": 1.4}

MINI_PROFILE = """
[profile]
id = "mini-acceptance"
load = "orifice"
drive = "speed"
duration_s = 0.88
[operating_point]
charge_bar = 50.0
temp_degc = 40.0
[knots]
time_s = [0.0, 0.02, 0.045, 0.05, 0.16, 0.165, 0.20, 0.22, 0.52, 0.54, 0.56,
          0.57, 0.64, 0.65, 0.72, 0.73, 0.80, 0.81, 0.88]
speed_rpm = [0.0, 4000, 4000, 0.0, 0.0, 0.0, 500, 500, -500, -500, 0.0,
             4000, 4000, 4000, 4000, 8000, 8000, 8000, 8000]
orifice_area_mm2 = [1.5, 1.5, 1.5, 1.5, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                    1.22, 1.22, 0.87, 0.87, 3.19, 3.19, 1.90, 1.90]
"""

PROBLEM = """
[problem]
id = "mini"
pump = "eha-mbd7"

[[parameters]]
path = "leakage.plate_film_um"
lower = 8.0
upper = 20.0

[[parameters]]
path = "bearings.friction_multiplier"
lower = 0.3
upper = 4.0
scale = "log"

[[parameters]]
path = "circuit.relief_setting_bar"     # 380 bar: never reached in this test
lower = 360.0
upper = 400.0

[targets.steady]
min_points = 4
[targets.steady.detect]
min_duration_s = 0.03
[targets.steady.drain_flow]
sigma_rel = 0.01
sigma_l_min = 0.005
[targets.steady.shaft_torque]
sigma_rel = 0.005
sigma_n_m = 0.005

[targets.decay]
orifice_area_mm2 = 1.5
compare_s = 0.06

[targets.reversal]
half_window_s = 0.14

[solver]
max_nfev = 15
"""


@pytest.fixture(scope="session")
def mini_data(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The hidden-change bench run as a Parquet Run file."""
    pump = pumpfdi.load_pump("eha-mbd7").with_overrides(HIDDEN)
    profile = parse_profile(MINI_PROFILE, "mini")
    run = pumpfdi.simulate(
        pump, profile, sample_rate_hz=10000.0, seed=11, solver=SolverSettings(rtol=1e-5)
    )
    path = tmp_path_factory.mktemp("calibration") / "mini.parquet"
    run.to_parquet(path)
    return path


@pytest.fixture(scope="session")
def mini_problem(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("problem") / "mini.toml"
    path.write_text(PROBLEM, encoding="utf-8")
    return path


def read(path: Path) -> Run:
    """A Run file."""
    return Run.read_parquet(path)
