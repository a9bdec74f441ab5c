"""The calibration problem as data: the shipped example, parameter paths, one-line errors."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import pumpfdi
from pumpfdi.calibration import load_problem, parse_problem, resolve_parameters
from pumpfdi.errors import ConfigError

PUMP = pumpfdi.load_pump("eha-mbd7")

BASE = """
[problem]
id = "t"
[[parameters]]
path = "leakage.plate_film_um"
lower = 8.0
upper = 20.0
[targets.steady]
[targets.steady.drain_flow]
"""


def _resolve(text: str):
    problem = parse_problem(text, "p.toml")
    return resolve_parameters(problem, PUMP, "p.toml")


def test_shipped_problem_resolves_against_eha_mbd7() -> None:
    problem, source = load_problem("eha-mbd7-acceptance")
    free = resolve_parameters(problem, PUMP, source)
    assert len(free) == 6  # issue 12 benchmark: 6 free parameters
    film = free[0]
    # edge unit um converted on entry: 6..25 um, start = the pump's 12 um (003 Fig. 6)
    assert (film.lower, film.upper) == pytest.approx((6e-6, 25e-6))
    assert film.start == pytest.approx(12e-6)
    clearance = free[1]
    assert clearance.index is None and clearance.n_items == 7  # one value for all 7 pistons
    path, value = clearance.assignment(13e-6, PUMP)
    assert path == "leakage.piston_clearance_m" and value == (13e-6,) * 7
    assert problem.targets.decay is not None and problem.targets.reversal is not None


@pytest.mark.parametrize("scale", ["linear", "log"])
def test_solver_coordinates_round_trip(scale: str) -> None:
    text = BASE.replace("upper = 20.0", f'upper = 20.0\nscale = "{scale}"')
    (film,) = _resolve(text)
    for value in (8e-6, 12e-6, 19.5e-6):
        assert film.from_internal(film.to_internal(value)) == pytest.approx(value, rel=1e-14)
    assert film.to_internal(film.start) == pytest.approx(0.0 if scale == "log" else 1.0)


def test_indexed_array_item() -> None:
    text = BASE.replace("leakage.plate_film_um", "leakage.piston_clearance_um[3]")
    (p,) = _resolve(text)
    assert p.index == 3 and p.name == "leakage.piston_clearance_m[3]"
    assert p.assignment(20e-6, PUMP) == ("leakage.piston_clearance_m[3]", 20e-6)


@pytest.mark.parametrize(
    "edit, expected",
    [
        (("[targets.steady]", "[targets.stedy]"), "p.toml: targets.stedy: unknown key"),
        (("lower = 8.0", "lower = 30.0"), "lower 30 must be < upper 20"),
        (("lower = 8.0", "lower = -1.0"), "outside the schema's range"),
        (("lower = 8.0", "lower = 0.0\nscale = 'log'"), "scale = 'log' needs lower > 0"),
        (("leakage.plate_film_um", "leakage.plate_flim_um"), "did you mean leakage.plate_film_m"),
        (("leakage.plate_film_um", "leak.plate_film_um"), "unknown group 'leak'"),
        (("leakage.plate_film_um", "fluid.name"), "fluid.name is not a real number"),
        (("leakage.plate_film_um", "geometry.n_pistons"), "not a real number"),
        (("leakage.plate_film_um", "leakage.plate_film_um[2]"), "is not an array"),
        (("leakage.plate_film_um", "leakage.piston_clearance_um[7]"), "index 7 out of range 0..6"),
        (
            ("[targets.steady.drain_flow]", "[targets.steady.drain_flow]\nsigma_n_m = 1.0"),
            "drain_flow.sigma_n_m: not a unit of drain_flow, use sigma_l_min",
        ),
        (("[targets.steady.drain_flow]\n", ""), "no quantity"),
        (("[targets.steady]\n[targets.steady.drain_flow]\n", "[targets]\n"), "no target"),
    ],
)
def test_bad_problem_is_one_line(edit: tuple[str, str], expected: str) -> None:
    text = BASE.replace(*edit)
    with pytest.raises(ConfigError) as err:
        _resolve(text)
    message = str(err.value)
    assert expected in message
    assert "\n" not in message and message.startswith("p.toml")


def test_bounds_breaking_a_cross_field_rule_name_the_bound() -> None:
    # eha-mbd7: check_full_open_dp_bar = 1 bar must stay above the cracking pressure (schema)
    text = (
        BASE.replace("leakage.plate_film_um", "circuit.check_cracking_dp_bar")
        .replace("lower = 8.0", "lower = 0.1")
        .replace("upper = 20.0", "upper = 2.0")
    )
    with pytest.raises(ConfigError, match=r"parameters\[0\]\.upper: 2 bar breaks a rule"):
        _resolve(text)


def test_a_parameter_freed_twice_is_refused() -> None:
    text = (
        BASE.replace("leakage.plate_film_um", "leakage.piston_clearance_um")
        + """
[[parameters]]
path = "leakage.piston_clearance_um[2]"
lower = 8.0
upper = 20.0
"""
    )
    # the [[parameters]] table after [targets] is still a top-level array of tables in TOML
    with pytest.raises(ConfigError, match=r"already free as leakage.piston_clearance_um"):
        _resolve(text)


def test_start_outside_bounds() -> None:
    text = BASE.replace("lower = 8.0", "lower = 13.0")  # the pump's film is 12 um
    with pytest.raises(ConfigError, match="outside \\[lower, upper\\]; give start"):
        _resolve(text)


def test_missing_problem_file_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such file or shipped problem"):
        load_problem(tmp_path / "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[problem\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_problem(bad)


def test_digest_changes_with_content() -> None:
    a = parse_problem(BASE, "a")
    b = parse_problem(BASE.replace("upper = 20.0", "upper = 21.0"), "b")
    assert a.digest() != b.digest() and a.digest() == parse_problem(BASE, "c").digest()
    assert not math.isnan(a.targets.steady.detect.min_speed_rad_s)  # type: ignore[union-attr]
