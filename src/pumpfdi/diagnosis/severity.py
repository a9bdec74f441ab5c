"""Severity of an isolated fault, with a conformal interval.

:class:`SeverityRegressor` is a scikit-learn regressor (STYLE.md 6) of one fault's severity
from the residual features of that fault's library rows. The fault moves a few indicators a
lot and the others not at all, so the regressor keeps the ``n_features`` columns whose rank
correlation with the severity is largest, compresses them (``asinh(z / 3)``, as the isolation
pipeline) and fits a Gaussian process (``GaussianProcessRegressor``, RBF + white-noise
kernel, hyper-parameters by marginal likelihood; Rasmussen and Williams, *Gaussian Processes
for Machine Learning*, MIT Press 2006, ch. 2 and 5): a smooth interpolation between the
library's severity levels, which a tree ensemble would reproduce as steps.

The interval is split-free *CV+ conformal* in its simple form (Barber, Candes, Ramdas and
Tibshirani, "Predictive inference with the jackknife+", Ann. Statist. 49(1), 2021,
doi:10.1214/20-AOS1965): the absolute out-of-fold errors of ``n`` library rows give the
half-width ``q`` = their ``ceil((n + 1) coverage)``-th smallest value, and the interval is
``[s - q, s + q]`` clipped to [0, 1]. The folds leave whole *severity levels* out (a library
holds a few, e.g. 0.2 / 0.45 / 0.7 / 1): a diagnosed pump's severity lies between them, and
with shuffled folds every left-out row had a twin at the same severity in the training rows,
so the errors, and the intervals, were those of the grid, not of a severity between its
levels (measured: 26 % coverage of the 90 % intervals on held-out severities drawn from
0.15-1, benchmarks/RESULTS.md "Diagnosis accuracy"). Leaving a level out interpolates over
twice the level spacing, or extrapolates at the end levels: a conservative error.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from pumpfdi.diagnosis.classify import COMPRESS_SCALE

FloatArray = npt.NDArray[np.float64]

#: Distinct severity levels from which the interval's folds leave one level out (fewer:
#: shuffled folds). [-]
MIN_LEVELS = 3
#: Largest white-noise level of the Gaussian process, a share of the (normalised) severity
#: variance: up to all of it, so rows whose features say little about the severity are
#: explained as noise, not interpolated. It was 0.1: the refeed-valve leak's fit sat at that
#: bound (log marginal likelihood -102.2, with 1.0: -91.8, shipped library of 2026-12-18). [-]
GP_NOISE_MAX = 1.0
#: Restarts of the marginal-likelihood search from random hyper-parameters (seeded by
#: ``random_state=0``, so deterministic) after the one from the kernel's initial values
#: (Rasmussen and Williams 2006, sec. 5.4.1: the marginal likelihood has local optima). With
#: one start the aeration's fit on the rebuilt library of 2026-12-18 stopped on the plateau
#: of a 0.1 length scale (log marginal likelihood -170.3, every prediction 0.5875 = the rows'
#: mean severity; 8 restarts: -55.4, length 5.7); on noisy synthetic rows the single start
#: does so in 30 of 40 draws (tests/diagnosis/test_estimators.py). [-]
GP_RESTARTS = 8


def conformal_halfwidth(abs_errors: FloatArray, coverage: float) -> float:
    """Half-width of a conformal interval from absolute out-of-fold errors.

    Examples
    --------
    >>> conformal_halfwidth(np.linspace(0.01, 0.2, 20), 0.9)  # ceil(21 * 0.9) = 19th
    0.19
    """
    e = np.sort(np.asarray(abs_errors, dtype=np.float64)[np.isfinite(abs_errors)])
    if e.size == 0:
        return math.inf
    rank = math.ceil((e.size + 1) * coverage)
    return float(e[rank - 1]) if rank <= e.size else math.inf


def _spearman(x: FloatArray, y: FloatArray) -> float:
    from scipy.stats import rankdata

    ok = np.isfinite(x)
    if ok.sum() < 3 or np.ptp(x[ok]) == 0.0 or np.ptp(y[ok]) == 0.0:
        return 0.0
    return float(abs(np.corrcoef(rankdata(x[ok]), rankdata(y[ok]))[0, 1]))


class SeverityRegressor(RegressorMixin, BaseEstimator):  # type: ignore[misc]
    """Severity in [0, 1] from residual features, with a conformal interval.

    Parameters
    ----------
    n_features : int
        Columns kept (largest rank correlation with the severity). [-]
    coverage : float
        Coverage of :meth:`predict_interval`, in (0, 1). [-]
    n_splits : int
        Folds of the out-of-fold errors. [-]

    Attributes
    ----------
    columns_ : ndarray of int
        Kept columns.
    center_, scale_ : ndarray
        Standardisation of the kept, compressed columns. [-]
    gp_ : GaussianProcessRegressor
        The fitted model.
    halfwidth_ : float
        Conformal half-width of the interval. [-]
    oof_abs_error_ : ndarray
        Absolute out-of-fold errors of the training rows. [-]
    """

    def __init__(self, n_features: int = 6, coverage: float = 0.9, n_splits: int = 5) -> None:
        self.n_features = n_features
        self.coverage = coverage
        self.n_splits = n_splits

    def _prep(self, x: FloatArray) -> FloatArray:
        v = np.arcsinh(x[:, self.columns_] / COMPRESS_SCALE)
        v = np.where(np.isfinite(v), v, self.center_)
        out: FloatArray = (v - self.center_) / self.scale_
        return out

    def _fit_core(self, x: FloatArray, y: FloatArray, kernel: Any = None) -> Any:
        """A GP on the rows; ``kernel`` given: its hyper-parameters are kept (no search)."""
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

        fixed = kernel is not None
        if kernel is None:
            kernel = ConstantKernel(0.1, (1e-3, 1e2)) * RBF(2.0, (0.1, 1e2)) + WhiteKernel(
                1e-3, (1e-6, GP_NOISE_MAX)
            )
        import warnings

        from sklearn.exceptions import ConvergenceWarning

        gp = GaussianProcessRegressor(
            kernel, normalize_y=True, random_state=0,
            optimizer=None if fixed else "fmin_l_bfgs_b",
            n_restarts_optimizer=0 if fixed else GP_RESTARTS,
        )  # fmt: skip
        with warnings.catch_warnings():
            # a hyper-parameter at its bound (e.g. no noise left on a clean signature) is a
            # valid fit inside the assumed kernel ranges, not a failure
            warnings.simplefilter("ignore", ConvergenceWarning)
            gp.fit(self._prep(x), y)
        return gp

    def fit(self, X: Any, y: Any) -> SeverityRegressor:
        """Fit on one fault's library rows.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features_in)
            Residual features (NaN allowed: replaced by the column's centre). [-]
        y : array-like of shape (n_samples,)
            Severities. [-]

        Returns
        -------
        SeverityRegressor
            ``self``.
        """
        from sklearn.model_selection import KFold, LeaveOneGroupOut

        x, yv = validate_data(self, X, y, dtype=np.float64, ensure_all_finite="allow-nan",
                              y_numeric=True)  # fmt: skip
        if not 0.0 < float(self.coverage) < 1.0:
            raise ValueError(f"coverage must be in (0, 1), got {self.coverage!r}")
        if not (isinstance(self.n_features, (int, np.integer)) and self.n_features >= 1):
            raise ValueError(f"n_features must be an int >= 1, got {self.n_features!r}")
        yv = np.asarray(yv, dtype=np.float64)
        corr = np.array([_spearman(x[:, j], yv) for j in range(x.shape[1])])
        self.columns_ = np.sort(np.argsort(-corr, kind="stable")[: int(self.n_features)])
        v = np.arcsinh(x[:, self.columns_] / COMPRESS_SCALE)
        import warnings

        with warnings.catch_warnings(), np.errstate(invalid="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)  # an all-NaN column: centre 0
            center = np.nanmean(np.where(np.isfinite(v), v, np.nan), axis=0)
            scale = np.nanstd(np.where(np.isfinite(v), v, np.nan), axis=0)
        self.center_ = np.nan_to_num(center)
        self.scale_ = np.where(np.isfinite(scale) & (scale > 0.0), scale, 1.0)
        n = x.shape[0]
        self.gp_ = self._fit_core(x, yv)
        errors = np.full(n, np.nan)
        k = min(int(self.n_splits), n)
        levels = np.round(yv, 6)
        if np.unique(levels).size >= MIN_LEVELS:
            split = LeaveOneGroupOut().split(x, groups=levels)
        else:
            split = KFold(max(k, 2), shuffle=True, random_state=0).split(x) if k >= 2 else iter(())
        if k >= 2 and n >= 4:
            # the folds refit the GP with the kernel hyper-parameters of the full fit (chosen
            # by marginal likelihood on all rows, not by these errors): 6x cheaper than a
            # search per fold, at the price of a slightly optimistic interval
            for train, test in split:
                gp = self._fit_core(x[train], yv[train], self.gp_.kernel_)
                errors[test] = np.abs(gp.predict(self._prep(x[test])) - yv[test])
        self.oof_abs_error_ = errors
        self.halfwidth_ = conformal_halfwidth(errors, float(self.coverage))
        return self

    def predict(self, X: Any) -> FloatArray:
        """Severity estimates, clipped to [0, 1]. [-]"""
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        out: FloatArray = np.clip(self.gp_.predict(self._prep(x)), 0.0, 1.0)
        return out

    def predict_interval(self, X: Any, extra_halfwidth: float = 0.0) -> FloatArray:
        """``(n, 2)`` conformal intervals ``[s - q, s + q]`` clipped to [0, 1]. [-]

        ``extra_halfwidth`` widens them (e.g. by the measured error on pair rows). [-]
        """
        s = self.predict(X)
        q = self.halfwidth_ + float(extra_halfwidth)
        out: FloatArray = np.clip(np.column_stack([s - q, s + q]), 0.0, 1.0)
        return out

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True
        return tags
