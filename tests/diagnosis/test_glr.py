"""The structured-residual statistics: GLR detection along known signatures, the severity
along a curve, and the paired-noise re-draw of the library's faulty rows.

Synthetic residuals with known answers (no simulation): unit-variance Gaussian healthy noise
in ``P`` residuals, a fault along a known direction.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from pumpfdi.diagnosis import CurveSeverity, SignatureGLR
from pumpfdi.diagnosis.detect import conformal_threshold
from pumpfdi.diagnosis.diagnoser import transplant_noise

P = 30  # residuals, as many as the shipped library selects (25 of 27)
LEVELS = (0.2, 0.45, 0.7, 1.0)  # the shipped library's severity levels


def _library(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Noise-free signature rows of one fault ("f"), linear in severity, 30 per level."""
    sev = np.repeat(LEVELS, 30)
    return np.outer(sev, direction), np.full(sev.size, "f"), sev


def test_glr_detects_a_known_direction_the_omnibus_chi2_misses_at_the_same_rate() -> None:
    rng = np.random.default_rng(8)
    # the fault moves 3 of 30 residuals by 2 healthy sigmas at severity 0.5 (4 at severity 1)
    d = np.zeros(P)
    d[:3] = 4.0
    x, y, s = _library(d)
    healthy_cal = rng.standard_normal((1000, P))
    glr = SignatureGLR(false_alarm_rate=0.01).fit(x, y, severity=s, healthy=healthy_cal)
    omni_thr = conformal_threshold(np.sum(healthy_cal**2, axis=1), 0.01)
    fresh_healthy = rng.standard_normal((4000, P))
    faulty = rng.standard_normal((2000, P)) + 0.5 * d  # ||d(0.5)||^2 = 12
    glr_far = np.mean(glr.predict(fresh_healthy) == -1)
    omni_far = np.mean(np.sum(fresh_healthy**2, axis=1) > omni_thr)
    glr_det = np.mean(glr.predict(faulty) == -1)
    omni_det = np.mean(np.sum(faulty**2, axis=1) > omni_thr)
    # both hold the 1 % rate on fresh healthy draws (binomial sd of 4000 draws: 0.16 %)
    assert glr_far <= 0.016 and omni_far <= 0.016, (glr_far, omni_far)
    # omnibus: noncentral chi2(30, 12) above the central 99 % quantile, analytically
    expected_omni = stats.ncx2.sf(stats.chi2.ppf(0.99, P), P, 12.0)  # ~0.26
    assert omni_det == pytest.approx(expected_omni, abs=0.05)
    # GLR: the projection on the known direction is N(sqrt(12), 1); maximised over severity
    # its statistic is ~ (x.u)^2 for x.u > 0, whose 1 % threshold is ~ 2.33^2: detection
    # ~ P(N(3.46, 1) > 2.33 + a little for the curve's finite extent) ~ 0.85-0.9
    assert glr_det >= 0.8, glr_det
    assert glr_det > omni_det + 0.4


def test_glr_severity_and_unexplained_residual() -> None:
    rng = np.random.default_rng(3)
    d = np.zeros(P)
    d[:5] = 10.0
    x, y, s = _library(d)
    glr = SignatureGLR(false_alarm_rate=0.05).fit(
        x, y, severity=s, healthy=rng.standard_normal((200, P))
    )
    run = 0.6 * d + 0.3 * rng.standard_normal(P)
    _g, sev = glr.class_glr(run[None, :])
    # a severity between the library's levels (0.45, 0.7) is recovered within the noise:
    # sd of the projection / ||d|| = 0.3 / 22.4 -> +-0.013, plus the 0.01 grid step
    assert sev[0, 0] == pytest.approx(0.6, abs=0.03)
    # the unexplained part is the noise off the curve: ~ chi2(P - 1) * 0.09, far below the
    # healthy chi2(P) ~ 30 of a run no signature explains
    assert glr.unexplained(run[None, :])[0] < 10.0
    off = run.copy()
    off[10:15] += 10.0  # a direction the signature lacks
    assert glr.unexplained(off[None, :])[0] > 400.0  # 5 x 10^2 left unexplained


def test_curve_severity_interpolates_between_levels_with_an_interval() -> None:
    rng = np.random.default_rng(5)
    d = np.zeros(P)
    d[:4] = 6.0
    x, _y, s = _library(d)
    noisy = x + rng.standard_normal(x.shape)
    est = CurveSeverity(coverage=0.9).fit(noisy, s)
    truth = rng.uniform(0.25, 0.95, 400)
    runs = np.outer(truth, d) + rng.standard_normal((400, P))
    pred = est.predict(runs)
    # projection noise: 1 / ||d|| = 1 / 12 per run -> MAE ~ 0.07 (half-normal mean 0.8 sd)
    assert np.mean(np.abs(pred - truth)) < 0.1
    lo, hi = est.predict_interval(runs).T
    assert np.mean((truth >= lo) & (truth <= hi)) >= 0.85  # 90 % nominal, 400 runs: sd 1.5 %


def test_transplant_noise_removes_the_shared_noise_draw_of_the_faulty_rows() -> None:
    # every condition: healthy seeds 0-9; faulty rows at seed 0 carry seed 0's noise, which is
    # the same draw at every condition (as the shipped library's sensor noise)
    rng = np.random.default_rng(2)
    n_cond, seeds, p = 12, 10, 4
    draw = rng.standard_normal((seeds, p))  # noise of each seed, identical over conditions
    surr = rng.standard_normal((n_cond, p))  # surrogate error of each condition
    effect = np.array([5.0, 0.0, -3.0, 0.0])  # the fault's effect
    rows, z = [], []
    for c in range(n_cond):
        for k in range(seeds):
            rows.append({"condition_id": f"c{c}", "seed": k, "label": "healthy"})
            z.append(draw[k] + surr[c])
        for _ in range(3):
            rows.append({"condition_id": f"c{c}", "seed": 0, "label": "f"})
            z.append(effect + draw[0] + surr[c])
    t = pd.DataFrame(rows)
    zz = np.asarray(z)
    labels = t["label"].to_numpy()
    new, clean, paired = transplant_noise(t, labels, zz)
    f = labels == "f"
    assert paired[f].all() and not paired[~f].any()
    # the noise-free rows are exactly the fault's effect (seed 0's draw and the condition's
    # surrogate error cancel against the paired healthy row)
    np.testing.assert_allclose(clean[f], np.tile(effect, (f.sum(), 1)), atol=1e-12)
    # as built, every faulty row carries seed 0's draw (the library's shared offset)
    noise_built = zz[f] - effect - np.repeat(surr, 3, axis=0)
    np.testing.assert_allclose(noise_built, np.tile(draw[0], (f.sum(), 1)), atol=1e-12)
    # re-drawn, each row is the effect plus one of seeds 1-9's draws plus its own condition's
    # surrogate error, and the draws differ between rows (36 rows over 9 seeds: all 9 used
    # unless the uniform draw is very unlucky, (8/9)^36 ~ 1.4 % per seed)
    resid = new[f] - effect - np.repeat(surr, 3, axis=0)
    dist = np.abs(resid[:, None, :] - draw[None, 1:, :]).sum(axis=2)
    assert np.all(dist.min(axis=1) < 1e-12)
    assert len(set(np.argmin(dist, axis=1).tolist())) >= 6
    # healthy rows untouched
    np.testing.assert_array_equal(new[~f], zz[~f])


def test_transplant_noise_keeps_rows_without_a_paired_healthy_row() -> None:
    t = pd.DataFrame({"condition_id": ["a", "a", "b"], "seed": [0, 0, 0],
                      "source": ["simulated", "measured", "simulated"]})  # fmt: skip
    labels = np.array(["healthy", "f", "f"])
    z = np.arange(6.0).reshape(3, 2)
    new, clean, paired = transplant_noise(t, labels, z)
    # condition a has one healthy seed only (no other to draw), the measured row and
    # condition b (no healthy row) are kept as they are
    assert not paired.any()
    np.testing.assert_array_equal(new, z)
    np.testing.assert_array_equal(clean, z)


def _two_directions(rng: np.random.Generator, n: int) -> np.ndarray:
    """Healthy residuals, unit scatter each; residuals 0-2 share a common factor (correlation
    0.95), so the healthy noise projected on their common direction has variance
    ``1 + 2 * 0.95 = 2.9`` while residual 3 (and every other) stays at 1."""
    x = rng.standard_normal((n, P))
    common = rng.standard_normal((n, 1))
    x[:, :3] = np.sqrt(0.95) * common + np.sqrt(0.05) * x[:, :3]
    return x


@pytest.mark.parametrize(
    ("per_class", "covariance"), [("tail", "diagonal"), ("variance", "diagonal"),
                                  ("none", "ledoit_wolf"), ("tail", "oas")]
)  # fmt: skip
def test_each_class_against_its_own_healthy_noise_sees_the_quiet_direction(
    per_class: str, covariance: str
) -> None:
    rng = np.random.default_rng(11)
    loud = np.zeros(P)
    loud[:3] = 10.0 / np.sqrt(3.0)  # class "a": along the correlated residuals, 10 sigma at 1
    quiet = np.zeros(P)
    quiet[3] = 10.0  # class "b": one independent residual, 10 sigma at severity 1
    xa, _, s = _library(loud)
    xb, _, _ = _library(quiet)
    x, y, sev = np.vstack([xa, xb]), np.repeat(["a", "b"], len(s)), np.r_[s, s]
    cal = _two_directions(rng, 2000)
    common = SignatureGLR(0.01).fit(x, y, severity=sev, healthy=cal)
    own = SignatureGLR(0.01, per_class=per_class, covariance=covariance).fit(
        x, y, severity=sev, healthy=cal
    )
    fresh = _two_directions(rng, 20000)
    fault_b = _two_directions(rng, 4000) + 0.3 * quiet  # 3 sigma along the quiet direction
    far_common, far_own = np.mean(common.predict(fresh) == -1), np.mean(own.predict(fresh) == -1)
    det_common = np.mean(common.predict(fault_b) == -1)
    det_own = np.mean(own.predict(fault_b) == -1)
    # the rate holds on fresh healthy draws for both: a conformal threshold from 2000 rows has
    # a false-alarm rate of 1 % +- 0.22 % (Beta(1981, 20) sd), 20000 fresh rows add +- 0.07 %:
    # [0.3, 1.7] % is +- 3 sd
    assert 0.003 <= far_common <= 0.017 and 0.003 <= far_own <= 0.017, (far_common, far_own)
    # common threshold: set by class a, g_a ~ 2.9 (x.u)^2, so P(2.9 chi2_1 > t) ~ 0.02 -> t ~ 15.6
    # and b needs x.e3 > 3.95: P(N(3, 1) > 3.95) ~ 0.17. Each class against its own noise:
    # the threshold on b is ~ the two-class 1 % level of a unit projection, x.e3 > 2.58
    # (P(N(3, 1) > 2.58) ~ 0.66); the floors and the conformal rank cost a few points
    assert det_common == pytest.approx(stats.norm.sf(3.95 - 3.0), abs=0.06), det_common
    assert det_own >= 0.5, det_own
    assert det_own > det_common + 0.3


def test_glr_options_are_checked_and_the_common_diagonal_statistic_is_the_plain_glr() -> None:
    rng = np.random.default_rng(5)
    d = np.zeros(P)
    d[:3] = 4.0
    x, y, s = _library(d)
    cal = rng.standard_normal((300, P))
    for bad in ({"per_class": "bonferroni"}, {"covariance": "full"}, {"n_splits": 1}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            SignatureGLR(0.01, **bad).fit(x, y, severity=s, healthy=cal)  # type: ignore[arg-type]
    glr = SignatureGLR(0.01).fit(x, y, severity=s, healthy=cal)
    # nothing estimated from the calibration rows: their scores are the statistic itself, and
    # the statistic is max_s 2 x.d(s) - |d(s)|^2 on the curve (one class, a ray here)
    assert np.array_equal(glr.oof_scores_, glr.statistic(cal))
    proj = cal @ d / np.linalg.norm(d)
    ray = np.clip(proj, 0.0, None) ** 2  # the ray's GLR, unbounded severity
    # the curve is bounded at S_MAX = 1.25 (|d(1.25)| = 8.7) and sampled every 0.01 (|d|
    # step 0.07): the grid maximum is within 0.07^2 / 4 of the ray's for |proj| < 8
    assert np.allclose(glr.statistic(cal), ray, atol=0.01)
