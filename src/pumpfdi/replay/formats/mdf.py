"""ASAM MDF signal channels: ``.mf4 .mdf .mf3 .dat`` (bus-logging MF4 files also through CAN).

Reading (asammdf, record blocks streamed): :mod:`pumpfdi.replay.mdf_io`.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pumpfdi.replay.formats.base import Batch, LogFormat, ReadContext

if TYPE_CHECKING:
    from pumpfdi.replay.report import FileReport


class MdfFormat(LogFormat):
    """Channels of MDF channel groups (map ``source = "mdf"``)."""

    name = "mdf"
    suffixes = (".mf4", ".mdf", ".mf3", ".dat")

    def inspect(self, path: Path, database: Any, progress: bool) -> list[str]:
        """Channel groups and channels; a bus log's CAN ids too."""
        from pumpfdi.replay.can_inspect import inspect_can
        from pumpfdi.replay.mdf_io import close_mdf, inspect_mdf, is_bus_log, open_mdf

        lines = inspect_mdf(path)
        mdf = open_mdf(path)
        try:
            bus = is_bus_log(mdf)
        finally:
            close_mdf(mdf)
        if bus:
            lines += inspect_can(path, database, progress).lines()
        return lines

    def batches(self, path: Path, ctx: ReadContext, report: FileReport) -> Iterator[Batch]:
        """Mapped channels, record block by record block."""
        from pumpfdi.replay.mdf_io import iter_mdf

        return iter_mdf(path, ctx.channel_map, report)


FORMAT = MdfFormat()
