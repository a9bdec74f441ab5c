"""Extended Kalman filter with immutable step records, on filterpy.

:class:`ExtendedKalmanFilter` takes the model, the process noise ``Q`` and the measurement noise
``R`` in its constructor and checks their shapes there (filterpy's own classes leave that to the
user and "can fail silently"). It holds no estimate: :meth:`~ExtendedKalmanFilter.predict` and
:meth:`~ExtendedKalmanFilter.update` take a :class:`Belief` and return an immutable step record
whose ``posterior`` is the next belief, so nothing public is ever mutated (STYLE.md 6).

The numerics are filterpy's (``filterpy.kalman.predict`` for ``P = F P F' + Q``,
``filterpy.kalman.update`` for the gain and the Joseph-form covariance update
``P = (I - K H) P (I - K H)' + K R K'``), applied to the linearisation of the model about the
prior (Simon, *Optimal State Estimation*, Wiley 2006, sec. 13.2): the measurement passed to
filterpy is ``z - h(x) + H x``, so its innovation is the EKF's ``z - h(x)``. Every covariance
is symmetrised after each step. A channel whose value is NaN in ``z`` is left out of that
update (its row of ``H``, ``R`` dropped): missing samples are skipped, not filled in.

Filter consistency is monitored with the normalised innovation squared
``NIS = y' S^-1 y``, chi-square distributed with as many degrees of freedom as channels used
when the filter is consistent (Bar-Shalom, Li & Kirubarajan, *Estimation with Applications to
Tracking and Navigation*, Wiley 2001, sec. 5.4): :func:`nis_summary`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt
from filterpy.kalman import predict as kf_predict
from filterpy.kalman import update as kf_update
from scipy.stats import chi2

from pumpfdi.errors import ConfigError

Array = npt.NDArray[np.float64]


class StateSpaceModel(Protocol):
    """What the filter needs of a model (discrete transition and measurement, with Jacobians).

    ``transition(x, u0, u1, dt_s)`` returns ``(x_next, F)``, ``F = d x_next / d x``;
    ``measurement(x, u)`` returns ``(h, H)``, ``H = d h / d x``, over all of
    ``measurement_names``.
    """

    @property
    def n_states(self) -> int: ...

    @property
    def measurement_names(self) -> tuple[str, ...]: ...

    def transition(self, x: Array, u0: Array, u1: Array, dt_s: float) -> tuple[Array, Array]: ...

    def measurement(self, x: Array, u: Array) -> tuple[Array, Array]: ...


def _frozen(a: npt.ArrayLike) -> Array:
    b = np.array(a, dtype=np.float64, copy=True)
    b.setflags(write=False)
    return b


@dataclass(frozen=True)
class Belief:
    """State estimate and covariance at one time (read-only arrays).

    Attributes
    ----------
    t_s : float
        Time. [s]
    x : ndarray
        State estimate.
    P : ndarray
        Covariance.
    """

    t_s: float
    x: Array
    P: Array

    @classmethod
    def of(cls, t_s: float, x: npt.ArrayLike, P: npt.ArrayLike) -> Belief:
        """A belief holding read-only copies of ``x`` and ``P``."""
        xa = _frozen(np.asarray(x, dtype=float).reshape(-1))
        pa = _frozen(P)
        if pa.shape != (xa.size, xa.size):
            raise ConfigError(f"belief: P must be {xa.size} x {xa.size}, got {pa.shape}")
        return cls(float(t_s), xa, pa)

    @property
    def sigma(self) -> Array:
        """Standard deviations (square root of the covariance diagonal)."""
        return np.sqrt(np.maximum(np.diag(self.P), 0.0))


@dataclass(frozen=True)
class PredictStep:
    """Record of one prediction.

    Attributes
    ----------
    prior : Belief
        Belief before the step.
    posterior : Belief
        Predicted belief.
    F : ndarray
        Transition Jacobian used.
    dt_s : float
        Interval. [s]
    """

    prior: Belief
    posterior: Belief
    F: Array
    dt_s: float


@dataclass(frozen=True)
class UpdateStep:
    """Record of one measurement update.

    Attributes
    ----------
    prior : Belief
        Belief before the update.
    posterior : Belief
        Updated belief (equals ``prior`` when no channel was usable).
    channels : tuple of str
        Channels used, in order.
    z : ndarray
        Measurements used.
    predicted : ndarray
        ``h(x)`` of the prior for those channels.
    innovation : ndarray
        ``z - h(x)``.
    S : ndarray
        Innovation covariance.
    nis : float
        Normalised innovation squared ``y' S^-1 y`` (NaN without channels). [-]
    dof : int
        Degrees of freedom of ``nis`` (number of channels used). [-]
    """

    prior: Belief
    posterior: Belief
    channels: tuple[str, ...]
    z: Array
    predicted: Array
    innovation: Array
    S: Array
    nis: float
    dof: int


def _check_cov(name: str, a: npt.ArrayLike, n: int) -> Array:
    m = np.asarray(a, dtype=float)
    if m.shape != (n, n):
        raise ConfigError(f"{name}: must be {n} x {n}, got shape {m.shape}")
    if not np.all(np.isfinite(m)):
        raise ConfigError(f"{name}: holds NaN or inf")
    if not np.allclose(m, m.T, rtol=1e-9, atol=0.0):
        raise ConfigError(f"{name}: must be symmetric")
    if n and np.min(np.linalg.eigvalsh(0.5 * (m + m.T))) < -1e-12 * max(np.max(np.abs(m)), 1e-300):
        raise ConfigError(f"{name}: must be positive semi-definite")
    return _frozen(m)


class ExtendedKalmanFilter:
    """EKF over a :class:`StateSpaceModel`.

    Parameters
    ----------
    model : StateSpaceModel
        Transition and measurement model.
    Q : array_like
        Process-noise covariance rate: the covariance added per second, ``Q dt`` per step
        (``n_states x n_states``). [state units^2 / s]
    R : array_like
        Covariance of one sample of the measurements (``m x m``, ``m`` the model's
        measurement count). An update that averages ``k`` samples of a channel divides its
        variance by ``k``. [measurement units^2]
    R_floor : array_like or None
        Diagonal of a covariance added to every update after the averaging (model error that
        does not average out); default zero. [measurement units^2]

    Raises
    ------
    ConfigError
        A matrix of the wrong shape, not symmetric, not positive semi-definite or not finite.

    Examples
    --------
    A constant observed directly:

    >>> import numpy as np
    >>> class Const:
    ...     n_states = 1
    ...     measurement_names = ("y",)
    ...     def transition(self, x, u0, u1, dt): return x.copy(), np.eye(1)
    ...     def measurement(self, x, u): return x.copy(), np.eye(1)
    >>> ekf = ExtendedKalmanFilter(Const(), Q=[[0.0]], R=[[1.0]])
    >>> b = Belief.of(0.0, [0.0], [[1.0]])
    >>> step = ekf.update(b, np.array([2.0]), np.zeros(0))
    >>> float(step.posterior.x[0]), float(step.posterior.P[0, 0])
    (1.0, 0.5)
    """

    def __init__(
        self,
        model: StateSpaceModel,
        Q: npt.ArrayLike,
        R: npt.ArrayLike,
        R_floor: npt.ArrayLike | None = None,
    ) -> None:
        n = int(model.n_states)
        names = tuple(model.measurement_names)
        m = len(names)
        self._model = model
        self._q = _check_cov("Q", Q, n)
        self._r = _check_cov("R", R, m)
        floor = np.zeros(m) if R_floor is None else np.asarray(R_floor, dtype=float).reshape(-1)
        if floor.shape != (m,) or not np.all(np.isfinite(floor)) or np.any(floor < 0):
            raise ConfigError(f"R_floor: must be {m} finite values >= 0, got {floor.shape}")
        self._floor = _frozen(floor)
        self._names = names
        self._n = n

    @property
    def model(self) -> StateSpaceModel:
        """The model."""
        return self._model

    @property
    def Q(self) -> Array:
        """Process-noise covariance rate (read-only)."""
        return self._q

    @property
    def R(self) -> Array:
        """Per-sample measurement covariance (read-only)."""
        return self._r

    @property
    def R_floor(self) -> Array:
        """Model-error variance added to every update (read-only)."""
        return self._floor

    def predict(self, belief: Belief, u0: Array, u1: Array, dt_s: float) -> PredictStep:
        """Propagate a belief over ``dt_s``.

        Parameters
        ----------
        belief : Belief
            Belief at the start.
        u0, u1 : ndarray
            Model inputs at the start and the end of the interval.
        dt_s : float
            Interval, >= 0. [s]

        Returns
        -------
        PredictStep
            ``posterior`` at ``belief.t_s + dt_s``.
        """
        if not dt_s > 0.0:
            return PredictStep(belief, belief, np.eye(self._n), 0.0)
        x1, F = self._model.transition(np.array(belief.x), u0, u1, float(dt_s))
        _, P = kf_predict(np.array(belief.x), np.array(belief.P), F=F, Q=self._q * dt_s)
        P = 0.5 * (P + P.T)
        return PredictStep(belief, Belief.of(belief.t_s + dt_s, x1, P), _frozen(F), float(dt_s))

    def update(
        self,
        belief: Belief,
        z: npt.ArrayLike,
        u: Array,
        counts: npt.ArrayLike | None = None,
        extra_variance: npt.ArrayLike | None = None,
    ) -> UpdateStep:
        """Measurement update with the channels of ``z`` that are finite.

        Parameters
        ----------
        belief : Belief
            Prior.
        z : array_like
            One value per model measurement, NaN for a channel with no sample.
        u : ndarray
            Model inputs at the time of ``z``.
        counts : array_like or None
            Samples averaged into each value of ``z`` (default 1); 0 marks a missing channel.
        extra_variance : array_like or None
            Variance added to each channel for this update only (adaptive measurement noise,
            e.g. estimated from the data); default none. [measurement units^2]

        Returns
        -------
        UpdateStep
            The record; ``posterior`` is the prior itself when no channel is usable.
        """
        zz = np.asarray(z, dtype=float).reshape(-1)
        if zz.size != len(self._names):
            raise ConfigError(f"update: z must have {len(self._names)} values, got {zz.size}")
        k = np.ones(zz.size) if counts is None else np.asarray(counts, dtype=float).reshape(-1)
        use = np.isfinite(zz) & (k > 0)
        idx = np.flatnonzero(use)
        chans = tuple(self._names[i] for i in idx)
        if idx.size == 0:
            empty = np.zeros(0)
            return UpdateStep(
                belief, belief, chans, empty, empty, empty, np.zeros((0, 0)), math.nan, 0
            )
        x = np.array(belief.x)
        h, H = self._model.measurement(x, u)
        h = h[idx]
        H = H[idx]
        R = self._r[np.ix_(idx, idx)] / np.sqrt(np.outer(k[idx], k[idx]))
        R = R + np.diag(self._floor[idx])
        if extra_variance is not None:
            ev = np.asarray(extra_variance, dtype=float).reshape(-1)
            if ev.size != zz.size or not np.all(np.isfinite(ev)) or np.any(ev < 0):
                raise ConfigError(f"update: extra_variance must be {zz.size} finite values >= 0")
            R = R + np.diag(ev[idx])
        zl = zz[idx] - h + H @ x  # linearised measurement: filterpy's innovation = z - h(x)
        P = np.array(belief.P)
        x1, P1 = kf_update(x.reshape(-1, 1), P, zl.reshape(-1, 1), R, H)
        y = zz[idx] - h
        S = H @ P @ H.T + R
        nis = float(y @ np.linalg.solve(S, y))
        P1 = 0.5 * (P1 + P1.T)
        post = Belief.of(belief.t_s, np.asarray(x1).reshape(-1), P1)
        return UpdateStep(
            belief, post, chans, _frozen(zz[idx]), _frozen(h), _frozen(y), _frozen(S), nis,
            int(idx.size),
        )  # fmt: skip


@dataclass(frozen=True)
class NisSummary:
    """Consistency of a filter run from its NIS sequence.

    Attributes
    ----------
    updates : int
        Updates with at least one channel. [-]
    mean_per_dof : float
        ``sum(NIS) / sum(dof)``; 1 for a consistent filter. [-]
    bounds_per_dof : tuple of float
        Two-sided chi-square interval of ``mean_per_dof`` at ``1 - alpha``. [-]
    fraction_high : float
        Fraction of updates whose NIS exceeds its own chi-square ``1 - alpha/2`` quantile. [-]
    worst_window_per_dof : float
        Largest mean NIS per dof over sliding windows of ``window`` updates. [-]
    worst_window_t_s : tuple of float
        Time span of that window. [s]
    window_bound_per_dof : float
        Chi-square ``1 - alpha/2`` quantile of a window's mean NIS per dof. [-]
    alpha : float
        Significance level. [-]
    """

    updates: int
    mean_per_dof: float
    bounds_per_dof: tuple[float, float]
    fraction_high: float
    worst_window_per_dof: float
    worst_window_t_s: tuple[float, float]
    window_bound_per_dof: float
    alpha: float

    def as_dict(self) -> dict[str, object]:
        """JSON-ready dict."""
        return {
            "updates": self.updates,
            "mean_per_dof": self.mean_per_dof,
            "bounds_per_dof": list(self.bounds_per_dof),
            "fraction_high": self.fraction_high,
            "worst_window_per_dof": self.worst_window_per_dof,
            "worst_window_t_s": list(self.worst_window_t_s),
            "window_bound_per_dof": self.window_bound_per_dof,
            "alpha": self.alpha,
        }


def nis_summary(
    nis: Sequence[float] | Array,
    dof: Sequence[int] | npt.NDArray[np.int64],
    t_s: Sequence[float] | Array,
    alpha: float = 0.01,
    window: int = 25,
) -> NisSummary:
    """Chi-square consistency test of a NIS sequence.

    Parameters
    ----------
    nis : sequence of float
        NIS of each update (NaN entries ignored).
    dof : sequence of int
        Degrees of freedom of each.
    t_s : sequence of float
        Time of each update. [s]
    alpha : float
        Significance level of the two-sided bounds. [-]
    window : int
        Updates per sliding window. [-]

    Returns
    -------
    NisSummary
        Statistics and bounds.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> s = nis_summary(rng.chisquare(3, 400), [3] * 400, np.arange(400.0))
    >>> s.bounds_per_dof[0] < s.mean_per_dof < s.bounds_per_dof[1]
    True
    """
    v = np.asarray(nis, dtype=float)
    d = np.asarray(dof, dtype=float)
    t = np.asarray(t_s, dtype=float)
    ok = np.isfinite(v) & (d > 0)
    v, d, t = v[ok], d[ok], t[ok]
    if v.size == 0:
        nan = math.nan
        return NisSummary(0, nan, (nan, nan), nan, nan, (nan, nan), nan, alpha)
    tot = float(d.sum())
    mean = float(v.sum() / tot)
    lo = float(chi2.ppf(alpha / 2, tot) / tot)
    hi = float(chi2.ppf(1 - alpha / 2, tot) / tot)
    high = float(np.mean(v > chi2.ppf(1 - alpha / 2, d)))
    w = int(min(window, v.size))
    cs = np.concatenate([[0.0], np.cumsum(v)])
    cd = np.concatenate([[0.0], np.cumsum(d)])
    per = (cs[w:] - cs[:-w]) / (cd[w:] - cd[:-w])
    j = int(np.argmax(per))
    wdof = float(np.median(cd[w:] - cd[:-w]))
    return NisSummary(
        updates=int(v.size),
        mean_per_dof=mean,
        bounds_per_dof=(lo, hi),
        fraction_high=high,
        worst_window_per_dof=float(per[j]),
        worst_window_t_s=(float(t[j]), float(t[j + w - 1])),
        window_bound_per_dof=float(chi2.ppf(1 - alpha / 2, wdof) / wdof),
        alpha=float(alpha),
    )
