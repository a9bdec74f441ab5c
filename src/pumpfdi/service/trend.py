"""Health trend and prognosis: a drift law fitted to a health index's history across runs.

Each health index (:mod:`pumpfdi.service.health`) keeps one point per diagnosed window
(pre-flight after pre-flight). :func:`fit_drift` fits the drift law the index's fault file
declares (``faults/<id>.toml`` ``[[drift]] law``: the shape of the degradation in usage) and
extrapolates it to the maintenance threshold, giving the usage left (flights, or seconds)
with an interval; it says ``too_few`` or ``too_noisy`` instead of a number when the data do
not support one.

Laws (``u`` the usage: flight number or time; ``y`` the index):

- ``linear`` (alias ``ramp``): ``y = a + b u`` by ordinary least squares, the linear
  degradation path of Lu and Meeker [1]_;
- ``exponential``: ``ln y = ln c + b u`` by least squares on the positive points, the
  exponential degradation model with multiplicative noise of Gebraeel et al. [2]_ (points
  ``y <= 0`` cannot be on that path and are left out, counted in the result);
- ``step``: two constant levels with the change point that minimises the squared error
  (Hinkley [3]_, the largest two-sample t statistic), accepted when a permutation test of
  that largest statistic rejects "no step" at the interval's confidence (the maximum over
  change points is not t-distributed; permuting exchangeable points gives its exact null
  distribution). A step does not grow: it either is past the threshold (``reached``)
  or holds below it (``step_holds``), never a predicted crossing.

Interval: the usage at which the *fitted mean path* crosses the threshold, under the
uncertainty of the fitted parameters. The parameters are drawn from their sampling
distribution (multivariate Student t with ``n - 2`` degrees of freedom around the estimate,
covariance ``s^2 (X^T X)^-1``; a fixed seed makes the answer repeatable) and the crossing of
each draw is computed exactly; the interval is the central ``coverage`` quantile range of
those crossings (a draw whose path never reaches the threshold crosses at infinity, so the
upper end may be ``inf``). ``too_noisy`` means the drift rate is not distinguishable from zero
at the interval's confidence (two-sided t test on ``b``), or the interval has no finite upper
end; ``too_few`` means fewer than :data:`MIN_POINTS` usable points.

References
----------
.. [1] C. J. Lu and W. Q. Meeker, "Using degradation measures to estimate a time-to-failure
   distribution", Technometrics 35(2), 161-174, 1993, doi:10.1080/00401706.1993.10485038.
.. [2] N. Z. Gebraeel, M. A. Lawley, R. Li and J. K. Ryan, "Residual-life distributions from
   component degradation signals: a Bayesian approach", IIE Transactions 37(6), 543-557,
   2005, doi:10.1080/07408170590929018.
.. [3] D. V. Hinkley, "Inference about the change-point in a sequence of random variables",
   Biometrika 57(1), 1-17, 1970, doi:10.1093/biomet/57.1.1.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from pumpfdi.errors import ConfigError

Array = npt.NDArray[np.float64]

#: Drift laws a fault file may declare (``ramp`` is an alias of ``linear``).
LAWS: Final = ("linear", "ramp", "exponential", "step")
#: Fewest usable points per law: a line and its scatter need 5 (3 residual degrees of freedom),
#: a step needs 2 points on each side of the change point. [-]
MIN_POINTS: Final = {"linear": 5, "exponential": 5, "step": 4}
#: Parameter draws of the crossing interval. [-]
N_DRAWS: Final = 4000
#: Smallest index value the exponential law takes the logarithm of. [-]
EXP_FLOOR: Final = 1e-9

STATUSES: Final = ("ok", "reached", "too_few", "too_noisy", "no_drift", "step_holds")


@dataclass(frozen=True)
class Prognosis:
    """A drift fitted to one health index and its extrapolation to the threshold.

    Attributes
    ----------
    index : str
        Health index name.
    law : str
        Drift law fitted (``linear``, ``exponential``, ``step``).
    axis : str
        Usage axis: ``flights`` or ``time_s``.
    status : str
        One of :data:`STATUSES`.
    n_points : int
        Points used. [-]
    threshold : float or None
        Maintenance threshold of the index. [-]
    level : float or None
        Fitted index level at the last point. [-]
    remaining : float or None
        Usage from the last point to the crossing of the fitted path (flights, or s). [-]
    interval : tuple of float or None
        ``coverage`` interval of ``remaining`` (the upper end may be ``inf``). [-]
    coverage : float
        Interval coverage. [-]
    params : dict
        Fitted law parameters (and their standard errors).
    message : str
        The result in one line of words.
    """

    index: str
    law: str
    axis: str
    status: str
    n_points: int
    threshold: float | None
    level: float | None = None
    remaining: float | None = None
    interval: tuple[float, float] | None = None
    coverage: float = 0.9
    params: dict[str, float] = field(default_factory=dict)
    message: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (``inf`` as the string ``"inf"``, NaN as ``None``)."""

        def clean(v: Any) -> Any:
            if isinstance(v, float):
                if math.isnan(v):
                    return None
                if math.isinf(v):
                    return "inf" if v > 0 else "-inf"
            if isinstance(v, (list, tuple)):
                return [clean(x) for x in v]
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            return v

        out: dict[str, Any] = clean(asdict(self))
        return out


def _t_quantile(p: float, dof: int) -> float:
    from scipy.stats import t

    return float(t.ppf(p, dof))


def _ols(u: Array, y: Array) -> tuple[Array, Array, float, int]:
    """``y = a + b u`` (``u`` centred by the caller): estimate, covariance, residual standard
    deviation, dof."""
    x = np.column_stack([np.ones_like(u), u])
    beta: Array = np.linalg.lstsq(x, y, rcond=None)[0].astype(np.float64)
    dof = u.size - 2
    resid = y - x @ beta
    s2 = float(resid @ resid) / dof
    cov = s2 * np.linalg.inv(x.T @ x)
    return beta, cov, math.sqrt(s2), dof


def _draws(beta: Array, cov: Array, dof: int, seed: int) -> Array:
    """Parameter draws from a multivariate t around ``beta`` (shape ``(N_DRAWS, 2)``)."""
    rng = np.random.default_rng(seed)
    z = rng.multivariate_normal(np.zeros(2), cov, size=N_DRAWS, method="eigh")
    w = np.sqrt(rng.chisquare(dof, size=N_DRAWS) / dof)
    out: Array = beta + z / w[:, None]
    return out


def _crossing(a: Array, b: Array, level: float, u_last: float) -> Array:
    """Usage after ``u_last`` at which ``a + b u`` reaches ``level`` (inf when it never does;
    0 when it is already past)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        u = (level - a) / b
    rem = np.where(b > 0.0, u - u_last, np.inf)
    now = a + b * u_last >= level
    out: Array = np.where(now, 0.0, np.maximum(rem, 0.0))
    return out


def _fmt(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:.3g}"


def fit_drift(
    usage: npt.ArrayLike,
    values: npt.ArrayLike,
    law: str,
    threshold: float | None,
    *,
    index: str = "index",
    axis: str = "flights",
    coverage: float = 0.9,
    seed: int = 0,
) -> Prognosis:
    """Fit a drift law to an index's history and extrapolate it to the threshold.

    Parameters
    ----------
    usage : array_like
        Usage of each point (flight number, or time). [-]
    values : array_like
        Index values (NaN points are left out). [-]
    law : {"linear", "ramp", "exponential", "step"}
        The drift law (module docstring).
    threshold : float or None
        Maintenance threshold; ``None`` fits the trend without a prognosis. A threshold
        below the first fitted level means the index falls towards it. [-]
    index : str
        Name reported.
    axis : str
        Name of the usage axis reported (``flights`` or ``time_s``).
    coverage : float
        Interval coverage, in (0, 1). [-]
    seed : int
        Seed of the parameter draws (repeatable answers). [-]

    Returns
    -------
    Prognosis
        Status, remaining usage and its interval, fitted parameters, a one-line message.

    Raises
    ------
    ConfigError
        An unknown law or a coverage outside (0, 1).

    Examples
    --------
    >>> u = np.arange(10.0)
    >>> p = fit_drift(u, 0.1 + 0.05 * u + 1e-6 * np.sin(7 * u), "linear", 1.0)
    >>> p.status, round(p.remaining, 1)  # 0.1 + 0.05 u = 1 at u = 18, 9 flights after u = 9
    ('ok', 9.0)
    """
    if law not in LAWS:
        raise ConfigError(f"law: unknown drift law {law!r} (known: {', '.join(LAWS)})")
    if not 0.0 < coverage < 1.0:
        raise ConfigError(f"coverage: {coverage!r} must be in (0, 1)")
    law = "linear" if law == "ramp" else law
    u = np.asarray(usage, dtype=np.float64)
    y = np.asarray(values, dtype=np.float64)
    ok = np.isfinite(u) & np.isfinite(y)
    u, y = u[ok], y[ok]
    order = np.argsort(u, kind="stable")
    u, y = u[order], y[order]
    base: dict[str, Any] = {
        "index": index,
        "law": law,
        "axis": axis,
        "threshold": threshold,
        "coverage": coverage,
    }
    left_out = 0
    if law == "exponential":
        pos = y > EXP_FLOOR
        left_out = int((~pos).sum())
        u, y = u[pos], y[pos]
    need = MIN_POINTS[law]
    if u.size < need or (u.size and np.ptp(u) == 0.0):
        extra = f" ({left_out} non-positive left out)" if left_out else ""
        return Prognosis(
            **base,
            status="too_few",
            n_points=int(u.size),
            message=f"{index}: {u.size} usable point(s){extra}; the {law} law needs {need}",
        )
    if law == "step":
        return _step(u, y, base, seed)
    yy = np.log(y) if law == "exponential" else y
    u_ref = float(u[-1])
    u = u - u_ref  # centred on the last point: a well-conditioned fit on any clock
    beta, cov, s, dof = _ols(u, yy)
    se_b = math.sqrt(max(cov[1, 1], 0.0))
    params = {
        "intercept": float(beta[0]),
        "rate": float(beta[1]),
        "rate_se": se_b,
        "residual_sd": s,
    }
    if left_out:
        params["left_out_nonpositive"] = float(left_out)
    params["intercept_at"] = u_ref
    u_last = 0.0
    fitted_last = float(beta[0])
    level = math.exp(fitted_last) if law == "exponential" else fitted_last
    if threshold is None:
        return Prognosis(
            **base,
            status="ok",
            n_points=int(u.size),
            level=level,
            params=params,
            message=f"{index}: {law} trend, rate {beta[1]:.3g} per {axis}, no threshold set",
        )
    thr = float(threshold)
    if law == "exponential":
        if not thr > 0.0:
            raise ConfigError(f"threshold of {index}: {thr!r} must be > 0 for the exponential law")
        thr_t = math.log(thr)
    else:
        thr_t = thr
    first = float(beta[0] + beta[1] * float(u[0]))
    sign = -1.0 if thr_t < first else 1.0  # an index falling towards a lower threshold
    t_crit = _t_quantile(0.5 + coverage / 2.0, dof)
    if sign * fitted_last >= sign * thr_t:
        return Prognosis(
            **base,
            status="reached",
            n_points=int(u.size),
            level=level,
            remaining=0.0,
            interval=(0.0, 0.0),
            params=params,
            message=f"{index}: at {level:.3g}, past the threshold {thr:.3g}",
        )
    toward = sign * beta[1] > 0.0
    if not toward or abs(beta[1]) < t_crit * se_b:
        what = (
            "does not move toward the threshold" if not toward else "is not distinguishable from 0"
        )
        status = "no_drift" if not toward and abs(beta[1]) >= t_crit * se_b else "too_noisy"
        return Prognosis(
            **base,
            status=status,
            n_points=int(u.size),
            level=level,
            params=params,
            message=(
                f"{index}: drift rate {beta[1]:.3g} +- {se_b:.2g} per {axis} {what} at "
                f"{coverage:.0%} confidence: no time to threshold"
            ),
        )
    d = _draws(beta, cov, dof, seed)
    rem = _crossing(sign * d[:, 0], sign * d[:, 1], sign * thr_t, u_last)
    point = float(_crossing(sign * beta[:1], sign * beta[1:], sign * thr_t, u_last)[0])
    lo, hi = (float(q) for q in np.quantile(rem, [0.5 - coverage / 2.0, 0.5 + coverage / 2.0]))
    if not math.isfinite(hi):
        return Prognosis(
            **base,
            status="too_noisy",
            n_points=int(u.size),
            level=level,
            remaining=point,
            interval=(lo, hi),
            params=params,
            message=(
                f"{index}: {_fmt(point)} {axis} to {thr:.3g} but the {coverage:.0%} interval "
                "has no upper end (too noisy)"
            ),
        )
    return Prognosis(
        **base,
        status="ok",
        n_points=int(u.size),
        level=level,
        remaining=point,
        interval=(lo, hi),
        params=params,
        message=(
            f"{index}: {_fmt(point)} {axis} to the threshold {thr:.3g} "
            f"({coverage:.0%}: {_fmt(lo)} to {_fmt(hi)})"
        ),
    )


def _max_t(y: Array) -> tuple[Array, Array]:
    """Largest two-sample t statistic over the change points ``k`` (2 points on each side)
    of each row of ``y`` (shape ``(m, n)``), and its ``k``."""
    n = y.shape[1]
    c1, c2 = np.cumsum(y, axis=1), np.cumsum(y * y, axis=1)
    k = np.arange(2, n - 1)
    m1 = c1[:, k - 1] / k
    m2 = (c1[:, -1:] - c1[:, k - 1]) / (n - k)
    sse = (c2[:, k - 1] - k * m1**2) + ((c2[:, -1:] - c2[:, k - 1]) - (n - k) * m2**2)
    s = np.sqrt(np.maximum(sse, 0.0) / (n - 2))
    d = np.abs(m2 - m1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = d / (s * np.sqrt(1.0 / k + 1.0 / (n - k)))
    t = np.where(np.isfinite(t), t, np.where(d > 1e-12 * (np.abs(m1) + 1.0), np.inf, 0.0))
    j = np.argmax(t, axis=1)
    return t[np.arange(y.shape[0]), j], k[j]


def _step(u: Array, y: Array, base: dict[str, Any], seed: int) -> Prognosis:
    """The step law: the change point of the largest two-sample t statistic, accepted by a
    permutation test of that maximum (exact when the points are exchangeable, i.e. without a
    step; the maximum over change points is not t-distributed)."""
    n = u.size
    index, axis, thr, coverage = base["index"], base["axis"], base["threshold"], base["coverage"]
    t_obs, k_obs = _max_t(y[None, :])
    k = int(k_obs[0])
    rng = np.random.default_rng(seed)
    n_perm = 999
    perms = rng.permuted(np.broadcast_to(y, (n_perm, n)), axis=1)
    exceed = int((_max_t(perms)[0] >= t_obs[0]).sum())
    p_value = (1 + exceed) / (1 + n_perm)
    m1, m2 = float(y[:k].mean()), float(y[k:].mean())
    resid = np.concatenate((y[:k] - m1, y[k:] - m2))
    s = float(np.sqrt((resid @ resid) / (n - 2)))
    params = {
        "level_before": m1,
        "level_after": m2,
        "step_at": float(u[k]),
        "level_sd": s,
        "p_value": p_value,
    }
    if not p_value < 1.0 - coverage:
        mean = float(y.mean())
        past = thr is not None and (mean >= thr if thr >= float(y[0]) else mean <= thr)
        return Prognosis(
            **base,
            status="reached" if past else "no_drift",
            n_points=int(n),
            level=mean,
            remaining=0.0 if past else None,
            params=params,
            message=f"{index}: no step at {coverage:.0%} confidence; level {mean:.3g}",
        )
    if thr is None:
        return Prognosis(
            **base,
            status="ok",
            n_points=int(n),
            level=m2,
            params=params,
            message=f"{index}: step from {m1:.3g} to {m2:.3g} at {axis} {u[k]:.6g}",
        )
    up = thr >= m1
    if (m2 >= thr) if up else (m2 <= thr):
        return Prognosis(
            **base,
            status="reached",
            n_points=int(n),
            level=m2,
            remaining=0.0,
            interval=(0.0, 0.0),
            params=params,
            message=f"{index}: stepped to {m2:.3g} at {axis} {u[k]:.6g}, past {thr:.3g}",
        )
    return Prognosis(
        **base,
        status="step_holds",
        n_points=int(n),
        level=m2,
        params=params,
        message=(
            f"{index}: stepped from {m1:.3g} to {m2:.3g} at {axis} {u[k]:.6g} and holds below "
            f"{thr:.3g}; a step law predicts no crossing"
        ),
    )
