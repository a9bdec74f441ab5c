"""Structured residuals: a generalised likelihood ratio (GLR) per library fault signature.

Each library class (a single fault, or a pair) has a **signature curve** ``d_f(s)`` in the
whitened residual space ``x = z / sigma`` (``sigma``: the healthy rows' residual scatter,
per feature): the healthy origin at ``s = 0`` and the class's median residual vector at each
of its library severities, interpolated linearly in severity (the last segment extended
linearly to :data:`S_MAX`, for severities a little beyond the library's). A class whose rows
hold one severity (a pair at 0.5 + 0.5) is the ray from the origin through its median.

For a run ``x`` with Gaussian healthy noise of unit variance per whitened residual, the
log-likelihood ratio of "fault ``f`` at severity ``s``" against "healthy" is
``(||x||^2 - ||x - d_f(s)||^2) / 2``; maximised over the unknown severity, twice it is the
GLR statistic of that class (Basseville and Nikiforov, *Detection of Abrupt Changes: Theory
and Application*, Prentice Hall 1993, sec. 2.4 and 7.2; the structured residual set of
Gertler, *Fault Detection and Diagnosis in Engineering Systems*, Marcel Dekker 1998, ch. 6-7):

    g_f(x) = max_s [ 2 x . d_f(s) - ||d_f(s)||^2 ],       G(x) = max_f g_f(x).

A fault along a known direction ``d`` with ``||d|| = a`` gives ``E g ~ a^2`` however many
residuals there are, where the omnibus ``||x||^2`` of the detector
(:class:`~pumpfdi.diagnosis.detect.HealthDetector`) adds ``a^2`` to a chi-square with one
degree of freedom per residual: the GLR sees faults along the library's signatures far
earlier; the omnibus still sees departures in directions no signature takes. The
severity maximising ``g_f`` is the class's severity estimate, and the squared distance left
after the best fit, ``min_{f,s} ||x - d_f(s)||^2``, is what no known signature explains.

The threshold of ``G`` is conformal on healthy rows held apart (:meth:`SignatureGLR.calibrate`,
the detector's calibration runs), as the detector's: the statistic is not chi-square
distributed (the maximum over classes and severities, heavy-tailed residuals).

**Each class against its own healthy noise** (``per_class="variance"`` or ``"tail"``). The
healthy noise projected
on one class's curve need not have unit variance: residuals that are correlated along that
direction give it more (measured on the shipped library's 300 calibration runs: the 99 %
quantile of ``g_f`` is 61.6 for aeration, 15.7 for accumulator precharge loss), and one
threshold on ``max_f g_f`` is then set by the noisiest direction, blinding the quiet ones. With
``"variance"`` each ``g_f`` is divided by the healthy second moment of the projection of the
(whitened) residuals on the class's first curve segment, ``v_f = E[(x . u_f)^2]``: for a ray
``g_f = (x . u_f)^2`` (when positive), so ``g_f / v_f`` is the one-dimensional GLR of the
projection under its own healthy variance (Basseville and Nikiforov 1993, sec. 2.4), and
``T = max_f g_f / v_f`` is the single-step *max-T* (equivalently *min-p*, every class's
p-value the same decreasing function of its studentised statistic) of Westfall and Young,
*Resampling-Based Multiple Testing*, Wiley 1993, ch. 2, whose family-wise threshold is
calibrated on the joint healthy distribution - here conformally, on the calibration rows.
With ``"tail"`` (the Diagnoser's choice, :data:`pumpfdi.diagnosis.diagnoser.GLR_PER_CLASS`)
each ``g_f`` becomes its healthy ``-log p_f``: linear in ``g_f`` up to the class's healthy
:data:`TAIL_QUANTILE` ``u_f`` (the conformal rank there), beyond it the exponential tail
``-log(1 - q) + (g_f - u_f) / beta_f`` with ``beta_f`` the mean healthy exceedance (peaks over
threshold; Coles, *An Introduction to Statistical Modeling of Extreme Values*, Springer 2001,
ch. 4, the shape-0 generalised Pareto), at least :data:`TAIL_SCALE_FLOOR`; the statistic is
``max_f`` of these, i.e. the min-p over classes, again calibrated conformally. The classes'
own conformal (rank) p-values were not used: with ``n`` calibration rows the
smallest is ``1/(n + 1)`` while ``K`` nearly independent classes at a family-wise 1 % need
about ``0.01/K`` (``n = 300``, ``K ~ 10``: 0.0033 against 0.001), so their min-p cannot hold
the rate (measured: benchmarks/RESULTS.md "dev campaign 20261222, model 1.5.0").

**Whitening by the healthy correlation** (``covariance="ledoit_wolf"`` or ``"oas"``). Beyond
the per-residual scatter, curves and runs are multiplied by ``S^(-1/2)``, ``S`` the shrunk
covariance (second moment about 0, the GLR's healthy mean) of the whitened healthy
calibration rows (Ledoit and Wolf, "A well-conditioned estimator for large-dimensional
covariance matrices", J. Multivar. Anal. 88(2), 2004, doi:10.1016/S0047-259X(03)00096-4;
Chen, Wiesel, Eldar and Hero, "Shrinkage algorithms for MMSE covariance estimation", IEEE
Trans. Signal Process. 58(10), 2010, for OAS), so ``g_f`` is the GLR under correlated Gaussian
noise, ``max_s 2 x^T S^-1 d(s) - d(s)^T S^-1 d(s)``. The calibration runs lie between the
library's grid points, as a diagnosed pump's runs do (the grid's own out-of-condition rows
carry the surrogate's error at each left-out grid point, a correlation such runs do not
share: see :data:`pumpfdi.diagnosis.diagnoser.DETECTOR_SHRINKAGE`).

Whenever the statistic depends on the calibration rows (``per_class`` or a covariance), the
rows' scores are *cross-fitted*: in ``n_splits`` folds each fold is scored with the
whitening and ``v_f`` of the other folds (cross-conformal; Vovk, "Cross-conformal
predictors", Ann. Math. Artif. Intell. 74, 2015), so no row is scored by parameters it
helped estimate; a new run is scored with the parameters of all rows.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, OutlierMixin, RegressorMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from pumpfdi.diagnosis.detect import ConformalStatisticMixin, conformal_threshold

FloatArray = npt.NDArray[np.float64]
#: Largest severity of a signature curve (the last library segment extended linearly). [-]
S_MAX: float = 1.25
#: Severity step of the curve grid the GLR is maximised over. [-]
S_STEP: float = 0.01
#: Whitening choices of :class:`SignatureGLR` (``covariance``).
COVARIANCES: tuple[str, ...] = ("diagonal", "ledoit_wolf", "oas")
#: Smallest eigenvalue of a whitening covariance, relative to its largest (a guard against a
#: singular estimate; Ledoit-Wolf and OAS are well conditioned by construction). [-]
EIG_FLOOR: float = 1e-9
#: Per-class standardisations of :class:`SignatureGLR` (``per_class``).
PER_CLASS: tuple[str, ...] = ("none", "variance", "tail")
#: Quantile of a class's healthy ``g_f`` above which its p-value is the exponential tail
#: (peaks over threshold). [-]
TAIL_QUANTILE: float = 0.9
#: Fewest healthy exceedances of the tail start to estimate a class's tail scale from. [-]
MIN_EXCEEDANCES: int = 5
#: Smallest tail scale ``beta_f``: a unit-variance projection's ``g = (x . u)^2`` has the
#: chi-square(1) tail ``exp(-g / 2)``; no class is trusted to be quieter than the healthy
#: scatter. [-]
TAIL_SCALE_FLOOR: float = 2.0


def severity_grid() -> FloatArray:
    """The severities each curve is evaluated at, 0 to :data:`S_MAX`. [-]"""
    return np.linspace(0.0, S_MAX, round(S_MAX / S_STEP) + 1)


def signature_curve(x: FloatArray, severity: FloatArray, grid: FloatArray) -> FloatArray:
    """One class's curve at the severities ``grid``: medians per severity, origin at 0.

    Parameters
    ----------
    x : ndarray of shape (n_rows, n_features)
        Whitened residuals of the class's rows. [-]
    severity : ndarray of shape (n_rows,)
        Each row's severity (the curve's abscissa). [-]
    grid : ndarray
        Severities to evaluate the curve at. [-]

    Returns
    -------
    ndarray of shape (len(grid), n_features)
        The curve: piecewise linear through the origin and the level medians, the last
        segment extended linearly. [-]

    Examples
    --------
    >>> x = np.array([[1.0, 0.0], [3.0, 0.0]]); s = np.array([0.5, 0.5])
    >>> signature_curve(x, s, np.array([0.0, 0.5, 1.0]))[:, 0].tolist()
    [0.0, 2.0, 4.0]
    """
    levels = np.unique(severity[np.isfinite(severity) & (severity > 0.0)])
    if levels.size == 0:  # no severity: one node at 1
        levels = np.array([1.0])
        severity = np.ones_like(severity)
    xs = np.r_[0.0, levels]
    nodes = np.vstack([np.zeros(x.shape[1])] + [np.median(x[severity == s], axis=0)
                                                for s in levels])  # fmt: skip
    out = np.empty((grid.size, x.shape[1]))
    slope = (nodes[-1] - nodes[-2]) / (xs[-1] - xs[-2])
    for j in range(x.shape[1]):
        out[:, j] = np.interp(grid, xs, nodes[:, j])
    beyond = grid > xs[-1]
    out[beyond] = nodes[-1] + (grid[beyond] - xs[-1])[:, None] * slope
    return out


class SignatureGLR(ConformalStatisticMixin, OutlierMixin, BaseEstimator):  # type: ignore[misc]
    """GLR of every library fault signature against health (+1 healthy, -1 faulty).

    Parameters
    ----------
    false_alarm_rate : float
        Probability of calling a healthy run faulty, in (0, 1) (:meth:`calibrate`). [-]
    per_class : str
        Every class against its own healthy noise (module docstring): ``"variance"`` divides
        each ``g_f`` by the healthy second moment of the projection on its curve (max-T of
        Westfall and Young 1993), ``"tail"`` maps it to its healthy ``-log p_f`` (exponential
        tail beyond :data:`TAIL_QUANTILE`), ``"none"``: one common scale, ``G = max_f g_f``.
    covariance : str
        Whitening beyond the per-residual ``scale``: ``"diagonal"`` (none), ``"ledoit_wolf"``
        or ``"oas"`` (the shrunk covariance of the healthy calibration rows).
    n_splits : int
        Folds of the cross-fitted calibration scores (when the statistic depends on the
        calibration rows). [-]

    Attributes
    ----------
    classes_ : list of str
        The classes (one curve each).
    scale_ : ndarray
        Whitening scale of each residual (healthy scatter). [-]
    grid_ : ndarray
        Severities of the curve points. [-]
    curves_ : ndarray of shape (n_classes, len(grid_), n_features)
        Signature curves in the residuals divided by ``scale_``. [-]
    whitening_ : ndarray of shape (n_features, n_features)
        ``S^(-1/2)`` applied after ``scale_`` (the identity for ``"diagonal"``). [-]
    tail_start_ : ndarray of shape (n_classes,)
        ``u_f``, the healthy :data:`TAIL_QUANTILE` of ``g_f`` (``"tail"``; zeros otherwise). [-]
    class_scale_ : ndarray of shape (n_classes,)
        ``v_f`` (``"variance"``) or the tail scale ``beta_f`` (``"tail"``); ones for
        ``"none"``. [-]
    oof_scores_ : ndarray
        Cross-fitted statistic of each calibration row, in their order. [-]
    calibration_scores_ : ndarray
        Sorted ``oof_scores_``. [-]
    threshold_ : float
        Statistic above which a run is faulty. [-]
    offset_ : float
        ``-threshold_``. [-]
    """

    def __init__(
        self,
        false_alarm_rate: float = 0.01,
        per_class: str = "none",
        covariance: str = "diagonal",
        n_splits: int = 5,
    ) -> None:
        self.false_alarm_rate = false_alarm_rate
        self.per_class = per_class
        self.covariance = covariance
        self.n_splits = n_splits

    def fit(self, X: Any, y: Any = None, severity: Any = None, scale: Any = None,
            healthy: Any = None) -> SignatureGLR:  # fmt: skip
        """Build the curves from faulty rows and calibrate the threshold on healthy rows.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Residuals (healthy sigmas; NaN read as the healthy 0) of the faulty library rows,
            best with their noise removed or re-drawn
            (:func:`~pumpfdi.diagnosis.diagnoser.transplant_noise`). [-]
        y : array-like of shape (n_samples,)
            Class of each row.
        severity : array-like or None
            Severity of each row (``None``: one node per class). [-]
        scale : array-like or None
            Healthy scatter of each residual (``None``: 1). [-]
        healthy : array-like or None
            Healthy residual rows for the threshold, the whitening and ``v_f`` (``None``: the
            rows ``X`` themselves, an outlier detector of the training rows' own scatter; the
            Diagnoser always passes its healthy calibration runs). [-]

        Returns
        -------
        SignatureGLR
            ``self``.
        """
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan")
        a = float(self.false_alarm_rate)
        if not 0.0 < a < 1.0:
            raise ValueError(f"false_alarm_rate must be in (0, 1), got {self.false_alarm_rate!r}")
        if self.covariance not in COVARIANCES:
            raise ValueError(
                f"covariance must be one of {', '.join(COVARIANCES)}, got {self.covariance!r}"
            )
        if self.per_class not in PER_CLASS:
            raise ValueError(
                f"per_class must be one of {', '.join(PER_CLASS)}, got {self.per_class!r}"
            )
        if not (isinstance(self.n_splits, (int, np.integer)) and self.n_splits >= 2):
            raise ValueError(f"n_splits must be an int >= 2, got {self.n_splits!r}")
        n, p = x.shape
        if n < 2:
            raise ValueError(f"SignatureGLR needs at least 2 rows, got n_samples={n}")
        labels = np.zeros(n, dtype=int).astype(str) if y is None else np.asarray(y).astype(str)
        sev = np.ones(n) if severity is None else np.asarray(severity, dtype=np.float64)
        sc = np.ones(p) if scale is None else np.asarray(scale, dtype=np.float64)
        if sc.shape != (p,) or not np.all(np.isfinite(sc) & (sc > 0.0)):
            raise ValueError(f"scale must be {p} positive numbers")
        self.scale_ = sc
        self.grid_ = severity_grid()
        w = np.nan_to_num(x, nan=0.0) / sc
        self.classes_ = sorted(set(labels.tolist()))
        self.curves_ = np.stack(
            [signature_curve(w[labels == c], sev[labels == c], self.grid_) for c in self.classes_]
        )
        return self.calibrate(x if healthy is None else healthy)

    def _parameters(self, h: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Whitening ``S^(-1/2)`` and each class's ``(u_f, beta_f)`` from healthy rows ``h``
        (already divided by ``scale_``): :meth:`_standardise` maps ``g_f`` through them."""
        p = h.shape[1]
        white = np.eye(p)
        if self.covariance != "diagonal" and h.shape[0] >= 2:
            from sklearn.covariance import OAS, LedoitWolf

            est = LedoitWolf if self.covariance == "ledoit_wolf" else OAS
            cov = est(assume_centered=True).fit(h).covariance_
            lam, vec = np.linalg.eigh(0.5 * (cov + cov.T))
            lam = np.maximum(lam, EIG_FLOOR * max(float(lam.max()), EIG_FLOOR))
            white = (vec / np.sqrt(lam)) @ vec.T
        k = len(self.classes_)
        u, beta = np.zeros(k), np.ones(k)
        if self.per_class == "variance":
            first = self.curves_[:, 1, :] @ white.T  # the first segment (s = one grid step)
            norm = np.linalg.norm(first, axis=1)
            unit = first / np.where(norm > 0.0, norm, 1.0)[:, None]
            v = np.mean((h @ white.T @ unit.T) ** 2, axis=0)
            beta = np.where((norm > 0.0) & (v > 0.0), v, 1.0)
        elif self.per_class == "tail":
            g, _ = self._class_glr(h, white)
            u = np.quantile(g, TAIL_QUANTILE, axis=0)
            for j in range(k):
                excess = g[:, j][g[:, j] > u[j]] - u[j]
                beta[j] = excess.mean() if excess.size >= MIN_EXCEEDANCES else 0.0
            beta = np.maximum(beta, TAIL_SCALE_FLOOR)
        return white, u, beta

    def _standardise(self, g: FloatArray, u: FloatArray, beta: FloatArray) -> FloatArray:
        """Each class's ``g_f`` as its healthy ``-log p_f`` (``"tail"``), ``g_f / v_f``
        (``"variance"``) or ``g_f`` (``"none"``); the statistic is their maximum. [-]"""
        if self.per_class != "tail":
            out: FloatArray = g / beta[None, :]
            return out
        body = np.where(u[None, :] > 0.0, np.minimum(g, u[None, :]) / np.where(u > 0.0, u, 1.0),
                        0.0)  # fmt: skip
        out = -math.log(1.0 - TAIL_QUANTILE) * body + np.maximum(g - u[None, :], 0.0) / beta
        return out

    def _class_glr(
        self, w: FloatArray, white: FloatArray
    ) -> tuple[FloatArray, npt.NDArray[np.intp]]:
        """``g_f`` and the maximising grid index of rows ``w`` (divided by ``scale_``)."""
        curves = self.curves_ @ white.T
        norm2 = np.einsum("kgj,kgj->kg", curves, curves)
        v = 2.0 * np.einsum("ij,kgj->ikg", w @ white.T, curves) - norm2[None, :, :]
        best = np.argmax(v, axis=2)
        g: FloatArray = np.take_along_axis(v, best[:, :, None], axis=2)[:, :, 0]
        return g, best

    def calibrate(self, X: Any) -> SignatureGLR:
        """Whitening, class scales and the conformal threshold from healthy rows held apart
        from the curves' fit (split conformal, as
        :meth:`~pumpfdi.diagnosis.detect.HealthDetector.recalibrate`; the scores cross-fitted
        in ``n_splits`` folds when the statistic depends on these rows).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Healthy residual rows (healthy sigmas; NaN read as 0). [-]

        Returns
        -------
        SignatureGLR
            ``self``.
        """
        from sklearn.model_selection import KFold

        h = np.nan_to_num(np.asarray(X, dtype=np.float64), nan=0.0) / self.scale_
        n = h.shape[0]
        self.whitening_, self.tail_start_, self.class_scale_ = self._parameters(h)
        if self.per_class != "none" or self.covariance != "diagonal":
            scores = np.empty(n)
            k = min(int(self.n_splits), n)
            for train, test in KFold(k, shuffle=True, random_state=0).split(h):
                white, u, beta = self._parameters(h[train])
                g, _ = self._class_glr(h[test], white)
                scores[test] = self._standardise(g, u, beta).max(axis=1)
        else:  # nothing estimated from these rows: their statistic as it is
            g, _ = self._class_glr(h, self.whitening_)
            scores = g.max(axis=1)
        self.oof_scores_ = scores
        self.calibration_scores_ = np.sort(scores)
        self.threshold_ = conformal_threshold(scores, float(self.false_alarm_rate))
        self.offset_ = -self.threshold_
        return self

    def _whiten(self, X: Any) -> FloatArray:
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        out: FloatArray = np.nan_to_num(x, nan=0.0) / self.scale_
        return out

    def class_glr(self, X: Any) -> tuple[FloatArray, FloatArray]:
        """Per class: ``g_f`` (whitened, not divided by ``v_f``) and the severity that
        maximises it.

        Returns
        -------
        g : ndarray of shape (n_samples, n_classes)
            ``max_s 2 x . d_f(s) - ||d_f(s)||^2`` (0 at ``s = 0``, so never negative). [-]
        severity : ndarray of shape (n_samples, n_classes)
            The maximising severity. [-]
        """
        g, best = self._class_glr(self._whiten(X), self.whitening_)
        s: FloatArray = self.grid_[best]
        return g, s

    def statistic(self, X: Any) -> FloatArray:
        """The GLR of the best-fitting signature, each class standardised against its own
        healthy noise (``per_class``: ``g_f / v_f`` or ``-log p_f``; ``g_f`` for ``"none"``). [-]"""
        g = self.class_glr(X)[0]
        out: FloatArray = self._standardise(g, self.tail_start_, self.class_scale_).max(axis=1)
        return out

    def unexplained(self, X: Any) -> FloatArray:
        """``min_f ||x - d_f(s_f)||^2``: what the best-fitting signature leaves. [-]"""
        w = self._whiten(X) @ self.whitening_.T
        g, _ = self.class_glr(X)
        out: FloatArray = np.einsum("ij,ij->i", w, w) - g.max(axis=1)
        return out

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True
        return tags


class CurveSeverity(RegressorMixin, BaseEstimator):  # type: ignore[misc]
    """Severity of one fault: the maximiser of its GLR along its signature curve.

    ``s_hat = argmax_s [2 x . d(s) - ||d(s)||^2]`` (:class:`SignatureGLR`, one class), the
    maximum-likelihood severity under the healthy noise, with a conformal interval like
    :class:`~pumpfdi.diagnosis.severity.SeverityRegressor`'s: the absolute errors of the
    training rows with the curve rebuilt without their severity level (leave one level out: a
    pump's severity lies between the library's levels; the end levels are extrapolated, a
    conservative error), half-width their ``ceil((n + 1) coverage)``-th smallest.

    Parameters
    ----------
    coverage : float
        Coverage of :meth:`predict_interval`, in (0, 1). [-]

    Attributes
    ----------
    scale_ : ndarray
        Whitening scale of each residual. [-]
    grid_ : ndarray
        Severities of the curve points. [-]
    curve_ : ndarray of shape (len(grid_), n_features)
        The whitened curve. [-]
    oof_abs_error_ : ndarray
        Leave-one-level-out absolute errors of the training rows. [-]
    halfwidth_ : float
        Conformal half-width of the interval. [-]
    """

    def __init__(self, coverage: float = 0.9) -> None:
        self.coverage = coverage

    def fit(self, X: Any, y: Any, scale: Any = None) -> CurveSeverity:
        """Fit on one fault's rows (residuals with realistic noise) and their severities.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Residuals (healthy sigmas; NaN read as 0). [-]
        y : array-like of shape (n_samples,)
            Severities. [-]
        scale : array-like or None
            Healthy scatter of each residual (``None``: 1). [-]

        Returns
        -------
        CurveSeverity
            ``self``.
        """
        from pumpfdi.diagnosis.severity import MIN_LEVELS, conformal_halfwidth

        x, s = validate_data(self, X, y, dtype=np.float64, ensure_all_finite="allow-nan",
                             y_numeric=True)  # fmt: skip
        if not 0.0 < float(self.coverage) < 1.0:
            raise ValueError(f"coverage must be in (0, 1), got {self.coverage!r}")
        p = x.shape[1]
        sc = np.ones(p) if scale is None else np.asarray(scale, dtype=np.float64)
        if sc.shape != (p,) or not np.all(np.isfinite(sc) & (sc > 0.0)):
            raise ValueError(f"scale must be {p} positive numbers")
        self.scale_ = sc
        self.grid_ = severity_grid()
        w = np.nan_to_num(x, nan=0.0) / sc
        s = np.asarray(s, dtype=np.float64)
        self.curve_ = signature_curve(w, s, self.grid_)
        levels = np.unique(s)
        err = np.full(len(s), np.nan)
        if levels.size >= MIN_LEVELS:
            for lv in levels:
                out = s == lv
                curve = signature_curve(w[~out], s[~out], self.grid_)
                err[out] = np.abs(self._argmax(w[out], curve) - s[out])
        else:  # too few levels to leave one out: in-sample errors (optimistic)
            err = np.abs(self._argmax(w, self.curve_) - s)
        self.oof_abs_error_ = err
        self.halfwidth_ = conformal_halfwidth(err, float(self.coverage))
        return self

    def _argmax(self, w: FloatArray, curve: FloatArray) -> FloatArray:
        v = 2.0 * w @ curve.T - np.einsum("gj,gj->g", curve, curve)[None, :]
        out: FloatArray = self.grid_[np.argmax(v, axis=1)]
        return out

    def predict(self, X: Any) -> FloatArray:
        """Severity estimates, clipped to [0, 1]. [-]"""
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        out: FloatArray = np.clip(self._argmax(np.nan_to_num(x, nan=0.0) / self.scale_,
                                               self.curve_), 0.0, 1.0)  # fmt: skip
        return out

    def predict_interval(self, X: Any, extra_halfwidth: float = 0.0) -> FloatArray:
        """``(n, 2)`` conformal intervals ``[s - q, s + q]`` clipped to [0, 1]. [-]"""
        s = self.predict(X)
        q = self.halfwidth_ + float(extra_halfwidth)
        out: FloatArray = np.clip(np.column_stack([s - q, s + q]), 0.0, 1.0)
        return out

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True
        return tags
