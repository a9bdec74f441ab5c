"""The Diagnoser: residual model, detector, isolation, severity and novelty fitted to a library.

``Diagnoser(...).fit(table)`` takes the rows of a signature library (a simulated sweep plus
any labelled measured runs: indicators, ``cond_*`` condition columns and feature blocks such
as ``ekf_*``) and fits, in this order:

1. the operating condition: the columns of :data:`CONDITION_COLUMNS` present in the library
   that vary over its healthy rows (a library at one charge pressure has none to interpolate);
2. the nominal surrogate of every candidate feature (:class:`.residuals.NominalResiduals`)
   on the healthy rows; the residuals of *every* row are computed out-of-condition (the
   surrogate fitted without that row's condition, ``GroupKFold``), as a diagnosed Run's are;
   the faulty rows' sensor noise is then re-drawn (:func:`transplant_noise`: the design
   simulates every faulty case at one noise seed, whose realisation is the same at every
   condition; the fault's noise-free effect is kept and a healthy row's noise of another seed
   of the same condition added), so no step below learns one noise draw;
3. feature selection: the candidates whose residual moves by at least ``min_sensitivity``
   healthy sigmas (median over the rows) for the top severity of some single fault, and that
   healthy runs give (NaN in under 5 % of them): indicators whose scatter is small against
   their fault sensitivity (issue 8);
4. detection on the healthy residuals: the Mahalanobis statistic
   (:class:`.detect.HealthDetector`), the generalised likelihood ratio of the signature
   curves (:class:`.glr.SignatureGLR`: each class against its own healthy tail, whitened by
   the calibration runs' shrunk covariance, :data:`GLR_PER_CLASS`, :data:`GLR_COVARIANCE`)
   and the isolation classifier's probability of "not
   healthy", combined by their smallest conformal p-value against a threshold
   (:func:`.detect.combined_threshold`) calibrated on the same healthy rows, so the
   combination keeps the false-alarm rate;
5. isolation (:func:`.classify.make_fault_classifier`) on every row, classes ``healthy``,
   single faults and pairs; an out-of-condition confusion matrix gives the ambiguity groups;
6. severity (:class:`.severity.SeverityRegressor`) per single fault, with conformal intervals;
   on pair rows the single-fault regressors are applied and their measured error widens the
   pairs' intervals;
7. novelty (:class:`.novelty.SignatureNovelty`) on the faulty rows.

A Run missing channels gives NaN features: :meth:`Diagnoser.submodel` refits steps 4-7 on the
features that Run has (cached per feature subset) and the methods left out are reported.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt
import pandas as pd

from pumpfdi.diagnosis.classify import (
    HEALTHY,
    faults_of,
    label_of,
    make_fault_classifier,
)
from pumpfdi.diagnosis.detect import HealthDetector, combined_threshold, rank_p_value
from pumpfdi.diagnosis.features import BLOCK_CHANNELS
from pumpfdi.diagnosis.glr import CurveSeverity, SignatureGLR
from pumpfdi.diagnosis.novelty import SignatureNovelty
from pumpfdi.diagnosis.residuals import (
    NominalResiduals,
    condition_folds,
    inside,
    surrogate_error,
)
from pumpfdi.diagnosis.severity import SeverityRegressor, conformal_halfwidth
from pumpfdi.errors import InputError

FloatArray = npt.NDArray[np.float64]

#: Version of the diagnosis models (enters the provenance and the fit cache key).
MODEL_VERSION: Final = "1.8.0"  # novelty threshold from faulty calibration runs
#: Condition columns, in order, when present and varying in the library's healthy rows.
CONDITION_COLUMNS: Final = ("temp_mean_k", "cond_charge_pa", "speed_mean_rad_s")
#: Indicator columns that describe the test, not the pump's health.
NOT_FEATURES: Final = frozenset({"duration_s", "speed_mean_rad_s", "temp_mean_k"})
#: A candidate feature NaN in more healthy rows than this is not used. [-]
MAX_HEALTHY_NAN: Final = 0.05
#: Correlation shrinkage of the Mahalanobis detector's covariance, ``lambda`` of
#: :class:`~pumpfdi.diagnosis.detect.HealthDetector`: 1, the residuals' variances only. With
#: the Ledoit-Wolf covariance as estimated (``lambda = 0``) the held-out campaign's healthy
#: runs between the library's grid points gave a median ``d^2`` of 50 against 22 for the
#: library's own out-of-condition rows, and 57 % false alarms: the out-of-condition residuals
#: of the 15 seeds of a left-out grid point share that point's surrogate error, which
#: correlates the indicators in a way an off-grid Run does not, so the correlations of a sweep
#: grid's residuals are not trusted at all. Measured (benchmarks/RESULTS.md "Diagnosis
#: accuracy", Mahalanobis alone, 200 healthy runs and 140 single faults >= 0.25 of campaign
#: 20261217): lambda 0 / 0.5 / 0.75 / 1 -> false alarms 67 / 5 / 1 / 0 %, detection
#: 99 / 94 / 93 / 90 %; 0.75 then gave 3 % false alarms on campaign 20261218, so 1; the
#: number quoted for it is from the unseen campaign 20261219.
DETECTOR_SHRINKAGE: Final = 1.0
#: Whether the isolation classifier's "not healthy" probability joins the Mahalanobis
#: statistic in the healthy-or-not decision (the smaller of their conformal p-values). Off:
#: on campaign 20261217 the classifier branch alone called 4 % of the healthy runs faulty
#: (its out-of-condition calibration, like the covariance above, does not transfer to runs
#: between the grid points), taking the false alarms from 1 % to 5 % for +2 points of
#: detection (93 -> 95 % of single faults >= 0.25). ``p_classifier`` is still reported.
DETECT_WITH_CLASSIFIER: Final = False
#: Whether the faulty library rows' sensor noise is re-drawn by :func:`transplant_noise` before
#: the isolation, severity and novelty fits (common random numbers). Measured on the dev
#: campaigns 20261217/18/19 (logistic isolation of the single faults >= 0.25, the healthy class
#: set aside): 80.7 / 80.7 / 80.7 % as built, 94.3 / 96.3 / 90.7 % with the noise re-drawn.
TRANSPLANT_NOISE: Final = True
#: Seed of the draw of :func:`transplant_noise` (fixed: the fit is deterministic). [-]
TRANSPLANT_SEED: Final = 0
#: Whether the GLR of the library's signature curves (:class:`.glr.SignatureGLR`) joins the
#: omnibus Mahalanobis statistic in the healthy-or-not decision (the smaller of their conformal
#: p-values against the calibration runs, :func:`.detect.combined_threshold`). Measured on the
#: dev campaigns 20261217/18/19 (single faults >= 0.25; the GLR on the noise-free curves of
#: :func:`transplant_noise`, whitened by the healthy rows' scatter): Mahalanobis alone
#: 90.7 / 91.9 / 86.4 % detected with 0 / 0.5 / 1.0 % false alarms; the GLR alone
#: 91.4 / 94.8 / 90.7 % with 0 / 0 / 0.5 %; both 90.7 / 92.6 / 89.3 % with 0 / 0 / 0 %. Both:
#: a direction no signature takes is still seen by the omnibus statistic.
DETECT_WITH_GLR: Final = True
#: Whether each signature class's GLR is divided by the healthy variance of the calibration
#: runs projected on its curve (:class:`.glr.SignatureGLR` ``per_class``: every class against
#: its own healthy noise, max-T / min-p of Westfall and Young 1993) instead of one threshold on
#: ``max_f g_f``. Measured: benchmarks/RESULTS.md "dev campaign 20261222, model 1.5.0".
GLR_PER_CLASS: Final = "tail"
#: Whitening of the GLR's curves and runs beyond each residual's scatter
#: (:class:`.glr.SignatureGLR` ``covariance``): the shrunk covariance of the healthy
#: calibration runs, cross-fitted. Measured: benchmarks/RESULTS.md "dev campaign 20261222,
#: model 1.5.0".
GLR_COVARIANCE: Final = "ledoit_wolf"
#: Whitening of the novelty detector's compressed residuals
#: (:class:`.novelty.SignatureNovelty` ``covariance``): ``"ledoit_wolf"``, the shrunk
#: covariance of the calibration runs, or ``"diagonal"``. Measured: benchmarks/RESULTS.md
#: "dev campaign 20261222, model 1.5.0".
NOVELTY_COVARIANCE: Final = "diagonal"
#: Distance of a run to the nearest signature curve (:class:`.novelty.SignatureNovelty`
#: ``norm``): ``"max"``, the largest residual of the difference (the structured-residual
#: test), or ``"l2"``, its length; the curves follow the operating condition. Measured on
#: campaign 20261225 (benchmarks/RESULTS.md, "Novelty 1.6.0"): unknown at severity >= 0.25
#: 79.6 % (l2, condition-free curves) -> 87 % (l2, conditional) -> 94 % (max, conditional).
NOVELTY_NORM: Final = "max"
#: Whether the novelty's signature curves are per scope of the fault (which re-feeding valve
#: leaks, which piston is worn: the library's ``scope_1`` / ``scope_2``), not per class. On
#: the shipped library the two valves' leaks differ by 7-11 healthy scatters in the mean
#: torque and 5-9 in the mean pressure difference at every severity level, and one curve
#: through both sits between them. Off: measured (benchmarks/RESULTS.md "Novelty by scope"),
#: single faults >= 0.25 isolated 96.5 -> 97.2 % and 93.1 -> 93.8 % on the dev campaigns
#: 20261228/29 (the re-feeding valve's runs called unknown 4 -> 1), 95.8 -> 94.4 % on the
#: fresh 20261230 (the sensor bias's 2 -> 4: the pooled scatter about the finer curves is
#: smaller, which moves the false "unknown" calls to the faults that have one place); the
#: left-out faults' novelty unchanged on all three.
NOVELTY_BY_SCOPE: Final = False
#: Whether the novelty threshold is the split-conformal quantile of the library's faulty
#: calibration runs (:func:`faulty_calibration_rows`, a design's ``calibration_faulty``)
#: instead of the cross-fitted scores of its grid rows, when the library has enough of them.
#: The grid rows sit on the curves' severity nodes; a diagnosed pump's fault lies between
#: them, and 2-3 % of known single faults were called unknown at a nominal 2 % (model 1.7.1,
#: benchmarks/RESULTS.md "Rebuild after rtf4").
NOVELTY_FROM_CALIBRATION: Final = True
#: Which faulty calibration runs set the novelty threshold: ``"single"`` (single faults only:
#: a known single fault is called unknown at the novelty rate) or ``"all"`` (single faults
#: and pairs, weighted like the isolation). Measured on the dev campaign 20261231
#: (benchmarks/RESULTS.md "Charge-side sensors ... model 1.8.0"): the pairs at independently
#: drawn severities lie far from the three pair curves of the grid (0.5/0.5, 0.25/0.75,
#: 0.75/0.25), so with them the threshold rose until a left-out fault was flagged unknown in
#: 49 % of its runs (98.8 % with the grid's threshold); with the single faults, 99.3 %, and
#: known single faults >= 0.25 isolated 98.6 % (grid: 97.2 %).
NOVELTY_CALIBRATION_KINDS: Final = "single"
#: Prior probability of each fault pair relative to each single fault in the isolation
#: classifier (the rows of a class are weighted so that the library's design - how many rows a
#: pair has - does not set it). Assumed 0.35: two independent faults are rarer than one (for
#: faults present with probability p each the odds are about p, which favours singles
#: further), while a pre-flight check must still name a pair it sees clearly. Measured on the
#: dev campaign 20261225 with the library's pairs at 0.5/0.5, 0.25/0.75 and 0.75/0.25
#: (benchmarks/RESULTS.md, "Pairs at unequal severities"): single faults >= 0.25 isolated /
#: pairs named 100 / 40 % at 0.25, 100 / 52.5 % at 0.35, 100 / 62.5 % at 0.4, 95.8 / 70 % at
#: 0.5 (the library's own share), 100 / 5 % at 0.125. [-]
PAIR_PRIOR: Final = 0.35
#: Whether a single fault's severity is the maximiser of its GLR along its signature curve
#: (:class:`.glr.CurveSeverity`) instead of the Gaussian process of
#: :class:`.severity.SeverityRegressor`. Off: measured on the dev campaigns 20261217/18/19
#: (each fault's held-out runs >= 0.25, its own estimator, library rows with the noise
#: re-drawn by :func:`transplant_noise`), MAE / 90 % interval coverage: the Gaussian process
#: 0.053 / 0.063 / 0.061 with 97 / 98 / 97 %; the curve 0.105 / 0.116 / 0.084 with 97 / 98 /
#: 98 % (the GP as before, on the rows as built: 0.146 / 0.136 / 0.117 with 74 / 75 / 77 %).
SEVERITY_FROM_CURVE: Final = False
#: Faults whose out-of-condition confusion with another exceeds this form a group. [-]
CONFUSION_GROUP: Final = 0.10
#: Test phase of each indicator family (where the signature is made; used to say which
#: phase or channel separates an ambiguity group).
PHASES: Final = {
    "order": "the speed holds (shaft-order spectra)",
    "ripple": "the speed holds (shaft-order spectra)",
    "amp": "the speed holds (shaft-order spectra)",
    "decay": "the unloading (pressure decay at standstill)",
    "unload": "the unloading (pressure decay at standstill)",
    "still": "the unloading (pressure decay at standstill)",
    "acc": "the whole check (accumulator exchange)",
    "breakaway": "the start from rest (breakaway)",
    "ekf": "the whole check (EKF health estimate)",
}
_NON_FEATURE_COLUMNS: Final = frozenset(
    {
        "case_key", "fault_mode", "fault_1", "severity_1", "fault_2", "severity_2", "scope_1",
        "scope_2", "source", "condition_id", "seed", "speed_scale", "temp_k", "orifice_area_m2",
        "p_a_pa", "p_b_pa", "charge_pa", "wall_s", "faulted_params_hash", "unavailable", "label",
        "run_file",
    }
)  # fmt: skip


@contextmanager
def quiet_nan() -> Iterator[None]:
    """Silence numpy's warnings on all-NaN slices (a feature a class never gives is NaN)."""
    with warnings.catch_warnings(), np.errstate(invalid="ignore", divide="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def _varies(values: pd.Series, groups: npt.NDArray[Any]) -> bool:
    """A condition column varies over the library when its condition-group means spread by
    more than 3 standard errors of a mean (the seed noise of its measurement alone does not
    make it a condition to interpolate over)."""
    v = values.to_numpy(dtype=float)
    if not np.isfinite(v).all():
        return False
    df = pd.DataFrame({"v": v, "g": groups})
    means = df.groupby("g")["v"].mean()
    if len(means) < 2:
        return False
    within = float(df.groupby("g")["v"].std(ddof=1).fillna(0.0).mean())
    n = float(df.groupby("g").size().mean())
    spread = float(means.std(ddof=1))
    return bool(spread > 3.0 * within / math.sqrt(n) + 1e-12 * abs(float(v.mean())))


def phase_of(column: str) -> str:
    """The test phase whose data makes a feature column (see :data:`PHASES`)."""
    for key, phase in PHASES.items():
        if key in column:
            return phase
    return "the pressure hold (test point)"


def row_labels(table: pd.DataFrame) -> npt.NDArray[np.str_]:
    """Class label of every library row: ``healthy``, ``id`` or ``id1+id2``."""
    f1 = table["fault_1"].fillna("").astype(str).to_numpy()
    f2 = table["fault_2"].fillna("").astype(str).to_numpy() if "fault_2" in table else None
    out = []
    for i, a in enumerate(f1):
        faults = [x for x in (a, f2[i] if f2 is not None else "") if x]
        out.append(label_of(faults))
    return np.asarray(out)


def candidate_features(table: pd.DataFrame) -> list[str]:
    """Numeric health-feature columns of a library table (indicators and feature blocks)."""
    from pumpfdi.signatures.registry import INDICATORS

    out = []
    for col in table.columns:
        if col in _NON_FEATURE_COLUMNS or col in NOT_FEATURES or col.startswith("cond_"):
            continue
        feature = col in INDICATORS or col.startswith(("ekf_", "phys_"))
        if feature and pd.api.types.is_numeric_dtype(table[col]):
            out.append(str(col))
    return out


def transplant_noise(
    t: pd.DataFrame, labels: npt.NDArray[np.str_], z: FloatArray, seed: int = TRANSPLANT_SEED
) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """Faulty rows' residuals with their sensor noise replaced by another seed's (paired rows).

    A sweep simulates every faulty case of a condition with the same noise seeds as that
    condition's healthy cases (the shipped diagnosis design: every faulty row at seed 0, the
    healthy rows at seeds 0-14). The noise realisation of a seed is the same at every condition,
    so the faulty rows share one draw: their median residual of a noise-dominated indicator
    is that draw's, not 0 (measured on the shipped library: ``breakaway_*`` -2.1 and
    ``q_a_order1_amp`` -1.2 healthy sigmas at every fault and severity, absent from the
    held-out faulty runs), and a classifier or a signature curve fitted on them learns the
    draw. The healthy row of the same condition and seed carries the same noise and the same
    out-of-condition surrogate error (common random numbers; Law, *Simulation Modeling and
    Analysis*, 5th ed., McGraw-Hill 2015, sec. 11.2), so

        z_clean = z_fault - z_healthy(c, s)     (the fault's effect, noise-free)
        z_new   = z_clean + z_healthy(c, k)     (the same fault under noise seed k)

    with ``k`` drawn uniformly from the condition's other healthy seeds (first order: the
    noise adds to the indicators whatever the fault; a residual NaN in either healthy row keeps
    the faulty row's value). Rows without such a pair (measured rows,
    calibration rows, a design whose faults use seeds the healthy cases lack) are kept.

    Parameters
    ----------
    t : pandas.DataFrame
        Library rows (``condition_id``, ``seed``, ``source`` when present).
    labels : ndarray of str
        Class of each row.
    z : ndarray of shape (n_rows, n_features)
        Residuals of the rows (healthy sigmas). [-]
    seed : int
        Seed of the draw of ``k``.

    Returns
    -------
    z_new : ndarray
        The residuals with the paired faulty rows' noise re-drawn. [-]
    z_clean : ndarray
        The residuals with the paired faulty rows' noise removed (``z_clean``; other rows as
        given): the signature curves of :class:`~pumpfdi.diagnosis.glr.SignatureGLR`. [-]
    paired : ndarray of bool
        The rows that were re-drawn.
    """
    out, clean = z.copy(), z.copy()
    paired = np.zeros(len(t), dtype=bool)
    if "condition_id" not in t or "seed" not in t or len(t) == 0:
        return out, clean, paired
    cid = t["condition_id"].astype(str).to_numpy()
    sd = pd.to_numeric(t["seed"], errors="coerce").to_numpy(dtype=float)
    src = (t["source"].fillna("simulated").astype(str).to_numpy() if "source" in t
           else np.full(len(t), "simulated"))  # fmt: skip
    healthy: dict[str, dict[int, int]] = {}
    for i in np.flatnonzero((labels == HEALTHY) & np.isfinite(sd) & (src == "simulated")).tolist():
        healthy.setdefault(cid[i], {})[int(sd[i])] = i
    rng = np.random.default_rng(seed)
    for i in range(len(t)):
        if labels[i] == HEALTHY or src[i] != "simulated" or not np.isfinite(sd[i]):
            continue
        seeds = healthy.get(cid[i], {})
        own = seeds.get(int(sd[i]))
        others = sorted(k for k in seeds if k != int(sd[i]))
        if own is None or not others:
            continue
        k = others[int(rng.integers(0, len(others)))]
        c = z[i] - z[own]
        new = c + z[seeds[k]]
        # a residual a healthy row lacks (NaN) keeps the faulty row's own value
        clean[i] = np.where(np.isfinite(c), c, z[i])
        out[i] = np.where(np.isfinite(new), new, z[i])
        paired[i] = True
    return out, clean, paired


@dataclass
class _Models:
    """Steps 4-7 fitted on one feature subset."""

    columns: list[str]
    detector: HealthDetector
    detect_classifier: Any  # uncalibrated isolation twin: P(not healthy) for detection
    cal_d2: FloatArray  # sorted out-of-fold d2 of the healthy rows
    cal_c: FloatArray  # sorted out-of-fold P(not healthy) of the healthy rows
    p_threshold: float  # a run is faulty when min(p_d2, p_c) < this
    classifier: Any
    severity: dict[str, SeverityRegressor]
    pair_extra: dict[str, float]
    novelty: SignatureNovelty | None
    glr: SignatureGLR | None
    groups: list[list[str]]
    confusion: pd.DataFrame


def sev_curve(t: pd.DataFrame) -> FloatArray:
    """The severity a row's signature-curve node sits at: ``severity_1`` (a pair's rows are
    at one severity, e.g. 0.5 + 0.5: a ray from the origin through their median)."""
    out: FloatArray = t["severity_1"].to_numpy(dtype=float)
    return out


def calibration_rows(t: pd.DataFrame, labels: npt.NDArray[np.str_]) -> npt.NDArray[np.bool_]:
    """The library's calibration cases: healthy runs between its grid points.

    Built by a design's ``calibration_healthy``
    (:func:`pumpfdi.signatures.sweep.calibration_cases`: condition id ``k<i>``, seed from
    ``CALIBRATION_SEED0``). They are kept out of the surrogate, the classifier and the
    severity fits and set only the detector's conformal threshold (split conformal,
    :meth:`.detect.HealthDetector.recalibrate`), because they are exchangeable with a
    diagnosed pump's runs and the grid's out-of-condition rows are not (see
    :data:`DETECTOR_SHRINKAGE`). Measured on two held-out campaigns: threshold 54.4 instead of
    57.7, false alarms 0 / 0.5 %, detection of single faults >= 0.25 90.7 / 92.6 % (90.0 /
    89.6 % with the out-of-condition threshold).
    """
    from pumpfdi.signatures.sweep import CALIBRATION_PREFIX, CALIBRATION_SEED0

    out: npt.NDArray[np.bool_] = _drawn_rows(t, CALIBRATION_PREFIX, CALIBRATION_SEED0) & (
        labels == HEALTHY
    )
    return out


def _drawn_rows(t: pd.DataFrame, prefix: str, seed0: int) -> npt.NDArray[np.bool_]:
    """Rows of a library's drawn calibration cases: condition id ``<prefix><i>``, seed from
    ``seed0`` on (:mod:`pumpfdi.signatures.sweep`)."""
    if "condition_id" not in t or "seed" not in t:
        return np.zeros(len(t), dtype=bool)
    cid = t["condition_id"].astype(str)
    seed = pd.to_numeric(t["seed"], errors="coerce").fillna(-1).to_numpy()
    out: npt.NDArray[np.bool_] = cid.str.match(rf"^{prefix}\d+$").to_numpy() & (seed >= seed0)
    return out


def faulty_calibration_rows(t: pd.DataFrame, labels: npt.NDArray[np.str_]) -> npt.NDArray[np.bool_]:
    """The library's faulty calibration cases: known faults between its grid points.

    Built by a design's ``calibration_faulty``
    (:func:`pumpfdi.signatures.sweep.calibration_faulty_cases`: condition id ``kf<i>``, seed
    from ``CALIBRATION_FAULTY_SEED0``; single faults and pairs at severities and conditions
    drawn between the grid's). They are kept out of every fit and set only the novelty's
    conformal threshold (:meth:`.novelty.SignatureNovelty.recalibrate`,
    :data:`NOVELTY_FROM_CALIBRATION`).
    """
    from pumpfdi.signatures.sweep import CALIBRATION_FAULTY_PREFIX, CALIBRATION_FAULTY_SEED0

    drawn = _drawn_rows(t, CALIBRATION_FAULTY_PREFIX, CALIBRATION_FAULTY_SEED0)
    out: npt.NDArray[np.bool_] = drawn & (labels != HEALTHY)
    return out


@dataclass
class Diagnoser:
    """Fit once per library; diagnose rows measured like the library's.

    Parameters
    ----------
    false_alarm_rate : float
        Detection: probability of calling a healthy run faulty. [-]
    novelty_rate : float
        Novelty: probability of calling a known fault's run unknown. [-]
    coverage : float
        Severity interval coverage. [-]
    min_sensitivity : float
        Feature selection: healthy sigmas a fault must move a feature by. [-]
    classifier : str
        ``"logistic"`` or ``"hgb"`` (:func:`.classify.make_fault_classifier`).
    exclude_faults : tuple of str
        Faults whose rows (alone or in pairs) are left out of the fit (novelty tests).
    n_splits : int
        Folds of every out-of-condition estimate. [-]
    pair_prior : float
        Prior probability of a fault pair relative to a single fault in the isolation
        (:data:`PAIR_PRIOR`). [-]
    """

    false_alarm_rate: float = 0.01
    novelty_rate: float = 0.02
    coverage: float = 0.9
    min_sensitivity: float = 3.0
    classifier: str = "logistic"
    exclude_faults: tuple[str, ...] = ()
    n_splits: int = 5
    pair_prior: float = PAIR_PRIOR
    # fitted state
    conditions_: list[str] = field(default_factory=list)
    candidates_: list[str] = field(default_factory=list)
    features_: list[str] = field(default_factory=list)
    residuals_: NominalResiduals | None = None
    table_: pd.DataFrame | None = None
    labels_: npt.NDArray[np.str_] | None = None
    z_: FloatArray | None = None
    z_calibration_: FloatArray | None = None
    z_cal_faulty_: FloatArray | None = None
    cond_cal_faulty_: FloatArray | None = None
    labels_cal_faulty_: npt.NDArray[np.str_] | None = None
    sensitivity_: pd.Series | None = None
    surrogate_bias_: pd.Series | None = None
    surrogate_z_std_: pd.Series | None = None
    separations_: dict[tuple[str, str], list[dict[str, Any]]] = field(default_factory=dict)
    out_of_condition_: bool = False
    healthy_spread_: pd.Series | None = None
    transplanted_: npt.NDArray[np.bool_] | None = None
    z_clean_: FloatArray | None = None
    _sub: dict[tuple[str, ...], _Models] = field(default_factory=dict, repr=False)

    # ------------------------------------------------------------------ fit
    def fit(self, table: pd.DataFrame) -> Diagnoser:
        """Fit every step on a library table (see the module docstring).

        Parameters
        ----------
        table : pandas.DataFrame
            ``Library.table``: one row per case.

        Returns
        -------
        Diagnoser
            ``self``.

        Raises
        ------
        InputError
            Too few healthy rows for the false-alarm rate, or no usable feature.
        """
        t = table.reset_index(drop=True)
        labels = row_labels(t)
        if self.exclude_faults:
            drop = np.array([any(f in self.exclude_faults for f in faults_of(lb)) for lb in labels])
            t, labels = t[~drop].reset_index(drop=True), labels[~drop]
        cal = calibration_rows(t, labels)
        cal_table = t[cal].reset_index(drop=True)
        cal_f = faulty_calibration_rows(t, labels)
        keep = ~(cal | cal_f)
        if NOVELTY_CALIBRATION_KINDS == "single":  # the pairs among them set nothing
            cal_f &= np.array([len(faults_of(lb)) == 1 for lb in labels], dtype=bool)
        cal_f_table, self.labels_cal_faulty_ = t[cal_f].reset_index(drop=True), labels[cal_f]
        t, labels = t[keep].reset_index(drop=True), labels[keep]
        healthy = labels == HEALTHY
        need = math.ceil(1.0 / self.false_alarm_rate - 1.0)
        if healthy.sum() < need:
            raise InputError(
                f"the library has {int(healthy.sum())} healthy rows; a false-alarm rate of "
                f"{self.false_alarm_rate:g} needs at least {need}"
            )
        n_faulty = int((~healthy).sum())
        need_f = math.ceil(1.0 / self.novelty_rate - 1.0)
        if n_faulty < need_f:
            raise InputError(
                f"the library has {n_faulty} faulty rows; a novelty rate of "
                f"{self.novelty_rate:g} needs at least {need_f}"
            )
        h = t[healthy]
        groups = self._groups(t)
        self.conditions_ = [
            c for c in CONDITION_COLUMNS if c in t and _varies(h[c], groups[healthy])
        ]
        cands = []
        for c in candidate_features(t):
            v = h[c].to_numpy(dtype=float)
            ok = np.isfinite(v)
            if ok.mean() >= 1.0 - MAX_HEALTHY_NAN and np.std(v[ok]) > 0.0:
                cands.append(c)
        if not cands:
            raise InputError("the library has no feature that its healthy rows give")
        self.candidates_ = cands
        cols = self.conditions_ + cands
        x_all = t[cols].to_numpy(dtype=float)
        est = NominalResiduals(n_conditions=len(self.conditions_))
        # residuals of every row out-of-condition: the surrogate without the row's condition
        from sklearn.base import clone

        folds = condition_folds(groups)
        self.out_of_condition_ = bool(folds)
        fit_groups = groups[healthy] if folds else None
        self.residuals_ = clone(est).fit(x_all[healthy], groups=fit_groups)
        # rows no fold predicts by interpolation (too few conditions, or a left-out condition
        # outside the others' range) keep the full surrogate's residuals
        z = self.residuals_.transform(x_all)
        cond = x_all[:, : len(self.conditions_)]
        for train, test in folds:
            tr = train[healthy[train]]
            te = inside(cond, tr, test)
            if te.size:
                z[te] = clone(est).fit(x_all[tr], groups=groups[tr]).transform(x_all[te])
        err = surrogate_error(x_all[healthy], groups[healthy], est, self.n_splits)
        self.surrogate_bias_ = pd.Series(err["bias"], index=cands)
        self.surrogate_z_std_ = pd.Series(err["z_std"], index=cands)
        if TRANSPLANT_NOISE:
            z, self.z_clean_, self.transplanted_ = transplant_noise(t, labels, z)
        else:
            self.z_clean_, self.transplanted_ = z, np.zeros(len(t), dtype=bool)
        self.table_, self.labels_, self.z_ = t, labels, z
        self.z_calibration_ = None
        if len(cal_table) >= need:  # enough off-grid healthy runs for the detector's threshold
            self.z_calibration_ = self.residuals_.transform(
                cal_table.reindex(columns=cols).to_numpy(dtype=float)
            )
        self.z_cal_faulty_ = self.cond_cal_faulty_ = None
        if len(cal_f_table) >= need_f:  # enough off-grid faulty runs for the novelty threshold
            self.z_cal_faulty_ = self.residuals_.transform(
                cal_f_table.reindex(columns=cols).to_numpy(dtype=float)
            )
            self.cond_cal_faulty_ = self._conditions(cal_f_table)
        # sensitivity against the healthy rows' actual out-of-condition spread (the 95 %
        # quantile of |z| over 1.96, at least 1): a heavy-tailed indicator counts for less
        with quiet_nan():
            q95 = np.nanquantile(np.abs(z[healthy]), 0.95, axis=0)
        self.healthy_spread_ = pd.Series(np.fmax(np.nan_to_num(q95 / 1.96, nan=1.0), 1.0),
                                         index=cands)  # fmt: skip
        self.sensitivity_ = self._sensitivity(t, labels, z, cands) / self.healthy_spread_
        self.features_ = [c for c in cands if self.sensitivity_[c] >= self.min_sensitivity]
        if not self.features_:
            raise InputError(
                f"no feature moves by {self.min_sensitivity:g} healthy sigmas for any library fault"
            )
        self.separations_ = self._separations(t, labels, z, cands)
        self._sub = {}
        self.submodel(tuple(self.features_))
        return self

    @staticmethod
    def _groups(t: pd.DataFrame) -> npt.NDArray[Any]:
        if "condition_id" in t and t["condition_id"].notna().all():
            cid = t["condition_id"].astype(str)
            if "source" in t:
                cid = cid + "/" + t["source"].fillna("simulated").astype(str)
            return cid.to_numpy()
        return np.arange(len(t))

    @staticmethod
    def _sensitivity(
        t: pd.DataFrame, labels: npt.NDArray[np.str_], z: FloatArray, cands: list[str]
    ) -> pd.Series:
        best = np.zeros(len(cands))
        sev = t["severity_1"].to_numpy(dtype=float)
        for lb in np.unique(labels):
            if lb == HEALTHY or len(faults_of(lb)) != 1:
                continue
            rows = labels == lb
            top = rows & (sev >= np.nanmax(sev[rows]) - 1e-9)
            with quiet_nan():
                med = np.abs(np.nanmedian(z[top], axis=0))
            best = np.fmax(best, np.nan_to_num(med))
        return pd.Series(best, index=cands)

    @staticmethod
    def _separations(
        t: pd.DataFrame, labels: npt.NDArray[np.str_], z: FloatArray, cands: list[str]
    ) -> dict[tuple[str, str], list[dict[str, Any]]]:
        """For every two single faults, the features that separate them best (all candidate
        features, also those a Run may lack: the channel that would help)."""
        from pumpfdi.signatures.registry import INDICATORS

        sev = t["severity_1"].to_numpy(dtype=float)
        singles = sorted({lb for lb in labels if lb != HEALTHY and len(faults_of(lb)) == 1})
        stats = {}
        for lb in singles:
            rows = (labels == lb) & (sev >= 0.45)
            zz = np.arcsinh(z[rows] / 3.0)
            with quiet_nan():
                stats[lb] = (np.nanmean(zz, axis=0), np.nanvar(zz, axis=0))
        out: dict[tuple[str, str], list[dict[str, Any]]] = {}
        for i, a in enumerate(singles):
            for b in singles[i + 1 :]:
                (ma, va), (mb, vb) = stats[a], stats[b]
                with np.errstate(invalid="ignore", divide="ignore"):
                    sep = np.abs(ma - mb) / np.sqrt(0.5 * (va + vb) + 1e-6)
                order = np.argsort(-np.nan_to_num(sep))[:3]
                out[(a, b)] = [
                    {
                        "feature": cands[j],
                        "separation": float(sep[j]),
                        "channels": list(INDICATORS[cands[j]].channels)
                        if cands[j] in INDICATORS else list(BLOCK_CHANNELS.get(cands[j], ())),
                        "phase": phase_of(cands[j]),
                    }
                    for j in order
                    if np.isfinite(sep[j])
                ]  # fmt: skip
        return out

    def submodel(self, columns: tuple[str, ...]) -> _Models:
        """Steps 4-7 fitted on the feature columns ``columns`` (cached).

        Parameters
        ----------
        columns : tuple of str
            A subset of ``features_`` (those a Run provides).

        Returns
        -------
        _Models
            Detector, classifier, severity regressors, novelty, ambiguity groups.
        """
        if columns in self._sub:
            return self._sub[columns]
        assert self.z_ is not None and self.table_ is not None and self.labels_ is not None
        if not columns:
            raise InputError("no diagnosis feature is available for this run")
        idx = [self.candidates_.index(c) for c in columns]
        z = self.z_[:, idx]
        t, labels = self.table_, self.labels_
        groups = self._groups(t)
        healthy = labels == HEALTHY
        detector = HealthDetector(
            self.false_alarm_rate, self.n_splits, correlation_shrinkage=DETECTOR_SHRINKAGE
        ).fit(np.nan_to_num(z[healthy], nan=0.0), groups=groups[healthy])
        if self.z_calibration_ is not None:
            # split conformal: the threshold from healthy runs between the grid points, with
            # the surrogate of every grid row - residuals like a diagnosed pump's
            detector.recalibrate(np.nan_to_num(self.z_calibration_[:, idx], nan=0.0))
        _, counts = np.unique(labels, return_counts=True)
        folds = int(min(self.n_splits, max(2, counts.min())))
        trainable = np.isin(labels, np.unique(labels)[counts >= folds])
        weight = self._class_weights(labels)
        clf = make_fault_classifier(self.classifier, cv=folds).fit(
            z[trainable], labels[trainable], classifier__sample_weight=weight[trainable]
        )
        confusion, fault_groups, p_not_healthy, det_clf = self._confusion(z, labels, groups)
        cal_d2 = np.sort(detector.oof_scores_)
        cal_c = np.sort(p_not_healthy[healthy])
        branches = [rank_p_value(cal_d2, detector.oof_scores_)]
        faulty = ~healthy
        glr = None
        if DETECT_WITH_GLR and faulty.sum() >= 1 and self.z_clean_ is not None:
            # the same healthy rows as the detector's p-values: the calibration runs, or the
            # grid's healthy rows (the curves are fitted on faulty rows only)
            zh = (self.z_calibration_[:, idx] if self.z_calibration_ is not None
                  else z[healthy])  # fmt: skip
            glr = SignatureGLR(
                self.false_alarm_rate,
                per_class=GLR_PER_CLASS,
                covariance=GLR_COVARIANCE,
                n_splits=self.n_splits,
            ).fit(
                self.z_clean_[:, idx][faulty],
                labels[faulty],
                severity=sev_curve(t)[faulty],
                scale=self._scale(z, healthy),
                healthy=np.nan_to_num(zh, nan=0.0),
            )
            # the calibration rows' own (cross-fitted) statistics: none is scored by the
            # whitening or class scales it helped estimate
            branches.append(rank_p_value(glr.calibration_scores_, glr.oof_scores_))
        if DETECT_WITH_CLASSIFIER:
            branches.append(rank_p_value(cal_c, p_not_healthy[healthy]))
        p_threshold = combined_threshold(np.column_stack(branches), self.false_alarm_rate)
        severity: dict[str, SeverityRegressor] = {}
        sev1 = t["severity_1"].to_numpy(dtype=float)
        sev2 = (
            t["severity_2"].to_numpy(dtype=float) if "severity_2" in t else np.full(len(t), np.nan)
        )
        f1 = t["fault_1"].fillna("").astype(str).to_numpy()
        for lb in np.unique(labels):
            if lb == HEALTHY or len(faults_of(lb)) != 1:
                continue
            rows = labels == lb
            if rows.sum() >= 4 and SEVERITY_FROM_CURVE:
                severity[lb] = CurveSeverity(coverage=self.coverage).fit(
                    z[rows], sev1[rows], scale=self._scale(z, healthy)
                )
            elif rows.sum() >= 4:
                severity[lb] = SeverityRegressor(coverage=self.coverage).fit(z[rows], sev1[rows])
        pair_err: dict[str, list[float]] = {}
        for lb in np.unique(labels):
            fs = faults_of(lb)
            if len(fs) != 2:
                continue
            rows = np.flatnonzero(labels == lb)
            for f in fs:
                if f not in severity:
                    continue
                true = np.where(f1[rows] == f, sev1[rows], sev2[rows])
                pred = severity[f].predict(z[rows])
                pair_err.setdefault(f, []).extend(np.abs(pred - true).tolist())
        pair_extra = {
            f: max(conformal_halfwidth(np.asarray(e), self.coverage) - severity[f].halfwidth_, 0.0)
            for f, e in pair_err.items()
        }
        novelty = None
        if faulty.sum() >= 3:
            novelty = SignatureNovelty(
                self.novelty_rate, n_splits=self.n_splits, covariance=NOVELTY_COVARIANCE,
                n_conditions=len(self.conditions_), norm=NOVELTY_NORM,
            ).fit(
                np.hstack([z, self._conditions(t)])[faulty], labels[faulty],
                groups=groups[faulty], severity=sev1[faulty],
                sample_weight=weight[faulty],
                scope=self._scopes(t)[faulty] if NOVELTY_BY_SCOPE else None,
                healthy=(None if self.z_calibration_ is None
                         else np.nan_to_num(self.z_calibration_[:, idx], nan=0.0)),
            )  # fmt: skip
            zf, cf, lf = self.z_cal_faulty_, self.cond_cal_faulty_, self.labels_cal_faulty_
            if NOVELTY_FROM_CALIBRATION and zf is not None and cf is not None and lf is not None:
                # split conformal: the threshold from known faults between the grid's
                # severities and conditions, scored against the curves of every grid row
                novelty.recalibrate(np.hstack([zf[:, idx], cf]),
                                    sample_weight=self._class_weights(lf))  # fmt: skip
        models = _Models(list(columns), detector, det_clf, cal_d2, cal_c, p_threshold, clf,
                         severity, pair_extra, novelty, glr,
                         fault_groups, confusion)  # fmt: skip
        self._sub[columns] = models
        return models

    @staticmethod
    def _scopes(t: pd.DataFrame) -> npt.NDArray[np.str_]:
        """Where each library row's faults sit: ``scope_1 | scope_2`` (empty where the table
        has no scope, e.g. a library of measured runs)."""
        parts = [
            t[c].fillna("").astype(str) if c in t else pd.Series("", index=t.index)
            for c in ("scope_1", "scope_2")
        ]
        out: npt.NDArray[np.str_] = (parts[0] + "|" + parts[1]).to_numpy(dtype=str)
        return out

    @staticmethod
    def _scale(z: FloatArray, healthy: npt.NDArray[np.bool_]) -> FloatArray:
        """Whitening scale of the signature curves: each residual's healthy scatter."""
        sd = np.std(np.nan_to_num(z[healthy], nan=0.0), axis=0)
        out: FloatArray = np.where(sd > 0.0, sd, 1.0)
        return out

    def _class_weights(self, labels: npt.NDArray[np.str_]) -> FloatArray:
        """Row weights of the isolation fit: 1 for healthy and single-fault rows; a pair's rows
        together weigh ``pair_prior`` times a single fault's mean row count."""
        pair = np.array([len(faults_of(lb)) == 2 for lb in labels], dtype=bool)
        single = ~pair & (labels != HEALTHY)
        w = np.ones(len(labels))
        if not pair.any() or not single.any():
            return w
        _, n_single = np.unique(labels[single], return_counts=True)
        names, n_pair = np.unique(labels[pair], return_counts=True)
        per = dict(zip(names.tolist(), (self.pair_prior * n_single.mean() / n_pair).tolist(),
                       strict=True))  # fmt: skip
        w[pair] = [per[lb] for lb in labels[pair].tolist()]
        return w

    def _confusion(
        self, z: FloatArray, labels: npt.NDArray[np.str_], groups: npt.NDArray[Any]
    ) -> tuple[pd.DataFrame, list[list[str]], FloatArray, Any]:
        """Out-of-condition probabilities of an uncalibrated, faster twin of the isolation
        classifier: its confusion matrix, the groups of faults it confuses, each row's
        out-of-fold probability of not being healthy, and the twin fitted on every row."""
        from sklearn.base import clone
        from sklearn.model_selection import GroupKFold, cross_val_predict

        pipe = make_fault_classifier(self.classifier)
        pipe.steps[-1] = ("classifier", pipe.steps[-1][1].estimator)  # no calibration here
        from sklearn.model_selection import StratifiedKFold

        from pumpfdi.diagnosis.residuals import MIN_CONDITIONS

        fit_params = {"classifier__sample_weight": self._class_weights(labels)}
        fitted = clone(pipe).fit(z, labels, **fit_params)
        classes_fit = list(fitted.classes_)
        _, counts = np.unique(labels, return_counts=True)
        k = min(self.n_splits, len(np.unique(groups)))
        with warnings.catch_warnings():
            # a fold whose training rows lack a class (a fault at few conditions) predicts it
            # with probability 0 there: a pessimistic out-of-fold estimate, which is the point
            warnings.filterwarnings("ignore", message="Number of classes in training fold")
            if k >= MIN_CONDITIONS:
                cv: Any = GroupKFold(k)
                proba = cross_val_predict(
                    pipe, z, labels, groups=groups, cv=cv, method="predict_proba",
                    params=fit_params,
                )  # fmt: skip
            elif counts.min() >= 2:  # too few conditions to leave out: stratified folds
                cv = StratifiedKFold(int(min(self.n_splits, counts.min())), shuffle=True,
                                     random_state=0)  # fmt: skip
                proba = cross_val_predict(pipe, z, labels, cv=cv, method="predict_proba",
                                          params=fit_params)  # fmt: skip
            else:
                proba = fitted.predict_proba(z)
        pred = np.asarray(classes_fit)[np.argmax(proba, axis=1)]
        p_not = 1.0 - proba[:, classes_fit.index(HEALTHY)]
        classes = sorted(set(labels))
        conf = pd.crosstab(
            pd.Series(labels, name="true"), pd.Series(pred, name="predicted"), normalize="index"
        ).reindex(index=classes, columns=classes, fill_value=0.0)
        rate = conf.to_numpy(dtype=float)
        pos = {c: i for i, c in enumerate(classes)}
        parent = {c: c for c in classes if c != HEALTHY}

        def find(c: str) -> str:
            while parent[c] != c:
                c = parent[c]
            return c

        for a in parent:
            for b in parent:
                if a < b and max(rate[pos[a], pos[b]], rate[pos[b], pos[a]]) >= CONFUSION_GROUP:
                    parent[find(a)] = find(b)
        members: dict[str, list[str]] = {}
        for c in parent:
            members.setdefault(find(c), []).append(c)
        groups_out = sorted(sorted(g) for g in members.values() if len(g) > 1)
        return conf, groups_out, p_not, fitted

    # ------------------------------------------------------------------ predict
    def residual_frame(self, rows: pd.DataFrame) -> pd.DataFrame:
        """Residuals (healthy sigmas) of measured rows for every candidate feature."""
        assert self.residuals_ is not None
        x = rows.reindex(columns=self.conditions_ + self.candidates_).to_numpy(dtype=float)
        cond_ok = np.isfinite(x[:, : len(self.conditions_)]).all(axis=1)
        z = np.full((len(rows), len(self.candidates_)), np.nan)
        if cond_ok.any():
            z[cond_ok] = self.residuals_.transform(x[cond_ok])
        return pd.DataFrame(z, columns=self.candidates_, index=rows.index)

    def available(self, row: pd.Series, z: pd.Series) -> tuple[tuple[str, ...], dict[str, str]]:
        """The selected features a measured row provides, and why the others are missing."""
        unavailable = set(str(row.get("unavailable", "") or "").split(",")) - {""}
        noisy = set(str(row.get("noisy", "") or "").split(",")) - {""}
        skipped: dict[str, str] = {}
        cols = []
        for c in self.features_:
            if c in unavailable:
                skipped[c] = "the run lacks a channel it needs"
            elif c in noisy:
                skipped[c] = "its channel is noisier than the library's sensor"
            elif c.startswith("ekf_") and not np.isfinite(z[c]):
                diverged = float(row.get("ekf_diverged", 0.0) or 0.0) > 0.5
                skipped[c] = "the EKF diverged" if diverged else "no EKF estimate"
            elif c.startswith("phys_") and not np.isfinite(z[c]):
                skipped[c] = "not measurable on this run (no unloading decay or temperature)"
            else:
                cols.append(c)
        return tuple(cols), skipped

    def _conditions(self, rows: pd.DataFrame) -> FloatArray:
        """The operating-condition columns (``conditions_``) of table rows."""
        out: FloatArray = rows.reindex(columns=self.conditions_).to_numpy(dtype=float)
        return out

    def scores(self, z: FloatArray, models: _Models, cond: FloatArray) -> dict[str, Any]:
        """Detector, novelty and classifier outputs for residual rows ``z`` (n, columns) at
        the operating conditions ``cond`` (n, ``conditions_``)."""
        zz = np.nan_to_num(z, nan=0.0)
        d2 = models.detector.statistic(zz)
        dc = models.detect_classifier
        c = 1.0 - dc.predict_proba(z)[:, list(dc.classes_).index(HEALTHY)]
        p_d, p_c = rank_p_value(models.cal_d2, d2), rank_p_value(models.cal_c, c)
        p = np.minimum(p_d, p_c) if DETECT_WITH_CLASSIFIER else p_d
        g = np.full(len(z), np.nan)
        p_g = np.full(len(z), np.nan)
        if models.glr is not None:
            g = models.glr.statistic(zz)
            p_g = rank_p_value(models.glr.calibration_scores_, g)
            p = np.minimum(p, p_g)
        out: dict[str, Any] = {
            "glr": g,
            "p_glr": p_g,
            "statistic": d2,
            "p_value": p,
            "p_mahalanobis": p_d,
            "p_classifier": p_c,
            "p_not_healthy": c,
            "faulty": p < models.p_threshold,
            "proba": models.classifier.predict_proba(z),
            "classes": list(models.classifier.classes_),
        }
        if models.novelty is not None:
            zc = np.hstack([z, cond])
            out["ratio"] = models.novelty.ratio(zc)
            out["novel"] = models.novelty.predict(zc) < 0
        else:
            out["ratio"] = np.full(len(z), np.nan)
            out["novel"] = np.zeros(len(z), dtype=bool)
        return out

    def detection_limits(self, models: _Models) -> dict[str, float]:
        """Per single fault, the smallest severity a noise-free run of it is detected at.

        The GLR statistic of the fault's own signature curve point (the library's median
        noise-free residuals at that severity, :class:`.glr.SignatureGLR`, as a run is scored:
        whitened, each class against its own healthy tail) against the detection threshold:
        a run with noise is detected about half the time there, less below. ``nan`` when the
        curve never crosses it up to :data:`.glr.S_MAX`.

        Parameters
        ----------
        models : _Models
            A fitted submodel (its GLR, calibration scores and threshold).

        Returns
        -------
        dict
            Fault id -> severity. [-]
        """
        glr = models.glr
        if glr is None:
            return {}
        out: dict[str, float] = {}
        for k, label in enumerate(glr.classes_):
            if label == HEALTHY or len(faults_of(label)) != 1:
                continue
            pts = glr.curves_[k] * glr.scale_[None, :]
            p = rank_p_value(glr.calibration_scores_, glr.statistic(pts))
            hit = np.flatnonzero(p < models.p_threshold)
            out[label] = float(glr.grid_[hit[0]]) if hit.size else math.nan
        return out

    def severity_of(
        self, label: str, z: FloatArray, models: _Models
    ) -> tuple[float | tuple[float, ...], Any]:
        """Severity estimate(s) and conformal interval(s) of a candidate for one row."""
        fs = faults_of(label)
        sev, ints = [], []
        for f in fs:
            reg = models.severity.get(f)
            if reg is None:
                sev.append(math.nan)
                ints.append((math.nan, math.nan))
                continue
            extra = models.pair_extra.get(f, 0.0) if len(fs) == 2 else 0.0
            s = float(reg.predict(z)[0])
            lo, hi = reg.predict_interval(z, extra)[0]
            sev.append(s)
            ints.append((float(lo), float(hi)))
        if len(fs) == 1:
            return sev[0], ints[0]
        return tuple(sev), tuple(ints)

    def nearest(
        self, z: FloatArray, models: _Models, cond: FloatArray, k: int = 3
    ) -> list[dict[str, Any]]:
        """The ``k`` nearest library signatures (faulty rows) of one row (residuals ``z``,
        operating condition ``cond``)."""
        if models.novelty is None or self.table_ is None or self.labels_ is None:
            return []
        d, idx = models.novelty.nearest(np.hstack([z, cond]), k)
        faulty_rows = self.table_[self.labels_ != HEALTHY].reset_index(drop=True)
        out = []
        for dist, i in zip(d[0], idx[0], strict=True):
            r = faulty_rows.iloc[int(i)]
            out.append(
                {
                    "fault": label_of([x for x in (r["fault_1"], r.get("fault_2", "")) if x]),
                    "severity_1": float(r["severity_1"]),
                    "severity_2": float(r.get("severity_2", math.nan)),
                    "temp_k": float(r.get("temp_mean_k", math.nan)),
                    "charge_pa": float(r.get("cond_charge_pa", math.nan)),
                    "case_key": str(r.get("case_key", "")),
                    "distance": float(dist),
                }
            )
        return out

    def typical(self, label: str, severity: float, columns: Sequence[str]) -> dict[str, float]:
        """Median residuals of a library class near a severity (what that fault looks like)."""
        if self.z_ is None or self.labels_ is None or self.table_ is None:
            return {}
        rows = self.labels_ == label
        if not rows.any():
            return {}
        sev = self.table_["severity_1"].to_numpy(dtype=float)
        if len(faults_of(label)) == 1 and math.isfinite(severity):
            levels = np.unique(sev[rows])
            near = levels[np.argmin(np.abs(levels - severity))]
            rows = rows & (np.abs(sev - near) < 1e-9)
        idx = [self.candidates_.index(c) for c in columns]
        with quiet_nan():
            med = np.nanmedian(self.z_[rows][:, idx], axis=0)
        return {c: float(v) for c, v in zip(columns, med, strict=True)}
