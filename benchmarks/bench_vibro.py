"""Cost of adding vibration (``pumpfdi.vibro.add_vibration``) to a 1 s Run at 50 kHz.

Target (issue 11): under 1 s on one core. Reported as wall time and as a ratio against a
same-process baseline (benchmark rule): one rfft + irfft pair per channel of the same Run, the
irreducible FFT work of a frequency-domain chain.

    .venv/bin/python benchmarks/bench_vibro.py [--pump eha-mbd7] [--repeat 5]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pump", default="eha-mbd7")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    import pumpfdi
    from pumpfdi.faults import apply_fault, load_faults
    from pumpfdi.vibro import add_vibration

    pump = pumpfdi.load_pump(args.pump)
    speed = 10366 * math.pi / 30 if args.pump == "eha-mbd7" else 1500 * math.pi / 30
    run = pumpfdi.simulate(pump, duration_s=1.0, sample_rate_hz=50000.0, speed_rad_s=speed)
    faulty = apply_fault(pump, load_faults()["bearing_outer_race"], 0.5)
    add_vibration(run, pump)  # warm: imports, modal set cache

    def baseline() -> None:
        for c in run.channels:
            np.fft.irfft(np.fft.rfft(run[c]), run.time_s.size)

    rows = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        baseline()
        t1 = time.perf_counter()
        add_vibration(run, pump)
        t2 = time.perf_counter()
        add_vibration(run, faulty)
        t3 = time.perf_counter()
        rows.append((t1 - t0, t2 - t1, t3 - t2))
    b, h, f = (float(np.median([r[i] for r in rows])) for i in range(3))
    print(f"run: {args.pump}, {run.time_s.size} samples, {len(run.channels)} channels")
    print(f"baseline (rfft+irfft per channel): {b * 1e3:.1f} ms")
    print(f"add_vibration healthy:            {h * 1e3:.1f} ms  ({h / b:.1f}x baseline)")
    print(f"add_vibration outer-race defect:  {f * 1e3:.1f} ms  ({f / b:.1f}x baseline)")


if __name__ == "__main__":
    main()
