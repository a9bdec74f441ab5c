"""MCAP files (JSON, protobuf, ROS 2, msgpack payloads): ``.mcap``.

Reading: :mod:`pumpfdi.replay.mcap_io` (index-driven merge, recovery, loss report) and
:mod:`pumpfdi.replay.mcap_map` (map entries, clocks, listing); writing:
:mod:`pumpfdi.replay.mcap_write`.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pumpfdi.replay.formats.base import Batch, LogFormat, ReadContext

if TYPE_CHECKING:
    from pumpfdi.replay.maps import MapEntry
    from pumpfdi.replay.report import FileReport
    from pumpfdi.run import Run


class McapFormat(LogFormat):
    """MCAP topics and message fields (map ``source = "mcap"``)."""

    name = "mcap"
    suffixes = (".mcap",)
    write_suffixes = (".mcap",)

    def inspect(self, path: Path, database: Any, progress: bool) -> list[str]:
        """Topics, their fields (paths, types, units, samples), metadata, attachments."""
        from pumpfdi.replay.mcap_map import inspect_lines

        return inspect_lines(path)

    def batches(self, path: Path, ctx: ReadContext, report: FileReport) -> Iterator[Batch]:
        """Mapped fields in log-time order."""
        from pumpfdi.replay.mcap_map import iter_mcap

        return iter_mcap(path, ctx.channel_map, report, ctx.progress)

    def check_entry(self, entry: MapEntry) -> str | None:
        """An MCAP entry names its topic and a field path."""
        from pumpfdi.replay.maps import _PATH_RX

        if not entry.message:
            return "source 'mcap' needs message (the MCAP topic)"
        if not _PATH_RX.match(entry.signal):
            return f"signal {entry.signal!r} is not a field path like a.b[0].c"
        return None

    def default_map(self, path: Path) -> str | None:
        """``pumpfdi-mcap-run`` for files written by ``pumpfdi convert`` (Header profile)."""
        from pumpfdi.errors import PumpfdiError
        from pumpfdi.replay.mcap_report import McapReadReport
        from pumpfdi.replay.mcap_scan import McapFile, check_file
        from pumpfdi.replay.mcap_write import PROFILE

        try:
            size = check_file(path)
            with path.open("rb") as fh:
                header = McapFile(fh, size, McapReadReport(), False).read_header()
        except PumpfdiError:
            return None
        return "pumpfdi-mcap-run" if header.profile == PROFILE else None

    def write(self, run: Run, path: Path, dbc: Any = None, channel_map: Any = None) -> list[str]:
        """JSON + JSON Schema messages, one per sample."""
        from pumpfdi.replay.mcap_write import write_run_mcap

        written = write_run_mcap(run, path)
        return [
            f"{written}: wrote {len(run.data)} messages on /pumpfdi/run, "
            f"channels {', '.join(run.channels)}"
        ]


FORMAT = McapFormat()
