"""Issue 9 #9: ``pumpfdi replay`` output and defaults, through ``main([...])``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pumpfdi.cli import main
from pumpfdi.replay import write_log
from pumpfdi.run import Run

from .conftest import eha_run


@pytest.mark.parametrize("out", ["run.parquet", "run.csv"])
def test_quiet_prints_nothing_but_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], out: str
) -> None:
    write_log(eha_run(n=50), tmp_path / "a.blf")
    code = main(["replay", str(tmp_path / "a.blf"), "--map", "eha-can-example", "--quiet",
                 "--out", str(tmp_path / out)])  # fmt: skip
    captured = capsys.readouterr()
    assert code == 0 and captured.out == "" and captured.err == ""
    assert (tmp_path / out).is_file()
    code = main(["replay", str(tmp_path / "missing.blf"), "--map", "eha-can-example",
                 "--quiet", "--out", str(tmp_path / out)])  # fmt: skip
    captured = capsys.readouterr()
    assert code == 1 and captured.out == ""
    assert captured.err.count("\n") == 1 and "no such file" in captured.err


@pytest.mark.parametrize("suffix", [".mcap", ".blf"])
def test_own_logs_replay_without_map(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], suffix: str
) -> None:
    run = eha_run(n=100)
    if suffix == ".mcap":  # the MCAP map covers the Run's channels except the accelerometers
        run = Run(run.data.drop(columns=[c for c in run.channels if c.startswith("accel")]), {})
    log = tmp_path / f"own{suffix}"
    write_log(run, log)
    out = tmp_path / "back.parquet"
    assert main(["replay", str(log), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    shipped = "pumpfdi-mcap-run" if suffix == ".mcap" else "eha-can-example"
    assert f"using the shipped map {shipped}" in text
    back = Run.read_parquet(out)
    # MCAP stores SI floats exactly; the BLF rounds to the DBC step (0.01 bar = 1000 Pa)
    tol = 0.0 if suffix == ".mcap" else 500.0
    assert np.max(np.abs(back["p_a_pa"] - run["p_a_pa"])) <= tol


def test_foreign_log_without_map_says_how(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log = tmp_path / "x.log"
    log.write_text("(0.000000) can0 7FF#0102\n")
    assert main(["replay", str(log), "--out", str(tmp_path / "x.parquet")]) == 1
    assert "--map: required" in capsys.readouterr().err


def test_progress_option_parses(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    write_log(eha_run(n=20), tmp_path / "a.blf")
    for flag in ("--progress", "--no-progress"):
        assert main(["replay", str(tmp_path / "a.blf"), flag, "--quiet", "--out",
                     str(tmp_path / "a.parquet")]) == 0  # fmt: skip


def test_writer_sends_not_available_for_unmapped_signals(tmp_path: Path) -> None:
    # A simulated run without an actuator has no jack_pos_m: the BLF carries JackPos as the
    # DBC's "NotAvailable" raw value and the replay reads NaN, not a 0 mm rod position.
    run = eha_run(n=30)
    run = Run(run.data.drop(columns=["jack_pos_m"]), {})
    lines = write_log(run, tmp_path / "a.blf")
    assert any("EHA_Thermal.JackPos" in x and "not available" in x for x in lines)
    from pumpfdi.replay import replay

    back, _ = replay(tmp_path / "a.blf", "eha-can-example")
    assert np.all(np.isnan(back["jack_pos_m"]))
    assert np.all(np.isfinite(back["temp_fluid_k"]))
