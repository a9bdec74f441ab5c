"""Corrupted copies of real logs, and a worker that replays them through the CLI (issue 14).

Used by ``tests/replay/test_fuzz.py`` (a few hundred copies, about a minute) and by
``benchmarks/bench_replay_fuzz.py`` (10 000 copies). Everything is seeded: the same seed makes
the same files.

Mutations: truncation, byte flips, zeroed blocks, garbage files, time jumps (a time stamp moved
20 000 s in text logs; 8 bytes overwritten in binary ones), and wrong extensions (the same bytes
under another format's suffix). Each copy goes through ``pumpfdi replay --inspect`` and
``pumpfdi replay --out`` in one worker process with a memory limit (``RLIMIT_AS``) and a per-call
alarm; the worker records, per call, the exit code, whether anything but one error line reached
stderr, whether a traceback escaped, whether it hung, and whether an output or temporary file
was left behind after a failure.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared" / "data" / "replay"

#: CPU seconds one CLI call may use before it counts as a hang (CPU time, not wall time: on
#: a machine shared by other jobs a starved call is slow, not hung). [s]
CALL_S = 30
#: Wall seconds before a call that does not use the CPU (blocked) counts as a hang. [s]
WALL_S = 600
#: Address-space limit of the worker (numpy, pandas, pyarrow and numba need ~2 GB of mappings
#: before any data; the issue's failure mode took 15.5 GB). [bytes]
LIMIT_BYTES = 4 << 30

_TABLE_MAP = """[meta]
id = "fuzz-table"
schema_version = 1
[[channel]]
channel = "p_a_pa"
source = "table"
signal = "p_a_pa"
unit = "Pa"
required = false
[[channel]]
channel = "shaft_speed_rad_s"
source = "table"
signal = "shaft_speed_rad_s"
unit = "rad/s"
required = false
"""


def base_logs(folder: Path, shared: bool = True) -> list[tuple[Path, str]]:
    """Clean logs to corrupt: shipped-format logs written from a synthetic Run, and (when the
    shared folder is there) a few small real ones; each with the map that replays it."""
    from pumpfdi.replay import write_log

    from .conftest import eha_run

    folder.mkdir(parents=True, exist_ok=True)
    run = eha_run(n=150)
    out: list[tuple[Path, str]] = []
    for name in ("eha.blf", "eha.asc", "eha.mcap"):
        write_log(run if name != "eha.mcap" else _mcap_run(run), folder / name)
        out.append(
            (folder / name, "pumpfdi-mcap-run" if name.endswith("mcap") else "eha-can-example")
        )
    import can

    with can.Logger(str(folder / "eha.log")) as w:
        for msg in can.LogReader(str(folder / "eha.asc")):
            w.on_message_received(msg)
    out.append((folder / "eha.log", "eha-can-example"))
    (folder / "table.toml").write_text(_TABLE_MAP)
    run.data[["time_s", "p_a_pa", "shaft_speed_rad_s"]].to_csv(folder / "t.csv", index=False)
    run.data[["time_s", "p_a_pa", "shaft_speed_rad_s"]].to_parquet(folder / "t.parquet")
    out += [(folder / "t.csv", str(folder / "table.toml")),
            (folder / "t.parquet", str(folder / "table.toml"))]  # fmt: skip
    if shared and SHARED.is_dir():
        for rel in (
            "can/python-can_test_data/logfile.asc",
            "can/python-can_test_data/test_CanMessage.blf",
            "mcap/foxglove_conformance/TenMessages/TenMessages-ch-chx-mx-st-sum.mcap",
            "mcap/json_owa/",
        ):
            p = SHARED / rel
            if p.is_dir():
                files = sorted(p.glob("*.mcap"))
                p = files[0] if files else p
            if p.is_file() and p.stat().st_size < 2_000_000:
                out.append((p, "eha-can-example" if p.suffix != ".mcap" else "pumpfdi-mcap-run"))
    return out


def _mcap_run(run: Any) -> Any:
    from pumpfdi.run import Run

    keep = [c for c in run.data.columns if not c.startswith("accel")]
    return Run(run.data[keep], {})


_STAMP = re.compile(rb"(\d+\.\d+)")


def mutate(data: bytes, kind: str, rng: np.random.Generator) -> bytes:
    """One corrupted copy of ``data``."""
    n = len(data)
    if kind == "truncate":
        return data[: int(rng.integers(1, max(n, 2)))]
    if kind == "flip":
        b = bytearray(data)
        for _ in range(int(rng.integers(1, 20))):
            k = int(rng.integers(0, n))
            b[k] ^= 1 << int(rng.integers(0, 8))
        return bytes(b)
    if kind == "zero":
        b = bytearray(data)
        k = int(rng.integers(0, n))
        end = min(n, k + int(rng.integers(16, 4096)))
        b[k:end] = bytes(end - k)
        return bytes(b)
    if kind == "garbage":
        return rng.integers(0, 256, size=int(rng.integers(1, 60_000)), dtype=np.uint8).tobytes()
    if kind == "jump":
        stamps = list(_STAMP.finditer(data[:200_000]))
        if stamps and data[:1] != b"\x89" and b"LOGG" not in data[:4]:
            m = stamps[int(rng.integers(0, len(stamps)))]
            moved = f"{float(m.group(1)) + 20_000.0:.6f}".encode()
            return data[: m.start()] + moved + data[m.end() :]
        b = bytearray(data)
        k = int(rng.integers(0, max(n - 8, 1)))
        b[k : k + 8] = int(rng.integers(0, 2**62)).to_bytes(8, "little")
        return bytes(b[:n])
    raise ValueError(kind)


KINDS = ("truncate", "flip", "zero", "garbage", "jump", "rename")
_RENAME = {".blf": ".asc", ".asc": ".blf", ".log": ".mcap", ".mcap": ".log", ".csv": ".mf4",
           ".parquet": ".csv", ".mf4": ".blf", ".trc": ".parquet"}  # fmt: skip


def make_cases(folder: Path, count: int, seed: int, shared: bool = True) -> list[dict[str, str]]:
    """``count`` corrupted copies in ``folder``: ``[{"log", "map", "dbc", "kind"}]``."""
    from pumpfdi.replay.maps import shipped_dbc

    rng = np.random.default_rng(seed)
    bases = base_logs(folder / "base", shared)
    blobs = [(p, m, p.read_bytes()) for p, m in bases]
    cases = []
    for k in range(count):
        p, cmap, data = blobs[k % len(blobs)]
        kind = KINDS[int(rng.integers(0, len(KINDS)))]
        sfx = p.suffix
        if kind == "rename":
            body, sfx = data, _RENAME.get(p.suffix, ".blf")
        else:
            body = mutate(data, kind, rng)
        out = folder / f"case{k:05d}{sfx}"
        out.write_bytes(body)
        cases.append({"log": str(out), "map": cmap, "dbc": str(shipped_dbc()), "kind": kind})
    return cases


class _Alarm(Exception):
    pass


def _on_alarm(signum: int, frame: Any) -> None:
    raise _Alarm


def _call(argv: list[str]) -> dict[str, Any]:
    from pumpfdi.cli import main

    out, err = io.StringIO(), io.StringIO()
    rec: dict[str, Any] = {"argv": argv}
    signal.setitimer(signal.ITIMER_PROF, CALL_S)
    signal.alarm(WALL_S)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rec["code"] = main(argv)
    except _Alarm:
        rec["hang"] = True
    except MemoryError:
        rec["memory"] = True
    except BaseException as exc:  # a traceback the CLI let through
        rec["traceback"] = f"{type(exc).__name__}: {exc}"[:300]
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.alarm(0)
    text = err.getvalue()
    lines = [x for x in text.splitlines() if x.strip()]
    rec["stderr_lines"] = len(lines)
    rec["stderr"] = text[-300:]
    rec["noise"] = (
        "Traceback" in text or (len(lines) > 1) or (rec.get("code") == 0 and len(lines) > 0)
    )
    return rec


def worker(cases_file: str, results_file: str) -> None:
    """Run every case of ``cases_file`` (JSON) and write the results (JSON lines)."""
    import warnings

    warnings.simplefilter("ignore")  # a library warning is not a crash; stderr is checked
    signal.signal(signal.SIGALRM, _on_alarm)
    signal.signal(signal.SIGPROF, _on_alarm)
    cases = json.loads(Path(cases_file).read_text())
    with Path(results_file).open("w") as fh:
        for c in cases:
            log = Path(c["log"])
            out = log.with_name(log.stem + "_out.parquet")
            a = _call(["replay", "--inspect", str(log), "--dbc", c["dbc"], "--no-progress"])
            b = _call(["replay", str(log), "--map", c["map"], "--out", str(out),
                       "--no-progress"])  # fmt: skip
            leftovers = [x.name for x in log.parent.glob(f".{out.name}.*")]
            if b.get("code") != 0 and out.exists():
                leftovers.append(out.name)
            b["leftovers"] = leftovers
            out.unlink(missing_ok=True)
            for rec in (a, b):
                rec["case"] = c
                rec["kind"] = c["kind"]
                fh.write(json.dumps(rec) + "\n")
            fh.flush()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    Path(results_file + ".peak").write_text(f"{peak:.1f}")


def _limit() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT_BYTES, LIMIT_BYTES))


def run_worker(
    cases: list[dict[str, str]], folder: Path, timeout_s: float
) -> tuple[list[dict[str, Any]], float]:
    """The worker in a memory-limited subprocess; (results, peak RSS in MB)."""
    cases_file = folder / "cases.json"
    results_file = folder / "results.jsonl"
    cases_file.write_text(json.dumps(cases))
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]);"
        "from tests.replay.fuzzlib import worker; worker(sys.argv[2], sys.argv[3])"
    )
    env = dict(os.environ, PYTHONWARNINGS="ignore", COLUMNS="100")
    proc = subprocess.run(
        [sys.executable, "-c", code, str(ROOT), str(cases_file), str(results_file)],
        cwd=ROOT, env=env, preexec_fn=_limit, capture_output=True, text=True,
        timeout=timeout_s, check=False,
    )  # fmt: skip
    if proc.returncode != 0:
        raise RuntimeError(f"fuzz worker died ({proc.returncode}): {proc.stderr[-2000:]}")
    results = [json.loads(x) for x in results_file.read_text().splitlines()]
    peak = float(Path(str(results_file) + ".peak").read_text())
    return results, peak


def summary(results: list[dict[str, Any]]) -> dict[str, int]:
    """Counts: calls, succeeded, failed in one line, and every kind of bad outcome."""
    return {
        "calls": len(results),
        "ok": sum(r.get("code") == 0 for r in results),
        "one_line_error": sum(r.get("code") == 1 and r["stderr_lines"] == 1 for r in results),
        "traceback": sum("traceback" in r for r in results),
        "hang": sum(bool(r.get("hang")) for r in results),
        "memory": sum(bool(r.get("memory")) for r in results),
        "noise": sum(bool(r.get("noise")) for r in results),
        "leftovers": sum(bool(r.get("leftovers")) for r in results),
    }


def cleanup(folder: Path) -> None:
    """Remove a case folder."""
    shutil.rmtree(folder, ignore_errors=True)
