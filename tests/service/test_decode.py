"""Live CAN frames to samples (pumpfdi.service.decode): values, and everything a bus throws."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pumpfdi.replay import load_map, shipped_dbc
from pumpfdi.replay.can_io import load_database
from pumpfdi.service.decode import FrameDecoder

DB = load_database(shipped_dbc())
MAP = load_map("eha-can-example")


def frame(name: str, **values: float) -> tuple[int, bytes]:
    m = DB.db.get_message_by_name(name)
    full = {s.name: 0 for s in m.signals}
    full.update(values)
    return m.frame_id, m.encode(full, strict=False)


def test_values_go_through_the_map_to_si():
    dec = FrameDecoder(MAP, DB)
    fid, data = frame("EHA_Pressure", PortA=153.0, PortB=50.0, Accumulator=49.5, Case=1.2)
    dec.push(1.0, fid, data)
    fid, data = frame("EHA_Motor", Speed=10366.0, Position=90.0, Torque=2.5)
    dec.push(1.001, fid, data)
    fid, data = frame("EHA_Thermal", FluidTemp=40.0, JackPos=0.0)
    dec.push(1.002, fid, data)
    out = dec.drain()
    # bar -> Pa (1e5), rpm -> rad/s (2 pi / 60), degC -> K (+273.15), deg -> rad: the map's units
    assert out["p_a_pa"][1][0] == pytest.approx(153.0e5)
    assert out["p_acc_pa"][1][0] == pytest.approx(49.5e5)
    assert out["shaft_speed_rad_s"][1][0] == pytest.approx(10366.0 * 2 * math.pi / 60)
    assert out["shaft_angle_rad"][1][0] == pytest.approx(math.pi / 2, abs=1e-4)  # 16-bit step
    assert out["temp_fluid_k"][1][0] == pytest.approx(313.15)
    assert out["p_a_pa"][0].tolist() == [1.0]
    assert dec.counts["frames"] == 3 and dec.counts["malformed"] == 0


def test_unknown_ids_error_and_remote_frames_are_counted_not_decoded():
    dec = FrameDecoder(MAP, DB)
    dec.push(0.0, 0x7FF, b"\x00" * 8)  # not in the database
    dec.push(0.1, 0x7FF, b"\x00" * 8)
    dec.push(0.2, 0x100, b"\x00" * 8, extended=True)  # 0x100 exists as 11-bit only
    dec.push(0.3, 0x100, b"", error=True)
    dec.push(0.4, 0x100, b"", remote=True)
    assert dec.drain() == {}
    assert dec.counts["unknown_id"] == 3
    assert dec.by_id["unknown_id"] == {"0x7FF": 2, "0x00000100x": 1}
    assert dec.counts["error_frames"] == 1 and dec.counts["remote_frames"] == 1


def test_malformed_frames_are_counted_with_their_first_error():
    dec = FrameDecoder(MAP, DB)
    fid, data = frame("EHA_Pressure", PortA=100.0)
    dec.push(0.0, fid, data[:3])  # 3 bytes of an 8-byte message
    dec.push(0.1, fid, data)
    out = dec.drain()
    assert dec.counts["malformed"] == 1 and dec.by_id["malformed"] == {"0x100": 1}
    assert "0x100" in dec.first_error
    assert out["p_a_pa"][1].tolist() == [pytest.approx(100.0e5)]  # the good frame survives


def test_implausible_values_become_nan_and_are_counted():
    dec = FrameDecoder(MAP, DB)
    fid, data = frame("EHA_Thermal", FluidTemp=-300.0)  # -26.85 K: below the 150 K limit
    dec.push(0.0, fid, data)
    fid, data = frame("EHA_Thermal", FluidTemp=60.0)
    dec.push(0.1, fid, data)
    _t, v = dec.drain()["temp_fluid_k"]
    assert math.isnan(v[0]) and v[1] == pytest.approx(333.15)
    assert dec.counts["out_of_range"] == 1 and dec.by_channel["out_of_range"] == {"temp_fluid_k": 1}


def test_values_outside_the_database_range_become_nan(tmp_path: Path):
    (tmp_path / "r.dbc").write_text(
        'VERSION ""\n\nBS_:\n\nBU_: N\n\n'
        "BO_ 16 Press: 1 N\n"
        ' SG_ Acc : 0|8@1+ (1,0) [0|100] "bar" N\n\n'
    )
    (tmp_path / "m.toml").write_text(
        '[meta]\nid = "r"\nschema_version = 1\ndbc = "r.dbc"\n'
        '[[channel]]\nchannel = "p_acc_pa"\nsource = "can"\nmessage = "Press"\n'
        'signal = "Acc"\nunit = "bar"\n'
    )
    dec = FrameDecoder(load_map(tmp_path / "m.toml"), load_database(tmp_path / "r.dbc"))
    dec.push(0.0, 16, bytes([200]))  # raw 200 bar: the DBC says [0|100]
    dec.push(0.1, 16, bytes([50]))
    _, v = dec.drain()["p_acc_pa"]
    assert math.isnan(v[0]) and v[1] == pytest.approx(50e5)
    assert dec.counts["out_of_range"] == 1


def test_a_repeated_frame_is_a_duplicate():
    dec = FrameDecoder(MAP, DB)
    fid, data = frame("EHA_Pressure", PortA=100.0)
    for _ in range(3):
        dec.push(0.5, fid, data)
    dec.push(0.6, fid, data)
    assert dec.counts["duplicates"] == 2
    assert dec.drain()["p_a_pa"][0].tolist() == [0.5, 0.6]


def test_a_map_without_can_entries_is_refused():
    from pumpfdi.errors import ConfigError

    with pytest.raises(ConfigError, match="no CAN entry"):
        FrameDecoder(load_map("pumpfdi-mcap-run"), DB)


def test_throughput_allows_ten_thousand_frames_per_second():
    # not a benchmark (benchmarks/bench_service.py is): a guard that decoding a frame costs
    # well under the 100 us a 10 000 frames/s bus leaves, even on a loaded machine (x10)
    import time

    dec = FrameDecoder(MAP, DB)
    fid, data = frame("EHA_Pressure", PortA=100.0)
    n = 20000
    t0 = time.perf_counter()
    for i in range(n):
        dec.push(i * 1e-4, fid, data)
    out = dec.drain()
    per_frame = (time.perf_counter() - t0) / n
    assert out["p_a_pa"][0].size == n
    assert per_frame < 1e-3
    assert np.all(np.diff(out["p_a_pa"][0]) > 0)
