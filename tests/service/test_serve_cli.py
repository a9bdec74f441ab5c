"""``pumpfdi serve``: options, one-line errors, a real server process with JSON logs that
stops cleanly on SIGTERM."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pumpfdi.cli import main

from .conftest import free_port


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["serve"], "--library: required"),
        (["serve", "--library", "x", "--source", "tcp:1"], "--source: 'tcp:1'"),
        (["serve", "--library", "x", "--port", "70000"], "--port: 70000"),
        (["serve", "--library", "x", "--replay-speed", "fast-ish"], "--replay-speed"),
        (["serve", "--library", "x", "--threshold", "anomaly"], "--threshold 'anomaly'"),
        (["serve", "--library", "x", "--source", "can:virtual:a"], "--map: the source"),
        (["serve", "--library", "no-such-library"], "--library: 'no-such-library'"),
        (["serve", "--library", "x", "--token-file", "/no/such/token"], "--token-file"),
    ],
)
def test_bad_options_are_one_line_errors(argv, message, capsys):
    assert main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


def test_a_port_in_use_is_one_line(tiny, capsys):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert (
            main(
                [
                    "serve",
                    "--library",
                    str(tiny.lib),
                    "--port",
                    str(port),
                    "--false-alarm-rate",
                    "0.05",
                    "--novelty-rate",
                    "0.1",
                ]
            )
            == 1
        )
    err = capsys.readouterr().err
    assert f"cannot listen on 127.0.0.1:{port}" in err


@pytest.mark.filterwarnings("ignore:Degrees of freedom <= 0 for slice:RuntimeWarning")
def test_check_loads_everything_and_exits(tiny, tmp_path: Path, capsys):
    assert (
        main(
            [
                "serve",
                "--check",
                "--library",
                str(tiny.lib),
                "--map",
                "eha-can-example",
                "--source",
                "can:virtual:chk",
                "--db",
                str(tmp_path / "c.db"),
                "--false-alarm-rate",
                "0.05",
                "--novelty-rate",
                "0.1",
                "--log-format",
                "text",
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "configuration ok (36 library cases" in out and "can:virtual:chk" in out


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:Degrees of freedom <= 0 for slice:RuntimeWarning")
def test_a_server_process_serves_logs_json_and_stops_on_sigterm(tiny, tmp_path: Path):
    import httpx2 as httpx

    from pumpfdi.diagnosis import fitted
    from pumpfdi.signatures.library import open_library

    fitted(open_library(tiny.lib), tiny.options)  # the process finds the fit in the cache
    port = free_port()
    token = tmp_path / "token"
    token.write_text("a-token-of-twenty-chars\n")
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pumpfdi",
            "serve",
            "--library",
            str(tiny.lib),
            "--db",
            str(tmp_path / "s.db"),
            "--port",
            str(port),
            "--token-file",
            str(token),
            "--false-alarm-rate",
            "0.05",
            "--novelty-rate",
            "0.1",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=dict(os.environ),
    )
    try:
        url = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            try:
                if httpx.get(f"{url}/readyz", timeout=2).status_code == 200:
                    break
            except httpx.TransportError:
                pass
            time.sleep(0.2)
        else:
            raise AssertionError("server never ready")
        assert httpx.get(f"{url}/v1/state", timeout=5).status_code == 401
        ok = httpx.get(
            f"{url}/v1/state",
            timeout=5,
            headers={"Authorization": "Bearer a-token-of-twenty-chars"},
        )
        assert ok.status_code == 200 and ok.json()["monitor"] == "pumpfdi"
    finally:
        proc.send_signal(signal.SIGTERM)
        _out, err = proc.communicate(timeout=60)
    # a graceful stop: uvicorn finishes the shutdown (the monitor drains and the store
    # closes in it), then re-raises the SIGTERM it caught; pumpfdi's CLI turns that into
    # status 143 (128 + 15: docs/reliability.md), which systemd counts as a clean stop
    assert proc.returncode in (0, -signal.SIGTERM, 128 + signal.SIGTERM), err[-2000:]
    lines = [json.loads(x) for x in err.splitlines() if x.startswith("{")]
    assert lines[-1]["message"].startswith("Finished server process")
    # the CLI's own last word on a signal (pumpfdi.cli: "pumpfdi: stopped by SIGTERM") is the
    # one line that is not a log record
    other = [x for x in err.splitlines() if x.strip() and not x.startswith("{")]
    assert other in ([], ["pumpfdi: stopped by SIGTERM"]), other
    assert any(x["message"] == "Application shutdown complete." for x in lines)
    assert lines and all({"time", "level", "logger", "message"} <= set(x) for x in lines)
    assert any(x["message"] == "listening" and x["port"] == port for x in lines)
    assert any(x["logger"] == "uvicorn.access" for x in lines)  # access log lines are JSON
