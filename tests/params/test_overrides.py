"""Dotted-path overrides: items, whole arrays, edge units, clear errors for bad paths."""

from __future__ import annotations

import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.params import load_pump, parse_assignment


def test_item_and_scalar_overrides_give_a_new_validated_set() -> None:
    pump = load_pump("eha-mbd7")
    # the two overrides of issue 2 / 003 Fig. 7 (one worn piston) and Fig. 6 (worn plate)
    worn = pump.with_overrides(
        {"leakage.piston_clearance_m[2]": 60e-6, "leakage.plate_film_m": 17e-6}
    )
    assert worn.leakage.piston_clearance_m == (12e-6, 12e-6, 60e-6, 12e-6, 12e-6, 12e-6, 12e-6)
    assert worn.leakage.plate_film_m == 17e-6
    assert pump.leakage.piston_clearance_m[2] == pytest.approx(12e-6)  # original untouched
    assert worn.params_hash != pump.params_hash
    assert worn.provenance["leakage.plate_film_m"].startswith("override: ")
    assert [p for p, _ in worn.overrides] == [
        "leakage.piston_clearance_m[2]",
        "leakage.plate_film_m",
    ]
    assert worn.id == pump.id and worn.source == pump.source


def test_whole_array_and_edge_unit_overrides() -> None:
    pump = load_pump("eha-mbd7")
    new = pump.with_overrides({"leakage.piston_clearance_um": [20, 12, 12, 12, 12, 12, 12]})
    assert new.leakage.piston_clearance_m[0] == pytest.approx(20e-6, rel=1e-12)
    film = pump.with_overrides({"leakage.plate_film_um": 17})
    assert film.leakage.plate_film_m == pytest.approx(17e-6, rel=1e-12)
    named = pump.with_overrides({"fluid.name": "MIL-PRF-5606"})
    assert named.fluid.name == "MIL-PRF-5606"
    # overriding back restores the physics, hence the hash
    back = film.with_overrides({"leakage.plate_film_m": pump.leakage.plate_film_m})
    assert back.params_hash == pump.params_hash


@pytest.mark.parametrize(
    "path,value,message",
    [
        (
            "leakage.piston_clearnce_m",
            1e-6,
            r"override: leakage.piston_clearnce_m: unknown key; "
            r"did you mean leakage.piston_clearance_m\? \(valid keys of leakage: ",
        ),
        (
            "leak.plate_film_m",
            1e-6,
            r"unknown group 'leak'; did you mean leakage\? \(valid: geometry, ",
        ),
        ("leakage.piston_clearance_m[7]", 1e-6, r"index 7 out of range 0\.\.6"),
        ("leakage.plate_film_m[0]", 1e-6, r"is not an array, drop \[0\]"),
        ("leakage.piston_clearance_m", 1e-6, r"is a per-piston array, give \[v0, v1, \.\.\.\]"),
        ("geometry.swash_angle_deg", 12.0, r"renamed, write geometry.tilt_angle_deg instead"),
        ("plate_film_m", 1e-6, r"expected group.key or group.key\[i\]"),
        ("leakage.plate_film_um", "thin", r"must be a number"),
        (
            "leakage.piston_clearance_um[3]",
            900,
            r"override: leakage.piston_clearance_um\[3\]: 900 um is outside \(0, 500\] um",
        ),
        (
            "circuit.accumulator_precharge_bar",
            60,
            r"override: circuit.accumulator_precharge_bar: must be <= charge_pressure_pa 50 bar",
        ),
    ],
)
def test_bad_overrides_name_the_path(path: str, value: object, message: str) -> None:
    with pytest.raises(ConfigError, match=message) as info:
        load_pump("eha-mbd7").with_overrides({path: value})
    assert "\n" not in str(info.value)


def test_parse_assignment_reads_toml_values() -> None:
    assert parse_assignment("leakage.piston_clearance_m[2]=60e-6") == (
        "leakage.piston_clearance_m[2]",
        60e-6,
    )
    assert parse_assignment("leakage.piston_clearance_um = [1, 2]") == (
        "leakage.piston_clearance_um",
        [1, 2],
    )
    assert parse_assignment("fluid.name=MIL-PRF-5606") == ("fluid.name", "MIL-PRF-5606")
    with pytest.raises(ConfigError, match=r"expected dotted\.parameter\.path=VALUE"):
        parse_assignment("leakage.plate_film_m")


def test_removed_land_angle_keys_say_why():
    # issue 10 item 1: the land arcs follow from the plate geometry; an old key is refused
    # with the reason, not silently ignored
    import pumpfdi
    from pumpfdi.errors import ConfigError

    with pytest.raises(ConfigError, match="derived from the plate geometry"):
        pumpfdi.load_pump("eha-mbd7").with_overrides({"leakage.chamber_land_angle_rad": 0.9})
