"""CAN logs (python-can readers + a CAN database): ``.asc .asc.gz .blf .log .trc .csv .mf4``.

Reading and decoding: :mod:`pumpfdi.replay.can_io` (batched NumPy decoding,
:mod:`pumpfdi.replay.can_batch`); listing: :mod:`pumpfdi.replay.can_inspect`; writing
``.blf``/``.asc``: :mod:`pumpfdi.replay.can_write`.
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
    from pumpfdi.run import Run

#: Frames looked at to decide whether a log is the shipped EHA traffic (default map).
_SNIFF_FRAMES = 2000


class CanFormat(LogFormat):
    """CAN bus logs read through a CAN database (map ``source = "can"``)."""

    name = "can"
    suffixes = (".asc", ".blf", ".log", ".trc", ".csv", ".mf4")
    write_suffixes = (".blf", ".asc")
    needs_database = True

    def claims(self, path: Path) -> bool:
        """CAN suffixes; a ``.csv`` only with a CAN-log header (python-can, SavvyCAN, PEAK)."""
        s = suffix(path)
        if s not in self.suffixes:
            return False
        if s == ".csv":
            from pumpfdi.replay.can_io import csv_layout

            return csv_layout(path) != "other"
        return True

    def inspect(self, path: Path, database: Any, progress: bool) -> list[str]:
        """Ids, lengths, buses, rates (and decoded signal ranges with a database)."""
        from pumpfdi.replay.can_inspect import inspect_can

        return inspect_can(path, database, progress).lines()

    def batches(self, path: Path, ctx: ReadContext, report: FileReport) -> Iterator[Batch]:
        """Mapped signals, decoded per message in batches."""
        from pumpfdi.replay.can_io import CanDatabase, CanDecoder

        assert isinstance(ctx.database, CanDatabase)
        return CanDecoder(ctx.database, ctx.channel_map).iter_read(path, report, ctx.progress)

    def check_entry(self, entry: MapEntry) -> str | None:
        """A CAN entry names its message."""
        if not entry.message:
            return "source 'can' needs message (the CAN message name)"
        return None

    def default_map(self, path: Path) -> str | None:
        """``eha-can-example`` when every id of the log's first frames is in the shipped DBC."""
        import itertools

        from pumpfdi.replay.can_io import _EXT, load_database, message_keys, open_can_log
        from pumpfdi.replay.maps import shipped_dbc

        if suffix(path) == ".mf4":
            return None
        keys = set(message_keys(load_database(shipped_dbc()).db))
        seen = set()
        try:
            with open_can_log(path) as reader:
                for msg in itertools.islice(iter(reader), _SNIFF_FRAMES):
                    if msg.is_error_frame or msg.is_remote_frame:
                        continue
                    seen.add(msg.arbitration_id | (_EXT if msg.is_extended_id else 0))
        except Exception:  # unreadable: the replay itself reports why
            return None
        return "eha-can-example" if seen and seen <= keys else None

    def write(self, run: Run, path: Path, dbc: Any = None, channel_map: Any = None) -> list[str]:
        """Frames through a DBC and map (default: the shipped EHA DBC and map)."""
        from pumpfdi.replay.can_write import write_can_log

        return write_can_log(run, path, dbc, channel_map).lines()


FORMAT = CanFormat()
