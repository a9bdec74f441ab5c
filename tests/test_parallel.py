"""``pumpfdi.parallel.run_tasks``: every task answered once, failures are data, lost workers too."""

from __future__ import annotations

import os

import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.parallel import TaskFailure, run_tasks


def _square_or_fail(x: int) -> int:
    if x == 3:
        raise ValueError("three is bad\nsecond line")
    return x * x


def _die_on_five(x: int) -> int:
    if x == 5:
        os._exit(1)  # the worker process dies as if killed
    return x


@pytest.mark.parametrize("workers", [1, 2])
def test_results_and_failures(workers):
    out = dict(run_tasks(_square_or_fail, list(range(8)), workers=workers))
    assert sorted(out) == list(range(8))  # each task answered exactly once
    assert out[3] == TaskFailure("ValueError: three is bad")  # one line
    assert all(out[i] == i * i for i in range(8) if i != 3)


def test_lost_worker_fails_its_task_only():
    out = dict(run_tasks(_die_on_five, list(range(12)), workers=2))
    assert sorted(out) == list(range(12))
    assert isinstance(out[5], TaskFailure) and out[5].error.startswith("worker lost")
    ok = [i for i in range(12) if not isinstance(out[i], TaskFailure)]
    # tasks in flight with the dying one may be lost too (at most the window of 2 x 2), the
    # rest run on a fresh pool
    assert len(ok) >= 12 - 4 and all(out[i] == i for i in ok)


def test_bad_worker_count():
    with pytest.raises(ConfigError, match="--workers"):
        list(run_tasks(abs, [1], workers=0))
