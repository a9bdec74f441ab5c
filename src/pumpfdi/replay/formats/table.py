"""Tables of values with a time column: ``.csv`` (not a CAN log), ``.parquet``.

Reading (pandas CSV chunks, pyarrow record batches, streamed): :mod:`pumpfdi.replay.tables`.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pumpfdi.replay.formats.base import Batch, LogFormat, ReadContext
from pumpfdi.replay.inputs import suffix

if TYPE_CHECKING:
    from pumpfdi.replay.maps import MapEntry
    from pumpfdi.replay.report import FileReport


class TableFormat(LogFormat):
    """Columns of a table (map ``source = "table"``)."""

    name = "table"
    suffixes = (".csv", ".parquet", ".pq")
    capture_warnings = False  # the reader collects its own (parser warnings per chunk)

    def claims(self, path: Path) -> bool:
        """Parquet files, and CSV files whose header is not a CAN log's."""
        s = suffix(path)
        if s not in self.suffixes:
            return False
        if s == ".csv":
            from pumpfdi.replay.can_io import csv_layout

            return csv_layout(path) == "other"
        return True

    def inspect(self, path: Path, database: Any, progress: bool) -> list[str]:
        """Columns with counts, ranges and the time span."""
        from pumpfdi.replay.tables import inspect_table

        return inspect_table(path)

    def batches(self, path: Path, ctx: ReadContext, report: FileReport) -> Iterator[Batch]:
        """Mapped columns, chunk by chunk."""
        from pumpfdi.replay.tables import iter_table

        return iter_table(path, ctx.channel_map, report)

    def check_entry(self, entry: MapEntry) -> str | None:
        """A table entry names only its column."""
        if entry.message:
            return "source 'table' takes no message (the signal is the column)"
        return None


FORMAT = TableFormat()
