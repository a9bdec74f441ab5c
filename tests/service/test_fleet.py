"""Prognosis on a simulated fleet history with a known drift, through the whole service path
(windows of test checks -> diagnoses -> health history in the store -> drift fit with the
fault file's law -> /v1/state and /metrics).

The fleet: 16 pumps, one pre-flight check per flight. Eight have distribution-plate wear
growing linearly (the ``linear`` law of faults/distribution_plate_wear.toml), eight bearing
damage growing exponentially (``exponential``, faults/bearing_degradation.toml), each at its
own known rate; the diagnosed severity scatters around the true one (Gaussian, sigma 0.03 for
the linear fault; 5 % multiplicative for the exponential one: assumed, the order of a
severity regressor's error on a dense library). The severities are what the fake engine
reports (conftest), so the drift truth is exact and the test checks the prognosis, not the
classifier.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient

from pumpfdi.service import Monitor, Store
from pumpfdi.service.app import DiagnosisService, create_app
from pumpfdi.service.config import ServiceConfig
from pumpfdi.service.store import sqlite_url

from .conftest import FakeEngine, check_samples

FLIGHTS = 12


def fly(mon: Monitor, severities: np.ndarray, fault: str) -> None:
    mon.backpressure = True  # fed as fast as a log replay: wait for the diagnoses, drop none
    for k, sev in enumerate(severities):
        t, cols = check_samples(100.0 + 2.0 * k, float(sev))
        if fault == "bearing":
            cols["q_drain_m3_s"] = np.full(t.size, float(sev) * 1e-3)  # the fake's bearing channel
        mon.feed_arrays(t, cols)
    mon.flush()
    assert mon.wait_idle(30)


def truth(kind: str, pump: int) -> tuple[np.ndarray, float]:
    """True severity per flight (1..FLIGHTS) and the true flights left after the last one."""
    f = np.arange(1.0, FLIGHTS + 1)
    if kind == "linear":
        rate = 0.03 + 0.005 * pump  # per flight
        sev = 0.15 + rate * f
        return sev, (1.0 - 0.15) / rate - FLIGHTS
    growth = 0.08 + 0.01 * pump  # per flight
    sev = 0.12 * np.exp(growth * f)
    return sev, math.log(1.0 / 0.12) / growth - FLIGHTS


def test_fleet_prognosis_covers_the_known_crossing(tmp_path: Path):
    store = Store(sqlite_url(tmp_path / "fleet.db"))
    hits, results = 0, []
    for kind, fault in (("linear", "plate"), ("exponential", "bearing")):
        for pump in range(8):
            rng = np.random.default_rng(100 * pump + len(kind))
            sev, left = truth(kind, pump)
            noisy = (
                sev + rng.normal(0.0, 0.03, sev.size)
                if kind == "linear"
                else (sev * np.exp(rng.normal(0.0, 0.05, sev.size)))
            )
            mon = Monitor(FakeEngine(), name=f"{fault}-{pump}", store=store).start()
            fly(mon, noisy, fault)
            p = mon.trends()[f"severity:{fault}"]
            mon.stop()
            prog = p["prognosis"]["flights"]
            assert p["law"] == kind  # the law of the fault file (FakeEngine.fault_laws)
            assert prog["status"] == "ok", prog["message"]
            lo, hi = prog["interval"]
            results.append((fault, pump, left, prog["remaining"], lo, hi))
            hits += lo <= left <= hi
    # 16 pumps at 90 % coverage: 14.4 expected; 12 or fewer has probability 7 % under the
    # binomial (the seeds are fixed, so the count is repeatable); every estimate within 40 %
    assert hits >= 13, results
    for _, _, left, est, _, _ in results:
        assert est == pytest.approx(left, rel=0.4)


def test_too_few_and_too_noisy_are_said(tmp_path: Path):
    with Monitor(FakeEngine(), name="young") as mon:
        fly(mon, np.array([0.2, 0.25, 0.3]), "plate")  # 3 flights: too few for a line
        prog = mon.trends()["severity:plate"]["prognosis"]["flights"]
    assert prog["status"] == "too_few" and prog["remaining"] is None
    rng = np.random.default_rng(7)
    with Monitor(FakeEngine(), name="noisy") as mon:
        fly(mon, 0.4 + rng.normal(0.0, 0.2, FLIGHTS).clip(-0.3, 0.5), "plate")
        prog = mon.trends()["severity:plate"]["prognosis"]["flights"]
    assert prog["status"] in ("too_noisy", "no_drift"), prog["message"]
    assert prog["remaining"] is None or not math.isfinite(prog["interval"][1] or math.inf)


def test_the_prognosis_is_on_state_page_data_and_metrics(tmp_path: Path):
    cfg = ServiceConfig(
        library="fake",
        db=str(tmp_path / "p.db"),
        name="plate-pump",
        thresholds={"severity:plate": 0.8},
    )
    svc = DiagnosisService(cfg, engine=FakeEngine())
    sev, _ = truth("linear", 0)
    with TestClient(create_app(cfg, service=svc)) as client:
        assert svc.wait_ready(30)
        fly(svc.monitor, sev, "plate")
        tr = client.get("/v1/state").json()["trends"]["severity:plate"]
        prog = tr["prognosis"]["flights"]
        # the operator's threshold 0.8: 0.15 + 0.03 f = 0.8 at f = 21.67, 9.67 after flight 12
        assert tr["threshold"] == 0.8
        assert prog["remaining"] == pytest.approx((0.8 - 0.15) / 0.03 - FLIGHTS, abs=1e-6)
        assert len(tr["points"]) == FLIGHTS
        text = client.get("/metrics").text
        line = [
            x
            for x in text.splitlines()
            if x.startswith("pumpfdi_prognosis_remaining{")
            and 'index="severity:plate"' in x
            and 'axis="flights"' in x
            and 'bound="estimate"' in x
        ]
        assert len(line) == 1 and float(line[0].split()[-1]) == pytest.approx(
            prog["remaining"], rel=1e-9
        )
