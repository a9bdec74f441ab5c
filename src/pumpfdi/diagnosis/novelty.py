"""Novelty (a run unlike every library fault -> ``unknown``) and the nearest signatures.

:class:`SignatureNovelty` is a scikit-learn outlier detector (+1 known, -1 novel) built on the
structured-residual idea of model-based FDI (``003_d91e7a90c08e2f43.txt`` sec. 1.2: each fault
has its signature; Gertler, *Fault Detection and Diagnosis in Engineering Systems*, Marcel
Dekker 1998, ch. 6-7): each library class (a single fault, or a pair) is a **signature curve**
in the space of compressed residuals ``u = asinh(z / 3)``: the polyline from the healthy origin
through the class's median residual vector at each of its severity levels. A run of a known
fault at any severity or condition lies near its fault's curve; a fault the library lacks
moves the residuals in a direction no curve takes.

The score of a run is its distance to the nearest curve (the last segment extended by half
its length, for severities a little beyond the library's), each residual divided by the
pooled within-level scatter of ``u`` (how far rows of one class and severity spread over
conditions and noise seeds), floored at the healthy scatter (``z`` = 1 sigma, ``u`` = 1/3).

The threshold is conformal, like the detector's (:mod:`pumpfdi.diagnosis.detect`): the
scores of the library's own faulty rows with the curves rebuilt without their operating
condition (``groups``), and the ``ceil((n + 1)(1 - alpha))``-th smallest, so a known fault's
run is called unknown with probability about ``alpha`` (for runs like the library's: at
severities between the library's levels the curve's chords add a little distance).

:meth:`SignatureNovelty.nearest` returns the nearest library rows (the explanation).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, OutlierMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from pumpfdi.diagnosis.classify import COMPRESS_SCALE
from pumpfdi.diagnosis.detect import ConformalStatisticMixin, conformal_threshold

FloatArray = npt.NDArray[np.float64]
#: Extension of a curve's last segment beyond its largest severity (fraction of its length).
EXTEND: float = 0.5


def _compress(x: FloatArray) -> FloatArray:
    out: FloatArray = np.nan_to_num(np.arcsinh(x / COMPRESS_SCALE), nan=0.0)
    return out


def _curves(
    u: FloatArray,
    labels: npt.NDArray[Any],
    severity: FloatArray,
    floor: float = 1.0 / COMPRESS_SCALE,
) -> tuple[list[FloatArray], FloatArray]:
    """Polyline nodes per class (origin first) and the pooled within-level scatter."""
    curves, dev = [], []
    for lb in np.unique(labels):
        rows = labels == lb
        nodes = [np.zeros(u.shape[1])]
        for s in np.unique(severity[rows]):
            lvl = rows & (severity == s)
            med = np.median(u[lvl], axis=0)
            nodes.append(med)
            dev.append(u[lvl] - med)
        curves.append(np.asarray(nodes))
    d = np.vstack(dev) if dev else np.zeros((1, u.shape[1]))
    scale = 1.4826 * np.median(np.abs(d), axis=0)  # robust standard deviation
    # no signature is known better than the healthy scatter: z ~ 1 sigma is u ~ 1/3
    return curves, np.maximum(scale, floor)


def _distance(p: FloatArray, curves: list[FloatArray], scale: FloatArray) -> FloatArray:
    """Whitened distance of each row of ``p`` to the nearest curve."""
    q = p / scale
    best = np.full(p.shape[0], np.inf)
    for nodes in curves:
        w = nodes / scale
        for i in range(len(w) - 1):
            a, b = w[i], w[i + 1]
            ab = b - a
            den = float(ab @ ab)
            hi = 1.0 + EXTEND if i == len(w) - 2 else 1.0
            t = np.clip(((q - a) @ ab) / den, 0.0, hi) if den > 0.0 else np.zeros(len(q))
            d = np.linalg.norm(q - (a + t[:, None] * ab), axis=1)
            best = np.minimum(best, d)
        if len(w) == 1:
            best = np.minimum(best, np.linalg.norm(q - w[0], axis=1))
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

    Attributes
    ----------
    curves_ : list of ndarray
        Nodes of each class's signature curve (compressed residuals, origin first). [-]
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
        self, novelty_rate: float = 0.02, n_splits: int = 5, covariance: str = "diagonal"
    ) -> None:
        self.novelty_rate = novelty_rate
        self.n_splits = n_splits
        self.covariance = covariance

    def fit(
        self,
        X: Any,
        y: Any = None,
        groups: Any = None,
        severity: Any = None,
        healthy: Any = None,
    ) -> SignatureNovelty:
        """Fit on the residual features of the library's faulty rows.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Residual features (NaN read as the healthy 0). [-]
        y : array-like of shape (n_samples,) or None
            Class label of each row (``None``: one class).
        groups : array-like or None
            Operating-condition labels (whole conditions left out for the threshold).
        severity : array-like or None
            Severity of each row (its curve node); ``None``: one node per class. [-]
        healthy : array-like or None
            Healthy residual rows for the whitening (``covariance="ledoit_wolf"``; ``None``:
            no whitening). [-]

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
        scores = np.empty(n)
        if groups is not None and len(np.unique(groups)) >= 2:
            k = min(max(int(self.n_splits), 2), len(np.unique(groups)))
            split = GroupKFold(k).split(u, groups=np.asarray(groups))
        else:
            split = KFold(min(max(int(self.n_splits), 2), n), shuffle=True, random_state=0).split(u)
        for train, test in split:
            curves, scale = _curves(u[train], labels[train], sev[train], floor)
            scores[test] = _distance(u[test], curves, scale)
        self.calibration_scores_ = np.sort(scores)
        self.threshold_ = conformal_threshold(scores, float(self.novelty_rate))
        self.offset_ = -self.threshold_
        self.curves_, self.scale_ = _curves(u, labels, sev, floor)
        self.library_ = u
        return self

    def novelty_score(self, X: Any) -> FloatArray:
        """Whitened distance of each run to the nearest signature curve. [-]"""
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        return _distance(_compress(x) @ self.whitening_.T, self.curves_, self.scale_)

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
        q = (_compress(x) @ self.whitening_.T) / self.scale_
        lib = self.library_ / self.scale_
        d = np.linalg.norm(q[:, None, :] - lib[None, :, :], axis=2)
        kk = min(k, lib.shape[0])
        idx = np.argsort(d, axis=1)[:, :kk]
        return np.take_along_axis(d, idx, axis=1), idx

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True
        return tags
