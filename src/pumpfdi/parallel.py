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

Local workers never outlive the process that started them, however it ends:

* each worker asks the kernel for ``SIGKILL`` when its parent dies (Linux
  ``prctl(PR_SET_PDEATHSIG)``; the parent is the thread that iterates :func:`run_tasks`), and
  a watchdog thread in each worker exits when the worker is re-parented (other POSIX systems,
  or a parent that died before the worker armed its signal);
* when the iteration stops early - an exception, Ctrl-C, ``SIGTERM`` turned into
  :class:`Terminated` by :func:`interrupt_on_signals`, or a consumer that stops iterating - the
  workers are killed at once instead of finishing their tasks;
* workers ignore ``SIGINT`` (Ctrl-C reaches the whole process group: the parent handles it) and
  have stdin and stdout on ``/dev/null``, so a program reading the caller's stdout sees its end
  when the caller ends (stderr is kept for warnings).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import ctypes
import logging
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from pumpfdi.errors import ConfigError, one_line

log = logging.getLogger(__name__)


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


class Terminated(KeyboardInterrupt):
    """``SIGTERM`` or ``SIGHUP`` received: stop like Ctrl-C (see :func:`interrupt_on_signals`).

    Attributes
    ----------
    signum : int
        The signal number (``128 + signum`` is the conventional exit status). [-]
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


#: Signals that stop a command the way Ctrl-C does (a service manager's stop, a closed terminal).
STOP_SIGNALS: tuple[signal.Signals, ...] = (signal.SIGTERM, signal.SIGHUP)


@contextlib.contextmanager
def interrupt_on_signals(signals: Sequence[signal.Signals] = STOP_SIGNALS) -> Iterator[None]:
    """Raise :class:`Terminated` in the main thread on ``SIGTERM``/``SIGHUP`` inside the block.

    Code that already cleans up on Ctrl-C (``finally`` blocks, :func:`run_tasks` killing its
    workers, a build writing its manifest as "interrupted") then does the same when a service
    manager or ``kill`` stops the process. A signal that is ignored on entry (``nohup`` ignores
    ``SIGHUP``) stays ignored; outside the main thread this does nothing. The previous handlers
    are restored on exit.

    Examples
    --------
    >>> import os, signal
    >>> try:
    ...     with interrupt_on_signals():
    ...         os.kill(os.getpid(), signal.SIGTERM)
    ...         time.sleep(5)
    ... except Terminated as stop:
    ...     print(stop.signum == signal.SIGTERM)
    True
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, frame: Any) -> None:
        raise Terminated(signum)

    previous: dict[signal.Signals, Any] = {}
    try:
        for sig in signals:
            if signal.getsignal(sig) is not signal.SIG_IGN:
                previous[sig] = signal.signal(sig, handler)
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def _parent_death_signal(sig: int) -> bool:
    """Ask the kernel to send ``sig`` to this process when its parent dies (Linux only)."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return int(libc.prctl(1, sig, 0, 0, 0)) == 0  # 1 = PR_SET_PDEATHSIG (linux/prctl.h)
    except (OSError, AttributeError):  # pragma: no cover - no prctl in this libc
        return False


def _watch_parent(ppid: int, period_s: float) -> None:
    """Exit this worker as soon as it is re-parented (its parent died)."""
    while True:
        time.sleep(period_s)
        if os.getppid() != ppid:
            os._exit(1)


def _worker_init(
    owner: int, forked: bool, warm: Callable[..., None] | None, warm_args: tuple[Any, ...]
) -> None:
    """Initializer of every local worker: die with the parent, quiet stdio, then ``warm``.

    ``owner`` is the pid of the process that runs :func:`run_tasks`; a forked worker's parent
    is that process, a forkserver worker's parent is the fork server (which exits when the owner
    does).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    for sig in STOP_SIGNALS:
        signal.signal(sig, signal.SIG_DFL)  # not the parent's Terminated handler
    _parent_death_signal(signal.SIGKILL)
    ppid = os.getppid()
    if (forked and ppid != owner) or not _alive(owner):
        os._exit(1)  # the owner died before the death signal was armed
    threading.Thread(target=_watch_parent, args=(ppid, 1.0), daemon=True).start()
    devnull = os.open(os.devnull, os.O_RDWR)
    for fd in (0, 1):  # a reader of the caller's stdout must see EOF when the caller ends
        os.dup2(devnull, fd)
    os.close(devnull)
    if warm is not None:
        warm(*warm_args)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - exists, another user's
        return True
    return True


def _kill_workers(pool: cf.ProcessPoolExecutor) -> None:
    """Kill a pool's worker processes now (their tasks are abandoned)."""
    kill = getattr(pool, "kill_workers", None)  # Python >= 3.14
    if kill is not None:  # pragma: no cover - newer Python
        kill()
        return
    procs = getattr(pool, "_processes", None) or {}  # private before 3.14
    for proc in list(procs.values()):
        with contextlib.suppress(OSError, ValueError):  # already gone
            proc.kill()


def _guarded(fn: Callable[[Any], Any], item: Any) -> Any:
    """Run one task in a worker; an exception becomes a TaskFailure (picklable, one line)."""
    try:
        return fn(item)
    except Exception as exc:  # a failed task is data: reported, the others go on
        return TaskFailure(one_line(exc))


def pool_context(
    warm: Callable[..., None] | None, warm_args: tuple[Any, ...] = ()
) -> tuple[Any, Callable[..., None] | None]:
    """Start method of the local pool and the ``warm`` its workers still have to run.

    ``fork`` after running ``warm`` in this process where it is available and safe (Python <
    3.12, or no other thread running: 3.12 deprecates forking a multi-threaded process);
    otherwise ``forkserver`` (or the platform default) with ``warm`` run in each worker.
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
    if n > 1:  # never more processes than tasks (each costs a fork and its memory)
        n = max(2, min(n, len(items)))
        if n > 2 * default_workers():
            log.warning(
                "%d worker processes on %d usable cores: they only compete for the cores and "
                "each holds its own memory",
                n,
                default_workers(),
            )
    if n == 1:
        if warm is not None:
            warm(*warm_args)
        for i, item in enumerate(items):
            yield i, _guarded(fn, item)
        return
    ctx, init = pool_context(warm, warm_args)
    forked = ctx.get_start_method() == "fork"
    initargs = (os.getpid(), forked, init, warm_args if init is not None else ())

    def make() -> cf.ProcessPoolExecutor:
        return cf.ProcessPoolExecutor(
            n, mp_context=ctx, initializer=_worker_init, initargs=initargs
        )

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

    finished = False
    try:
        yield from _windowed(submit, wait_first, len(items), 2 * n)
        finished = True
    finally:
        for pool in pools:
            if not finished:  # interrupted, failed or abandoned: do not wait for the tasks
                _kill_workers(pool)
            pool.shutdown(wait=True, cancel_futures=True)


#: Seconds to wait for a Dask scheduler to answer. [s]
CONNECT_TIMEOUT_S = 10.0


def check_scheduler(address: str) -> None:
    """Check a Dask scheduler address: its syntax, and for TCP/TLS that something listens.

    Called before any work starts, so a typo fails in a second with one line rather than
    with a traceback (and a 20 s hang at exit) from inside ``distributed``.

    Raises
    ------
    ConfigError
        Not an address (``garbage``, ``tcp://host`` without a port), or nothing accepts a
        connection there within :data:`CONNECT_TIMEOUT_S`.

    Examples
    --------
    >>> check_scheduler("tcp://scheduler")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    pumpfdi.errors.ConfigError: --scheduler tcp://scheduler: not a Dask scheduler address ...
    """
    import socket

    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        host_port = parse_host_port(location) if scheme in ("tcp", "tls") else None
    except ValueError as exc:
        raise ConfigError(
            f"--scheduler {address}: not a Dask scheduler address ({exc}); write e.g. "
            "tcp://host:8786"
        ) from None
    if host_port is None:  # inproc://, ucx://, ...: distributed checks them when connecting
        return
    try:
        socket.create_connection(host_port, timeout=CONNECT_TIMEOUT_S).close()
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        if isinstance(exc, TimeoutError):
            reason = f"no answer in {CONNECT_TIMEOUT_S:g} s"
        raise ConfigError(f"--scheduler {address}: cannot connect ({reason})") from None


def _run_dask(
    fn: Callable[[Any], Any], items: Sequence[Any], scheduler: str | Any
) -> Iterator[tuple[int, Any]]:
    import distributed

    own = isinstance(scheduler, str)
    client: Any = scheduler
    if own:
        check_scheduler(scheduler)  # before a Client exists: a failed one hangs 20 s in __del__
        try:
            client = distributed.Client(  # type: ignore[no-untyped-call]
                scheduler, timeout=f"{CONNECT_TIMEOUT_S:g}s", set_as_default=False
            )
        except Exception as exc:  # distributed raises OSError, TimeoutError, ValueError, ...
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
