"""The diagnosis estimators on their own: scikit-learn conventions and statistical guarantees.

Synthetic data with known answers (no simulation): a surrogate that must recover a known
condition law, a conformal threshold whose false-alarm rate must hold on fresh draws, a
severity interval whose coverage must hold, and a novelty detector that must flag a direction
no training class takes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from sklearn.utils.estimator_checks import parametrize_with_checks

from pumpfdi.diagnosis import (
    CurveSeverity,
    HealthDetector,
    NominalResiduals,
    SeverityRegressor,
    SignatureGLR,
    SignatureNovelty,
    SignedLog,
    conformal_threshold,
    make_fault_classifier,
    surrogate_error,
)


# checks that do not apply, with the reason (parametrize_with_checks' expected_failed_checks)
def _expected(est: object) -> dict[str, str]:
    if isinstance(est, (SeverityRegressor, CurveSeverity)):
        return {
            "check_regressors_train": "a severity in [0, 1]: predictions are clipped, the "
            "check's unbounded targets are not severities",
        }
    if isinstance(est, SignatureNovelty):
        return {
            "check_sample_weight_equivalence_on_dense_data": "the weights set the threshold's "
            "class mix only; a curve node is its level's median or plane, which a doubled row "
            "moves",
        }
    return {}


@parametrize_with_checks(
    [
        NominalResiduals(n_conditions=1),
        HealthDetector(false_alarm_rate=0.2),
        SeverityRegressor(n_features=2),
        SignatureNovelty(novelty_rate=0.2),
        SignatureGLR(false_alarm_rate=0.2),
        SignatureGLR(false_alarm_rate=0.2, per_class="tail", covariance="ledoit_wolf"),
        CurveSeverity(),
        SignedLog(),
    ],
    expected_failed_checks=_expected,
)
def test_sklearn_conventions(estimator, check) -> None:
    check(estimator)


def _conditions(rng: np.random.Generator, n_cond: int, per: int) -> tuple[np.ndarray, np.ndarray]:
    temp = rng.uniform(303.15, 353.15, n_cond)
    charge = rng.uniform(47e5, 53e5, n_cond)
    c = np.column_stack([np.repeat(temp, per), np.repeat(charge, per)])
    return c, np.repeat(np.arange(n_cond), per)


def test_surrogate_recovers_a_viscosity_like_law_and_unit_residuals() -> None:
    # a leakage flow ~ exp(-b T) (viscosity falls with temperature), 2 % multiplicative noise,
    # plus a pressure linear in charge with additive noise: the log-modelled flow and the linear
    # pressure must come out as unit-variance residuals at conditions left out
    rng = np.random.default_rng(1)
    c, g = _conditions(rng, 30, 10)
    q = 1e-6 * np.exp(-0.03 * (c[:, 0] - 303.15)) * (1.0 + 0.02 * rng.standard_normal(len(c)))
    p = 2.0 * c[:, 1] + 1e4 * rng.standard_normal(len(c))
    x = np.column_stack([c, q, p])
    est = NominalResiduals(n_conditions=2)
    fitted = est.fit(x, groups=g)
    assert fitted.log_columns_.tolist() == [True, False]  # flow spans 4.5x: log; p does not
    err = surrogate_error(x, g, est)
    # out-of-condition residuals: unit scatter within 15 % (300 rows: the std of a sample std
    # is ~4 %, leaving room for the polynomial's interpolation error), no surrogate bias > 0.3
    assert np.all(np.abs(err["z_std"] - 1.0) < 0.15), err["z_std"]
    assert np.all(err["bias"] < 0.3), err["bias"]
    # a 10 % leakage increase at a new condition is ~5 sigma of the 2 % noise: z = ln(1.1)/0.02
    new = np.array([[330.0, 50e5, 1.1e-6 * math.exp(-0.03 * (330.0 - 303.15)), 100e5]])
    z = fitted.transform(new)[0]
    assert z[0] == pytest.approx(math.log(1.1) / 0.02, rel=0.2)
    assert abs(z[1]) < 3.0


def test_surrogate_flags_conditions_outside_its_range() -> None:
    rng = np.random.default_rng(2)
    c, g = _conditions(rng, 10, 5)
    x = np.column_stack([c, rng.standard_normal(len(c))])
    est = NominalResiduals(n_conditions=2).fit(x, groups=g)
    inside, outside = [[320.0, 50e5, 0.0]], [[393.15, 50e5, 0.0]]
    assert not est.outside_range(inside).any()
    assert est.outside_range(outside)[0].tolist() == [True, False]


def test_conformal_threshold_holds_the_false_alarm_rate_on_fresh_data() -> None:
    # heavy-tailed healthy statistics (Student t, 4 dof): the conformal threshold promises
    # P(false alarm) <= alpha over the calibration draw; averaged over 200 calibrations of
    # 300 rows and 2000 fresh rows each, the realised rate must stay at or below 1 % plus the
    # Monte-Carlo error (sd ~ 0.02 % over 400000 fresh rows)
    rng = np.random.default_rng(3)
    rates = []
    for _ in range(200):
        cal = rng.standard_t(4, size=(300, 5))
        det = HealthDetector(false_alarm_rate=0.01).fit(cal)
        fresh = rng.standard_t(4, size=(2000, 5))
        rates.append(float(np.mean(det.predict(fresh) == -1)))
    assert np.mean(rates) <= 0.0115


def test_conformal_threshold_refuses_too_few_rows() -> None:
    with pytest.raises(ValueError, match="at least 99 healthy rows"):
        conformal_threshold(np.arange(50.0), 0.01)


def test_detector_flags_a_shifted_run_with_a_small_p_value() -> None:
    rng = np.random.default_rng(4)
    det = HealthDetector(false_alarm_rate=0.01).fit(rng.standard_normal((400, 6)))
    shifted = np.array([[6.0, 0.0, 0.0, 0.0, 0.0, 0.0]])  # 6 sigma on one residual
    assert det.predict(shifted)[0] == -1
    assert det.p_value(shifted)[0] <= 1.0 / 401.0 + 1e-12  # beyond every healthy score


def test_severity_interval_covers_at_its_nominal_rate() -> None:
    # signature magnitude ~ severity^2 along two residuals plus unit noise: out-of-sample
    # severities at the 90 % interval must be covered in 90 % +- 4 % (binomial sd over 400
    # fresh rows is 1.5 %; the conformal guarantee is marginal, so allow ~2.5 sd)
    rng = np.random.default_rng(5)

    def rows(n: int) -> tuple[np.ndarray, np.ndarray]:
        s = rng.uniform(0.15, 1.0, n)
        z = np.column_stack(
            [40 * s**2, -25 * s**2, np.zeros(n), np.zeros(n)]
        ) + rng.standard_normal((n, 4))
        return z, s

    z, s = rows(200)
    reg = SeverityRegressor(n_features=2, coverage=0.9).fit(z, s)
    zt, st = rows(400)
    lo, hi = reg.predict_interval(zt).T
    coverage = float(np.mean((st >= lo) & (st <= hi)))
    assert 0.86 <= coverage <= 0.97
    assert float(np.mean(np.abs(reg.predict(zt) - st))) < 0.05  # a clear signature: MAE small


def test_novelty_flags_a_direction_no_training_class_takes() -> None:
    # two known faults move residuals 0 and 1; a novel one moves residual 2
    rng = np.random.default_rng(6)
    s = rng.uniform(0.2, 1.0, 200)
    known = np.zeros((200, 3))
    known[:100, 0] = 30 * np.round(s[:100] * 4) / 4
    known[100:, 1] = 30 * np.round(s[100:] * 4) / 4
    known += rng.standard_normal(known.shape)
    labels = np.repeat(["a", "b"], 100)
    levels = np.round(s * 4) / 4  # the library's severity levels
    nov = SignatureNovelty(novelty_rate=0.02).fit(
        known, labels, groups=np.arange(200) % 10, severity=levels
    )
    fresh_known = np.array([[20.0, 0.0, 0.0], [0.0, 15.0, 0.5]])  # between library levels
    novel = np.array([[0.0, 0.0, 20.0], [1.0, 0.0, 12.0]])
    assert nov.predict(fresh_known).tolist() == [1, 1]
    assert nov.predict(novel).tolist() == [-1, -1]


def test_fault_classifier_gives_calibrated_probabilities_on_separable_classes() -> None:
    rng = np.random.default_rng(7)
    n = 60
    z = np.vstack([rng.standard_normal((n, 3)) + m for m in ([0, 0, 0], [10, 0, 0], [0, 10, 0])])
    y = np.repeat(["healthy", "a", "b"], n)
    clf = make_fault_classifier().fit(z, y)
    p = clf.predict_proba(np.array([[10.0, 0.0, 0.0], [0.0, 10.0, 0.0]]))
    classes = list(clf.classes_)
    assert p[0, classes.index("a")] > 0.9 and p[1, classes.index("b")] > 0.9
    assert np.allclose(p.sum(axis=1), 1.0)


def test_severity_interval_covers_severities_between_the_library_levels() -> None:
    # a library holds a few severity levels (0.2 / 0.45 / 0.7 / 1); a pump's severity lies
    # between them. The interval's errors come from leaving whole levels out, so fresh
    # severities drawn from 0.15-1 are covered at least at the nominal 90 % (conservative: 100 %
    # here, half-width 0.23; shuffled folds give 0.11 and 90 % on this smooth synthetic
    # signature, but 26 % on the held-out campaign's runs, where every shuffled-out row had a
    # twin at its level and condition)
    rng = np.random.default_rng(8)

    def rows(s: np.ndarray) -> np.ndarray:
        n = s.size
        sig = np.column_stack([12 * s**2, -8 * s, np.zeros(n)])
        return sig + rng.standard_normal((n, 3))

    s = np.repeat([0.2, 0.45, 0.7, 1.0], 30)
    reg = SeverityRegressor(n_features=2, coverage=0.9).fit(rows(s), s)
    st = rng.uniform(0.15, 1.0, 400)
    lo, hi = reg.predict_interval(rows(st)).T
    assert float(np.mean((st >= lo) & (st <= hi))) >= 0.86


@pytest.mark.parametrize("seed", range(5))
def test_severity_fit_is_not_the_mean_on_noisy_rows(seed: int) -> None:
    # Six features, each linear in the severity with unit-order noise: the severity is
    # recoverable from their mean (about 0.1 error), but the Gaussian process's marginal
    # likelihood has a plateau at the 0.1 length-scale bound where it interpolates the noise and
    # predicts the rows' mean severity (0.5875) everywhere else. One optimiser start stopped there
    # in 4 of these 5 draws (and on the aeration rows of the shipped library of 2026-12-18);
    # the seeded restarts (severity.GP_RESTARTS) find the smooth fit: each level's mean row is
    # predicted within 0.12 of its level (0.02-0.07 measured; 0.41 on the plateau).
    rng = np.random.default_rng(seed)
    levels = np.array([0.2, 0.45, 0.7, 1.0])
    s = np.repeat(levels, 30)
    x = np.column_stack(
        [s * rng.uniform(0.5, 2) + 0.5 * rng.standard_normal(s.size) for _ in range(6)]
    )
    reg = SeverityRegressor(coverage=0.9).fit(x, s)
    centres = np.array([x[s == lv].mean(axis=0) for lv in levels])
    assert np.max(np.abs(reg.predict(centres) - levels)) < 0.12


def test_detector_correlation_shrinkage_runs_from_full_to_diagonal() -> None:
    rng = np.random.default_rng(9)
    a = rng.standard_normal((500, 1))
    x = np.hstack([a + 0.1 * rng.standard_normal((500, 1)), a, rng.standard_normal((500, 2))])
    probe = np.array([[1.0, -1.0, 0.0, 0.0]])  # breaks the correlation of columns 0 and 1
    d2 = [HealthDetector(covariance="full", correlation_shrinkage=lam).fit(x).statistic(probe)[0]
          for lam in (0.0, 0.5, 1.0)]  # fmt: skip
    diag = HealthDetector(covariance="diagonal").fit(x).statistic(probe)[0]
    assert d2[0] > d2[1] > d2[2]  # the less the correlation is trusted, the smaller d2
    assert d2[2] == pytest.approx(diag, rel=0.05)  # lambda 1: the (shrunk) variances only
    with pytest.raises(ValueError, match="correlation_shrinkage must be in"):
        HealthDetector(correlation_shrinkage=1.5).fit(x)


def test_recalibrated_threshold_holds_the_rate_on_runs_like_the_calibration_rows() -> None:
    # split conformal: the covariance fitted on rows unlike the diagnosed runs (here half the
    # scatter), the threshold from held-apart rows like them. Without it, false alarms on the
    # wider runs explode; with it, the rate is back at alpha (200 calibrations of 300 rows,
    # 2000 fresh rows each; Monte-Carlo sd about 0.02 %)
    rng = np.random.default_rng(10)
    plain, split = [], []
    for _ in range(200):
        det = HealthDetector(false_alarm_rate=0.01).fit(0.5 * rng.standard_normal((300, 5)))
        fresh = rng.standard_normal((2000, 5))
        plain.append(float(np.mean(det.predict(fresh) == -1)))
        det.recalibrate(rng.standard_normal((300, 5)))
        split.append(float(np.mean(det.predict(fresh) == -1)))
    assert np.mean(plain) > 0.5
    assert np.mean(split) <= 0.0115


def test_novelty_whitened_by_the_healthy_correlation_sees_a_direction_the_noise_lacks() -> None:
    # residuals 0 and 1 share one noise factor (correlation 0.98): healthy noise along
    # (e0 - e1)/sqrt(2) has variance 1 - 0.98 = 0.02. A known fault moves residual 2; a novel
    # one moves residuals 0 and 1 apart by 1.5 sigma each - inside every residual's own scatter
    # (diagonal: ~1.5 floors away at most) but 15 sigma along the quiet direction
    rng = np.random.default_rng(12)

    def noise(n: int) -> np.ndarray:
        x = rng.standard_normal((n, 4))
        x[:, :2] = np.sqrt(0.98) * x[:, [3]] + np.sqrt(0.02) * x[:, :2]
        return x

    levels = np.repeat([0.25, 0.5, 1.0], 100)
    known = noise(levels.size)
    known[:, 2] += 20.0 * levels
    labels = np.full(levels.size, "a")
    groups = np.arange(levels.size) % 10
    healthy = noise(300)
    diag = SignatureNovelty(novelty_rate=0.02).fit(known, labels, groups=groups, severity=levels)
    white = SignatureNovelty(novelty_rate=0.02, covariance="ledoit_wolf").fit(
        known, labels, groups=groups, severity=levels, healthy=healthy
    )
    fresh_known = noise(2000)
    fresh_known[:, 2] += 20.0 * rng.uniform(0.25, 1.0, 2000)
    novel = noise(2000)
    novel[:, 2] += 20.0 * rng.uniform(0.25, 1.0, 2000)
    novel[:, 0] += 1.5
    novel[:, 1] -= 1.5
    # a known fault's runs called unknown at about the 2 % rate (300 rows: conformal, and the
    # curve's chords between levels add a little distance): at most 5 %
    for est in (diag, white):
        assert np.mean(est.predict(fresh_known) == -1) <= 0.05
    # the novel direction: |shift| = 2.1 sigma in the plane of residuals 0-1, 15 sigma of the
    # quiet direction's sd 0.14 (compressed asinh(z/3) ~ z/3 there)
    assert np.mean(white.predict(novel) == -1) >= 0.95
    assert np.mean(diag.predict(novel) == -1) <= 0.5
    with pytest.raises(ValueError, match="covariance"):
        SignatureNovelty(covariance="full").fit(known, labels)


def test_novelty_curves_follow_the_operating_condition() -> None:
    # a known fault whose signature turns with the condition: residual 0 at c = -1, residual 1
    # at c = +1 (a leakage residual that scales with viscosity does this to its flow/pressure
    # split). A novel fault at c = -1 moving residual 1 only is what the known fault does at
    # c = +1: condition-free curves (the level's median) call it known, conditional ones novel.
    rng = np.random.default_rng(21)
    n = 300
    c = rng.choice(np.linspace(-1.0, 1.0, 5), n)
    levels = rng.choice([0.25, 0.5, 1.0], n)

    def known_at(cc: np.ndarray, s: np.ndarray) -> np.ndarray:
        x = np.zeros((len(cc), 3))
        x[:, 0] = 30.0 * s * (1.0 - 0.5 * (1.0 + cc))
        x[:, 1] = 30.0 * s * 0.5 * (1.0 + cc)
        return x + rng.standard_normal(x.shape)

    known = known_at(c, levels)
    labels = np.full(n, "a")
    groups = np.searchsorted(np.linspace(-1.0, 1.0, 5), c)
    with_c = SignatureNovelty(novelty_rate=0.02, n_conditions=1).fit(
        np.column_stack([known, c]), labels, groups=groups, severity=levels
    )
    without = SignatureNovelty(novelty_rate=0.02).fit(known, labels, groups=groups, severity=levels)
    m = 500
    c_new = rng.uniform(-1.0, 1.0, m)  # conditions between the library's
    fresh = known_at(c_new, rng.uniform(0.25, 1.0, m))
    novel = rng.standard_normal((m, 3))
    novel[:, 1] += 30.0 * rng.uniform(0.5, 1.0, m)
    c_novel = np.full(m, -1.0)
    assert np.mean(with_c.predict(np.column_stack([fresh, c_new])) == -1) <= 0.05
    assert np.mean(with_c.predict(np.column_stack([novel, c_novel])) == -1) >= 0.95
    assert np.mean(without.predict(novel) == -1) <= 0.1
    with pytest.raises(ValueError, match="condition columns must be finite"):
        with_c.predict(np.array([[0.0, 0.0, 0.0, np.nan]]))


def test_novelty_max_norm_sees_one_residual_among_many() -> None:
    # 30 residuals; two known faults move residuals 0 and 1. A novel fault moves residual 2 by
    # 6 healthy sigmas only: the largest residual sees it (the max of 30 unit normals is about
    # 3), the length much less often (E|n|^2 = 30: sqrt(30 + 36) = 8.1 against sqrt(30) = 5.5
    # plus its spread)
    rng = np.random.default_rng(22)
    n, p = 400, 30
    levels = rng.choice([0.25, 0.5, 1.0], n)
    known = rng.standard_normal((n, p))
    half = n // 2
    known[:half, 0] += 30.0 * levels[:half]
    known[half:, 1] += 30.0 * levels[half:]
    labels = np.repeat(["a", "b"], half)
    fresh = rng.standard_normal((1000, p))
    fresh[:, 0] += 30.0 * rng.uniform(0.25, 1.0, 1000)
    novel = rng.standard_normal((1000, p))
    novel[:, 2] += 6.0
    flagged = {}
    for norm in ("max", "l2"):
        est = SignatureNovelty(novelty_rate=0.02, norm=norm).fit(
            known, labels, groups=np.arange(n) % 10, severity=levels
        )
        assert np.mean(est.predict(fresh) == -1) <= 0.05
        flagged[norm] = float(np.mean(est.predict(novel) == -1))
    assert flagged["max"] >= 0.9
    assert flagged["l2"] <= flagged["max"] - 0.25
    with pytest.raises(ValueError, match="norm"):
        SignatureNovelty(norm="l1").fit(known, labels)


def test_novelty_curves_per_scope_keep_a_fault_in_either_place_known() -> None:
    # one fault in two places (a leak at valve a or at valve b) moves residual 0 alike and
    # residual 1 in opposite directions by 8 scatters per unit severity (the shipped library's
    # two re-feeding valves differ so in the mean torque), beside four faults on residuals
    # 3-6. The level's plane over the condition through both places sits between them, so a
    # fresh leak run is up to 5 compressed scatters off it: 9 % of them called unknown, and the
    # threshold, widened by the library's own leak rows, lets a novel fault moving residual 2
    # by 6 pass as known in 16 %; a curve per scope: 1.7 % and 0.2 % (measured)
    rng = np.random.default_rng(23)
    k, per, p = 5, 120, 10

    def runs(cls: np.ndarray, s: np.ndarray, where: np.ndarray) -> np.ndarray:
        x = rng.standard_normal((len(s), p))
        leak = cls == 0
        x[leak, 0] += 30.0 * s[leak]
        x[leak, 1] += np.where(where[leak] == "valve b", -8.0, 8.0) * s[leak]
        for j in range(1, k):
            x[cls == j, 2 + j] += 30.0 * s[cls == j]
        return np.column_stack([x, rng.uniform(-1.0, 1.0, len(s))])  # a condition column

    cls = np.repeat(np.arange(k), per)
    n = cls.size
    levels = rng.choice([0.25, 0.5, 0.75, 1.0], n)
    where = np.where(cls == 0, rng.choice(["valve a", "valve b"], n), "")
    known = runs(cls, levels, where)
    known[:, -1] = rng.choice(np.linspace(-1.0, 1.0, 5), n)
    groups = np.searchsorted(np.linspace(-1.0, 1.0, 5), known[:, -1])
    fit = {"groups": groups, "severity": levels}
    by_scope = SignatureNovelty(novelty_rate=0.02, n_conditions=1).fit(
        known, cls.astype(str), scope=where, **fit
    )
    one = SignatureNovelty(novelty_rate=0.02, n_conditions=1).fit(known, cls.astype(str), **fit)
    m = 1000
    fresh = runs(
        np.zeros(m, dtype=int), rng.uniform(0.25, 1.0, m), rng.choice(["valve a", "valve b"], m)
    )
    novel = runs(np.full(m, -1), np.zeros(m), np.full(m, ""))
    novel[:, 2] += 6.0
    assert len(by_scope.curves_) == 6 and len(one.curves_) == 5
    assert np.mean(by_scope.predict(fresh) == -1) <= 0.05
    assert np.mean(one.predict(fresh) == -1) >= 0.06
    assert np.mean(by_scope.predict(novel) == -1) >= 0.95
    assert np.mean(by_scope.predict(novel) == -1) >= np.mean(one.predict(novel) == -1) + 0.08


def test_weighted_conformal_threshold_reduces_to_the_plain_one_and_follows_the_weights() -> None:
    from pumpfdi.diagnosis.detect import conformal_threshold, weighted_conformal_threshold

    rng = np.random.default_rng(23)
    for n, alpha in ((99, 0.01), (250, 0.02), (1000, 0.05)):
        s = rng.standard_normal(n)
        # equal weights: the (n + 1) rank rule exactly
        assert weighted_conformal_threshold(s, np.full(n, 3.0), alpha) == conformal_threshold(
            s, alpha
        )
    # two classes: a tight one (scores ~ N(0, 1)) with 900 rows and a wide one (N(0, 3)) with
    # 100; weighing them equally (as by prior), the threshold is the 2 % quantile of the 50/50
    # mixture, not of the 90/10 row mix
    tight, wide = rng.standard_normal(900), 3.0 * rng.standard_normal(100)
    s = np.concatenate([tight, wide])
    w = np.concatenate([np.full(900, 1.0 / 900), np.full(100, 1.0 / 100)])
    thr = weighted_conformal_threshold(s, w, 0.02)
    above = 0.5 * np.mean(tight > thr) + 0.5 * np.mean(wide > thr)
    assert 0.01 <= above <= 0.025  # the weighted share above is the rate, up to one row's weight
    assert thr > conformal_threshold(s, 0.02)  # the row mix alone understates the wide class
    with pytest.raises(ValueError, match="> 0"):
        weighted_conformal_threshold(s, -w, 0.02)
    with pytest.raises(ValueError, match="more calibration rows"):
        weighted_conformal_threshold(np.arange(10.0), np.ones(10), 0.01)


def test_novelty_recalibrated_on_runs_like_the_diagnosed_ones_holds_its_rate() -> None:
    # split conformal for the novelty: curves fitted on library rows unlike the runs to come
    # (here half their scatter, as grid rows on the curves' nodes are tighter about them than
    # runs between the nodes), the threshold from held-apart known runs like them. Without it,
    # known runs are called unknown far above the rate; with it, the rate is back at 2 %
    # (20 draws of 300 calibration rows, 2000 fresh known runs each)
    rng = np.random.default_rng(14)

    def runs(sev: np.ndarray, noise: float) -> np.ndarray:
        x = noise * rng.standard_normal((sev.size, 3))
        x[:, 0] += 20.0 * sev
        x[:, 1] += 16.0 * sev**3
        return x

    levels = np.repeat([0.2, 0.45, 0.7, 1.0], 60)
    labels = np.full(levels.size, "a")
    plain, split = [], []
    for _ in range(20):
        nov = SignatureNovelty(novelty_rate=0.02).fit(
            runs(levels, 0.5), labels, groups=np.arange(levels.size) % 10, severity=levels
        )
        fresh = runs(rng.uniform(0.2, 1.0, 2000), 1.0)
        plain.append(float(np.mean(nov.predict(fresh) == -1)))
        nov.recalibrate(runs(rng.uniform(0.2, 1.0, 300), 1.0))
        split.append(float(np.mean(nov.predict(fresh) == -1)))
        assert nov.calibration_scores_.size == 300
    assert np.mean(plain) > 0.2
    assert 0.012 < np.mean(split) < 0.028
    # weighted: a far row of negligible weight leaves the quantile, of a large weight sets it
    cal = runs(rng.uniform(0.2, 1.0, 300), 1.0)
    t0 = nov.recalibrate(cal, sample_weight=np.ones(300)).threshold_
    far = np.vstack([cal, [[100.0, 0.0, 0.0]]])
    assert nov.recalibrate(far, sample_weight=np.r_[np.ones(300), 1e-9]).threshold_ == t0
    top = nov.recalibrate(far, sample_weight=np.r_[np.ones(300), 30.0]).threshold_
    assert top == pytest.approx(nov.novelty_score(far[-1:])[0])
