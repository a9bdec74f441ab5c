"""Warm start-up of the CLI and of ``import pumpfdi``, before/after, in one run (issue 10 item 6).

Measured in fresh child processes, alternating the two source trees in every repeat (the
machine is shared: compare the ratios printed by one run), medians of wall time and of the
child's user + system CPU time (``os.wait4``):

* ``python -c pass``: the interpreter alone (the floor);
* ``import pumpfdi`` and ``pumpfdi --help``;
* ``pumpfdi simulate --duration-s 0.1 --quiet`` (the issue's command), the same with
  ``--duration-s 0.001`` (all of the start-up, almost no simulation), and with ``--out
  run.parquet`` and the summary line (the usual command: it writes the Run);
* the phases of that start-up in one process (``PHASES``), for the after tree;
* ``simulation only``: the CPU time of a second 0.1 s ``simulate_faulted`` call in one process
  (the simulation without any start-up), so start-up = CLI - simulation.

``before`` is another source tree, by default ``git archive main src faults pyproject.toml``
unpacked in a temporary folder and put first on ``PYTHONPATH``; ``after`` is this tree. Both
run with this interpreter, as ``python -m pumpfdi``. Warm means: byte code written (one
unmeasured run of every command with byte-code writing on) and numba's compile cache on disk;
the before tree gets a copy of this tree's numba cache files when its compiled sources are
identical (otherwise its first, unmeasured call compiles them, minutes on a loaded machine).

Usage::

    nice -n 10 .venv/bin/python benchmarks/bench_startup.py --repeats 7 [--before-ref main]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROTO = Path("pumpfdi") / "prototype"
OUT_PARQUET = Path(tempfile.gettempdir()) / f"bench_startup_{os.getpid()}.parquet"

SIM_ONLY = r"""
import sys, time
from pumpfdi.faults.simulate import simulate_faulted
from pumpfdi.params import load_pump
pump = load_pump("eha-mbd7")
simulate_faulted(pump, "constant", [], duration_s=0.1, progress=False)  # start-up paid here
c0 = time.process_time()
simulate_faulted(pump, "constant", [], duration_s=0.1, progress=False)
print(time.process_time() - c0)
"""

#: Where the start-up of ``pumpfdi simulate`` goes: CPU time of each phase, in the order the
#: command meets them, in one fresh process (each phase's libraries are imported in the one
#: before it when they are shared, e.g. numpy before pandas).
PHASES = r"""
import gc, json, time
gc.set_threshold(10_000, 10, 10)  # as pumpfdi.cli.main does
out = {}
t = [time.process_time()]
def lap(name):
    now = time.process_time(); out[name] = now - t[0]; t[0] = now
import pumpfdi.cli, pumpfdi.commands.simulate; lap("pumpfdi.cli + the simulate verb")
import numpy; lap("numpy")
import pydantic, pydantic.types; lap("pydantic")
import numba; lap("numba import")
from pumpfdi.params import load_pump; lap("pumpfdi.params (builds the pydantic models)")
from pumpfdi.prototype._numba_start import load_cython_blas; lap("pumpfdi.prototype")
load_cython_blas(); lap("scipy.linalg.cython_blas alone (for numba's BLAS probe)")
pump = load_pump("eha-mbd7"); lap("load_pump (validation)")
from pumpfdi.faults.simulate import simulate_faulted; lap("pumpfdi.faults")
import numba.core.registry as reg
reg.cpu_target.target_context.refresh(); lap("numba target init")
run = simulate_faulted(pump, "constant", [], duration_s=0.1, progress=False)
lap("first 0.1 s simulate (loads 2 cached dispatchers)")
simulate_faulted(pump, "constant", [], duration_s=0.1, progress=False)
lap("second 0.1 s simulate (simulation only)")
import pyarrow.parquet; lap("not in the command: pyarrow.parquet (--out x.parquet)")
run.data, run.truth; lap("not in the command: the Run's pandas tables (pandas import)")
print(json.dumps(out))
"""

COMMANDS: dict[str, list[str]] = {
    "python -c pass": ["-c", "pass"],
    "import pumpfdi": ["-c", "import pumpfdi"],
    "pumpfdi --help": ["-m", "pumpfdi", "--help"],
    "pumpfdi simulate --duration-s 0.001 --quiet": [
        "-m", "pumpfdi", "simulate", "--duration-s", "0.001", "--quiet"
    ],
    "pumpfdi simulate --duration-s 0.1 --quiet": [
        "-m", "pumpfdi", "simulate", "--duration-s", "0.1", "--quiet"
    ],
    "pumpfdi simulate --duration-s 0.1 --out run.parquet (summary line)": [
        "-m", "pumpfdi", "simulate", "--duration-s", "0.1", "--out", str(OUT_PARQUET)
    ],
}  # fmt: skip


def _env(src: Path, write_bytecode: bool) -> dict[str, str]:
    env = {**os.environ, "PYTHONPATH": str(src)}
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    if not write_bytecode:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


def _run(args: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(wall s, user + system CPU s) of one child process."""
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, *args], env=env, cwd=tempfile.gettempdir(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)  # fmt: skip
    assert proc.stderr is not None
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{args}: exit {proc.returncode}: {err.decode()[-2000:]}")
    return wall, usage.ru_utime + usage.ru_stime


def _sim_only(env: dict[str, str]) -> float:
    out = subprocess.run([sys.executable, "-c", SIM_ONLY], env=env, capture_output=True,
                         text=True, check=True, cwd=tempfile.gettempdir())  # fmt: skip
    return float(out.stdout.strip().splitlines()[-1])


def _phases(env: dict[str, str]) -> dict[str, float]:
    out = subprocess.run([sys.executable, "-c", PHASES], env=env, capture_output=True,
                         text=True, check=True, cwd=tempfile.gettempdir())  # fmt: skip
    phases: dict[str, float] = json.loads(out.stdout.strip().splitlines()[-1])
    return phases


def _same_compiled_sources(a: Path, b: Path) -> bool:
    """The sources the numba cache is keyed on (``pumpfdi.prototype._cache``) are identical."""
    from pumpfdi.prototype._cache import COMPILED

    def sources(src: Path) -> list[Path]:
        phys = sorted((src / "pumpfdi" / "physics").glob("*.py"))
        return [*phys, *(src / PROTO / name for name in COMPILED)]

    sa, sb = sources(a), sources(b)
    return [p.name for p in sa] == [p.name for p in sb] and all(
        x.is_file() and y.is_file() and x.read_bytes() == y.read_bytes()
        for x, y in zip(sa, sb, strict=True)
    )


def _before_tree(ref: str, into: Path) -> Path:
    git = ["git", "-C", str(ROOT), "archive", ref, "src", "faults", "pyproject.toml"]
    archive = subprocess.run(git, capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    src = into / "src"
    here = ROOT / "src"
    if _same_compiled_sources(here, src):
        (src / PROTO / "__pycache__").mkdir(exist_ok=True)
        for f in (here / PROTO / "__pycache__").glob("*.nb[ic]"):
            shutil.copy2(f, src / PROTO / "__pycache__" / f.name)
    else:
        print(f"note: compiled sources differ from {ref}: its first call compiles", flush=True)
    return src


def main(argv: list[str] | None = None) -> int:
    """Measure and print a table (medians) with the after/before ratios."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--before-ref", default="main", help="git ref of the 'before' tree")
    ap.add_argument("--before", type=Path, help="a 'before' src/ folder instead of --before-ref")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="bench_startup_") as tmp:
        before = args.before or _before_tree(args.before_ref, Path(tmp))
        trees = {"before": before, "after": ROOT / "src"}
        for src in trees.values():  # the tree on PYTHONPATH wins over the editable install
            probe = [sys.executable, "-c", "import pumpfdi; print(pumpfdi.__file__)"]
            where = subprocess.run(probe, env=_env(src, False), capture_output=True, text=True,
                                   check=True, cwd=tempfile.gettempdir()).stdout  # fmt: skip
            if not Path(where.strip()).resolve().is_relative_to(src.resolve()):
                raise SystemExit(f"{src}: python imports pumpfdi from {where.strip()}")
        for src in trees.values():  # warm: byte code and numba cache on disk
            for cmd in COMMANDS.values():
                _run(cmd, _env(src, write_bytecode=True))
        res: dict[tuple[str, str], list[tuple[float, float]]] = {}
        sim: dict[str, list[float]] = {k: [] for k in trees}
        for _ in range(args.repeats):
            for name, cmd in COMMANDS.items():
                for label, src in trees.items():
                    res.setdefault((name, label), []).append(_run(cmd, _env(src, False)))
            for label, src in trees.items():
                sim[label].append(_sim_only(_env(src, False)))
        phases = [_phases(_env(trees["after"], False)) for _ in range(args.repeats)]
    OUT_PARQUET.unlink(missing_ok=True)
    print(f"medians of {args.repeats} repeats; load average {os.getloadavg()[0]:.1f} at the end")
    print("| command | before wall s | before CPU s | after wall s | after CPU s | CPU ratio |")
    print("|---|---|---|---|---|---|")
    for name in COMMANDS:
        b = res[(name, "before")]
        a = res[(name, "after")]
        bw, bc = statistics.median(x[0] for x in b), statistics.median(x[1] for x in b)
        aw, ac = statistics.median(x[0] for x in a), statistics.median(x[1] for x in a)
        print(f"| `{name}` | {bw:.2f} | {bc:.2f} | {aw:.2f} | {ac:.2f} | {ac / bc:.2f} |")
    sb, sa = statistics.median(sim["before"]), statistics.median(sim["after"])
    print(f"| simulation only (2nd 0.1 s call, in-process CPU) | | {sb:.2f} | | {sa:.2f} | "
          f"{sa / sb:.2f} |")  # fmt: skip
    print()
    print("| phase of the after tree (in-process CPU, median) | s |")
    print("|---|---|")
    for key in phases[0]:
        print(f"| {key} | {statistics.median(p[key] for p in phases):.3f} |")
    print()
    cli = "pumpfdi simulate --duration-s 0.1 --quiet"
    for label, s in (("before", sb), ("after", sa)):
        total = statistics.median(x[1] for x in res[(cli, label)])
        print(f"{label}: CLI {total:.2f} s CPU = start-up {total - s:.2f} s + simulation {s:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
