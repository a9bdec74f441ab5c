"""Real-time factor at the issue-10 operating point, before/after, against the plain SciPy path.

Case (issue 10 item 6): ``eha-mbd7`` defaults (12 um film, typical sensors, 20 kHz output with
the default 8x anti-aliasing), ports load 153 / 50 bar (103 bar), 10366 rpm, 40 degC, one core.
RTF = simulated s / CPU s of ``pumpfdi.simulate()``, warm compile cache, measured in child
processes of one run of this script (the machine is shared: compare the ratios printed in the
same run):

* ``after``: this source tree;
* ``before`` (optional ``--before SRC``): another source tree, e.g. ``git archive 6aa5810 src``
  unpacked somewhere (its own compile cache is built on the first, unmeasured call);
* ``scipy``: the plain NumPy/SciPy path of this tree, the same right-hand side and Jacobian as
  pure Python (``NUMBA_DISABLE_JIT=1``) under ``scipy.integrate.solve_ivp`` BDF, over a short
  window (benchmarks/bench_simulate.py);
* the warm start of ``pumpfdi simulate --duration-s 0.1`` (wall time of the whole CLI process).

Usage::

    nice -n 10 .venv/bin/python benchmarks/bench_rtf.py --seconds 0.5 [--before /tmp/before/src]
        [--rounds 3] [--no-scipy] [--set NAME=VALUE ...]

With ``--before`` and ``--rounds k`` the two trees are run alternately ``k`` times (after,
before, after, before, ...) and the per-round ratios, their median and the ratio of the best
CPU times are printed: on a shared machine one pair of child processes resolves the ratio to
about +-10 % only. ``--set NAME=VALUE`` (repeatable) sets a ``SolverSettings`` field of the
``after`` runs only (the ``before`` tree keeps its defaults), e.g. ``--set
chamber_difference_factor=30 --set step_controller=predictive``. The right-hand-side calls
per run are printed too: unlike the CPU time they do not depend on the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASE = r"""
import json, math, sys, time
import pumpfdi
seconds = float(sys.argv[1])
kw = dict(speed_rad_s=10366 * math.pi / 30, p_a_pa=153e5, p_b_pa=50e5)
if len(sys.argv) > 2 and sys.argv[2] != "{}":
    from pumpfdi.prototype.simulate import SolverSettings
    kw["solver"] = SolverSettings(**json.loads(sys.argv[2]))
pumpfdi.simulate("eha-mbd7", "constant", duration_s=0.002, **kw)  # warm (compile if needed)
c0 = time.process_time()
run = pumpfdi.simulate("eha-mbd7", "constant", duration_s=seconds, **kw)
cpu = time.process_time() - c0
st = run.meta["solver_stats"]
print(json.dumps({"rtf_cpu": seconds / cpu, "cpu_s": cpu, "steps": st["steps"],
                  "rejected": st["rejected"], "rhs_calls": st["rhs_calls"]}))
"""


def _child(code: str, args: list[str], src: Path, env: dict[str, str] | None = None) -> dict:
    e = {**os.environ, "PYTHONPATH": str(src), **(env or {})}
    out = subprocess.run([sys.executable, "-c", code, *args], env=e, capture_output=True,
                         text=True, check=True, timeout=3600)  # fmt: skip
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    """Run the measurements and print them with their ratios."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=0.5)
    ap.add_argument("--before", type=Path, help="source folder (src/) of the code before")
    ap.add_argument("--numpy-ms", type=float, default=1.0)
    ap.add_argument("--rounds", type=int, default=1, help="alternate after/before k times")
    ap.add_argument("--no-scipy", dest="scipy", action="store_false",
                    help="skip the SciPy path and the CLI start-up")  # fmt: skip
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="a SolverSettings field of the `after` runs")  # fmt: skip
    args = ap.parse_args(argv)
    settings: dict[str, float | str] = {}
    for item in args.set:
        key, _, value = item.partition("=")
        try:
            settings[key] = float(value)
        except ValueError:
            settings[key] = value
    if settings:
        print(f"after: SolverSettings({settings})", flush=True)
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_simulate import _NUMPY_PATH

    ratios: list[float] = []
    best = {"after": 0.0, "before": 0.0}
    for k in range(max(1, args.rounds)):
        after = _child(CASE, [str(args.seconds), json.dumps(settings)], ROOT / "src")
        best["after"] = max(best["after"], after["rtf_cpu"])
        print(f"[{k + 1}] after : RTF {after['rtf_cpu']:.3f} (CPU {after['cpu_s']:.2f} s, "
              f"{after['steps']} steps, {after['rejected']} rejected, {after['rhs_calls']} RHS)",
              flush=True)  # fmt: skip
        if args.before:
            before = _child(CASE, [str(args.seconds)], args.before)
            best["before"] = max(best["before"], before["rtf_cpu"])
            ratios.append(after["rtf_cpu"] / before["rtf_cpu"])
            print(f"[{k + 1}] before: RTF {before['rtf_cpu']:.3f} (CPU {before['cpu_s']:.2f} s, "
                  f"{before['steps']} steps, {before['rejected']} rejected, "
                  f"{before.get('rhs_calls', '?')} RHS); after/before "
                  f"{ratios[-1]:.2f}", flush=True)  # fmt: skip
    if len(ratios) > 1:
        each = ", ".join(f"{r:.2f}" for r in ratios)
        print(f"after/before: median {statistics.median(ratios):.2f} of {len(ratios)} rounds "
              f"({each}); best RTF {best['after']:.3f} / {best['before']:.3f} = "
              f"{best['after'] / best['before']:.2f}", flush=True)  # fmt: skip
    if not args.scipy:
        return 0
    sp = _child(_NUMPY_PATH, [str(args.numpy_ms), "1e-4"], ROOT / "src",
                env={"NUMBA_DISABLE_JIT": "1"})  # fmt: skip
    print(f"scipy : RTF {sp['rtf_cpu']:.2e} ({args.numpy_ms:g} ms window); compiled/scipy "
          f"{after['rtf_cpu'] / sp['rtf_cpu']:.0f}x", flush=True)  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    cli = [sys.executable, "-m", "pumpfdi", "simulate", "--duration-s", "0.1", "--quiet"]
    subprocess.run(cli, env=env, check=True, capture_output=True)  # warm
    w0 = time.perf_counter()
    subprocess.run(cli, env=env, check=True, capture_output=True)
    print(f"warm `pumpfdi simulate --duration-s 0.1`: {time.perf_counter() - w0:.2f} s wall")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
