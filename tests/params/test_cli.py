"""``pumpfdi params list|show|check`` through ``main([...])`` (STYLE.md section 8: cli)."""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest

from pumpfdi.cli import main


def test_list_names_every_builtin(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["params", "list"]) == 0
    out = capsys.readouterr().out
    for set_id in ("eha-mbd7", "swash-10", "swash-9-71cc"):
        assert set_id in out
    assert "2.700 cm3/rev" in out  # 003 sec. II: about 2.7 cm3/rev


def test_show_prints_edge_units_and_provenance(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["params", "show", "eha-mbd7"]) == 0
    out = capsys.readouterr().out
    assert "piston_clearance_um" in out and "[12, 12, 12, 12, 12, 12, 12] um" in out
    assert "003 sec. 3.2" in out  # provenance printed beside the value
    assert "charge_pressure_bar                50 bar" in out
    assert "displacement" in out and "cm3/rev" in out
    assert "doi:10.1115/FPMC2014-7803" in out


def test_show_json_parses_with_si_values(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["params", "show", "swash-10", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["id"] == "swash-10" and len(doc["params_hash"]) == 64
    assert doc["values"]["geometry"]["piston_diameter_m"] == pytest.approx(14.5e-3)  # 002 Table 1
    assert doc["units"]["geometry.piston_diameter_m"] == "m"
    assert doc["provenance"]["geometry.piston_diameter_m"].startswith("002 Table 1")
    assert doc["derived"]["displacement"]["unit"] == "m3/rad"


def test_show_with_set_override(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["params", "show", "eha-mbd7", "--set", "leakage.piston_clearance_um[2]=60"]
    assert main(argv) == 0
    assert "[12, 12, 60, 12, 12, 12, 12] um" in capsys.readouterr().out


def test_unknown_name_lists_the_known_ones(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["params", "show", "eha-mbd8"]) == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert "unknown parameter set 'eha-mbd8'" in err and "eha-mbd7, swash-10, swash-9-71cc" in err


def test_check_good_file(variant: Callable[..., Path], capsys: pytest.CaptureFixture[str]) -> None:
    path = variant()
    assert main(["params", "check", str(path)]) == 0
    assert capsys.readouterr().out.startswith(f"{path}: ok (eha-mbd7, 2.7 cm3/rev")


def test_check_bad_file_prints_one_line_and_returns_1(
    variant: Callable[..., Path], capsys: pytest.CaptureFixture[str]
) -> None:
    path = variant(("r2_mm = 13.65", "r2_mm = 12.0"))
    assert main(["params", "check", str(path)]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    # the rule names r1 as the file wrote it (r1_mm), not by its SI field name (r1_m)
    assert lines == [f"pumpfdi: error: {path}: geometry.r2_mm: must be > r1_mm (12 mm <= 12.45 mm)"]


def test_check_reports_every_error_in_the_files_key_names(
    variant: Callable[..., Path], capsys: pytest.CaptureFixture[str]
) -> None:
    path = variant(
        ("piston_diameter_mm = 7.0", "piston_diameter_mm = -7.0"),  # field bound
        ("groove_area_mm2 = 0.5", "groove_area_furlong = 0.5"),  # unknown key, so one missing
        ("plate_film_um = 12.0", "plate_film_um = 1200000.0"),  # field bound
        ("bore_mm = 12.0", "bore_mm = 40.0"),  # cross-field rule of [bearings]
        ("accumulator_precharge_bar = 40.0", "accumulator_precharge_bar = 60.0"),  # [circuit]
    )
    assert main(["params", "check", str(path)]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[-1] == f"pumpfdi: {path}: 6 error(s)"
    text = "\n".join(err)
    for key in (
        "geometry.piston_diameter_mm: -7 mm is outside",
        "geometry.groove_area_mm2: missing (required)",
        "geometry.groove_area_furlong: unknown key; did you mean groove_area_mm2?",
        "leakage.plate_film_um: 1.2e+06 um is outside",
        "bearings.outer_diameter_mm: must be > bore_mm 40 mm",
        "circuit.accumulator_precharge_bar: must be <= charge_pressure_bar 50 bar",
    ):
        assert key in text
    # no SI field name of a key the file wrote in edge units
    for si in ("bore_m ", "charge_pressure_pa", "plate_film_m", "groove_area_m2"):
        assert si not in text
