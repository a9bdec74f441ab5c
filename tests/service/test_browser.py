"""The web page in a real headless browser (Debian's chromium): rendered DOM and screenshot.

Skipped with the reason when no chromium is installed (``apt-get install chromium``; .ci/run
installs it where apt is available). The server is a real uvicorn on a free loopback port.
Headless flags: those the machine's documentation gives for a closed network (no background
networking, no component updates, no sync, a fresh profile).
"""

from __future__ import annotations

import shutil
import subprocess
import threading
import time
from pathlib import Path

import pytest

from pumpfdi.service.app import DiagnosisService, create_app
from pumpfdi.service.config import ServiceConfig

from .conftest import FakeEngine, check_samples, free_port, wait_for

pytestmark = pytest.mark.slow


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("no headless chromium (Debian: apt-get install chromium)")


@pytest.fixture
def server(tmp_path: Path):
    import uvicorn

    port = free_port()
    cfg = ServiceConfig(library="fake", db=str(tmp_path / "b.db"), name="pump-42", port=port)
    svc = DiagnosisService(cfg, engine=FakeEngine())
    server = uvicorn.Server(
        uvicorn.Config(
            create_app(cfg, service=svc),
            host="127.0.0.1",
            port=port,
            log_level="warning",
            lifespan="on",
        )
    )
    th = threading.Thread(target=server.run, daemon=True)
    th.start()
    wait_for(lambda: server.started, 30)
    assert svc.wait_ready(30)
    svc.monitor.backpressure = True
    for k, sev in enumerate([0.15, 0.2, 0.25, 0.3, 0.35, 0.4]):
        t, cols = check_samples(100.0 + 2 * k, sev)
        svc.monitor.feed_arrays(t, cols)
    svc.monitor.flush()
    assert svc.monitor.wait_idle(30)
    try:
        yield f"http://127.0.0.1:{port}/"
    finally:
        server.should_exit = True
        th.join(30)


def run_chromium(url: str, profile: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={profile}",
        "--virtual-time-budget=8000",
        "--window-size=900,800",
    ]
    return subprocess.run(
        [chromium(), *flags, *extra, url], capture_output=True, text=True, timeout=120, check=False
    )


def test_the_page_renders_state_trend_and_history(server: str, tmp_path: Path):
    chromium()
    dom = run_chromium(server, tmp_path / "p1", "--dump-dom")
    assert dom.returncode == 0, dom.stderr[-2000:]
    html = dom.stdout
    # rendered by the page's script from /v1/state and /v1/diagnoses (not in the HTML sent)
    assert 'class="state faulty"' in html
    assert "top: plate, severity 0.40" in html
    assert "threshold 1.00" in html  # the trend's maintenance threshold line
    assert "prognosis: severity:plate:" in html and "flights to the threshold" in html
    assert html.count('href="/v1/diagnoses/') == 6  # the last diagnoses, linked
    assert "pump-42" in html
    shot = tmp_path / "page.png"
    out = run_chromium(server, tmp_path / "p2", f"--screenshot={shot}")
    assert out.returncode == 0, out.stderr[-2000:]
    data = shot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000  # a drawn page, not blank
    time.sleep(0)
