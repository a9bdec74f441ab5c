"""`pumpfdi vibro` and `pumpfdi vibro indicators`: outputs and one-line errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import pumpfdi
from pumpfdi.cli import main


@pytest.fixture(scope="module")
def run_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    run = pumpfdi.simulate("eha-mbd7", duration_s=0.05, sample_rate_hz=40000.0,
                           faults=[{"id": "bearing_outer_race", "kind": "pump",
                                    "severity": 0.5, "scope": {}}])  # fmt: skip
    path = tmp_path_factory.mktemp("vib") / "run.parquet"
    run.to_parquet(path)
    return path


@pytest.mark.slow
def test_vibro_run_writes_channels_and_plot(
    run_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out, png = tmp_path / "v.parquet", tmp_path / "v.png"
    code = main(["vibro", str(run_file), "--points", "brg:xy", "--mics", "h3",
                 "--out", str(out), "--plot", str(png)])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    r = pumpfdi.Run.read_parquet(out)
    assert [c for c in r.channels if c.startswith(("accel", "mic"))] == [
        "accel_brg_x_m_s2", "accel_brg_y_m_s2", "mic_h3_pa"]  # fmt: skip
    # the recorded fault was re-applied: the defect is in the chain's metadata
    assert r.meta["vibro"]["defects"] == [{"kind": "outer", "width_m": pytest.approx(0.265e-3)}]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _csv(tmp_path: Path, with_speed: bool) -> Path:
    fs, fr = 20000.0, 25.0
    t = np.arange(20000) / fs
    rng = np.random.default_rng(0)
    df = pd.DataFrame({"acc_a": np.sin(2 * np.pi * 9 * fr * t) + rng.normal(0, 0.5, t.size)})
    if with_speed:
        df["speed_rpm"] = fr * 60.0
    path = tmp_path / "bench.csv"
    df.to_csv(path, index=False)
    return path


def test_indicators_of_a_measured_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _csv(tmp_path, with_speed=False)
    code = main(["vibro", "indicators", str(path), "--fs", "20000", "--speed-rpm", "1500",
                 "--bearing", "6205", "--pistons", "9"])  # fmt: skip
    out = capsys.readouterr().out
    assert code == 0 and "bearing defects: none found" in out
    # the 9th order (225 Hz, amplitude 1) is the order-k amplitude: 1 within the noise floor
    # of 50 revolutions (0.5 / sqrt(20000) per bin, a few percent)
    line = next(x for x in out.splitlines() if x.startswith("accel_order_k_amp_m_s2"))
    assert float(line.split()[1]) == pytest.approx(1.0, rel=0.05)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--fs", "20000", "--bearing", "6205"], "--speed-rpm"),
        (["--speed-rpm", "1500"], "--fs HZ"),
        (["--fs", "20000", "--speed-rpm", "1500", "--bearing", "9999"], "not in the catalogue"),
    ],
)
def test_measured_file_errors_are_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], message: str
) -> None:
    path = _csv(tmp_path, with_speed=False)
    assert main(["vibro", "indicators", str(path), *args]) == 1
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_speed_column_is_used(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _csv(tmp_path, with_speed=True)
    assert (
        main(["vibro", "indicators", str(path), "--fs", "20000", "--pistons", "9", "--json"]) == 0
    )
    import json

    doc = json.loads(capsys.readouterr().out)
    # the speed column (1500 rpm) places order 9 at 225 Hz: its amplitude 1 is found
    assert doc["indicators"]["accel_order_k_amp_m_s2"] == pytest.approx(1.0, rel=0.05)
    assert doc["detected"] == [] and math.isnan(doc["indicators"]["env_bpfo_sig"])  # no bearing


def test_run_without_chamber_pressures_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    t = np.arange(100) / 1000.0
    r = pumpfdi.Run(
        pd.DataFrame({"time_s": t, "shaft_speed_rad_s": 100.0}), {"pump_id": "eha-mbd7"}
    )
    src = tmp_path / "m.parquet"
    r.to_parquet(src)
    assert main(["vibro", str(src), "--out", str(tmp_path / "o.parquet")]) == 1
    assert "no p_chamber" in capsys.readouterr().err
