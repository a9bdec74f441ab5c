"""Residuals at the measured conditions: a nominal surrogate of the healthy pump's indicators.

The indicators of a healthy pump are not constants: leakage flows scale with the fluid's
viscosity (``003_d91e7a90c08e2f43.txt`` eq. 3: ``Q ~ h^3 dP / eta``), line pressures with the
charge pressure, ripple and orders with the speed. A library row and a diagnosed Run are
therefore compared through *residuals* at their own operating condition ``c`` (estimated from
the measured channels, :mod:`pumpfdi.diagnosis.features`):

.. math:: z_j = \\frac{g_j(x_j) - \\mu_j(c)}{\\sigma_j(c)}

with ``g_j`` the identity or the logarithm (for positive indicators spanning a wide range, so a
leakage fault is a relative change whatever the temperature), ``mu_j`` a polynomial in the
standardised condition fitted by least squares to the healthy rows, and ``sigma_j`` the healthy
scatter, modelled as ``log sigma_j^2`` linear in ``c`` (fitted to ``log r^2`` of the healthy
residuals, bias-corrected by ``E[log chi^2_1] = -1.2704`` and its level calibrated so that the
fitted rows' mean ``(r / sigma)^2`` is 1; the scatter of a decay time constant grows with
temperature as the decay speeds up). A library built at some temperatures serves a
Run at another: the surrogate interpolates, and its error is measured (:func:`surrogate_error`)
rather than assumed.

Given the rows' condition labels (``groups``), the fit is *out-of-condition*: for each
indicator the polynomial degree (up to ``degree``) with the smallest error on conditions left
out (``GroupKFold``) is chosen, and the scatter model is fitted to those left-out residuals,
so ``sigma`` holds the surrogate's own interpolation error as well as the noise-seed scatter
(at the default solver tolerance some indicators jump with temperature by more than their
seed scatter, issue 8) and ``z`` has unit variance at a condition the library lacks.

:class:`NominalResiduals` is a scikit-learn transformer (``fit`` on healthy rows, ``transform``
any rows; STYLE.md 6). Its input is one array: the first ``n_conditions`` columns are the
condition, the rest the indicator values.
"""

from __future__ import annotations

import math
from typing import Any, Final

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.preprocessing import PolynomialFeatures
from sklearn.utils.validation import check_is_fitted, validate_data

FloatArray = npt.NDArray[np.float64]

#: Mean of log(chi^2 with 1 degree of freedom): -(gamma + log 2) (Euler's gamma). [-]
LOG_CHI2_1_MEAN: Final = -(0.5772156649015329 + math.log(2.0))
#: Healthy dynamic range (max/min) above which a positive indicator is modelled in log. [-]
LOG_RANGE: Final = 1.5


def _design(c: FloatArray, degree: int, max_power: Any = None) -> FloatArray:
    """Polynomial terms of the standardised condition, without the terms whose power in a
    condition column exceeds ``max_power`` of that column."""
    poly = PolynomialFeatures(degree, include_bias=True).fit(c)
    out: FloatArray = poly.transform(c)
    if max_power is not None:
        keep = np.all(poly.powers_ <= np.asarray(max_power)[None, :], axis=1)
        out = out[:, keep]
    return out


#: A gap wider than this fraction of a condition column's range separates two of its levels.
LEVEL_GAP: Final = 0.05


def condition_levels(c: FloatArray) -> npt.NDArray[np.int64]:
    """Distinct levels of each condition column (a sweep grid has a few; a measured,
    continuously spread column counts as many as it has rows).

    A polynomial term of power ``p`` in a column is identifiable only with more than ``p``
    levels: with two charge pressures a square term would be fitted to the measurement noise
    of the charge within each level and blow up between them.

    Examples
    --------
    >>> c = np.array([[0.95, 30.0], [0.9501, 55.0], [1.05, 80.0], [1.0499, 42.0]])
    >>> condition_levels(c).tolist()
    [2, 4]
    """
    out = []
    for col in c.T:
        v = np.sort(col[np.isfinite(col)])
        span = float(v[-1] - v[0]) if v.size else 0.0
        if span <= 0.0:
            out.append(1)
            continue
        big = int(np.sum(np.diff(v) > LEVEL_GAP * span))
        spread_out = big + 1 >= v.size or big == 0
        out.append(v.size if spread_out else big + 1)
    return np.asarray(out, dtype=np.int64)


def _lstsq(a: FloatArray, y: FloatArray, ridge: float) -> FloatArray:
    """Ridge least squares (no penalty on the first, constant column)."""
    pen = np.full(a.shape[1], math.sqrt(ridge))
    pen[0] = 0.0
    a_aug = np.vstack([a, np.diag(pen)])
    y_aug = np.concatenate([y, np.zeros(a.shape[1])])
    coef, *_ = np.linalg.lstsq(a_aug, y_aug, rcond=None)
    out: FloatArray = coef
    return out


class NominalResiduals(TransformerMixin, BaseEstimator):  # type: ignore[misc]
    """Residuals of indicators against the healthy pump at the same operating condition.

    Parameters
    ----------
    n_conditions : int
        Leading columns of ``X`` that are the operating condition (temperature, charge,
        speed, ...); 0 fits constants. [-]
    degree : int
        Degree of the polynomial mean model in the standardised condition. [-]
    scale_degree : int
        Degree of the ``log sigma^2`` model (0: one scatter per column). [-]
    ridge : float
        Ridge penalty of both fits (on standardised inputs). [-]
    log_transform : bool
        Model positive, wide-range indicators in log (see the module docstring).
    min_scale : float
        Floor of ``sigma`` relative to the column's healthy spread around its median (a
        constant healthy column must not give infinite residuals). [-]

    Attributes
    ----------
    n_features_in_ : int
        Columns seen in ``fit``. [-]
    log_columns_ : ndarray of bool
        Per indicator column: modelled in log.
    floor_ : ndarray
        Per indicator: the value a logged column is clipped to before the log. [column unit]
    cond_mean_, cond_scale_ : ndarray
        Standardisation of the condition columns. [column units]
    mean_coef_ : ndarray
        Polynomial coefficients of the mean model, one column per indicator. [-]
    scale_coef_ : ndarray
        Coefficients of the ``log sigma^2`` model, one column per indicator. [-]
    sigma_floor_ : ndarray
        Floor of sigma per indicator (transformed units). [-]
    degree_ : ndarray of int
        Polynomial degree chosen per indicator. [-]
    max_power_ : ndarray of int
        Highest power of each condition column in the polynomial: its number of levels minus
        one (:func:`condition_levels`). [-]
    cond_min_, cond_max_ : ndarray
        Range of the conditions seen in ``fit`` (the surrogate interpolates inside it).
    """

    def __init__(
        self,
        n_conditions: int = 0,
        degree: int = 2,
        scale_degree: int = 1,
        ridge: float = 1e-3,
        log_transform: bool = True,
        min_scale: float = 1e-3,
    ) -> None:
        self.n_conditions = n_conditions
        self.degree = degree
        self.scale_degree = scale_degree
        self.ridge = ridge
        self.log_transform = log_transform
        self.min_scale = min_scale

    def _check_params(self, n_features: int) -> None:
        if not (isinstance(self.n_conditions, (int, np.integer)) and self.n_conditions >= 0):
            raise ValueError(f"n_conditions must be an int >= 0, got {self.n_conditions!r}")
        if n_features <= self.n_conditions:
            raise ValueError(
                f"X has {n_features} feature(s) but n_conditions={self.n_conditions}: it needs "
                "at least one indicator column after the condition columns"
            )
        for name in ("degree", "scale_degree"):
            v = getattr(self, name)
            if not (isinstance(v, (int, np.integer)) and v >= 0):
                raise ValueError(f"{name} must be an int >= 0, got {v!r}")
        if not (self.ridge >= 0.0 and self.min_scale >= 0.0):
            raise ValueError("ridge and min_scale must be >= 0")

    def _cond(self, x: FloatArray) -> FloatArray:
        c = x[:, : self.n_conditions]
        out: FloatArray = (c - self.cond_mean_) / self.cond_scale_
        return out

    def _g(self, v: FloatArray) -> FloatArray:
        out = v.copy()
        lc = self.log_columns_
        if lc.any():
            out[:, lc] = np.log(np.maximum(v[:, lc], self.floor_[lc]))
        return out

    def fit(self, X: Any, y: Any = None, groups: Any = None) -> NominalResiduals:
        """Fit the mean and scatter models to healthy rows.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_conditions + n_indicators)
            Healthy rows: condition columns first. NaN indicator values are left out of
            that column's fit (the condition columns must be finite). [column units]
        y : ignored
            Present for the scikit-learn API.
        groups : array-like of shape (n_samples,) or None
            Operating-condition label of each row: the degree and the scatter are then
            chosen and fitted out-of-condition (see the module docstring).

        Returns
        -------
        NominalResiduals
            ``self``.
        """
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan")
        self._check_params(x.shape[1])
        k = self.n_conditions
        keep = np.isfinite(x[:, :k]).all(axis=1)  # a row without its condition cannot be used
        if groups is not None:
            groups = np.asarray(groups)[keep]
        x = x[keep]
        if x.shape[0] < 2:
            raise ValueError(
                "NominalResiduals needs at least 2 healthy rows with finite conditions, got "
                f"n_samples={x.shape[0]}"
            )
        c_raw = x[:, :k]
        self.cond_mean_ = c_raw.mean(axis=0)
        spread = c_raw.std(axis=0)
        self.cond_scale_ = np.where(spread > 0.0, spread, 1.0)
        self.cond_min_, self.cond_max_ = c_raw.min(axis=0), c_raw.max(axis=0)
        v = x[:, k:]
        n_ind = v.shape[1]
        finite = np.isfinite(v)
        pos_min = np.array([np.min(v[f, j]) if f.any() else np.nan for j, f in
                            enumerate(finite.T)])  # fmt: skip
        pos_max = np.array([np.max(v[f, j]) if f.any() else np.nan for j, f in
                            enumerate(finite.T)])  # fmt: skip
        with np.errstate(invalid="ignore", divide="ignore"):
            self.log_columns_ = (
                bool(self.log_transform) & (pos_min > 0.0) & (pos_max / pos_min > LOG_RANGE)
            )
        self.floor_ = np.where(self.log_columns_, 1e-3 * np.nan_to_num(pos_min, nan=1.0), 0.0)
        g = self._g(v)
        c = self._cond(x)
        self.max_power_ = np.maximum(condition_levels(c_raw) - 1, 0)
        mp = self.max_power_
        a_scale = _design(c, int(self.scale_degree), mp) if k else np.ones((x.shape[0], 1))
        degrees = list(range(1, int(self.degree) + 1)) if k else [0]
        designs = {d: _design(c, d, mp) if k else np.ones((x.shape[0], 1)) for d in degrees}
        folds = [(tr, inside(c_raw, tr, te)) for tr, te in self._folds(x.shape[0], groups)]
        n_mean = designs[max(degrees)].shape[1]
        self.mean_coef_ = np.zeros((n_mean, n_ind))
        self.scale_coef_ = np.zeros((a_scale.shape[1], n_ind))
        self.sigma_floor_ = np.zeros(n_ind)
        self.degree_ = np.zeros(n_ind, dtype=int)
        ridge = float(self.ridge)
        for j in range(n_ind):
            ok = np.isfinite(g[:, j])
            if ok.sum() < 2:
                self.mean_coef_[0, j] = np.nan
                continue
            gj = g[:, j]
            best: tuple[float, int, FloatArray] | None = None
            for d in degrees:
                a = designs[d]
                if ok.sum() <= a.shape[1]:
                    continue
                r = np.full(x.shape[0], np.nan)
                for train, test in folds:
                    tr, te = train[ok[train]], test[ok[test]]
                    if tr.size > a.shape[1]:
                        r[te] = gj[te] - a[te] @ _lstsq(a[tr], gj[tr], ridge)
                if not folds:
                    r[ok] = gj[ok] - a[ok] @ _lstsq(a[ok], gj[ok], ridge)
                err = float(np.nanmean(r**2)) if np.isfinite(r).any() else math.inf
                if best is None or err < best[0]:
                    best = (err, d, r)
            if best is None:  # too few rows for any polynomial: a constant
                a0 = np.ones((int(ok.sum()), 1))
                coef = _lstsq(a0, gj[ok], ridge)
                self.mean_coef_[0, j] = coef[0]
                r_oof = np.where(ok, gj - coef[0], np.nan)
            else:
                _, d, r_oof = best
                a = designs[d]
                coef = _lstsq(a[ok], gj[ok], ridge)
                self.mean_coef_[: coef.size, j] = coef
                self.degree_[j] = d
                if not np.isfinite(r_oof[ok]).all():  # rows no fold predicted: in-sample
                    r_in = gj - a @ coef
                    r_oof = np.where(np.isfinite(r_oof), r_oof, r_in)
            g_ok = gj[ok]
            spread_j = float(np.median(np.abs(g_ok - np.median(g_ok)))) or float(np.std(g_ok))
            floor = max(float(self.min_scale) * spread_j, 1e-12 * max(1.0, abs(float(g_ok[0]))))
            self.sigma_floor_[j] = floor
            use = ok & np.isfinite(r_oof)
            lr2 = np.log(np.maximum(r_oof[use] ** 2, floor**2))
            asc = a_scale[use] if use.sum() > a_scale.shape[1] else a_scale[use][:, :1]
            sc = _lstsq(asc, lr2 - LOG_CHI2_1_MEAN, ridge)
            # calibrate the level: mean(r^2 / sigma^2) = 1 over the fitted rows (the log fit's
            # chi-square bias correction holds for Gaussian residuals only)
            sig2 = np.maximum(np.exp(np.clip(asc @ sc, -600.0, 600.0)), floor**2)
            ratio = float(np.mean(r_oof[use] ** 2 / sig2))
            if ratio > 0.0 and math.isfinite(ratio):
                sc[0] += math.log(ratio)
            self.scale_coef_[: sc.size, j] = sc
        return self

    def _folds(self, n: int, groups: Any) -> list[tuple[Any, Any]]:
        if groups is None:
            return []
        from sklearn.model_selection import GroupKFold

        g = np.asarray(groups)
        k = min(5, len(np.unique(g)))
        return list(GroupKFold(k).split(np.zeros(n), groups=g)) if k >= MIN_CONDITIONS else []

    def _models(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        ok = np.isfinite(x[:, : self.n_conditions]).all(axis=1)
        if not ok.all():  # rows without a condition get no nominal value
            n_ind = self.mean_coef_.shape[1]
            mu_p = np.full((x.shape[0], n_ind), np.nan)
            sig_p = np.full((x.shape[0], n_ind), np.nan)
            if ok.any():
                mu_p[ok], sig_p[ok] = self._models(x[ok])
            return mu_p, sig_p
        k = self.n_conditions
        c = self._cond(x)
        mp = self.max_power_
        a_mean = _design(c, int(self.degree), mp) if k else np.ones((x.shape[0], 1))
        a_scale = _design(c, int(self.scale_degree), mp) if k else np.ones((x.shape[0], 1))
        mu: FloatArray = a_mean @ self.mean_coef_
        sigma: FloatArray = np.maximum(
            np.exp(np.clip(0.5 * (a_scale @ self.scale_coef_), -300.0, 300.0)), self.sigma_floor_
        )
        return mu, sigma

    def predict_nominal(self, X: Any) -> tuple[FloatArray, FloatArray]:
        """The healthy mean and scatter of every indicator at the rows' conditions.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features_in_)
            Rows (only the condition columns are used). [column units]

        Returns
        -------
        tuple of ndarray
            ``(mu, sigma)`` in the transformed units (log for ``log_columns_``). [-]
        """
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        return self._models(x)

    def transform(self, X: Any) -> FloatArray:
        """Normalised residuals ``z`` of the indicator columns (NaN where a value is NaN).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features_in_)
            Rows with their conditions. [column units]

        Returns
        -------
        ndarray of shape (n_samples, n_features_in_ - n_conditions)
            Residuals in units of the healthy scatter. [-]
        """
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        mu, sigma = self._models(x)
        z: FloatArray = (self._g(x[:, self.n_conditions :]) - mu) / sigma
        return z

    def outside_range(self, X: Any, margin: float = 0.05) -> npt.NDArray[np.bool_]:
        """Per row and condition column: outside the fitted range by more than ``margin``
        of its width (the surrogate extrapolates there)."""
        check_is_fitted(self)
        x = np.asarray(X, dtype=np.float64)[:, : self.n_conditions]
        width = np.maximum(self.cond_max_ - self.cond_min_, 1e-12)
        out: npt.NDArray[np.bool_] = (x < self.cond_min_ - margin * width) | (
            x > self.cond_max_ + margin * width
        )
        return out

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True
        return tags


#: Fewest operating conditions for out-of-condition estimates: a left-out condition's
#: surrogate is itself fitted out-of-condition on the others (nested), which needs enough of
#: them (assumed; with fewer, every estimate is in-sample and a Run at a condition the library
#: lacks meets the surrogate's unmeasured interpolation error).
MIN_CONDITIONS: Final = 8


def inside(cond: FloatArray, train: Any, test: Any) -> Any:
    """The rows of ``test`` whose condition lies within the range of the ``train`` rows in
    every condition column (predicting them interpolates; the others would extrapolate)."""
    if cond.shape[1] == 0:
        return test
    lo, hi = cond[train].min(axis=0), cond[train].max(axis=0)
    tol = 1e-9 * np.maximum(np.abs(hi), 1.0)
    ok = np.all((cond[test] >= lo - tol) & (cond[test] <= hi + tol), axis=1)
    return test[ok]


def condition_folds(groups: Any) -> list[tuple[Any, Any]]:
    """Folds that leave whole conditions out: one at a time up to 30 conditions
    (``LeaveOneGroupOut``), else 10 folds (``GroupKFold``). Empty below :data:`MIN_CONDITIONS`."""
    from sklearn.model_selection import GroupKFold, LeaveOneGroupOut

    g = np.asarray(groups)
    n = len(np.unique(g))
    if n < MIN_CONDITIONS:
        return []
    split = LeaveOneGroupOut() if n <= 30 else GroupKFold(10)
    return list(split.split(np.zeros(len(g)), groups=g))


def surrogate_error(
    X: Any, groups: Any, estimator: NominalResiduals, n_splits: int = 5
) -> dict[str, FloatArray]:
    """Out-of-condition error of the nominal surrogate, against the healthy scatter.

    Each group (an operating condition with its noise seeds) is predicted by a surrogate
    fitted without it (:func:`condition_folds`), so the error is that of interpolating to an
    unseen condition, the situation of a diagnosed Run (NaN with fewer than
    :data:`MIN_CONDITIONS` conditions, and for a condition outside the range of the others:
    leaving it out would measure extrapolation).

    Parameters
    ----------
    X : array-like of shape (n_samples, n_conditions + n_indicators)
        Healthy rows. [column units]
    groups : array-like of shape (n_samples,)
        Condition label of each row.
    estimator : NominalResiduals
        Unfitted surrogate (cloned per fold).
    n_splits : int
        Unused (kept for call compatibility). [-]

    Returns
    -------
    dict
        ``z_oof``: out-of-fold residuals (n_samples, n_indicators) [-];
        ``bias``: per indicator, RMS over groups of the group-mean out-of-fold residual,
        i.e. the surrogate's error in units of the scatter (the seed-noise part removed) [-];
        ``z_std``: per indicator, the standard deviation of the out-of-fold residuals (1 when
        surrogate and scatter model are right) [-].
    """
    from sklearn.base import clone

    x = np.asarray(X, dtype=np.float64)
    g = np.asarray(groups)
    z = np.full((x.shape[0], x.shape[1] - estimator.n_conditions), np.nan)
    cond = x[:, : estimator.n_conditions]
    for train, test in condition_folds(g):
        test = inside(cond, train, test)  # a left-out edge condition would extrapolate
        if test.size:
            z[test] = clone(estimator).fit(x[train], groups=g[train]).transform(x[test])
    bias = []
    for j in range(z.shape[1]):
        means, counts = [], []
        for label in np.unique(g):
            zz = z[g == label, j]
            zz = zz[np.isfinite(zz)]
            if zz.size:
                means.append(zz.mean())
                counts.append(zz.size)
        m, n = np.asarray(means), np.asarray(counts)
        # the mean of n unit-variance residuals carries 1/n of noise variance: remove it
        bias.append(math.sqrt(max(float(np.mean(m**2 - 1.0 / n)), 0.0)) if m.size else math.nan)
    n_ok = np.isfinite(z).sum(axis=0)
    z_std = np.full(z.shape[1], np.nan)
    for col in np.flatnonzero(n_ok >= 2):
        z_std[col] = float(np.std(z[np.isfinite(z[:, col]), col]))
    return {"z_oof": z, "bias": np.asarray(bias), "z_std": z_std}
