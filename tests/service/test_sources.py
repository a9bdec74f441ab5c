"""Sources: a python-can virtual bus (and one that disappears and returns), an MCAP folder,
a replayed log at real time and as fast as possible."""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any

import can
import numpy as np
import pandas as pd
import pytest

from pumpfdi.replay import shipped_dbc, write_log
from pumpfdi.replay.can_io import load_database
from pumpfdi.run import Run
from pumpfdi.service import Monitor
from pumpfdi.service.sources import CanSource, McapDirSource, ReplaySource, parse_source

from .conftest import FakeEngine, check_samples, wait_for

DB = load_database(shipped_dbc()).db


def check_frames(t0: float, severity: float) -> list[can.Message]:
    """One test check as EHA CAN frames (pressure, motor, thermal at 1 kHz)."""
    t, cols = check_samples(t0, severity)
    pres, mot, th = (
        DB.get_message_by_name(n) for n in ("EHA_Pressure", "EHA_Motor", "EHA_Thermal")
    )
    out = []
    for i, ti in enumerate(t):
        rpm = cols["shaft_speed_rad_s"][i] * 60.0 / (2 * np.pi)
        for m, vals in (
            (
                pres,
                {"PortA": cols["p_a_pa"][i] / 1e5, "PortB": 50.0, "Accumulator": 50.0, "Case": 1.0},
            ),
            (mot, {"Speed": rpm, "Position": 0.0, "Torque": 0.0, "MotorState": 1}),
            (th, {"FluidTemp": 46.85, "JackPos": 0.0}),
        ):
            out.append(
                can.Message(
                    timestamp=float(ti),
                    arbitration_id=m.frame_id,
                    data=m.encode(vals),
                    is_extended_id=False,
                )
            )
    return out


def send(channel: str, frames: list[can.Message]) -> None:
    with can.Bus(interface="virtual", channel=channel, preserve_timestamps=True) as bus:
        for f in frames:
            bus.send(f)


def test_source_specs():
    assert parse_source("can:virtual:bench").interface == "virtual"
    assert parse_source("replay:/x/y.blf").kind == "replay"
    from pumpfdi.errors import ConfigError

    for bad in ("can:virtual", "tcp:1.2.3.4", "mcap-dir:", "bus"):
        with pytest.raises(ConfigError, match="--source"):
            parse_source(bad)


def test_frames_from_a_virtual_bus_are_diagnosed():
    mon = Monitor(FakeEngine(), "eha-can-example", name="bus").start()
    src = CanSource("virtual", "svc-test-1")
    src.start(mon)
    wait_for(lambda: src.status()["state"] == "up", 10)
    send("svc-test-1", check_frames(100.0, 0.3) + check_frames(101.5, 0.3)[:60])
    wait_for(lambda: mon.last is not None, 20)
    src.stop()
    mon.stop()
    assert mon.last.state == "faulty" and mon.last.severity == pytest.approx(0.3, abs=1e-3)
    assert mon.stats()["decoder"]["counts"]["frames"] >= 2400


class LostBus:
    """A bus that delivers ``n`` frames of a real virtual bus, then fails (unplugged)."""

    def __init__(self, channel: str, n: int) -> None:
        self.bus = can.Bus(interface="virtual", channel=channel)
        self.n = n

    def recv(self, timeout: float | None = None) -> Any:
        if self.n <= 0:
            raise can.CanOperationError("Network is down")
        self.n -= 1
        return self.bus.recv(timeout)

    def shutdown(self) -> None:
        self.bus.shutdown()


def test_a_bus_that_disappears_and_comes_back_is_reconnected():
    attempts: list[str] = []

    def factory() -> Any:
        attempts.append("x")
        if len(attempts) == 1:
            raise can.CanInitializationError("no such device can9")  # not there yet
        if len(attempts) == 2:
            return LostBus("svc-test-2", 100)  # works, then is lost after 100 frames
        return can.Bus(interface="virtual", channel="svc-test-2")

    mon = Monitor(FakeEngine(), "eha-can-example", name="lost").start()
    src = CanSource("virtual", "svc-test-2", bus_factory=factory, backoff_s=(0.05, 0.2))
    src.start(mon)
    wait_for(lambda: src.status()["state"] == "up", 10)
    send("svc-test-2", check_frames(10.0, 0.2)[:300])  # the bus is lost in the middle
    wait_for(lambda: len(attempts) >= 3 and src.status()["state"] == "up", 10)
    send("svc-test-2", check_frames(20.0, 0.4) + check_frames(21.5, 0.4)[:60])
    wait_for(lambda: mon.last is not None, 20)
    st = src.status()
    src.stop()
    mon.stop()
    # one failed open, one lost bus, one reconnection (the first open is not a reconnection)
    assert st["connect_errors"] == 1 and st["bus_errors"] == 1 and st["reconnects"] == 1
    assert mon.last.state == "faulty" and mon.last.severity == pytest.approx(0.4, abs=1e-3)


def test_a_silent_bus_is_reopened():
    opened: list[int] = []

    def factory() -> Any:
        opened.append(1)
        return can.Bus(interface="virtual", channel="svc-test-3")

    mon = Monitor(FakeEngine(), "eha-can-example", name="silent").start()
    src = CanSource(
        "virtual",
        "svc-test-3",
        bus_factory=factory,
        silence_s=0.3,
        recv_timeout_s=0.05,
        backoff_s=(0.05, 0.1),
    )
    src.start(mon)
    wait_for(lambda: len(opened) >= 3, 10)
    src.stop()
    mon.stop()
    assert src.status()["reconnects"] >= 2


def run_of(t0: float, severity: float) -> Run:
    t, cols = check_samples(t0, severity)
    return Run(pd.DataFrame({"time_s": t - t[0], **cols}), {"source": "test"})


def test_an_mcap_folder_is_watched_for_new_files(tmp_path: Path):
    from pumpfdi.service.store import Store, sqlite_url

    folder = tmp_path / "logs"
    folder.mkdir()
    store = Store(sqlite_url(tmp_path / "m.db"))
    mon = Monitor(FakeEngine(), name="dir", store=store, backpressure=True).start()
    src = McapDirSource(folder, "pumpfdi-mcap-run", store=store, poll_s=0.1)
    src.start(mon)
    write_log(run_of(0.0, 0.3), tmp_path / "a.mcap")
    (tmp_path / "a.mcap").rename(folder / "a.mcap")
    wait_for(lambda: src.status()["files_done"] == 1 and mon.last is not None, 30)
    assert mon.last.severity == pytest.approx(0.3, abs=1e-3)
    # a file still being written (no MCAP footer yet) waits; a broken one is recorded
    half = (folder / "a.mcap").read_bytes()[:-200]
    (folder / "b.mcap").write_bytes(half)
    (folder / "c.mcap").write_bytes(b"\x89MCAP0\r\n" + b"garbage" * 10 + b"\x89MCAP0\r\n")
    wait_for(lambda: src.status()["files_failed"] == 1, 30)
    assert "b.mcap" in src.status()["waiting"]
    seen = store.seen_files("dir")
    assert seen[str(folder / "a.mcap")][2] == "done"
    assert seen[str(folder / "c.mcap")][2].startswith("failed:")
    src.stop()
    mon.stop()
    # a restart does not take the same files again
    mon2 = Monitor(FakeEngine(), name="dir", store=store, backpressure=True).start()
    src2 = McapDirSource(folder, "pumpfdi-mcap-run", store=store, poll_s=0.1)
    src2.start(mon2)
    time.sleep(0.6)
    assert src2.status()["files_done"] == 0 and mon2.stats()["window_seq"] == 1
    src2.stop()
    mon2.stop()


def test_a_log_is_replayed_at_real_time_or_as_fast_as_possible(tmp_path: Path):
    # a long silent gap between the two checks: at speed 2 the replay must wait half of it,
    # as fast as possible it must not (a margin that the decoding time of a loaded machine does
    # not eat: with a 1.5 s gap this test failed under load, 2026-12-18)
    frames = check_frames(0.0, 0.3) + check_frames(8.0, 0.3)[:90]
    log = tmp_path / "check.asc"
    with can.Logger(str(log)) as w:
        for f in frames:
            w.on_message_received(f)
    span = frames[-1].timestamp - frames[0].timestamp  # about 8 s of bus time
    timings = {}
    for speed in (2.0, None):
        mon = Monitor(FakeEngine(), "eha-can-example", name=f"r{speed}", backpressure=True)
        mon.start()
        src = ReplaySource(log, "eha-can-example", speed=speed)
        t0 = time.perf_counter()
        src.start(mon)
        assert src.wait_finished(60)
        timings[speed] = time.perf_counter() - t0
        assert mon.wait_idle(20)
        mon.stop()
        assert mon.last is not None and mon.last.severity == pytest.approx(0.3, abs=1e-3)
    # at speed 2 the replay follows the log's clock (half its span, less one pacing step of
    # 64 frames); as fast as possible it does not wait at all
    assert timings[2.0] >= span / 2 - 0.05
    assert timings[None] < span / 2 - 0.05


def test_threads_do_not_outlive_their_sources():
    before = {t.name for t in threading.enumerate()}
    mon = Monitor(FakeEngine(), "eha-can-example", name="thr").start()
    src = CanSource("virtual", "svc-test-4")
    src.start(mon)
    wait_for(lambda: src.status()["state"] == "up", 10)
    src.stop()
    mon.stop()
    after = {t.name for t in threading.enumerate()}
    assert not {n for n in after - before if n.startswith("pumpfdi")}
