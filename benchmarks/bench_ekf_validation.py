"""Validation of the EKF health estimates against the piston-level prototype (issue 8 item 2).

A held-out campaign on the shipped ``preflight`` profile: every pump fault of ``faults/`` that
the EKF has a parameter for, the sensor fault, healthy runs, at severities, temperatures,
scopes (piston, valve) and sensor-noise seeds that were *not* used to tune the estimator (the
tuning cases are listed in docs/validation.md), with the ``typical`` sensors and a converged
solver (``rtol = 1e-6``). For each run the estimate of every parameter the fault drifts is
compared with the equivalent computed from the run's own (faulted) parameter set by
:func:`pumpfdi.diagnosis.health.equivalent_health` at the estimate's conditions, and checked
against the two criteria of issue 8: within 15 % of the equivalent, and covered by the +-2 sigma
band. Parameters the fault does not drift are summarised by their largest |z|.

Usage::

    nice -n 10 .venv/bin/python benchmarks/bench_ekf_validation.py [--json out.json]
        [--cases NAME ...] [--quick] [--set 2|3]

``--quick`` runs the first four cases only (a smoke test). Results of a full run are recorded
in docs/validation.md ("EKF health estimation") with the command.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any

import numpy as np

#: name -> (fault arguments, fluid temperature [degC], noise seed). Held out: severities,
#: temperatures, pistons, valves and seeds differ from the tuning set of docs/validation.md.
CASES: dict[str, tuple[list[str], float, int]] = {
    "healthy 30C": ([], 30.0, 114),
    "healthy 75C": ([], 75.0, 113),
    "piston wear, all, 0.3 @ 60C": (["piston_bore_wear_all=0.3"], 60.0, 101),
    "piston wear, all, 0.8 @ 35C": (["piston_bore_wear_all=0.8"], 35.0, 102),
    "piston wear, piston 4, 0.7 @ 50C": (["piston_bore_wear[piston=4]=0.7"], 50.0, 105),
    "plate wear 0.3 @ 55C": (["distribution_plate_wear=0.3"], 55.0, 103),
    "plate wear 0.8 @ 40C": (["distribution_plate_wear=0.8"], 40.0, 104),
    "check valve B leak 0.7 @ 45C": (["refeed_check_valve_leak[valve=b]=0.7"], 45.0, 106),
    "check valve A leak 0.4 @ 65C": (["refeed_check_valve_leak[valve=a]=0.4"], 65.0, 107),
    "bearing 0.3 @ 50C": (["bearing_degradation=0.3"], 50.0, 108),
    "bearing 0.9 @ 35C": (["bearing_degradation=0.9"], 35.0, 109),
    "aeration 0.6 @ 40C": (["fluid_aeration=0.6"], 40.0, 110),
    "sensor bias 0.8 @ 55C": (["pressure_sensor_bias=0.8"], 55.0, 111),
    "sensor bias 0.3 @ 30C": (["pressure_sensor_bias=0.3"], 30.0, 112),
    "precharge loss 0.7 @ 45C": (["accumulator_precharge_loss=0.7"], 45.0, 115),
}

#: A second held-out set, made after the estimator was frozen (docs/validation.md): other
#: severities, temperatures, scopes and seeds again.
CASES2: dict[str, tuple[list[str], float, int]] = {
    "healthy 45C": ([], 45.0, 201),
    "healthy 60C": ([], 60.0, 202),
    "piston wear, all, 0.5 @ 70C": (["piston_bore_wear_all=0.5"], 70.0, 203),
    "piston wear, piston 2, 0.4 @ 40C": (["piston_bore_wear[piston=2]=0.4"], 40.0, 204),
    "plate wear 0.6 @ 65C": (["distribution_plate_wear=0.6"], 65.0, 205),
    "check valve A leak 0.85 @ 35C": (["refeed_check_valve_leak[valve=a]=0.85"], 35.0, 206),
    "check valve B leak 0.5 @ 60C": (["refeed_check_valve_leak[valve=b]=0.5"], 60.0, 207),
    "bearing 0.6 @ 45C": (["bearing_degradation=0.6"], 45.0, 208),
    "bearing 1.0 @ 65C": (["bearing_degradation=1.0"], 65.0, 209),
    "aeration 1.0 @ 55C": (["fluid_aeration=1.0"], 55.0, 210),
    "sensor bias 0.5 @ 70C": (["pressure_sensor_bias=0.5"], 70.0, 211),
    "precharge loss 0.4 @ 60C": (["accumulator_precharge_loss=0.4"], 60.0, 212),
}

#: A third held-out set (2026-12-18, session 8), made when the drain speed factor began to
#: follow the estimated clearance: the leakage faults at severities, temperatures, pistons and
#: seeds of neither set above (the change was developed on set 1's worn-piston cases).
CASES3: dict[str, tuple[list[str], float, int]] = {
    "healthy 50C": ([], 50.0, 301),
    "piston wear, all, 0.6 @ 45C": (["piston_bore_wear_all=0.6"], 45.0, 302),
    "piston wear, all, 1.0 @ 70C": (["piston_bore_wear_all=1.0"], 70.0, 303),
    "piston wear, all, 0.4 @ 30C": (["piston_bore_wear_all=0.4"], 30.0, 304),
    "piston wear, piston 6, 1.0 @ 60C": (["piston_bore_wear[piston=6]=1.0"], 60.0, 305),
    "plate wear 0.5 @ 75C": (["distribution_plate_wear=0.5"], 75.0, 306),
    "plate wear 1.0 @ 35C": (["distribution_plate_wear=1.0"], 35.0, 307),
}

#: fault id -> the parameters it drifts (the ones checked against the criteria).
TARGETS: dict[str, tuple[str, ...]] = {
    "piston_bore_wear_all": (
        "drain_a_conductance_m3_s_pa",
        "drain_b_conductance_m3_s_pa",
        "piston_couette_m3_rad",
    ),
    "piston_bore_wear": ("drain_a_conductance_m3_s_pa", "drain_b_conductance_m3_s_pa"),
    "distribution_plate_wear": ("drain_a_conductance_m3_s_pa", "drain_b_conductance_m3_s_pa"),
    "refeed_check_valve_leak": (),  # filled from the valve scope
    "bearing_degradation": ("viscous_friction_n_m_s_rad", "coulomb_friction_coefficient"),
    "fluid_aeration": ("air_fraction", "bulk_modulus_eff_pa"),
    "pressure_sensor_bias": ("p_a_bias_pa",),
    "accumulator_precharge_loss": ("accumulator_capacitance_m3_pa",),
}
#: checked on healthy runs (their nominal values are non-zero)
HEALTHY_TARGETS = (
    "drain_a_conductance_m3_s_pa", "drain_b_conductance_m3_s_pa",
    "viscous_friction_n_m_s_rad", "coulomb_friction_coefficient",
    "accumulator_capacitance_m3_pa",
)  # fmt: skip


def run_case(name: str) -> dict[str, Any]:
    """Simulate one case, estimate, compare; returns a record."""
    import pumpfdi
    from pumpfdi.diagnosis import health as hp
    from pumpfdi.diagnosis.estimate import estimate_health
    from pumpfdi.faults import apply_faults, apply_sensor_faults, fault_records, parse_fault_args
    from pumpfdi.prototype import SolverSettings

    args, temp_c, seed = {**CASES, **CASES2, **CASES3}[name]
    pump0 = pumpfdi.load_pump("eha-mbd7")
    faults = parse_fault_args(args)
    pump = apply_faults(pump0, faults)
    t0 = time.perf_counter()
    run = pumpfdi.simulate(
        pump, "preflight", temp_k=temp_c + 273.15, seed=seed, faults=fault_records(faults),
        solver=SolverSettings(rtol=1e-6),
    )  # fmt: skip
    run = apply_sensor_faults(run, faults)
    t_sim = time.perf_counter() - t0
    t0 = time.perf_counter()
    est = estimate_health(run, pump0)
    t_est = time.perf_counter() - t0
    truth = hp.equivalent_health(
        pump, est.conditions, points=est.points, faults=faults,
        load_orifice_area_m2=est.nominal["load_orifice_area_m2"],
    )  # fmt: skip
    targets: list[str] = []
    for f in faults:
        if f.spec.id == "refeed_check_valve_leak":
            targets.append(f"check_{f.spec.scope.get('valve', 'a')}_leak_area_m2")
        else:
            targets.extend(TARGETS.get(f.spec.id, ()))
    if not faults:
        targets = list(HEALTHY_TARGETS)
    rows = []
    for p in (*hp.HEALTH_NAMES, "bulk_modulus_eff_pa"):
        e, s, t = est.estimates[p], est.sigmas[p], truth[p]
        rel = (e - t) / abs(t) if t != 0 else math.nan
        z = (e - t) / s if s > 0 else math.nan
        rows.append({
            "parameter": p, "estimate": e, "sigma": s, "equivalent": t,
            "nominal": est.nominal[p], "rel_error": rel, "z": z, "target": p in targets,
            "within_15": bool(abs(rel) <= 0.15) if math.isfinite(rel) else None,
            "covered_2sigma": bool(abs(z) <= 2.0) if math.isfinite(z) else None,
        })  # fmt: skip
    others = [abs(r["z"]) for r in rows if not r["target"] and math.isfinite(r["z"])]
    return {
        "case": name,
        "faults": args,
        "temp_c": temp_c,
        "seed": seed,
        "diverged": est.diverged,
        "reason": est.reason,
        "nis_per_dof": est.nis.mean_per_dof,
        "sim_s": t_sim,
        "estimate_s": t_est,
        "rows": rows,
        "max_abs_z_others": max(others) if others else math.nan,
    }


def markdown(records: list[dict[str, Any]]) -> str:
    """The validation table (one line per targeted parameter)."""
    lines = [
        "| case | parameter | equivalent | estimate +- sigma | error | z | 15 % | 2 sigma |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        for row in r["rows"]:
            if not row["target"]:
                continue
            ok15 = "yes" if row["within_15"] else "no"
            ok2 = "yes" if row["covered_2sigma"] else "no"
            lines.append(
                f"| {r['case']} | `{row['parameter']}` | {row['equivalent']:.4g} | "
                f"{row['estimate']:.4g} +- {row['sigma']:.2g} | {100 * row['rel_error']:+.1f} % | "
                f"{row['z']:+.2f} | {ok15} | {ok2} |"
            )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="write all records to this file")
    ap.add_argument("--cases", nargs="*", help="case names (default all)")
    ap.add_argument("--quick", action="store_true", help="first four cases only")
    ap.add_argument("--set", type=int, choices=(1, 2, 3), default=1, help="held-out set")
    a = ap.parse_args(argv)
    names = a.cases or list({1: CASES, 2: CASES2, 3: CASES3}[a.set])
    if a.quick:
        names = names[:4]
    records = []
    for name in names:
        rec = run_case(name)
        records.append(rec)
        tgt = [x for x in rec["rows"] if x["target"]]
        flags = " ".join(
            f"{x['parameter'][:14]} {100 * x['rel_error']:+.1f}%/z{x['z']:+.1f}" for x in tgt
        )
        print(f"{name:36s} NIS {rec['nis_per_dof']:.2f} div {rec['diverged']!s:5s} "
              f"max|z| others {rec['max_abs_z_others']:.1f} | {flags}", flush=True)  # fmt: skip
    print()
    print(markdown(records))
    tgt = [x for r in records for x in r["rows"] if x["target"]]
    n15 = sum(bool(x["within_15"]) for x in tgt)
    n2 = sum(bool(x["covered_2sigma"]) for x in tgt)
    med = float(np.median([r["estimate_s"] for r in records]))
    print(f"\ntargets within 15 %: {n15}/{len(tgt)}; covered by +-2 sigma: {n2}/{len(tgt)}; "
          f"diverged runs: {sum(r['diverged'] for r in records)}/{len(records)}; "
          f"estimate wall time median {med:.2f} s")  # fmt: skip
    if a.json:
        with open(a.json, "w", encoding="utf-8") as fh:
            json.dump(records, fh, indent=1, default=float)
    return 0


if __name__ == "__main__":
    sys.exit(main())
