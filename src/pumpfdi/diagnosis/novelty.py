"""Novelty (a run unlike every library entry -> ``unknown``) and the nearest signatures.

:class:`SignatureNovelty` is a scikit-learn outlier detector (+1 known, -1 novel) on the
compressed residuals (``asinh(z / 3)``) of the library's *faulty* rows. Its statistic is the
distance to the nearest library row divided by the typical spacing of the library there: the
mean distance of that nearest row to its own ``k`` nearest neighbours (a local-density ratio,
as the local outlier factor of Breunig et al., "LOF: identifying density-based local
outliers", SIGMOD 2000, doi:10.1145/342009.335388, with a single reference neighbour). A run
of a known fault at an unseen severity or condition falls between library rows of that fault
(ratio about 1); a fault the library lacks points its residuals in a direction no library
fault takes, far from every row compared with their spacing.

The threshold is conformal like the detector's (:mod:`pumpfdi.diagnosis.detect`): the ratios
of the library's own faulty rows computed without the rows of their operating condition
(``GroupKFold``), and the ``ceil((n + 1)(1 - alpha))``-th smallest of them, so a run of a
known fault is called unknown with probability about ``alpha``.

:meth:`SignatureNovelty.nearest` returns the nearest library rows (the explanation).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, OutlierMixin
from sklearn.utils.validation import check_is_fitted, validate_data

from pumpfdi.diagnosis.classify import COMPRESS_SCALE
from pumpfdi.diagnosis.detect import conformal_threshold

FloatArray = npt.NDArray[np.float64]


def _compress(x: FloatArray) -> FloatArray:
    out: FloatArray = np.nan_to_num(np.arcsinh(x / COMPRESS_SCALE), nan=0.0)
    return out


class SignatureNovelty(OutlierMixin, BaseEstimator):  # type: ignore[misc]
    """Known fault signature or novel, with a conformal rate of wrongly calling it novel.

    Parameters
    ----------
    novelty_rate : float
        Probability of calling a known fault's run novel, in (0, 1). [-]
    n_neighbors : int
        Neighbours that define the library's local spacing. [-]
    n_splits : int
        Folds of the out-of-fold ratios. [-]

    Attributes
    ----------
    library_ : ndarray
        Compressed residuals of the library rows. [-]
    spacing_ : ndarray
        Mean distance of each library row to its ``n_neighbors`` nearest rows. [-]
    threshold_ : float
        Ratio above which a run is novel. [-]
    offset_ : float
        ``-threshold_``. [-]
    """

    def __init__(self, novelty_rate: float = 0.02, n_neighbors: int = 5, n_splits: int = 5) -> None:
        self.novelty_rate = novelty_rate
        self.n_neighbors = n_neighbors
        self.n_splits = n_splits

    @staticmethod
    def _index(lib: FloatArray, k: int) -> tuple[Any, FloatArray]:
        from sklearn.neighbors import NearestNeighbors

        kk = min(k + 1, lib.shape[0])
        nn = NearestNeighbors(n_neighbors=kk).fit(lib)
        d, _ = nn.kneighbors(lib)
        spacing = d[:, 1:].mean(axis=1) if kk > 1 else np.ones(lib.shape[0])
        floor = max(float(np.median(spacing)) * 1e-3, 1e-12)
        return nn, np.maximum(spacing, floor)

    @staticmethod
    def _ratio(nn: Any, spacing: FloatArray, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        d, idx = nn.kneighbors(q, n_neighbors=1)
        out: FloatArray = d[:, 0] / spacing[idx[:, 0]]
        return out, idx[:, 0]

    def fit(self, X: Any, y: Any = None, groups: Any = None) -> SignatureNovelty:
        """Fit on the residual features of the library's faulty rows.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Residual features (NaN read as the healthy 0). [-]
        y : ignored
            Present for the scikit-learn API.
        groups : array-like or None
            Operating-condition labels of the rows (whole conditions left out).

        Returns
        -------
        SignatureNovelty
            ``self``.
        """
        from sklearn.model_selection import GroupKFold, KFold

        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan")
        if not 0.0 < float(self.novelty_rate) < 1.0:
            raise ValueError(f"novelty_rate must be in (0, 1), got {self.novelty_rate!r}")
        if not (isinstance(self.n_neighbors, (int, np.integer)) and self.n_neighbors >= 1):
            raise ValueError(f"n_neighbors must be an int >= 1, got {self.n_neighbors!r}")
        lib = _compress(x)
        n = lib.shape[0]
        if n < 3:
            raise ValueError(f"SignatureNovelty needs at least 3 rows, got {n}")
        ratios = np.empty(n)
        if groups is not None and len(np.unique(groups)) >= 2:
            k = min(int(self.n_splits), len(np.unique(groups)))
            split = GroupKFold(k).split(lib, groups=np.asarray(groups))
        else:
            split = KFold(min(int(self.n_splits), n), shuffle=True, random_state=0).split(lib)
        for train, test in split:
            nn, spacing = self._index(lib[train], int(self.n_neighbors))
            ratios[test], _ = self._ratio(nn, spacing, lib[test])
        self.calibration_scores_ = np.sort(ratios)
        self.threshold_ = conformal_threshold(ratios, float(self.novelty_rate))
        self.offset_ = -self.threshold_
        self.library_ = lib
        self.nn_, self.spacing_ = self._index(lib, int(self.n_neighbors))
        return self

    def ratio(self, X: Any) -> FloatArray:
        """Nearest-row distance over the library's local spacing. [-]"""
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        r, _ = self._ratio(self.nn_, self.spacing_, _compress(x))
        return r

    def score_samples(self, X: Any) -> FloatArray:
        """``-ratio`` (higher is more like the library). [-]"""
        out: FloatArray = -self.ratio(X)
        return out

    def decision_function(self, X: Any) -> FloatArray:
        """``threshold - ratio``: negative for a novel run. [-]"""
        out: FloatArray = self.score_samples(X) - self.offset_
        return out

    def predict(self, X: Any) -> npt.NDArray[np.int64]:
        """+1 like a library fault, -1 novel."""
        out: npt.NDArray[np.int64] = np.where(self.decision_function(X) < 0.0, -1, 1)
        return out

    def nearest(self, X: Any, k: int = 3) -> tuple[FloatArray, npt.NDArray[np.int64]]:
        """Distances and indices of the ``k`` nearest library rows of each run. [-]"""
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        d, idx = self.nn_.kneighbors(_compress(x), n_neighbors=min(k, self.library_.shape[0]))
        return d, idx

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True
        return tags
