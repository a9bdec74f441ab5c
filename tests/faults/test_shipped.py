"""Every shipped fault file loads against the real schema and drifts what the issue says."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pumpfdi.faults import apply_fault, load_faults
from pumpfdi.resources import faults_dir
from pumpfdi.units import to_si

FAULTS = load_faults()
PUMP_FAULTS = [f for f in FAULTS.values() if f.kind == "pump"]

# issue 4 "Faults as data": the ids that must ship
REQUIRED = {
    "piston_bore_wear",
    "piston_bore_wear_all",
    "distribution_plate_wear",
    "bearing_degradation",
    "accumulator_precharge_loss",
    "refeed_check_valve_leak",
    "fluid_aeration",
    "pressure_sensor_bias",
}


def test_required_ids_ship_one_file_each() -> None:
    stems = {
        p.name.removesuffix(".toml") for p in faults_dir().iterdir() if p.name.endswith(".toml")
    }
    assert set(FAULTS) >= REQUIRED and stems == set(FAULTS)


@pytest.mark.parametrize("fid", sorted(FAULTS))
def test_symptoms_name_registered_indicators(fid: str) -> None:
    from pumpfdi.signatures import INDICATORS

    spec = FAULTS[fid]
    assert spec.symptoms, f"{fid} claims no symptom"
    for name in spec.symptoms:
        assert name in INDICATORS, f"{fid}: symptom {name} is not an indicator"
        # the indicator's registry entry lists the fault it is claimed for
        assert fid in INDICATORS[name].targets, f"{name} does not list {fid} in its targets"


@pytest.mark.parametrize("spec", PUMP_FAULTS, ids=lambda s: s.id)
def test_severity_zero_is_the_nominal_set(pump, spec) -> None:
    out = apply_fault(pump, spec, 0.0)
    assert out.params_hash == pump.params_hash  # same physics


def _um(x: float) -> float:
    return float(to_si(x, "um"))


def test_end_values_are_the_documented_ones(pump) -> None:
    c0 = pump.leakage.piston_clearance_m
    worn = apply_fault(pump, FAULTS["piston_bore_wear"], 1.0).leakage.piston_clearance_m
    assert worn[0] == _um(60.0) and worn[1:] == c0[1:]  # issue: one piston 12 -> 60 um
    assert c0[0] == pytest.approx(_um(12.0))  # issue/003 3.2: nominal 12 um
    worn3 = apply_fault(pump, FAULTS["piston_bore_wear"].with_scope(piston=3), 1.0)
    assert worn3.leakage.piston_clearance_m[3] == _um(60.0)
    assert worn3.leakage.piston_clearance_m[0] == c0[0]
    every = apply_fault(pump, FAULTS["piston_bore_wear_all"], 1.0).leakage.piston_clearance_m
    assert every == (_um(60.0),) * pump.geometry.n_pistons

    plate = FAULTS["distribution_plate_wear"]
    h0 = pump.leakage.plate_film_m
    assert apply_fault(pump, plate, 1.0).leakage.plate_film_m == pytest.approx(h0 + _um(10.0))
    # issue / 003 Fig. 6: 12 um nominal film, severity 0.5 is the 17 um worn case
    assert apply_fault(pump, plate, 0.5).leakage.plate_film_m == pytest.approx(_um(17.0))

    m0 = pump.bearings.friction_multiplier
    assert (
        apply_fault(pump, FAULTS["bearing_degradation"], 1.0).bearings.friction_multiplier == 4 * m0
    )

    pre = apply_fault(pump, FAULTS["accumulator_precharge_loss"], 1.0).circuit
    assert pre.accumulator_precharge_pa == 0.5 * pump.circuit.accumulator_precharge_pa  # 50 %

    valve = FAULTS["refeed_check_valve_leak"]
    leak = apply_fault(pump, valve, 1.0).circuit
    # issue: ONE valve leaks; the file's "clearly leaking" end value
    assert leak.check_a_leak_area_m2 == float(to_si(0.02, "mm2"))
    assert leak.check_b_leak_area_m2 is None  # the other valve keeps the common value
    assert leak.check_leak_area_m2 == pump.circuit.check_leak_area_m2
    assert pump.circuit.check_leak_area_m2 < leak.check_a_leak_area_m2 < leak.check_area_m2
    other = apply_fault(pump, valve.with_scope(valve="b"), 1.0).circuit
    assert other.check_b_leak_area_m2 == leak.check_a_leak_area_m2
    assert other.check_a_leak_area_m2 is None

    air = apply_fault(pump, FAULTS["fluid_aeration"], 1.0).fluid.air_fraction
    assert air == 0.02  # issue: up to 2 % by volume

    bias = FAULTS["pressure_sensor_bias"]
    assert bias.kind == "sensor" and bias.targets() == ["p_a_pa"]
    assert bias.drifts[0].quantity(1.0, 0.0) == float(to_si(5.0, "bar"))  # issue: 0 -> 5 bar
    assert apply_fault(pump, bias, 1.0) is pump  # a sensor fault leaves the pump alone


def _read(pset, path: str):
    base, _, index = path.partition("[")
    group, key = base.split(".")
    value = getattr(getattr(pset, group), key)
    if index:
        value = value if index == "*]" else value[int(index[:-1])]
    return value


def _scalar_values(pump, spec, s: float) -> list[float]:
    """The drifted targets' values in the set apply_fault returns (unset optional targets
    read as the value they default to)."""
    out = []
    drifted = apply_fault(pump, spec, s)
    for drift, path in zip(spec.drifts, spec.targets(), strict=True):
        v = _read(drifted, path)
        if v is None:  # unset: its nominal_from, or the healthy value the file states (start)
            v = _read(drifted, drift.nominal_from) if drift.nominal_from else drift.start
        out.extend(v if isinstance(v, tuple) else [v])
    return out


@pytest.mark.parametrize("spec", PUMP_FAULTS, ids=lambda s: s.id)
@given(a=st.floats(0.0, 1.0), b=st.floats(0.0, 1.0))
def test_drift_is_monotone_in_severity(pump, spec, a: float, b: float) -> None:
    lo, hi = sorted((a, b))
    v0 = _scalar_values(pump, spec, 0.0)
    v1 = _scalar_values(pump, spec, 1.0)
    vlo, vhi = _scalar_values(pump, spec, lo), _scalar_values(pump, spec, hi)
    for x0, x1, xl, xh in zip(v0, v1, vlo, vhi, strict=True):
        sign = math.copysign(1.0, x1 - x0) if x1 != x0 else 0.0
        assert sign != 0.0 or xl == xh == x0
        assert sign * (xh - xl) >= 0.0  # never moves back as severity grows
        assert min(x0, x1) <= xl <= max(x0, x1)  # stays between the end points


@pytest.mark.parametrize("spec", PUMP_FAULTS, ids=lambda s: s.id)
@given(s=st.floats(0.0, 1.0))
def test_every_severity_gives_a_valid_set(pump, spec, s: float) -> None:
    out = apply_fault(pump, spec, s)  # re-validated by the schema (raises if invalid)
    assert out.meta.id == pump.meta.id


@pytest.mark.parametrize("fid", sorted(FAULTS))
def test_definition_is_json(fid: str) -> None:
    import json

    d = FAULTS[fid].definition()
    assert json.loads(json.dumps(d)) == d and d["id"] == fid  # plain JSON, round trip
