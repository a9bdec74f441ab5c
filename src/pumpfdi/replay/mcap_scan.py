"""Low-level MCAP record reading with recovery, for :mod:`pumpfdi.replay.mcap_io`.

The record layout is the MCAP specification's (mcap.dev/spec). The ``mcap`` package provides the
record parsers used here for the rare records (Header, Schema, Channel, Metadata) and the summary
section (``mcap.reader.SeekingReader.get_summary``); the hot path (chunk framing, decompression
with zstandard/lz4, Message records) is unpacked here with ``struct`` so that a damaged chunk can
be skipped, a truncated one partly recovered, and every loss written to the report.

Two ways through a file:

- :meth:`McapFile.iter_indexed`: the summary's chunk indexes drive a lazy k-way merge in log-time
  order (a chunk is decompressed only when the merge reaches its start time), so memory is bounded
  by the chunks that overlap in time, not by the file;
- :meth:`McapFile.iter_linear`: record by record from the start (file order), for files without
  a usable index (no summary, unchunked, truncated, a summary without Channel records).

Both loops advance by at least one record header (9 bytes) per step, so they cannot hang.
"""

from __future__ import annotations

import heapq
import io
import os
import struct
import zlib
from collections.abc import Iterator
from operator import itemgetter
from os import PathLike
from pathlib import Path
from typing import IO, Any, Final

from mcap.data_stream import ReadDataStream
from mcap.reader import SeekingReader
from mcap.records import Channel, ChunkIndex, Header, Metadata, Schema
from mcap.summary import Summary

from pumpfdi.errors import InputError, where
from pumpfdi.replay.mcap_report import LostData, McapReadReport

MAGIC: Final = b"\x89MCAP0\r\n"
_LF_MAGIC: Final = b"\x89MCAP0\n"
_HDR: Final = struct.Struct("<BQ")  # opcode, record length
_MSG: Final = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_CHUNK_HEAD: Final = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed crc
_FOOTER_LEN: Final = 9 + 20
_OP_NAMES: Final = {
    0x01: "Header", 0x02: "Footer", 0x03: "Schema", 0x04: "Channel", 0x05: "Message",
    0x06: "Chunk", 0x07: "MessageIndex", 0x08: "ChunkIndex", 0x09: "Attachment",
    0x0A: "AttachmentIndex", 0x0B: "Statistics", 0x0C: "Metadata", 0x0D: "MetadataIndex",
    0x0E: "SummaryOffset", 0x0F: "DataEnd",
}  # fmt: skip

#: One message as read from the file: (log time, publish time, sequence, channel id, payload).
RawMessage = tuple[int, int, int, int, bytes]


class _Damaged(Exception):  # internal signal
    """A record or chunk that cannot be read; ``str(exc)`` is the reason."""


def check_file(path: str | PathLike[str]) -> int:
    """Raise :class:`InputError` unless ``path`` is a regular file starting with MCAP magic.

    Parameters
    ----------
    path : str or path
        File to check.

    Returns
    -------
    int
        File size. [-]
    """
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{where(p)}: is a directory, not an MCAP file")
    if not p.exists():
        raise InputError(f"{where(p)}: no such file")
    if not p.is_file():
        raise InputError(f"{where(p)}: not a regular file")
    try:
        with p.open("rb") as fh:
            size = os.fstat(fh.fileno()).st_size
            magic = fh.read(len(MAGIC))
    except OSError as exc:
        raise InputError(f"{where(p)}: cannot read ({exc.strerror or exc})") from exc
    if size == 0:
        raise InputError(f"{where(p)}: empty file (0 bytes), not an MCAP file")
    if magic != MAGIC:
        if magic.startswith(_LF_MAGIC):
            raise InputError(
                f"{where(p)}: damaged MCAP: its magic's CR LF was rewritten to LF (a text-mode or"
                " line-ending conversion such as git eol=lf), so every record is shifted; cannot"
                " be recovered"
            )
        if MAGIC.startswith(magic):
            raise InputError(f"{where(p)}: truncated to {size} bytes, inside the MCAP magic")
        raise InputError(
            f"{where(p)}: not an MCAP file (starts with {magic.hex(' ')},"
            f" expected {MAGIC.hex(' ')})"
        )
    return size


def _decompress(compression: str, data: bytes, size: int, partial: bool) -> bytes:
    """Chunk records bytes, decompressed (as far as possible when ``partial``)."""
    if compression == "":
        return data
    if compression == "zstd":
        import zstandard  # a dependency of mcap

        if partial:
            return zstandard.ZstdDecompressor().decompressobj().decompress(data)
        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == "lz4":
        import lz4.frame  # type: ignore[import-untyped]  # a dependency of mcap

        if partial:
            out: bytes = lz4.frame.LZ4FrameDecompressor().decompress(data)
            return out
        return bytes(lz4.frame.decompress(data))
    raise _Damaged(f"unsupported chunk compression {compression!r}")


def _stream(body: bytes) -> ReadDataStream:
    return ReadDataStream(io.BytesIO(body))


class McapFile:
    """An open MCAP file, its schemas and channels as learnt so far, and the report to fill."""

    def __init__(self, fh: IO[bytes], size: int, report: McapReadReport, validate_crcs: bool):
        self.fh = fh
        self.size = size
        self.report = report
        self.validate_crcs = validate_crcs
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.header: Header | None = None
        self._losses: dict[str, LostData] = {}

    # ------------------------------------------------------------ losses

    def lose(
        self, offset: int, length: int, reason: str, messages: int | None, chunks: int = 0
    ) -> None:
        """Record an unreadable part of the file."""
        self.report.lost.append(LostData(offset, length, reason, messages, chunks))
        self.report.chunks_lost += chunks

    def lose_message(self, offset: int, reason: str) -> None:
        """Count one unreadable message, aggregated by reason."""
        item = self._losses.get(reason)
        if item is None:
            item = self._losses[reason] = LostData(offset, 0, reason, 0)
            self.report.lost.append(item)
        item.messages = (item.messages or 0) + 1

    # ------------------------------------------------------------ records

    def read_header(self) -> Header:
        """Parse the Header record after the magic (raises :class:`InputError` if absent)."""
        self.fh.seek(len(MAGIC))
        head = self.fh.read(9)
        if len(head) < 9:
            raise InputError(f"{where(self.report.path)}: truncated before the Header record")
        op, length = _HDR.unpack(head)
        if op != 0x01 or length > self.size:
            raise InputError(
                f"{where(self.report.path)}: first record is not an MCAP Header (opcode 0x{op:02x})"
            )
        try:
            self.header = Header.read(_stream(self.fh.read(length)))
        except Exception as exc:
            raise InputError(f"{where(self.report.path)}: unreadable Header ({exc})") from exc
        self.report.profile, self.report.library = self.header.profile, self.header.library
        return self.header

    def _register(self, op: int, body: bytes) -> None:
        if op == 0x04:
            ch = Channel.read(_stream(body))
            self.channels[ch.id] = ch
        elif op == 0x03:
            sc = Schema.read(_stream(body))
            self.schemas[sc.id] = sc
        elif op == 0x0C:
            md = Metadata.read(_stream(body))
            self.report.metadata[md.name] = dict(md.metadata)

    def _attachment(self, body: bytes) -> None:
        """Note an Attachment record (name, media type, size) in the report."""
        try:
            from mcap.records import Attachment

            a = Attachment.read(_stream(body))
            self.report.attachments.append((a.name, a.media_type, len(a.data)))
        except Exception:  # a damaged attachment: not a message, nothing to recover
            self.report.attachments.append(("(unreadable attachment)", "", len(body)))

    def _chunk_messages(self, body: bytes, offset: int, partial: bool) -> list[RawMessage]:
        """Messages of one Chunk record body (registering its schemas/channels), file order."""
        try:
            _, _, usize, crc = _CHUNK_HEAD.unpack_from(body, 0)
            (clen,) = struct.unpack_from("<I", body, 28)
            compression = body[32 : 32 + clen].decode()
            (rlen,) = struct.unpack_from("<Q", body, 32 + clen)
        except (struct.error, UnicodeDecodeError) as exc:
            raise _Damaged(f"unreadable Chunk header ({exc})") from exc
        data = body[40 + clen : 40 + clen + rlen]
        if not partial and len(data) != rlen:
            raise _Damaged(f"Chunk declares {rlen} record bytes but holds {len(data)}")
        try:
            buf = _decompress(compression, data, usize, partial)
        except _Damaged:
            raise
        except Exception as exc:  # zstandard.ZstdError, lz4 RuntimeError
            raise _Damaged(f"{compression} decompression failed ({exc})") from exc
        if not partial and self.validate_crcs and crc and zlib.crc32(buf) != crc:
            raise _Damaged("chunk CRC mismatch (data damaged)")
        out: list[RawMessage] = []
        pos, n = 0, len(buf)
        while pos + 9 <= n:
            op, length = _HDR.unpack_from(buf, pos)
            end = pos + 9 + length
            if end > n:
                if partial:
                    break
                raise _Damaged(f"record at chunk byte {pos} overruns the chunk")
            if op == 0x05:
                if length < _MSG.size:
                    raise _Damaged(f"Message record of {length} bytes is too short")
                cid, seq, lt, pt = _MSG.unpack_from(buf, pos + 9)
                out.append((lt, pt, seq, cid, buf[pos + 9 + _MSG.size : end]))
            elif op in (0x03, 0x04):
                try:
                    self._register(op, buf[pos + 9 : end])
                except Exception as exc:
                    raise _Damaged(f"unreadable {_OP_NAMES[op]} record in chunk ({exc})") from exc
            pos = end
        if not partial and pos != n:
            raise _Damaged(f"{n - pos} stray bytes at the end of the chunk")
        return out

    # ------------------------------------------------------------ summary

    def read_summary(self) -> tuple[Summary | None, str | None]:
        """The summary section and, if it cannot drive indexed reading, the reason why."""
        fh, size = self.fh, self.size
        if size < len(MAGIC) * 2 + _FOOTER_LEN:
            return None, "file too short to hold a Footer (truncated)"
        fh.seek(size - len(MAGIC))
        if fh.read(len(MAGIC)) != MAGIC:
            return None, "no closing magic: file truncated or not closed by its writer"
        fh.seek(size - len(MAGIC) - _FOOTER_LEN)
        op, length, summary_start, _, _ = struct.unpack("<BQQQI", fh.read(_FOOTER_LEN))
        if op != 0x02 or length != 20:
            return None, "no Footer record before the closing magic (damaged end of file)"
        if summary_start == 0:
            return None, "no summary section (the writer did not write one)"
        if summary_start >= size:
            return None, "Footer points past the end of the file (broken summary offset)"
        try:
            fh.seek(0)
            summary = SeekingReader(fh).get_summary()
        except Exception as exc:  # any damage in the summary section
            return None, f"summary section unreadable ({type(exc).__name__}: {exc})"
        if summary is None:
            return None, "no summary section"
        if not summary.chunk_indexes:
            return summary, "no chunk index (unchunked file or index not written)"
        for ci in summary.chunk_indexes:
            if ci.chunk_start_offset < len(MAGIC) or (
                ci.chunk_start_offset + ci.chunk_length > summary_start
            ):
                return (
                    summary,
                    f"chunk index points outside the data section ({ci.chunk_start_offset})",
                )
        for ci in summary.chunk_indexes:  # one 9-byte read per chunk: is each entry right?
            fh.seek(ci.chunk_start_offset)
            head = fh.read(9)
            if len(head) < 9 or _HDR.unpack(head) != (0x06, ci.chunk_length - 9):
                return (
                    summary,
                    f"broken chunk index: no Chunk record at byte {ci.chunk_start_offset}",
                )
        used = {cid for ci in summary.chunk_indexes for cid in ci.message_index_offsets}
        if summary.statistics is not None:
            used |= set(summary.statistics.channel_message_counts)
        if not summary.channels or not used <= set(summary.channels):
            return summary, (
                "summary has no Channel records for the indexed channels (written without"
                " repeated channels; mcap's SeekingReader raises KeyError on such files)"
            )
        if any(
            c.schema_id and c.schema_id not in summary.schemas for c in summary.channels.values()
        ):
            return summary, "summary lacks Schema records its channels need (no repeated schemas)"
        return summary, None

    def expected_messages(
        self, summary: Summary | None, topics: frozenset[str] | None
    ) -> int | None:
        """Message count from the Statistics record for the selected topics (None if absent)."""
        stats = None if summary is None else summary.statistics
        if stats is None:
            return None
        if topics is None:
            return int(stats.message_count)
        if not set(stats.channel_message_counts) <= set(summary.channels):  # type: ignore[union-attr]
            return None
        chans = summary.channels  # type: ignore[union-attr]
        return sum(
            n for cid, n in stats.channel_message_counts.items() if chans[cid].topic in topics
        )

    def index_counts(self, ci: ChunkIndex) -> dict[int, tuple[int, int, int]]:
        """Per channel of one chunk: (count, first, last log time) from its MessageIndex records."""
        import numpy as np

        out: dict[int, tuple[int, int, int]] = {}
        for cid, off in ci.message_index_offsets.items():
            self.fh.seek(off)
            head = self.fh.read(9 + 6)
            if len(head) < 15:
                raise _Damaged(f"MessageIndex at byte {off} truncated")
            op, _, _, rlen = struct.unpack("<BQHI", head)
            if op != 0x07:
                raise _Damaged(f"no MessageIndex record at byte {off}")
            entries = np.frombuffer(self.fh.read(rlen), dtype="<u8").reshape(-1, 2)
            if entries.size:
                out[cid] = (len(entries), int(entries[:, 0].min()), int(entries[:, 0].max()))
        return out

    def read_metadata(self, summary: Summary) -> None:
        """Read the Metadata records the summary indexes into ``report.metadata``."""
        for mi in summary.metadata_indexes:
            try:
                self.fh.seek(mi.offset)
                op, length = _HDR.unpack(self.fh.read(9))
                if op != 0x0C or 9 + length != mi.length:
                    raise _Damaged("metadata index points at another record")
                self._register(op, self.fh.read(length))
            except Exception as exc:
                self.lose(mi.offset, mi.length, f"metadata {mi.name!r} unreadable ({exc})", 0)

    # ------------------------------------------------------------ iteration

    def _read_indexed_chunk(self, ci: ChunkIndex) -> list[RawMessage]:
        fh, off = self.fh, ci.chunk_start_offset
        try:
            fh.seek(off)
            head = fh.read(9)
            if len(head) < 9:
                raise _Damaged("chunk index points past the end of the file")
            op, length = _HDR.unpack(head)
            if op != 0x06 or 9 + length != ci.chunk_length:
                raise _Damaged(f"chunk index points at a {_OP_NAMES.get(op, hex(op))} record")
            body = fh.read(length)
            if len(body) != length:
                raise _Damaged("chunk truncated")
            msgs = self._chunk_messages(body, off, partial=False)
        except _Damaged as exc:
            try:
                lost: int | None = sum(c for c, _, _ in self.index_counts(ci).values())
            except _Damaged:
                lost = None
            self.lose(off, ci.chunk_length, f"chunk unreadable: {exc}", lost, chunks=1)
            return []
        self.report.chunks_read += 1
        msgs.sort(key=itemgetter(0))
        return msgs

    def iter_indexed(self, summary: Summary, topics: frozenset[str] | None) -> Iterator[RawMessage]:
        """Messages in log-time order, merging chunks lazily by their index time ranges."""
        self.schemas.update(summary.schemas)
        self.channels.update(summary.channels)
        heap: list[tuple[int, int, int, Any]] = []
        for ci in summary.chunk_indexes:
            keys = ci.message_index_offsets
            if (
                topics is not None
                and keys
                and not any(self.channels[c].topic in topics for c in keys)
            ):
                continue
            heap.append((ci.message_start_time, ci.chunk_start_offset, -1, ci))
        heapq.heapify(heap)
        while heap:
            _, off, idx, obj = heap[0]
            if idx < 0:
                msgs = self._read_indexed_chunk(obj)
                if msgs:
                    heapq.heapreplace(heap, (msgs[0][0], off, 0, msgs))
                else:
                    heapq.heappop(heap)
                continue
            yield obj[idx]
            idx += 1
            if idx < len(obj):
                heapq.heapreplace(heap, (obj[idx][0], off, idx, obj))
            else:
                heapq.heappop(heap)

    def iter_linear(self) -> Iterator[RawMessage]:
        """Messages in file order, record by record; damage is reported and skipped."""
        fh, size, report = self.fh, self.size, self.report
        pos = len(MAGIC)
        fh.seek(pos)
        while True:
            head = fh.read(9)
            if len(head) == 0:
                report.truncated = True
                self.lose(
                    pos,
                    0,
                    "file ends without DataEnd/Footer (truncated at a record"
                    " boundary or not closed): any later data is missing",
                    None,
                )
                return
            if len(head) < 9:
                report.truncated = True
                self.lose(pos, len(head), "file ends inside a record header", None)
                return
            op, length = _HDR.unpack(head)
            name = _OP_NAMES.get(op, f"opcode 0x{op:02x}")
            if op == 0x00 or 0x10 <= op <= 0x7F:
                self.lose(
                    pos,
                    size - pos,
                    f"invalid record opcode 0x{op:02x}: data damaged,"
                    " the rest of the file is unreadable",
                    None,
                )
                return
            avail = size - pos - 9
            if length > avail:
                report.truncated = True
                body = fh.read(avail)
                note = ""
                if op == 0x06:
                    try:
                        msgs = self._chunk_messages(body, pos, partial=True)
                    except _Damaged:
                        msgs = []
                    report.messages_recovered_partial += len(msgs)
                    note = f"; {len(msgs)} messages recovered from its readable part"
                    yield from msgs
                self.lose(
                    pos,
                    size - pos,
                    f"file ends inside a {name} record (declares"
                    f" {length} B, {avail} B present){note}",
                    None,
                    int(op == 0x06),
                )
                return
            body = fh.read(length)
            if op == 0x05:
                if length < _MSG.size:
                    self.lose(pos, 9 + length, "Message record too short", 1)
                else:
                    cid, seq, lt, pt = _MSG.unpack_from(body, 0)
                    yield (lt, pt, seq, cid, body[_MSG.size :])
            elif op == 0x06:
                try:
                    msgs = self._chunk_messages(body, pos, partial=False)
                except _Damaged as exc:
                    self.lose(pos, 9 + length, f"chunk unreadable: {exc}", None, chunks=1)
                else:
                    report.chunks_read += 1
                    yield from msgs
            elif op == 0x09:
                self._attachment(body)
            elif op in (0x03, 0x04, 0x0C):
                try:
                    self._register(op, body)
                except Exception as exc:
                    self.lose(pos, 9 + length, f"unreadable {name} record ({exc})", None)
            elif op in (0x0F, 0x02):  # DataEnd / Footer: no messages after this
                return
            pos += 9 + length
