"""estimate_health: the output contract, missing channels, bad input, features."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pumpfdi.diagnosis.estimate import HealthEstimate, estimate_health, health_features
from pumpfdi.diagnosis.health import HEALTH_NAMES, PARAMETER_NAMES
from pumpfdi.errors import ConfigError
from pumpfdi.params import ParameterSet
from pumpfdi.run import Run


@pytest.fixture(scope="module")
def nominal(preflight_run: Run, pump: ParameterSet) -> HealthEstimate:
    return estimate_health(preflight_run, pump)


def test_contract_keys_and_types(nominal: HealthEstimate) -> None:
    assert set(PARAMETER_NAMES) <= set(nominal.estimates)
    assert set(nominal.estimates) == set(nominal.sigmas)
    assert all(isinstance(v, float) for v in nominal.estimates.values())
    assert nominal.diverged is False and nominal.reason is None
    d = nominal.to_dict()
    json.dumps(d)  # JSON-ready
    assert {"estimates", "sigmas", "diverged", "reason", "nis", "provenance"} <= set(d)
    assert len(d["trajectory"]["t_s"]) == nominal.trajectory.t_s.size


def test_nominal_run_is_consistent(nominal: HealthEstimate) -> None:
    # a healthy pump with the sensors the filter was told about: the mean NIS per dof stays
    # below its chi-square upper bound (the filter is conservative by design: its process
    # noise lets the pressure states follow their sensors, EkfSettings.flow_noise_m3_s, so
    # measured about 0.3-0.4 on the tuning runs, docs/validation.md)
    assert 0.1 < nominal.nis.mean_per_dof < nominal.nis.bounds_per_dof[1]
    for name in ("drain_a_conductance_m3_s_pa", "drain_b_conductance_m3_s_pa"):
        rel = nominal.estimates[name] / nominal.nominal[name] - 1.0
        assert abs(rel) < 0.15, (name, rel)  # issue 8: within 15 % of the equivalent


def test_features_are_relative_to_nominal(nominal: HealthEstimate) -> None:
    f = health_features(nominal)
    assert {f"ekf_{n}" for n in HEALTH_NAMES} <= set(f)
    assert f["ekf_diverged"] == 0.0
    # healthy pump: drain conductance features near 0 (relative change)
    assert abs(f["ekf_drain_a_conductance_m3_s_pa"]) < 0.15


def test_missing_channels_are_listed_not_faked(preflight_run: Run, pump: ParameterSet) -> None:
    data = preflight_run.data.drop(columns=["q_a_m3_s", "q_b_m3_s", "torque_shaft_nm"])
    est = estimate_health(Run(data, preflight_run.meta), pump)
    assert est.channels_skipped["q_a_m3_s"] == "not in the run"
    assert "torque_shaft_nm" not in est.channels_used
    assert not est.diverged


def test_nan_samples_are_skipped(preflight_run: Run, pump: ParameterSet) -> None:
    data = preflight_run.data.copy()
    data.loc[1000:3000, "p_a_pa"] = np.nan
    est = estimate_health(Run(data, preflight_run.meta), pump)
    assert est.samples_skipped["p_a_pa"] == 2001
    assert not est.diverged


def test_no_speed_is_one_clear_error(preflight_run: Run, pump: ParameterSet) -> None:
    data = preflight_run.data.drop(columns=["shaft_speed_rad_s"])
    with pytest.raises(ConfigError, match="shaft_speed_rad_s"):
        estimate_health(Run(data, preflight_run.meta), pump)


def test_unsupported_load_is_one_clear_error(preflight_run: Run, pump: ParameterSet) -> None:
    with pytest.raises(ConfigError, match="actuator"):
        estimate_health(preflight_run, pump, load="actuator")


def test_wrong_data_diverges_with_a_reason(preflight_run: Run, pump: ParameterSet) -> None:
    # a channel map that swapped the two port pressures: the model cannot fit it
    data = preflight_run.data.copy()
    data["p_a_pa"], data["p_b_pa"] = data["p_b_pa"].to_numpy(), data["p_a_pa"].to_numpy()
    est = estimate_health(Run(data, preflight_run.meta), pump)
    assert est.diverged
    assert est.reason is not None and "\n" not in est.reason  # one line (NIS or a failure)
    assert all(math.isnan(v) for k, v in health_features(est).items() if k.endswith("_pa"))
