"""Sensitivity, isolability and rankings: a hand-made table with known answers, and the
shipped library (003_d91e7a90c08e2f43.txt 1.2: a sensor fault must not look like a pump fault).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.signatures.rank import format_ranking, heatmap_png, rank, sensitivity

NOISE = np.array([-1.0, 1.0, -1.0, 1.0])  # 4 seeds; sample std (ddof=1) = sqrt(4/3)
STD = float(np.std(NOISE, ddof=1))
# indicator -> (nominal value, noise amplitude); changes per unit severity by fault below
BASE = {
    "q_drain_mean_m3_s": (1e-5, 1e-7),
    "p_ab_still_offset_pa": (0.0, 1e3),
    "torque_mean_n_m": (2.0, 0.01),
    "p_acc_mean_pa": (5e6, 1e3),
}
SLOPES = {
    "wear": {"q_drain_mean_m3_s": 2e-6},
    "bias": {"p_ab_still_offset_pa": 5e5},
    "friction": {"torque_mean_n_m": 0.1, "q_drain_mean_m3_s": 1e-7},
}


def _table() -> pd.DataFrame:
    rows = []
    for mode, slopes in [("nominal", {}), *SLOPES.items()]:
        for sev in [0.0] if mode == "nominal" else [0.5, 1.0]:
            for seed, n in enumerate(NOISE):
                row = {
                    "case_key": f"{mode}{sev}{seed}",
                    "fault_mode": mode,
                    "seed": seed,
                    "condition_id": "c0",
                    "severity_1": sev,
                }
                for name, (value, amp) in BASE.items():
                    row[name] = value + amp * n + slopes.get(name, 0.0) * sev
                rows.append(row)
    return pd.DataFrame(rows)


def test_sensitivity_is_change_per_severity_over_nominal_scatter() -> None:
    s, n_seeds = sensitivity(_table())
    assert n_seeds == 4
    # paired seeds: the noise cancels, slope = SLOPES exactly; scale = amplitude x STD
    assert s.loc["wear", "q_drain_mean_m3_s"] == pytest.approx(2e-6 / (1e-7 * STD))  # 17.3
    assert s.loc["bias", "p_ab_still_offset_pa"] == pytest.approx(5e5 / (1e3 * STD))  # 433
    assert s.loc["friction", "torque_mean_n_m"] == pytest.approx(0.1 / (0.01 * STD))  # 8.66
    assert s.loc["friction", "q_drain_mean_m3_s"] == pytest.approx(1e-7 / (1e-7 * STD))  # 0.87
    assert s.loc["wear", "p_acc_mean_pa"] == 0.0


def test_isolability_and_rankings_of_a_known_table() -> None:
    r = rank(_table(), threshold=3.0)
    assert r.moves.loc["wear"].to_dict() == {
        "q_drain_mean_m3_s": 1,
        "p_ab_still_offset_pa": 0,
        "torque_mean_n_m": 0,
        "p_acc_mean_pa": 0,
    }
    assert r.moves.loc["friction", "q_drain_mean_m3_s"] == 0  # 0.87 sigma < 3: stays put
    assert r.isolability.to_numpy().all() and r.isolated() == ["bias", "friction", "wear"]
    # each moving indicator separates its fault from the 2 others and from healthy (3 pairs);
    # ties broken by |S|: 433 > 17.3 > 8.66; p_acc moves for nothing
    assert r.indicators["indicator"].tolist() == [
        "p_ab_still_offset_pa",
        "q_drain_mean_m3_s",
        "torque_mean_n_m",
        "p_acc_mean_pa",
    ]
    assert r.indicators["separates"].tolist() == [3, 3, 3, 0]
    best = r.sensor_subsets.iloc[0]
    # all three faults need q_drain, p_a and p_b, torque and a speed or angle: 5 channels
    assert (best["isolated"], best["n_channels"]) == (3, 5)
    assert {"q_drain_m3_s", "p_a_pa", "p_b_pa", "torque_shaft_nm"} <= set(
        best["channels"].split(",")
    )
    strict = rank(_table(), threshold=20.0)  # 17.3 sigma no longer counts: wear undetected
    assert not strict.isolability.loc["wear", "wear"] and "wear" not in strict.isolated()


def test_rank_needs_nominal_cases_and_a_positive_threshold() -> None:
    t = _table()
    with pytest.raises(ConfigError, match="needs nominal"):
        rank(t[t["fault_mode"] != "nominal"])
    with pytest.raises(ConfigError, match="--threshold"):
        rank(t, threshold=0.0)


@pytest.fixture(scope="module")
def shipped():
    from pumpfdi.signatures.library import open_library

    return open_library()  # signatures/eha-mbd7, built by `pumpfdi signatures build`


def test_shipped_library_isolates_the_sensor_fault_from_pump_faults(shipped) -> None:
    r = rank(shipped.table)
    pump_faults = [f for f in r.isolability.index if f != "pressure_sensor_bias"]
    assert (
        len(pump_faults) == 10 and r.isolability.loc["pressure_sensor_bias", "pressure_sensor_bias"]
    )
    assert r.isolability.loc["pressure_sensor_bias", pump_faults].all()
    # the still-pump p_a - p_b offset moves for the biased sensor and stays put for every pump
    # fault: the 003 1.2 isolating indicator of a sensor fault
    col = r.moves["p_ab_still_offset_pa"]
    assert col["pressure_sensor_bias"] == 1 and (col[pump_faults] == 0).all()


def test_heatmap_png_and_text(shipped, tmp_path: Path) -> None:
    r = rank(shipped.table)
    out = heatmap_png(r, tmp_path / "h.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = format_ranking(r)
    assert "isolated faults" in text and "pressure_sensor_bias" in text


def test_shipped_library_matches_the_current_code(shipped) -> None:
    # every case key of the shipped design, computed from today's parameter set, fault files,
    # profile and code version, is in the library: regenerate it (signatures/README.md) after
    # changing any of them
    from pumpfdi.signatures.build import keyed_cases
    from pumpfdi.signatures.sweep import SweepDesign

    raw = shipped.manifest["design"]
    design = SweepDesign(**{k: tuple(v) if isinstance(v, list) else v for k, v in raw.items()})
    keys = {k for k, _, _ in keyed_cases(design)}
    assert keys == set(shipped.table["case_key"])


def test_shipped_rows_are_reproduced_by_the_current_code(shipped) -> None:
    # golden regression (STYLE.md 8): re-simulate two shipped cases and compare every
    # indicator. Same code and inputs give the same numbers on this machine; rtol 1e-3 leaves
    # room for platform rounding, which the adaptive step control (rtol 1e-4) can amplify to
    # about the integrator tolerance, while a changed model or indicator moves values more;
    # values near zero are compared against 1e-3 of the indicator's range in the library
    from pumpfdi.signatures.execute import simulate_case
    from pumpfdi.signatures.rank import health_indicators

    t = shipped.table
    names = health_indicators(t)
    for mode in ("nominal", "pressure_sensor_bias"):
        row = t[(t["fault_mode"] == mode) & (t["seed"] == 0) & (t["condition_id"] == "c0")]
        row = row.sort_values("severity_1").iloc[-1]
        faults = [[row["fault_1"], row["severity_1"]]] if row["fault_1"] else []
        case = {
            "key": row["case_key"],
            "faults": faults,
            "condition_id": "c0",
            "seed": 0,
            "condition": shipped.manifest["design"]["conditions"][0],
        }
        values, _ = simulate_case(shipped.manifest["design"], case)
        got = np.array([values[n] for n in names], dtype=float)
        want = row[names].to_numpy(dtype=float)
        scale = t[names].abs().max().to_numpy(dtype=float)  # an indicator's range in the library
        tol = 1e-3 * (np.abs(want) + scale)  # near-zero values (debiased asymmetries) included
        ok = (np.abs(got - want) <= tol) | (np.isnan(got) & np.isnan(want))
        assert ok.all(), f"{mode}: {[n for n, g in zip(names, ok, strict=True) if not g]}"
