"""Cost of derivatives by named fields against the packed-slot derivative (issue 10, item 3).

``field_jacobian`` validates a perturbed parameter set and packs it again for every step
(``with_overrides`` + ``build_arrays``, the hydrostatic table when a plate input moved);
``parameter_jacobian`` only copies the packed vector. Both difference the same right-hand side
at the same state. Interleaved repeats in one process; the ratio of medians is the number
(project rule: ratios against a same-process baseline).

Usage::

    nice -n 10 .venv/bin/python benchmarks/bench_field_jacobian.py [--repeats 20]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.prototype.test_sensitivity import _compiled, _state

from pumpfdi.params import load_pump
from pumpfdi.prototype import field_jacobian, parameter_jacobian

#: the same quantities by field and by packed slot (no plate input: no hydrostatic table)
FIELDS = [f"pump.leakage.piston_clearance_m[{i}]" for i in range(7)] + [
    "pump.leakage.plate_film_m",
    "pump.bearings.friction_multiplier",
    "pump.circuit.case_volume_m3",
]
SLOTS = [f"piston_clearance_m[{i}]" for i in range(7)] + [
    "film_reference_m",
    "bearing_multiplier",
    "case_volume_m3",
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    pump = load_pump("eha-mbd7")
    cm = _compiled(pump)
    y = _state(cm.clr.size, 900.0)
    field_jacobian(cm, 0.0, y, FIELDS, pump)  # warm (numba dispatch, imports)
    parameter_jacobian(cm, 0.0, y, SLOTS)
    tf, tp, tr = [], [], []
    for _ in range(args.repeats):
        t0 = time.process_time()
        field_jacobian(cm, 0.0, y, FIELDS, pump)
        t1 = time.process_time()
        parameter_jacobian(cm, 0.0, y, SLOTS)
        t2 = time.process_time()
        field_jacobian(cm, 0.0, y, ["pump.geometry.r2_m"], pump)  # with the table rebuilt
        t3 = time.process_time()
        tf.append((t1 - t0) / len(FIELDS))
        tp.append((t2 - t1) / len(SLOTS))
        tr.append(t3 - t2)
    mf, mp, mr = (statistics.median(v) for v in (tf, tp, tr))
    print(f"per column, CPU median of {args.repeats}:")
    print(f"  parameter_jacobian (packed slot)        {mp * 1e3:8.3f} ms")
    print(f"  field_jacobian (rebuild)                {mf * 1e3:8.3f} ms  ratio {mf / mp:6.1f}")
    print(f"  field_jacobian, r2_m (table rebuilt)    {mr * 1e3:8.3f} ms  ratio {mr / mp:6.1f}")


if __name__ == "__main__":
    main()
