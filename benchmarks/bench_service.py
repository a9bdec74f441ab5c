"""Benchmark: the health-monitoring service (frames/s, latency, memory, HTTP requests/s).

Phases (each prints one JSON line; ``benchmarks/RESULTS.md`` "Service" records them):

- ``frames``: sustained CAN frame rate without drops. A simulated pre-flight check of
  eha-mbd7 (0.5 s at the library's 20 kHz, exported through the shipped EHA DBC: 4 frames per
  sample) is played again and again into a python-can virtual bus by a paced sender thread;
  the service's CanSource receives, decodes, windows and diagnoses them (shipped
  ``eha-mbd7-diagnosis`` library). At each offered rate: frames received / offered (drops),
  the rate sustained, the windows diagnosed. Baseline in the same process: the bare virtual
  bus (send + recv, nothing done with the frames) at full speed: the ratio is the share of the
  harness' own limit the service reaches;
- ``latency``: window end -> diagnosis stored (SQLite, WAL), over checks fed at real time
  (p50, p99, max), and the diagnosis alone (``pumpfdi.diagnose`` on the same Run) as baseline;
- ``memory``: RSS over an accelerated replay of ``--hours`` of bus time (a check every 10 s:
  the 0.5 s check at 20 kHz, then rest samples at 100 Hz), fed as fast as the diagnosis
  goes (backpressure), RSS every 30 checks: first, last, max;
- ``fleet``: one pump whose distribution plate wears linearly (0.04 severity per flight),
  one simulated pre-flight check per flight at varied fluid temperatures, diagnosed by the
  shipped library through the Monitor: the prognosis against the known crossing;
- ``http``: requests/s on ``/v1/state`` under 50 concurrent loopback connections (wrk from
  Debian when installed, else an asyncio httpx2 client), against ``/healthz`` of the same
  server as baseline; plus the time to build the state document uncached.

Run (not part of the test suite)::

    .venv/bin/python benchmarks/bench_service.py [--phases frames,latency,memory,http,fleet]
        [--rates 5000,10000,20000] [--seconds 20] [--hours 1]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

LIBRARY = "eha-mbd7-diagnosis"  # --library overrides it (a folder or a shipped name)


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return float(line.split()[1]) / 1024.0
    return float("nan")


def load() -> float:
    return os.getloadavg()[0]


def check_run() -> Any:
    import pumpfdi

    return pumpfdi.simulate(pumpfdi.load_pump("eha-mbd7"), "preflight", seed=3)


def frames_of(run: Any, folder: Path) -> list[Any]:
    import can

    from pumpfdi.replay import write_log

    blf = folder / "check.blf"
    write_log(run, blf)
    with can.LogReader(str(blf)) as r:
        return list(r)


def bare_bus(frames: list[Any], n: int) -> float:
    """Frames/s of the virtual bus alone: a sender thread and a receiving loop."""
    import can

    rx = can.Bus(interface="virtual", channel="bench-bare", rx_queue_size=0)
    tx = can.Bus(interface="virtual", channel="bench-bare", preserve_timestamps=True)
    got = 0

    def send() -> None:
        for i in range(n):
            tx.send(frames[i % len(frames)])

    t0 = time.perf_counter()
    th = threading.Thread(target=send)
    th.start()
    while got < n:
        if rx.recv(1.0) is not None:
            got += 1
    th.join()
    dt = time.perf_counter() - t0
    rx.shutdown()
    tx.shutdown()
    return n / dt


def phase_frames(args: argparse.Namespace, folder: Path) -> None:
    import can

    from pumpfdi.service import Monitor
    from pumpfdi.service.sources import CanSource

    run = check_run()
    frames = frames_of(run, folder)
    period = run.duration_s + 0.1  # the next check 0.1 s after this one's end (rest between)
    base = bare_bus(frames, 100_000)
    print(
        json.dumps(
            {
                "phase": "frames",
                "baseline_bare_bus_frames_s": round(base),
                "frames_per_check": len(frames),
                "load": load(),
            }
        ),
        flush=True,
    )
    for rate in [int(r) for r in args.rates.split(",")]:
        mon = Monitor(
            LIBRARY,
            "eha-can-example",
            name=f"bench-{rate}",
            store=f"sqlite:///{folder / f'f{rate}.db'}",
        ).start()
        src = CanSource("virtual", f"bench-{rate}")
        src.start(mon)
        while src.status()["state"] != "up":
            time.sleep(0.01)
        tx = can.Bus(interface="virtual", channel=f"bench-{rate}", preserve_timestamps=True)
        n = int(rate * args.seconds)
        t0 = time.perf_counter()
        sent = 0
        k = 0
        while sent < n:
            f = frames[sent % len(frames)]
            if sent % len(frames) == 0:
                k = sent // len(frames)
            tx.send(
                can.Message(
                    timestamp=f.timestamp + k * period,
                    arbitration_id=f.arbitration_id,
                    data=f.data,
                    is_extended_id=f.is_extended_id,
                )
            )
            sent += 1
            if sent % 200 == 0:
                ahead = t0 + sent / rate - time.perf_counter()
                if ahead > 0:
                    time.sleep(ahead)
        offered_s = time.perf_counter() - t0
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            got = mon.stats()["decoder"]["counts"]["frames"] + mon.stats()["queued_frames"] * 0
            if got >= n:
                break
            time.sleep(0.05)
        mon.flush()
        mon.wait_idle(120)
        st = mon.stats()
        got = st["decoder"]["counts"]["frames"]
        src.stop()
        mon.stop()
        tx.shutdown()
        print(
            json.dumps(
                {
                    "phase": "frames",
                    "offered_frames_s": rate,
                    "seconds": args.seconds,
                    "achieved_offer_frames_s": round(n / offered_s),
                    "sent": n,
                    "received": got,
                    "dropped": n - got,
                    "sustained_frames_s": round(got / offered_s),
                    "ratio_to_bare_bus": round(got / offered_s / base, 3),
                    "windows_diagnosed": st["windows_diagnosed"],
                    "windows_dropped": st["windows_dropped"],
                    "latency_p99_s": st["latency_s"]["p99"],
                    "rss_mb": round(rss_mb(), 1),
                    "load": load(),
                }
            ),
            flush=True,
        )


def phase_latency(args: argparse.Namespace, folder: Path) -> None:
    import numpy as np

    from pumpfdi.diagnosis import diagnose
    from pumpfdi.service import Monitor

    run = check_run()
    mon = Monitor(LIBRARY, name="bench-lat", store=f"sqlite:///{folder / 'lat.db'}").start()
    t_alone = []
    for _ in range(5):
        t0 = time.perf_counter()
        diagnose(run, mon.engine.library, pump=mon.engine.pump, options=mon.engine.options)
        t_alone.append(time.perf_counter() - t0)
    period = run.duration_s + 0.1
    wall0 = time.perf_counter()
    for k in range(args.checks):
        mon.feed_run(run, offset_s=k * period)
        ahead = wall0 + (k + 1) * period - time.perf_counter()  # real time: one check per period
        if ahead > 0:
            time.sleep(ahead)
    mon.flush()
    mon.wait_idle(120)
    lat = np.array(list(mon._latencies))
    mon.stop()
    print(
        json.dumps(
            {
                "phase": "latency",
                "checks": args.checks,
                "diagnosed": int(lat.size),
                "p50_s": round(float(np.percentile(lat, 50)), 3),
                "p99_s": round(float(np.percentile(lat, 99)), 3),
                "max_s": round(float(lat.max()), 3),
                "baseline_diagnose_median_s": round(float(np.median(t_alone)), 3),
                "ratio_p50_to_diagnose": round(
                    float(np.percentile(lat, 50) / np.median(t_alone)), 3
                ),
                "load": load(),
            }
        ),
        flush=True,
    )


def phase_memory(args: argparse.Namespace, folder: Path) -> None:
    import numpy as np

    from pumpfdi.service import Monitor

    run = check_run()
    mon = Monitor(
        LIBRARY, name="bench-mem", store=f"sqlite:///{folder / 'mem.db'}", backpressure=True
    ).start()
    cycle_s = 10.0
    checks = int(args.hours * 3600 / cycle_s)
    rest_t = np.arange(0.0, cycle_s - run.duration_s - 0.01, 0.01) + run.duration_s + 0.01
    last = {c: run[c][-1] for c in run.channels}
    rest_cols = {c: np.full(rest_t.size, v) for c, v in last.items()}
    samples = []
    t0 = time.perf_counter()
    for k in range(checks):
        mon.feed_run(run, offset_s=k * cycle_s)
        mon.feed_arrays(rest_t + k * cycle_s, rest_cols)
        if k % 30 == 0 or k == checks - 1:
            samples.append((k, round(rss_mb(), 1), mon.stats()["held_samples"]))
    mon.flush()
    mon.wait_idle(120)
    st = mon.stats()
    mon.stop()
    rss = [s[1] for s in samples]
    print(
        json.dumps(
            {
                "phase": "memory",
                "bus_hours": args.hours,
                "checks": checks,
                "diagnosed": st["windows_diagnosed"],
                "wall_s": round(time.perf_counter() - t0, 1),
                "rss_first_mb": rss[0],
                "rss_last_mb": rss[-1],
                "rss_max_mb": max(rss),
                "rss_after_first_30_checks_mb": rss[1] if len(rss) > 1 else rss[0],
                "held_samples_max": max(s[2] for s in samples),
                "samples": samples,
                "load": load(),
            }
        ),
        flush=True,
    )


async def _hammer(url: str, conns: int, seconds: float) -> float:
    import httpx2 as httpx

    done = 0
    end = time.perf_counter() + seconds
    async with httpx.AsyncClient(limits=httpx.Limits(max_connections=conns)) as client:

        async def worker() -> None:
            nonlocal done
            while time.perf_counter() < end:
                r = await client.get(url)
                r.raise_for_status()
                done += 1

        t0 = time.perf_counter()
        await asyncio.gather(*(worker() for _ in range(conns)))
        return done / (time.perf_counter() - t0)


def _wrk(url: str, conns: int, seconds: float) -> dict[str, Any]:
    out = subprocess.run(
        ["wrk", "-t2", f"-c{conns}", f"-d{int(seconds)}s", "--latency", url],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    res: dict[str, Any] = {}
    for line in out.splitlines():
        s = line.split()
        if line.startswith("Requests/sec:"):
            res["req_s"] = float(s[1])
        if s[:1] == ["99%"]:
            res["p99"] = s[1]
        if "Non-2xx" in line or "Socket errors" in line:
            res["errors"] = line.strip()
    return res


def phase_http(args: argparse.Namespace, folder: Path) -> None:
    import uvicorn

    from pumpfdi.service.app import DiagnosisService, create_app
    from pumpfdi.service.config import ServiceConfig

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    run = check_run()
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cfg = ServiceConfig(library=LIBRARY, db=str(folder / "http.db"), port=port, name="bench-http")
    svc = DiagnosisService(cfg)
    server = uvicorn.Server(
        uvicorn.Config(
            create_app(cfg, service=svc),
            host="127.0.0.1",
            port=port,
            log_level="warning",
            access_log=False,
        )
    )
    th = threading.Thread(target=server.run, daemon=True)
    th.start()
    while not server.started:
        time.sleep(0.05)
    svc.wait_ready(600)
    svc.monitor.backpressure = True
    for k in range(8):  # a history: trends with points
        svc.monitor.feed_run(run, offset_s=k * 0.6)
    svc.monitor.flush()
    svc.monitor.wait_idle(120)
    t0 = time.perf_counter()
    n = 50
    for _ in range(n):
        svc._state_cache = None
        svc.state()
    build_ms = (time.perf_counter() - t0) / n * 1e3
    base = f"http://127.0.0.1:{port}"
    tool = "wrk" if shutil.which("wrk") else "httpx2"
    res: dict[str, Any] = {
        "phase": "http",
        "tool": tool,
        "connections": 50,
        "seconds": args.http_seconds,
        "state_build_ms": round(build_ms, 2),
    }
    for path in ("/healthz", "/v1/state"):
        if tool == "wrk":
            r = _wrk(base + path, 50, args.http_seconds)
        else:
            r = {"req_s": asyncio.run(_hammer(base + path, 50, args.http_seconds))}
        res[path] = r
    res["ratio_state_to_healthz"] = round(res["/v1/state"]["req_s"] / res["/healthz"]["req_s"], 3)
    res["load"] = load()
    server.should_exit = True
    th.join(30)
    svc.stop()
    print(json.dumps(res), flush=True)


def phase_fleet(args: argparse.Namespace, folder: Path) -> None:
    """A pump whose distribution plate wears linearly, one pre-flight check per flight,
    diagnosed by the shipped library through the Monitor: the prognosis against the truth."""
    import numpy as np

    import pumpfdi
    from pumpfdi.faults import FaultInstance, apply_faults, fault_records
    from pumpfdi.service import Monitor

    specs = pumpfdi.load_faults()
    pump = pumpfdi.load_pump("eha-mbd7")
    s0, rate = 0.2, 0.04  # severity at flight 0 and per flight: 1 is reached at flight 20
    from pumpfdi.diagnosis import DiagnosisOptions

    opts = DiagnosisOptions(false_alarm_rate=args.false_alarm_rate, novelty_rate=args.novelty_rate)
    mon = Monitor(
        LIBRARY,
        name="bench-fleet",
        store=f"sqlite:///{folder / 'fleet.db'}",
        backpressure=True,
        options=opts,
    ).start()
    rows = []
    for k in range(1, args.flights + 1):
        sev = s0 + rate * k
        inst = [FaultInstance(specs["distribution_plate_wear"], sev)]
        temp = 273.15 + 40.0 + 10.0 * np.sin(k)  # the fleet flies at varied fluid temperatures
        run = pumpfdi.simulate(
            apply_faults(pump, inst),
            "preflight",
            temp_k=temp,
            seed=500 + k,
            faults=fault_records(inst),
        )
        mon.feed_run(run, offset_s=k * 10.0)
        mon.flush()
        mon.wait_idle(120)
        last = mon.last
        rows.append(
            [
                k,
                round(sev, 3),
                last.state,
                last.top_fault,
                round(last.health.get("severity:distribution_plate_wear", float("nan")), 3),
            ]
        )
    prog = mon.trends().get("severity:distribution_plate_wear", {}).get("prognosis", {})
    mon.stop()
    true_left = (1.0 - s0) / rate - args.flights
    print(
        json.dumps(
            {
                "phase": "fleet",
                "flights": args.flights,
                "true_remaining": true_left,
                "prognosis": prog.get("flights"),
                "rows": rows,
                "load": load(),
            }
        ),
        flush=True,
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--phases", default="frames,latency,memory,http")
    p.add_argument("--rates", default="5000,10000,20000")
    p.add_argument("--seconds", type=float, default=20.0)
    p.add_argument("--checks", type=int, default=40)
    p.add_argument("--hours", type=float, default=1.0)
    p.add_argument("--http-seconds", type=float, default=10.0)
    p.add_argument("--flights", type=int, default=10)
    p.add_argument("--library", default=LIBRARY, help="diagnosis library (folder or name)")
    p.add_argument("--false-alarm-rate", type=float, default=0.01)
    p.add_argument("--novelty-rate", type=float, default=0.02)
    args = p.parse_args()
    globals()["LIBRARY"] = args.library
    with tempfile.TemporaryDirectory(prefix="pumpfdi-bench-service-") as tmp:
        for ph in args.phases.split(","):
            {
                "frames": phase_frames,
                "latency": phase_latency,
                "memory": phase_memory,
                "http": phase_http,
                "fleet": phase_fleet,
            }[ph](args, Path(tmp))


if __name__ == "__main__":
    main()
