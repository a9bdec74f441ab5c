"""Issue 14 on the replay side: time jumps, damaged logs, atomic outputs, full disks."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from pumpfdi.replay import read_log, replay, replay_to_parquet, write_log
from pumpfdi.run import Run

from .conftest import eha_run


def _candump_with_jump(tmp_path: Path, jump_s: float = 20_000.0) -> Path:
    """A ~60 KB candump log (the issue's size) whose one frame has a corrupted time stamp."""
    src = tmp_path / "eha.log"
    write_log(eha_run(n=300), tmp_path / "eha.asc")  # 0.3 s at 1 kHz, 7 frames per sample
    run = read_log(tmp_path / "eha.asc", "eha-can-example", rate_hz=1000.0)
    import can

    with can.Logger(str(src)) as w:
        for k, msg in enumerate(can.LogReader(str(tmp_path / "eha.asc"))):
            if k == 1000:  # one frame 20 000 s late, then the log goes on
                msg.timestamp += jump_s
            w.on_message_received(msg)
    assert len(run.data) == 300
    return src


def test_time_jump_is_reported_not_filled(tmp_path: Path) -> None:
    log = _candump_with_jump(tmp_path)
    t0 = time.perf_counter()
    run, report = replay(log, "eha-can-example", rate_hz=1000.0)
    took = time.perf_counter() - t0
    # Filling 20 000 s at 1 kHz would be 20 M rows (the issue: 15.5 GB, 66 s). The log holds
    # 0.3 s of samples plus the one late frame: at most 300 rows + 1, never the jump.
    assert len(run.data) <= 302
    assert any("time jump" in n and "skipped" in n for n in report.notes), report.notes
    assert report.time_jumps and report.time_jumps[0][1] - report.time_jumps[0][0] > 19_000
    assert took < 30.0  # seconds, not minutes (generous for a loaded 2-core machine)


def test_time_jump_streamed_to_parquet_bounded(tmp_path: Path) -> None:
    log = _candump_with_jump(tmp_path)
    out = tmp_path / "run.parquet"
    report = replay_to_parquet(log, "eha-can-example", out, rate_hz=1000.0)
    back = Run.read_parquet(out)
    assert len(back.data) <= 302  # as above: the 20 000 s jump is not written
    assert out.stat().st_size < 2_000_000  # bytes; the fill wrote 176 MB
    assert report.time_jumps


def test_jump_between_two_recordings_keeps_both(tmp_path: Path) -> None:
    a = eha_run(n=200)
    b = eha_run(n=200)
    data = b.data.copy()
    data["time_s"] += 5000.0  # a second recording 5000 s later, in one file
    import pandas as pd

    both = Run(pd.concat([a.data, data], ignore_index=True), {})
    write_log(both, tmp_path / "two.blf")
    run, report = replay(tmp_path / "two.blf", "eha-can-example", rate_hz=1000.0)
    # Both 0.2 s recordings (200 samples each at 1 kHz) are there, the 5000 s between them
    # is one reported jump, not 5 M NaN rows.
    assert len(run.data) == 400
    assert math.isclose(run.time_s[200] - run.time_s[199], 5000.0 - 0.199, rel_tol=1e-9)
    assert np.all(np.isfinite(run["p_a_pa"]))
    assert len(report.time_jumps) == 1
