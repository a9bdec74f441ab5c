"""End to end with the real diagnosis (tiny library, conftest): a simulated faulty pre-flight
check exported as CAN frames, played into a python-can virtual bus, diagnosed by the service
within a bounded time, and still there after a restart; and the window path is the
``pumpfdi.diagnose`` path."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import can
import numpy as np
import pytest
from fastapi.testclient import TestClient

from pumpfdi.diagnosis import diagnose
from pumpfdi.replay import read_log, write_log
from pumpfdi.service import HealthState, Monitor
from pumpfdi.service.app import DiagnosisService, create_app
from pumpfdi.service.config import ServiceConfig

from .conftest import wait_for

pytestmark = [
    pytest.mark.slow,
    # numpy's nanvar warns inside the diagnosis fit (diagnosis/residuals.py surrogate_error)
    # when a tiny library's condition fold holds one healthy row: the diagnosis layer's, not
    # the service's; the fit itself completes
    pytest.mark.filterwarnings("ignore:Degrees of freedom <= 0 for slice:RuntimeWarning"),
]


def test_a_fed_run_is_diagnosed_exactly_as_pumpfdi_diagnose_does(tiny):
    direct = diagnose(tiny.plate, tiny.lib, pump="eha-mbd7", options=tiny.options)
    got: list[HealthState] = []
    with Monitor(str(tiny.lib), options=tiny.options, name="same") as mon:
        mon.subscribe(got.append)
        mon.feed_run(tiny.plate, offset_s=1000.0)
        mon.flush()
        assert mon.wait_idle(60)
    (state,) = got
    # same window (the run's own samples: the start is found on its ramp), same code path,
    # same fitted model: the same answer to rounding
    assert state.state == direct.state == "faulty"
    assert state.top_fault == direct.top.fault == "distribution_plate_wear"
    assert state.confidence == pytest.approx(direct.top.probability, rel=1e-9)
    assert state.health["anomaly"] == pytest.approx(
        np.sqrt(direct.detection["statistic"] / direct.detection["threshold"]), rel=1e-9
    )


def test_two_checks_in_one_stream_are_two_windows_diagnosed_as_their_runs(tiny):
    runs = [tiny.healthy, tiny.plate]
    direct = [diagnose(r, tiny.lib, pump="eha-mbd7", options=tiny.options) for r in runs]
    got: list[HealthState] = []
    with Monitor(str(tiny.lib), options=tiny.options, name="two") as mon:
        mon.subscribe(got.append)
        mon.feed_run(runs[0], offset_s=10.0)  # back to back: 0.5 s apart, rest between
        mon.feed_run(runs[1], offset_s=11.0)
        mon.flush()
        assert mon.wait_idle(60)
    assert [s.t_start_s for s in got] == pytest.approx([10.0, 11.0], abs=1e-4)
    assert [s.state for s in got] == [d.state for d in direct]
    assert [s.top_fault for s in got] == [d.top.fault if d.top else None for d in direct]
    assert got[1].top_fault == "distribution_plate_wear"


def test_faulty_run_on_a_virtual_bus_is_reported_and_survives_a_restart(tiny, tmp_path: Path):
    blf = tmp_path / "plate.blf"
    write_log(tiny.plate, blf)
    with can.LogReader(str(blf)) as reader:
        frames = list(reader)
    assert len(frames) >= 40000  # 4 messages x 10 001 samples
    expected = diagnose(
        read_log(blf, "eha-can-example"), tiny.lib, pump="eha-mbd7", options=tiny.options
    )
    channel = "svc-e2e"
    cfg = ServiceConfig(
        library=str(tiny.lib),
        channel_map="eha-can-example",
        source=f"can:virtual:{channel}",
        db=str(tmp_path / "e2e.db"),
        false_alarm_rate=tiny.options.false_alarm_rate,
        novelty_rate=tiny.options.novelty_rate,
        name="bench-pump",
    )
    with TestClient(create_app(cfg)) as client:
        svc: DiagnosisService = client.app.state.service
        assert svc.wait_ready(300)
        wait_for(lambda: client.get("/readyz").json()["checks"]["source"]["ok"], 30)
        sender = can.Bus(interface="virtual", channel=channel, preserve_timestamps=True)

        def play() -> None:
            for f in frames:
                sender.send(f)

        t0 = time.monotonic()
        th = threading.Thread(target=play)
        th.start()
        th.join()
        sender.shutdown()

        def reported():
            cur = client.get("/v1/state").json()["current"]
            return cur if cur and cur["state"] != "waiting" else None

        # bounded time: the window closes at most idle_close_s (2 s) after the last frame,
        # then one diagnosis (about 0.5 s here); 60 s leaves room for a loaded machine
        cur = wait_for(reported, 60)
        took = time.monotonic() - t0
        assert cur["state"] == "faulty" and cur["top_fault"] == "distribution_plate_wear"
        assert cur["top_fault"] == expected.top.fault
        assert cur["confidence"] == pytest.approx(expected.top.probability, abs=0.02)
        counters = client.get("/v1/state").json()["counters"]
        assert counters["decoder"]["counts"]["frames"] == len(frames)  # none dropped
        assert counters["decoder"]["counts"]["malformed"] == 0
        first_id = cur["diagnosis_id"]
        assert took < 60
    # a restart on the same database: the diagnosis is there, and served as the state
    with TestClient(create_app(cfg)) as client:
        svc = client.app.state.service
        assert svc.wait_ready(300)
        cur = client.get("/v1/state").json()["current"]
        assert cur["diagnosis_id"] == first_id and cur["top_fault"] == "distribution_plate_wear"
        hist = client.get("/v1/diagnoses").json()
        assert hist["total"] == 1 and hist["items"][0]["id"] == first_id
        report = client.get(hist["items"][0]["href"]).json()["report"]
        assert report["diagnosis"]["candidates"][0]["fault"] == "distribution_plate_wear"
