"""Fault isolation: which fault (or which two), with calibrated probabilities.

:func:`make_fault_classifier` returns a scikit-learn ``Pipeline`` over the residual features
(:mod:`pumpfdi.diagnosis.residuals`): a signed-log compression ``asinh(z / 3)`` (linear
within the healthy +-3 sigma band, logarithmic beyond, so that a severe fault does not
dominate the fit by the sheer size of its residuals while keeping their signs and ratios),
imputation of a missing residual with the healthy value 0 plus a missing-value flag (a decay
too fast to fit is itself a symptom), standardisation, and a classifier whose probabilities are
calibrated by cross-validation (``CalibratedClassifierCV``, Platt's sigmoid per class; Niculescu-
Mizil and Caruana, "Predicting good probabilities with supervised learning", ICML 2005).

Classes are ``healthy``, the single fault ids and the pairs ``"id1+id2"`` (ids sorted).
The plain random forest on the raw indicators (:func:`make_baseline_classifier`) is the
benchmark's reference: what a data-driven classifier does without the model's residuals.
"""

from __future__ import annotations

from typing import Any, Final

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, TransformerMixin
from sklearn.utils.validation import check_is_fitted, validate_data

FloatArray = npt.NDArray[np.float64]

HEALTHY: Final = "healthy"
PAIR_JOIN: Final = "+"
#: Scale of the signed-log compression: residuals within +-3 healthy sigma stay linear. [-]
COMPRESS_SCALE: Final = 3.0


def label_of(faults: list[str]) -> str:
    """Class label of a set of faults: ``healthy``, ``id`` or ``id1+id2`` (sorted).

    Examples
    --------
    >>> label_of([]), label_of(["b", "a"])
    ('healthy', 'a+b')
    """
    return PAIR_JOIN.join(sorted(faults)) if faults else HEALTHY


def faults_of(label: str) -> list[str]:
    """The fault ids of a class label (empty for ``healthy``)."""
    return [] if label == HEALTHY else label.split(PAIR_JOIN)


class SignedLog(TransformerMixin, BaseEstimator):  # type: ignore[misc]
    """``asinh(z / scale)``: linear near 0, logarithmic for large ``|z|``, sign kept.

    Parameters
    ----------
    scale : float
        Residual size where the compression starts. [-]
    """

    def __init__(self, scale: float = COMPRESS_SCALE) -> None:
        self.scale = scale

    def fit(self, X: Any, y: Any = None) -> SignedLog:
        """Check the input (nothing to learn); returns ``self``."""
        validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan")
        if not self.scale > 0.0:
            raise ValueError(f"scale must be > 0, got {self.scale!r}")
        self.fitted_ = True
        return self

    def transform(self, X: Any) -> FloatArray:
        """The compressed residuals (NaN stays NaN). [-]"""
        check_is_fitted(self)
        x = validate_data(self, X, dtype=np.float64, ensure_all_finite="allow-nan", reset=False)
        out: FloatArray = np.arcsinh(x / float(self.scale))
        return out

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.input_tags.allow_nan = True
        tags.requires_fit = False
        return tags


def make_fault_classifier(kind: str = "logistic", random_state: int = 0, cv: int = 5) -> Any:
    """The isolation pipeline over residual features.

    Parameters
    ----------
    kind : {"logistic", "hgb"}
        Multinomial logistic regression (default: fast, smooth in the severity) or
        histogram gradient boosting (``HistGradientBoostingClassifier``).
    random_state : int
        Seed of the calibration folds and of the boosting. [-]
    cv : int
        Calibration folds (at most the rows of the smallest class). [-]

    Returns
    -------
    sklearn.pipeline.Pipeline
        ``signed_log -> impute(+flags) -> scale -> CalibratedClassifierCV(classifier)``.
    """
    from sklearn.calibration import CalibratedClassifierCV
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.impute import SimpleImputer
    from sklearn.linear_model import LogisticRegression
    from sklearn.model_selection import StratifiedKFold
    from sklearn.pipeline import Pipeline
    from sklearn.preprocessing import StandardScaler

    if kind == "logistic":
        base: Any = LogisticRegression(C=10.0, max_iter=2000)
    elif kind == "hgb":
        base = HistGradientBoostingClassifier(max_iter=150, random_state=random_state)
    else:
        raise ValueError(f"kind must be 'logistic' or 'hgb', got {kind!r}")
    folds = StratifiedKFold(cv, shuffle=True, random_state=random_state)
    return Pipeline(
        [
            ("signed_log", SignedLog()),
            (
                "impute",
                SimpleImputer(
                    strategy="constant",
                    fill_value=0.0,
                    add_indicator=True,
                    keep_empty_features=True,
                ),
            ),
            ("scale", StandardScaler()),
            ("classifier", CalibratedClassifierCV(base, method="sigmoid", cv=folds)),
        ]
    )


def make_baseline_classifier(random_state: int = 0) -> Any:
    """The benchmark's reference: a plain random forest on the raw indicator values.

    No residuals, no conditions removed, missing values imputed with the column median.
    """
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.impute import SimpleImputer
    from sklearn.pipeline import Pipeline

    return Pipeline(
        [
            ("impute", SimpleImputer(strategy="median", keep_empty_features=True)),
            ("forest", RandomForestClassifier(n_estimators=300, random_state=random_state)),
        ]
    )
