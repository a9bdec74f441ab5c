"""Build (or resume) a signature library from a sweep design.

:func:`build_library` enumerates the design's cases (:func:`.sweep.cases`), gives each its
content address (:func:`.sweep.case_key`), skips the keys already in the library, runs the rest
through :func:`.execute.execute` (local pool or Dask) with a tqdm progress bar and ETA, writes
every finished batch at once (so an interrupted build resumes where it stopped), records failed
cases with their error line, and when nothing is left to run compacts the dataset and writes
the manifest (``003_d91e7a90c08e2f43.txt`` 1.2: the offline library of fault signatures).

For unattended use (docs/reliability.md): one build at a time holds a folder
(:func:`.library.build_lock`; a second one stops at once naming the holder); however a build
ends its manifest says so - "complete", "complete with failures", "incomplete" (``max_cases``),
"interrupted" (Ctrl-C, ``SIGTERM``) or "failed" (with the error line) - and only a build
killed outright (``kill -9``) leaves "running", which ``signatures show`` reports as
interrupted because no build holds the lock. A Dask scheduler is used only when one is named
(``scheduler=``, ``--scheduler``): ``$DASK_SCHEDULER_ADDRESS`` alone is not a request to send
work to, and unpickle results from, whatever it points at.
"""

from __future__ import annotations

import json
import logging
import math
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Final

from tqdm import tqdm

from pumpfdi._version import __version__
from pumpfdi.atomic import output_error
from pumpfdi.errors import ConfigError, InputError, one_line
from pumpfdi.signatures import library as lib_io
from pumpfdi.signatures.execute import Batch, CaseResult, execute, load_inputs
from pumpfdi.signatures.sweep import (
    CONDITION_KEYS,
    Case,
    SweepDesign,
    case_key,
    cases,
    code_version,
    sources_digest,
)

log = logging.getLogger(__name__)
#: Fault-spec fields that change results (text fields such as the description do not).
_DEFINITION_FIELDS: Final = ("id", "kind", "scope", "drifts")
#: A per-case feature hook: ``hook(run, pump) -> {column: value}`` (module-level, picklable).
FeatureHook = Callable[[Any, Any], Mapping[str, float]]


def hook_version(hook: FeatureHook) -> str:
    """The version of a feature hook that enters case keys: its ``version`` attribute (or
    ``module:qualname`` when it has none)."""
    name = f"{getattr(hook, '__module__', '?')}:{getattr(hook, '__qualname__', repr(hook))}"
    return str(getattr(hook, "version", name))


def _hooks(
    design: SweepDesign, feature_hooks: Mapping[str, FeatureHook] | None
) -> tuple[tuple[str, FeatureHook], ...]:
    hooks = dict(feature_hooks or {})
    for name in design.features:
        if name not in hooks:
            raise ConfigError(
                f"sweep.features: block {name!r} needs its feature hook (given: "
                f"{', '.join(hooks) or 'none'}); build this design with `pumpfdi signatures "
                "build`, which supplies the diagnosis layer's hooks"
            )
    return tuple((name, hooks[name]) for name in design.features)


@dataclass(frozen=True)
class BuildReport:
    """What one call of :func:`build_library` did.

    Attributes
    ----------
    path : Path
        Library folder.
    n_cases : int
        Cases in the design. [-]
    skipped : int
        Cases already in the library. [-]
    ran : int
        Cases run now (successful or failed). [-]
    failed : int
        Cases of this call that failed. [-]
    complete : bool
        Every case of the design is in the library.
    wall_s : float
        Wall time of the call. [s]
    """

    path: Path
    n_cases: int
    skipped: int
    ran: int
    failed: int
    complete: bool
    wall_s: float


def _without_none(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _without_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, (list, tuple)):
        return [_without_none(v) for v in value]
    return value


def fault_definition(spec: Any) -> dict[str, Any]:
    """The result-relevant content of a FaultSpec (drift laws, scope, kind).

    Fields that are ``None`` are left out, so adding an optional drift field (default
    ``None``) to the fault schema does not change every case key.
    """
    full = asdict(spec)
    out: dict[str, Any] = _without_none({k: full[k] for k in _DEFINITION_FIELDS})
    return out


def keyed_cases(
    design: SweepDesign, feature_hooks: Mapping[str, FeatureHook] | None = None
) -> list[tuple[str, Case, str]]:
    """Every case of a design with its key and its drifted parameter-set hash.

    Parameters
    ----------
    design : SweepDesign
        The sweep.
    feature_hooks : mapping or None
        Hooks of the design's feature blocks (their versions enter the keys).

    Returns
    -------
    list of (str, Case, str)
        ``(case key, case, faulted params hash)`` in design order.
    """
    from pumpfdi.faults import FaultInstance, apply_faults

    pump, profile, specs = load_inputs(design.to_dict())
    prof = profile.describe()
    versions = {name: hook_version(h) for name, h in _hooks(design, feature_hooks)}
    hashes: dict[Any, str] = {}
    out = []
    for case in cases(design, list(specs)):
        hk = (case.faults, case.scopes)
        scoped = {f: scoped_spec(specs[f], case.scope_of(f)) for f, _ in case.faults}
        if hk not in hashes:
            try:
                faulted = apply_faults(pump, [FaultInstance(scoped[f], s) for f, s in case.faults])
                hashes[hk] = faulted.params_hash
            except Exception as exc:  # the case will fail in its worker and be recorded
                hashes[hk] = f"error: {type(exc).__name__}"
        defs = [fault_definition(scoped[f]) for f, _ in case.faults]
        key = case_key(
            case,
            params_hash=pump.params_hash,
            faulted_params_hash=hashes[hk],
            fault_definitions=defs,
            profile=prof,
            design=design,
            features=versions,
        )
        out.append((key, case, hashes[hk]))
    return out


def scoped_spec(spec: Any, scope: Mapping[str, int | str]) -> Any:
    """``spec`` with a case's scope applied (unchanged when the case sets none)."""
    return spec.with_scope(**scope) if scope else spec


def _case_payload(key: str, case: Case) -> dict[str, Any]:
    return {
        "key": key,
        "faults": [list(f) for f in case.faults],
        "condition": dict(case.condition),
        "condition_id": case.condition_id,
        "seed": case.seed,
        "scopes": {f: dict(v) for f, v in case.scopes},
    }


def _scope_text(case: Mapping[str, Any], fault: str) -> str:
    scope = case.get("scopes", {}).get(fault)
    return json.dumps(scope, sort_keys=True) if scope else ""


def _row(res: CaseResult) -> dict[str, Any]:
    case = res.case
    faults = case["faults"]
    row: dict[str, Any] = {
        "case_key": res.key,
        "fault_mode": "__".join(f for f, _ in faults) if faults else "nominal",
        "fault_1": faults[0][0] if faults else "",
        "severity_1": float(faults[0][1]) if faults else 0.0,
        "fault_2": faults[1][0] if len(faults) > 1 else "",
        "severity_2": float(faults[1][1]) if len(faults) > 1 else math.nan,
        "scope_1": _scope_text(case, faults[0][0]) if faults else "",
        "scope_2": _scope_text(case, faults[1][0]) if len(faults) > 1 else "",
        "source": "simulated",
        "condition_id": case["condition_id"],
        "seed": int(case["seed"]),
    }
    for k in CONDITION_KEYS:
        row[k] = float(case["condition"].get(k, math.nan))
    row.update(res.row or {})
    row["wall_s"] = res.wall_s
    return row


def _failure(res: CaseResult) -> dict[str, Any]:
    faults = res.case.get("faults", [])
    return {
        "case_key": res.key,
        "fault_mode": "__".join(f for f, _ in faults) if faults else "nominal",
        "faults": faults,
        "condition_id": res.case.get("condition_id"),
        "seed": res.case.get("seed"),
        "error": res.error,
    }


def _batches(
    pending: list[tuple[str, Case, str]],
    design: SweepDesign,
    size: int,
    keep_runs: bool,
    hooks: tuple[tuple[str, FeatureHook], ...] = (),
) -> list[Batch]:
    by_mode: dict[str, list[dict[str, Any]]] = {}
    for key, case, _ in pending:
        by_mode.setdefault(case.fault_mode, []).append(_case_payload(key, case))
    d = design.to_dict()
    out: list[Batch] = []
    for items in by_mode.values():
        out.extend(
            Batch(d, items[i : i + size], keep_runs, hooks) for i in range(0, len(items), size)
        )
    return out


class _Bar(tqdm):  # type: ignore[type-arg]  # tqdm is generic in its stubs
    """tqdm without its monitor thread, so the local pool may still fork (execute.py)."""

    monitor_interval = 0


def _now() -> str:
    return datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def build_library(
    design: SweepDesign,
    out: str | os.PathLike[str],
    *,
    workers: int | None = None,
    scheduler: str | Any | None = None,
    batch_size: int | None = None,
    keep_runs: bool = False,
    max_cases: int | None = None,
    progress: bool = True,
    on_start: Callable[[str], None] | None = None,
    feature_hooks: Mapping[str, FeatureHook] | None = None,
) -> BuildReport:
    """Run a sweep into a library folder, skipping cases already there.

    Parameters
    ----------
    design : SweepDesign
        What to simulate.
    out : path
        Library folder (created; an existing library is resumed/extended).
    workers : int or None
        Local worker processes (default all cores). [-]
    scheduler : str, distributed.Client or None
        Dask scheduler address or Client; ``None`` runs the local pool (also when
        ``$DASK_SCHEDULER_ADDRESS`` is set: a warning says it is not used).
    batch_size : int or None
        Cases per task (default 1 locally, 4 on Dask). [-]
    keep_runs : bool
        Also store each Run's time series under ``runs/``.
    max_cases : int or None
        Run at most this many of the pending cases (then stop, resumable). [-]
    progress : bool
        Show a tqdm progress bar with ETA when stderr is a terminal (not into log files).
    on_start : callable or None
        Called once the inputs are valid and the folder is locked, with one line saying what
        runs where (cases to run, the local pool or the Dask scheduler).
    feature_hooks : mapping or None
        Name -> ``hook(run, pump) -> {column: value}`` for the design's ``features`` blocks
        (module-level functions, so they pickle to the workers); their columns join each row.

    Returns
    -------
    BuildReport
        Counts and status.

    Raises
    ------
    ConfigError
        Bad design, unknown fault, bad option, or another build is running into ``out``.
    OutputError
        The folder or a file in it cannot be written (the manifest says "failed" if it can
        still be written).
    """
    t0 = time.perf_counter()
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise ConfigError(f"--out {path}: exists and is not a folder")
    if scheduler is None and os.environ.get("DASK_SCHEDULER_ADDRESS"):
        log.warning(
            "$DASK_SCHEDULER_ADDRESS is set (%s) but not used: this build runs on the local "
            "pool; name the scheduler (--scheduler ADDRESS) to run on it",
            os.environ["DASK_SCHEDULER_ADDRESS"],
        )
    size = batch_size if batch_size is not None else (1 if scheduler is None else 4)
    if size < 1:
        raise ConfigError(f"--batch-size: must be >= 1, got {size}")
    if workers is not None and workers < 1:
        raise ConfigError(f"--workers: must be >= 1, got {workers}")
    if max_cases is not None and max_cases < 0:
        raise ConfigError(f"--max-cases: must be >= 0, got {max_cases}")
    if isinstance(scheduler, str):  # a typo fails now, not after enumerating the cases
        from pumpfdi.parallel import check_scheduler

        check_scheduler(scheduler)
    _check_size(design)
    hooks = _hooks(design, feature_hooks)
    keyed = keyed_cases(design, feature_hooks)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise output_error(path, exc) from exc
    with lib_io.build_lock(path):
        return _build_locked(
            design, path, keyed, t0, workers, scheduler, size, keep_runs, max_cases, progress,
            on_start, hooks,
        )  # fmt: skip


def _build_locked(
    design: SweepDesign,
    path: Path,
    keyed: list[tuple[str, Case, str]],
    t0: float,
    workers: int | None,
    scheduler: str | Any | None,
    size: int,
    keep_runs: bool,
    max_cases: int | None,
    progress: bool,
    on_start: Callable[[str], None] | None,
    hooks: tuple[tuple[str, FeatureHook], ...],
) -> BuildReport:
    """The build proper, with the folder's lock held."""
    stale = lib_io.remove_stale_temporaries(path)
    if stale:
        log.warning("%s: removed %d temporary file(s) of a build that was killed", path, stale)
    lib_io.set_aside_damaged(path)
    done = lib_io.done_keys(path)
    pending = [kc for kc in keyed if kc[0] not in done]
    skipped = len(keyed) - len(pending)
    if max_cases is not None:
        pending = pending[:max_cases]
    old = _old_manifest(path)
    manifest = _manifest(design, len(keyed), str(old.get("created_utc", _now())), hooks)
    if done and old.get("sources_sha256") not in (None, manifest["sources_sha256"]):
        log.warning(
            "%s: made by other model/indicator sources (%s, now %s) under the same version "
            "numbers; the resumed rows may differ from a fresh build",
            path,
            old.get("sources_sha256"),
            manifest["sources_sha256"],
        )
    lib_io.write_json(path / lib_io.MANIFEST, {**manifest, "status": "running"})
    if on_start is not None:
        on_start(
            f"{path}: {len(keyed)} cases, {skipped} already done, {len(pending)} to run on "
            f"{_where(scheduler, workers)}"
        )
    ran = failed = 0
    status, error = "interrupted", None
    # progress: a bar on a terminal only (a log file gets the start and summary lines instead)
    bar = _Bar(
        total=len(pending), desc="signatures", unit="case", disable=None if progress else True
    )
    try:
        for results in execute(
            _batches(pending, design, size, keep_runs, hooks), workers=workers, scheduler=scheduler
        ):
            ok = [r for r in results if r.error is None]
            bad = [r for r in results if r.error is not None]
            if ok:
                lib_io.write_part(path, [_row(r) for r in ok])
            if bad:
                lib_io.append_failures(path, [_failure(r) for r in bad])
            for r in ok:
                if r.run is not None:
                    mode = _row(r)["fault_mode"]
                    target = path / lib_io.RUNS / f"fault_mode={mode}" / f"{r.key}.parquet"
                    target.parent.mkdir(parents=True, exist_ok=True)
                    r.run.save(target)
            ran += len(results)
            failed += len(bad)
            bar.update(len(results))
        status = "done"
    except KeyboardInterrupt:  # Ctrl-C, or SIGTERM/SIGHUP through interrupt_on_signals
        raise
    except BaseException as exc:
        status, error = "failed", one_line(exc)
        raise
    finally:
        bar.close()
        wall = time.perf_counter() - t0
        stats = {
            "wall_s": wall,
            "cases_run": ran,
            "cases_per_min": 60.0 * ran / wall if wall > 0 else math.nan,
            "workers": workers,
            "scheduler": None if scheduler is None else str(scheduler),
            "batch_size": size,
        }
        missing = _close(path, keyed, manifest, status, error, stats)
    return BuildReport(path, len(keyed), skipped, ran, failed, not missing, wall)


#: Most cases one build may hold (keying alone takes ~1 ms per case; split larger sweeps). [-]
MAX_CASES: Final = 200_000


def _check_size(design: SweepDesign) -> None:
    """Refuse a design too large to enumerate before any case runs (a typo in a count)."""
    _, _, specs = load_inputs(design.to_dict())
    n_faults = len(design.faults or specs)
    n_sev = len({float(s) for s in design.severities if s > 0.0})
    n_pair = len({float(s) for s in design.pair_severities if s > 0.0})
    modes = 1 + n_faults * n_sev + (n_faults * (n_faults - 1) // 2 * n_pair if design.pairs else 0)
    n = len(design.conditions) * len(design.seeds) * modes
    if n > MAX_CASES:
        raise ConfigError(
            f"the design has {n} cases ({len(design.conditions)} conditions x "
            f"{len(design.seeds)} seeds x {modes} fault cases), more than {MAX_CASES} per "
            "build; split it into several libraries"
        )


def _where(scheduler: str | Any | None, workers: int | None) -> str:
    """Where the cases run, for the operator (the scheduler is named by the caller)."""
    if scheduler is not None:
        return f"the Dask scheduler {scheduler}"
    from pumpfdi.parallel import default_workers

    n = default_workers() if workers is None else workers
    return f"a local pool of {n} worker process{'es' if n > 1 else ''}"


def _old_manifest(path: Path) -> dict[str, Any]:
    """The previous manifest of a folder, or ``{}`` (absent, or unreadable: rewritten)."""
    if not (path / lib_io.MANIFEST).is_file():
        return {}
    try:
        return lib_io.read_manifest(path)
    except InputError as exc:
        log.warning("%s; it is rewritten", exc)
        return {}


def _close(
    path: Path,
    keyed: list[tuple[str, Case, str]],
    manifest: dict[str, Any],
    status: str,
    error: str | None,
    stats: dict[str, Any],
) -> list[str]:
    """Account for every case, compact a finished library and write the final manifest.

    Returns the keys of the design with no row. If the accounting itself fails (e.g. a
    damaged part file), the manifest is still written with the status and the error, and the
    accounting error is raised unless another error is already on its way.
    """
    try:
        done = lib_io.done_keys(path)
        failures = lib_io.read_failures(path)
        missing = [k for k, _, _ in keyed if k not in done]
        open_failures = [failures[k] for k in missing if k in failures]
        stale = 0
        if status == "done" and len(missing) == len(open_failures):
            stale = lib_io.compact(path, [k for k, _, _ in keyed], keep_measured=True)
            status = "complete" if not missing else "complete with failures"
        elif status == "done":
            status = "incomplete"
        manifest.update(
            status=status,
            n_done=len(keyed) - len(missing),
            failures=open_failures,
            stale_rows_dropped=stale,
        )
    except Exception as exc:
        final = status if status in ("interrupted", "failed") else "failed"
        manifest.update(status=final, error=error or one_line(exc), updated_utc=_now(), stats=stats)
        lib_io.write_json(path / lib_io.MANIFEST, manifest)
        if status == "done":  # no other error on its way: this one is the build's
            raise
        return [k for k, _, _ in keyed]
    if error is not None:
        manifest["error"] = error
    manifest.update(updated_utc=_now(), stats=stats)
    lib_io.write_json(path / lib_io.MANIFEST, manifest)
    return missing


def _manifest(
    design: SweepDesign,
    n_cases: int,
    created: str,
    hooks: tuple[tuple[str, FeatureHook], ...] = (),
) -> dict[str, Any]:
    from pumpfdi.signatures.registry import indicator_definitions

    pump, profile, specs = load_inputs(design.to_dict())
    used = sorted({f for f in design.faults} or set(specs))
    prof: Mapping[str, Any] = profile.describe()
    return {
        "format": "pumpfdi-signature-library/1",
        "pumpfdi_version": __version__,
        "code_version": code_version(),
        "sources_sha256": sources_digest(),
        "pump_id": pump.id,
        "params_hash": pump.params_hash,
        "n_pistons": pump.geometry.n_pistons,
        "displacement_m3_rad": pump.geometry.displacement_m3_rad,
        "profile": dict(prof),
        "design": design.to_dict(),
        "n_cases": n_cases,
        "fault_definitions": {f: specs[f].definition() for f in used},
        "indicator_definitions": indicator_definitions(),
        "features": {name: hook_version(h) for name, h in hooks},
        "created_utc": created,
    }
