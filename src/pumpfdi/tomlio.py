"""Safe TOML loading: the one function every pumpfdi data file is parsed with.

Parameter sets, fault definitions, profiles, channel maps and sweep designs are TOML files
written by users, or handed on by someone else. :mod:`tomllib` parses nested arrays and inline
tables recursively, so a file nested a few thousand levels deep (``x = [[[[...]]]]``) ends in a
``RecursionError`` traceback, and a document nested deeply through dotted keys or table headers
(``[a.a.a.a...]``, parsed without recursion) breaks the recursive code that walks it later.
:func:`loads_toml` therefore refuses, in one :class:`~pumpfdi.errors.ConfigError` line naming
the file:

* text longer than :data:`MAX_CHARS` (no pumpfdi file is near it);
* nesting deeper than :data:`MAX_DEPTH` tables/arrays (pumpfdi's own files use at most 4):
  before parsing, a linear scan of the brackets and of the dots of every key (tomllib takes
  minutes over one key of 50 000 dotted parts), and after parsing an iterative walk of the
  document (any recursion overflow inside :mod:`tomllib` is reported the same way).

TOML syntax errors are left as :class:`tomllib.TOMLDecodeError`, so each caller keeps its own
wording for them. :func:`read_text_file` (and :func:`read_toml`, which parses what it reads)
adds the reading: a path that is not a regular file (a folder, a FIFO that would block forever,
``/dev/zero`` that never ends) or not UTF-8 is one line too.
"""

from __future__ import annotations

import os
import re
import stat
import tomllib
from os import PathLike
from pathlib import Path
from typing import Any, Final

from pumpfdi.errors import ConfigError

#: Deepest nesting of tables and arrays accepted (pumpfdi's own files use at most 4). [-]
MAX_DEPTH: Final = 32
#: Longest TOML text accepted, in characters (pumpfdi's largest shipped file is ~10 kB). [-]
MAX_CHARS: Final = 16 * 1024 * 1024


#: Tokens of the pre-scan: strings and comments (skipped whole), brackets, '=', '.', ',',
#: newlines, and runs of anything else. An unterminated string stops the scan (tomllib then
#: reports the syntax error).
_TOKEN: Final = re.compile(
    r'"""(?:[^\\]|\\.)*?""""{0,2}'  # multi-line basic string
    r"|'{3}.*?'{3,5}"  # multi-line literal string
    r'|"(?:[^"\\\n]|\\.)*"'  # basic string
    r"|'[^'\n]*'"  # literal string
    r"|#[^\n]*"  # comment
    r"|(?P<t>[\n\[\]{}=.,])"  # structure
    r"""|[^"'#\n\[\]{}=.,]+"""  # anything else
    r"""|(?P<bad>["'])""",  # an unterminated string
    re.S,
)


def _scan_too_deep(text: str) -> bool:
    """Brackets nested, or one key dotted, deeper than :data:`MAX_DEPTH` (linear time)."""
    stack: list[str] = []  # open brackets of values ("[" array, "{" inline table)
    in_key, dots = True, 0  # at a key (line start, header, after "{" or ","): count its dots
    for m in _TOKEN.finditer(text):
        if m["bad"] is not None:
            return False
        tok = m["t"]
        if tok is None:
            continue
        if tok == "\n":
            in_key, dots = not stack, 0
        elif tok in "[{":
            stack.append(tok)
            in_key = tok == "{" or (tok == "[" and in_key)
            if len(stack) > MAX_DEPTH:
                return True
        elif tok in "]}":
            if stack:
                stack.pop()
        elif tok == "=":
            in_key, dots = False, 0
        elif tok == ",":
            in_key, dots = bool(stack) and stack[-1] == "{", 0
        elif tok == "." and in_key:
            dots += 1
            if dots > MAX_DEPTH:
                return True
    return False


def _depth(doc: Any) -> int:
    """Deepest nesting of dicts/lists in ``doc`` (iterative: safe for any depth). [-]"""
    deepest = 0
    stack: list[tuple[Any, int]] = [(doc, 1)]
    while stack:
        node, level = stack.pop()
        deepest = max(deepest, level)
        if deepest > MAX_DEPTH:
            return deepest
        children = node.values() if isinstance(node, dict) else node
        stack.extend((c, level + 1) for c in children if isinstance(c, dict | list))
    return deepest


def loads_toml(text: str, source: str) -> dict[str, Any]:
    """Parse TOML text, refusing documents too large or too deeply nested to handle.

    Parameters
    ----------
    text : str
        The TOML document.
    source : str
        File name (or option) for messages.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    ConfigError
        The text is longer than :data:`MAX_CHARS` or nested deeper than :data:`MAX_DEPTH`.
    tomllib.TOMLDecodeError
        A syntax error (callers word it in their own message).

    Examples
    --------
    >>> loads_toml("[meta]\\nid = 'x'", "a.toml")
    {'meta': {'id': 'x'}}
    >>> loads_toml("x = " + "[" * 50_000 + "]" * 50_000, "deep.toml")
    Traceback (most recent call last):
    ...
    pumpfdi.errors.ConfigError: deep.toml: nested deeper than 32 levels of tables/arrays
    """
    if len(text) > MAX_CHARS:
        raise ConfigError(
            f"{source}: {len(text)} characters is too large for a TOML data file "
            f"(at most {MAX_CHARS})"
        )
    too_deep = ConfigError(f"{source}: nested deeper than {MAX_DEPTH} levels of tables/arrays")
    if _scan_too_deep(text):
        raise too_deep
    try:
        doc = tomllib.loads(text)
    except RecursionError:
        raise too_deep from None
    if _depth(doc) > MAX_DEPTH:
        raise too_deep
    return doc


def read_text_file(path: str | PathLike[str], source: str | None = None) -> str:
    """The UTF-8 text of a regular file, read without blocking and at most :data:`MAX_CHARS`.

    Parameters
    ----------
    path : str or path
        The file.
    source : str or None
        Name for messages (default: the path as given).

    Returns
    -------
    str
        The text.

    Raises
    ------
    ConfigError
        Missing, a folder, not a regular file (a FIFO would block until a writer comes,
        ``/dev/zero`` never ends), unreadable, larger than :data:`MAX_CHARS` bytes, or not
        UTF-8.
    """
    name = str(path) if source is None else source
    p = Path(path)
    try:  # O_NONBLOCK: opening a FIFO must not wait for a writer
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise ConfigError(f"{name}: file not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{name}: is a folder, not a file") from None
    except OSError as exc:
        raise ConfigError(f"{name}: cannot read ({exc.strerror or exc})") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise ConfigError(f"{name}: is a folder, not a file")
        if not stat.S_ISREG(info.st_mode):
            raise ConfigError(f"{name}: not a regular file")
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read(MAX_CHARS + 1)
    except OSError as exc:
        raise ConfigError(f"{name}: cannot read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)
    if len(data) > MAX_CHARS:
        raise ConfigError(f"{name}: too large for a TOML data file (over {MAX_CHARS} bytes)")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{name}: not UTF-8 text (bad byte at offset {exc.start})") from None


def read_toml(path: str | PathLike[str], source: str | None = None) -> dict[str, Any]:
    """Read (:func:`read_text_file`) and parse (:func:`loads_toml`) a TOML file.

    Parameters
    ----------
    path : str or path
        The file.
    source : str or None
        Name for messages (default: the path as given).

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    ConfigError
        As :func:`read_text_file` and :func:`loads_toml`.
    tomllib.TOMLDecodeError
        A syntax error.
    """
    name = str(path) if source is None else source
    return loads_toml(read_text_file(path, name), name)
