"""Benchmark: CAN frames decoded and mapped per second, against a bare cantools decode loop.

Generates a ``.blf`` of about ``--frames`` frames (default 1 000 000) in a temporary directory
with :func:`pumpfdi.replay.can_write.write_can_log` (shipped EHA DBC + ``eha-can-example``
map: 7 frames per Run sample, 15 mapped signals), then times, each in a fresh subprocess so
that its peak RSS is its own:

- ``read``: python-can ``LogReader`` alone (the floor: parsing the BLF);
- ``bare``: ``for msg in LogReader(f): db.decode_message(msg.arbitration_id, msg.data)``;
- ``decode``: pumpfdi's :class:`~pumpfdi.replay.can_io.CanDecoder` (frames collected per id,
  decoded in batches with NumPy, :mod:`pumpfdi.replay.can_batch`);
- ``replay``: the whole :func:`pumpfdi.replay.replay` (decode, clean, resample, Run in memory);
- ``stream``: :func:`pumpfdi.replay.replay_to_parquet` (the same replay, streamed in windows
  into Parquet row groups: bounded memory).

The log is written in segments of 100 000 samples (one python-can writer, each segment a
``write_log`` of a synthetic Run shifted in time), so the generator's memory stays bounded too.

Run (not part of the test suite)::

    .venv/bin/python benchmarks/bench_replay_can.py [--frames 1000000] [--format blf|asc]
        [--phases read,bare,decode,replay,stream] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any


def _status_mb(key: str) -> float:
    """``VmHWM`` (peak) or ``VmRSS`` of this process from /proc (ru_maxrss survives exec)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return float(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _phase(name: str, path: str) -> dict[str, float]:
    import can
    import cantools

    from pumpfdi.replay import replay, replay_to_parquet
    from pumpfdi.replay.can_io import CanDecoder, load_database
    from pumpfdi.replay.maps import load_map, shipped_dbc

    base_mb = _status_mb("VmRSS")
    t0 = time.perf_counter()
    frames = 0
    if name == "read":
        for _ in can.LogReader(path):
            frames += 1
    elif name == "bare":
        db: Any = cantools.database.load_file(str(shipped_dbc()))
        for msg in can.LogReader(path):
            db.decode_message(msg.arbitration_id, msg.data)
            frames += 1
    elif name == "decode":
        dec = CanDecoder(load_database(shipped_dbc()), load_map("eha-can-example"))
        frames = dec.read(path).records
    elif name == "replay":
        _, report = replay(path, "eha-can-example")
        frames = report.files[0].records
    elif name == "stream":
        out = Path(path).with_suffix(".parquet")
        report = replay_to_parquet(path, "eha-can-example", out)
        frames = report.files[0].records
        out.unlink()
    dt = time.perf_counter() - t0
    return {
        "frames": frames,
        "seconds": dt,
        "frames_per_s": frames / dt,
        "peak_rss_mb": _status_mb("VmHWM"),
        "base_rss_mb": base_mb,
    }


class _SharedWriter:
    """One python-can writer that survives the ``stop()`` of each segment's ``write_log``."""

    def __init__(self, writer: Any) -> None:
        self.writer = writer

    def on_message_received(self, msg: Any) -> None:
        self.writer.on_message_received(msg)

    def stop(self) -> None:
        pass


def _generate(path: Path, frames: int, segment: int = 100_000) -> float:
    import can

    from pumpfdi.replay.can_write import write_can_log  # not write_log: no atomic rename here

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from tests.replay.conftest import eha_run

    n = frames // 7
    t0 = time.perf_counter()
    shared = _SharedWriter(can.Logger(str(path)))
    real_logger = can.Logger
    can.Logger = lambda *a, **k: shared  # type: ignore[assignment]  # bench only
    try:
        for start in range(0, n, segment):
            run = eha_run(n=min(segment, n - start), rate_hz=1000.0)
            run.meta["start_time_s"] = start / 1000.0  # write_log stamps start + time_s
            write_can_log(run, path)
    finally:
        can.Logger = real_logger
        shared.writer.stop()
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=3, help="interleaved rounds; best time kept")
    ap.add_argument("--format", choices=("blf", "asc"), default="blf", help="log format")
    ap.add_argument(
        "--phases", default="read,bare,decode,replay,stream", help="comma-separated phases"
    )
    ap.add_argument("--phase", help=argparse.SUPPRESS)
    ap.add_argument("--file", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.phase:
        print(json.dumps(_phase(args.phase, args.file)))
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        blf = Path(tmp) / f"eha_{args.frames}.{args.format}"
        gen_s = _generate(blf, args.frames)
        size_mb = blf.stat().st_size / 1e6
        print(f"generated {blf.name}: {size_mb:.1f} MB in {gen_s:.1f} s (pumpfdi write_log)")
        results: dict[str, dict[str, float]] = {}
        for _ in range(args.repeat):  # interleaved: load on a shared machine hits all alike
            for phase in args.phases.split(","):
                out = subprocess.run(
                    [sys.executable, __file__, "--phase", phase, "--file", str(blf)],
                    check=True,
                    capture_output=True,
                    text=True,
                ).stdout
                r = json.loads(out.strip().splitlines()[-1])
                if phase not in results or r["seconds"] < results[phase]["seconds"]:
                    results[phase] = r
        for phase, r in results.items():
            print(
                f"{phase:7s} {r['frames']:>9d} frames {r['seconds']:7.2f} s "
                f"{r['frames_per_s']:>10.0f} frames/s  peak RSS {r['peak_rss_mb']:.0f} MB "
                f"(after imports {r['base_rss_mb']:.0f} MB)"
            )
        # ratios of times within this one command (the machine is shared and noisy)
        for phase in ("bare", "decode", "replay", "stream"):
            if phase not in results:
                continue
            sec = results[phase]["seconds"]
            parts = []
            if "read" in results:
                parts.append(f"{sec / results['read']['seconds']:.2f}x the python-can floor")
            if "bare" in results and phase != "bare":
                parts.append(f"{sec / results['bare']['seconds']:.2f}x the bare cantools loop")
            print(f"{phase:7s} time: {', '.join(parts)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
