"""The held-out campaign of the diagnosis accuracy benchmark (bench_diagnosis.py).

Pre-flight runs of eha-mbd7 that the diagnosis library does not contain: fluid temperature,
charge pressure and speed scale drawn uniformly over 30-80 degC, 47-53 bar and 0.95-1.05
(the library holds 5 x 2 x 2 grid points of them), severities drawn uniformly from 0.15-1
(library: 0.2/0.45/0.7/1 and pairs at 0.5), a random worn piston (0-6; the library has
0/2/4/6) and leaking valve (a/b), noise seeds drawn from 1000-2^31 (library: 0-14; one stream
per campaign seed since 20261223, before: 1000 + case index), the typical sensor set.
Healthy runs, the 8 single faults, and random pairs of two faults at two independent
severities. Every run is reduced by ``pumpfdi.diagnosis.features.measure`` (the code that
``pumpfdi.diagnose`` runs on a Run) and the rows are cached as Parquet, so evaluating the
classifiers does not re-simulate.

    python benchmarks/heldout_campaign.py --out /tmp/pumpfdi-heldout.parquet [--workers 2]

The draw is fixed by ``--seed`` (default 20261217) and the faults of the diagnosis design
(its 8 hydraulic faults: the same draw as the first campaign); it was never tuned on.
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

PROFILE = "preflight"
PUMP = "eha-mbd7"


DESIGN = Path(__file__).resolve().parents[1] / "signatures" / "eha-mbd7-diagnosis.toml"


def design_faults(design: Path = DESIGN) -> list[str]:
    """The faults of the diagnosis library's design (the campaign draws from the same modes)."""
    from pumpfdi.faults import load_faults
    from pumpfdi.tomlio import read_toml

    listed = read_toml(design).get("sweep", {}).get("faults")
    return sorted(listed) if listed else sorted(load_faults())


def draw(
    seed: int, n_healthy: int, n_per_fault: int, n_pairs: int, faults: list[str] | None = None
) -> list[dict[str, Any]]:
    """The campaign's cases (deterministic in ``seed`` and the fault list)."""
    faults = sorted(faults) if faults is not None else design_faults()
    rng = np.random.default_rng(seed)
    cases: list[dict[str, Any]] = []

    def cond() -> dict[str, float]:
        return {
            "temp_k": 273.15 + float(rng.uniform(30.0, 80.0)),
            "charge_pa": 1e5 * float(rng.uniform(47.0, 53.0)),
            "speed_scale": float(rng.uniform(0.95, 1.05)),
        }

    def scope(fid: str) -> dict[str, Any]:
        if fid == "piston_bore_wear":
            return {"piston": int(rng.integers(0, 7))}
        if fid == "refeed_check_valve_leak":
            return {"valve": str(rng.choice(["a", "b"]))}
        return {}

    for _ in range(n_healthy):
        cases.append({"faults": [], **cond()})
    for fid in faults:
        for _ in range(n_per_fault):
            cases.append({"faults": [[fid, float(rng.uniform(0.15, 1.0)), scope(fid)]], **cond()})
    pairs = list(itertools.combinations(faults, 2))
    for i in range(n_pairs):
        a, b = pairs[int(rng.integers(0, len(pairs)))] if i >= len(pairs) else pairs[i]
        cases.append(
            {
                "faults": [
                    [a, float(rng.uniform(0.15, 1.0)), scope(a)],
                    [b, float(rng.uniform(0.15, 1.0)), scope(b)],
                ],
                **cond(),
            }
        )
    # noise seeds of their own stream (the conditions above are unchanged): campaigns before
    # 20261223 numbered them 1000 + i, so every campaign repeated the same sensor-noise
    # realisations and a dev campaign's noise reappeared in the "fresh" one
    noise = np.random.default_rng([seed, 1]).choice(2**31 - 1000, size=len(cases), replace=False)
    for i, c in enumerate(cases):
        c["case"] = i
        c["seed"] = 1000 + int(noise[i])
    return cases


def simulate_case(case: dict[str, Any]) -> dict[str, Any]:
    """Simulate one campaign case and measure it as ``pumpfdi.diagnose`` would."""
    from dataclasses import replace

    import pumpfdi
    from pumpfdi.diagnosis.features import measure
    from pumpfdi.faults import (
        FaultInstance,
        apply_faults,
        apply_sensor_faults,
        fault_records,
        load_faults,
    )
    from pumpfdi.prototype.profiles import load_profile

    specs = load_faults()
    pump = pumpfdi.load_pump(PUMP)
    faults = [FaultInstance(specs[f].with_scope(**sc) if sc else specs[f], s)
              for f, s, sc in case["faults"]]  # fmt: skip
    prof = load_profile(PROFILE)
    knots = dict(prof.knots)
    knots["speed_rad_s"] = knots["speed_rad_s"] * case["speed_scale"]
    prof = replace(prof, knots=knots)
    run = pumpfdi.simulate(
        apply_faults(pump, faults),
        prof,
        temp_k=case["temp_k"],
        charge_pa=case["charge_pa"],
        seed=case["seed"],
        faults=fault_records(faults),
    )
    run = apply_sensor_faults(run, faults)
    row = measure(run, pump)
    fl = case["faults"]
    row.update(
        case=case["case"],
        seed=case["seed"],
        temp_k=case["temp_k"],
        charge_pa=case["charge_pa"],
        speed_scale=case["speed_scale"],
        fault_mode="__".join(f for f, _, _ in fl) if fl else "nominal",
        fault_1=fl[0][0] if fl else "",
        severity_1=fl[0][1] if fl else 0.0,
        fault_2=fl[1][0] if len(fl) > 1 else "",
        severity_2=fl[1][1] if len(fl) > 1 else math.nan,
        scope_1=str(fl[0][2]) if fl else "",
        scope_2=str(fl[1][2]) if len(fl) > 1 else "",
    )
    return row


def _warm() -> None:
    import pumpfdi

    pumpfdi.simulate(PUMP, "constant", duration_s=0.001, sample_rate_hz=5000.0, sensors="ideal")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--seed", type=int, default=20261217)
    ap.add_argument("--healthy", type=int, default=200)
    ap.add_argument("--per-fault", type=int, default=20)
    ap.add_argument("--pairs", type=int, default=40)
    args = ap.parse_args(argv)
    from pumpfdi.parallel import TaskFailure, run_tasks

    cases = draw(args.seed, args.healthy, args.per_fault, args.pairs)
    t0 = time.perf_counter()
    rows, failed = [], 0
    for i, res in run_tasks(simulate_case, cases, workers=args.workers, warm=_warm):
        if isinstance(res, TaskFailure):
            failed += 1
            print(f"case {i} failed: {res.error}")
        else:
            rows.append(res)
        if (len(rows) + failed) % 50 == 0:
            print(f"{len(rows) + failed}/{len(cases)} in {time.perf_counter() - t0:.0f} s")
    df = pd.DataFrame(rows).sort_values("case")
    df.to_parquet(args.out)
    print(f"{args.out}: {len(df)} runs ({failed} failed) in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
