"""Benchmark-style fuzz run: 10 000 corrupted logs through ``replay --inspect`` and ``--out``.

The same corpus, mutations and checks as ``tests/replay/test_fuzz.py``
(:mod:`tests.replay.fuzzlib`: truncation, byte flips, zeroed blocks, garbage, time jumps, wrong
extensions of shipped-format and ../shared logs; a memory-limited worker process; per-call
alarm), at a size the test suite cannot afford. Cases run in batches of ``--batch`` files per
worker (each batch a fresh folder and seed ``seed + batch``), so disk use stays small.

Run (not part of the test suite)::

    nice -n 10 .venv/bin/python benchmarks/bench_replay_fuzz.py [--count 10000] [--batch 500]

Prints the counts (calls, succeeded, one-line errors, tracebacks, hangs, memory errors,
stderr noise, files left behind), the worst peak RSS of a worker and the wall time.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=10_000)
    ap.add_argument("--batch", type=int, default=500)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--keep", default="fuzz-failures", help="folder for files that went wrong")
    args = ap.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from tests.replay import fuzzlib

    total: Counter[str] = Counter()
    kinds: Counter[str] = Counter()
    bad: list[dict[str, object]] = []
    peak = 0.0
    t0 = time.perf_counter()
    for b, start in enumerate(range(0, args.count, args.batch)):
        n = min(args.batch, args.count - start)
        with tempfile.TemporaryDirectory() as tmp:
            cases = fuzzlib.make_cases(Path(tmp), n, seed=args.seed + b)
            kinds.update(c["kind"] for c in cases)
            results, mb = fuzzlib.run_worker(cases, Path(tmp), timeout_s=7200)
            peak = max(peak, mb)
            total.update(fuzzlib.summary(results))
            new = [r for r in results if "traceback" in r or r.get("hang") or r.get("memory")
                   or r.get("noise") or r.get("leftovers")]  # fmt: skip
            keep = Path(args.keep)
            for r in new:  # keep the file that went wrong, to reproduce it
                keep.mkdir(parents=True, exist_ok=True)
                log = Path(str(r["case"]["log"]))  # type: ignore[index]
                if log.exists():
                    shutil.copy(log, keep / log.name)
                print("BAD", r, flush=True)
            bad += new
        print(f"{start + n} files: {dict(total)} (peak RSS {peak:.0f} MB)", flush=True)
    took = time.perf_counter() - t0
    print(f"files {args.count}, mutations {dict(kinds)}")
    print(f"counts {dict(total)}")
    print(f"worst worker peak RSS {peak:.0f} MB, wall time {took / 60:.1f} min")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
