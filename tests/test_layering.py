"""The import graph respects DESIGN.md: dependencies flow one way.

Each top-level part of ``pumpfdi`` may import only the parts listed for it here (plus itself).
The table is DESIGN.md "Package layout" written as data; change both together.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "pumpfdi"

BASE = {"errors", "units", "_version", "resources", "atomic", "parallel", "tomlio"}
_LOW = BASE | {"physics", "run", "analysis"}  # the Run and signal analysis: every layer above
ALLOWED: dict[str, set[str]] = {
    "errors": set(),
    "units": {"errors"},
    "_version": set(),
    "resources": {"errors"},
    "atomic": {"errors"},
    "parallel": {"errors"},
    "tomlio": {"errors"},
    "physics": BASE,
    "run": BASE,
    "analysis": BASE | {"run"},
    "params": _LOW,
    "replay": _LOW,
    "prototype": _LOW | {"params"},
    "calibration": _LOW | {"params", "prototype"},
    "faults": _LOW | {"params", "prototype"},
    "vibro": _LOW | {"params", "prototype"},
    "signatures": _LOW | {"params", "prototype", "faults", "vibro"},
    "diagnosis": _LOW | {"params", "prototype", "faults", "vibro", "signatures"},
    "service": _LOW
    | {"params", "prototype", "faults", "vibro", "signatures", "diagnosis", "replay"},
}
TOP = {"cli", "commands", "__main__", "__init__"}  # may import anything; nothing imports them


def _part(path: Path) -> str:
    rel = path.relative_to(SRC)
    return rel.parts[0].removesuffix(".py")


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            bits = name.split(".")
            if bits[0] == "pumpfdi" and len(bits) > 1:
                found.add(bits[1])
    return found


MODULES = sorted(SRC.rglob("*.py"))


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(SRC)))
def test_imports_flow_one_way(path: Path) -> None:
    part = _part(path)
    imported = _imports(path) - {part}
    if part in TOP:
        return
    assert part in ALLOWED, f"{part} is not in the layering table of tests/test_layering.py"
    assert not (imported & TOP), f"{path.name} imports the CLI/top level: {imported & TOP}"
    illegal = imported - ALLOWED[part]
    assert not illegal, f"{path.relative_to(SRC)} ({part}) may not import {sorted(illegal)}"


def test_table_is_acyclic() -> None:
    # A part may not be allowed to import a part that is allowed to import it back.
    for a, deps in ALLOWED.items():
        for b in deps:
            assert a not in ALLOWED.get(b, set()), f"cycle between {a} and {b}"
