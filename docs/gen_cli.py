"""Write docs/cli.md from the argument parsers of every ``pumpfdi`` subcommand.

Regenerate (after adding or changing a subcommand or option)::

    .venv/bin/python docs/gen_cli.py

``tests/test_cli_docs.py`` fails when docs/cli.md no longer matches ``pumpfdi <verb> --help``.
The help text is rendered 100 columns wide (``COLUMNS=100``), whatever the terminal.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

WIDTH = "100"
OUT = Path(__file__).resolve().parent / "cli.md"


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:  # argparse keeps subparsers only here
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _walk(parser: argparse.ArgumentParser, words: list[str]) -> list[tuple[list[str], str]]:
    out = [(words, parser.format_help())]
    for name, sub in _subparsers(parser).items():
        out.extend(_walk(sub, [*words, name]))
    return out


def render() -> str:
    """The whole docs/cli.md text."""
    from pumpfdi.cli import build_parser

    saved = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH
    try:
        parser = build_parser()
        sections = _walk(parser, [])
    finally:
        if saved is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = saved
    parts = [
        "# Command-line reference",
        "",
        "Generated from the argument parsers by `docs/gen_cli.py` (do not edit by hand; "
        "regenerate with `.venv/bin/python docs/gen_cli.py`). Every section is exactly what "
        "`pumpfdi <verb> --help` prints; `tests/test_cli_docs.py` checks that they agree.",
        "",
    ]
    for words, text in sections:
        title = " ".join(["pumpfdi", *words])
        parts += [f"## `{title}`", "", "```text", text.rstrip(), "```", ""]
    return "\n".join(parts)


def main() -> int:
    """Write docs/cli.md (``--check``: exit 1 when it is stale instead)."""
    text = render()
    if "--check" in sys.argv[1:]:
        return 0 if OUT.read_text(encoding="utf-8") == text else 1
    OUT.write_text(text, encoding="utf-8")
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
