"""Novelty (a run unlike every library fault -> ``unknown``) and the nearest signatures.

:class:`SignatureNovelty` is a scikit-learn outlier detector (+1 known, -1 novel) built on the
structured-residual idea of model-based FDI (``003_d91e7a90c08e2f43.txt`` sec. 1.2: each fault
has its signature; Gertler, *Fault Detection and Diagnosis in Engineering Systems*, Marcel
Dekker 1998, ch. 6-7): each library class (a single fault, or a pair) is a **signature curve**
in the space of compressed residuals ``u = asinh(z / 3)``: the polyline from the healthy origin
through the class's residual vector at each of its severity levels. A run of a known
fault at any severity or condition lies near its fault's curve; a fault the library lacks
moves the residuals in a direction no curve takes.

**The curves follow the operating condition** (``n_conditions`` > 0: the last columns of ``X``
are the run's condition, as for :class:`.residuals.NominalResiduals`). Residuals remove the
healthy pump's dependence on the condition, not the fault's: a leakage fault's flow residual
scales with the viscosity (``003_d91e7a90c08e2f43.txt`` eq. 3), a compliance fault's decay with
the line pressure. Each node is therefore the least-squares plane ``a + B c`` of the level's
rows over the standardised condition ``c`` (the median, ``B = 0``, where a level has fewer than
:data:`MIN_CONDITIONAL_ROWS` rows or one condition), and a run is compared with the curve at its
own condition. Measured on campaign 20261225 (benchmarks/RESULTS.md, "Novelty 1.6.0"): a
left-out pre-charge loss flagged in 8 of 20 runs against 4 (the length score), 15 against 2
(the largest residual), aeration 14 against 7-8.

The score of a run is its whitened residual to the nearest point of the nearest curve (the
last segment extended by half its length, for severities a little beyond the library's), each
residual divided by the pooled within-level scatter of ``u`` about the nodes (how far rows of
one class and severity spread over conditions and noise seeds), floored at the healthy scatter
(``z`` = 1 sigma, ``u`` = 1/3). ``norm="max"`` (the default) scores the largest single
residual of that difference, ``norm="l2"`` its length. The maximum is the structured-residual
test (Gertler 1998, ch. 6-7: each residual against its own threshold): a fault the library
lacks typically fires one or two residuals no known fault moves, and the length over 26
residuals buries a 6-sigma component under the other residuals' noise (``E|n|^2 = p``), while
the maximum of ``p`` unit residuals grows only as ``sqrt(2 log p)``.

The threshold is conformal, like the detector's (:mod:`pumpfdi.diagnosis.detect`): the
scores of the library's own faulty rows with the curves rebuilt without their operating
condition (``groups``), and the ``ceil((n + 1)(1 - alpha))``-th smallest, so a known fault's
run is called unknown with probability about ``alpha`` (for runs like the library's: at
severities between the library's levels the curve's chords add a little distance).

A fault that can sit in several places (which valve leaks, which piston is worn) can be given
one curve per place (``scope`` in :meth:`SignatureNovelty.fit`: one intercept per place,
condition slopes shared); the Diagnoser leaves it off (measured:
:data:`pumpfdi.diagnosis.diagnoser.NOVELTY_BY_SCOPE`).

:meth:`SignatureNovelty.nearest` returns the nearest library rows (the explanation).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, OutlierMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from pumpfdi.diagnosis.classify import COMPRESS_SCALE
from pumpfdi.diagnosis.detect import (
    ConformalStatisticMixin,
    conformal_threshold,
    weighted_conformal_threshold,
)

FloatArray = npt.NDArray[np.float64]
#: Extension of a curve's last segment beyond its largest severity (fraction of its length).
EXTEND: float = 0.5
#: Fewest rows of one class and severity level for a node that follows the condition (below,
#: the level's median): a plane over 3 conditions needs 4 rows, and twice that to be more than
#: an interpolation of noise. [-]
MIN_CONDITIONAL_ROWS: int = 8
#: Distances of a run to a curve: ``"max"`` (largest residual) or ``"l2"`` (length).
NORMS: tuple[str, ...] = ("max", "l2")


def _compress(x: FloatArray) -> FloatArray:
    out: FloatArray = np.nan_to_num(np.arcsinh(x / COMPRESS_SCALE), nan=0.0)
    return out


def _curves(
    u: FloatArray,
    labels: npt.NDArray[Any],
    severity: FloatArray,
    floor: float = 1.0 / COMPRESS_SCALE,
    cond: FloatArray | None = None,
    scope: npt.NDArray[Any] | None = None,
) -> tuple[list[tuple[FloatArray, FloatArray]], FloatArray]:
    """Nodes per class and scope (origin first) as ``(a, B)``, the node at condition ``c``
    being ``a + c @ B`` (``a`` of shape (levels + 1, p), ``B`` of shape (levels + 1, q, p)),
    and the pooled within-level scatter about the nodes.

    Where a class's rows hold several scopes (which valve leaks, which piston is worn), each
    level is fitted with one intercept per scope and condition slopes shared by them (a
    fault's dependence on the condition is the fault's; where it sits is the scope's), and
    the class gives one curve per scope; a scope missing at a level takes the level's mean
    intercept there."""
    c = np.zeros((u.shape[0], 0)) if cond is None else cond
    sc = np.zeros(u.shape[0], dtype=int) if scope is None else np.asarray(scope)
    q = c.shape[1]
    curves, dev = [], []
    for lb in np.unique(labels):
        rows = labels == lb
        scopes = np.unique(sc[rows])
        a = {k: [np.zeros(u.shape[1])] for k in range(scopes.size)}
        b = [np.zeros((q, u.shape[1]))]
        for s in np.unique(severity[rows]):
            lvl = rows & (severity == s)
            onehot = (sc[lvl][:, None] == scopes[None, :]).astype(np.float64)
            present = onehot.sum(axis=0) > 0
            onehot = onehot[:, present]
            varies = q > 0 and bool(np.all(np.ptp(c[lvl], axis=0) > 0.0))
            if varies and lvl.sum() >= MIN_CONDITIONAL_ROWS + onehot.shape[1] - 1:
                design = np.hstack([onehot, c[lvl]])
                coef = np.linalg.lstsq(design, u[lvl], rcond=None)[0]
                icpt, slope = coef[: onehot.shape[1]], coef[onehot.shape[1] :]
                dev.append(u[lvl] - design @ coef)
            else:
                who = np.argmax(onehot, axis=1)
                icpt = np.array(
                    [np.median(u[lvl][who == j], axis=0) for j in range(onehot.shape[1])]
                )
                slope = np.zeros((q, u.shape[1]))
                dev.append(u[lvl] - icpt[who])
            mean_icpt = icpt.mean(axis=0)
            full = np.tile(mean_icpt, (scopes.size, 1))
            full[present] = icpt
            for k in range(scopes.size):
                a[k].append(full[k])
            b.append(slope)
        for k in range(scopes.size):
            curves.append((np.asarray(a[k]), np.asarray(b)))
    d = np.vstack(dev) if dev else np.zeros((1, u.shape[1]))
    scale = 1.4826 * np.median(np.abs(d), axis=0)  # robust standard deviation
    # no signature is known better than the healthy scatter: z ~ 1 sigma is u ~ 1/3
    return curves, np.maximum(scale, floor)


def _distance(
    p: FloatArray,
    curves: list[tuple[FloatArray, FloatArray]],
    scale: FloatArray,
    cond: FloatArray | None = None,
    norm: str = "max",
) -> FloatArray:
    """Whitened distance of each row of ``p`` to the nearest curve at the row's condition.

    Along each curve the point of least squares; its difference's largest residual
    (``"max"``) or length (``"l2"``); the smallest over the curves."""
    c = np.zeros((p.shape[0], 0)) if cond is None else cond
    qn = p / scale
    best = np.full(p.shape[0], np.inf)
    for a, b in curves:
        w = (a[None, :, :] + np.einsum("nq,lqp->nlp", c, b)) / scale  # (n, levels + 1, p)
        n_nodes = w.shape[1]
        curve_l2 = np.full(p.shape[0], np.inf)
        curve = np.full(p.shape[0], np.inf)
        for i in range(max(n_nodes - 1, 1)):
            start = w[:, i]
            t = np.zeros(len(qn))
            ab = np.zeros_like(start)
            if n_nodes > 1:
                ab = w[:, i + 1] - start
                den = np.einsum("np,np->n", ab, ab)
                hi = 1.0 + EXTEND if i == n_nodes - 2 else 1.0
                proj = np.einsum("np,np->n", qn - start, ab)
                t = np.clip(proj / np.where(den > 0.0, den, 1.0), 0.0, hi) * (den > 0.0)
            r = qn - (start + t[:, None] * ab)
            l2 = np.linalg.norm(r, axis=1)
            closer = l2 < curve_l2
            curve_l2 = np.where(closer, l2, curve_l2)
            curve = np.where(closer, np.abs(r).max(axis=1) if norm == "max" else l2, curve)
        best = np.minimum(best, curve)
    return best


class SignatureNovelty(ConformalStatisticMixin, OutlierMixin, BaseEstimator):  # type: ignore[misc]
    """Known fault signature or novel, with a conformal rate of wrongly calling it novel.

    Parameters
    ----------
    novelty_rate : float
        Probability of calling a known fault's run novel, in (0, 1). [-]
    n_splits : int
        Folds of the out-of-condition scores when no groups are given. [-]
    covariance : str
        ``"diagonal"``: the compressed residuals as they are; ``"ledoit_wolf"``: first
        multiplied by ``S^(-1/2)``, ``S`` the Ledoit-Wolf shrunk covariance (Ledoit and Wolf,
        J. Multivar. Anal. 88(2), 2004) of the compressed healthy rows passed to :meth:`fit`
        (the calibration runs between the grid points), so the distances are measured against
        the healthy correlation; the floor of the scatter is then 1 (the healthy scatter).
    n_conditions : int
        The last ``n_conditions`` columns of ``X`` are the operating condition the curves
        follow (0: condition-free curves, the levels' medians). [-]
    norm : str
        ``"max"``: the largest residual of a run's difference to the nearest curve point;
        ``"l2"``: its length.

    Attributes
    ----------
    curves_ : list of tuple of ndarray
        Each class's signature curve as ``(a, B)``: the node at the standardised condition
        ``c`` is ``a + c @ B`` (compressed residuals, origin first). [-]
    cond_mean_, cond_scale_ : ndarray
        Standardisation of the condition columns (mean, standard deviation). [unit of the
        condition]
    scale_ : ndarray
        Pooled within-level scatter of the compressed residuals. [-]
    library_ : ndarray
        Compressed (and whitened) residuals of the library rows (for :meth:`nearest`). [-]
    whitening_ : ndarray of shape (n_features, n_features)
        ``S^(-1/2)`` of the compressed healthy rows (the identity for ``"diagonal"``). [-]
    floor_ : float
        Smallest scatter of a compressed residual (the healthy scatter). [-]
    calibration_scores_ : ndarray
        Out-of-condition scores of the library rows (sorted). [-]
    threshold_ : float
        Score above which a run is novel. [-]
    offset_ : float
        ``-threshold_``. [-]
    """

    def __init__(
        self,
        novelty_rate: float = 0.02,
        n_splits: int = 5,
        covariance: str = "diagonal",
        n_conditions: int = 0,
        norm: str = "max",
    ) -> None:
        self.novelty_rate = novelty_rate
        self.n_splits = n_splits
        self.covariance = covariance
        self.n_conditions = n_conditions
        self.norm = norm

    def _split(self, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Residual columns and standardised condition columns of ``x``."""
        k = int(self.n_conditions)
        c = (x[:, x.shape[1] - k :] - self.cond_mean_) / self.cond_scale_
        return x[:, : x.shape[1] - k], c

    def fit(
        self,
        X: Any,
        y: Any = None,
        groups: Any = None,
        severity: Any = None,
        healthy: Any = None,
        sample_weight: Any = None,
        scope: Any = None,
    ) -> SignatureNovelty:
        """Fit on the residual features of the library's faulty rows.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features + n_conditions)
            Residual features (NaN read as the healthy 0) [-], then the operating condition
            (finite) [unit of each condition].
        y : array-like of shape (n_samples,) or None
            Class label of each row (``None``: one class).
        groups : array-like or None
            Operating-condition labels (whole conditions left out for the threshold).
        severity : array-like or None
            Severity of each row (its curve node); ``None``: one node per class. [-]
        healthy : array-like or None
            Healthy residual rows for the whitening (``covariance="ledoit_wolf"``; ``None``:
            no whitening). [-]
        sample_weight : array-like or None
            Weight of each row in the threshold (the weighted conformal quantile,
            :func:`.detect.weighted_conformal_threshold`: a class stands for the runs to come
            by its prior, not by its number of rows); ``None``: equal weights. [-]
        scope : array-like or None
            Where in the pump each row's fault sits (e.g. which valve leaks, which piston is
            worn; any hashable label): a class whose rows hold several scopes gets one curve
            per scope (:func:`_curves`); ``None``: one curve per class.

        Returns
        -------
        SignatureNovelty
            ``self``.
        """
        from sklearn.model_selection import GroupKFold, KFold

        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan")
        if not 0.0 < float(self.novelty_rate) < 1.0:
            raise ValueError(f"novelty_rate must be in (0, 1), got {self.novelty_rate!r}")
        n = x.shape[0]
        if n < 3:
            raise ValueError(f"SignatureNovelty needs at least 3 rows, got n_samples={n}")
        if self.covariance not in ("diagonal", "ledoit_wolf"):
            raise ValueError(f"covariance must be diagonal or ledoit_wolf, got {self.covariance!r}")
        if self.norm not in NORMS:
            raise ValueError(f"norm must be one of {', '.join(NORMS)}, got {self.norm!r}")
        k = self.n_conditions
        if not (isinstance(k, (int, np.integer)) and 0 <= k < x.shape[1]):
            raise ValueError(
                f"n_conditions must be an int in [0, n_features), got {k!r} for "
                f"{x.shape[1]} feature(s)"
            )
        cond_raw = x[:, x.shape[1] - k :]
        if not np.isfinite(cond_raw).all():
            raise ValueError("SignatureNovelty: the condition columns must be finite")
        self.cond_mean_ = cond_raw.mean(axis=0)
        sd = cond_raw.std(axis=0)
        self.cond_scale_ = np.where(sd > 0.0, sd, 1.0)
        x, cond = self._split(x)
        p = x.shape[1]
        self.whitening_ = np.eye(p)
        floor = 1.0 / COMPRESS_SCALE
        if self.covariance == "ledoit_wolf" and healthy is not None:
            from sklearn.covariance import LedoitWolf

            h = _compress(np.asarray(healthy, dtype=np.float64))
            cov = LedoitWolf(assume_centered=True).fit(h).covariance_
            lam, vec = np.linalg.eigh(0.5 * (cov + cov.T))
            lam = np.maximum(lam, 1e-9 * max(float(lam.max()), 1e-9))
            self.whitening_ = (vec / np.sqrt(lam)) @ vec.T
            floor = 1.0
        self.floor_ = floor
        u = _compress(x) @ self.whitening_.T
        labels = np.zeros(n, dtype=int) if y is None else np.asarray(y)
        sev = np.ones(n) if severity is None else np.asarray(severity, dtype=np.float64)
        sc = None if scope is None else np.asarray(scope).astype(str)
        scores = np.empty(n)
        if groups is not None and len(np.unique(groups)) >= 2:
            k = min(max(int(self.n_splits), 2), len(np.unique(groups)))
            split = GroupKFold(k).split(u, groups=np.asarray(groups))
        else:
            split = KFold(min(max(int(self.n_splits), 2), n), shuffle=True, random_state=0).split(u)
        for train, test in split:
            curves, scale = _curves(
                u[train], labels[train], sev[train], floor, cond[train],
                None if sc is None else sc[train],
            )  # fmt: skip
            scores[test] = _distance(u[test], curves, scale, cond[test], self.norm)
        self._set_threshold(scores, sample_weight)
        self.curves_, self.scale_ = _curves(u, labels, sev, floor, cond, sc)
        self.library_ = u
        return self

    def recalibrate(self, X: Any, sample_weight: Any = None) -> SignatureNovelty:
        """Split-conformal threshold from known-fault rows held apart from the curves.

        The curves, whitening and scale stay as fitted; the threshold becomes the (weighted)
        conformal ``1 - novelty_rate`` quantile of the rows' scores (``calibration_scores_``
        their sorted scores). For a new run of a library fault exchangeable with these rows
        the probability of calling it unknown is at most ``novelty_rate`` (Vovk et al. 2005,
        ch. 4), whatever rows the curves came from: the shipped diagnosis library fits the
        curves on its grid of severities and conditions and calibrates on faulty runs drawn
        between them (:func:`pumpfdi.diagnosis.diagnoser.faulty_calibration_rows`), where
        the cross-fitted scores of the grid's own rows sit on the curves' nodes.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features + n_conditions)
            Residual features and conditions of faulty calibration rows, as in :meth:`fit`.
        sample_weight : array-like or None
            Weight of each row in the quantile (a class's prior over its number of rows);
            ``None``: equal weights. [-]

        Returns
        -------
        SignatureNovelty
            ``self``.
        """
        self._set_threshold(self.novelty_score(X), sample_weight)
        return self

    def _set_threshold(self, scores: FloatArray, sample_weight: Any) -> None:
        """The (weighted) conformal ``1 - novelty_rate`` quantile of calibration scores."""
        self.calibration_scores_ = np.sort(scores)
        if sample_weight is None:
            self.threshold_ = conformal_threshold(scores, float(self.novelty_rate))
        else:
            self.threshold_ = weighted_conformal_threshold(
                scores, np.asarray(sample_weight, dtype=np.float64), float(self.novelty_rate)
            )
        self.offset_ = -self.threshold_

    def novelty_score(self, X: Any) -> FloatArray:
        """Whitened distance of each run to the nearest signature curve at its condition. [-]"""
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        z, cond = self._split(x)
        if not np.isfinite(cond).all():
            raise ValueError("SignatureNovelty: the condition columns must be finite")
        return _distance(_compress(z) @ self.whitening_.T, self.curves_, self.scale_, cond,
                         self.norm)  # fmt: skip

    def ratio(self, X: Any) -> FloatArray:
        """The score (name kept for the Diagnosis's ``novelty.ratio``). [-]"""
        return self.novelty_score(X)

    def statistic(self, X: Any) -> FloatArray:
        """The novelty score (:meth:`novelty_score`). [-]"""
        return self.novelty_score(X)

    def nearest(self, X: Any, k: int = 3) -> tuple[FloatArray, npt.NDArray[np.int64]]:
        """Whitened distances and indices of the ``k`` nearest library rows of each run."""
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        q = (_compress(self._split(x)[0]) @ self.whitening_.T) / self.scale_
        lib = self.library_ / self.scale_
        d = np.linalg.norm(q[:, None, :] - lib[None, :, :], axis=2)
        kk = min(k, lib.shape[0])
        idx = np.argsort(d, axis=1)[:, :kk]
        return np.take_along_axis(d, idx, axis=1), idx

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True
        return tags
