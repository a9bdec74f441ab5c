"""The embeddable Monitor: events, threads, bounded memory, persistence, resume."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.service import HealthState, Monitor, Store
from pumpfdi.service.store import StoreError

from .conftest import FakeEngine, check_samples, wait_for


def feed_checks(mon: Monitor, severities: list[float], t0: float = 100.0, gap_s: float = 1.0):
    for i, sev in enumerate(severities):
        t, cols = check_samples(t0 + i * gap_s, sev)
        mon.feed_arrays(t, cols)
    mon.flush()


def test_each_check_gives_a_health_state(fake):
    states: list[HealthState] = []
    with Monitor(fake, name="m1") as mon:
        mon.subscribe(states.append)
        feed_checks(mon, [0.05, 0.3])
        assert mon.wait_idle(10)
    assert [s.state for s in states] == ["healthy", "faulty"]
    s = states[1]
    # the fake engine's answer: severity = mean p_a / 1e7 = 0.3, probability 0.9
    assert s.top_fault == "plate" and s.severity == pytest.approx(0.3)
    assert s.confidence == pytest.approx(0.9) and s.window == 2 and s.flight == 2
    assert s.t_start_s == pytest.approx(101.0) and s.latency_s >= 0.0
    assert s.health["severity:plate"] == pytest.approx(0.3)
    assert s.health["anomaly"] == pytest.approx(3.0)  # sqrt((0.3 / 0.1)^2 / 1)
    assert states[0].confidence == 0.5  # healthy: the detection p-value


def test_diagnosis_runs_off_the_receiving_thread(fake):
    # the engine is held until the feeder has returned: on the receiving thread the first
    # diagnosis would block the feeder (30 s, then every call fails); off it, feeding returns
    # with at most one diagnosis started. No wall-clock bound, so a loaded machine cannot fail it.
    gate = threading.Event()
    slow = FakeEngine(gate=gate)
    with Monitor(slow, name="m2", max_pending=8) as mon:
        feed_checks(mon, [0.2, 0.3, 0.4])
        started = slow.calls
        gate.set()
        assert mon.wait_idle(20)
        st = mon.stats()
    assert started <= 1, started
    assert slow.calls == 3 and slow.threads == {"pumpfdi-m2"}
    assert threading.current_thread().name not in slow.threads
    assert st["windows_diagnosed"] == 3


def test_backpressure_blocks_the_feeder_and_loses_nothing():
    slow = FakeEngine(delay_s=0.2)
    with Monitor(slow, name="bp", max_pending=1, backpressure=True) as mon:
        t0 = time.perf_counter()
        feed_checks(mon, [0.2] * 5, gap_s=0.8)
        fed = time.perf_counter() - t0
        assert mon.wait_idle(20)
        st = mon.stats()
    assert st["windows_dropped"] == 0 and st["windows_diagnosed"] == 5
    assert fed >= 0.2 * 3  # the feeder waited for the diagnoses (at most 1 waiting + 1 busy)


def test_a_slow_diagnosis_drops_windows_instead_of_growing(fake):
    slow = FakeEngine(delay_s=0.3)
    with Monitor(slow, name="m3", max_pending=1) as mon:
        feed_checks(mon, [0.2] * 6, gap_s=0.8)
        assert mon.wait_idle(20)
        st = mon.stats()
    assert st["windows_closed"] == 6
    assert st["windows_dropped"] >= 1
    assert st["windows_diagnosed"] + st["windows_dropped"] == 6


def test_concurrent_feeders_are_counted_exactly(fake):
    from pumpfdi.replay import shipped_dbc
    from pumpfdi.replay.can_io import load_database

    db = load_database(shipped_dbc()).db
    msg = db.get_message_by_name("EHA_Pressure")
    data = msg.encode({"PortA": 100.0, "PortB": 50.0, "Accumulator": 50.0, "Case": 1.0})
    mon = Monitor(fake, "eha-can-example", name="m4").start()
    n, k = 5000, 4

    def produce(j: int) -> None:
        for i in range(n):
            mon.feed_frame((j * 1000.0 + i * 1e-3, msg.frame_id, data))

    threads = [threading.Thread(target=produce, args=(j,)) for j in range(k)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    mon.stop()
    dec = mon.stats()["decoder"]["counts"]
    assert dec["frames"] == n * k and dec["malformed"] == 0


def test_a_window_that_cannot_be_diagnosed_is_an_error_state_and_the_next_is_fine(fake):
    states: list[HealthState] = []
    with Monitor(fake, name="m5") as mon:
        mon.subscribe(states.append)
        t, cols = check_samples(10.0, 0.3)
        del cols["p_a_pa"]  # the fake engine needs it: a missing-channel diagnosis error
        mon.feed_arrays(t, cols)
        feed_checks(mon, [0.3], t0=12.0)
        assert mon.wait_idle(10)
    assert [s.state for s in states] == ["error", "faulty"]
    assert "p_a_pa" in states[0].error
    assert mon.stats()["windows_failed"] == 1


def test_bad_samples_are_counted_and_dropped(fake):
    with Monitor(fake, name="m6") as mon:
        t, cols = check_samples(10.0, 0.3)
        cols["p_a_pa"][5] = np.nan
        cols["p_a_pa"][6] = -1e6  # a negative absolute pressure
        cols["temp_fluid_k"][7] = np.inf
        cols["flow_lpm"] = np.zeros(t.size)  # not a canonical channel
        mon.feed_arrays(t, cols)
        st = mon.stats()
    assert st["input"]["nan"] == 2 and st["input"]["out_of_range"] == 1
    assert st["unknown_channels"] == {"flow_lpm": t.size}
    with pytest.raises(Exception, match="values for"):
        mon.feed_arrays(t, {"p_a_pa": np.zeros(3)})


def test_a_failing_subscriber_does_not_stop_the_monitor(fake):
    got: list[HealthState] = []

    def bad(_s: HealthState) -> None:
        raise RuntimeError("subscriber bug")

    with Monitor(fake, name="m7") as mon:
        mon.subscribe(bad)
        mon.subscribe(got.append)
        feed_checks(mon, [0.3, 0.4])
        assert mon.wait_idle(10)
    assert len(got) == 2


def test_two_monitors_in_one_process_share_nothing():
    a, b = FakeEngine(), FakeEngine()
    with Monitor(a, name="a") as ma, Monitor(b, name="b") as mb:
        feed_checks(ma, [0.3])
        feed_checks(mb, [0.05, 0.05])
        assert ma.wait_idle(10) and mb.wait_idle(10)
        assert ma.last.state == "faulty" and mb.last.state == "healthy"
        assert ma.stats()["window_seq"] == 1 and mb.stats()["window_seq"] == 2
    assert a.calls == 1 and b.calls == 2


def test_stop_and_restart_resumes_from_the_store(tmp_path: Path):
    url = f"sqlite:///{tmp_path / 'm.db'}"
    with Monitor(FakeEngine(), name="pump-7", store=url) as mon:
        feed_checks(mon, [0.2, 0.3, 0.4])
        assert mon.wait_idle(10)
        before = mon.last
    again = Monitor(FakeEngine(), name="pump-7", store=url).start()
    try:
        assert again.last == before  # the last state, as stored
        assert again.stats()["window_seq"] == 3 and again.stats()["flight"] == 3
        assert [p.value for p in again.history.points("severity:plate")] == pytest.approx(
            [0.2, 0.3, 0.4]
        )
        feed_checks(again, [0.5], t0=200.0)
        assert again.wait_idle(10)
        assert again.last.window == 4 and again.last.flight == 4
    finally:
        again.stop()
    other = Monitor(FakeEngine(), name="pump-8", store=url).start()  # another pump: its own
    assert other.last is None and other.stats()["window_seq"] == 0
    other.stop()


class FlakyStore(Store):
    """A store whose first writes fail as a full disk would."""

    def __init__(self, url: str, fail: int) -> None:
        super().__init__(url)
        self.fail = fail

    def add_diagnosis(self, *a, **kw):  # type: ignore[no-untyped-def]
        if self.fail > 0:
            self.fail -= 1
            raise StoreError(f"{self.label}: cannot store a diagnosis (database or disk is full)")
        return super().add_diagnosis(*a, **kw)


def test_results_that_cannot_be_stored_are_kept_and_written_later(tmp_path: Path):
    store = FlakyStore(f"sqlite:///{tmp_path / 'f.db'}", fail=2)
    with Monitor(FakeEngine(), name="f", store=store) as mon:
        feed_checks(mon, [0.2, 0.3])
        assert mon.wait_idle(10)
        st = mon.stats()
        assert st["store_errors"] == 2 and "disk is full" in st["store_error"]
        assert mon.last.state == "faulty"  # the diagnosis is there, only not stored yet
        wait_for(lambda: mon.stats()["unsaved"] == 0, 10)
    rows = store.list_diagnoses(monitor="f")
    assert sorted(r["window"] for r in rows) == [1, 2]


def test_bad_arguments_are_one_line_errors(fake):
    with pytest.raises(ConfigError, match="--windows"):
        Monitor(fake, windows="weekly")
    with pytest.raises(ConfigError, match="--name"):
        Monitor(fake, name="")
    with pytest.raises(ConfigError, match="without a channel map"):
        Monitor(fake).feed_frame((0.0, 0x100, b"\0" * 8))


def test_time_windows_and_trends(fake):
    with Monitor(fake, name="tw", windows="time", window_s=0.5, backpressure=True) as mon:
        for k in range(6):  # a steady 0.5 s window each, severity growing 0.2 + 0.05 k
            t = 10.0 + k * 0.5 + np.arange(500) / 1000.0
            mon.feed_arrays(t, {"p_a_pa": np.full(500, (0.2 + 0.05 * k) * 1e7)})
        mon.feed_arrays([13.2], {"p_a_pa": [0.0]})
        assert mon.wait_idle(10)
        tr = mon.trends()["severity:plate"]
    assert [round(p[2], 3) for p in tr["points"]] == [0.2, 0.25, 0.3, 0.35, 0.4, 0.45]
    prog = tr["prognosis"]["flights"]
    # 0.2 + 0.05 (f - 1) reaches 1 at flight 17: 11 flights after the sixth (a window holds
    # both its ends, so each mean has 1/501 of the next window's value: +-0.005 flights)
    assert prog["status"] == "ok" and prog["remaining"] == pytest.approx(11.0, abs=0.01)


def test_monitor_is_public_api():
    import pumpfdi

    assert pumpfdi.Monitor is Monitor and pumpfdi.HealthState is HealthState
