"""Run independent tasks in parallel: a local process pool or a Dask cluster, one interface.

Signature sweeps, calibration evaluations and fleet diagnosis all map one picklable function
over many inputs. :func:`run_tasks` does that and yields ``(index, result)`` pairs as tasks
complete; a task that raises, or whose worker dies, yields a :class:`TaskFailure` with a
one-line reason instead of stopping the others.

* Local pool (default, all usable cores): a :class:`concurrent.futures.ProcessPoolExecutor`.
  On Linux the pool *forks* after ``warm`` has run in the parent (e.g. loading the compiled
  simulator), so workers inherit the loaded code instead of loading it per process, where
  forking is safe (Python < 3.12, or no other thread running); otherwise ``forkserver`` with
  ``warm`` as each worker's initializer. A worker that dies (killed, out of memory) fails the
  tasks in flight and a fresh pool takes the rest.
* ``dask.distributed`` when a scheduler address or a connected ``Client`` is given: the same
  function through ``Client.submit``.

Both paths keep a bounded number of tasks in flight (a window), so neither the pool queue nor
the Dask scheduler is flooded, and memory stays bounded for long task lists.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from pumpfdi.errors import ConfigError, one_line


@dataclass(frozen=True)
class TaskFailure:
    """A task that raised (or whose worker was lost).

    Attributes
    ----------
    error : str
        ``"ExceptionType: message"`` on one line; ``"worker lost: ..."`` when the process
        running it died.
    """

    error: str


def default_workers() -> int:
    """Number of usable cores (``os.sched_getaffinity`` where available). [-]"""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _guarded(fn: Callable[[Any], Any], item: Any) -> Any:
    """Run one task in a worker; an exception becomes a TaskFailure (picklable, one line)."""
    try:
        return fn(item)
    except Exception as exc:  # a failed task is data: reported, the others go on
        return TaskFailure(one_line(exc))


def pool_context(
    warm: Callable[..., None] | None, warm_args: tuple[Any, ...] = ()
) -> tuple[Any, Callable[..., None] | None]:
    """Start method of the local pool and the worker initializer it needs.

    ``fork`` after running ``warm`` in this process where it is available and safe (Python <
    3.12, or no other thread running: 3.12 deprecates forking a multi-threaded process);
    otherwise ``forkserver`` (or the platform default) with ``warm`` as initializer.
    """
    methods = mp.get_all_start_methods()
    if "fork" in methods and (sys.version_info < (3, 12) or threading.active_count() == 1):
        if warm is not None:
            warm(*warm_args)
        return mp.get_context("fork"), None
    return mp.get_context("forkserver" if "forkserver" in methods else None), warm


def _windowed(
    submit: Callable[[int], Any],
    wait_first: Callable[[set[Any]], set[Any]],
    n_tasks: int,
    window: int,
) -> Iterator[tuple[int, Any]]:
    todo = list(range(n_tasks - 1, -1, -1))
    pending: dict[Any, int] = {}
    try:
        while todo or pending:
            while todo and len(pending) < window:
                i = todo.pop()
                pending[submit(i)] = i
            for fut in wait_first(set(pending)):
                i = pending.pop(fut)
                try:
                    yield i, fut.result()
                except Exception as exc:  # a crashed worker fails its task, not the run
                    yield i, TaskFailure(f"worker lost: {one_line(exc)}")
    finally:
        for fut in pending:
            fut.cancel()


def run_tasks(
    fn: Callable[[Any], Any],
    items: Sequence[Any],
    *,
    workers: int | None = None,
    scheduler: str | Any | None = None,
    warm: Callable[..., None] | None = None,
    warm_args: tuple[Any, ...] = (),
) -> Iterator[tuple[int, Any]]:
    """Apply ``fn`` to every item in parallel; yield ``(index, result)`` as each completes.

    Parameters
    ----------
    fn : callable
        A picklable (module-level) function of one item.
    items : sequence
        The inputs (picklable).
    workers : int or None
        Local worker processes (default: all usable cores; 1 runs in this process, in order).
        Ignored with a scheduler. [-]
    scheduler : str, distributed.Client or None
        Dask scheduler address (``tcp://host:8786``) or a connected Client; ``None`` uses the
        local pool.
    warm : callable or None
        Run before the pool starts (in the parent before forking, else in each worker), e.g.
        to load compiled code once.
    warm_args : tuple
        Arguments of ``warm``.

    Yields
    ------
    tuple of (int, object)
        The item's index and ``fn(item)``, or a :class:`TaskFailure`.

    Raises
    ------
    ConfigError
        ``workers`` < 1, or the scheduler cannot be reached.

    Examples
    --------
    >>> sorted(run_tasks(abs, [-1, 2, -3], workers=1))
    [(0, 1), (1, 2), (2, 3)]
    """
    if not items:
        return
    if scheduler is not None:
        yield from _run_dask(fn, items, scheduler)
        return
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise ConfigError(f"--workers: must be >= 1, got {n}")
    if n == 1:
        if warm is not None:
            warm(*warm_args)
        for i, item in enumerate(items):
            yield i, _guarded(fn, item)
        return
    ctx, init = pool_context(warm, warm_args)
    initargs = warm_args if init is not None else ()

    def make() -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(n, mp_context=ctx, initializer=init, initargs=initargs)

    pools = [make()]

    def submit(i: int) -> Any:
        try:
            return pools[-1].submit(_guarded, fn, items[i])
        except cf.process.BrokenProcessPool:  # a worker died (e.g. killed): a fresh pool
            pools[-1].shutdown(wait=False, cancel_futures=True)
            pools.append(make())
            return pools[-1].submit(_guarded, fn, items[i])

    def wait_first(fs: set[Any]) -> set[Any]:
        done, _ = cf.wait(fs, return_when=cf.FIRST_COMPLETED)
        return set(done)

    try:
        yield from _windowed(submit, wait_first, len(items), 2 * n)
    finally:
        for pool in pools:
            pool.shutdown(wait=True, cancel_futures=True)


def _run_dask(
    fn: Callable[[Any], Any], items: Sequence[Any], scheduler: str | Any
) -> Iterator[tuple[int, Any]]:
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

        def submit(i: int) -> Any:
            fut = client.submit(_guarded, fn, items[i], pure=False)
            done_iter.add(fut)
            return fut

        def wait_first(fs: set[Any]) -> set[Any]:
            return {next(done_iter)}

        yield from _windowed(submit, wait_first, len(items), 2 * threads)
    finally:
        if own:
            client.close()
