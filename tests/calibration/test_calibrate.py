"""Calibration end to end on simulated acceptance data with hidden parameter changes.

The data (``conftest.py``): the eha-mbd7 with a 13.5 um plate film (12 nominal) and 1.4 x the
bearing friction, recorded with noisy sensors. The calibration starts from the nominal set
with three free parameters: the two changed ones and the relief-valve setting, which the test
never reaches (380 bar vs. at most 250 bar).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import pumpfdi
from pumpfdi.calibration import (
    CalibrationResult,
    EvaluationStore,
    calibrate,
    calibrated_set,
    extract_targets,
    load_problem,
    write_parameter_file,
    write_report,
)
from pumpfdi.cli import main
from tests.calibration.conftest import HIDDEN, read

pytestmark = pytest.mark.slow
NOMINAL = pumpfdi.load_pump("eha-mbd7")


def _targets(data: Path, problem_path: Path):  # type: ignore[no-untyped-def]
    problem, source = load_problem(problem_path)
    tg = extract_targets(
        [read(data)],
        problem,
        displacement_m3_rad=NOMINAL.geometry.displacement_m3_rad,
        charge_pa=50e5,
        sources=[data.name],
    )
    return problem, source, tg


@pytest.fixture(scope="module")
def calibration(
    mini_data: Path, mini_problem: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[CalibrationResult, Path]:
    problem, source, tg = _targets(mini_data, mini_problem)
    store_path = tmp_path_factory.mktemp("store") / "ev.jsonl"
    result = calibrate(
        NOMINAL, problem, tg, source=source, workers=1, store=EvaluationStore(store_path)
    )
    return result, store_path


def _by_label(result: CalibrationResult) -> dict[str, object]:
    return {e.label: e for e in result.parameters}


def test_targets_found(mini_data: Path, mini_problem: Path) -> None:
    _, _, tg = _targets(mini_data, mini_problem)
    # conftest's profile: 4 steady holds above 1000 rpm, one unloading, one slow reversal
    assert len(tg.steady) == 4
    assert sorted(t.kind for t in tg.transients) == ["decay", "reversal"]


def test_hidden_changes_recovered_within_the_confidence_intervals(calibration) -> None:  # type: ignore[no-untyped-def]
    result, _ = calibration
    est = _by_label(result)
    for label, path in (
        ("leakage.plate_film_um", "leakage.plate_film_m"),
        ("bearings.friction_multiplier", "bearings.friction_multiplier"),
    ):
        e = est[label]
        truth = HIDDEN[path]
        assert e.identifiable, e.reason
        assert e.ci_low <= truth <= e.ci_high, (label, e.estimate, e.ci_low, e.ci_high)
        # the data determine the change: the 95 % interval is narrower than the change itself
        # (12 -> 13.5 um, 1 -> 1.4) and the estimate went most of the way from the start
        assert e.ci_high - e.ci_low < abs(truth - e.start)
        assert abs(e.estimate - truth) < 0.2 * abs(truth - e.start)
    # the fit explains the data to the declared uncertainties (chi2 per degree of freedom
    # below 1: the floors of the problem file are conservative for simulated data)
    assert result.chi2_dof < 1.0
    assert result.cost_final < 0.1 * result.cost_start


def test_non_influential_parameter_is_reported_not_fitted(calibration) -> None:  # type: ignore[no-untyped-def]
    result, _ = calibration
    relief = _by_label(result)["circuit.relief_setting_bar"]
    assert not relief.identifiable
    assert "too little influence" in relief.reason
    assert relief.estimate == relief.start == NOMINAL.circuit.relief_setting_pa
    assert result.calibrated.circuit.relief_setting_pa == NOMINAL.circuit.relief_setting_pa
    assert result.fitted == ["leakage.plate_film_um", "bearings.friction_multiplier"]


def test_killed_calibration_resumes_from_its_last_evaluated_point(
    calibration,
    mini_data: Path,
    mini_problem: Path,
    tmp_path: Path,  # type: ignore[no-untyped-def]
) -> None:
    result, store_path = calibration
    lines = store_path.read_text(encoding="utf-8").splitlines(keepends=True)
    kept = len(lines) - 6  # killed near the end: the restart simulates the last few only
    partial = tmp_path / "ev.jsonl"
    # killed after `kept` results, in the middle of writing the next one
    partial.write_text(
        "".join(lines[:kept]) + lines[kept][: len(lines[kept]) // 2], encoding="utf-8"
    )
    problem, source, tg = _targets(mini_data, mini_problem)
    again = calibrate(
        NOMINAL, problem, tg, source=source, workers=1, store=EvaluationStore(partial)
    )
    assert again.simulations == result.simulations - kept  # only what was not stored
    assert [e.estimate for e in again.parameters] == [e.estimate for e in result.parameters]
    assert [e.ci_low for e in again.parameters] == [e.ci_low for e in result.parameters]


def test_calibrated_parameter_file_and_report(calibration, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    result, _ = calibration
    pset = calibrated_set(
        result, new_id="my-pump", data=["mini.parquet"], problem_id="mini", date="2026-12-17"
    )
    out = write_parameter_file(pset, tmp_path / "my-pump.toml")
    loaded = pumpfdi.load_pump(out)
    assert loaded.id == "my-pump"
    # the file holds the fitted values (12 significant digits, params.to_toml) and reads back
    # as exactly the set calibrated_set returned
    assert loaded.params_hash == pset.params_hash
    fitted = result.calibrated.leakage.plate_film_m
    assert loaded.leakage.plate_film_m == pytest.approx(fitted, rel=1e-11)
    prov = loaded.provenance["leakage.plate_film_m"]
    assert prov.startswith("calibrated from mini.parquet, 2026-12-17, residual rms ")
    assert "leakage.plate_film_um = 13." in prov
    # the parameter the data did not determine keeps its value and its provenance
    relief = "circuit.relief_setting_pa"
    assert loaded.provenance[relief] == NOMINAL.provenance[relief]
    report = write_report(
        result, tmp_path / "report", title="t", data=["mini.parquet"], problem="mini.toml"
    )
    text = report.read_text(encoding="utf-8")
    assert "| `leakage.plate_film_um` | um |" in text and "too little influence" in text
    for png in ("steady_map.png", "transients.png", "residuals.png", "correlation.png"):
        assert (tmp_path / "report" / png).stat().st_size > 1000


def test_cli_end_to_end_reuses_the_evaluations(
    calibration,
    mini_data: Path,
    mini_problem: Path,
    tmp_path: Path,  # type: ignore[no-untyped-def]
    capsys: pytest.CaptureFixture[str],
) -> None:
    _, store_path = calibration
    out = tmp_path / "my-pump.toml"
    shutil.copy(store_path, out.with_name(out.name + ".evaluations.jsonl"))
    code = main(
        [
            "calibrate",
            "--data",
            str(mini_data),
            "--problem",
            str(mini_problem),
            "--out",
            str(out),
            "--report",
            str(tmp_path / "rep"),
            "--workers",
            "1",
        ]
    )
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert "resuming: " in captured.err
    assert "0 simulations" in captured.out  # everything came from the persisted evaluations
    assert pumpfdi.load_pump(out).id == "my-pump"
    assert (tmp_path / "rep" / "report.md").is_file()


@pytest.mark.parametrize(
    "args, message",
    [
        (["--data", "nope.parquet"], "--data nope.parquet: no such file"),
        (["--out", "x.json"], "--out x.json: use a .toml file"),
        (["--problem", "nope.toml"], "--problem nope.toml: no such file or shipped problem"),
    ],
)
def test_cli_bad_input_is_one_line(
    args: list[str],
    message: str,
    mini_data: Path,
    mini_problem: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(tmp_path)
    base = {"--data": str(mini_data), "--problem": str(mini_problem), "--out": "out.toml"}
    base.update(dict(zip(args[::2], args[1::2], strict=True)))
    argv = ["calibrate", *[x for kv in base.items() for x in kv], "--quiet"]
    assert main(argv) == 1
    err = capsys.readouterr().err.strip()
    assert err == f"pumpfdi: error: {message}" or (
        err.startswith("pumpfdi: error: ") and message in err
    )
    assert "\n" not in err


def test_cli_data_without_a_needed_channel_is_one_line(
    mini_data: Path, mini_problem: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = read(mini_data)
    cut = pumpfdi.Run(run.data.drop(columns=["torque_shaft_nm"]), run.meta)
    path = cut.to_parquet(tmp_path / "no_torque.parquet")
    code = main(
        [
            "calibrate",
            "--data",
            str(path),
            "--problem",
            str(mini_problem),
            "--out",
            str(tmp_path / "o.toml"),
            "--quiet",
        ]
    )
    err = capsys.readouterr().err.strip()
    assert code == 1
    assert err.startswith("pumpfdi: error: no_torque.parquet: no channel torque_shaft_nm")
    assert "\n" not in err


def test_cli_reads_a_log_through_a_channel_map(
    mini_data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the command layer replays logs (pumpfdi.read_log) and passes Runs in: the mini test as an
    # MCAP log (pumpfdi convert), read back with the shipped pumpfdi-mcap-run map; a problem
    # with one non-influential parameter keeps it short (2 x 6 simulations, nothing fitted)
    from pumpfdi.replay import write_log

    log = tmp_path / "bench.mcap"
    write_log(read(mini_data), log)
    problem = tmp_path / "p.toml"
    problem.write_text(
        """
[problem]
id = "relief-only"
pump = "eha-mbd7"
[[parameters]]
path = "circuit.relief_setting_bar"
lower = 360.0
upper = 400.0
[targets.steady]
min_points = 4
[targets.steady.drain_flow]
[targets.decay]
""",
        encoding="utf-8",
    )
    out = tmp_path / "o.toml"
    argv = ["calibrate", "--data", str(log), "--map", "pumpfdi-mcap-run", "--problem",
            str(problem), "--out", str(out), "--workers", "1"]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    text = capsys.readouterr()
    assert "4 steady points, 1 decay" in text.err
    assert "too little influence" in text.out
    assert pumpfdi.load_pump(out).circuit.relief_setting_pa == NOMINAL.circuit.relief_setting_pa
