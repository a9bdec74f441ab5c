"""``pumpfdi.parallel.run_tasks``: every task answered once, failures are data, lost workers too."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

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


# --- workers never outlive their parent (issue 14 item 1) -------------------------------------


def _worker_facts(_: int) -> tuple[int, str, str, bool]:
    return (
        os.getpid(),
        os.readlink("/proc/self/fd/0"),
        os.readlink("/proc/self/fd/1"),
        signal.getsignal(signal.SIGINT) is signal.SIG_IGN,
    )


def _sleep_then_pid(seconds: float) -> int:
    time.sleep(seconds)
    return os.getpid()


_WARMED: list[str] = []


def _warm(tag: str) -> None:
    _WARMED.append(tag)


def _warmed(_: int) -> list[str]:
    return list(_WARMED)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def group_members(pgid: int) -> list[int]:
    """Live (not zombie) processes of a process group, from /proc (Linux)."""
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:  # the process ended while we looked
            continue
        fields = text[text.rindex(")") + 2 :].split()
        if int(fields[2]) == pgid and fields[0] != "Z":  # fields: state, ppid, pgrp, ...
            out.append(int(stat.parent.name))
    return out


def wait_group_gone(pgid: int, timeout_s: float) -> list[int]:
    """Poll until no live process of the group is left; return the survivors otherwise."""
    deadline = time.monotonic() + timeout_s
    while (left := group_members(pgid)) and time.monotonic() < deadline:
        time.sleep(0.05)
    return left


linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc")


@linux_only
def test_workers_have_no_stdin_stdout_and_leave_ctrl_c_to_the_parent():
    facts = [res for _, res in run_tasks(_worker_facts, [0, 1, 2, 3], workers=2)]
    assert {f[0] for f in facts} != {os.getpid()}  # really other processes
    # a reader of the caller's stdout sees EOF when the caller ends; Ctrl-C (sent to the
    # whole process group) is handled once, by the parent
    assert all(f[1:] == ("/dev/null", "/dev/null", True) for f in facts)


def test_stopping_the_iteration_kills_the_busy_workers_at_once():
    tasks = run_tasks(_sleep_then_pid, [0.0, 0.0, 60.0, 60.0], workers=2)
    _, pid = next(tasks)
    t0 = time.monotonic()
    tasks.close()  # the consumer stops (an exception, Ctrl-C or SIGTERM in its loop)
    # without the kill, close would wait for the 60 s tasks; 10 s is a loose bound for a
    # loaded machine, far below 60
    assert time.monotonic() - t0 < 10.0
    assert not _alive(pid)


@pytest.mark.slow  # a fork server starts a fresh interpreter: ~5 s here
def test_forkserver_workers_run_warm_and_answer(monkeypatch):
    import multiprocessing as mp

    from pumpfdi import parallel

    if "forkserver" not in mp.get_all_start_methods():
        pytest.skip("no forkserver start method on this platform")
    # the start method used where forking is unsafe (Python >= 3.12 with threads running)
    monkeypatch.setattr(
        parallel, "pool_context", lambda warm, args: (mp.get_context("forkserver"), warm)
    )
    out = dict(run_tasks(_warmed, [0, 1, 2], workers=2, warm=_warm, warm_args=("w",)))
    assert out == {0: ["w"], 1: ["w"], 2: ["w"]}  # warm ran once in each worker, not here
    assert _WARMED == []


_ORPHAN_SCRIPT = """
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal (see below)
from pumpfdi.parallel import Terminated, interrupt_on_signals, run_tasks
from tests.test_parallel import _sleep_then_pid

try:
    with interrupt_on_signals():
        for i, pid in run_tasks(_sleep_then_pid, [0.0, 0.0, 120.0, 120.0], workers=2):
            print(pid, flush=True)
except Terminated as stop:
    sys.exit(128 + stop.signum)
except KeyboardInterrupt:
    sys.exit(130)
"""


@linux_only
@pytest.mark.parametrize(
    "sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT], ids=["kill-9", "SIGTERM", "ctrl-c"]
)
def test_no_worker_survives_its_parent_by_5_s(sig):
    root = Path(__file__).resolve().parents[1]
    proc = subprocess.Popen(
        [sys.executable, "-c", _ORPHAN_SCRIPT],
        cwd=root,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its own process group: every process it starts is found
    )  # (a non-interactive shell may start it with SIGINT ignored: the script restores it)
    assert proc.stdout is not None
    pids = {int(proc.stdout.readline()), int(proc.stdout.readline())}  # both quick tasks done
    time.sleep(0.3)  # the workers are now inside the 120 s tasks
    assert all(_alive(p) for p in pids)
    if sig == signal.SIGINT:
        os.killpg(proc.pid, sig)  # Ctrl-C reaches every process of the foreground group
    else:
        proc.send_signal(sig)
    proc.wait(timeout=10)
    # the caller reading the pipes gets EOF: no worker keeps stdout (or stderr) open
    _, err = proc.communicate(timeout=5)
    assert wait_group_gone(proc.pid, 5.0) == []  # issue 14: nothing survives 5 s
    # one traceback-free stop: the workers ignore Ctrl-C, the parent handles it
    assert b"Traceback" not in err, err.decode()
    expected = {signal.SIGKILL: -signal.SIGKILL, signal.SIGTERM: 143, signal.SIGINT: 130}
    assert proc.returncode == expected[sig]  # SIGTERM handled like Ctrl-C: loop stopped
