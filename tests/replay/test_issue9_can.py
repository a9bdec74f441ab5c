"""Issue 9 defects on the CAN side, each on a log that reproduces it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pumpfdi.errors import ConfigError, InputError
from pumpfdi.replay import inspect_log, read_log, replay
from pumpfdi.replay.maps import parse_map

from .conftest import candump

# A standard 0x0C1 and an extended 0x0C1 message (DBC frame id 0x800000C1 = 2147483841).
_TWIN_DBC = """VERSION ""
NS_ :
BS_:
BU_: ECU
BO_ 193 Std: 2 ECU
 SG_ A : 0|16@1+ (1,0) [0|65535] "bar" ECU
BO_ 2147483841 Ext: 2 ECU
 SG_ B : 0|16@1+ (1,0) [0|65535] "bar" ECU
BO_ 194 Never: 2 ECU
 SG_ C : 0|16@1+ (1,0) [0|65535] "bar" ECU
"""


def _twin_map(tmp_path: Path, extra: str = "") -> Path:
    (tmp_path / "twin.dbc").write_text(_TWIN_DBC)
    path = tmp_path / "twin.toml"
    path.write_text(
        '[meta]\nid = "twin"\nschema_version = 1\ndbc = "twin.dbc"\n'
        '[[channel]]\nchannel = "p_a_pa"\nsource = "can"\nmessage = "Std"\nsignal = "A"\n'
        'unit = "bar"\n'
        '[[channel]]\nchannel = "p_b_pa"\nsource = "can"\nmessage = "Ext"\nsignal = "B"\n'
        'unit = "bar"\n' + extra
    )
    return path


def _twin_log(tmp_path: Path, n: int = 2000) -> Path:
    frames = []
    for k in range(n):
        t = k * 1e-3
        frames.append((t, 0xC1, False, (100).to_bytes(2, "little")))  # Std.A = 100 bar
        frames.append((t, 0xC1, True, (200).to_bytes(2, "little")))  # Ext.B = 200 bar
    return candump(tmp_path / "twin.log", frames)


def test_standard_and_extended_id_with_the_same_number_both_decode(tmp_path: Path) -> None:
    cmap = _twin_map(tmp_path)
    run = read_log(_twin_log(tmp_path), cmap)
    # The log holds 2000 frames of each; each id must decode as its own message: A = 100 bar,
    # B = 200 bar exactly (integer raw values, scale 1), never one for the other.
    assert np.all(run["p_a_pa"] == 100e5)
    assert np.all(run["p_b_pa"] == 200e5)
    assert len(run.data) == 2000


def test_inspect_names_both_ids(tmp_path: Path) -> None:
    _twin_map(tmp_path)
    text = "\n".join(inspect_log(_twin_log(tmp_path, 10), tmp_path / "twin.dbc"))
    assert "0x0C1        Std" in text
    assert "0x000000C1x  Ext" in text
    assert "not in database" not in text


def test_absent_message_error_is_true_and_lists_ids_seen(tmp_path: Path) -> None:
    cmap = _twin_map(
        tmp_path,
        '[[channel]]\nchannel = "p_acc_pa"\nsource = "can"\nmessage = "Never"\nsignal = "C"\n'
        'unit = "bar"\n',
    )
    with pytest.raises(InputError) as exc:
        read_log(_twin_log(tmp_path, 10), cmap)
    text = str(exc.value)
    assert "no frame of Never (0x0C2)" in text
    # the ids the log does hold, so the user sees what to map instead
    assert "0x0C1 x10" in text and "0x000000C1x x10" in text


def test_message_typo_lists_database_messages(tmp_path: Path) -> None:
    (tmp_path / "twin.dbc").write_text(_TWIN_DBC)
    cmap = parse_map(
        '[meta]\nid = "t"\nschema_version = 1\ndbc = "twin.dbc"\n'
        '[[channel]]\nchannel = "p_a_pa"\nsource = "can"\nmessage = "Sdt"\nsignal = "A"\n'
        'unit = "bar"\n',
        tmp_path / "t.toml",
    )
    with pytest.raises(ConfigError, match=r"did you mean Std\?.*has: Std, Ext, Never"):
        replay(_twin_log(tmp_path, 5), cmap)


def test_wrapped_angle_is_resampled_through_the_wrap(tmp_path: Path) -> None:
    # A shaft at 10 rev/s logged in [0, 2 pi) every 1 ms (the shipped DBC's Position signal,
    # degrees), resampled at a rate that puts output instants between the samples across
    # every wrap. The true angle at any instant is 2 pi * 10 * t mod 2 pi.
    from .conftest import eha_run

    run = eha_run(n=1000)
    data = run.data.copy()
    data["shaft_angle_rad"] = np.mod(2 * np.pi * 10.0 * data["time_s"], 2 * np.pi)
    from pumpfdi.replay import write_log
    from pumpfdi.run import Run

    write_log(Run(data, {}), tmp_path / "a.blf")
    back = read_log(tmp_path / "a.blf", "eha-can-example", rate_hz=1370.0)
    t = back.time_s
    want = np.mod(2 * np.pi * 10.0 * t, 2 * np.pi)
    err = np.abs((back["shaft_angle_rad"] - want + np.pi) % (2 * np.pi) - np.pi)
    # Bound: the DBC step of Position (0.00549 deg = 9.6e-5 rad) plus linear interpolation of
    # a straight line (exact); straight across the wrap the error would reach ~3 rad.
    assert np.nanmax(err) < 2e-4
    assert np.all((back["shaft_angle_rad"] >= 0) & (back["shaft_angle_rad"] < 2 * np.pi))


def test_wrong_byte_order_is_reported_as_implausible(tmp_path: Path) -> None:
    # The ECU sends A little-endian (raw 0x0180 = 384 = 38.4 bar at 0.1 bar/bit); the rig's
    # DBC declares it big-endian (@0), so the bytes 80 01 read as 0x8001 = 32769 = 3276.9 bar.
    dbc = tmp_path / "swapped.dbc"
    dbc.write_text(
        'VERSION ""\nNS_ :\nBS_:\nBU_: ECU\nBO_ 256 P: 2 ECU\n'
        ' SG_ A : 7|16@0+ (0.1,0) [0|6553.5] "bar" ECU\n'
    )
    frames = [(k * 1e-3, 0x100, False, (0x0180).to_bytes(2, "little")) for k in range(50)]
    log = candump(tmp_path / "p.log", frames)
    cmap = tmp_path / "m.toml"
    cmap.write_text(
        '[meta]\nid = "s"\nschema_version = 1\ndbc = "swapped.dbc"\n[[channel]]\n'
        'channel = "p_a_pa"\nsource = "can"\nmessage = "P"\nsignal = "A"\nunit = "bar"\n'
    )
    _, report = replay(log, cmap)
    ch = report.channels[0]
    # 0x8001 * 0.1 bar = 3276.9 bar = 3.2769e8 Pa, above the 1000 bar (1e8 Pa) bound
    assert ch.implausible == 50
    assert ch.implausible_max == pytest.approx(3.2769e8)
    assert "outside the physical bounds" in "\n".join(report.lines())


def test_frame_id_not_found_lists_the_nearest_ids(tmp_path: Path) -> None:
    cmap = _twin_map(tmp_path)
    text = cmap.read_text().replace('signal = "A"\n', 'signal = "A"\nframe_id = 0x0C3\n', 1)
    text = text.replace('unit = "bar"\n', 'unit = "bar"\nrequired = false\n', 1)
    cmap.write_text(text)
    _, report = replay(_twin_log(tmp_path, 10), cmap)
    # 0x0C3 is not in the log; the nearest ids the log holds are 0x0C1 (both kinds)
    assert any("with frame_id 0xC3" in m and "nearest ids present: 0x0C1" in m
               for m in report.missing), report.missing  # fmt: skip


_RIG_DBC = """VERSION ""
NS_ :
BS_:
BU_: ECU
BO_ 300 Rig: 6 ECU
 SG_ Torque : 0|16@1+ (0.1,0) [0|6553.5] "lbf*in" ECU
 SG_ Oil : 16|16@1+ (0.1,0) [0|6553.5] "F" ECU
 SG_ Flow : 32|16@1+ (0.01,0) [0|655.35] "l/min" ECU
"""


def test_units_are_taken_from_the_dbc_when_the_map_gives_none(tmp_path: Path) -> None:
    (tmp_path / "rig.dbc").write_text(_RIG_DBC)
    cmap = tmp_path / "m.toml"
    cmap.write_text(
        '[meta]\nid = "r"\nschema_version = 1\ndbc = "rig.dbc"\n'
        '[[channel]]\nchannel = "torque_shaft_nm"\nsource = "can"\nmessage = "Rig"\n'
        'signal = "Torque"\n'
        '[[channel]]\nchannel = "temp_fluid_k"\nsource = "can"\nmessage = "Rig"\n'
        'signal = "Oil"\n'
        '[[channel]]\nchannel = "q_a_m3_s"\nsource = "can"\nmessage = "Rig"\nsignal = "Flow"\n'
    )
    raw = (1000).to_bytes(2, "little") + (2120).to_bytes(2, "little") + (1000).to_bytes(2, "little")
    log = candump(tmp_path / "r.log", [(k * 0.01, 300, False, raw) for k in range(20)])
    run = read_log(log, cmap)
    # 100 lbf*in = 11.2984829 N m (1 lbf in = 0.112984829 N m, NIST SP 811); 212.0 degF =
    # 373.15 K; 10 l/min = 1.6667e-4 m3/s. rel 1e-9: exact definitions, float rounding only.
    assert run["torque_shaft_nm"][0] == pytest.approx(11.298482902761671, rel=1e-9)
    assert run["temp_fluid_k"][0] == pytest.approx(373.15, rel=1e-9)
    assert run["q_a_m3_s"][0] == pytest.approx(10e-3 / 60, rel=1e-9)


def test_a_dbc_unit_of_the_wrong_dimension_names_the_entry(tmp_path: Path) -> None:
    (tmp_path / "rig.dbc").write_text(_RIG_DBC)
    cmap = tmp_path / "m.toml"
    cmap.write_text(
        '[meta]\nid = "r"\nschema_version = 1\ndbc = "rig.dbc"\n[[channel]]\n'
        'channel = "p_a_pa"\nsource = "can"\nmessage = "Rig"\nsignal = "Oil"\n'
    )
    log = candump(tmp_path / "r.log", [(0.0, 300, False, bytes(6))])
    with pytest.raises(ConfigError, match=r"channel\[0\].*the DBC's unit of Rig.Oil.*not Pa"):
        read_log(log, cmap)
