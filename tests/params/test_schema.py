"""Schema rules: every bound and cross-field rule rejects a bad file naming the key broken.

Each case edits one line of the built-in eha-mbd7 file and expects a one-line ConfigError
``pump.toml: <key as written>: <rule>``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from pathlib import Path

import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.params import Interval, load_pump
from pumpfdi.params.schema import ParameterSet

# (old line, new line, key the message must name, text the rule must contain)
BOUNDS = [
    ("n_pistons = 7", "n_pistons = 2", "geometry.n_pistons", r"outside \[3, 15\]"),
    (
        "tilt_angle_deg = 20.0",
        "tilt_angle_deg = 50.0",
        "geometry.tilt_angle_deg",
        r"50 deg is outside",
    ),
    ("plate_film_um = 12.0", "plate_film_um = -1.0", "leakage.plate_film_um", "outside"),
    ("plate_film_um = 12.0", "plate_film_um = nan", "leakage.plate_film_um", "outside"),
    (
        "piston_clearance_um = [12.0, 12.0, 12.0",
        "piston_clearance_um = [12.0, 12.0, 900.0",
        r"leakage.piston_clearance_um\[2\]",
        r"900 um is outside \(0, 500\] um",
    ),
    ("polytropic_index = 1.4", "polytropic_index = 0.9", "circuit.polytropic_index", "outside"),
    (
        "friction_multiplier = 1.0",
        "friction_multiplier = -1.0",
        "bearings.friction_multiplier",
        "outside",
    ),
    ("air_fraction = 0.002", "air_fraction = 0.5", "fluid.air_fraction", "outside"),
]

CROSS = [
    ("r2_mm = 13.65", "r2_mm = 12.0", "geometry.r2_mm", "must be > r1_m"),
    ("r4_mm = 16.85", "r4_mm = 15.0", "geometry.r4_mm", "must be > r3_m"),
    (
        "pitch_radius_mm = 14.65",
        "pitch_radius_mm = 17.0",
        "geometry.pitch_radius_mm",
        "between r2_mm and r3_mm",
    ),
    (
        "piston_diameter_mm = 7.0",
        "piston_diameter_mm = 13.0",
        "geometry.piston_diameter_mm",
        "bores would intersect",
    ),
    (
        "port_width_deg = 30.0",
        "port_width_deg = 52.0",
        "geometry.port_width_deg",
        "neighbouring ports overlap",
    ),
    (
        "slot_a_end_deg = 162.0",
        "slot_a_end_deg = 10.0",
        "geometry.slot_a_end_deg",
        "must be ordered",
    ),
    (
        "slot_b_start_deg = 198.0",
        "slot_b_start_deg = 190.0",
        "geometry.slot_b_start_deg",
        "would join slots A and B",
    ),
    (
        "slot_a_start_deg = 18.0",
        "slot_a_start_deg = 2.0",
        "geometry.slot_a_start_deg",
        "groove_angle_deg must be >= 0",
    ),
    (
        "groove_area_mm2 = 0.5",
        "groove_area_mm2 = 14.0",
        "geometry.groove_area_mm2",
        "must be < slot_full_area_mm2",
    ),
    (
        "slot_full_area_mm2 = 14.0",
        "slot_full_area_mm2 = 16.0",
        "geometry.slot_full_area_mm2",
        "<= barrel_hole_area_mm2",
    ),
    (
        "barrel_hole_area_mm2 = 15.34",
        "barrel_hole_area_mm2 = 40.0",
        "geometry.barrel_hole_area_mm2",
        "piston area",
    ),
    (
        "barrel_hole_area_mm2 = 15.34",
        "barrel_hole_area_mm2 = 18.0",
        "geometry.barrel_hole_area_mm2",
        r"implies a port 35.1988 deg wide .* port_width_deg is 30 deg: they must agree within 10%",
    ),
    (
        'name = "MIL-PRF-83282"',
        'name = "castor oil"',
        "fluid.name",
        "unknown fluid 'castor oil'.*MIL-PRF-5606",
    ),
    ('type = "deep-groove-ball-60"', 'type = "plain"', "bearings.type", "unknown bearing type"),
    (
        "outer_diameter_mm = 28.0",
        "outer_diameter_mm = 10.0",
        "bearings.outer_diameter_mm",
        "must be > bore_mm",
    ),
    (
        "static_load_rating_n = 2360.0",
        "",
        "bearings.static_load_rating_n",
        "required for deep groove",
    ),
    (
        "accumulator_precharge_bar = 40.0",
        "accumulator_precharge_bar = 60.0",
        "circuit.accumulator_precharge_bar",
        "<= charge_pressure_bar 50 bar",
    ),
    (
        "relief_setting_bar = 380.0",
        "relief_setting_bar = 40.0",
        "circuit.relief_setting_bar",
        "> charge_pressure_bar",
    ),
    (
        "check_full_open_dp_bar = 1.0",
        "check_full_open_dp_bar = 0.2",
        "circuit.check_full_open_dp_bar",
        "> check_cracking_dp_bar",
    ),
    (
        "check_leak_area_mm2 = 0.0",
        "check_leak_area_mm2 = 30.0",
        "circuit.check_leak_area_mm2",
        "< check_area_mm2",
    ),
    (
        "max_fluid_temp_degc = 135.0",
        "max_fluid_temp_degc = -50.0",
        "limits.max_fluid_temp_degc",
        "> min_fluid_temp_degc",
    ),
    (
        "piston_clearance_um = [12.0, 12.0, 12.0, 12.0, 12.0, 12.0, 12.0]",
        "piston_clearance_um = [12.0, 12.0, 12.0, 12.0, 12.0, 12.0]",
        "leakage.piston_clearance_um",
        "has 6 values, geometry.n_pistons is 7",
    ),
    (
        "piston_eccentricity_ratio = [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]",
        "piston_eccentricity_ratio = [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]",
        "leakage.piston_eccentricity_ratio",
        "has 8 values",
    ),
    (
        "piston_clearance_um = [12.0, 12.0, 12.0, 12.0, 12.0, 12.0, 12.0]",
        "piston_clearance_um = [12.0, 12.0, 12.0, 12.0, 400.0, 12.0, 12.0]",
        r"leakage.piston_clearance_um\[4\]",
        "must be < 0.1 x piston radius",
    ),
    (
        "piston_eccentricity_ratio = [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]",
        "piston_eccentricity_ratio = [0.2, 0.95, 0.2, 0.2, 0.2, 0.2, 0.2]",
        r"leakage.piston_eccentricity_ratio\[1\]",
        "<= leakage.eccentricity_max_ratio",
    ),
    (
        "contact_height_um = 2.0",
        "contact_height_um = 20.0",
        "barrel.contact_height_um",
        "< leakage.plate_film_um",
    ),
    (
        "max_pressure_bar = 350.0",
        "max_pressure_bar = 30.0",
        "limits.max_pressure_bar",
        "> circuit.charge_pressure_bar",
    ),
    (
        "reference_temp_degc = 40.0",
        "reference_temp_degc = 150.0",
        "fluid.reference_temp_degc",
        "fluid temperature range",
    ),
    ("schema_version = 1", "schema_version = 2", "meta.schema_version", "must be 1"),
]

STRUCTURE = [
    (
        "r1_mm = 12.45",
        "r1_mm = 12.45\nfoo_mm = 1.0",
        "geometry.foo_mm",
        r"unknown key \(valid keys: kinematics",
    ),
    ("r1_mm = 12.45", "r1_mm = 12.45\nr1_m = 0.01245", "geometry.r1_m", "given twice"),
    (
        "tilt_angle_deg = 20.0",
        "swash_angle_deg = 20.0",
        "geometry.swash_angle_deg",
        "renamed, write geometry.tilt_angle_deg",
    ),
    (
        "plate_film_um = 12.0",
        "plate_gap_um = 12.0",
        "leakage.plate_gap_um",
        "renamed, write leakage.plate_film_um",
    ),
    ("[shaft]", "[shafts]", "shafts", r"unknown table; did you mean \[shaft\]"),
    ("n_pistons = 7", "n_pistons = 7.5", "geometry.n_pistons", "valid integer"),
    ("n_pistons = 7", 'n_pistons = "7"', "geometry.n_pistons", "valid integer"),
    (
        'kinematics = "bent-axis"',
        'kinematics = "radial"',
        "geometry.kinematics",
        "'bent-axis' or 'swash-plate'",
    ),
    (
        "piston_diameter_mm = 7.0",
        'piston_diameter_mm = "7"',
        "geometry.piston_diameter_mm",
        "must be a number in mm",
    ),
    ("bore_mm = 12.0\n", "", "bearings.bore_mm", "missing"),
    (
        'kinematics = "003 sec. II: fixed-displacement, axial-piston, bent-axis pump"',
        'kinematics = "a datasheet"',
        "provenance.geometry.kinematics",
        "must start with a meta.references key",
    ),
    (
        'n_pistons = "003 sec. II: symmetrical 7-pistons pump"',
        'n_pistons = "003 sec. II: symmetrical 7-pistons pump"\nwheels = "assumed: x"',
        "provenance.geometry.wheels",
        "names no parameter",
    ),
]


# Messages name every key as the file wrote it (edge units: r1_mm, charge_pressure_bar), never
# by its SI field name (issue 14 item 7).
def _expect(path: Path, key: str, rule: str) -> None:
    with pytest.raises(ConfigError) as info:
        load_pump(path)
    message = str(info.value)
    assert "\n" not in message, "one line"
    assert message.startswith(f"{path}: "), message
    head = message[len(str(path)) + 2 :]
    assert re.match(rf"{key}: .*{rule}", head), message


@pytest.mark.parametrize("old,new,key,rule", BOUNDS, ids=[c[2] for c in BOUNDS])
def test_bounds_rejected_naming_the_key(
    variant: Callable[..., Path], old: str, new: str, key: str, rule: str
) -> None:
    _expect(variant((old, new)), key, rule)


@pytest.mark.parametrize("old,new,key,rule", CROSS, ids=[c[2] for c in CROSS])
def test_cross_field_rules_rejected_naming_the_key(
    variant: Callable[..., Path], old: str, new: str, key: str, rule: str
) -> None:
    _expect(variant((old, new)), key, rule)


@pytest.mark.parametrize("old,new,key,rule", STRUCTURE, ids=[c[2] for c in STRUCTURE])
def test_unknown_renamed_and_mistyped_keys(
    variant: Callable[..., Path], old: str, new: str, key: str, rule: str
) -> None:
    _expect(variant((old, new)), key, rule)


def test_toml_syntax_error_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "broken.toml"
    path.write_text("[geometry\nn_pistons = 7\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"broken\.toml: TOML syntax: .*line 1"):
        load_pump(path)


def test_si_and_edge_keys_are_the_same_field(variant: Callable[..., Path]) -> None:
    # 7.0 mm written as 0.007 m: identical physics, hence identical hash
    si = load_pump(variant(("piston_diameter_mm = 7.0", "piston_diameter_m = 0.007")))
    assert si.geometry.piston_diameter_m == pytest.approx(7e-3, rel=1e-15)
    assert si.params_hash == load_pump("eha-mbd7").params_hash


def test_hash_ignores_meta_and_provenance_but_not_values(variant: Callable[..., Path]) -> None:
    base = load_pump("eha-mbd7")
    relabelled = load_pump(
        variant(
            ('id = "eha-mbd7"', 'id = "my-pump"'),
            ("assumed: 7 mm chosen", "assumed: seven mm chosen"),
        )
    )
    assert relabelled.params_hash == base.params_hash
    assert len(base.params_hash) == 64 and int(base.params_hash, 16) >= 0
    changed = load_pump(variant(("plate_film_um = 12.0", "plate_film_um = 12.5")))
    assert changed.params_hash != base.params_hash


def test_sets_are_frozen() -> None:
    pump = load_pump("eha-mbd7")
    with pytest.raises(Exception, match="frozen"):
        pump.geometry.n_pistons = 9  # type: ignore[misc]


def test_interval_semantics() -> None:
    # closed/open ends as in sklearn's Interval; non-finite values never inside
    assert Interval(0.0, 1.0, closed="left").contains(0.0)
    assert not Interval(0.0, 1.0, closed="left").contains(1.0)
    assert Interval(0.0, None, closed="neither").contains(1e300)
    assert not Interval(None, None).contains(math.inf)
    assert Interval(1e-6, 5e-4, closed="right").format("um") == "(1, 500] um"


def test_python_construction_validates_too() -> None:
    data = load_pump("eha-mbd7").model_dump()
    data["geometry"]["r3_m"] = data["geometry"]["r2_m"]
    with pytest.raises(ValueError, match="r3_m"):
        ParameterSet.model_validate(data)


def test_nested_reference_errors_name_the_item(variant: Callable[..., Path]) -> None:
    path = variant(('doi = "10.1115/FPMC2014-7803"', 'doi = "FPMC2014-7803"'))
    with pytest.raises(ConfigError, match=r"meta\.references\[0\]\.doi: String should match"):
        load_pump(path)


def test_every_numeric_field_declares_bounds() -> None:
    from pumpfdi.params import field_bounds, field_paths

    pump = load_pump("eha-mbd7")
    for path in field_paths():
        group, name = path.split(".")
        value = getattr(getattr(pump, group), name)
        numeric = isinstance(value, int | float | tuple) and not isinstance(value, bool)
        if numeric or value is None:
            assert field_bounds(path) is not None, f"{path} has no Interval"
        else:
            assert field_bounds(path) is None, path
