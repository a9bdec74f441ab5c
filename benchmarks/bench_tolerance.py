"""Tolerance independence of the simulated results (issue 10, item 2): the full sweep.

Every case is simulated at the default solver settings and at ``rtol = 1e-6`` (reference),
ideal sensors, and every indicator of ``pumpfdi.signatures.indicators`` plus the mean port and
drain flows are compared (``tests/prototype/_tolerance.py``: 2 % of the reference, or an
absolute floor for values near zero). The suite's ``tests/prototype/test_tolerance.py`` runs a
representative subset; this script runs all shipped pumps and profiles, every fault at
severity 0 and 1, low pressure and 2 % air, and prints one line per case with the worst
quantity, plus the CPU time of both runs.

Usage::

    nice -n 10 .venv/bin/python benchmarks/bench_tolerance.py [--only SUBSTRING]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import tests.prototype._tolerance as tol
from tests.prototype._tolerance import Case, compare, run_case, worst

from pumpfdi.prototype import SolverSettings

RPM = math.pi / 30.0
FAULTS = (
    "piston_bore_wear",
    "piston_bore_wear_all",
    "distribution_plate_wear",
    "bearing_degradation",
    "accumulator_precharge_loss",
    "refeed_check_valve_leak",
    "fluid_aeration",
    "pressure_sensor_bias",
)


def cases() -> list[Case]:
    """Every case of the sweep."""
    out = [Case("eha preflight nominal")]
    out += [Case(f"eha preflight {f}=1", faults=((f, 1.0),)) for f in FAULTS]
    out += [
        Case(f"eha preflight {t:g} degC", kwargs=(("temp_k", 273.15 + t),)) for t in (30, 60, 77)
    ]
    for prof in ("constant", "fig6-unloading", "speed-ramp", "speed-step", "torque-start"):
        out.append(Case(f"eha {prof}", profile=prof))
    out += [
        Case("eha constant 2% air", profile="constant", overrides=(("fluid.air_fraction", 0.02),)),
        Case("eha preflight 2% air", overrides=(("fluid.air_fraction", 0.02),)),
        Case(
            "eha constant low pressure 60/50 bar",
            profile="constant",
            kwargs=(("p_a_pa", 60e5), ("p_b_pa", 50e5)),
        ),
        Case(
            "eha constant 17 um film",
            profile="constant",
            overrides=(("leakage.plate_film_m", 17e-6),),
        ),
    ]
    for pump in ("swash-10", "swash-9-71cc"):
        base = (("speed_rad_s", 1500 * RPM), ("duration_s", 0.5))
        out += [
            Case(
                f"{pump} 1500 rpm 30 MPa",
                pump=pump,
                profile="constant",
                kwargs=(*base, ("p_a_pa", 300e5), ("p_b_pa", 2e5)),
            ),
            Case(
                f"{pump} 1500 rpm low pressure 2 MPa",
                pump=pump,
                profile="constant",
                kwargs=(*base, ("p_a_pa", 20e5), ("p_b_pa", 2e5)),
            ),
            Case(
                f"{pump} 1500 rpm 10 MPa 2% air",
                pump=pump,
                profile="constant",
                overrides=(("fluid.air_fraction", 0.02),),
                kwargs=(*base, ("p_a_pa", 100e5), ("p_b_pa", 2e5)),
            ),
        ]
    return out


def _number(value: str) -> float | str:
    """``value`` as a float where it is one, else the string (e.g. ``step_controller``)."""
    try:
        return float(value)
    except ValueError:
        return value


def main(argv: list[str] | None = None) -> int:
    """Run the sweep and print one line per case."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="run the cases whose name contains this")
    ap.add_argument("--pressure-scale-pa", type=float, help="SolverSettings.pressure_scale_pa")
    ap.add_argument("--rtol", type=float, help="SolverSettings.rtol of the runs under test")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="any other SolverSettings field of the runs under test")  # fmt: skip
    args = ap.parse_args(argv)
    kw: dict[str, object] = {}
    for item in args.set:
        key, _, value = item.partition("=")
        kw[key] = value.lower() == "true" if value.lower() in ("true", "false") else _number(value)
    if args.pressure_scale_pa:
        kw["pressure_scale_pa"] = args.pressure_scale_pa
    if args.rtol:
        kw["rtol"] = args.rtol
    tol.DEFAULT = SolverSettings(**kw)
    print(f"settings under test: {tol.DEFAULT}")
    run_case(Case("warm", profile="constant", kwargs=(("duration_s", 0.001),)), None)
    failed = 0
    for case in cases():
        if args.only not in case.name:
            continue
        t0 = time.process_time()
        run = run_case(case, None)
        t1 = time.process_time()
        ref = run_case(case, 1e-6)
        t2 = time.process_time()
        rows = compare(run, ref)
        name, va, vb, ratio = worst(rows)
        ok = ratio <= 1.0
        failed += not ok
        print(
            f"{'ok  ' if ok else 'FAIL'} {case.name:45s} worst {name} {va:.5g} vs {vb:.5g} "
            f"({ratio:.2f} of allowed); cpu default {t1 - t0:.2f} s, ref {t2 - t1:.2f} s",
            flush=True,
        )
    print(f"{failed} case(s) outside the tolerance")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
