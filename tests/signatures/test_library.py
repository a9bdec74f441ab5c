"""Building signature libraries: reproducible, resumable, the same through Dask, failures kept.

The simulations use a 60 ms test profile (a still start, 6000 rpm, an unloading) and 21 cases,
so each build costs about a second of CPU; what is asserted is equality of whole libraries,
which holds whatever the profile.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from pumpfdi.errors import InputError, SimulationError
from pumpfdi.signatures import execute
from pumpfdi.signatures.build import build_library
from pumpfdi.signatures.library import comparable, open_library, summary
from pumpfdi.signatures.sweep import SweepDesign

TINY = """\
[profile]
id = "tiny"
description = "60 ms test profile: still, 6000 rpm, unloading"
load = "orifice"
drive = "speed"
duration_s = 0.06

[operating_point]
orifice_area_mm2 = 1.5
charge_bar = 50.0
temp_degc = 40.0

[knots]
time_s    = [0.0, 0.005, 0.015, 0.04, 0.045, 0.06]
speed_rpm = [0.0, 0.0,   6000.0, 6000.0, 0.0, 0.0]
"""
FAULTS = ("piston_bore_wear_all", "pressure_sensor_bias", "bearing_degradation")


@pytest.fixture(scope="module")
def design(tmp_path_factory: pytest.TempPathFactory) -> SweepDesign:
    prof = tmp_path_factory.mktemp("profile") / "tiny.toml"
    prof.write_text(TINY, encoding="utf-8")
    return SweepDesign(profile=str(prof), faults=FAULTS, severities=(0.5, 1.0), seeds=(0, 1, 2))


@pytest.fixture(scope="module")
def reference(design: SweepDesign, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("ref") / "lib"
    report = build_library(design, out, workers=2, progress=False)  # the forked local pool
    # 3 seeds x (1 nominal + 3 faults x 2 severities) = 21 cases
    assert (report.n_cases, report.ran, report.failed, report.complete) == (21, 21, 0, True)
    return out


def assert_same_library(a: Path, b: Path) -> None:
    man_a, rows_a = comparable(open_library(a))
    man_b, rows_b = comparable(open_library(b))
    assert man_a == man_b
    pd.testing.assert_frame_equal(rows_a, rows_b)


def test_two_builds_are_identical(design: SweepDesign, reference: Path, tmp_path: Path) -> None:
    build_library(design, tmp_path / "lib", workers=1, progress=False)  # serial this time
    assert_same_library(reference, tmp_path / "lib")
    lib = open_library(reference)
    assert lib.manifest["status"] == "complete" and lib.manifest["n_done"] == 21
    assert (
        lib.manifest["params_hash"]
        == lib.table["faulted_params_hash"][lib.table["fault_mode"] == "nominal"].iloc[0]
    )
    # one Parquet file per fault mode (hive partitions) after the build completes
    parts = sorted(p.parent.name for p in (reference / "data").glob("*/*.parquet"))
    assert parts == sorted(f"fault_mode={m}" for m in (*FAULTS, "nominal"))


def test_interrupted_build_resumes_to_the_same_library(
    design: SweepDesign, reference: Path, tmp_path: Path
) -> None:
    out = tmp_path / "lib"
    first = build_library(design, out, workers=1, max_cases=5, progress=False)
    assert (first.ran, first.complete) == (5, False)
    assert open_library(out).manifest["status"] == "incomplete"
    assert len(open_library(out).table) == 5
    second = build_library(design, out, workers=1, progress=False)
    assert (second.skipped, second.ran, second.complete) == (5, 16, True)
    assert_same_library(reference, out)


def test_deleted_outputs_are_rebuilt(design: SweepDesign, reference: Path, tmp_path: Path) -> None:
    out = tmp_path / "lib"
    shutil.copytree(reference, out)
    (out / "data" / "fault_mode=bearing_degradation" / "part-0.parquet").unlink()
    report = build_library(design, out, workers=1, progress=False)
    assert (report.skipped, report.ran) == (15, 6)  # 2 severities x 3 seeds re-run
    assert_same_library(reference, out)


def test_dask_local_cluster_equals_the_local_pool(
    design: SweepDesign, reference: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1, processes=False, threads_per_worker=1, dashboard_address=None
    ) as cluster:
        # the address as a user names it (--scheduler); the variable alone is not used
        monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", "tcp://192.0.2.1:8786")  # TEST-NET-1
        report = build_library(
            design, tmp_path / "lib", scheduler=cluster.scheduler_address, progress=False
        )
    assert report.complete and report.ran == 21
    assert (
        open_library(tmp_path / "lib").manifest["stats"]["scheduler"] == cluster.scheduler_address
    )
    assert_same_library(reference, tmp_path / "lib")


def test_failed_case_is_recorded_and_the_sweep_goes_on(
    design: SweepDesign, reference: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    real = execute.simulate_case

    def flaky(d, case):  # one case fails like a diverging integration would
        if case["faults"] == [["bearing_degradation", 1.0]] and case["seed"] == 1:
            raise SimulationError("step size underflow at t = 0.031 s\n(details)")
        return real(d, case)

    monkeypatch.setattr(execute, "simulate_case", flaky)
    out = tmp_path / "lib"
    report = build_library(design, out, workers=1, progress=False)
    assert (report.ran, report.failed, report.complete) == (21, 1, False)
    lib = open_library(out)
    assert len(lib.table) == 20 and lib.manifest["status"] == "complete with failures"
    (fail,) = lib.manifest["failures"]
    assert fail["error"] == "SimulationError: step size underflow at t = 0.031 s"
    assert (fail["fault_mode"], fail["seed"]) == ("bearing_degradation", 1)
    assert "1 failed" in summary(lib)
    monkeypatch.setattr(execute, "simulate_case", real)
    again = build_library(design, out, workers=1, progress=False)  # failed cases are retried
    assert (again.ran, again.failed, again.complete) == (1, 0, True)
    assert_same_library(reference, out)


def test_killed_worker_fails_its_cases_and_the_pool_goes_on(
    design: SweepDesign, reference: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import os

    real = execute.simulate_case

    def dies(d, case):  # the forked worker inherits this patch and dies hard on one case
        if case["faults"] == [["piston_bore_wear_all", 0.5]] and case["seed"] == 2:
            os._exit(3)
        return real(d, case)

    monkeypatch.setattr(execute, "simulate_case", dies)
    out = tmp_path / "lib"
    report = build_library(design, out, workers=2, progress=False)
    failures = open_library(out).manifest["failures"]
    # the dying case and at most the other batches in flight (window 2 x 2 workers) fail
    assert report.ran == 21 and 1 <= report.failed <= 4
    assert all(f["error"].startswith("worker lost: BrokenProcessPool") for f in failures)
    assert ["piston_bore_wear_all", 0.5] in [f["faults"][0] for f in failures if f["seed"] == 2]
    monkeypatch.setattr(execute, "simulate_case", real)
    assert build_library(design, out, workers=2, progress=False).complete
    assert_same_library(reference, out)


def test_keep_runs_stores_the_time_series(tmp_path: Path, design: SweepDesign) -> None:
    from dataclasses import replace

    from pumpfdi.run import Run

    small = replace(design, faults=("pressure_sensor_bias",), severities=(1.0,), seeds=(4,))
    out = tmp_path / "lib"
    build_library(small, out, workers=1, keep_runs=True, progress=False)
    files = sorted((out / "runs").glob("*/*.parquet"))
    assert [f.parent.name for f in files] == [
        "fault_mode=nominal",
        "fault_mode=pressure_sensor_bias",
    ]
    runs = {f.parent.name: Run.read_parquet(f) for f in files}
    bias = runs["fault_mode=pressure_sensor_bias"]["p_a_pa"] - runs["fault_mode=nominal"]["p_a_pa"]
    # pressure_sensor_bias at severity 1 offsets p_a by 5 bar (faults/pressure_sensor_bias.toml);
    # same seed, so the noise cancels
    assert bias == pytest.approx(5e5)  # float rounding of 1.5e7 + 5e5 only
    meta = json.loads((out / "manifest.json").read_text())
    assert meta["design"]["seeds"] == [4]


def test_missing_library_is_one_clear_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="no such signature library"):
        open_library(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="not a signature library"):
        open_library(tmp_path / "empty")


def test_a_shipped_library_opens_by_its_bare_name_from_any_folder(tmp_path, monkeypatch) -> None:
    # `pumpfdi diagnose --library eha-mbd7-diagnosis` / `pumpfdi serve --library ...` name a
    # shipped library; a folder of that name in the working directory still wins
    from pumpfdi.resources import signatures_dir
    from pumpfdi.signatures.library import open_library

    monkeypatch.chdir(tmp_path)
    lib = open_library("eha-mbd7")
    assert lib.path == Path(str(signatures_dir())) / "eha-mbd7"
    (tmp_path / "eha-mbd7").mkdir()  # a local folder, not a library: named in the error
    with pytest.raises(InputError, match="eha-mbd7: not a signature library"):
        open_library("eha-mbd7")
