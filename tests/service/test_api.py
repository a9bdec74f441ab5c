"""The HTTP API (create_app): endpoints, paging, uploads, auth, metrics, clear 4xx/5xx."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fastapi.testclient import TestClient

from pumpfdi.run import Run
from pumpfdi.service.app import DiagnosisService, create_app
from pumpfdi.service.config import ServiceConfig

from .conftest import FakeEngine, check_samples

TOKEN = "s3cret-token-of-the-test"


def make(tmp_path: Path, **kw) -> tuple[TestClient, DiagnosisService]:
    cfg = ServiceConfig(
        library="fake",
        db=str(tmp_path / "api.db"),
        name="api",
        **{"max_upload_bytes": 200_000, **kw},
    )
    svc = DiagnosisService(cfg, engine=FakeEngine())
    client = TestClient(create_app(cfg, service=svc))
    return client, svc


def feed(svc: DiagnosisService, sevs: list[float], t0: float = 100.0) -> None:
    svc.monitor.backpressure = True  # fed faster than real time: wait for the worker, drop none
    for i, s in enumerate(sevs):
        t, cols = check_samples(t0 + i, s)
        svc.monitor.feed_arrays(t, cols)
    svc.monitor.flush()
    assert svc.monitor.wait_idle(10)


@pytest.fixture
def api(tmp_path: Path):
    client, svc = make(tmp_path)
    with client:
        assert svc.wait_ready(30)
        yield client, svc


def test_health_ready_and_state(api):
    client, svc = api
    assert client.get("/healthz").json()["status"] == "ok"
    r = client.get("/readyz")
    assert r.status_code == 200 and r.json()["ready"] is True
    feed(svc, [0.05, 0.4])
    s = client.get("/v1/state").json()
    assert s["current"]["state"] == "faulty" and s["current"]["top_fault"] == "plate"
    assert s["current"]["diagnosis_id"] == 2
    assert s["counters"]["windows_diagnosed"] == 2
    assert set(s["trends"]) == {"anomaly", "severity:plate"}
    assert s["trends"]["severity:plate"]["prognosis"]["flights"]["status"] == "too_few"
    json.dumps(s, allow_nan=False)  # valid JSON: no NaN


def test_history_is_paged_and_filtered(api):
    client, svc = api
    feed(svc, [0.05, 0.2, 0.3, 0.05, 0.4])
    p1 = client.get("/v1/diagnoses?limit=2").json()
    assert [r["window"] for r in p1["items"]] == [5, 4] and p1["total"] == 5
    p2 = client.get(p1["next"]).json()
    assert [r["window"] for r in p2["items"]] == [3, 2]
    faulty = client.get("/v1/diagnoses?state=faulty").json()
    assert [r["window"] for r in faulty["items"]] == [5, 3, 2]
    t3 = p2["items"][0]["created_s"]
    since = client.get(f"/v1/diagnoses?since={t3}").json()
    assert [r["window"] for r in since["items"]] == [5, 4, 3]
    iso = p2["items"][0]["time_utc"]
    until = client.get(f"/v1/diagnoses?until={iso}").json()  # ms-rounded: window 3 may be in
    assert [r["window"] for r in until["items"]][-2:] == [2, 1]
    one = client.get(p1["items"][0]["href"]).json()
    assert one["report"]["diagnosis"]["state"] == "faulty"
    assert one["report"]["window"]["mode"] == "profile"


def test_clear_4xx_for_bad_queries(api):
    client, _ = api
    r = client.get("/v1/diagnoses?since=yesterday")
    assert r.status_code == 422 and "since" in r.json()["error"]
    assert client.get("/v1/diagnoses?limit=0").status_code == 422
    assert client.get("/v1/diagnoses?state=broken").status_code == 422
    r = client.get("/v1/diagnoses/12345")
    assert r.status_code == 404 and r.json() == {"error": "no diagnosis 12345"}


def run_parquet(tmp_path: Path, severity: float) -> bytes:
    t, cols = check_samples(0.0, severity)
    run = Run(pd.DataFrame({"time_s": t - t[0], **cols}), {"source": "test"})
    p = tmp_path / "up.parquet"
    run.to_parquet(p)
    return p.read_bytes()


def test_upload_a_log_and_get_its_diagnosis(api, tmp_path: Path):
    client, _ = api
    body = run_parquet(tmp_path, 0.35)
    r = client.post("/v1/diagnose?filename=check.parquet", content=body)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["diagnosis"]["state"] == "faulty" and out["stored"] is True
    assert out["diagnosis"]["candidates"][0]["severity"] == pytest.approx(0.35, abs=1e-3)
    r = client.post("/v1/diagnose", files={"file": ("check.parquet", body)})  # multipart
    assert r.status_code == 200 and r.json()["name"] == "check.parquet"
    uploads = client.get("/v1/diagnoses?kind=upload").json()
    assert uploads["total"] == 2 and uploads["items"][0]["source"] == "upload:check.parquet"


def test_an_upload_that_is_not_a_log_is_422(api):
    client, _ = api
    r = client.post("/v1/diagnose?filename=notes.txt", content=b"hello")
    assert r.status_code == 422 and "not a log file suffix" in r.json()["error"]
    r = client.post("/v1/diagnose?filename=run.blf", content=b"this is not a BLF file" * 10)
    assert r.status_code == 422 and r.json()["error"].startswith("run.blf: ")
    assert "/tmp" not in r.json()["error"]  # names the upload, not the server's temp file
    r = client.post("/v1/diagnose?filename=run.parquet", content=b"PAR1 broken")
    assert r.status_code == 422 and "Parquet" in r.json()["error"]
    r = client.post("/v1/diagnose", content=b"")
    assert r.status_code == 400
    r = client.post("/v1/diagnose?filename=../../etc/x.parquet", content=b"x")
    assert r.status_code == 422  # the name is reduced to x.parquet: not a path on the server


def test_an_oversized_upload_is_413_announced_or_streamed(api):
    client, svc = api
    big = b"\0" * 300_000  # over the 200 000-byte limit of this app
    r = client.post("/v1/diagnose?filename=big.blf", content=big)
    assert r.status_code == 413 and "larger than 200000 bytes" in r.json()["error"]

    def chunks():  # no Content-Length: counted while streaming
        for _ in range(30):
            yield b"\0" * 10_000

    r = client.post("/v1/diagnose?filename=big.blf", content=chunks())
    assert r.status_code == 413
    assert svc.metrics.uploads()["too_large"] == 2
    assert client.get("/healthz").status_code == 200  # and the service goes on


def test_metrics_exposition(api):
    client, svc = api
    feed(svc, [0.3])
    text = client.get("/metrics").text
    for name in (
        "pumpfdi_frames_total",
        'pumpfdi_decode_errors_total{kind="malformed"}',
        "pumpfdi_last_frame_age_seconds",
        "pumpfdi_diagnosis_latency_seconds_bucket",
        'pumpfdi_health_index{index="severity:plate"}',
        "pumpfdi_source_up",
        'pumpfdi_diagnoses_total{state="faulty"} 1.0',
        "pumpfdi_prognosis_remaining",
    ):
        assert name in text, name
    from prometheus_client.parser import text_string_to_metric_families

    fams = {f.name: f for f in text_string_to_metric_families(text)}
    lat = fams["pumpfdi_diagnosis_latency_seconds"]
    count = [s.value for s in lat.samples if s.name.endswith("_count")]
    assert count == [1.0]


def test_openapi_and_page(api):
    client, _ = api
    spec = client.get("/openapi.json").json()
    assert {"/healthz", "/readyz", "/v1/state", "/v1/diagnoses", "/v1/diagnose", "/metrics"} <= set(
        spec["paths"]
    )
    page = client.get("/")
    assert page.status_code == 200 and "pumpfdi health monitor" in page.text


def test_bearer_token_protects_the_api(tmp_path: Path):
    client, _svc = make(tmp_path, token=TOKEN, host="0.0.0.0")
    with client:
        assert client.get("/healthz").status_code == 200  # probes stay open
        assert client.get("/readyz").status_code in (200, 503)
        r = client.get("/v1/state")
        assert r.status_code == 401 and r.headers["www-authenticate"] == "Bearer"
        assert client.get("/metrics").status_code == 401
        bad = {"Authorization": "Bearer wrong-token-wrong-token"}
        assert client.get("/v1/state", headers=bad).status_code == 401
        good = {"Authorization": f"Bearer {TOKEN}"}
        assert client.get("/v1/state", headers=good).status_code == 200
        assert client.post("/v1/diagnose?filename=x.txt", content=b"x").status_code == 401


def test_readyz_says_what_is_not_ready(tmp_path: Path):
    client, _svc = make(tmp_path)
    r = client.get("/readyz")  # not started: no lifespan yet
    assert r.status_code == 503
    checks = r.json()["checks"]
    assert checks["monitor"]["ok"] is False and checks["library"]["ok"] is False


def test_a_full_disk_on_the_database_is_reported_and_the_service_goes_on(small_fs):
    from .conftest import fill

    cfg = ServiceConfig(library="fake", db=str(small_fs.path / "full.db"), name="full")
    svc = DiagnosisService(cfg, engine=FakeEngine())
    with TestClient(create_app(cfg, service=svc)) as client:
        assert svc.wait_ready(30)
        feed(svc, [0.2])
        free = fill(small_fs)
        feed(svc, [0.3], t0=200.0)  # diagnosed, not storable
        s = client.get("/v1/state").json()
        assert s["current"]["severity"] == pytest.approx(0.3)  # the diagnosis is served
        assert s["counters"]["store_errors"] >= 1 and s["counters"]["unsaved"] >= 1
        assert "full" in s["counters"]["store_error"]
        r = client.get("/readyz")
        assert r.status_code == 503 and r.json()["checks"]["store"]["ok"] is False
        assert "pumpfdi_store_errors_total 1.0" in client.get("/metrics").text
        free()
        from .conftest import wait_for

        wait_for(lambda: client.get("/v1/state").json()["counters"]["unsaved"] == 0, 15)
        assert client.get("/v1/diagnoses").json()["total"] == 2  # nothing was lost
        assert client.get("/readyz").status_code == 200


def test_no_database_means_an_empty_history_said_so(tmp_path: Path):
    cfg = ServiceConfig(library="fake", name="nodb")
    svc = DiagnosisService(cfg, engine=FakeEngine())
    with TestClient(create_app(cfg, service=svc)) as client:
        assert svc.wait_ready(30)
        out = client.get("/v1/diagnoses").json()
        assert out["items"] == [] and "no database" in out["note"]
        assert np.isfinite(client.get("/healthz").json()["uptime_s"])
