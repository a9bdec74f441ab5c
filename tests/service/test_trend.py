"""Drift fits and prognoses (pumpfdi.service.trend): known laws, honest refusals, coverage."""

from __future__ import annotations

import numpy as np
import pytest

from pumpfdi.errors import ConfigError
from pumpfdi.service.trend import fit_drift

U = np.arange(1.0, 13.0)  # 12 flights


def test_linear_exact_path_gives_the_crossing():
    # y = 0.1 + 0.04 u reaches 1 at u = 22.5: 10.5 flights after the last point (u = 12);
    # a noise-free path leaves no parameter uncertainty: the interval collapses on it
    y = 0.1 + 0.04 * U
    p = fit_drift(U, y + 1e-9 * np.sin(U), "linear", 1.0)
    assert p.status == "ok"
    assert p.remaining == pytest.approx(10.5, abs=1e-5)
    assert p.interval[0] == pytest.approx(10.5, abs=1e-3)
    assert p.interval[1] == pytest.approx(10.5, abs=1e-3)
    assert p.level == pytest.approx(0.58, abs=1e-6)  # 0.1 + 0.04 * 12


def test_exponential_law_is_fitted_in_log_space():
    # y = 0.05 exp(0.15 u) reaches 1 at u = ln(20) / 0.15 = 19.97
    y = 0.05 * np.exp(0.15 * U) * (1 + 1e-9 * np.cos(U))
    p = fit_drift(U, y, "exponential", 1.0)
    assert p.status == "ok"
    assert p.remaining == pytest.approx(np.log(20.0) / 0.15 - 12.0, rel=1e-5)
    assert p.params["rate"] == pytest.approx(0.15, rel=1e-6)


def test_exponential_leaves_out_non_positive_points_and_says_so():
    y = 0.05 * np.exp(0.15 * U)
    y[:3] = 0.0
    p = fit_drift(U, y, "exponential", 1.0)
    assert p.n_points == 9 and p.params["left_out_nonpositive"] == 3
    few = fit_drift(U[:6], np.r_[0.0, 0.0, 0.0, y[3:6]], "exponential", 1.0)
    assert few.status == "too_few" and "3 non-positive left out" in few.message


@pytest.mark.parametrize(
    ("law", "sigma"),
    [("linear", 0.03), ("linear", 0.1), ("exponential", 0.03), ("exponential", 0.2)],
)
def test_interval_covers_the_true_crossing_at_its_coverage(law, sigma):
    # 300 simulated histories with known drift and Gaussian noise (multiplicative for the
    # exponential law): the 90 % interval must cover the true crossing in 90 % of them.
    # Binomial standard error of a 0.9 rate over 300 trials: 0.017; +-0.05 is 2.9 of them.
    hits = 0
    for seed in range(300):
        rng = np.random.default_rng(seed)
        if law == "linear":
            y = 0.1 + 0.04 * U + rng.normal(0.0, sigma, U.size)
            true = (1.0 - 0.1) / 0.04 - U[-1]
        else:
            y = 0.05 * np.exp(0.15 * U) * np.exp(rng.normal(0.0, sigma, U.size))
            true = np.log(1.0 / 0.05) / 0.15 - U[-1]
        p = fit_drift(U, y, law, 1.0, coverage=0.9, seed=seed)
        assert p.status == "ok", p.message
        hits += p.interval[0] <= true <= p.interval[1]
    assert abs(hits / 300 - 0.9) <= 0.05


def test_too_few_points_are_said_not_extrapolated():
    p = fit_drift([1, 2, 3, 4], [0.1, 0.2, 0.3, 0.4], "linear", 1.0)
    assert p.status == "too_few" and p.remaining is None and "needs 5" in p.message
    same_usage = fit_drift([3] * 6, np.linspace(0.1, 0.5, 6), "linear", 1.0)
    assert same_usage.status == "too_few"


def test_noise_without_drift_is_too_noisy():
    rng = np.random.default_rng(1)
    y = 0.3 + rng.normal(0.0, 0.05, U.size)  # no drift at all
    p = fit_drift(U, y, "linear", 1.0)
    assert p.status in ("too_noisy", "no_drift") and p.remaining is None
    assert "no time to threshold" in p.message


def test_a_weak_drift_in_heavy_noise_is_too_noisy_not_a_number():
    rng = np.random.default_rng(4)
    y = 0.1 + 0.005 * U + rng.normal(0.0, 0.2, U.size)  # slope 0.005 +- ~0.016
    p = fit_drift(U, y, "linear", 1.0)
    assert p.status == "too_noisy"


def test_improving_index_gives_no_drift():
    y = 0.8 - 0.03 * U
    p = fit_drift(U, y + 1e-6 * np.sin(U), "linear", 1.0)
    assert p.status == "no_drift" and "does not move toward" in p.message


def test_past_threshold_is_reached():
    p = fit_drift(U, 0.5 + 0.1 * U, "linear", 1.0)
    assert p.status == "reached" and p.remaining == 0.0


def test_falling_index_with_a_lower_threshold():
    # an efficiency-like index falls from 0.95 by 0.01 per flight to 0.80: 15 flights from u=0
    y = 0.95 - 0.01 * U
    p = fit_drift(U, y + 1e-9 * np.sin(U), "linear", 0.80)
    assert p.status == "ok"
    assert p.remaining == pytest.approx(15.0 - 12.0, abs=1e-4)


def test_step_law_detects_the_step_and_predicts_no_crossing():
    rng = np.random.default_rng(2)
    y = np.where(U < 7, 0.1, 0.5) + rng.normal(0.0, 0.02, U.size)
    p = fit_drift(U, y, "step", 1.0)
    assert p.status == "step_holds" and p.params["step_at"] == 7.0
    assert p.params["level_after"] == pytest.approx(0.5, abs=0.03)  # 3 sigma / sqrt(6)
    reached = fit_drift(U, np.where(U < 7, 0.1, 1.2), "step", 1.0)
    assert reached.status == "reached"
    flat = fit_drift(U, 0.2 + rng.normal(0.0, 0.02, U.size), "step", 1.0)
    assert flat.status == "no_drift" and "no step" in flat.message


def test_step_detection_on_noise_keeps_its_false_step_rate():
    # no step: the permutation test calls one in at most 1 - coverage = 10 % of histories
    # (binomial standard error over 200 trials 0.021: 0.10 + 0.06 is 2.9 of them)
    steps = sum(
        fit_drift(U, np.random.default_rng(s).normal(0.3, 0.05, U.size), "step", 1.0).status
        != "no_drift"
        for s in range(200)
    )
    assert steps / 200 <= 0.16


def test_without_threshold_the_trend_is_fitted_only():
    p = fit_drift(U, 0.1 + 0.04 * U, "linear", None)
    assert p.status == "ok" and p.remaining is None
    assert p.params["rate"] == pytest.approx(0.04)


def test_time_axis_on_an_absolute_clock_is_well_conditioned():
    t = 1.8e9 + 86400.0 * U  # one check a day, Unix seconds
    p = fit_drift(t, 0.1 + 0.04 * U + 1e-9 * np.sin(U), "linear", 1.0, axis="time_s")
    assert p.remaining == pytest.approx(10.5 * 86400.0, rel=1e-5)


def test_bad_law_and_coverage_are_one_line_errors():
    with pytest.raises(ConfigError, match="unknown drift law 'quadratic'"):
        fit_drift(U, U, "quadratic", 1.0)
    with pytest.raises(ConfigError, match="coverage"):
        fit_drift(U, U, "linear", 1.0, coverage=1.5)


def test_to_dict_is_json_ready():
    import json

    rng = np.random.default_rng(3)
    p = fit_drift(U, 0.1 + 0.002 * U + rng.normal(0.0, 0.05, U.size), "linear", 1.0)
    json.dumps(p.to_dict(), allow_nan=False)
