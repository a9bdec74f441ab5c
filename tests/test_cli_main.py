"""How ``pumpfdi`` ends, for an operator running it unattended (issue 14 items 1 and 7).

Every way a command can stop gives one line on stderr (or none) and a conventional exit status:
SIGTERM/SIGHUP like Ctrl-C, a reader of stdout that went away (``| head``) without a
``BrokenPipeError`` traceback, a full disk behind a redirected stdout as one error line.
"""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from pumpfdi.cli import main

from .fullfs import SmallFs, mount_small_fs

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def small_fs(tmp_path: Path) -> Iterator[SmallFs]:
    yield from mount_small_fs(tmp_path)


def _pumpfdi(*args: str, **kw) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-m", "pumpfdi", *args], cwd=ROOT, **kw)


def test_a_closed_stdout_pipe_is_a_quiet_exit_141():
    # `pumpfdi params show eha-mbd7 | true`: the reader is gone before pumpfdi writes
    proc = _pumpfdi("params", "show", "eha-mbd7", stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()
    with proc.stderr:
        err = proc.stderr.read()
    assert proc.wait(timeout=60) == 141  # 128 + SIGPIPE, what `cat` reports in a pipeline
    assert err == b""  # no BrokenPipeError traceback, no "Exception ignored" at exit


def test_a_full_disk_behind_stdout_is_one_line(small_fs: SmallFs):
    small_fs.fill()
    with (small_fs.path / "out.toml").open("wb") as out:
        proc = _pumpfdi("params", "show", "eha-mbd7", "--toml", stdout=out, stderr=subprocess.PIPE)
        _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1
    assert err.decode() == "pumpfdi: error: stdout: cannot write (No space left on device)\n"


@pytest.mark.parametrize(
    "sig,code,line",
    [
        (signal.SIGTERM, 143, "pumpfdi: stopped by SIGTERM"),
        (signal.SIGHUP, 129, "pumpfdi: stopped by SIGHUP"),
    ],
)
def test_sigterm_and_sighup_stop_like_ctrl_c(monkeypatch, capsys, sig, code, line):
    from pumpfdi.commands import params

    # run under `nohup` (SIGHUP inherited as ignored, which main keeps: the next test) the
    # signal would not stop the command: test the stop from the default disposition
    inherited = signal.signal(sig, signal.SIG_DFL)
    try:
        before = signal.getsignal(sig)

        def slow(args):  # a command that is stopped by a service manager while it runs
            os.kill(os.getpid(), sig)
            time.sleep(10)
            raise AssertionError("not stopped")

        monkeypatch.setattr(params, "run", slow)
        t0 = time.monotonic()
        assert main(["params", "list"]) == code  # 128 + the signal number, by convention
        assert time.monotonic() - t0 < 5.0
        assert capsys.readouterr().err == line + "\n"
        assert signal.getsignal(sig) is before  # the handler is main's only while it runs
    finally:
        signal.signal(sig, inherited)


def test_an_inherited_ignored_sighup_stays_ignored(monkeypatch):
    # `nohup pumpfdi ...` ignores SIGHUP for the command; main must not undo that
    from pumpfdi.commands import params

    inherited = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:

        def hung_up(args):  # the terminal closes while the command runs
            os.kill(os.getpid(), signal.SIGHUP)
            time.sleep(0.2)
            return 0

        monkeypatch.setattr(params, "run", hung_up)
        assert main(["params", "list"]) == 0
        assert signal.getsignal(signal.SIGHUP) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGHUP, inherited)


def test_ctrl_c_is_130_and_one_line(monkeypatch, capsys):
    from pumpfdi.commands import params

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(params, "run", interrupted)
    assert main(["params", "list"]) == 130
    assert capsys.readouterr().err == "pumpfdi: interrupted\n"


@pytest.mark.parametrize(
    "exc,line",
    [
        (OSError(errno.ENOSPC, "No space left on device", "lib/part.parquet"),
         "pumpfdi: error: lib/part.parquet: cannot write (No space left on device)"),
        (OSError(errno.EDQUOT, "Disk quota exceeded"),
         "pumpfdi: error: output: cannot write (Disk quota exceeded)"),
    ],
)  # fmt: skip
def test_a_disk_error_that_escaped_a_writer_is_still_one_line(monkeypatch, capsys, exc, line):
    from pumpfdi.commands import params

    def writer(args):
        raise exc

    monkeypatch.setattr(params, "run", writer)
    assert main(["params", "list"]) == 1
    assert capsys.readouterr().err == line + "\n"


def test_other_os_errors_are_not_disguised(monkeypatch):
    from pumpfdi.commands import params

    def bug(args):
        raise OSError(errno.EBADF, "Bad file descriptor")

    monkeypatch.setattr(params, "run", bug)
    with pytest.raises(OSError, match="Bad file descriptor"):  # a bug stays visible
        main(["params", "list"])


@pytest.mark.parametrize(
    "faults",
    [
        ["piston_bore_wear=0.2", "piston_bore_wear=0.5"],
        ["piston_bore_wear[piston=3]=0.2", "piston_bore_wear[piston=all]=0.5"],  # overlaps
    ],
)
def test_a_fault_given_twice_is_refused_not_last_wins(capsys, faults):
    argv = ["simulate", "--duration-s", "0.001", "--quiet"]
    for f in faults:
        argv += ["--fault", f]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert f"--fault {faults[1]}: piston_bore_wear is already given (--fault {faults[0]})" in err


def test_one_fault_on_different_pistons_is_two_faults():
    from pumpfdi.commands.simulate import _no_repeated_fault
    from pumpfdi.faults.apply import parse_fault_args

    texts = ["piston_bore_wear[piston=3]=0.2", "piston_bore_wear[piston=5]=0.5"]
    _no_repeated_fault(texts, parse_fault_args(texts))  # no error: separate parameters


def test_a_negative_seed_is_a_usage_error_not_a_traceback(capsys):
    assert main(["simulate", "--seed", "-1", "--duration-s", "0.001"]) == 2
    err = capsys.readouterr().err
    assert err == "pumpfdi simulate: error: argument --seed: '-1' must be >= 0 (see pumpfdi " \
        "simulate --help)\n"  # fmt: skip


def test_negative_seeds_in_a_design_are_refused():
    from pumpfdi.errors import ConfigError
    from pumpfdi.signatures.sweep import SweepDesign

    with pytest.raises(ConfigError, match=r"sweep.seeds: seeds must be integers >= 0"):
        SweepDesign(seeds=(0, -1))


def test_a_closed_stdout_is_not_a_traceback():
    # `pumpfdi params list >&-` (cron jobs sometimes run with stdout closed): Python then has
    # sys.stdout = None
    done = subprocess.run(
        ["sh", "-c", f'exec "{sys.executable}" -m pumpfdi params list >&-'],
        cwd=ROOT,
        capture_output=True,
        timeout=60,
        check=False,
    )
    assert (done.returncode, done.stderr) == (0, b"")
