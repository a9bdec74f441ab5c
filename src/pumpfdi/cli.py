"""``pumpfdi <verb>``: a thin layer over the public Python API (STYLE.md section 7).

Each verb is a module in :mod:`pumpfdi.commands` providing ``add_parser(subparsers)`` and
``run(args) -> int``; the tuple ``COMMANDS`` lists them explicitly (no discovery). ``main``
configures logging, catches :class:`~pumpfdi.errors.PumpfdiError` and prints its one line;
``--debug`` shows the traceback instead. Only the chosen verb's module is imported (all of them
for ``pumpfdi --help`` or a mistyped verb), and the command modules import their heavy
libraries where they use them, so start-up costs what the command needs
(``tests/test_startup.py``, ``benchmarks/bench_startup.py``).

An operator running pumpfdi unattended gets one line and a conventional exit status for every
way a command can end (docs/reliability.md):

* 0 success; 1 a :class:`~pumpfdi.errors.PumpfdiError` (bad input, full disk, ...); 2 a usage
  error;
* 130 Ctrl-C, 143 ``SIGTERM`` and 129 ``SIGHUP``: all three stop the command the same way
  (:func:`pumpfdi.parallel.interrupt_on_signals`: pool workers killed, partial outputs removed,
  a sweep's manifest marked "interrupted", resumable);
* 141 when the reader of stdout went away (``pumpfdi ... | head``): no ``BrokenPipeError``
  traceback; a full disk behind a redirected stdout is one error line.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import gc
import logging
import os
import select
import sys
from collections.abc import Sequence
from importlib import import_module
from types import ModuleType
from typing import Any

from pumpfdi.errors import PumpfdiError
from pumpfdi.parallel import Terminated, interrupt_on_signals

#: errno values of a write that failed for lack of room (reported in one line).
_DISK_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG})

#: Subcommand modules, in the order ``--help`` lists them.
COMMANDS: tuple[str, ...] = (
    "params",
    "replay",
    "convert",
    "simulate",
    "signatures",
    "vibro",
    "diagnose",
    "calibrate",
    "serve",
)


def _command_modules(names: Sequence[str] = COMMANDS) -> list[ModuleType]:
    return [import_module(f"pumpfdi.commands.{name}") for name in names]


def chosen_command(argv: Sequence[str]) -> str | None:
    """The verb of a command line, if it can be told before parsing.

    The top-level options take no value, so the verb is the first argument that is not an
    option; ``None`` when there is none, when it is not a verb, or when a help option comes
    before it (the full help lists every verb).

    Examples
    --------
    >>> chosen_command(["--debug", "simulate", "--duration-s", "0.1"])
    'simulate'
    >>> chosen_command(["--help", "simulate"]) is None, chosen_command(["simulat"]) is None
    (True, True)
    """
    for arg in argv:
        if arg == "-h" or (len(arg) > 2 and "--help".startswith(arg)):  # argparse abbreviates
            return None
        if not arg.startswith("-"):
            return arg if arg in COMMANDS else None
    return None


class _VersionAction(argparse.Action):
    """``--version``: reads the installed version only when asked (importlib.metadata)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        kwargs.setdefault("help", "show program's version number and exit")
        super().__init__(option_strings, dest=argparse.SUPPRESS, nargs=0, **kwargs)

    def __call__(
        self, parser: argparse.ArgumentParser, namespace: Any, values: Any, option: Any = None
    ) -> None:
        from pumpfdi._version import __version__

        print(f"pumpfdi {__version__}")
        parser.exit()


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser: every subcommand, or only the one ``argv`` chooses.

    Parameters
    ----------
    argv : sequence of str or None
        The command line to be parsed: when it names a verb (:func:`chosen_command`), only
        that verb's module is imported and registered; ``None`` registers every verb.
    """
    parser = argparse.ArgumentParser(
        prog="pumpfdi",
        description="Model-based fault detection and identification for EHA axial-piston pumps.",
    )
    parser.add_argument("--version", action=_VersionAction)
    parser.add_argument("--debug", action="store_true", help="show tracebacks and debug logs")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    verb = None if argv is None else chosen_command(argv)
    for module in _command_modules(COMMANDS if verb is None else (verb,)):
        module.add_parser(sub)
    return parser


#: Allocations between two young-generation garbage collections while a command runs (Python's
#: default is 700). Start-up imported about 1,200 modules (pandas, numba, numpy, scipy.linalg,
#: pydantic; about 700 since pandas and scipy.linalg left the path), whose long-lived objects
#: the default thresholds traverse again and again: 0.27 s of the then 1.6 s CPU of a warm
#: ``pumpfdi simulate --duration-s 0.001``, 0.10 s at 10,000
#: (measured with ``gc.callbacks``, benchmarks/RESULTS.md "CLI start-up"). Cyclic garbage is
#: still collected, at most 10,000 objects later. When ``main`` runs as the program (``argv``
#: None: the console script, ``python -m pumpfdi``) it also freezes the heap on return
#: (:func:`gc.freeze`): the interpreter's final collections at exit would otherwise traverse
#: every object of those libraries once more, 0.3-0.5 s of CPU after the command has finished.
GC_YOUNG_THRESHOLD = 10_000


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return the process exit code.

    Parameters
    ----------
    argv : sequence of str or None
        Arguments without the program name; ``None`` reads ``sys.argv`` and means that
        ``main`` is the program: the process ends when it returns (see
        :data:`GC_YOUNG_THRESHOLD`).

    Returns
    -------
    int
        0 on success, 1 on a :class:`PumpfdiError`, 2 on a usage error.
    """
    saved = gc.get_threshold()
    gc.set_threshold(max(saved[0], GC_YOUNG_THRESHOLD), *saved[1:])
    try:
        return _main(argv)
    finally:
        gc.set_threshold(*saved)  # in-process callers (tests) get theirs back
        if argv is None:  # the process's own command line: it exits next
            gc.freeze()


def _main(argv: Sequence[str] | None) -> int:
    if argv is None:
        argv = sys.argv[1:]
    parser = build_parser(argv)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits on --help (0) and on usage errors (2)
        return int(exc.code or 0)
    logging.basicConfig(
        level=logging.DEBUG if args.debug else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        with interrupt_on_signals():
            code = int(args.handler(args))
            try:  # a write error of buffered output is reported here, not at exit
                if sys.stdout is not None:  # None when started with stdout closed (>&-)
                    sys.stdout.flush()
            except BrokenPipeError:
                raise
            except OSError as exc:
                exc.filename = "stdout"
                raise
        return code
    except PumpfdiError as exc:
        if args.debug:
            raise
        return _fail(f"pumpfdi: error: {exc}", 1)
    except Terminated as exc:
        return _fail(f"pumpfdi: stopped by {signal_name(exc.signum)}", 128 + exc.signum)
    except KeyboardInterrupt:
        return _fail("pumpfdi: interrupted", 130)
    except BrokenPipeError:
        if args.debug or not _stdout_gone():
            raise
        _silence_stdout()
        return 141  # 128 + SIGPIPE, as a command killed by the broken pipe would
    except OSError as exc:  # a full disk behind stdout, or a writer that missed atomic_output
        if args.debug or exc.errno not in _DISK_ERRNOS:
            raise
        what = exc.filename
        if what is None and _stdout_full():
            what = "stdout"
        if what == "stdout":
            _silence_stdout()
        return _fail(f"pumpfdi: error: {what or 'output'}: cannot write ({exc.strerror})", 1)


def signal_name(signum: int) -> str:
    """``"SIGTERM"`` for 15 (the name of a signal number).

    Examples
    --------
    >>> signal_name(15)
    'SIGTERM'
    """
    import signal

    return signal.Signals(signum).name


def _fail(message: str, code: int) -> int:
    """Print one line to stderr (if stderr can still be written) and return ``code``."""
    if sys.stderr is None:  # started with stderr closed: print(file=None) would use stdout
        return code
    with contextlib.suppress(OSError):  # stderr gone too: the exit status is all that is left
        print(message, file=sys.stderr, flush=True)
    return code


def _stdout_gone() -> bool:
    """The reader of stdout has gone away (a pipe whose read end is closed)."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, ValueError, OSError):  # replaced or closed stdout
        return True
    poll = select.poll()
    poll.register(fd, select.POLLOUT)
    return any(ev & (select.POLLERR | select.POLLHUP) for _, ev in poll.poll(0))


def _stdout_full() -> bool:
    """stdout is a file on a file system with no room left (the failed write was stdout's)."""
    import stat

    try:
        fd = sys.stdout.fileno()
        return stat.S_ISREG(os.fstat(fd).st_mode) and os.fstatvfs(fd).f_bavail == 0
    except (AttributeError, ValueError, OSError):
        return False


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the exit-time flush of its buffer cannot fail again."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, ValueError, OSError):
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)
