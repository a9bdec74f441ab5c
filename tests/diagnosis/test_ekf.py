"""The EKF: constructor checks, immutable records, a linear model against filterpy's linear
KalmanFilter, skipped channels, NIS consistency."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter

from pumpfdi.diagnosis.ekf import Belief, ExtendedKalmanFilter, nis_summary
from pumpfdi.errors import ConfigError


class Linear:
    """x_{k+1} = F x_k + B (u0 + u1)/2 dt, z = H x (a constant-velocity tracker with a drift)."""

    measurement_names = ("pos", "vel")
    n_states = 3

    def __init__(self, dt: float) -> None:
        self.F = np.array([[1.0, dt, 0.5 * dt * dt], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
        self.H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

    def transition(self, x, u0, u1, dt):  # type: ignore[no-untyped-def]
        return self.F @ x, self.F.copy()

    def measurement(self, x, u):  # type: ignore[no-untyped-def]
        return self.H @ x, self.H.copy()


def test_linear_model_equals_filterpy_kalman_filter() -> None:
    # STYLE.md 8: an EKF on a linear model is the linear KF (same numbers to round-off)
    dt = 0.1
    model = Linear(dt)
    qrate = np.diag([1e-4, 1e-3, 1e-2])
    r = np.array([[0.5, 0.1], [0.1, 0.3]])
    ekf = ExtendedKalmanFilter(model, qrate, r)
    kf = KalmanFilter(dim_x=3, dim_z=2)
    kf.F, kf.H, kf.Q, kf.R = model.F, model.H, qrate * dt, r
    kf.x = np.array([[0.0], [1.0], [0.0]])
    kf.P = np.eye(3) * 4.0
    b = Belief.of(0.0, kf.x.ravel(), kf.P)
    rng = np.random.default_rng(3)
    for k in range(60):
        z = np.array([k * dt, 1.0]) + rng.normal(0.0, 0.5, 2)
        kf.predict()
        b = ekf.predict(b, np.zeros(0), np.zeros(0), dt).posterior
        kf.update(z)
        step = ekf.update(b, z, np.zeros(0))
        b = step.posterior
        np.testing.assert_allclose(b.x, kf.x.ravel(), rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(b.P, kf.P, rtol=1e-9, atol=1e-14)
        np.testing.assert_allclose(step.innovation, kf.y.ravel(), rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(step.S, kf.S, rtol=1e-10)


def test_constructor_checks_shapes_at_once() -> None:
    m = Linear(0.1)
    with pytest.raises(ConfigError, match="Q: must be 3 x 3"):
        ExtendedKalmanFilter(m, np.eye(2), np.eye(2))
    with pytest.raises(ConfigError, match="R: must be 2 x 2"):
        ExtendedKalmanFilter(m, np.eye(3), np.eye(3))
    with pytest.raises(ConfigError, match="symmetric"):
        ExtendedKalmanFilter(m, np.eye(3), np.array([[1.0, 0.5], [0.0, 1.0]]))
    with pytest.raises(ConfigError, match="positive semi-definite"):
        ExtendedKalmanFilter(m, -np.eye(3), np.eye(2))
    with pytest.raises(ConfigError, match="R_floor"):
        ExtendedKalmanFilter(m, np.eye(3), np.eye(2), R_floor=[1.0])


def test_records_are_immutable_and_filter_holds_no_estimate() -> None:
    ekf = ExtendedKalmanFilter(Linear(0.1), np.eye(3) * 1e-3, np.eye(2))
    b0 = Belief.of(0.0, [0.0, 1.0, 0.0], np.eye(3))
    step = ekf.update(ekf.predict(b0, np.zeros(0), np.zeros(0), 0.1).posterior, [0.1, 1.0],
                      np.zeros(0))  # fmt: skip
    with pytest.raises(dataclasses.FrozenInstanceError):
        step.nis = 0.0  # type: ignore[misc]
    for arr in (step.posterior.x, step.posterior.P, step.innovation, step.S, ekf.Q, ekf.R):
        assert not arr.flags.writeable
    assert np.array_equal(b0.x, [0.0, 1.0, 0.0])  # the input belief is untouched
    assert not hasattr(ekf, "x") and not hasattr(ekf, "P")


def test_missing_channel_is_skipped_not_filled() -> None:
    ekf = ExtendedKalmanFilter(Linear(0.1), np.eye(3) * 1e-3, np.diag([0.5, 0.3]))
    b = Belief.of(0.0, [0.0, 1.0, 0.0], np.eye(3))
    step = ekf.update(b, [np.nan, 1.2], np.zeros(0))
    assert step.channels == ("vel",) and step.dof == 1

    # the same as a filter that only has the velocity channel
    class VelOnly(Linear):
        measurement_names = ("vel",)

        def measurement(self, x, u):  # type: ignore[no-untyped-def]
            return x[1:2].copy(), np.array([[0.0, 1.0, 0.0]])

    ref = ExtendedKalmanFilter(VelOnly(0.1), np.eye(3) * 1e-3, np.array([[0.3]]))
    r2 = ref.update(b, [1.2], np.zeros(0))
    np.testing.assert_allclose(step.posterior.x, r2.posterior.x, rtol=1e-12)
    np.testing.assert_allclose(step.posterior.P, r2.posterior.P, rtol=1e-12)
    empty = ekf.update(b, [np.nan, np.nan], np.zeros(0))
    assert empty.posterior is b and empty.dof == 0


def test_covariance_stays_symmetric() -> None:
    ekf = ExtendedKalmanFilter(Linear(0.1), np.eye(3) * 1e-6, np.eye(2) * 1e-8)
    b = Belief.of(0.0, [0.0, 1.0, 0.0], np.diag([1e6, 1e-6, 1.0]))  # badly conditioned
    for k in range(200):
        b = ekf.predict(b, np.zeros(0), np.zeros(0), 0.1).posterior
        b = ekf.update(b, [0.1 * k, 1.0], np.zeros(0)).posterior
    assert np.array_equal(b.P, b.P.T)
    assert np.all(np.linalg.eigvalsh(b.P) > 0)


def test_nis_of_a_consistent_filter_is_inside_its_chi_square_bounds() -> None:
    # simulate the model itself: then the filter is consistent by construction (Bar-Shalom
    # 2001 sec. 5.4); 99 % two-sided bounds on the run mean, so this fails 1 % of the seeds
    dt, model = 0.1, Linear(0.1)
    q = np.diag([1e-4, 1e-3, 1e-2])
    r = np.diag([0.2, 0.1])
    ekf = ExtendedKalmanFilter(model, q, r)
    rng = np.random.default_rng(7)
    x = np.array([0.0, 1.0, 0.0])
    b = Belief.of(0.0, x, np.eye(3) * 1e-6)
    nis, dof, ts = [], [], []
    for k in range(500):
        x = model.F @ x + rng.multivariate_normal(np.zeros(3), q * dt)
        z = model.H @ x + rng.multivariate_normal(np.zeros(2), r)
        b = ekf.predict(b, np.zeros(0), np.zeros(0), dt).posterior
        step = ekf.update(b, z, np.zeros(0))
        b = step.posterior
        nis.append(step.nis)
        dof.append(step.dof)
        ts.append(k * dt)
    s = nis_summary(nis, dof, ts, alpha=0.01)
    assert s.bounds_per_dof[0] < s.mean_per_dof < s.bounds_per_dof[1]
    assert s.fraction_high < 0.03  # 0.5 % expected per update above the 99.5 % quantile
