"""Detection: healthy or not, at a false-alarm rate the user sets.

:class:`HealthDetector` is a scikit-learn outlier detector (``fit`` / ``predict`` in {+1, -1} /
``score_samples`` / ``decision_function``; STYLE.md 6) on the normalised residuals of healthy
rows (:mod:`pumpfdi.diagnosis.residuals`). Its statistic is the squared Mahalanobis distance
``d^2 = z^T S^-1 z`` of a residual vector from the healthy mean, with the Ledoit-Wolf shrunk
covariance ``S`` (``sklearn.covariance.LedoitWolf``: indicators of the same phase are
correlated, and a few hundred healthy rows estimate a 30-dimensional covariance poorly).

The threshold is *conformal* (split/cross conformal outlier detection; Vovk, Gammerman and
Shafer, *Algorithmic Learning in a Random World*, 2005, ch. 4; Bates et al., "Testing for
outliers with conformal p-values", Ann. Statist. 51(1), 2023, doi:10.1214/22-AOS2244): the
healthy rows are split into folds (by operating condition when ``groups`` are given), each
fold's statistics are computed with the covariance of the other folds, and the threshold is
the ``ceil((n + 1)(1 - alpha))``-th smallest of these ``n`` out-of-fold statistics. For a new
healthy run exchangeable with the library's healthy runs the false-alarm probability is then
at most ``alpha``, without assuming the statistic is chi-square distributed (it is not: the
indicator scatter has heavier tails than a Gaussian). With fewer than ``1/alpha - 1`` healthy
rows no such threshold exists and ``fit`` says so.

The Mahalanobis statistic sees any departure from health, known or not, but a fault that moves
one indicator out of thirty is diluted in it. The Diagnoser therefore combines it with a
second, discriminative statistic (the isolation classifier's probability that the run is not
healthy): each gives a conformal p-value against the healthy rows' out-of-fold statistics, and
the run is faulty when the smaller of the two is below :func:`combined_threshold`, calibrated
on the same rows so that the pair keeps the false-alarm rate.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, OutlierMixin
from sklearn.covariance import LedoitWolf
from sklearn.utils.validation import check_is_fitted, validate_data

FloatArray = npt.NDArray[np.float64]
#: Healthy rows per feature below which the detector's covariance is diagonal (assumed: a
#: shrunk covariance needs several rows per dimension to be better than its diagonal).
ROWS_PER_DIM = 5


def weighted_conformal_threshold(scores: FloatArray, weights: FloatArray, alpha: float) -> float:
    """The weighted conformal ``1 - alpha`` threshold of out-of-fold scores.

    The calibration rows stand for the runs to come in proportion to their weights (a class
    weighed by its prior, not by how many rows the library gave it): the threshold is the
    smallest score ``s_(k)`` whose weighted share ``sum_{j <= k} w_j / (sum w + w_new)`` reaches
    ``1 - alpha``, ``w_new`` the mean weight standing for the new run (the weighted split
    conformal quantile of Tibshirani, Foygel Barber, Candes and Ramdas, "Conformal prediction
    under covariate shift", NeurIPS 2019, with the new run's weight at its expectation). Equal
    weights give :func:`conformal_threshold`.

    Parameters
    ----------
    scores : ndarray
        Out-of-fold statistics of the calibration rows. [-]
    weights : ndarray
        Positive weight of each row. [-]
    alpha : float
        Rate of a run like the rows scoring above the threshold, in (0, 1). [-]

    Returns
    -------
    float
        The threshold. [-]

    Raises
    ------
    ValueError
        Weights that are not positive and finite, or too little weight below the largest
        score for this rate.

    Examples
    --------
    >>> weighted_conformal_threshold(np.arange(1.0, 100.0), np.ones(99), 0.01)
    99.0
    >>> weighted_conformal_threshold(np.array([1.0, 2.0, 3.0]), np.array([1.0, 1.0, 98.0]), 0.5)
    3.0
    """
    s = np.asarray(scores, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != s.shape or not (np.isfinite(w).all() and (w > 0.0).all()):
        raise ValueError(
            "sample weights must be finite, one per score and > 0 (a zero or negative weight: "
            "leave the row out instead)"
        )
    order = np.argsort(s, kind="stable")
    cum = np.cumsum(w[order]) / (w.sum() + w.mean())
    k = int(np.searchsorted(cum, 1.0 - alpha - 1e-12))
    if k >= s.size:
        raise ValueError(
            f"a rate of {alpha:g} needs more calibration rows: {s.size} rows reach a weighted "
            f"share of {float(cum[-1]):.4f} < {1.0 - alpha:g}"
        )
    return float(s[order][k])


def conformal_threshold(scores: FloatArray, alpha: float) -> float:
    """The conformal ``1 - alpha`` threshold of out-of-fold healthy scores.

    Parameters
    ----------
    scores : ndarray
        Out-of-fold statistics of ``n`` healthy rows. [-]
    alpha : float
        False-alarm rate, in (0, 1). [-]

    Returns
    -------
    float
        The ``ceil((n + 1)(1 - alpha))``-th smallest score. [-]

    Raises
    ------
    ValueError
        ``n < 1/alpha - 1``: too few healthy rows for this rate.

    Examples
    --------
    >>> conformal_threshold(np.arange(1.0, 100.0), 0.01)  # n = 99: the largest
    99.0
    """
    s = np.sort(np.asarray(scores, dtype=np.float64))
    n = s.size
    rank = math.ceil((n + 1) * (1.0 - alpha))
    if rank > n:
        need = math.ceil(1.0 / alpha - 1.0)
        raise ValueError(
            f"a false-alarm rate of {alpha:g} needs at least {need} healthy rows, got {n}"
        )
    return float(s[rank - 1])


class ConformalStatisticMixin:
    """The outlier interface of an estimator with a statistic and a conformal threshold.

    The three detectors of the diagnosis layer (:class:`HealthDetector`,
    :class:`pumpfdi.diagnosis.glr.SignatureGLR`,
    :class:`pumpfdi.diagnosis.novelty.SignatureNovelty`) each define ``statistic(X)`` (larger
    is less normal) and fit ``calibration_scores_`` (sorted out-of-fold statistics) and
    ``offset_ = -threshold_``; this mixin derives scikit-learn's outlier methods from them
    once: ``score_samples = -statistic`` (higher is more normal), ``decision_function =
    score_samples - offset_`` (negative: an outlier), ``predict`` in {+1, -1}, and the
    conformal ``p_value`` (:func:`rank_p_value`). Put it before ``OutlierMixin`` in the bases.
    """

    calibration_scores_: FloatArray
    offset_: float

    def statistic(self, X: Any) -> FloatArray:
        """The detector's statistic of each row (larger is less normal). [-]"""
        raise NotImplementedError

    def score_samples(self, X: Any) -> FloatArray:
        """``-statistic`` (higher is more normal, scikit-learn's convention). [-]"""
        out: FloatArray = -self.statistic(X)
        return out

    def decision_function(self, X: Any) -> FloatArray:
        """``threshold - statistic``: negative for an outlier (faulty or novel) run. [-]"""
        out: FloatArray = self.score_samples(X) - self.offset_
        return out

    def predict(self, X: Any) -> npt.NDArray[np.int64]:
        """+1 inlier, -1 outlier (scikit-learn's outlier convention)."""
        out: npt.NDArray[np.int64] = np.where(self.decision_function(X) < 0.0, -1, 1)
        return out

    def p_value(self, X: Any) -> FloatArray:
        """Conformal p-value of each row: ``(1 + #{calibration scores >= s}) / (n + 1)``. [-]"""
        return rank_p_value(self.calibration_scores_, self.statistic(X))


class HealthDetector(ConformalStatisticMixin, OutlierMixin, BaseEstimator):  # type: ignore[misc]
    """Healthy-or-not from normalised residuals, with a conformal false-alarm threshold.

    Parameters
    ----------
    false_alarm_rate : float
        Probability of calling a healthy run faulty, in (0, 1). [-]
    n_splits : int
        Folds of the out-of-fold statistics. [-]
    covariance : {"auto", "full", "diagonal"}
        ``full``: Ledoit-Wolf; ``diagonal``: the residuals' variances only (sum of squared
        standardised residuals); ``auto``: full when there are at least
        :data:`ROWS_PER_DIM` healthy rows per feature, else diagonal (a 30-dimensional
        covariance from a few dozen rows makes a new healthy run look far off).
    correlation_shrinkage : float
        ``lambda`` in [0, 1] of a full covariance ``(1 - lambda) S + lambda diag(S)``: how far
        the correlations between residuals are trusted (0: as estimated; 1: diagonal).
        Residuals computed out-of-condition on a sweep grid are correlated by the
        surrogate's error at each left-out grid point, a structure a Run between the grid
        points does not share (see :data:`pumpfdi.diagnosis.diagnoser.DETECTOR_SHRINKAGE`).

    Attributes
    ----------
    location_ : ndarray
        Healthy mean of the residuals (near 0). [-]
    precision_ : ndarray
        Inverse of the shrunk healthy covariance. [-]
    oof_scores_ : ndarray
        Out-of-fold statistics of the healthy rows, in row order. [-]
    calibration_scores_ : ndarray
        The same, sorted. [-]
    threshold_ : float
        ``d^2`` above which a run is faulty. [-]
    offset_ : float
        ``-threshold_`` (scikit-learn's outlier-detector convention). [-]
    """

    def __init__(
        self,
        false_alarm_rate: float = 0.01,
        n_splits: int = 5,
        covariance: str = "auto",
        correlation_shrinkage: float = 0.0,
    ) -> None:
        self.false_alarm_rate = false_alarm_rate
        self.n_splits = n_splits
        self.covariance = covariance
        self.correlation_shrinkage = correlation_shrinkage

    def _cov(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        n, p = x.shape
        if n < 2:
            return x.mean(axis=0), np.eye(p)
        full = self.covariance == "full" or (self.covariance == "auto" and n >= ROWS_PER_DIM * p)
        if full:
            lw = LedoitWolf().fit(x)
            lam = float(self.correlation_shrinkage)
            cov = (1.0 - lam) * lw.covariance_ + lam * np.diag(np.diag(lw.covariance_))
            return lw.location_, np.linalg.pinv(cov)
        var = np.var(x, axis=0)
        var = np.where(var > 0.0, var, 1.0)
        return x.mean(axis=0), np.diag(1.0 / var)

    @staticmethod
    def _d2(x: FloatArray, loc: FloatArray, prec: FloatArray) -> FloatArray:
        d = x - loc
        out: FloatArray = np.einsum("ij,jk,ik->i", d, prec, d)
        return out

    def fit(self, X: Any, y: Any = None, groups: Any = None) -> HealthDetector:
        """Fit on healthy residuals.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Residuals of healthy rows (finite). [-]
        y : ignored
            Present for the scikit-learn API.
        groups : array-like of shape (n_samples,) or None
            Operating-condition labels: the out-of-fold statistics leave whole conditions
            out (``GroupKFold``), as a Run at a condition the library lacks.

        Returns
        -------
        HealthDetector
            ``self``.
        """
        from sklearn.model_selection import GroupKFold, KFold

        x = validate_data(self, X, dtype=np.float64)
        a = float(self.false_alarm_rate)
        if not 0.0 < a < 1.0:
            raise ValueError(f"false_alarm_rate must be in (0, 1), got {self.false_alarm_rate!r}")
        if self.covariance not in ("auto", "full", "diagonal"):
            raise ValueError(f"covariance must be auto, full or diagonal, got {self.covariance!r}")
        if not 0.0 <= float(self.correlation_shrinkage) <= 1.0:
            raise ValueError(
                f"correlation_shrinkage must be in [0, 1], got {self.correlation_shrinkage!r}"
            )
        if not (isinstance(self.n_splits, (int, np.integer)) and self.n_splits >= 2):
            raise ValueError(f"n_splits must be an int >= 2, got {self.n_splits!r}")
        n = x.shape[0]
        if n < 2:
            raise ValueError(f"HealthDetector needs at least 2 healthy rows, got n_samples={n}")
        scores = np.empty(n)
        if groups is not None and len(np.unique(groups)) >= 2:
            k = min(int(self.n_splits), len(np.unique(groups)))
            split = GroupKFold(k).split(x, groups=np.asarray(groups))
        else:
            split = KFold(min(int(self.n_splits), n), shuffle=True, random_state=0).split(x)
        for train, test in split:
            loc, prec = self._cov(x[train])
            scores[test] = self._d2(x[test], loc, prec)
        self.location_, self.precision_ = self._cov(x)
        self.oof_scores_ = scores
        self.calibration_scores_ = np.sort(scores)
        self.threshold_ = conformal_threshold(scores, a)
        self.offset_ = -self.threshold_
        return self

    def recalibrate(self, X: Any) -> HealthDetector:
        """Split-conformal threshold: from the statistics of healthy rows held apart from the fit.

        The covariance stays as fitted; the threshold and the p-values are taken from the
        rows ``X`` (``oof_scores_`` and ``calibration_scores_`` become their statistics). For a
        new healthy run exchangeable with these rows the false-alarm probability is at most
        ``false_alarm_rate`` (Vovk et al. 2005, ch. 4), whatever rows the covariance came from:
        the shipped diagnosis library fits the covariance on its grid and calibrates on
        healthy runs between the grid points (:func:`pumpfdi.diagnosis.diagnoser.calibration_rows`).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Residuals of healthy calibration rows (finite). [-]

        Returns
        -------
        HealthDetector
            ``self``.
        """
        scores = self.statistic(X)
        self.oof_scores_ = scores
        self.calibration_scores_ = np.sort(scores)
        self.threshold_ = conformal_threshold(scores, float(self.false_alarm_rate))
        self.offset_ = -self.threshold_
        return self

    def statistic(self, X: Any) -> FloatArray:
        """Squared Mahalanobis distance ``d^2`` of each row from the healthy mean. [-]"""
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, reset=False)
        return self._d2(x, self.location_, self.precision_)


def rank_p_value(calibration: FloatArray, scores: FloatArray) -> FloatArray:
    """Conformal p-values of ``scores`` against sorted calibration scores (larger = worse).

    Examples
    --------
    >>> rank_p_value(np.array([1.0, 2.0, 3.0]), np.array([0.5, 2.5, 9.0]))
    array([1.  , 0.5 , 0.25])
    """
    above = calibration.size - np.searchsorted(calibration, scores, side="left")
    out: FloatArray = np.asarray((1.0 + above) / (calibration.size + 1.0), dtype=np.float64)
    return out


def combined_threshold(p_values: FloatArray, alpha: float) -> float:
    """Threshold of the minimum of several conformal p-values of healthy rows.

    A run is faulty when ``min_k p_k`` falls *below* the returned value: the conformal
    ``1 - alpha`` threshold of ``-min p`` over the calibration rows (the rank statistic of
    several detectors combined, Bonferroni-free because it is calibrated on the same rows).

    Parameters
    ----------
    p_values : ndarray of shape (n_rows, n_detectors)
        Each calibration row's p-value under each detector. [-]
    alpha : float
        False-alarm rate. [-]

    Returns
    -------
    float
        ``min p`` below which a run is faulty. [-]
    """
    return -conformal_threshold(-np.min(p_values, axis=1), alpha)
