"""The report an MCAP read fills: what was read, lost (where, why) and not decoded.

Re-exported by :mod:`pumpfdi.replay.mcap_io`. ``lines()`` / ``findings()`` give one-line strings
naming the file, for the CLI's replay report.
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["LostData", "McapReadReport", "UndecodedTopic"]


@dataclass
class LostData:
    """A part of a file that could not be read.

    Attributes: ``offset`` and ``length`` in bytes from the start of the file, ``reason``,
    ``messages`` lost (``None`` when the file does not say), ``chunks`` lost or partly lost.
    """

    offset: int
    length: int
    reason: str
    messages: int | None = None
    chunks: int = 0


@dataclass
class UndecodedTopic:
    """Messages of one topic that were read but could not be decoded (and were not yielded)."""

    topic: str
    message_encoding: str
    schema_encoding: str
    schema_name: str
    reason: str
    count: int = 0


@dataclass
class McapReadReport:
    """What :func:`~pumpfdi.replay.mcap_io.iter_mcap_messages` read, skipped and lost.

    Filled in place while iterating. ``reader`` is ``"indexed"`` (summary + chunk indexes, log-time
    order guaranteed) or ``"linear"`` (file order; ``order_guaranteed`` False and
    ``fallback_reason`` says why). ``out_of_order`` counts messages whose log time is earlier than
    the one before. ``messages_expected`` comes from the Statistics record (selected topics) when
    the summary is readable; ``finished`` is False while iterating or if the caller stopped
    early. ``lost`` lists unreadable byte ranges; ``undecoded`` the topics whose encoding could
    not be decoded (their messages are counted in ``messages_read`` but not yielded).
    """

    path: str = ""
    file_size: int = 0
    profile: str = ""
    library: str = ""
    reader: str = ""
    order_guaranteed: bool = True
    fallback_reason: str | None = None
    messages_expected: int | None = None
    messages_read: int = 0
    messages_yielded: int = 0
    messages_recovered_partial: int = 0
    out_of_order: int = 0
    chunks_read: int = 0
    chunks_lost: int = 0
    truncated: bool = False
    finished: bool = False
    lost: list[LostData] = field(default_factory=list)
    undecoded: dict[str, UndecodedTopic] = field(default_factory=dict)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    attachments: list[tuple[str, str, int]] = field(default_factory=list)  # name, media, bytes

    @property
    def messages_lost(self) -> int | None:
        """Messages known lost (``None`` if a loss of unknown size occurred)."""
        if self.messages_expected is not None and self.finished:
            return max(self.messages_expected - self.messages_read, 0)
        if any(item.messages is None for item in self.lost):
            return None
        return sum(item.messages or 0 for item in self.lost)

    @property
    def messages_undecoded(self) -> int:
        """Messages read but not decodable (all topics)."""
        return sum(u.count for u in self.undecoded.values())

    @property
    def complete(self) -> bool:
        """True when nothing was lost and every message read was decoded."""
        return not self.lost and not self.undecoded and not self.messages_lost

    def lines(self) -> list[str]:
        """Human-readable summary, one finding per line (for the CLI's replay report)."""
        out = [
            f"{self.path}: {self.messages_yielded} messages decoded of {self.messages_read} read"
            f" ({self.reader} reader"
            + (", log-time order" if self.order_guaranteed else ", file order")
            + f"; {self.out_of_order} out of order)"
        ]
        if self.fallback_reason:
            out.append(f"{self.path}: no usable index: {self.fallback_reason}")
        return out + self.findings()

    def findings(self) -> list[str]:
        """One line per loss or undecodable topic (empty when :attr:`complete`)."""
        out: list[str] = []
        if not self.lost and self.messages_lost:
            out.append(
                f"{self.path}: {self.messages_lost} of {self.messages_expected} messages in the"
                " Statistics record were not found"
            )
        for item in self.lost:
            what = "unknown number of" if item.messages is None else str(item.messages)
            out.append(
                f"{self.path}: byte {item.offset} (+{item.length} B): {item.reason}"
                f" [{what} messages, {item.chunks} chunks lost]"
            )
        for u in self.undecoded.values():
            out.append(
                f"{self.path}: topic {u.topic!r}: {u.count} messages not decoded"
                f" ({u.message_encoding}/{u.schema_encoding or '-'} {u.schema_name}): {u.reason}"
            )
        return out
