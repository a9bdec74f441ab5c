"""The one small reader interface every log format implements (:class:`LogFormat`).

A format is one module of :mod:`pumpfdi.replay.formats` with a ``FORMAT`` object: the map
``source`` kind it reads, the file suffixes it claims, a content check for suffixes two formats
share (``.csv``: a CAN log or a table; ``.mf4``: bus frames or signal channels), ``inspect``
(the listing of ``pumpfdi replay --inspect``), ``batches`` (the decoded samples of the map's
entries, in file order, for :mod:`pumpfdi.replay.stream`), the map checks of its own entries,
an optional default map (a pumpfdi-written log replays without ``--map``) and, optionally,
``write`` (``pumpfdi convert``). A new log format is one new module and one name in
:data:`pumpfdi.replay.formats.FORMATS`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from pumpfdi.errors import PumpfdiError, where

if TYPE_CHECKING:
    from pumpfdi.replay.maps import ChannelMap, MapEntry
    from pumpfdi.replay.report import FileReport
    from pumpfdi.run import Run

Array = npt.NDArray[np.float64]
#: A decoded batch: the source's time reached (its clock) and, per map entry, raw samples.
Batch = tuple[float, dict[int, tuple[Array, Array]]]


@dataclass
class ReadContext:
    """What a reader needs besides the file: the map, the CAN database, progress display."""

    channel_map: ChannelMap
    database: Any = None
    progress: bool = False


class LogFormat:
    """Base of the format objects (module docstring); the defaults read and write nothing."""

    #: Map ``source`` kind (``"can"``, ``"mcap"``, ``"mdf"``, ``"table"``).
    name: str = ""
    #: Suffixes claimed (lower case; ``.gz`` is looked through, ``x.asc.gz`` is ``.asc``).
    suffixes: tuple[str, ...] = ()
    #: Suffixes :meth:`write` produces.
    write_suffixes: tuple[str, ...] = ()
    #: Whether the stream collects library warnings around each batch (False: the reader
    #: collects its own).
    capture_warnings: bool = True
    #: Whether :meth:`batches` needs the map's CAN database.
    needs_database: bool = False

    def claims(self, path: Path) -> bool:
        """Whether this format reads ``path`` (suffix, then content for shared suffixes)."""
        from pumpfdi.replay.inputs import suffix

        return suffix(path) in self.suffixes

    def inspect(self, path: Path, database: Any, progress: bool) -> list[str]:
        """Lines describing the file, so a user can write a map."""
        raise PumpfdiError(f"{where(path)}: {self.name} files cannot be inspected")

    def batches(self, path: Path, ctx: ReadContext, report: FileReport) -> Iterator[Batch]:
        """The map entries of this source kind, decoded in batches (file order)."""
        raise PumpfdiError(f"{where(path)}: {self.name} files cannot be replayed")

    def check_entry(self, entry: MapEntry) -> str | None:
        """Why a map entry of this source kind is invalid (``None``: valid)."""
        return None

    def default_map(self, path: Path) -> str | None:
        """The shipped map that replays this file without ``--map`` (``None``: none)."""
        return None

    def write(self, run: Run, path: Path, dbc: Any = None, channel_map: Any = None) -> list[str]:
        """Write a Run in this format; returns report lines."""
        raise PumpfdiError(f"{where(path)}: cannot export to {path.suffix!r}")
