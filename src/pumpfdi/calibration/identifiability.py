"""Identifiability: which free parameters the data determine, and how well.

Linearised around a parameter vector, the whitened residuals ``r = (sim - meas) / sigma`` have
the Jacobian ``J`` (columns: solver coordinates, :class:`~pumpfdi.calibration.problem.
FreeParameter`). The Gauss-Newton covariance of the estimate is

.. math:: C = s^2 (J^T J)^{-1}, \\qquad s^2 = \\max(1, \\chi^2 / (m - n))

(Bates & Watts, *Nonlinear Regression Analysis and Its Applications*, Wiley 1988, ch. 2;
the floor 1 trusts the declared uncertainties when the fit is better than they say, and widens
the intervals when it is worse). A parameter is *identifiable* when its confidence interval is
narrower than ``max_interval_fraction`` of its bounds. :func:`select_identifiable` picks the
identifiable subset by forward selection in the order of largest influence orthogonal to the
parameters already chosen (the orthogonalisation method of Yao et al., "Modeling ethylene/
butene copolymerization with multi-site catalysts: parameter estimability and experimental
design", Polym. React. Eng. 11 (2003) 563, doi:10.1081/PRE-120024426): a parameter with no
influence, or whose influence the others already explain (strong correlation), is reported
and held at its start value instead of being fitted to noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

_RCOND = 1e-12  # relative singular-value cut-off of (J^T J)^-1 (double precision, assumed)


def marginal_std(jac: FloatArray, scale2: float = 1.0) -> FloatArray:
    """Standard deviations of the parameters from ``scale2 (J^T J)^-1`` (inf if singular).

    Parameters
    ----------
    jac : ndarray
        Jacobian of the whitened residuals, shape ``(m, n)``. [1/coordinate]
    scale2 : float
        Variance factor ``s^2``. [-]

    Returns
    -------
    ndarray
        ``n`` standard deviations in solver coordinates. [coordinate]

    Examples
    --------
    >>> marginal_std(np.array([[2.0, 0.0], [0.0, 4.0]])).tolist()
    [0.5, 0.25]
    >>> marginal_std(np.array([[1.0, 2.0], [2.0, 4.0]])).tolist()
    [inf, inf]
    """
    cov = covariance(jac, scale2)
    return np.sqrt(np.diag(cov))


def covariance(jac: FloatArray, scale2: float = 1.0) -> FloatArray:
    """``scale2 (J^T J)^-1`` by SVD; parameters in a (numerically) null direction get inf.

    Parameters
    ----------
    jac : ndarray
        Jacobian, shape ``(m, n)``. [1/coordinate]
    scale2 : float
        Variance factor. [-]

    Returns
    -------
    ndarray
        Covariance, shape ``(n, n)``. [coordinate^2]
    """
    n = jac.shape[1]
    if n == 0:
        return np.zeros((0, 0))
    _, s, vt = np.linalg.svd(jac, full_matrices=False)
    if s.size < n:
        s = np.concatenate([s, np.zeros(n - s.size)])
        vt = np.vstack([vt, np.zeros((n - vt.shape[0], n))])
    good = s > _RCOND**0.5 * (s[0] if s[0] > 0 else 1.0)
    v = vt[good].T
    cov = scale2 * (v / s[good] ** 2) @ v.T
    if not good.all():
        null = vt[~good].T  # columns: null directions
        bad = np.flatnonzero(np.max(np.abs(null), axis=1) > 1e-6)
        if not good.any():
            bad = np.arange(n)
        cov[bad, :] = np.inf
        cov[:, bad] = np.inf
    return np.asarray(cov, dtype=np.float64)


def correlation(cov: FloatArray) -> FloatArray:
    """Correlation matrix of a covariance (NaN where a variance is infinite or zero).

    Examples
    --------
    >>> correlation(np.array([[4.0, 2.0], [2.0, 4.0]])).tolist()
    [[1.0, 0.5], [0.5, 1.0]]
    """
    d = np.sqrt(np.diag(cov))
    with np.errstate(invalid="ignore", divide="ignore"):
        out = cov / np.outer(d, d)
    out[~np.isfinite(out)] = np.nan
    return np.asarray(out, dtype=np.float64)


@dataclass(frozen=True)
class Selection:
    """Result of :func:`select_identifiable`.

    Attributes
    ----------
    selected : list of int
        Identifiable parameters, in the order chosen.
    reasons : dict
        Index -> why a parameter is not identifiable.
    influence : ndarray
        ``||J_j|| x span_j``: change of the whitened residual norm when parameter ``j`` moves
        across its bounds (linearised). [-]
    """

    selected: list[int]
    reasons: dict[int, str]
    influence: FloatArray


def select_identifiable(
    jac: FloatArray,
    spans: FloatArray,
    allowed_std: FloatArray,
    names: list[str],
    scale2: float = 1.0,
    z: float = 1.96,
) -> Selection:
    """Forward selection of the parameters the data determine.

    Parameters
    ----------
    jac : ndarray
        Jacobian of the whitened residuals, shape ``(m, n)``. [1/coordinate]
    spans : ndarray
        Width of each parameter's bounds in solver coordinates. [coordinate]
    allowed_std : ndarray
        Largest standard deviation counted as determined, per parameter. [coordinate]
    names : list of str
        Parameter names for the reasons.
    scale2 : float
        Variance factor ``s^2``. [-]
    z : float
        Half-width of the confidence interval in standard deviations (1.96 for 95 %). [-]

    Returns
    -------
    Selection
        The identifiable subset and a reason for each other parameter.

    Examples
    --------
    Two parameters with the same effect and one without any: only one is kept.

    >>> J = np.array([[1.0, 2.0, 0.0], [1.0, 2.0, 0.0], [0.5, 1.0, 0.0]]) * 100
    >>> sel = select_identifiable(J, np.ones(3), np.full(3, 0.1), ["a", "b", "c"])
    >>> sel.selected, sorted(sel.reasons)
    ([1], [0, 2])
    """
    n = jac.shape[1]
    influence = np.linalg.norm(jac, axis=0) * spans
    remaining = list(range(n))
    selected: list[int] = []
    reasons: dict[int, str] = {}
    while remaining:
        if selected:
            q, _ = np.linalg.qr(jac[:, selected])
            proj = jac - q @ (q.T @ jac)
        else:
            proj = jac
        score = {j: float(np.linalg.norm(proj[:, j]) * spans[j]) for j in remaining}
        j = max(remaining, key=lambda k: score[k])
        remaining.remove(j)
        trial = [*selected, j]
        std = marginal_std(jac[:, trial], scale2)
        if np.all(std <= allowed_std[trial]):
            selected.append(j)
            continue
        alone = float(marginal_std(jac[:, [j]], scale2)[0])
        if not alone <= allowed_std[j]:
            share = 2.0 * z * alone / spans[j]
            reasons[j] = (
                "too little influence on the targets: even alone its interval would cover "
                + (f"{share:.0%} of its bounds" if math.isfinite(share) else "all of its bounds")
            )
            continue
        reasons[j] = _correlation_reason(jac, selected, j, std, allowed_std, spans, names, z)
    return Selection(selected, reasons, influence)


def _correlation_reason(
    jac: FloatArray,
    selected: list[int],
    j: int,
    std: FloatArray,
    allowed_std: FloatArray,
    spans: FloatArray,
    names: list[str],
    z: float,
) -> str:
    """Why ``j`` is refused although it is determined alone: which chosen parameter it blurs."""
    trial = [*selected, j]
    over = [k for k, s in zip(trial, std, strict=True) if not s <= allowed_std[k]]
    lost = [k for k in over if k != j]
    cols = jac[:, selected]
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = (cols.T @ jac[:, j]) / (np.linalg.norm(cols, axis=0) * np.linalg.norm(jac[:, j]))
    cos = np.nan_to_num(cos)
    pool = [selected.index(k) for k in lost] or list(range(len(selected)))
    k = max(pool, key=lambda i: abs(cos[i]))
    partner = names[selected[k]]
    if lost:
        m = trial.index(lost[0])
        share = 2.0 * z * float(std[m]) / spans[lost[0]]
        width = f"{share:.0%} of its bounds" if math.isfinite(share) else "all of its bounds"
        return (
            f"not separable from {partner} (sensitivities r = {cos[k]:+.3f}): fitted together, "
            f"the interval of {names[lost[0]]} would cover {width}"
        )
    return (
        f"not separable from {partner} (sensitivities r = {cos[k]:+.3f}): the data determine "
        "only their combination"
    )
