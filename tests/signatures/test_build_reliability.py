"""Signature builds run unattended: killed, stopped, doubled, on damaged files (issue 14).

The subprocess tests start ``pumpfdi signatures build`` as an operator would (its own process
group), stop it once the first case is stored, and check that no process of it survives 5 s,
that the caller reading its pipes gets their end, what the manifest says, and that running
the same command again resumes. The others run small builds in this process.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import pytest

from pumpfdi.cli import main
from pumpfdi.errors import ConfigError, OutputError
from pumpfdi.signatures import build as build_mod
from pumpfdi.signatures import execute
from pumpfdi.signatures import library as lib_io
from pumpfdi.signatures.build import build_library
from pumpfdi.signatures.library import build_lock, open_library, summary
from pumpfdi.signatures.sweep import SweepDesign

from ..test_parallel import wait_group_gone
from .test_library import TINY

ROOT = Path(__file__).resolve().parents[2]
N_CASES = 16  # 8 seeds x (nominal + 1 fault)


@pytest.fixture(scope="module")
def short_profile(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("short") / "tiny.toml"
    path.write_text(TINY, encoding="utf-8")
    return path


def _args(profile: Path, out: Path) -> list[str]:
    return ["signatures", "build", "--profile", str(profile), "--out", str(out),
            "--fault-ids", "pressure_sensor_bias", "--severities", "1", "--seeds", "8"]  # fmt: skip


def _start(profile: Path, out: Path) -> subprocess.Popen[bytes]:
    for _ in range(5):
        proc = _start_once(profile, out)
        if proc is not None:
            return proc
        # the whole build finished between the first stored case and the stop (the test
        # process starved on a loaded machine, CI 2026-12-18): again, into a clean folder
        shutil.rmtree(out, ignore_errors=True)
    raise AssertionError("the build finished before it could be stopped, 5 times")


def _start_once(profile: Path, out: Path) -> subprocess.Popen[bytes] | None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "pumpfdi", *_args(profile, out), "--workers", "2", "--quiet"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its own process group: every process it starts is found
    )
    deadline = time.monotonic() + 300  # a cold numba cache compiles the model first
    while not list((out / "data").glob("fault_mode=*/part-*.parquet")):
        if proc.poll() is not None:
            raise AssertionError(f"the build ended early: {proc.communicate()}")
        if time.monotonic() > deadline:
            proc.kill()
            raise AssertionError("no case finished in 300 s")
        time.sleep(0.02)
    # Freeze the whole build (parent and workers) with at least one case stored: on a warm
    # cache the 60 ms cases finish in milliseconds, and a build that completes before the test
    # acts on it made this test fail at random (CI, 2026-12-17). Stopped, it still holds its
    # lock and its pipes; _stop sends the signal first and then lets it run on.
    with contextlib.suppress(ProcessLookupError):  # the group is gone: the build has ended
        os.killpg(proc.pid, signal.SIGSTOP)
    if proc.poll() is not None:  # ended before the stop
        proc.communicate(timeout=30)
        return None
    return proc  # at least one case stored, others in flight


def _stop(proc: subprocess.Popen[bytes], sig: int) -> str:
    proc.send_signal(sig)
    if sig != signal.SIGKILL:
        os.killpg(proc.pid, signal.SIGCONT)  # the pending signal is handled on continuing
    proc.wait(timeout=30)
    _, err = proc.communicate(timeout=5)  # EOF on both pipes: no worker holds them
    assert wait_group_gone(proc.pid, 5.0) == []  # issue 14: no process survives 5 s
    return err.decode()


def _resume(profile: Path, out: Path, capsys: pytest.CaptureFixture[str]) -> None:
    capsys.readouterr()
    assert main([*_args(profile, out), "--workers", "1"]) == 0  # the same command again
    line = capsys.readouterr().out.strip().splitlines()[-1]
    done = int(line.split(" cases, ")[1].split(" already done")[0])
    assert line.startswith(f"{out}: {N_CASES} cases, ") and line.endswith("; complete")
    assert 1 <= done < N_CASES  # resumed: the stored cases are not run again
    assert open_library(out).manifest["status"] == "complete"
    assert len(open_library(out).table) == N_CASES


@pytest.mark.slow
def test_kill_9_leaves_no_process_and_the_rerun_resumes(short_profile, tmp_path, capsys):
    out = tmp_path / "lib"
    proc = _start(short_profile, out)
    err = _stop(proc, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL and "Traceback" not in err
    # nothing could write the manifest; show explains, because no build holds the lock
    assert json.loads((out / "manifest.json").read_text())["status"] == "running"
    assert "status: interrupted (the build that was running stopped" in summary(open_library(out))
    _resume(short_profile, out, capsys)


@pytest.mark.slow
def test_sigterm_stops_like_ctrl_c_and_a_second_build_is_refused(short_profile, tmp_path, capsys):
    out = tmp_path / "lib"
    proc = _start(short_profile, out)
    # a second build into the same folder stops at once, naming the running one
    assert main([*_args(short_profile, out), "--workers", "1"]) == 1
    refused = capsys.readouterr().err.strip()
    assert refused.startswith(f"pumpfdi: error: {out}: another build is running into this folder")
    assert f"(pid {proc.pid} on " in refused and "signatures build --profile" in refused
    assert "\n" not in refused
    err = _stop(proc, signal.SIGTERM)
    assert proc.returncode == 128 + signal.SIGTERM
    assert "Traceback" not in err and err.rstrip().endswith("pumpfdi: stopped by SIGTERM")
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "interrupted"
    assert not (out / lib_io.LOCK).exists()  # released, and removed
    _resume(short_profile, out, capsys)


# --- in this process: small builds of the 60 ms profile ------------------------------------


@pytest.fixture
def design(tmp_path: Path) -> SweepDesign:
    prof = tmp_path / "tiny.toml"
    prof.write_text(TINY, encoding="utf-8")
    return SweepDesign(
        profile=str(prof), faults=("pressure_sensor_bias",), severities=(1.0,), seeds=(0, 1)
    )


def test_a_cut_failure_record_does_not_break_the_resumed_build(design, tmp_path, monkeypatch,
                                                                caplog):  # fmt: skip
    real = execute.simulate_case

    def flaky(d, case):
        if case["seed"] == 1:
            raise RuntimeError("diverged")
        return real(d, case)

    monkeypatch.setattr(execute, "simulate_case", flaky)
    out = tmp_path / "lib"
    assert build_library(design, out, workers=1, progress=False).failed == 2
    failures = out / lib_io.FAILURES
    text = failures.read_text()
    failures.write_text(text[: len(text) - 25])  # killed in the middle of the last record
    monkeypatch.setattr(execute, "simulate_case", real)
    with caplog.at_level(logging.WARNING):
        report = build_library(design, out, workers=1, progress=False)
    assert report.complete and report.ran == 2
    assert open_library(out).manifest["status"] == "complete"
    assert "line 2 is not a whole failure record; skipped" in caplog.text
    # an append after a cut line starts on a new line: both records stay readable
    lib_io.append_failures(out, [{"case_key": "k1", "error": "x"}])
    assert lib_io.read_failures(out)["k1"]["error"] == "x"


def test_a_second_build_is_refused_naming_the_holder(design, tmp_path):
    out = tmp_path / "lib"
    build_library(design, out, workers=1, max_cases=1, progress=False)
    lib_io.write_json(out / lib_io.MANIFEST, {**open_library(out).manifest, "status": "running"})
    with build_lock(out):
        with pytest.raises(ConfigError) as info:
            build_library(design, out, workers=1, progress=False)
        holder = lib_io.lock_holder(out)
        assert holder is not None and holder.startswith(f"pid {os.getpid()} on ")
        # show names the running build (a stale "running" reads "interrupted", see kill -9)
        assert f"status: running (pid {os.getpid()} on " in summary(open_library(out))
    assert f"another build is running into this folder (pid {os.getpid()} on " in str(info.value)
    assert lib_io.lock_holder(out) is None and not (out / lib_io.LOCK).exists()
    assert build_library(design, out, workers=1, progress=False).complete  # free again


def test_ctrl_c_marks_the_manifest_interrupted(design, tmp_path, monkeypatch):
    real = execute.simulate_case

    def interrupted(d, case):
        if case["seed"] == 1:
            raise KeyboardInterrupt
        return real(d, case)

    monkeypatch.setattr(execute, "simulate_case", interrupted)
    out = tmp_path / "lib"
    with pytest.raises(KeyboardInterrupt):
        build_library(design, out, workers=1, progress=False)
    manifest = open_library(out).manifest
    # the nominal batch runs first (seed 0 done, seed 1 interrupted); its row is kept
    assert manifest["status"] == "interrupted" and manifest["n_done"] == 1
    assert "interrupted" in summary(open_library(out))


def test_a_full_disk_mid_build_marks_the_manifest_failed(design, tmp_path, monkeypatch):
    real = lib_io.write_part
    calls = []

    def full(lib, rows):
        calls.append(1)
        if len(calls) > 1:
            raise OutputError(f"{lib}/data/part.parquet: cannot write (No space left on device)")
        return real(lib, rows)

    monkeypatch.setattr(build_mod.lib_io, "write_part", full)
    out = tmp_path / "lib"
    with pytest.raises(OutputError, match="No space left on device"):
        build_library(design, out, workers=1, progress=False)
    manifest = open_library(out).manifest
    assert manifest["status"] == "failed" and "No space left on device" in manifest["error"]
    assert manifest["n_done"] == 1


def test_dask_scheduler_address_alone_is_not_used(design, tmp_path, monkeypatch, caplog):
    # TEST-NET-1: nothing answers there; connecting would hang 10 s and fail
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "tcp://192.0.2.1:8786")
    with caplog.at_level(logging.WARNING):
        report = build_library(design, tmp_path / "lib", workers=1, progress=False)
    assert report.complete
    assert "$DASK_SCHEDULER_ADDRESS is set (tcp://192.0.2.1:8786) but not used" in caplog.text
    assert open_library(tmp_path / "lib").manifest["stats"]["scheduler"] is None


def test_the_cli_says_where_the_build_runs_and_fails_on_failed_cases(
    design, tmp_path, monkeypatch, capsys
):
    real = execute.simulate_case

    def flaky(d, case):
        if case["seed"] == 1 and case["faults"]:
            raise RuntimeError("diverged")
        return real(d, case)

    monkeypatch.setattr(execute, "simulate_case", flaky)
    out = tmp_path / "lib"
    argv = ["signatures", "build", "--profile", design.profile, "--out", str(out),
            "--fault-ids", "pressure_sensor_bias", "--severities", "1", "--seeds", "2",
            "--workers", "1"]  # fmt: skip
    assert main(argv) == 1  # an unattended caller sees failed cases in the exit status
    err = capsys.readouterr().err
    assert f"pumpfdi signatures build: {out}: 4 cases, 0 already done, 4 to run on a local " \
        "pool of 1 worker process" in err  # fmt: skip
    assert err.rstrip().splitlines()[-1] == (
        f"pumpfdi: error: {out}: 1 case(s) failed (pumpfdi signatures show {out} lists them; "
        "run the build again to retry them)"
    )


def test_duplicate_fault_ids_in_a_design_are_refused(design):
    with pytest.raises(ConfigError, match="repeated fault"):
        replace(design, faults=("pressure_sensor_bias", "pressure_sensor_bias"))


def test_leftovers_of_a_killed_write_do_not_block_the_resume(design, tmp_path, caplog):
    out = tmp_path / "lib"
    build_library(design, out, workers=1, max_cases=2, progress=False)
    part = next((out / "data").glob("fault_mode=*/part-*.parquet"))
    # kill -9 during a write leaves the temporary file (hidden, named like the target) ...
    temp = part.with_name(f".{part.name}.0123abcd.tmp.parquet")
    temp.write_bytes(part.read_bytes()[:100])
    # ... and a disk error can leave a damaged part file
    broken = part.with_name("part-ffffffffffffffff.parquet")
    broken.write_bytes(b"PAR1 not really")
    with pytest.raises(Exception, match="damaged part file") as info:
        open_library(out)  # a reader names the file
    assert str(broken) in str(info.value)
    with caplog.at_level(logging.WARNING):
        report = build_library(design, out, workers=1, progress=False)
    assert report.complete and open_library(out).manifest["status"] == "complete"
    assert not temp.exists() and "removed 1 temporary file(s)" in caplog.text
    assert broken.with_name(broken.name + ".damaged").exists()  # kept for inspection
    assert "set aside as part-ffffffffffffffff.parquet.damaged" in caplog.text


def test_a_design_too_large_to_enumerate_is_refused_at_once(tmp_path):
    from pumpfdi.signatures.sweep import cases, seed_list

    with pytest.raises(ConfigError, match=r"--seeds: 1000000000 seeds is more than 100000"):
        seed_list(1_000_000_000, "--seeds")
    from pumpfdi.faults import load_faults

    # defaults: 1 nominal + F shipped faults x 2 severities + F (F - 1) / 2 pairs x 1 per seed
    n_faults = len(load_faults())
    per_seed = 1 + 2 * n_faults + n_faults * (n_faults - 1) // 2
    big = SweepDesign(seeds=tuple(range(30_000)), pairs=True)
    t0 = time.monotonic()
    with pytest.raises(
        ConfigError, match=rf"the design has {30_000 * per_seed} cases .* than 200000"
    ):
        build_library(big, tmp_path / "lib", progress=False)
    assert time.monotonic() - t0 < 10.0 and not (tmp_path / "lib").exists()
    # the count it quotes is the number of cases the design enumerates
    small = replace(big, seeds=(0, 1))
    assert len(cases(small, list(load_faults()))) == 2 * per_seed


def test_a_file_system_without_locks_builds_with_a_warning(design, tmp_path, monkeypatch, caplog):
    import errno
    import fcntl

    def no_locks(fd, op):  # e.g. an NFS mount without lockd
        raise OSError(errno.ENOLCK, "No locks available")

    monkeypatch.setattr(fcntl, "flock", no_locks)
    with caplog.at_level(logging.WARNING):
        assert build_library(design, tmp_path / "lib", workers=1, progress=False).complete
    assert "does not support locks; a second build into the same folder" in caplog.text
