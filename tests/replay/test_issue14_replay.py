"""Issue 14 on the replay side: time jumps, damaged logs, atomic outputs, full disks."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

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
    assert out.stat().st_size < 2_000_000  # bytes; the issue's fill wrote 176 MB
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


def _fill(folder: Path, keep_bytes: int) -> None:
    """Fill a file system until about ``keep_bytes`` remain free."""
    import os

    free = os.statvfs(folder).f_bavail * os.statvfs(folder).f_frsize
    (folder / "ballast").write_bytes(b"\0" * max(free - keep_bytes, 0))


@pytest.mark.parametrize("target", ["run.parquet", "log.blf", "log.asc", "log.mcap"])
def test_full_disk_is_one_line_and_keeps_the_old_file(
    small_fs: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], target: str
) -> None:
    from pumpfdi.cli import main

    blf = tmp_path / "big.blf"
    write_log(eha_run(n=4000), blf)  # 28 000 frames: outputs of 300 kB and more
    run_file = tmp_path / "run.parquet"
    eha_run(n=4000).to_parquet(run_file)
    out = small_fs / target
    out.write_bytes(b"old good output")
    _fill(small_fs, 48 << 10)  # 48 KiB left: less than any of the outputs needs
    if target.endswith(".parquet"):
        argv = ["replay", str(blf), "--map", "eha-can-example", "--out", str(out)]
    else:
        argv = ["convert", str(run_file), "--to", str(out)]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "No space left on device" in err, err
    assert out.read_bytes() == b"old good output"  # the previous file is kept
    assert sorted(p.name for p in small_fs.iterdir()) == ["ballast", target]  # no temp file


# ------------------------------------------------------------------ damaged logs (issue 14 #4)


def _eha_candump(tmp_path: Path, n: int = 500) -> Path:
    import can

    write_log(eha_run(n=n), tmp_path / "eha.asc")
    out = tmp_path / "eha.log"
    with can.Logger(str(out)) as w:
        for msg in can.LogReader(str(tmp_path / "eha.asc")):
            w.on_message_received(msg)
    return out


def test_candump_bad_line_and_cut_last_line_keep_the_rest(tmp_path: Path) -> None:
    log = _eha_candump(tmp_path)
    lines = log.read_text().splitlines(keepends=True)
    total = len(lines)
    lines[1500] = "(garbage line with no frame\n"  # one bad line in the middle
    lines[-1] = lines[-1][:12]  # the last line cut before its id ("(0.499000) c")
    log.write_text("".join(lines))
    run, report = replay(log, "eha-can-example", rate_hz=1000.0)
    f = report.files[0]
    # Every other frame is read: 3500 frames (500 samples x 7), minus the bad and the cut line
    assert f.records == total - 2
    assert len(f.damage) == 2
    bad = f.damage[0]
    assert bad.line == 1501 and bad.frames_lost == 1
    assert bad.t_before_s is not None and bad.t_after_s is not None
    assert bad.t_after_s >= bad.t_before_s  # the time span of the loss is stated
    assert "damaged at line 1501" in "\n".join(report.lines())
    assert len(run.data) == 500  # the whole 0.5 s, not the part before the damage


def test_blf_damaged_container_is_skipped_and_the_rest_read(tmp_path: Path) -> None:
    from pumpfdi.replay.can_io import CanDecoder, load_database
    from pumpfdi.replay.maps import load_map, shipped_dbc

    blf = tmp_path / "eha.blf"
    write_log(eha_run(n=6000), blf)  # 42 000 frames: several zlib containers of ~128 kB
    data = bytearray(blf.read_bytes())
    k = len(data) // 2
    data[k : k + 64] = bytes(64)  # zeroed block inside one compressed container
    blf.write_bytes(bytes(data))
    dec = CanDecoder(load_database(shipped_dbc()), load_map("eha-can-example"))
    rep = dec.read(blf)
    assert rep.damage, rep.lines()
    d = rep.damage[0]
    assert d.offset is not None and d.offset <= k  # the damaged container's byte offset
    # frames of the containers before and after are kept: well over half of 42 000
    assert 21_000 < rep.records < 42_000
    assert d.t_after_s is not None  # reading went on after the damage


def test_mcap_with_every_chunk_damaged_says_what_was_lost(tmp_path: Path) -> None:
    from pumpfdi.errors import InputError
    from pumpfdi.replay.mcap_io import write_run_mcap

    from .test_issue9_cli import Run as _Run  # noqa: F401 - same Run class

    run = eha_run(n=300)
    keep = [c for c in run.data.columns if not c.startswith("accel")]
    src = write_run_mcap(Run(run.data[keep], {}), tmp_path / "run.mcap", chunk_size=1 << 30)
    data = bytearray(src.read_bytes())
    start = data.find(b"\x06", 100)  # the one Chunk record (opcode 0x06)
    data[start + 200 : start + 260] = bytes(60)  # its compressed records damaged
    src.write_bytes(bytes(data))
    with pytest.raises(InputError, match=r"no samples in any mapped channel \(run\.mcap: lost"):
        read_log(src, "pumpfdi-mcap-run")


def test_parquet_table_damaged_row_group_skipped(tmp_path: Path) -> None:
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    t = np.arange(3000) / 1000.0
    table = pa.Table.from_pandas(pd.DataFrame({"time_s": t, "pa": 50.0 + t}))
    path = tmp_path / "t.parquet"
    pq.write_table(table, path, row_group_size=1000, compression="snappy")
    meta = pq.ParquetFile(path).metadata
    col = meta.row_group(1).column(1)
    data = bytearray(path.read_bytes())
    off = col.data_page_offset
    data[off + 20 : off + 200] = b"\xff" * 180  # row group 1's value page destroyed
    path.write_bytes(bytes(data))
    cmap = tmp_path / "m.toml"
    cmap.write_text('[meta]\nid = "t"\nschema_version = 1\n[[channel]]\nchannel = "p_a_pa"\n'
                    'source = "table"\nsignal = "pa"\nunit = "bar"\n')  # fmt: skip
    run, report = replay(path, cmap, rate_hz=1000.0)
    f = report.files[0]
    assert f.records == 2000 and len(f.damage) == 1
    assert f.damage[0].frames_lost == 1000 and f.damage[0].offset is not None
    # rows 0..999 and 2000..2999 are there; the 1 s between them is a gap, not invented data
    assert np.isfinite(run["p_a_pa"][:1000]).all() and np.isfinite(run["p_a_pa"][-1000:]).all()


def test_csv_bad_lines_reported_with_line_numbers(tmp_path: Path) -> None:
    path = tmp_path / "t.csv"
    rows = ["time_s,pa"] + [f"{k / 1000:.3f},{50 + k / 1000:.3f}" for k in range(100)]
    rows[40] = "0.039,1,2,3"  # a line with too many fields (line 41 of the file)
    path.write_text("\n".join(rows) + "\n")
    cmap = tmp_path / "m.toml"
    cmap.write_text('[meta]\nid = "t"\nschema_version = 1\n[[channel]]\nchannel = "p_a_pa"\n'
                    'source = "table"\nsignal = "pa"\nunit = "bar"\n')  # fmt: skip
    _, report = replay(path, cmap)
    f = report.files[0]
    assert f.records == 99 and f.damage[0].line == 41 and f.damage[0].frames_lost == 1


def test_cut_mf4_fails_in_one_line_without_destructor_noise(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    import can

    from pumpfdi.cli import main

    write_log(eha_run(n=400), tmp_path / "e.blf")
    with can.Logger(str(tmp_path / "e.mf4")) as w:
        for m in can.LogReader(str(tmp_path / "e.blf")):
            w.on_message_received(m)
    data = (tmp_path / "e.mf4").read_bytes()
    (tmp_path / "cut.mf4").write_bytes(data[: len(data) // 3])
    code = main(["replay", str(tmp_path / "cut.mf4"), "--map", "eha-can-example", "--out",
                 str(tmp_path / "x.parquet")])  # fmt: skip
    import gc

    gc.collect()  # asammdf's destructor would print its traceback here
    err = capfd.readouterr().err
    assert code == 1 and err.count("\n") == 1 and "cut or damaged" in err, err


@pytest.mark.parametrize("suffix", [".blf", ".asc", ".mcap"])
def test_convert_of_a_run_at_1e12_s_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], suffix: str
) -> None:
    import pandas as pd

    from pumpfdi.cli import main

    Run(pd.DataFrame({"time_s": [0.0, 1e12], "p_a_pa": [1e5, 2e5]}), {}).to_parquet(
        tmp_path / "r.parquet"
    )
    out = tmp_path / f"x{suffix}"
    assert main(["convert", str(tmp_path / "r.parquet"), "--to", str(out)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "1e+12" in err and "Traceback" not in err, err
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == ["r.parquet"]
