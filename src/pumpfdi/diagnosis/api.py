"""``pumpfdi.diagnose(run, library=None)``: one Run in, a :class:`~.result.Diagnosis` out.

The Run (simulated or replayed) is measured exactly as the library's rows were
(:func:`pumpfdi.diagnosis.features.measure`: indicators plus feature blocks), its residuals at
its own operating condition are computed against the library's healthy pump, and the fitted
:class:`~.diagnoser.Diagnoser` decides: healthy (detector), unknown (novelty), or which fault
and how severe (isolation, severity), with the ambiguity groups and the explanation.

Fitting a Diagnoser to a library takes seconds to a minute; it is done once per library and
option set and cached in the process and on disk (``$PUMPFDI_CACHE_DIR``, default
``~/.cache/pumpfdi``; a pickle keyed by the library hash, the model version, the digest of
the diagnosis sources and the scikit-learn version, written atomically and only ever read
back by pumpfdi itself).
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import pickle
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, Final

import numpy as np
import pandas as pd

from pumpfdi._version import __version__
from pumpfdi.diagnosis.classify import HEALTHY, faults_of
from pumpfdi.diagnosis.diagnoser import MODEL_VERSION, PAIR_PRIOR, Diagnoser
from pumpfdi.diagnosis.features import feature_blocks, measure
from pumpfdi.diagnosis.result import Candidate, Diagnosis
from pumpfdi.diagnosis.sensing import indicators_of, noisy_channels
from pumpfdi.errors import ConfigError, InputError
from pumpfdi.run import Run
from pumpfdi.signatures.library import WALL_CLOCK_COLUMNS, WALL_CLOCK_FIELDS, Library, open_library

log = logging.getLogger(__name__)

#: Shipped diagnosis library of a pump: ``signatures/<pump>-diagnosis``.
LIBRARY_SUFFIX: Final = "-diagnosis"
#: Candidates listed (those above 1 % probability). [-]
MAX_CANDIDATES: Final = 5
MIN_PROBABILITY: Final = 0.01
#: A candidate below this probability whose group holds more is reported as ambiguous. [-]
AMBIGUOUS_BELOW: Final = 0.8
#: Detection limits at or above this severity are reported (the library's smallest is 0.2). [-]
LIMIT_REPORTED: Final = 0.2
#: The extra measurement or test phase that would resolve a fault the pre-flight check sees
#: weakly (the physics of docs/diagnosis.md, "Observability").
SEPARATING_MEASUREMENTS: Final = {
    "accumulator_precharge_loss": (
        "seen only through the accumulator pressure swing; a lower-range accumulator pressure "
        "sensor (0-100 bar: a quarter of the noise) or a longer high-pressure phase would "
        "resolve a smaller loss"
    ),
    "fluid_aeration": (
        "the air is compressed fifty-fold at the charge pressure; only a phase below the "
        "charge pressure (a bleed valve) would show a little air"
    ),
}
#: Residuals listed as the decision's drivers. [-]
N_DRIVERS: Final = 6

_FITTED: dict[str, Diagnoser] = {}


@dataclass(frozen=True)
class DiagnosisOptions:
    """Rates and choices of a diagnosis (they enter the fit cache key).

    Attributes
    ----------
    false_alarm_rate : float
        Probability of calling a healthy pump faulty. [-]
    novelty_rate : float
        Probability of calling a known fault unknown. [-]
    coverage : float
        Severity-interval coverage. [-]
    classifier : str
        ``logistic`` or ``hgb``.
    exclude_faults : tuple of str
        Library faults left out (novelty tests).
    pair_prior : float
        Prior probability of a fault pair relative to a single fault in the isolation
        (:data:`pumpfdi.diagnosis.diagnoser.PAIR_PRIOR`), > 0. [-]
    """

    false_alarm_rate: float = 0.01
    novelty_rate: float = 0.02
    coverage: float = 0.9
    classifier: str = "logistic"
    exclude_faults: tuple[str, ...] = ()
    pair_prior: float = PAIR_PRIOR

    def __post_init__(self) -> None:
        for name in ("false_alarm_rate", "novelty_rate", "coverage"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and 0.0 < float(v) < 1.0):
                raise ConfigError(f"{name}: {v!r} must be in (0, 1)")
        if self.classifier not in ("logistic", "hgb"):
            raise ConfigError(f"classifier: {self.classifier!r} is not 'logistic' or 'hgb'")
        v = self.pair_prior
        if not (isinstance(v, (int, float)) and math.isfinite(float(v)) and float(v) > 0.0):
            raise ConfigError(f"pair_prior: {v!r} must be > 0")


def library_hash(library: Library) -> str:
    """SHA-256 (16 hex digits) of a library's content: manifest (no wall clock) and rows."""
    man = {k: v for k, v in library.manifest.items() if k not in WALL_CLOCK_FIELDS}
    t = library.table.drop(columns=[c for c in WALL_CLOCK_COLUMNS if c in library.table])
    t = t.reindex(sorted(t.columns), axis=1)
    h = hashlib.sha256(json.dumps(man, sort_keys=True, default=str).encode())
    h.update(pd.util.hash_pandas_object(t, index=False).to_numpy().tobytes())
    return h.hexdigest()[:16]


def default_library(pump_id: str) -> Library:
    """The shipped diagnosis library of a pump (``signatures/<pump>-diagnosis``).

    Raises
    ------
    InputError
        No shipped diagnosis library for that pump (name the ones there are).
    """
    from pumpfdi.resources import signatures_dir

    root = Path(str(signatures_dir()))
    path = root / f"{pump_id}{LIBRARY_SUFFIX}"
    if not path.is_dir():
        have = sorted(p.name for p in root.iterdir() if p.name.endswith(LIBRARY_SUFFIX))
        raise InputError(
            f"no diagnosis library for pump {pump_id!r} in {root} (there: "
            f"{', '.join(have) or 'none'}); build it with `pumpfdi signatures build --design "
            f"signatures/{pump_id}{LIBRARY_SUFFIX}.toml --out signatures/{pump_id}"
            f"{LIBRARY_SUFFIX}` or pass --library"
        )
    return open_library(path)


def check_library(library: Library, pump_id: str | None) -> list[str]:
    """Refuse a library that cannot diagnose this pump with this code; return notes.

    Raises
    ------
    InputError
        Another pump; indicators of another major version; feature blocks of other versions
        (one line naming the library and the mismatch).
    """
    from pumpfdi.signatures.registry import INDICATORS_VERSION
    from pumpfdi.signatures.sweep import sources_digest

    m = library.manifest
    path = library.path
    lib_pump = m.get("pump_id")
    if pump_id and lib_pump and lib_pump != pump_id:
        raise InputError(
            f"{path}: library built for pump {lib_pump!r}, the run is of pump {pump_id!r} "
            "(pass --library for that pump, or --pump)"
        )
    lib_ind = str(m.get("indicator_definitions", {}).get("version", "?"))
    if lib_ind.split(".")[0] != INDICATORS_VERSION.split(".")[0] or lib_ind == "?":
        raise InputError(
            f"{path}: built with indicators {lib_ind}, this pumpfdi computes indicators "
            f"{INDICATORS_VERSION}; rebuild the library (pumpfdi signatures build)"
        )
    blocks = feature_blocks()
    for name, version in (m.get("features") or {}).items():
        fn = blocks.get(name)
        have = getattr(fn, "version", None) if fn is not None else None
        if have != version:
            raise InputError(
                f"{path}: feature block {name!r} is version {version}, this pumpfdi has "
                f"{have or 'no such block'}; rebuild the library (pumpfdi signatures build)"
            )
    notes = []
    if lib_ind != INDICATORS_VERSION:
        notes.append(f"library indicators {lib_ind}, running {INDICATORS_VERSION}")
    built = m.get("sources_sha256")
    if built and built != sources_digest():
        notes.append(
            f"library made by other model/indicator sources ({built}); rebuild it for "
            "numbers traceable to this code"
        )
    return notes


def code_digest() -> str:
    """SHA-256 (16 hex digits) of the diagnosis package's sources: a fitted model from other
    code is never loaded from the cache (the model version alone may lag a code change)."""
    h = hashlib.sha256()
    for f in sorted(Path(__file__).resolve().parent.glob("*.py")):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def _cache_dir() -> Path:
    from pumpfdi.resources import cache_dir

    return cache_dir()


def fitted(library: Library, options: DiagnosisOptions | None = None) -> Diagnoser:
    """The Diagnoser of a library (fitted once; cached in memory and on disk)."""
    import sklearn

    opts = options or DiagnosisOptions()
    key_src = [library_hash(library), MODEL_VERSION, code_digest(), sklearn.__version__,
               asdict(opts)]  # fmt: skip
    key = hashlib.sha256(json.dumps(key_src, sort_keys=True).encode()).hexdigest()[:20]
    if key in _FITTED:
        return _FITTED[key]
    path = _cache_dir() / f"diagnoser-{key}.pkl"
    if path.is_file():
        try:
            with path.open("rb") as fh:
                model = pickle.load(fh)  # our own cache file, keyed by content
            if isinstance(model, Diagnoser):
                _FITTED[key] = model
                return model
        except Exception as exc:  # a stale or damaged cache entry is refitted, not fatal
            log.warning("%s: unreadable diagnoser cache (%s); refitting", path, exc)
    model = Diagnoser(
        false_alarm_rate=opts.false_alarm_rate,
        novelty_rate=opts.novelty_rate,
        coverage=opts.coverage,
        classifier=opts.classifier,
        exclude_faults=tuple(opts.exclude_faults),
        pair_prior=float(opts.pair_prior),
    ).fit(library.table)
    _FITTED[key] = model
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
        with tmp.open("wb") as fh:
            pickle.dump(model, fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except OSError as exc:  # a read-only home still diagnoses, only slower next time
        log.warning("cannot write the diagnoser cache %s (%s)", path, exc)
    return model


def _provenance(library: Library, pump_id: str | None) -> dict[str, Any]:
    import sklearn

    m = library.manifest
    return {
        "library": str(library.path),
        "library_hash": library_hash(library),
        "library_cases": len(library.table),
        "pump_id": pump_id or m.get("pump_id"),
        "library_params_hash": m.get("params_hash"),
        "indicators_version": m.get("indicator_definitions", {}).get("version"),
        "features": m.get("features", {}),
        "model_version": MODEL_VERSION,
        "pumpfdi_version": __version__,
        "sklearn_version": sklearn.__version__,
    }


def diagnose_row(
    model: Diagnoser,
    row: pd.Series,
    *,
    provenance: dict[str, Any] | None = None,
    notes: tuple[str, ...] = (),
    ekf: dict[str, Any] | None = None,
) -> Diagnosis:
    """Diagnose one measured row (:func:`~.features.measure` of a Run) with a fitted model.

    Parameters
    ----------
    model : Diagnoser
        Fitted to a library.
    row : pandas.Series
        Indicators and feature-block columns of one Run.
    provenance : dict or None
        Library and versions (:func:`diagnose` fills it).
    notes : tuple of str
        Warnings to carry.
    ekf : dict or None
        The EKF result to report.

    Returns
    -------
    Diagnosis
        State, candidates, explanation.
    """
    rows = pd.DataFrame([row])
    zf = model.residual_frame(rows).iloc[0]
    cond = {c: float(row.get(c, math.nan)) for c in model.conditions_}
    bad_cond = [c for c, v in cond.items() if not math.isfinite(v)]
    if bad_cond:
        raise InputError(
            f"the run gives no operating condition {', '.join(bad_cond)} (needs the channels "
            "temp_fluid_k, p_acc_pa and shaft_speed_rad_s): cannot compute residuals"
        )
    cols, skipped = model.available(row, zf)
    m = model.submodel(cols)
    z = zf[list(cols)].to_numpy(dtype=float)[None, :]
    x = np.array([[cond[c] for c in model.conditions_]])
    sc = model.scores(z, m, x)
    assert model.residuals_ is not None
    outside = [c for c, o in zip(model.conditions_, model.residuals_.outside_range(
        np.hstack([x, np.zeros((1, len(model.candidates_)))]))[0], strict=True) if o]  # fmt: skip
    all_notes = list(notes)
    if outside:
        all_notes.append(
            f"operating condition outside the library's range ({', '.join(outside)}): the "
            "healthy surrogate extrapolates"
        )
    conditions = {
        "temp_k": cond.get("temp_mean_k", float(row.get("temp_mean_k", math.nan))),
        "charge_pa": float(row.get("cond_charge_pa", math.nan)),
        "speed_rad_s": float(row.get("speed_mean_rad_s", math.nan)),
        "orifice_area_m2": float(row.get("cond_orifice_area_m2", math.nan)),
        "used": list(model.conditions_),
        "outside_library": outside,
    }
    det = {
        "statistic": float(sc["statistic"][0]),
        "threshold": float(m.detector.threshold_),
        "p_value": float(sc["p_value"][0]),
        "p_mahalanobis": float(sc["p_mahalanobis"][0]),
        "p_classifier": float(sc["p_classifier"][0]),
        "p_threshold": float(m.p_threshold),
        "p_not_healthy": float(sc["p_not_healthy"][0]),
        "glr_statistic": float(sc["glr"][0]),
        "glr_threshold": float(m.glr.threshold_) if m.glr is not None else math.nan,
        "p_glr": float(sc["p_glr"][0]),
        "false_alarm_rate": float(model.false_alarm_rate),
        "features": list(cols),
    }
    nov = {
        "ratio": float(sc["ratio"][0]),
        "threshold": float(m.novelty.threshold_) if m.novelty is not None else math.nan,
        "rate": float(model.novelty_rate),
    }
    residuals = {c: float(zf[c]) for c in model.candidates_}
    faulty = bool(sc["faulty"][0])
    novel = bool(sc["novel"][0])
    state = "healthy" if not faulty else ("unknown" if novel else "faulty")
    candidates: list[Candidate] = []
    ambiguity: list[dict[str, Any]] = []
    classes, proba = sc["classes"], sc["proba"][0]
    if state == "faulty":
        p = {c: float(v) for c, v in zip(classes, proba, strict=True) if c != HEALTHY}
        total = sum(p.values()) or 1.0
        ranked = sorted(((c, v / total) for c, v in p.items()), key=lambda cv: -cv[1])
        for c, v in ranked[:MAX_CANDIDATES]:
            if v < MIN_PROBABILITY and candidates:
                break
            s, si = model.severity_of(c, z, m)
            candidates.append(Candidate(c, v, s, si))
        ambiguity = _ambiguity(model, m, dict(ranked), cols)
    limits = {f: v for f, v in model.detection_limits(m).items() if not v < LIMIT_REPORTED}
    if state == "healthy" and limits:
        parts = []
        for f, v in sorted(limits.items(), key=lambda fv: -np.nan_to_num(fv[1], nan=9.0)):
            below = f"below severity {v:.2f}" if math.isfinite(v) else "at any severity"
            extra = f" ({SEPARATING_MEASUREMENTS[f]})" if f in SEPARATING_MEASUREMENTS else ""
            parts.append(f"{f} {below}{extra}")
        all_notes.append(
            "this check does not tell these faults from health (a noise-free run of them at "
            "that severity is detected about half the time): " + "; ".join(parts)
        )
    top = candidates[0].fault if candidates else None
    drivers = _drivers(model, zf, list(cols), top, candidates[0].severity if candidates else None)
    return Diagnosis(
        state=state,
        candidates=tuple(candidates),
        ambiguity=tuple(ambiguity),
        detection=det,
        novelty=nov,
        conditions=conditions,
        residuals=residuals,
        drivers=tuple(drivers),
        nearest=tuple(model.nearest(z, m, x)) if state != "healthy" else (),
        ekf=ekf,
        skipped=skipped,
        notes=tuple(all_notes),
        provenance=provenance or {},
        detection_limits=limits,
    )


def _ambiguity(
    model: Diagnoser, m: Any, probs: dict[str, float], cols: tuple[str, ...]
) -> list[dict[str, Any]]:
    """Groups of candidates the library confuses, with combined probability and separators."""
    if not probs:
        return []
    top, p_top = max(probs.items(), key=lambda kv: kv[1])
    group = next((g for g in m.groups if top in g), None)
    members = set(group or [top]) | {c for c, v in probs.items() if v >= 0.5 * p_top}
    if len(members) < 2 or p_top >= AMBIGUOUS_BELOW:
        return []
    members_l = sorted(members, key=lambda c: -probs.get(c, 0.0))
    combined = float(sum(probs.get(c, 0.0) for c in members_l))
    separate: list[dict[str, Any]] = []
    singles = sorted({f for c in members_l for f in faults_of(c)})
    for i, a in enumerate(singles):
        for b in singles[i + 1 :]:
            for s in model.separations_.get((a, b), [])[:1]:
                entry = dict(s)
                entry["between"] = [a, b]
                entry["available"] = s["feature"] in cols
                separate.append(entry)
    return [{"faults": members_l, "probability": combined, "separate_by": separate}]


def _drivers(
    model: Diagnoser, zf: pd.Series, cols: list[str], top: str | None, severity: Any
) -> list[dict[str, Any]]:
    vals = zf[cols].abs().sort_values(ascending=False)
    names = [str(c) for c in vals.index[:N_DRIVERS]]
    sev = float(severity) if isinstance(severity, (int, float)) else math.nan
    typical = model.typical(top, sev, names) if top else {}
    return [
        {"feature": c, "residual": float(zf[c]), "typical_for_top": typical.get(c, math.nan)}
        for c in names
    ]


def _ekf_result(run: Run, pump: Any) -> tuple[Any, dict[str, Any] | None, list[str]]:
    """The EKF health estimate of the Run, its JSON form, and notes (never raises)."""
    from pumpfdi.diagnosis.estimate import estimate_health
    from pumpfdi.errors import PumpfdiError

    try:
        est = estimate_health(run, pump)
    except PumpfdiError as exc:
        return None, None, [f"EKF not run: {exc}"]
    d = est.to_dict(trajectory=False)
    notes = []
    if est.diverged:
        notes.append(f"EKF diverged ({est.reason}): its estimates are not a diagnosis")
    return est, d, notes


def diagnose(
    run: Run,
    library: Library | str | os.PathLike[str] | None = None,
    *,
    pump: Any = None,
    options: DiagnosisOptions | None = None,
    run_ekf: bool = True,
) -> Diagnosis:
    """Diagnose a Run: healthy, faulty (which fault(s), how severe, how sure) or unknown.

    Parameters
    ----------
    run : Run
        Simulated or replayed pre-flight run (canonical channels, SI).
    library : Library, path or None
        Diagnosis library; default the shipped ``signatures/<pump>-diagnosis`` of the pump
        in the Run's metadata (``pump_id``) or of ``pump``.
    pump : ParameterSet, str or None
        The healthy pump (parameter set or id); default the Run's ``pump_id``, else the
        library's pump.
    options : DiagnosisOptions or None
        False-alarm rate, novelty rate, interval coverage, classifier.
    run_ekf : bool
        Run the EKF health estimation (reported under ``ekf``; its features enter the
        decision when the library has the ``ekf`` block). Without it the library's ``ekf``
        features are skipped.

    Returns
    -------
    Diagnosis
        Frozen result with ``to_dict()``.

    Raises
    ------
    InputError
        A library for another pump or other indicator/feature versions; a run without the
        channels that give its operating condition.
    """
    from pumpfdi.params import load_pump

    run_pump = run.meta.get("pump_id")
    if isinstance(pump, str):
        pump_set = load_pump(pump)
    elif pump is not None:
        pump_set = pump
    else:
        pump_set = None
    pump_id = pump_set.id if pump_set is not None else (str(run_pump) if run_pump else None)
    if pump_set is not None and run_pump and run_pump != pump_set.id:
        raise InputError(f"--pump {pump_set.id}: the run's metadata says pump {run_pump!r}")
    if isinstance(library, Library):
        lib = library
    elif library is not None:
        lib = open_library(library)
    else:
        if pump_id is None:
            raise InputError(
                "the run names no pump (metadata pump_id) and no library was given: pass "
                "--pump or --library"
            )
        lib = default_library(pump_id)
    notes = check_library(lib, pump_id)
    if pump_set is None:
        pump_set = load_pump(str(pump_id or lib.manifest.get("pump_id")))
    model = fitted(lib, options)
    lib_blocks = set(lib.manifest.get("features") or {})
    blocks = {n: b for n, b in feature_blocks().items() if n in lib_blocks and n != "ekf"}
    row = measure(run, pump_set, blocks)
    noisy = noisy_channels(run, lib.manifest)
    if noisy:  # the library's thresholds do not hold for these channels: diagnose without
        left = sorted({c for ch in noisy for c in indicators_of(ch)})
        row["noisy"] = ",".join(left)
        notes = notes + [
            f"{ch}: its white noise {got:.3g} is {got / ref:.1f}x the library sensor's "
            f"{ref:.3g} (SI units): {', '.join(indicators_of(ch))} left out (a library "
            "simulated with this sensor would use them)"
            for ch, (got, ref) in noisy.items()
        ]
    est, ekf, ekf_notes = _ekf_result(run, pump_set) if run_ekf else (None, None, [])
    if "ekf" in lib_blocks:
        from pumpfdi.diagnosis.estimate import health_features

        row.update(health_features(est) if est is not None else {})
    result = diagnose_row(
        model,
        pd.Series(row),
        provenance=_provenance(lib, pump_set.id),
        notes=tuple(notes + ekf_notes),
        ekf=ekf,
    )
    return replace(result, estimate=est)
