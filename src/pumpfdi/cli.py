"""``pumpfdi <verb>``: a thin layer over the public Python API (STYLE.md section 7).

Each verb is a module in :mod:`pumpfdi.commands` providing ``add_parser(subparsers)`` and
``run(args) -> int``; the tuple ``COMMANDS`` lists them explicitly (no discovery). ``main``
configures logging, catches :class:`~pumpfdi.errors.PumpfdiError` and prints its one line;
``--debug`` shows the traceback instead.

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
import logging
import os
import select
import sys
from collections.abc import Sequence
from importlib import import_module
from types import ModuleType

from pumpfdi._version import __version__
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


def _command_modules() -> list[ModuleType]:
    return [import_module(f"pumpfdi.commands.{name}") for name in COMMANDS]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="pumpfdi",
        description="Model-based fault detection and identification for EHA axial-piston pumps.",
    )
    parser.add_argument("--version", action="version", version=f"pumpfdi {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks and debug logs")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in _command_modules():
        module.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI and return the process exit code.

    Parameters
    ----------
    argv : sequence of str or None
        Arguments without the program name; ``None`` reads ``sys.argv``.

    Returns
    -------
    int
        0 on success, 1 on a :class:`PumpfdiError`, 2 on a usage error.
    """
    parser = build_parser()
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
