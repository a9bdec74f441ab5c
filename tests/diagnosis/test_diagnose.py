"""``pumpfdi.diagnose`` and ``pumpfdi diagnose`` on a tiny library (behaviour, keys, errors).

The numbers that matter (false alarms, detection, isolation, severity error) come from the
accuracy benchmark on the shipped library (benchmarks/bench_diagnosis.py); here the library
is tiny and the checks are about behaviour: a clear fault is found and sized, a healthy run is
healthy, the JSON keys are stable, bad input is one line, replayed logs agree with the Run.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest

import pumpfdi
from pumpfdi.cli import main
from pumpfdi.errors import InputError
from pumpfdi.run import Run

pytestmark = pytest.mark.slow  # builds a 42-case library once per session (about a minute)


def test_healthy_run_stays_near_the_healthy_scatter_and_a_fault_far_from_it(tiny) -> None:
    # 24 healthy rows give a threshold but not its tail (an unseen noise seed may land a few
    # sigma out on an indicator whose window moves with the speed noise): here only the
    # orders of magnitude are checked; the benchmark measures the false-alarm rate
    h = pumpfdi.diagnose(tiny.healthy, tiny.lib, options=tiny.options)
    f = pumpfdi.diagnose(tiny.bearing, tiny.lib, options=tiny.options)
    assert h.detection["statistic"] < 3.0 * h.detection["threshold"]
    assert f.detection["statistic"] > 100.0 * f.detection["threshold"]
    assert h.detection["p_not_healthy"] < 0.5 < f.detection["p_not_healthy"]
    assert abs(h.conditions["temp_k"] - 323.15) < 0.5  # the sensor's mean, 0.5 K tolerance
    if h.state == "healthy":
        assert h.candidates == ()


def test_bearing_fault_is_isolated_and_sized(tiny) -> None:
    d = pumpfdi.diagnose(tiny.bearing, tiny.lib, options=tiny.options)
    assert d.state == "faulty"
    top = d.top
    assert top is not None and top.fault == "bearing_degradation"
    assert top.probability > 0.5
    lo, hi = top.severity_interval
    # the library holds 0.5 and 1.0 only: a 0.8 run must land between them, the interval
    # (90 % conformal, from 4 rows per fault here) must hold it
    assert 0.5 <= top.severity <= 1.0 and lo <= 0.8 <= hi
    assert d.drivers and any("torque" in x["feature"] for x in d.drivers[:3])
    assert d.nearest and d.nearest[0]["fault"] == "bearing_degradation"


def test_json_form_has_the_documented_stable_keys(tiny) -> None:
    d = pumpfdi.diagnose(tiny.bearing, tiny.lib, options=tiny.options).to_dict()
    keys = ("state", "candidates", "ambiguity", "detection", "novelty", "conditions", "residuals",
            "drivers", "nearest", "ekf", "skipped", "notes", "provenance",
            "detection_limits")  # fmt: skip
    for key in keys:
        assert key in d
    assert set(d["candidates"][0]) == {"fault", "probability", "severity", "severity_interval"}
    probs = [c["probability"] for c in d["candidates"]]
    assert probs == sorted(probs, reverse=True)
    prov = d["provenance"]
    assert prov["model_version"] and prov["indicators_version"] and len(prov["library_hash"]) == 16
    json.dumps(d, allow_nan=False)  # strict JSON: no NaN left


def test_detection_limits_follow_the_signatures_strength(tiny) -> None:
    """Per fault, the severity from which the check tells it from health (the GLR of its own
    noise-free signature against the threshold), and only weak faults reported."""
    from pumpfdi.diagnosis.api import fitted
    from pumpfdi.signatures.library import open_library

    model = fitted(open_library(tiny.lib), tiny.options)
    limits = model.detection_limits(model.submodel(tuple(model.features_)))
    singles = {lb for lb in model.labels_ if lb != "healthy" and "+" not in lb}
    assert set(limits) == singles and "distribution_plate_wear" in singles
    # distribution-plate wear moves the decay and the drain flow by tens of healthy sigmas
    # already at severity 0.2 (docs/diagnosis.md): detected below the tiny library's 0.5
    assert limits["distribution_plate_wear"] < 0.5
    h = pumpfdi.diagnose(tiny.healthy, tiny.lib, options=tiny.options)
    assert all(not v < 0.2 for v in h.detection_limits.values())  # LIMIT_REPORTED
    assert set(h.detection_limits) == {f for f, v in limits.items() if not v < 0.2}


def test_missing_channel_diagnoses_with_what_is_there(tiny) -> None:
    data = tiny.bearing.data.drop(columns=["torque_shaft_nm"])
    run = Run(data, dict(tiny.bearing.meta))
    d = pumpfdi.diagnose(run, tiny.lib, options=tiny.options)
    assert any("torque" in k for k in d.skipped)  # the torque indicators are listed as skipped
    assert all(v == "the run lacks a channel it needs" for v in d.skipped.values())
    assert all("torque" not in f for f in d.detection["features"])


def _synthetic_library(n_cond: int = 10, seeds: int = 10) -> pd.DataFrame:
    """Rows of a library with the temperature as condition: a drain flow that falls with
    temperature like a viscosity (log-linear) and a torque loss; one fault moves each."""
    rng = np.random.default_rng(0)
    rows = []
    for c in range(n_cond):
        temp = 303.15 + 50.0 * c / (n_cond - 1)
        for fault, sev in [("", 0.0)] * seeds + [("a", 0.5), ("a", 1.0), ("b", 0.5), ("b", 1.0)]:
            q = 1e-6 * np.exp(-0.03 * (temp - 303.15)) * (1 + 0.02 * rng.standard_normal())
            tl = 0.05 + 1e-3 * rng.standard_normal()
            q *= 1.0 + (0.5 * sev if fault == "a" else 0.0)
            tl += 0.02 * sev if fault == "b" else 0.0
            rows.append({"fault_1": fault, "severity_1": sev, "fault_2": "", "severity_2": np.nan,
                         "condition_id": f"c{c}", "temp_mean_k": temp, "q_drain_mean_m3_s": q,
                         "torque_loss_n_m": tl, "unavailable": ""})  # fmt: skip
    return pd.DataFrame(rows)


def test_run_without_its_condition_channels_is_one_line() -> None:
    from pumpfdi.diagnosis import Diagnoser
    from pumpfdi.diagnosis.api import diagnose_row

    model = Diagnoser(false_alarm_rate=0.05, novelty_rate=0.1).fit(_synthetic_library())
    assert model.conditions_ == ["temp_mean_k"] and model.out_of_condition_
    row = pd.Series({"temp_mean_k": np.nan, "q_drain_mean_m3_s": 1e-6, "torque_loss_n_m": 0.05})
    with pytest.raises(InputError, match="no operating condition temp_mean_k"):
        diagnose_row(model, row)
    # and at a temperature between the library's: a 50 % drain-flow increase is fault "a"
    ok = pd.Series({"temp_mean_k": 330.0, "torque_loss_n_m": 0.05, "unavailable": "",
                    "q_drain_mean_m3_s": 1.5e-6 * np.exp(-0.03 * (330.0 - 303.15))})  # fmt: skip
    d = diagnose_row(model, ok)
    assert d.state == "faulty" and d.top.fault == "a"


def _copy_with_manifest(tiny, tmp_path: Path, **changes) -> Path:
    dst = tmp_path / "lib"
    shutil.copytree(tiny.lib, dst)
    man = json.loads((dst / "manifest.json").read_text())
    for key, value in changes.items():
        if key == "indicators":
            man["indicator_definitions"]["version"] = value
        else:
            man[key] = value
    (dst / "manifest.json").write_text(json.dumps(man))
    return dst


def test_library_of_another_pump_is_refused(tiny, tmp_path: Path) -> None:
    lib = _copy_with_manifest(tiny, tmp_path, pump_id="swash-10")
    with pytest.raises(InputError, match=r"library built for pump 'swash-10'.*eha-mbd7"):
        pumpfdi.diagnose(tiny.healthy, lib, options=tiny.options)


def test_library_of_other_indicator_versions_is_refused(tiny, tmp_path: Path) -> None:
    lib = _copy_with_manifest(tiny, tmp_path, indicators="2.0.0")
    with pytest.raises(InputError, match=r"built with indicators 2\.0\.0"):
        pumpfdi.diagnose(tiny.healthy, lib, options=tiny.options)
    lib2 = _copy_with_manifest(tiny, tmp_path / "b", features={"conditions": "conditions/0.1"})
    with pytest.raises(InputError, match=r"feature block 'conditions' is version conditions/0\.1"):
        pumpfdi.diagnose(tiny.healthy, lib2, options=tiny.options)


@pytest.mark.parametrize("suffix", [".mcap", ".blf"])
def test_replayed_log_is_diagnosed_like_the_run(tiny, tmp_path: Path, suffix: str) -> None:
    from pumpfdi.commands.diagnose import load_input
    from pumpfdi.replay import write_log

    log = tmp_path / f"bearing{suffix}"
    write_log(tiny.bearing, log)
    replayed = load_input(str(log))
    a = pumpfdi.diagnose(tiny.bearing, tiny.lib, options=tiny.options)
    b = pumpfdi.diagnose(replayed, tiny.lib, pump="eha-mbd7", options=tiny.options)
    assert (b.state, b.top.fault) == (a.state, a.top.fault)
    # CAN quantises each signal to its DBC resolution: the probabilities move a little
    assert abs(b.top.probability - a.top.probability) < 0.15
    assert abs(b.top.severity - a.top.severity) < 0.15


def test_cli_summary_json_report_and_jsonl(tiny, tmp_path: Path, capsys) -> None:
    run_file = tmp_path / "bearing.parquet"
    tiny.bearing.to_parquet(run_file)
    common = ["--library", str(tiny.lib), "--false-alarm-rate", "0.05", "--novelty-rate", "0.1"]
    assert main(["diagnose", str(run_file), *common]) == 0
    out = capsys.readouterr().out
    assert "FAULTY" in out and "bearing_degradation" in out
    assert main(["diagnose", str(run_file), *common, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["state"] == "faulty"
    assert main(["diagnose", str(run_file), *common, "--report", str(tmp_path / "rep")]) == 0
    html = (tmp_path / "rep" / "index.html").read_text()
    assert "Diagnosis: faulty" in html and "data:image/png;base64" in html
    bad = tmp_path / "broken.parquet"
    bad.write_bytes(b"not parquet")
    healthy_file = tmp_path / "healthy.parquet"
    tiny.healthy.to_parquet(healthy_file)
    out_jsonl = tmp_path / "fleet.jsonl"
    code = main(["diagnose", str(run_file), str(bad), str(healthy_file), *common,
                 "--jsonl", str(out_jsonl), "--workers", "1"])  # fmt: skip
    assert code == 0
    lines = [json.loads(x) for x in out_jsonl.read_text().splitlines()]
    by_input = {Path(x["input"]).name: x for x in lines}
    assert by_input["bearing.parquet"]["state"] == "faulty"
    assert by_input["healthy.parquet"]["state"] in ("healthy", "unknown", "faulty")
    assert "error" in by_input["broken.parquet"]  # recorded and skipped
    assert "1 failed" in capsys.readouterr().out


def test_cli_bad_input_is_one_line(tiny, tmp_path: Path, capsys) -> None:
    assert main(["diagnose", str(tmp_path / "nope.parquet"), "--library", str(tiny.lib)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no such file" in err[0]
    assert main(["diagnose", "a.parquet", "b.parquet"]) == 1
    assert "--jsonl" in capsys.readouterr().err


def test_labelled_measured_runs_join_the_library(tiny, tmp_path: Path, capsys) -> None:
    lib = tmp_path / "lib"
    shutil.copytree(tiny.lib, lib)
    runs = tmp_path / "runs"
    runs.mkdir()
    tiny.healthy.to_parquet(runs / "h.parquet")
    tiny.bearing.to_parquet(runs / "b.parquet")
    labels = tmp_path / "labels.csv"
    labels.write_text("file,fault_1,severity_1\nh.parquet,,\nb.parquet,bearing_degradation,0.8\n")
    args = ["signatures", "build", "--from-runs", str(runs), "--labels", str(labels),
            "--out", str(lib)]  # fmt: skip
    assert main(args) == 0
    assert "2 measured runs added" in capsys.readouterr().out
    assert main(args) == 0  # the same runs again: nothing added
    assert "0 measured runs added, 2 already there" in capsys.readouterr().out
    t = pumpfdi.open_library(lib).table
    measured = t[t["source"] == "measured"]
    assert sorted(measured["fault_mode"]) == ["bearing_degradation", "nominal"]
    assert np.isfinite(measured["cond_charge_pa"]).all()  # feature hooks ran on them too
    bad = tmp_path / "bad.csv"
    bad.write_text("file,fault_1,severity_1\nh.parquet,no_such_fault,0.5\n")
    assert main([*args[:5], str(bad), *args[6:]]) == 1
    assert "line 2: fault_1 'no_such_fault' is not a known fault" in capsys.readouterr().err
    # the labelled rows serve a diagnosis like the simulated ones
    d = pumpfdi.diagnose(tiny.bearing, lib, options=tiny.options)
    assert d.top is not None and d.top.fault == "bearing_degradation"
    assert pd.Series([n["case_key"] for n in d.nearest]).str.startswith("m").any()


def _tiny_with(tiny: Any, tmp_path: Path, **design: Any) -> tuple[Any, Any]:
    """The tiny library copied and resumed with design keys added (its grid cases are
    kept): the opened library and the build report."""
    from pumpfdi.diagnosis.features import feature_blocks
    from pumpfdi.signatures.build import build_library
    from pumpfdi.signatures.sweep import SweepDesign

    lib = tmp_path / "lib"
    shutil.copytree(tiny.lib, lib)
    base = SweepDesign.from_dict(pumpfdi.open_library(tiny.lib).manifest["design"])
    more = SweepDesign.from_dict({**base.to_dict(), **design})
    report = build_library(more, lib, workers=2, progress=False, feature_hooks=feature_blocks())
    return pumpfdi.open_library(lib), report


def test_calibration_runs_set_the_detector_and_nothing_else(tiny, tmp_path: Path) -> None:
    # a design's `calibration_healthy` runs (healthy, between the grid points) set only the
    # detector: its covariance and conformal threshold come from their residuals, and the
    # surrogate, classifier and severity fits see the grid rows alone
    from pumpfdi.diagnosis.api import fitted
    from pumpfdi.diagnosis.diagnoser import HEALTHY, calibration_rows, row_labels

    library, report = _tiny_with(tiny, tmp_path, calibration_healthy=19)
    assert report.complete and report.ran == 19  # the grid's 42 cases were not run again
    t = library.table
    cal = calibration_rows(t, row_labels(t))
    assert cal.sum() == 19 and (row_labels(t)[cal] == HEALTHY).all()
    m = fitted(library, tiny.options)
    assert m.z_calibration_ is not None and m.z_calibration_.shape == (19, len(m.candidates_))
    assert len(m.table_) == len(t) - 19
    models = m.submodel(tuple(m.features_))
    det = models.detector
    idx = [m.candidates_.index(c) for c in models.columns]
    stats = det.statistic(np.nan_to_num(m.z_calibration_[:, idx], nan=0.0))
    # the threshold is the conformal 95 % quantile of the calibration runs' statistics (of
    # 19 rows: the largest), not of the grid's out-of-condition ones
    assert det.oof_scores_.size == 19 and det.threshold_ == pytest.approx(stats.max())
    # orders of magnitude only, as in the first test (19 rows do not pin the tail)
    h = pumpfdi.diagnose(tiny.healthy, library, options=tiny.options)
    f = pumpfdi.diagnose(tiny.bearing, library, options=tiny.options)
    assert h.detection["statistic"] < 3.0 * h.detection["threshold"]
    assert f.detection["statistic"] > 100.0 * f.detection["threshold"]
    assert f.state == "faulty"


def test_faulty_calibration_runs_set_the_novelty_threshold_and_nothing_else(
    tiny, tmp_path: Path
) -> None:
    # a design's `calibration_faulty` runs (known faults between the grid's severities) set
    # only the novelty's conformal threshold: the curves, classifier, severity fits and the
    # detector see the grid rows alone
    from pumpfdi.diagnosis.api import fitted
    from pumpfdi.diagnosis.diagnoser import HEALTHY, faulty_calibration_rows, row_labels

    library, report = _tiny_with(tiny, tmp_path, calibration_faulty=9)
    assert report.complete and report.ran == 9  # the grid's 42 cases were not run again
    t = library.table
    cal = faulty_calibration_rows(t, row_labels(t))
    assert cal.sum() == 9 and (row_labels(t)[cal] != HEALTHY).all()
    m = fitted(library, tiny.options)
    plain = fitted(pumpfdi.open_library(tiny.lib), tiny.options)
    assert m.z_cal_faulty_ is not None and m.z_cal_faulty_.shape == (9, len(m.candidates_))
    assert len(m.table_) == len(t) - 9
    models, before = m.submodel(tuple(m.features_)), plain.submodel(tuple(plain.features_))
    nov = models.novelty
    idx = [m.candidates_.index(c) for c in models.columns]
    scores = nov.novelty_score(np.hstack([m.z_cal_faulty_[:, idx], m.cond_cal_faulty_]))
    # the conformal 90 % quantile of 9 calibration rows is their largest score
    assert nov.calibration_scores_.size == 9 and nov.threshold_ == pytest.approx(scores.max())
    assert nov.threshold_ != pytest.approx(before.novelty.threshold_)
    np.testing.assert_allclose(nov.curves_[0][0], before.novelty.curves_[0][0])  # same curves
    assert models.detector.threshold_ == pytest.approx(before.detector.threshold_)


def test_pair_prior_weighs_each_pair_class_against_a_single_fault_class() -> None:
    # the isolation's row weights: a pair class's rows together weigh pair_prior x the mean
    # row count of a single-fault class, whatever the library's design gave it
    from pumpfdi.diagnosis.api import DiagnosisOptions
    from pumpfdi.diagnosis.diagnoser import Diagnoser
    from pumpfdi.errors import ConfigError

    labels = np.array(["healthy"] * 5 + ["a"] * 8 + ["b"] * 12 + ["a+b"] * 4 + ["a+c"] * 20)
    w = Diagnoser(pair_prior=0.35)._class_weights(labels)
    assert np.all(w[labels == "healthy"] == 1.0) and np.all(w[labels == "a"] == 1.0)
    for pair in ("a+b", "a+c"):  # mean single class: (8 + 12) / 2 = 10 rows
        assert w[labels == pair].sum() == pytest.approx(0.35 * 10.0)
    assert np.all(Diagnoser()._class_weights(labels[:25]) == 1.0)  # no pairs: unweighted
    with pytest.raises(ConfigError, match="pair_prior"):
        DiagnosisOptions(pair_prior=0.0)
