"""Integration: every shipped fault moves the indicators it claims, monotonically, in the
simulated ``preflight`` profile (003_d91e7a90c08e2f43.txt 1.2: diagnose in well-known,
repeatable pre-flight conditions); the bearing defects, whose symptoms are vibration
indicators, at a steady test point with the vibroacoustic chain.

Common random numbers: the same sensor-noise seed at every severity, so that the comparison
sees the fault and not the noise (at severity steps of 0.25 some effects, e.g. the accumulator
pressure RMS under precharge loss, are below the noise of one 0.5 s run).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

SEVERITIES = (0.0, 0.5, 1.0)


def _steady(spec: Any) -> bool:
    """A fault whose symptoms are vibration indicators (simulated at a steady test point, not
    on the pre-flight cycle the isolation checks below compare)."""
    return any(n.startswith(("accel_", "env_")) for n in spec.symptoms)


@pytest.fixture(scope="module")
def table() -> dict[str, list[Any]]:
    pumpfdi = pytest.importorskip("pumpfdi")
    try:
        simulate = pumpfdi.simulate
    except (AttributeError, ImportError) as exc:
        pytest.skip(f"pumpfdi.simulate is not available yet ({exc})")
    from pumpfdi.faults import apply_fault, apply_sensor_faults, fault_records, load_faults
    from pumpfdi.signatures import indicators

    pump = pumpfdi.load_pump("eha-mbd7")
    d = pump.geometry.displacement_m3_rad
    out: dict[str, list[Any]] = {}
    nominal = None
    for fid, spec in load_faults().items():
        rows = []
        vib = _steady(spec)
        for s in SEVERITIES:
            if s == 0.0 and nominal is not None and not vib:
                rows.append(nominal)
                continue
            faults = [(spec, s)]
            # bearing defects are diagnosed at a steady test point (envelope analysis needs a
            # steady speed and a sample rate above the housing modes: 50 kHz, 0.2 s at the
            # constant profile's 10366 rpm); every other fault on the 003 1.2 pre-flight cycle
            run = simulate(
                apply_fault(pump, spec, s),
                "constant" if vib else "preflight",
                sample_rate_hz=50_000.0 if vib else 20_000.0,
                seed=1,
                faults=fault_records(faults),
            )
            if vib:
                # vibration symptoms (bearing defects): the vibroacoustic chain adds them
                from pumpfdi.vibro import add_vibration

                run = add_vibration(run, apply_fault(pump, spec, s))
            row = indicators(apply_sensor_faults(run, faults), displacement_m3_rad=d).iloc[0]
            rows.append(row)
            if s == 0.0 and not vib:
                nominal = row
        out[fid] = [spec, rows]
    return out


@pytest.mark.slow
def test_claimed_symptoms_move_monotonically(table) -> None:
    bad = []
    for fid, (spec, rows) in table.items():
        for name, direction in spec.symptoms.items():
            v = np.array([r[name] for r in rows], dtype=float)
            steps = np.diff(v)
            ok = bool(np.all(steps > 0) if direction == "up" else np.all(steps < 0))
            if not ok:
                bad.append(f"{fid}: {name} should go {direction}: {v.tolist()}")
    assert not bad, "; ".join(bad)


@pytest.mark.slow
def test_asymmetry_isolates_single_piston_wear(table) -> None:
    # 003 1.2: the best indicators change for one fault and stay put for the others. Uniform
    # wear keeps the 7-fold symmetry; only single-piston wear creates non-7 orders. Checked
    # on port pressure A (a monitored EHA signal, 003 3.1) and on the drain flow: smooth
    # signals. The port flows carry sharp slot-transition spikes whose high orders alias onto
    # low orders when the sample rate is a whole multiple of the shaft frequency (20 kHz at
    # 3000 rpm: 400 samples/rev), so they are not used for this isolation check.
    for name in ("p_a_order_asym", "q_drain_order_asym"):
        single = table["piston_bore_wear"][1][-1][name]
        assert single > 0.5, name  # measured 0.99 and 0.94
        for fid, (spec, rows) in table.items():
            if fid != "piston_bore_wear" and not _steady(spec):
                assert rows[-1][name] < 0.05 * single, (fid, name)  # measured < 0.002


@pytest.mark.slow
def test_sensor_bias_is_isolated_from_pump_faults(table) -> None:
    # the sensor fault moves the unloaded port-pressure offset by its 5 bar; no pump fault
    # moves it by more than the 0.1 bar resolution class of the typical sensors
    bias = table["pressure_sensor_bias"][1][-1]["p_ab_still_offset_pa"]
    assert bias == pytest.approx(5e5, abs=0.1e5)
    for fid, (spec, rows) in table.items():
        if fid != "pressure_sensor_bias" and not _steady(spec):
            assert abs(rows[-1]["p_ab_still_offset_pa"]) < 0.1e5, fid
