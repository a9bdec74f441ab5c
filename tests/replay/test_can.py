"""CAN replay: round trips through the shipped DBC, id types, multiplexing, choices, bad input."""

from __future__ import annotations

from pathlib import Path

import cantools
import numpy as np
import pytest

from pumpfdi.errors import ConfigError, InputError, PumpfdiError
from pumpfdi.replay import inspect_log, load_map, read_log, replay, write_log
from pumpfdi.replay.can_io import load_database
from pumpfdi.replay.maps import parse_map, shipped_dbc

from .conftest import candump, eha_run

MAP = "eha-can-example"


def _resolution_si(channel: str) -> float:
    """Half a DBC step of the channel's signal, in SI (the round-trip bound)."""
    cmap = load_map(MAP)
    db = cantools.database.load_file(str(shipped_dbc()))
    e = next(x for x in cmap.entries if x.channel == channel)
    sig = db.get_message_by_name(e.message).get_signal_by_name(e.signal)
    return float(abs(e.to_si(sig.scale) - e.to_si(0.0))) / 2.0


@pytest.mark.parametrize("suffix", [".blf", ".asc"])
def test_round_trip_within_dbc_resolution(tmp_path: Path, suffix: str) -> None:
    run = eha_run()
    out = tmp_path / f"eha{suffix}"
    lines = write_log(run, out)
    assert "clipped" not in " ".join(lines)  # eha_run keeps every value inside its range
    back = read_log(out, MAP, rate_hz=1000.0)
    assert len(back.data) == len(run.data)
    for ch in run.channels:
        err = np.abs(back[ch] - run[ch])
        if ch == "shaft_angle_rad":  # written modulo one turn
            err = np.abs((back[ch] - run[ch] + np.pi) % (2 * np.pi) - np.pi)
        # Bound: half a DBC step (rounding in the writer); ASC stores microseconds, so allow the
        # signal's change over 1 us on top (slope <= 2*pi*f*A, f <= 18 Hz, A = 0.4 mid).
        slope = float(np.max(np.abs(np.gradient(run[ch], run.time_s))))
        tol = _resolution_si(ch) * (1 + 1e-9) + (slope * 1e-6 if suffix == ".asc" else 0.0)
        assert float(np.max(err)) <= tol, ch


def test_native_rate_without_rate_hz(tmp_path: Path) -> None:
    run = eha_run(n=200)
    write_log(run, tmp_path / "a.blf")
    back, report = replay(tmp_path / "a.blf", MAP)
    # All messages are written at every sample, so the fastest channel's median interval is the
    # run's 1 ms step; the chosen rate is that, to 4 significant digits.
    assert report.rate_hz == pytest.approx(1000.0, rel=1e-9)
    assert back.time_s[0] == 0.0


def test_extended_id_does_not_decode_as_standard(tmp_path: Path, eha_db) -> None:
    msg = eha_db.get_message_by_name("EHA_Pressure")  # 0x100, 11-bit
    data = msg.encode({"PortA": 100.0, "PortB": 1.0, "Accumulator": 5.0, "Case": 1.0})
    log = candump(
        tmp_path / "x.log",
        [
            (0.000, 0x100, False, data),
            (0.001, 0x100, True, data),  # the same number as a 29-bit id: another message
            (0.002, 0x100, False, data),
        ],
    )
    cmap = parse_map(
        '[meta]\nid="x"\nschema_version=1\n[[channel]]\nchannel="p_a_pa"\nsource="can"\n'
        'message="EHA_Pressure"\nsignal="PortA"\nunit="bar"\n',
        tmp_path / "m.toml",
    )
    run, report = replay(log, cmap, dbc=shipped_dbc())
    assert report.channels[0].samples == 2
    assert report.files[0].undecodable_ids == {"0x00000100x": 1}
    assert run["p_a_pa"][0] == pytest.approx(100e5)  # 100 bar = 1e7 Pa (units table)


def test_multiplexed_signals_and_unmapped_report(tmp_path: Path, eha_db) -> None:
    vib = eha_db.get_message_by_name("EHA_Vibration")
    motor = eha_db.get_message_by_name("EHA_Motor")
    frames = []
    for k in range(30):
        t = k * 1e-3
        frames.append((t, vib.frame_id, True, vib.encode({"AccelMux": 0, "AccelX": 1.0})))
        frames.append((t, vib.frame_id, True, vib.encode({"AccelMux": 2, "AccelZ": -2.0})))
        frames.append(
            (
                t,
                motor.frame_id,
                False,
                motor.encode(
                    {"Speed": 1000.0, "Position": 0.0, "Torque": 0.0, "MotorState": "Fault"}
                ),
            )
        )
    log = candump(tmp_path / "v.log", frames)
    cmap = parse_map(
        '[meta]\nid="v"\nschema_version=1\ndbc="' + str(shipped_dbc()) + '"\n'
        '[[channel]]\nchannel="accel_pump_x_m_s2"\nsource="can"\nmessage="EHA_Vibration"\n'
        'signal="AccelX"\nunit="g"\n'
        '[[channel]]\nchannel="accel_pump_z_m_s2"\nsource="can"\nmessage="EHA_Vibration"\n'
        'signal="AccelZ"\nunit="g"\n'
        '[[channel]]\nchannel="temp_fluid_k"\nsource="can"\nmessage="EHA_Motor"\n'
        'signal="MotorState"\nunit="K"\n',  # a choice signal, mapped only to test choices
        tmp_path / "m.toml",
    )
    run, report = replay(log, cmap)
    # 1 g and -2 g times standard gravity 9.80665 m/s2 (units table, ISO 80000-3)
    assert np.allclose(run["accel_pump_x_m_s2"], 9.80665)
    assert np.allclose(run["accel_pump_z_m_s2"], -2 * 9.80665)
    # choices decode as numbers: "Fault" is 2 in eha_pump.dbc's VAL_ table
    assert np.all(run["temp_fluid_k"] == 2.0)
    assert report.channels[0].samples == 30  # only the mux-0 frames carry AccelX
    assert "EHA_Motor.Speed" in report.files[0].unmapped_signals


def test_j1939_matches_by_pgn(tmp_path: Path) -> None:
    dbc = tmp_path / "j.dbc"
    dbc.write_text(
        'VERSION ""\nNS_ :\nBS_:\nBU_: ECU\n'
        "BO_ 2364540158 EEC1: 8 ECU\n"
        ' SG_ EngineSpeed : 24|16@1+ (0.125,0) [0|8031.875] "rpm" Vector__XXX\n'
        'BA_DEF_ "ProtocolType" STRING ;\nBA_DEF_DEF_ "ProtocolType" "";\n'
        'BA_ "ProtocolType" "J1939";\n'
    )
    db = cantools.database.load_file(str(dbc))
    data = db.get_message_by_name("EEC1").encode({"EngineSpeed": 1500.0})
    # DBC id 0x0CF004FE (source 0xFE); the log's ECU sends with source address 0x00 and 0x21
    log = candump(
        tmp_path / "j.log", [(0.0, 0x0CF00400, True, data), (0.01, 0x0CF00421, True, data)]
    )
    cmap = parse_map(
        '[meta]\nid="j"\nschema_version=1\n[[channel]]\nchannel="shaft_speed_rad_s"\n'
        'source="can"\nmessage="EEC1"\nsignal="EngineSpeed"\nunit="rpm"\nframe_id=0x0CF00400\n',
        tmp_path / "m.toml",
    )
    _, report = replay(log, cmap, dbc=dbc)
    assert report.channels[0].samples == 1  # frame_id pins source address 0x00
    assert report.files[0].unmapped_messages == {"EEC1": 1}


def test_duplicates_error_remote_frames_counted(tmp_path: Path, eha_db) -> None:
    msg = eha_db.get_message_by_name("EHA_Pressure")
    d = msg.encode({"PortA": 10.0, "PortB": 1.0, "Accumulator": 5.0, "Case": 1.0})
    log = candump(
        tmp_path / "d.log",
        [
            (0.000, 0x100, False, d),
            (0.000, 0x100, False, d),  # duplicate frame
            (0.001, 0x100, False, d),
            (0.0015, 0x80, False, "E"),
            (0.0016, 0x100, False, "R"),
            (0.002, 0x100, False, d),
            (0.003, 0x7FF, False, b"\x00"),  # id not in the DBC
        ],
    )
    cmap = parse_map(
        '[meta]\nid="d"\nschema_version=1\n[[channel]]\nchannel="p_a_pa"\nsource="can"\n'
        'message="EHA_Pressure"\nsignal="PortA"\nunit="bar"\n',
        tmp_path / "m.toml",
    )
    _, report = replay(log, cmap, dbc=shipped_dbc())
    f = report.files[0]
    assert (f.duplicate_frames, f.error_frames, f.remote_frames) == (1, 1, 1)
    assert f.undecodable_ids == {"0x7FF": 1}
    assert report.channels[0].samples == 3
    text = "\n".join(report.lines())
    assert "removed 1 duplicate frame" in text and "0x7FF x1" in text


def test_short_frame_is_a_counted_decode_error(tmp_path: Path) -> None:
    log = candump(
        tmp_path / "s.log",
        [
            (0.0, 0x100, False, b"\x01\x02"),
            (0.1, 0x100, False, bytes(8)),
            (0.2, 0x100, False, bytes(8)),
        ],
    )
    cmap = load_map(MAP)
    with pytest.raises(InputError, match="EHA_Motor"):  # the full map needs all messages
        replay(log, cmap)
    part = parse_map(
        '[meta]\nid="s"\nschema_version=1\n[[channel]]\nchannel="p_a_pa"\nsource="can"\n'
        'message="EHA_Pressure"\nsignal="PortA"\nunit="bar"\n',
        tmp_path / "m.toml",
    )
    _, report = replay(log, part, dbc=shipped_dbc())
    assert sum(report.files[0].decode_errors.values()) == 1
    assert report.channels[0].samples == 2


def test_non_monotonic_sorted_or_rejected(tmp_path: Path, eha_db) -> None:
    msg = eha_db.get_message_by_name("EHA_Pressure")
    frames = [
        (t, 0x100, False, msg.encode({"PortA": p, "PortB": 0, "Accumulator": 0, "Case": 0}))
        for t, p in [(0.0, 1.0), (0.2, 3.0), (0.1, 2.0), (0.3, 4.0)]
    ]
    log = candump(tmp_path / "n.log", frames)
    part = parse_map(
        '[meta]\nid="n"\nschema_version=1\n[[channel]]\nchannel="p_a_pa"\nsource="can"\n'
        'message="EHA_Pressure"\nsignal="PortA"\nunit="bar"\n',
        tmp_path / "m.toml",
    )
    run, report = replay(log, part, dbc=shipped_dbc(), rate_hz=10.0)
    assert report.channels[0].non_monotonic == 1
    assert "sorted" in report.channels[0].non_monotonic_action
    assert np.allclose(run["p_a_pa"], [1e5, 2e5, 3e5, 4e5])  # 1..4 bar in time order
    with pytest.raises(InputError, match="backward time step"):
        replay(log, part, dbc=shipped_dbc(), non_monotonic="reject")


def test_gap_is_nan_and_dropped_frames_counted(tmp_path: Path, eha_db) -> None:
    msg = eha_db.get_message_by_name("EHA_Pressure")
    d = msg.encode({"PortA": 10.0, "PortB": 1.0, "Accumulator": 5.0, "Case": 1.0})
    times = [k * 0.01 for k in range(100) if k not in (10,)] + [2.0 + k * 0.01 for k in range(50)]
    log = candump(tmp_path / "g.log", [(t, 0x100, False, d) for t in times])
    part = parse_map(
        '[meta]\nid="g"\nschema_version=1\n[[channel]]\nchannel="p_a_pa"\nsource="can"\n'
        'message="EHA_Pressure"\nsignal="PortA"\nunit="bar"\n',
        tmp_path / "m.toml",
    )
    run, report = replay(log, part, dbc=shipped_dbc(), rate_hz=100.0)
    rep = report.channels[0]
    # one missing frame at k=10, and 0.99 -> 2.00 s is 101 periods: 100 more missing frames
    assert rep.dropped_frames == 1 + 100
    assert len(rep.gaps) == 1 and rep.gaps[0][0] == pytest.approx(0.99)
    inside = (run.time_s > 1.0) & (run.time_s < 1.99)
    assert np.isnan(run["p_a_pa"][inside]).all()
    assert not np.isnan(run["p_a_pa"][run.time_s < 0.985]).any()  # one dropped frame bridged


def test_missing_message_and_signal_name_the_entry(tmp_path: Path) -> None:
    run = eha_run(n=20)
    write_log(run, tmp_path / "a.blf")
    text = (
        '[meta]\nid="m"\nschema_version=1\n[[channel]]\nchannel="p_a_pa"\nsource="can"\n'
        'message="{m}"\nsignal="{s}"\nunit="bar"\n'
    )
    bad_msg = parse_map(text.format(m="NoSuchMessage", s="PortA"), tmp_path / "bad.toml")
    with pytest.raises(ConfigError, match=r"bad.toml: channel\[0\].*'NoSuchMessage' is not in"):
        read_log(tmp_path / "a.blf", bad_msg, dbc=shipped_dbc())
    bad_sig = parse_map(text.format(m="EHA_Pressure", s="PortC"), tmp_path / "bad.toml")
    with pytest.raises(ConfigError, match=r"channel\[0\].*signal 'PortC' is not in message"):
        read_log(tmp_path / "a.blf", bad_sig, dbc=shipped_dbc())


def test_optional_entry_missing_from_database_is_reported(tmp_path: Path) -> None:
    write_log(eha_run(n=20), tmp_path / "a.blf")
    text = (
        '[meta]\nid="o"\nschema_version=1\n[[channel]]\nchannel="p_a_pa"\nsource="can"\n'
        'message="EHA_Pressure"\nsignal="PortA"\nunit="bar"\n[[channel]]\nchannel="p_b_pa"\n'
        'source="can"\nmessage="EHA_Other"\nsignal="PortB"\nunit="bar"\nrequired=false\n'
    )
    run, report = replay(
        tmp_path / "a.blf", parse_map(text, tmp_path / "m.toml"), dbc=shipped_dbc()
    )
    assert run.channels == ["p_a_pa"]
    assert report.missing and "EHA_Other.PortB is not in eha_pump.dbc" in report.missing[0]


def test_dbc_that_does_not_load(tmp_path: Path) -> None:
    bad = tmp_path / "broken.dbc"
    bad.write_text('VERSION ""\nBO_ 100 Broken 8 X\n SG_ ??? \n')
    with pytest.raises(ConfigError, match=r"broken.dbc: cannot load CAN database") as err:
        load_database(bad)
    assert "\n" not in str(err.value)


def test_overlapping_dbc_loads_non_strict_with_note(tmp_path: Path) -> None:
    dbc = tmp_path / "overlap.dbc"
    dbc.write_text(
        'VERSION ""\nNS_ :\nBS_:\nBU_: X\nBO_ 256 M: 1 X\n'
        ' SG_ A : 0|8@1+ (1,0) [0|255] "" X\n SG_ B : 4|8@1+ (1,0) [0|255] "" X\n'
    )
    db = load_database(dbc)
    assert "strict=False" in db.notes[0]


@pytest.mark.parametrize("what", ["empty", "directory", "missing", "suffix"])
def test_bad_files_one_line(tmp_path: Path, what: str) -> None:
    p = {
        "empty": tmp_path / "e.blf",
        "directory": tmp_path / "d.blf",
        "missing": tmp_path / "m.blf",
        "suffix": tmp_path / "x.busmaster",
    }[what]
    if what == "empty":
        p.write_bytes(b"")
    elif what == "directory":
        p.mkdir()
    elif what == "suffix":
        p.write_text("***BUSMASTER***\n")
    with pytest.raises(PumpfdiError) as err:
        read_log(p, MAP)
    msg = str(err.value)
    assert str(p) in msg and "\n" not in msg
    reason = {
        "empty": "0 bytes",
        "directory": "directory",
        "missing": "no such file",
        "suffix": "unsupported log format",
    }[what]
    assert reason in msg
    with pytest.raises(PumpfdiError):
        inspect_log(p)


def test_truncated_blf_fails_or_reads_cleanly(tmp_path: Path) -> None:
    run = eha_run(n=100)
    write_log(run, tmp_path / "a.blf")
    raw = (tmp_path / "a.blf").read_bytes()
    cut = tmp_path / "cut.blf"
    cut.write_bytes(raw[: len(raw) // 2])
    try:
        lines = inspect_log(cut)
    except PumpfdiError as exc:
        assert "cut.blf" in str(exc) and "\n" not in str(exc)
    else:
        assert lines[0].startswith(str(cut))


def test_inspect_lists_ids_signals_counts(tmp_path: Path) -> None:
    run = eha_run(n=50)
    write_log(run, tmp_path / "a.asc")
    lines = inspect_log(tmp_path / "a.asc", dbc=shipped_dbc())
    text = "\n".join(lines)
    # 5 messages, one with 3 multiplexer values: 7 frames per sample, 50 samples
    assert "350 frames, 5 ids" in lines[0]
    assert "0x18FF1020x" in text and "EHA_Vibration" in text and "x150" in text
    assert "PortA" in text


def test_writer_clips_and_skips_nan_reported(tmp_path: Path) -> None:
    run = eha_run(n=20)
    data = run.data.copy()
    data.loc[3, "p_a_pa"] = 1e9  # 10000 bar: beyond the 655.34 bar range of PortA
    data.loc[5, "p_b_pa"] = np.nan
    from pumpfdi.run import Run

    lines = write_log(Run(data, {}), tmp_path / "c.blf")
    text = "\n".join(lines)
    assert "p_a_pa: 1 sample(s) clipped" in text
    assert "p_b_pa: 1 NaN/inf sample(s) written as the signal's 'not available'" in text
    back = read_log(tmp_path / "c.blf", MAP, rate_hz=1000.0)
    # clipped to the DBC maximum, 655.34 bar (raw 65534; raw 65535 is "NotAvailable")
    assert back["p_a_pa"][3] == pytest.approx(655.34e5)
    assert np.isnan(back["p_b_pa"][5])  # the NaN sample comes back as NaN, not as a value
    assert np.isfinite(back["p_b_pa"][4]) and np.isfinite(back["p_b_pa"][6])


def test_skipped_lines_reported_not_silent(tmp_path: Path) -> None:
    path = tmp_path / "p.trc"  # PCAN-View v1.1 layout (as python-can's test data)
    path.write_text(
        ";$FILEVERSION=1.1\n;$STARTTIME=44548.6028595139\n"
        "     1)     17535.4  Rx     00000100  8  00 00 00 00 00 00 00 00\n"
        "     2)  garbage\n"
        "     3)     17540.4  Rx     00000100  8  00 00 00 00 00 00 00 00\n"
    )
    lines = inspect_log(path)
    assert "2 frames, 1 ids" in lines[0]
    # python-can's TRCReader logs and skips the bad line: the report carries that warning
    assert any("Failed to parse message '2) garbage'" in x for x in lines)


def test_bus_selects_one_channel(tmp_path: Path, eha_db) -> None:
    msg = eha_db.get_message_by_name("EHA_Pressure")
    lines = []
    for k in range(10):
        for bus, bar in (("can0", 10.0), ("can1", 20.0), ("can2", 20.0)):  # one id, 3 buses
            d = msg.encode({"PortA": bar, "PortB": 0.0, "Accumulator": 0.0, "Case": 0.0})
            lines.append(f"({k * 0.01:.6f}) {bus} 100#{d.hex().upper()}")
    log = tmp_path / "two.log"
    log.write_text("\n".join(lines) + "\n")
    text = (
        '[meta]\nid="b"\nschema_version=1\n[[channel]]\nchannel="p_a_pa"\nsource="can"\n'
        'message="EHA_Pressure"\nsignal="PortA"\nunit="bar"\nbus="can1"\n'
    )
    run, report = replay(log, parse_map(text, tmp_path / "m.toml"), dbc=shipped_dbc())
    assert np.allclose(run["p_a_pa"], 20e5)  # only can1's 20 bar
    # can2 repeats can1's frame at the same instant: on another bus, so not a duplicate
    assert report.files[0].duplicate_frames == 0
    assert any("20 frame(s) on buses the map does not take" in n for n in report.files[0].notes)
    assert "bus can0/can1/can2" in "\n".join(inspect_log(log))


def test_progress_bar_on_large_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import pumpfdi.replay.can_io as can_io

    write_log(eha_run(n=5000), tmp_path / "big.blf")  # 35000 frames: several flush chunks
    monkeypatch.setattr(can_io, "_PROGRESS_MIN_BYTES", 0)  # treat this file as large
    _, report = replay(tmp_path / "big.blf", MAP, progress=True)
    assert report.files[0].records == 35000  # 7 frames per sample
    assert "big.blf" in capsys.readouterr().err  # tqdm's bar, labelled with the file
