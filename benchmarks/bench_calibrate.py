"""Benchmark: calibrating 6 free parameters against a 30-point steady map plus one decay.

Usage (from the project root)::

    nice -n 10 .venv/bin/python benchmarks/bench_calibrate.py [--data FILE] [--workers N]

1. Data: the shipped ``acceptance`` profile simulated at rtol 1e-5 (docs/calibration.md) for a
   pump with hidden changes (plate film 14 um, piston clearance 13 um, bearing friction x 1.5,
   air fraction 0.4 %), typical sensors, seed 7; written to ``--data`` (reused when it exists).
2. Problem: the shipped ``eha-mbd7-acceptance`` without its reversal target: 6 free parameters,
   30 steady points (delivered flow, drain flow, torque) and the 003 Fig. 6 decay.
3. Baseline, same process: one serial evaluation of every target at the start vector
   (workers = 1), ``t_eval``.
4. The calibration from the nominal set on ``--workers`` processes, no persisted evaluations.

Prints the wall time, the simulations run, ``wall / t_eval`` (the calibration's cost in serial
evaluations of the target set, in the same process), the parallel efficiency ``simulations x
t_sim / (wall x workers)`` with ``t_sim = t_eval / cases``, the CPU time of the calibration
(process and pool workers: on a machine shared with other jobs the wall time measures the load,
the CPU time the work) and the estimates against the hidden values.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import pumpfdi
from pumpfdi.calibration import calibrate, extract_targets, load_problem
from pumpfdi.calibration.evaluate import build_cases, simulate_case, warm
from pumpfdi.prototype import SolverSettings

HIDDEN = {
    "leakage.plate_film_um": 14.0,
    "leakage.piston_clearance_um": [13.0] * 7,
    "bearings.friction_multiplier": 1.5,
    "fluid.air_fraction": 0.004,
}
TRUTH = {  # the same in the units of the problem's labels
    "leakage.plate_film_um": 14.0,
    "leakage.piston_clearance_um": 13.0,
    "bearings.friction_multiplier": 1.5,
    "fluid.air_fraction": 0.004,
    "circuit.check_cracking_dp_bar": 0.3,
    "leakage.piston_eccentricity_ratio": 0.2,
}


def _cpu_s() -> float:
    """User + system CPU time of this process and its finished children. [s]"""
    import resource

    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> None:
    """Run the benchmark and print its numbers."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=Path("bench_calibrate_data.parquet"))
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    nominal = pumpfdi.load_pump("eha-mbd7")
    if not args.data.exists():
        t0 = time.perf_counter()
        run = pumpfdi.simulate(
            nominal.with_overrides(HIDDEN), "acceptance", solver=SolverSettings(rtol=1e-5), seed=7
        )
        run.to_parquet(args.data)
        print(f"data: simulated {run.duration_s:.2f} s in {time.perf_counter() - t0:.1f} s")
    run = pumpfdi.Run.read_parquet(args.data)
    problem, source = load_problem("eha-mbd7-acceptance")
    problem = problem.model_copy(
        update={"targets": problem.targets.model_copy(update={"reversal": None})}
    )
    targets = extract_targets(
        [run],
        problem,
        displacement_m3_rad=nominal.geometry.displacement_m3_rad,
        charge_pa=nominal.circuit.charge_pressure_pa,
        sources=[args.data.name],
    )
    kinds = [t.kind for t in targets.transients]
    print(f"targets: {len(targets.steady)} steady points, transients {kinds}")
    steady = problem.targets.steady
    assert steady is not None
    cases = build_cases(
        targets,
        settle_revs=steady.settle_revs,
        average_revs=steady.average_revs,
        steady_rtol=problem.solver.steady_rtol,
        transient_rtol=problem.solver.transient_rtol,
    )
    warm()
    t0 = time.perf_counter()
    for case in cases:
        simulate_case((nominal, case))
    t_eval = time.perf_counter() - t0
    t0 = time.perf_counter()
    cpu0 = _cpu_s()
    result = calibrate(nominal, problem, targets, source=source, workers=args.workers)
    wall = time.perf_counter() - t0
    cpu = _cpu_s() - cpu0
    efficiency = result.simulations * (t_eval / len(cases)) / (wall * args.workers)
    print(
        f"calibration: wall {wall:.1f} s, {result.simulations} simulations, "
        f"{result.nfev} residual + {result.njev} Jacobian evaluations; baseline one serial "
        f"evaluation of the {len(cases)} targets {t_eval:.2f} s; wall / t_eval = "
        f"{wall / t_eval:.1f}; parallel efficiency {efficiency:.2f} on {args.workers} workers "
        f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores at the end)"
    )
    print(
        f"CPU time of the calibration (this process and its workers): {cpu:.0f} s = "
        f"{cpu / args.workers:.0f} s per worker (the wall time on {args.workers} free cores)"
    )
    print(f"chi2/dof {result.chi2_dof:.3g}, {result.message}")
    from pumpfdi.units import from_si

    for e in result.parameters:
        truth = TRUTH[e.label]

        def f(v: float, unit: str | None = e.unit) -> float:
            return float(from_si(v, unit)) if unit else v

        inside = e.identifiable and f(e.ci_low) <= truth <= f(e.ci_high)
        verdict = "truth inside" if inside else (e.reason or "truth OUTSIDE")
        print(
            f"  {e.label:36s} truth {truth:<8g} start {f(e.start):<8.4g} estimate "
            f"{f(e.estimate):<9.5g} CI [{f(e.ci_low):.5g}, {f(e.ci_high):.5g}] {verdict}"
        )


if __name__ == "__main__":
    main()
