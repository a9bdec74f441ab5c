"""MDF files and tables stream in bounded steps (issue 9): many batches, same Run as whole."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pumpfdi.replay import mdf_io, read_log, tables
from pumpfdi.replay import stream as stream_mod
from pumpfdi.replay.formats import by_name


def _count_batches(monkeypatch: pytest.MonkeyPatch, name: str) -> list[int]:
    counts: list[int] = []
    fmt = by_name(name)
    real = type(fmt).batches

    def counting(self, path, ctx, report):  # type: ignore[no-untyped-def]
        n = 0
        for b in real(self, path, ctx, report):
            n += 1
            yield b
        counts.append(n)

    monkeypatch.setattr(type(fmt), "batches", counting)
    return counts


def _table_map(tmp_path: Path) -> Path:
    path = tmp_path / "m.toml"
    path.write_text(
        '[meta]\nid = "t"\nschema_version = 1\n[[channel]]\nchannel = "p_a_pa"\n'
        'source = "table"\nsignal = "pa"\nunit = "bar"\n[[channel]]\nchannel = "temp_fluid_k"\n'
        'source = "table"\nsignal = "temp"\nunit = "degC"\n'
    )
    return path


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_table_streams_in_chunks(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, suffix: str
) -> None:
    t = np.arange(20_000) / 1000.0
    df = pd.DataFrame({"time_s": t, "pa": 50 + np.sin(t), "temp": 40 + t / 10})
    path = tmp_path / f"t{suffix}"
    if suffix == ".csv":
        df.to_csv(path, index=False)
    else:
        df.to_parquet(path, row_group_size=2000)
    cmap = _table_map(tmp_path)
    whole = read_log(path, cmap, window_s=math.inf)
    monkeypatch.setattr(tables, "_ROWS", 1000)
    counts = _count_batches(monkeypatch, "table")
    streamed = read_log(path, cmap, window_s=2.0)
    pd.testing.assert_frame_equal(streamed.data, whole.data, check_exact=True)
    assert counts == [20]  # 20 000 rows in 1000-row chunks: never the whole table at once


def test_mdf_streams_record_blocks_per_group(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from asammdf import MDF, Signal

    fast_t = np.arange(12_000) / 1000.0  # 1 kHz group
    slow_t = np.arange(1_200) / 100.0  # 100 Hz group
    mdf = MDF(version="4.10")
    mdf.append([Signal(50 + np.sin(fast_t), fast_t, name="P_A", unit="bar")])
    mdf.append([Signal(40 + slow_t / 10, slow_t, name="T_Oil", unit="degC")])
    path = tmp_path / "rig.mf4"
    mdf.save(path, overwrite=True)
    mdf.close()
    cmap = tmp_path / "m.toml"
    cmap.write_text(
        '[meta]\nid = "m"\nschema_version = 1\n[[channel]]\nchannel = "p_a_pa"\n'
        'source = "mdf"\nsignal = "P_A"\nunit = "bar"\n[[channel]]\nchannel = "temp_fluid_k"\n'
        'source = "mdf"\nsignal = "T_Oil"\nunit = "degC"\n'
    )
    whole = read_log(path, cmap, rate_hz=1000.0, window_s=math.inf)
    monkeypatch.setattr(mdf_io, "RECORDS", 500)
    counts = _count_batches(monkeypatch, "mdf")
    streamed = read_log(path, cmap, rate_hz=1000.0, window_s=2.0)
    pd.testing.assert_frame_equal(streamed.data, whole.data, check_exact=True)
    # 12 000 + 1 200 records in 500-record blocks: 24 + 3 steps, the slower group kept in pace
    assert counts == [27]
    assert streamed["p_a_pa"][0] == pytest.approx(50e5)  # 50 bar at t = 0 (sin 0 = 0)
    assert stream_mod.WINDOW_S == 2.0
