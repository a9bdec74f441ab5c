"""Running sweep cases: one case function, a local process pool or a Dask cluster.

:func:`run_batch` simulates a list of cases (pump faults drift the ParameterSet through
:func:`pumpfdi.faults.apply_faults`, sensor faults alter the Run through
:func:`pumpfdi.faults.apply_sensor_faults`) and reduces each Run with
:func:`pumpfdi.signatures.indicators`. A case that raises is returned as a failure with its
error on one line; the batch goes on.

:func:`execute` runs batches in parallel and yields their results as they complete:

through :func:`pumpfdi.parallel.run_tasks`: a local process pool (forked after
:func:`warm` has loaded the compiled simulator, so workers inherit the numba code) or a
``dask.distributed`` cluster. A worker that dies fails the cases of its batch, which are
recorded, and the rest go on.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from pumpfdi.errors import one_line

#: Per-process cache of loaded inputs: (pump, profile, faults folder) -> (pump, profile, faults).
_INPUTS: dict[tuple[str, str, str | None], tuple[Any, Any, dict[str, Any]]] = {}


@dataclass(frozen=True)
class Batch:
    """Cases sent to one worker call (picklable, small).

    Attributes
    ----------
    design : dict
        ``SweepDesign.to_dict()``.
    cases : list of dict
        ``{"key", "faults", "condition", "condition_id", "seed"}`` per case.
    keep_runs : bool
        Return each Run's time series too.
    features : tuple of (str, callable)
        Feature hooks ``hook(run, pump) -> {column: value}`` whose columns join each row.
    """

    design: dict[str, Any]
    cases: list[dict[str, Any]]
    keep_runs: bool = False
    features: tuple[tuple[str, Any], ...] = ()


@dataclass
class CaseResult:
    """Outcome of one case: an indicator row, or an error line.

    Attributes
    ----------
    key : str
        Case key.
    row : dict or None
        Library row (case columns + indicators) on success.
    error : str or None
        ``"ExceptionType: message"`` (one line) on failure.
    run : Run or None
        The simulated Run when ``keep_runs``.
    wall_s : float
        Wall time of the case in its worker. [s]
    """

    key: str
    row: dict[str, Any] | None = None
    error: str | None = None
    run: Any = None
    wall_s: float = 0.0
    case: dict[str, Any] = field(default_factory=dict)


def load_inputs(design: dict[str, Any]) -> tuple[Any, Any, dict[str, Any]]:
    """The design's ParameterSet, Profile and fault specs (cached per process)."""
    key = (str(design["pump"]), str(design["profile"]), design.get("faults_dir"))
    if key not in _INPUTS:
        from pumpfdi.faults import load_faults
        from pumpfdi.params import load_file, load_pump
        from pumpfdi.prototype.profiles import load_profile

        pump_arg = key[0]
        pump = load_file(pump_arg) if pump_arg.endswith(".toml") else load_pump(pump_arg)
        _INPUTS[key] = (pump, load_profile(key[1]), load_faults(key[2]))
    return _INPUTS[key]


def simulate_case(design: dict[str, Any], case: dict[str, Any]) -> tuple[dict[str, Any], Any]:
    """Simulate one case and reduce it to its indicator values.

    Parameters
    ----------
    design : dict
        ``SweepDesign.to_dict()``.
    case : dict
        ``{"key", "faults": [[id, severity], ...], "condition", "condition_id", "seed"}``.

    Returns
    -------
    tuple of (dict, Run)
        Indicator name -> value (plus ``unavailable``), and the Run.
    """
    from pumpfdi.faults import FaultInstance, simulate_faulted
    from pumpfdi.prototype import SolverSettings
    from pumpfdi.signatures.indicators import indicators
    from pumpfdi.signatures.sweep import CONDITION_KEYS, scaled_profile

    pump, profile, specs = load_inputs(design)
    scopes = case.get("scopes") or {}
    faults = [
        FaultInstance(
            specs[fid].with_scope(**scopes[fid]) if fid in scopes else specs[fid], float(sev)
        )
        for fid, sev in case["faults"]
    ]
    cond = dict(case["condition"])
    prof = scaled_profile(profile, float(cond.pop("speed_scale", 1.0)))
    kwargs: dict[str, Any] = {str(CONDITION_KEYS[k]): float(v) for k, v in cond.items()}
    run = simulate_faulted(
        pump,
        prof,
        faults,
        sample_rate_hz=float(design["sample_rate_hz"]),
        seed=int(case["seed"]),
        sensors=str(design["sensors"]),
        sensor_overrides=design.get("sensor_overrides") or None,
        solver=SolverSettings(rtol=float(design["rtol"])),
        after_simulate=_vibration(int(case["seed"])) if design.get("vibration") else None,
        **kwargs,
    )
    table = indicators(
        run,
        n_pistons=pump.geometry.n_pistons,
        displacement_m3_rad=pump.geometry.displacement_m3_rad,
    )
    row = {str(k): v for k, v in table.iloc[0].to_dict().items()}
    values = {k: v for k, v in row.items() if k not in ("segment", "t0_s", "t1_s")}
    values["faulted_params_hash"] = run.meta["faulted_params_hash"]
    return values, run


def _vibration(seed: int) -> Callable[[Any, Any], Any]:
    """The vibration model applied to a faulted run (before its sensor faults)."""

    def add(run: Any, pset: Any) -> Any:
        from pumpfdi.vibro import add_vibration

        return add_vibration(run, pset, seed=seed + 1)

    return add


def run_batch(batch: Batch) -> list[CaseResult]:
    """Run every case of a batch; a failing case is returned with its error, not raised.

    Parameters
    ----------
    batch : Batch
        Design, cases and whether to keep the Runs.

    Returns
    -------
    list of CaseResult
        One per case, in batch order.
    """
    out = []
    for case in batch.cases:
        t0 = time.perf_counter()
        try:
            values, run = simulate_case(batch.design, case)
            for _, hook in batch.features:  # extra per-case features (e.g. the diagnosis layer's)
                values.update(hook(run, load_inputs(batch.design)[0]))
        except Exception as exc:  # a failed case is data: recorded, the sweep goes on
            res = CaseResult(case["key"], error=one_line(exc), case=case)
        else:
            res = CaseResult(
                case["key"], row=values, run=run if batch.keep_runs else None, case=case
            )
        res.wall_s = time.perf_counter() - t0
        out.append(res)
    return out


def warm(design: dict[str, Any]) -> None:
    """Load the inputs and the compiled simulator in this process (before forking a pool)."""
    from pumpfdi.prototype import simulate

    pump, _, _ = load_inputs(design)
    simulate(pump, "constant", duration_s=0.001, sample_rate_hz=5000.0, sensors="ideal")


def _failed(batch: Batch, error: str) -> list[CaseResult]:
    return [CaseResult(c["key"], error=error, case=c) for c in batch.cases]


def execute(
    batches: Sequence[Batch],
    *,
    workers: int | None = None,
    scheduler: str | Any | None = None,
) -> Iterator[list[CaseResult]]:
    """Run batches in parallel and yield each batch's results as it completes.

    Parameters
    ----------
    batches : sequence of Batch
        The work.
    workers : int or None
        Local worker processes (default: all cores; 1 runs in this process). Ignored with a
        scheduler. [-]
    scheduler : str, distributed.Client or None
        Dask scheduler address (``tcp://host:8786``) or a connected Client; ``None`` uses the
        local pool.

    Yields
    ------
    list of CaseResult
        The results of one batch.

    Raises
    ------
    ConfigError
        ``workers`` < 1, or the scheduler cannot be reached.
    """
    from pumpfdi.parallel import TaskFailure, run_tasks

    if not batches:
        return
    results = run_tasks(
        run_batch,
        batches,
        workers=workers,
        scheduler=scheduler,
        warm=warm,
        warm_args=(batches[0].design,),
    )
    for i, res in results:
        yield _failed(batches[i], res.error) if isinstance(res, TaskFailure) else list(res)
