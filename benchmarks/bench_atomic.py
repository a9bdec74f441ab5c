"""Cost of atomic, durable outputs (issue 14 item 3) against the plain write they replaced.

Writes a signature-library part file (one row of 60 float columns, zstd Parquet, as
``signatures.library.write_part`` does) N times, alternating:

* ``plain``: ``pq.write_table`` to a temporary name and ``os.replace`` (the code before issue
  14: atomic rename, no fsync, mkstemp-free);
* ``atomic``: :func:`pumpfdi.atomic.atomic_output` as library parts use it (``durable=False``:
  temporary file created with the target's mode, rename);
* ``durable``: ``atomic_output`` with its default ``durable=True`` (also fsync of the file
  before the rename and of the folder after), as Runs, plots and manifests use it.

Prints the median time per file of each and the ratio, in the same process and folder, and
the added time as a share of a 0.25 s preflight case (benchmarks/RESULTS.md "Signature
sweeps": median case 0.25 s serial).

Usage::

    .venv/bin/python benchmarks/bench_atomic.py [--n 200] [--dir PATH]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from pumpfdi.atomic import atomic_output


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--dir", type=Path, default=None, help="folder to write in (default: a temp)")
    args = ap.parse_args()
    folder = Path(tempfile.mkdtemp(dir=args.dir))
    table = pa.Table.from_pandas(
        pd.DataFrame({f"ind_{i}": [float(i)] for i in range(60)}), preserve_index=False
    ).replace_schema_metadata(None)

    def plain(path: Path) -> None:
        tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
        pq.write_table(table, tmp, compression="zstd", write_statistics=False)
        os.replace(tmp, path)

    def atomic(path: Path) -> None:
        with atomic_output(path, durable=False) as tmp:
            pq.write_table(table, tmp, compression="zstd", write_statistics=False)

    def durable(path: Path) -> None:
        with atomic_output(path) as tmp:
            pq.write_table(table, tmp, compression="zstd", write_statistics=False)

    times: dict[str, list[float]] = {"plain": [], "atomic": [], "durable": []}
    order = (("plain", plain), ("atomic", atomic), ("durable", durable))
    for i in range(args.n):
        for name, fn in order[:: 1 if i % 2 else -1]:
            t0 = time.perf_counter()
            fn(folder / f"{name}-{i % 10}.parquet")
            times[name].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"folder {folder} ({args.n} files each)")
    for k, v in med.items():
        print(f"{k:>7}: median {v * 1e3:.2f} ms per part file")
    for k in ("atomic", "durable"):
        added = med[k] - med["plain"]
        print(
            f"{k} / plain: {med[k] / med['plain']:.2f}x; added per file {added * 1e3:.2f} ms "
            f"= {100 * added / 0.25:.2f} % of a 0.25 s case"
        )


if __name__ == "__main__":
    main()
