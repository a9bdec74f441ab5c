"""Fuzz: corrupted copies of shipped and shared logs through ``replay --inspect`` and ``--out``.

Issue 14: no traceback, no hang, bounded memory, no partial output left behind, and nothing
but one error line on stderr. 300 seeded copies (truncation, byte flips, zeroed blocks,
garbage, time jumps, wrong extensions; :mod:`tests.replay.fuzzlib`) in one memory-limited
worker process; ``benchmarks/bench_replay_fuzz.py`` runs the same at 10 000 copies.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from . import fuzzlib

#: Copies per run: a few hundred, about a minute on this 2-core machine.
COUNT = 300


@pytest.mark.slow
def test_corrupted_logs_never_crash_hang_or_leave_files(tmp_path: Path) -> None:
    cases = fuzzlib.make_cases(tmp_path, COUNT, seed=14)
    results, peak_mb = fuzzlib.run_worker(cases, tmp_path, timeout_s=900)
    counts = fuzzlib.summary(results)
    bad = [r for r in results if "traceback" in r or r.get("hang") or r.get("memory")
           or r.get("noise") or r.get("leftovers")]  # fmt: skip
    assert counts["calls"] == 2 * COUNT
    assert not bad, bad[:5]
    # every call either succeeds or fails with exit 1 and one error line (never 2: usage)
    assert counts["ok"] + counts["one_line_error"] == counts["calls"], counts
    # The worker replays files of at most 2 MB; a few hundred MB is the bound for a
    # 60 KB log (its failure took 15.5 GB). 800 MB leaves room for pandas/pyarrow/numba.
    assert peak_mb < 800, peak_mb
    # both outcomes occur: the corpus is not all-unreadable nor all-harmless damage
    assert counts["ok"] > COUNT // 4 and counts["one_line_error"] > COUNT // 10, counts
