"""docs/cli.md is generated from the parsers and must match ``pumpfdi <verb> --help``.

Regenerate with ``.venv/bin/python docs/gen_cli.py`` when this fails.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

from pumpfdi.cli import COMMANDS, main

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "cli.md"


def _gen() -> object:
    spec = importlib.util.spec_from_file_location("gen_cli", ROOT / "docs" / "gen_cli.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _sections() -> dict[str, str]:
    text = DOC.read_text(encoding="utf-8")
    found = re.findall(r"## `([^`]+)`\n\n```text\n(.*?)\n```", text, flags=re.S)
    return dict(found)


def test_cli_md_is_current() -> None:
    gen = _gen()
    assert DOC.read_text(encoding="utf-8") == gen.render(), (  # type: ignore[attr-defined]
        "docs/cli.md is stale: run .venv/bin/python docs/gen_cli.py"
    )


def test_every_subcommand_documented() -> None:
    sections = _sections()
    for verb in COMMANDS:
        assert f"pumpfdi {verb}" in sections, verb


@pytest.mark.parametrize("verb", COMMANDS)
def test_sections_match_help_output(
    verb: str, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("COLUMNS", "100")
    sections = _sections()
    for title, text in sections.items():
        words = title.split()[1:]
        if not words or words[0] != verb:
            continue
        assert main([*words, "--help"]) == 0
        assert capsys.readouterr().out.rstrip() == text, title
