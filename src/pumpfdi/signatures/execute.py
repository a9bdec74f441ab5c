"""Running sweep cases: one case function, a local process pool or a Dask cluster.

:func:`run_batch` simulates a list of cases (pump faults drift the ParameterSet through
:func:`pumpfdi.faults.apply_faults`, sensor faults alter the Run through
:func:`pumpfdi.faults.apply_sensor_faults`) and reduces each Run with
:func:`pumpfdi.signatures.indicators`. A case that raises is returned as a failure with its
error on one line; the batch goes on.

:func:`execute` runs batches in parallel and yields their results as they complete:

* a local :class:`concurrent.futures.ProcessPoolExecutor` (default, all cores). On Linux the
  pool *forks* after the parent has loaded the compiled simulator (:func:`warm`), so workers
  inherit the numba code instead of loading or compiling it per process or per case. A worker
  that dies (killed, out of memory) fails the cases in flight, which are recorded, and a fresh
  pool takes the rest;
* a ``dask.distributed`` cluster when a scheduler address (or a Client) is given: the same
  :func:`run_batch` through ``Client.submit``. Both paths keep at most a bounded number of
  batches in flight (a window), so neither the pool queue nor the Dask scheduler is flooded.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from pumpfdi.errors import ConfigError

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
    """

    design: dict[str, Any]
    cases: list[dict[str, Any]]
    keep_runs: bool = False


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


def one_line(exc: BaseException) -> str:
    """``"Type: first line of the message"``, at most 300 characters.

    Examples
    --------
    >>> one_line(ValueError("bad\\nvalue"))
    'ValueError: bad'
    """
    text = str(exc).strip().splitlines()
    line = f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")
    return line[:300]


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
    faults = [FaultInstance(specs[fid], float(sev)) for fid, sev in case["faults"]]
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
        solver=SolverSettings(rtol=float(design["rtol"])),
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


def pool_context(design: dict[str, Any]) -> tuple[Any, Callable[..., None] | None]:
    """Start method of the local pool, and the worker initializer it needs.

    ``fork`` after :func:`warm` in this process (workers inherit the loaded compiled code)
    where it is available and safe: Python < 3.12, or no other thread running (3.12 deprecates
    forking a multi-threaded process). Otherwise ``forkserver`` (or the platform default) with
    :func:`warm` as initializer: each worker loads the numba cache once, not per case.
    """
    import sys
    import threading

    methods = mp.get_all_start_methods()
    if "fork" in methods and (sys.version_info < (3, 12) or threading.active_count() == 1):
        warm(design)
        return mp.get_context("fork"), None
    return mp.get_context("forkserver" if "forkserver" in methods else None), warm


def default_workers() -> int:
    """Number of usable cores (``os.sched_getaffinity`` where available). [-]"""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _failed(batch: Batch, exc: BaseException) -> list[CaseResult]:
    msg = one_line(exc)
    return [CaseResult(c["key"], error=f"worker lost: {msg}", case=c) for c in batch.cases]


def _windowed(
    submit: Callable[[Batch], Any],
    wait_first: Callable[[set[Any]], tuple[set[Any], set[Any]]],
    batches: Sequence[Batch],
    window: int,
) -> Iterator[list[CaseResult]]:
    todo = list(reversed(batches))
    pending: dict[Any, Batch] = {}
    try:
        while todo or pending:
            while todo and len(pending) < window:
                b = todo.pop()
                pending[submit(b)] = b
            done, _ = wait_first(set(pending))
            for fut in done:
                b = pending.pop(fut)
                try:
                    yield list(fut.result())
                except Exception as exc:  # a crashed worker fails its batch, not the sweep
                    yield _failed(b, exc)
    finally:
        for fut in pending:
            fut.cancel()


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
    if not batches:
        return
    if scheduler is not None:
        yield from _execute_dask(batches, scheduler)
        return
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise ConfigError(f"--workers: must be >= 1, got {n}")
    if n == 1:
        for b in batches:
            yield run_batch(b)
        return
    ctx, init = pool_context(batches[0].design)
    initargs: tuple[Any, ...] = (batches[0].design,) if init is not None else ()

    def make() -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(n, mp_context=ctx, initializer=init, initargs=initargs)

    pools = [make()]

    def submit(b: Batch) -> Any:
        try:
            return pools[-1].submit(run_batch, b)
        except cf.process.BrokenProcessPool:  # a worker died (e.g. killed): a fresh pool
            pools[-1].shutdown(wait=False, cancel_futures=True)
            pools.append(make())
            return pools[-1].submit(run_batch, b)

    def wait_first(fs: set[Any]) -> tuple[set[Any], set[Any]]:
        done, rest = cf.wait(fs, return_when=cf.FIRST_COMPLETED)
        return set(done), set(rest)

    try:
        yield from _windowed(submit, wait_first, batches, 2 * n)
    finally:
        for pool in pools:
            pool.shutdown(wait=True, cancel_futures=True)


def _execute_dask(batches: Sequence[Batch], scheduler: str | Any) -> Iterator[list[CaseResult]]:
    import distributed

    own = isinstance(scheduler, str)
    client: Any = scheduler
    if own:
        try:
            client = distributed.Client(  # type: ignore[no-untyped-call]
                scheduler, timeout="10s", set_as_default=False
            )
        except (OSError, TimeoutError) as exc:
            raise ConfigError(f"--scheduler {scheduler}: cannot connect ({one_line(exc)})") from exc
    try:
        threads = max(1, sum(client.nthreads().values()))

        # distributed.as_completed hands back each future as it finishes (distributed.wait
        # with FIRST_COMPLETED polls, measured ~9 s per call on a LocalCluster)
        completed: Any = distributed.as_completed  # untyped in distributed
        done_iter: Any = completed(loop=client.loop)

        def submit(b: Batch) -> Any:
            fut = client.submit(run_batch, b, pure=False)
            done_iter.add(fut)
            return fut

        def wait_first(fs: set[Any]) -> tuple[set[Any], set[Any]]:
            fut = next(done_iter)
            return {fut}, fs - {fut}

        yield from _windowed(submit, wait_first, batches, 2 * threads)
    finally:
        if own:
            client.close()
