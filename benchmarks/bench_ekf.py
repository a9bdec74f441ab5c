"""Benchmark of the EKF health estimation (issue 8 item 2 "Speed").

Measures on one 0.5 s ``preflight`` Run of ``eha-mbd7`` at the 20 kHz log rate:

1. the mean-value model alone at the log rate, as the filter propagates it: from one
   shaft-synchronous window to the next, one backward-Euler step per log sample in between,
   driven by the run's measured speed; compiled (numba) against the same code as plain
   Python/NumPy (``NUMBA_DISABLE_JIT=1`` in a subprocess, over a shorter stretch, per step),
   and against real time;
2. ``estimate_health`` end to end, warm (the chamber-model torque map of the run's conditions
   cached and not cached), with its parts: windows, equivalents, map, filter loop;
3. the same filter loop with the plain-Python model (the "plain NumPy + filterpy" baseline:
   filterpy's functions on a NumPy model), per update, in the same subprocess.

Ratios are taken within one invocation (the machine is shared: absolute times drift).

Usage::

    nice -n 10 .venv/bin/python benchmarks/bench_ekf.py [--repeat 5] [--python-steps 400]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _run_path() -> Path:
    return Path(tempfile.gettempdir()) / "pumpfdi_bench_ekf_preflight.parquet"


def make_run() -> Path:
    """Simulate (once) the pre-flight run the benchmark uses."""
    import pumpfdi

    path = _run_path()
    if not path.exists():
        pumpfdi.simulate("eha-mbd7", "preflight", seed=5).to_parquet(path)
    return path


def model_steps(n_steps: int | None) -> dict[str, float]:
    """Time the MVM propagation at the log rate over the run's first ``n_steps`` samples."""
    import pumpfdi
    from pumpfdi.diagnosis import health as hp
    from pumpfdi.diagnosis.mvm import MeanValueModel
    from pumpfdi.diagnosis.windows import measurement_windows
    from pumpfdi.run import Run

    run = Run.read_parquet(_run_path())
    pump = pumpfdi.load_pump("eha-mbd7")
    mvm = MeanValueModel.for_pump(
        pump, reference_temp_k=313.15, reference_speed_rad_s=418.9, reference_dp_pa=98.6e5,
        charge_pa=50e5,
    )  # fmt: skip
    eq = hp.equivalent_health(pump, hp.Conditions(313.15, 418.9, 50e5), load_orifice_area_m2=1.5e-6)
    t = run.time_s
    k = t.size if n_steps is None else min(int(n_steps), t.size)
    u = mvm.inputs(run["shaft_speed_rad_s"][:2], 313.15)
    x = np.concatenate([[50e5] * 4, hp.as_vector(eq)])
    mvm.propagate(x, u[0], u[1], t[1] - t[0], 1)  # compile / warm
    # as the filter propagates: from window to window (one piston pitch of the measured speed),
    # one backward-Euler step per log sample in between
    win = measurement_windows(run.window(0.0, float(t[k - 1])), ("shaft_speed_rad_s",), 7, 4e-3)
    uw = mvm.inputs(win.column("shaft_speed_rad_s"), 313.15)
    h = float(t[1] - t[0])
    w0, c0 = time.perf_counter(), time.process_time()
    for i in range(1, win.t_s.size):
        dt = float(win.t_s[i] - win.t_s[i - 1])
        x, _ = mvm.propagate(x, uw[i - 1], uw[i], dt, max(1, round(dt / h)))
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    assert np.all(np.isfinite(x))
    return {"steps": float(k - 1), "wall_s": wall, "cpu_s": cpu,
            "per_step_us": cpu / (k - 1) * 1e6, "simulated_s": float(t[k - 1] - t[0])}  # fmt: skip


def filter_updates(n_updates: int | None) -> dict[str, float]:
    """Time ``estimate_health`` (or its first updates) and its parts."""
    import pumpfdi
    from pumpfdi.diagnosis import mvm as M
    from pumpfdi.diagnosis.estimate import estimate_health
    from pumpfdi.run import Run

    run = Run.read_parquet(_run_path())
    pump = pumpfdi.load_pump("eha-mbd7")
    if n_updates is not None:  # a stretch of the run with that many windows, roughly
        run = run.window(0.0, 0.5 * n_updates / 210.0)
    estimate_health(run, pump)  # compile / warm, fills the torque-map cache
    w0, c0 = time.perf_counter(), time.process_time()
    est = estimate_health(run, pump)
    wall, cached = time.perf_counter() - w0, time.process_time() - c0
    M._CALIBRATIONS.clear()
    c0 = time.process_time()
    estimate_health(run, pump)
    uncached = time.process_time() - c0
    return {
        "updates": float(est.nis.updates),
        "wall_cached_s": wall,
        "cpu_cached_s": cached,
        "cpu_uncached_s": uncached,
        "per_update_ms": cached / max(est.nis.updates, 1) * 1e3,
        "run_s": run.duration_s,
    }


def _inner(args: argparse.Namespace) -> None:
    out = {"model": model_steps(args.python_steps), "filter": filter_updates(args.python_updates)}
    print(json.dumps(out))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--python-steps", type=int, default=400)
    ap.add_argument("--python-updates", type=int, default=20)
    ap.add_argument("--inner", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.inner:
        _inner(a)
        return 0
    make_run()
    best_model = min((model_steps(None) for _ in range(a.repeat)), key=lambda r: r["cpu_s"])
    best_filter = min(
        (filter_updates(None) for _ in range(a.repeat)), key=lambda r: r["cpu_cached_s"]
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    res = subprocess.run(
        [sys.executable, __file__, "--inner", "--python-steps", str(a.python_steps),
         "--python-updates", str(a.python_updates)],
        env=env, capture_output=True, text=True, check=True,
    )  # fmt: skip
    plain = json.loads(res.stdout.strip().splitlines()[-1])
    m, f = best_model, best_filter
    pm, pf = plain["model"], plain["filter"]
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (times are CPU "
          "time of this process unless marked wall)")  # fmt: skip
    print(f"MVM at the log rate, compiled: {m['per_step_us']:.2f} us/step, "
          f"{m['steps']:.0f} steps for {m['simulated_s']:.3f} s of log: "
          f"{m['simulated_s'] / m['cpu_s']:.0f} x real time "
          f"(wall {m['wall_s']:.3f} s)")  # fmt: skip
    print(f"MVM plain Python/NumPy: {pm['per_step_us']:.0f} us/step "
          f"({pm['steps']:.0f} steps): compiled is {pm['per_step_us'] / m['per_step_us']:.0f} x "
          f"faster; plain is {pm['simulated_s'] / pm['cpu_s']:.2f} x real time")  # fmt: skip
    print(f"estimate_health on {f['run_s']:.2f} s: {f['cpu_cached_s']:.3f} s warm "
          f"({f['run_s'] / f['cpu_cached_s']:.1f} x real time; wall {f['wall_cached_s']:.3f} s), "
          f"{f['cpu_uncached_s']:.3f} s with the torque map computed, "
          f"{f['updates']:.0f} updates, {f['per_update_ms']:.2f} ms/update")  # fmt: skip
    print(f"plain-Python model in the same filterpy loop: {pf['per_update_ms']:.1f} ms/update "
          f"({pf['updates']:.0f} updates): {pf['per_update_ms'] / f['per_update_ms']:.0f} x "
          "slower per update")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
