"""``pumpfdi <verb>``: a thin layer over the public Python API (STYLE.md section 7).

Each verb is a module in :mod:`pumpfdi.commands` providing ``add_parser(subparsers)`` and
``run(args) -> int``; the tuple ``COMMANDS`` lists them explicitly (no discovery). ``main``
configures logging, catches :class:`~pumpfdi.errors.PumpfdiError` and prints its one line;
``--debug`` shows the traceback instead.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence
from importlib import import_module
from types import ModuleType

from pumpfdi._version import __version__
from pumpfdi.errors import PumpfdiError

#: Subcommand modules, in the order ``--help`` lists them.
COMMANDS: tuple[str, ...] = (
    "params", "replay", "convert", "simulate", "signatures", "diagnose", "serve",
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
        return int(args.handler(args))
    except PumpfdiError as exc:
        if args.debug:
            raise
        print(f"pumpfdi: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("pumpfdi: interrupted", file=sys.stderr)
        return 130
