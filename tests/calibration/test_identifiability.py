"""Covariance, correlation and the identifiable-subset selection on linear models."""

from __future__ import annotations

import numpy as np
import pytest

from pumpfdi.calibration.identifiability import (
    correlation,
    covariance,
    marginal_std,
    select_identifiable,
)


def test_covariance_is_the_inverse_normal_matrix() -> None:
    rng = np.random.default_rng(3)
    jac = rng.normal(size=(40, 3))
    expected = 2.5 * np.linalg.inv(jac.T @ jac)
    assert np.allclose(covariance(jac, 2.5), expected, rtol=1e-10)
    corr = correlation(expected)
    assert np.allclose(np.diag(corr), 1.0) and np.all(np.abs(corr) <= 1.0 + 1e-12)


def test_null_direction_gives_infinite_variance_only_to_its_parameters() -> None:
    jac = np.column_stack([np.ones(5), np.arange(5.0), np.zeros(5)])
    std = marginal_std(jac)
    assert np.isinf(std[2]) and np.all(np.isfinite(std[:2]))


def test_confidence_intervals_cover_the_truth_95_percent_of_the_time() -> None:
    # linear model y = J theta + noise, sigma known (whitened): the Gauss-Newton interval
    # theta_hat +- 1.96 std must cover theta 95 % of the time (Bates & Watts 1988, ch. 2);
    # 2000 draws: binomial sd of the coverage 0.5 %, tolerance 3 sd = 1.5 %
    rng = np.random.default_rng(7)
    jac = rng.normal(size=(30, 2)) * [3.0, 0.5]
    theta = np.array([1.0, -2.0])
    std = marginal_std(jac)
    hits = 0
    for _ in range(2000):
        y = jac @ theta + rng.normal(size=30)
        est, *_ = np.linalg.lstsq(jac, y, rcond=None)
        hits += int(np.all(np.abs(est - theta) <= 1.96 * std))
    # both parameters inside: about 0.95^2 (the estimates are nearly uncorrelated here)
    corr = correlation(covariance(jac))[0, 1]
    assert abs(corr) < 0.3
    assert hits / 2000 == pytest.approx(0.95**2, abs=0.03)


def test_selection_flags_no_influence_and_collinearity() -> None:
    rng = np.random.default_rng(0)
    base = rng.normal(size=(50, 2))
    jac = np.column_stack(
        [
            base[:, 0] * 10.0,  # well determined
            base[:, 1] * 10.0,  # well determined, independent
            base[:, 0] * 20.0 + 1e-6 * rng.normal(size=50),  # same effect as parameter 0
            np.full(50, 1e-6),  # no effect
        ]
    )
    spans = np.ones(4)
    allowed = np.full(4, 0.05)
    sel = select_identifiable(jac, spans, allowed, ["a", "b", "c", "d"])
    assert sorted(sel.selected) == [1, 2] or sorted(sel.selected) == [0, 1]
    dropped = ({0, 2} - set(sel.selected)).pop()
    partner = "a" if dropped == 2 else "c"
    assert f"not separable from {partner} (sensitivities r = +1.000)" in sel.reasons[dropped]
    assert "too little influence" in sel.reasons[3]
    assert sel.influence[3] == pytest.approx(np.sqrt(50) * 1e-6)


def test_selection_keeps_everything_that_is_determined() -> None:
    jac = np.eye(3) * 100.0
    sel = select_identifiable(jac, np.ones(3), np.full(3, 0.1), ["a", "b", "c"])
    assert sorted(sel.selected) == [0, 1, 2] and sel.reasons == {}
