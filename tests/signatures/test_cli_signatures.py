"""``pumpfdi signatures build/show/rank`` as a user types them (STYLE.md 8: main + capsys)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pumpfdi.cli import main

from .test_library import TINY


@pytest.fixture(scope="module")
def profile(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("cli") / "tiny.toml"
    path.write_text(TINY, encoding="utf-8")
    return path


def test_build_show_rank(profile: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "lib"
    faults = str(Path(__file__).parents[2] / "faults")
    args = [
        "signatures",
        "build",
        "--profile",
        str(profile),
        "--out",
        str(out),
        "--fault-ids",
        "pressure_sensor_bias,piston_bore_wear_all",
        "--severities",
        "0,1",
        "--seeds",
        "2",
        "--temps-c",
        "40",
        "--pairs",
    ]
    assert main([*args, "--pump", "eha-mbd7", "--faults", faults, "--workers", "1"]) == 0
    # 2 seeds x (1 nominal + 2 faults x 1 severity above 0 + 1 pair) = 8 cases
    assert "8 cases, 0 already done, 8 run (0 failed)" in capsys.readouterr().out
    man = json.loads((out / "manifest.json").read_text())
    assert man["design"]["conditions"] == [{"temp_k": 313.15}]  # 40 degC
    pair = out / "data" / "fault_mode=pressure_sensor_bias__piston_bore_wear_all"
    assert len(list(pair.glob("*.parquet"))) == 1  # pairs are partitions of their own
    assert main([*args, "--quiet"]) == 0
    assert capsys.readouterr().out == ""  # resumed: nothing to do, nothing printed
    assert main(["signatures", "show", str(out)]) == 0
    shown = capsys.readouterr().out
    assert "8 of 8 cases done" in shown and "pressure_sensor_bias" in shown
    png = tmp_path / "rank.png"
    js = tmp_path / "rank.json"
    assert main(["signatures", "rank", str(out), "--png", str(png), "--json", str(js)]) == 0
    text = capsys.readouterr().out
    assert "isolability" in text and png.stat().st_size > 0
    ranked = json.loads(js.read_text())
    assert ranked["isolability"]["pressure_sensor_bias"]["piston_bore_wear_all"] is True
    # the sensor fault and the pump fault have different signatures: both isolated
    assert "isolated faults (2 of 2)" in text


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["signatures", "show", "no/such/lib"], "no such signature library"),
        (["signatures", "rank", "no/such/lib"], "no such signature library"),
        (["signatures", "build", "--out", "x", "--severities", "0,2"], "severities"),
        (["signatures", "build", "--out", "x", "--fault-ids", "nope"], "unknown fault 'nope'"),
        (["signatures", "build", "--out", "x", "--workers", "0", "--seeds", "1"], "--workers"),
        (["signatures", "build", "--out", "x", "--profile", "nope"], "profile 'nope'"),
    ],
)
def test_bad_input_is_one_line(argv, message, capsys, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and err.startswith("pumpfdi: error:")


def test_show_finds_the_shipped_library_by_name(capsys, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # not through the working directory (STYLE.md 1)
    assert main(["signatures", "show", "eha-mbd7"]) == 0
    # signatures/eha-mbd7.toml: 2 conditions x 3 seeds x (1 + 11 faults x 3 severities)
    assert "204 of 204 cases done" in capsys.readouterr().out


def test_bad_option_value_is_one_line(capsys) -> None:
    assert main(["signatures", "build", "--out", "x", "--seeds", "many"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "'many' is not an integer" in err
