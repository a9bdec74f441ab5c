"""Log formats behind one reader interface (:class:`~pumpfdi.replay.formats.base.LogFormat`).

``FORMATS`` lists the format modules explicitly (no discovery); each holds one ``FORMAT``.
Which formats read a file follows the suffix and, for suffixes two formats share, the content
(:meth:`~pumpfdi.replay.formats.base.LogFormat.claims`) and the map's source kinds.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import import_module
from pathlib import Path

from pumpfdi.errors import ConfigError, InputError, where
from pumpfdi.replay.formats.base import Batch, LogFormat, ReadContext

__all__ = [
    "FORMATS",
    "Batch",
    "LogFormat",
    "ReadContext",
    "all_formats",
    "by_name",
    "inspect_format",
    "readers_for",
    "writer_for",
]

#: Format modules of :mod:`pumpfdi.replay.formats`, in the order files are offered to them.
FORMATS: tuple[str, ...] = ("mdf", "can", "mcap", "table")


@lru_cache(maxsize=1)
def all_formats() -> tuple[LogFormat, ...]:
    """The format objects of :data:`FORMATS`."""
    return tuple(import_module(f"pumpfdi.replay.formats.{m}").FORMAT for m in FORMATS)


def by_name(name: str) -> LogFormat:
    """The format reading map entries with ``source = name``."""
    for f in all_formats():
        if f.name == name:
            return f
    raise ConfigError(f"source {name!r}: no such format ({', '.join(FORMATS)})")


def _known() -> str:
    return ", ".join(sorted({s for f in all_formats() for s in f.suffixes}))


def readers_for(path: Path, sources: set[str], map_label: str) -> list[LogFormat]:
    """The formats that read ``path`` for a map reading ``sources``.

    Raises
    ------
    InputError
        An unsupported suffix.
    ConfigError
        The map has no entries for any format that reads the file.
    """
    claiming = [f for f in all_formats() if f.claims(path)]
    if not claiming:
        raise InputError(
            f"{where(path)}: unsupported log format {path.suffix or '(no suffix)'!r} "
            f"(known: {_known()})"
        )
    use = [f for f in claiming if f.name in sources]
    if not use:
        kinds = " or ".join(f.name for f in claiming)
        raise ConfigError(
            f"{where(path)}: the map {map_label} has no entries for this file ({kinds} "
            f"source; the map reads {', '.join(sorted(sources))})"
        )
    return use


def inspect_format(path: Path) -> LogFormat:
    """The format that lists ``path`` for ``--inspect`` (the first that claims it)."""
    for f in all_formats():
        if f.claims(path):
            return f
    raise InputError(
        f"{where(path)}: unsupported log format {path.suffix or '(no suffix)'!r} "
        f"(known: {_known()})"
    )


def writer_for(path: Path) -> LogFormat:
    """The format writing ``path`` (by suffix)."""
    s = path.suffix.lower()
    for f in all_formats():
        if s in f.write_suffixes:
            return f
    outs = ", ".join(s for f in all_formats() for s in f.write_suffixes)
    raise ConfigError(f"{where(path)}: cannot export to {s or '(no suffix)'!r} (use {outs})")
