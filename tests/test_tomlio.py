"""Hostile TOML: every data file loader gives one line, fast (issue 14 item 7).

A TOML document nested 50 000 deep used to end in a ``RecursionError`` traceback in each of
the five loaders (parameter sets, channel maps, profiles, sweep designs, faults), and one key
dotted 50 000 times took tomllib minutes. All of them now go through
:func:`pumpfdi.tomlio.loads_toml`.
"""

from __future__ import annotations

import json
import os
import threading
import time
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pumpfdi.cli import main
from pumpfdi.errors import ConfigError
from pumpfdi.tomlio import MAX_DEPTH, _depth, loads_toml, read_toml

ROOT = Path(__file__).resolve().parents[1]
N = 50_000  # the depth of the probe
HOSTILE = {
    "arrays": "x = " + "[" * N + "]" * N,
    "inline tables": "x = " + "{a = " * N + "1" + "}" * N,
    "table header": "[" + ".".join(["a"] * N) + "]\nb = 1\n",
    "dotted key": ".".join(["a"] * N) + " = 1\n",
}


def _params(path: Path) -> Any:
    from pumpfdi.params import load_file

    return load_file(path)


def _map(path: Path) -> Any:
    from pumpfdi.replay.maps import load_map

    return load_map(path)


def _profile(path: Path) -> Any:
    from pumpfdi.prototype.profiles import load_profile

    return load_profile(path)


def _design(path: Path) -> Any:
    from pumpfdi.signatures.sweep import load_design

    return load_design(path)


def _fault(path: Path) -> Any:
    from pumpfdi.faults.spec import load_fault

    return load_fault(path)


LOADERS: dict[str, Callable[[Path], Any]] = {
    "params": _params,
    "maps": _map,
    "profiles": _profile,
    "designs": _design,
    "faults": _fault,
}


@pytest.mark.parametrize("shape", sorted(HOSTILE))
@pytest.mark.parametrize("loader", sorted(LOADERS))
def test_deep_nesting_is_one_line_in_every_loader(tmp_path, loader, shape):
    path = tmp_path / "deep.toml"
    path.write_text(HOSTILE[shape], encoding="utf-8")
    t0 = time.perf_counter()
    with pytest.raises(ConfigError) as info:
        LOADERS[loader](path)
    # linear pre-scan: milliseconds here; 2 s is a loose bound for a loaded machine (the
    # dotted key took tomllib 96 s)
    assert time.perf_counter() - t0 < 2.0
    message = str(info.value)
    assert "\n" not in message and "deep.toml" in message
    assert f"nested deeper than {MAX_DEPTH} levels" in message


def test_set_override_nested_deep_is_one_line():
    from pumpfdi.params import parse_assignment

    with pytest.raises(ConfigError, match="nested deeper than"):
        parse_assignment("leakage.plate_film_m=" + "[" * N + "]" * N)


def test_params_check_of_a_deep_file_prints_one_line(tmp_path, capsys):
    path = tmp_path / "deep.toml"
    path.write_text(HOSTILE["arrays"], encoding="utf-8")
    assert main(["params", "check", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and "nested deeper" in err


def _shipped_toml() -> list[Path]:
    files = [*ROOT.glob("src/pumpfdi/**/*.toml"), *ROOT.glob("faults/*.toml")]
    files += ROOT.glob("signatures/*.toml")
    return sorted(files)


@pytest.mark.parametrize("path", _shipped_toml(), ids=lambda p: p.name)
def test_every_shipped_file_parses_as_tomllib_does(path):
    assert loads_toml(path.read_text(encoding="utf-8"), path.name) == tomllib.loads(
        path.read_text(encoding="utf-8")
    )


@pytest.mark.parametrize(
    "text",
    [
        'a = "' + "[" * 100 + '"',  # brackets and dots inside strings do not count
        "a = '" + "{" * 100 + ".a" * 100 + "'",
        'a = """\n' + "[" * 100 + '\n"""',
        "a = '''\n" + "[" * 100 + "\n'''",
        "# " + "[" * 100 + "\na = 1",
        '"' + ".".join(["k"] * 100) + '" = 1',  # a quoted key with dots is one key
        "a = [" + ", ".join(["1.5"] * 200) + "]",  # dots of floats
        "t = 1979-05-27T07:32:00.999999Z\nv = [1.0, 2.0,\n 3.0]\n[x.y]\nz = {p = 1.5, q.r = 2}",
    ],
)
def test_prescan_does_not_refuse_valid_flat_documents(text):
    assert loads_toml(text, "t.toml") == tomllib.loads(text)


# --- a property: accepted exactly when nested at most MAX_DEPTH deep --------------------


def _toml_value(v: Any) -> str:
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return json.dumps(v)  # ints and strings: JSON literals are TOML literals here


leaves = st.one_of(st.integers(-5, 5), st.text("ab[]{}.=,#'\" \\", max_size=6))
keys = st.text("abc", min_size=1, max_size=3)


@st.composite
def _spine(draw: Any) -> Any:
    """A value nested 25-40 deep: arrays and inline tables with small siblings on the way."""
    kinds = draw(st.lists(st.sampled_from(["list", "dict"]), min_size=25, max_size=40))
    value: Any = draw(leaves)
    for kind in kinds:
        sibling = draw(st.lists(leaves, max_size=1))
        if kind == "list":
            value = [value, *sibling]
        else:
            value = {draw(keys): value, **{f"s{i}": v for i, v in enumerate(sibling)}}
    return value


@given(value=_spine())
def test_documents_are_accepted_iff_depth_at_most_max(value):
    text = f"x = {_toml_value(value)}\n"
    doc = tomllib.loads(text)
    if _depth(doc) <= MAX_DEPTH:
        assert loads_toml(text, "p.toml") == doc
    else:
        with pytest.raises(ConfigError, match="nested deeper"):
            loads_toml(text, "p.toml")


# --- reading: never a hang, never a traceback ---------------------------------------------


@pytest.mark.parametrize("loader", sorted(LOADERS))
def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path, loader):
    fifo = tmp_path / "x.toml"
    os.mkfifo(fifo)
    box: list[BaseException] = []
    reader = threading.Thread(target=lambda: _catch(box, LOADERS[loader], fifo), daemon=True)
    reader.start()
    reader.join(timeout=5.0)  # open() of a FIFO blocks until a writer comes: never here
    assert not reader.is_alive()
    assert isinstance(box[0], ConfigError) and "not a regular file" in str(box[0])


def _catch(box: list[BaseException], load: Callable[[Path], Any], path: Path) -> None:
    try:
        load(path)
    except BaseException as exc:
        box.append(exc)


@pytest.mark.parametrize(
    "make,message",
    [
        (lambda p: p.mkdir(), "is a folder, not a file"),
        (lambda p: p.write_bytes(b"a = '\xff'"), "not UTF-8 text (bad byte at offset 5)"),
        (lambda p: None, "file not found"),
    ],
)
def test_read_problems_are_one_line(tmp_path, make, message):
    path = tmp_path / "x.toml"
    make(path)
    with pytest.raises(ConfigError) as info:
        read_toml(path)
    assert str(info.value) == f"{path}: {message}"


def test_oversized_text_is_refused_before_parsing(monkeypatch):
    from pumpfdi import tomlio

    monkeypatch.setattr(tomlio, "MAX_CHARS", 100)
    with pytest.raises(ConfigError, match="too large for a TOML data file"):
        tomlio.loads_toml("a = 1\n" * 50, "big.toml")
