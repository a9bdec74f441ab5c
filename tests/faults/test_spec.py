"""Bad fault files give one clear line naming the file and the key; drift laws; --fault parsing."""

from __future__ import annotations

from pathlib import Path

import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.faults import drift_fraction, load_fault, load_faults, parse_fault_args

GOOD = """\
id = "{id}"
kind = "pump"
description = "A test fault drifting one piston clearance."
reference = "003_d91e7a90c08e2f43.txt 3.2"

[scope]
piston = 0

[[drift]]
path = "leakage.piston_clearance_m[{{piston}}]"
op = "set"
law = "linear"
start = "nominal"
end = 60.0
unit = "um"

[symptoms]
q_a_order_asym = "up"
"""


def write(tmp_path: Path, text: str, name: str = "bad_fault") -> Path:
    path = tmp_path / f"{name}.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_good_template_loads(tmp_path: Path, pump) -> None:
    spec = load_fault(write(tmp_path, GOOD.format(id="bad_fault")))
    assert spec.targets() == ["leakage.piston_clearance_m[0]"]


BAD = {
    # case: (replace this, with this, key the message must name)
    "unknown top key": ('kind = "pump"', 'kind = "pump"\ncolour = "red"', "colour"),
    "unknown drift key": ('op = "set"', 'op = "set"\nslope = 2.0', "drift[0].slope"),
    "unknown group": ("leakage.piston", "leekage.piston", "drift[0].path"),
    "unknown parameter": ("piston_clearance_m", "piston_clearence_m", "drift[0].path"),
    "index on a scalar": (
        "leakage.piston_clearance_m[{piston}]",
        "leakage.plate_film_m[0]",
        "drift[0].path",
    ),
    "per-piston without index": (
        "leakage.piston_clearance_m[{piston}]",
        "leakage.piston_clearance_m",
        "drift[0].path",
    ),
    "placeholder without scope": ("[scope]\npiston = 0", "", "drift[0].path"),
    "set value outside schema bounds": (
        "end = 60.0",
        "end = 900.0",
        "drift[0].end: 900 is outside the bounds (0, 500] um",
    ),
    "unit of another quantity": ('unit = "um"', 'unit = "bar"', "drift[0].unit"),
    "unknown unit": ('unit = "um"', 'unit = "florp"', "drift[0].unit"),
    "unknown law": ('law = "linear"', 'law = "sigmoid"', "drift[0].law"),
    "step beyond severity 1": ('law = "linear"', 'law = "step"\nat = 1.5', "drift[0].at"),
    "negative exponential rate": (
        'law = "linear"',
        'law = "exponential"\nrate = -1.0',
        "drift[0].rate",
    ),
    "severity grid out of range": (
        'kind = "pump"',
        'kind = "pump"\nseverities = [0.0, 1.2]',
        "severities[1]",
    ),
    "bad symptom direction": (
        'q_a_order_asym = "up"',
        'q_a_order_asym = "sideways"',
        "symptoms.q_a_order_asym",
    ),
    "missing end": ("end = 60.0\n", "", "drift[0].end"),
    "renamed key": (
        "leakage.piston_clearance_m[{piston}]",
        "leakage.plate_gap_m",
        "leakage.plate_film_m",
    ),
    "scale with nominal start": ('op = "set"', 'op = "scale"', "drift[0]: start = 'nominal'"),
    "scale with unit": (
        'op = "set"\nlaw = "linear"\nstart = "nominal"',
        'op = "scale"\nlaw = "linear"\nstart = 1.0',
        "drift[0]: op = 'scale' takes dimensionless factors",
    ),
}


@pytest.mark.parametrize("case", BAD, ids=BAD)
def test_bad_file_gives_one_line_naming_file_and_key(tmp_path: Path, pump, case: str) -> None:
    old, new, key = BAD[case]
    text = GOOD.format(id="bad_fault")
    assert old in text, case
    path = write(tmp_path, text.replace(old, new))
    with pytest.raises(ConfigError) as err:
        load_fault(path)
    msg = str(err.value)
    assert "\n" not in msg, msg
    assert str(path) in msg and key in msg, msg


def test_id_must_match_file_name(tmp_path: Path, pump) -> None:
    with pytest.raises(ConfigError, match=r"other\.toml: id: 'bad_fault' must equal"):
        load_fault(write(tmp_path, GOOD.format(id="bad_fault"), name="other"))


def test_toml_syntax_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="TOML syntax"):
        load_fault(write(tmp_path, "id = "))
    with pytest.raises(ConfigError, match="file not found"):
        load_fault(tmp_path / "nope.toml")


def test_sensor_fault_needs_a_channel(tmp_path: Path) -> None:
    text = GOOD.format(id="bad_fault").replace('kind = "pump"', 'kind = "sensor"')
    with pytest.raises(ConfigError, match=r"drift\[0\]: a sensor fault alters a channel"):
        load_fault(write(tmp_path, text))
    text = text.replace('path = "leakage.piston_clearance_m[{piston}]"', 'channel = "p_z_pa"')
    with pytest.raises(ConfigError, match=r"drift\[0\]\.channel: 'p_z_pa' is not"):
        load_fault(write(tmp_path, text))


def test_folder_of_faults(tmp_path: Path, pump) -> None:
    write(tmp_path, GOOD.format(id="bad_fault"))
    assert list(load_faults(tmp_path)) == ["bad_fault"]
    with pytest.raises(ConfigError, match="not a folder"):
        load_faults(tmp_path / "missing")


# ------------------------------------------------------------------------------ drift laws


@pytest.mark.parametrize("law", ["linear", "ramp", "exponential", "step"])
def test_law_end_points(law: str) -> None:
    assert drift_fraction(law, 0.0) == 0.0 and drift_fraction(law, 1.0) == 1.0  # definition


def test_law_values_and_range() -> None:
    assert drift_fraction("exponential", 0.5, rate=2.0) == pytest.approx(
        (2.718281828459045 - 1) / (2.718281828459045**2 - 1)  # (e^1 - 1)/(e^2 - 1), by hand
    )
    assert drift_fraction("step", 0.29, at=0.3) == 0.0 and drift_fraction("step", 0.3, at=0.3) == 1
    with pytest.raises(ConfigError, match="severity"):
        drift_fraction("linear", 1.01)


# ------------------------------------------------------------------------------ --fault


def test_parse_fault_args_combined_and_scoped(pump) -> None:
    got = parse_fault_args(
        ["piston_bore_wear=0.5", "bearing_degradation=1", "piston_bore_wear[piston=all]=0.1"]
    )
    assert [(f.spec.id, f.severity) for f in got] == [
        ("piston_bore_wear", 0.5),
        ("bearing_degradation", 1.0),
        ("piston_bore_wear", 0.1),
    ]
    assert got[2].spec.targets() == ["leakage.piston_clearance_m[*]"]


@pytest.mark.parametrize(
    "arg,reason",
    [
        ("piston_bore_wear", "expected ID=SEVERITY"),
        ("no_such_fault=0.5", "unknown fault 'no_such_fault'"),
        ("piston_bore_wear=1.5", "outside [0, 1]"),
        ("piston_bore_wear=half", "must be a number"),
        ("piston_bore_wear[barrel=2]=0.5", "scope.barrel: unknown"),
        ("piston_bore_wear[piston=-1]=0.5", "must be an index"),
    ],
)
def test_parse_fault_args_errors(arg: str, reason: str) -> None:
    with pytest.raises(ConfigError) as err:
        parse_fault_args([arg])
    assert reason in str(err.value) and "\n" not in str(err.value)


OPTIONAL = """\
id = "density_drift"
kind = "pump"
description = "A test fault drifting an optional parameter."
reference = "test"

[[drift]]
path = "fluid.density_kg_m3"
op = "scale"
end = 1.1
{extra}
"""


def test_unset_optional_target_needs_nominal_from(tmp_path: Path, pump) -> None:
    from pumpfdi.faults import apply_fault

    assert pump.fluid.density_kg_m3 is None  # eha-mbd7 takes it from the fluid registry
    spec = load_fault(write(tmp_path, OPTIONAL.format(extra=""), name="density_drift"))
    with pytest.raises(ConfigError, match=r"fluid\.density_kg_m3 is not set in eha-mbd7"):
        apply_fault(pump, spec, 1.0)
    bad = OPTIONAL.format(extra='nominal_from = "leakage.plate_film_m"')
    with pytest.raises(ConfigError, match=r"drift\[0\]\.nominal_from: .* not in the unit"):
        load_fault(write(tmp_path, bad, name="density_drift"))


def test_scope_values_are_indices_or_names(pump) -> None:
    spec = load_faults()["piston_bore_wear"]
    assert spec.with_scope(piston="all").targets() == ["leakage.piston_clearance_m[*]"]
    for value in ("A", True, -1):
        with pytest.raises(ConfigError, match=r"scope\.piston"):
            spec.with_scope(piston=value)
    with pytest.raises(ConfigError, match=r"index \[a\] must be a number"):
        spec.with_scope(piston="a")  # a name where the path needs an index
    valve = load_faults()["refeed_check_valve_leak"]
    with pytest.raises(ConfigError, match="circuit has no parameter 'check_c_leak_area_m2'"):
        valve.with_scope(valve="c")
