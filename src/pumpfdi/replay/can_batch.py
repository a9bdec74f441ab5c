"""Batched CAN signal decoding: many frames of one message at once, with NumPy bit extraction.

cantools decodes one frame per call (``Message.decode``: bitstruct unpacking, then scaling in
Python), which costs more than python-can's parsing of the frame itself. Here the frames of one
message collected by the CAN reader (:mod:`pumpfdi.replay.can_io`) are stacked into a
``(frames, bytes)`` ``uint8`` array and every signal is extracted for all frames at once from the
database's signal layout:

- Intel (little-endian) signals: the bytes the signal spans, read as a little-endian word,
  shifted right by the start bit within the first byte and masked to the length;
- Motorola (big-endian) signals: the DBC start bit is the most significant bit in the
  "sawtooth" numbering (bit ``8 b + 7`` is the MSB of byte ``b``); the spanned bytes are read as
  a big-endian word and shifted so the signal's least significant bit lands at bit 0;
- signed signals are sign-extended (two's complement), IEEE float signals (32/64 bit)
  reinterpreted, then ``physical = raw * scale + offset`` in float64 (what cantools computes in
  Python floats, so the results are identical, value for value);
- multiplexing follows cantools' own codec tree (``Message._codecs``): a signal of a branch is
  decoded only in frames whose multiplexer value selects that branch (nested multiplexers
  included), and a frame whose multiplexer value has no branch is a decode error, as in
  cantools;
- a frame shorter than the message is a decode error ("Wrong data size", cantools'
  ``allow_truncated=False``); longer frames are decoded on their first bytes
  (``allow_excess=True``).

Beyond cantools: a signal whose value table names a raw value "not available" (SNA, N/A,
"not available", "invalid", J1939's all-ones convention when the table says so) decodes as NaN
there, and :func:`na_raw` tells the CAN writer which raw value to send for a signal no channel
fills.

Container messages (AUTOSAR) and signals spanning more than 8 bytes are decoded frame by frame
through cantools (:class:`MessageCodec` falls back transparently). ``tests/replay/
test_can_batch.py`` checks every shipped and shared database value for value against
``cantools.Message.decode``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
Bytes2D = npt.NDArray[np.uint8]

#: Value-table labels meaning "no valid value in this frame" (case-insensitive, whole label).
NA_LABEL: Final = re.compile(
    r"^\s*(sna|n/?a|not[ _-]?avail(able)?|signal[ _-]?not[ _-]?available|invalid|"
    r"not[ _-]?valid|no[ _-]?value|unavailable)\s*$",
    re.IGNORECASE,
)


def na_raw(signal: Any) -> int | None:
    """The raw value a signal's value table labels "not available", if any.

    Parameters
    ----------
    signal : cantools.database.can.Signal
        The signal.

    Returns
    -------
    int or None
        The raw value (as cantools stores choices). [-]

    Examples
    --------
    >>> from pumpfdi.replay.can_io import load_database
    >>> from pumpfdi.replay.maps import shipped_dbc
    >>> m = load_database(shipped_dbc()).db.get_message_by_name("EHA_Thermal")
    >>> na_raw(m.get_signal_by_name("JackPos"))
    -32768
    """
    choices = getattr(signal, "choices", None) or {}
    for raw, label in choices.items():
        if NA_LABEL.match(str(label)):
            return int(raw)
    return None


@dataclass
class _Sig:
    name: str
    byte0: int  # first byte spanned
    span: int  # bytes spanned (<= 8)
    shift: int  # right shift of the span word
    length: int
    big: bool
    signed: bool
    is_float: bool
    scale: float
    offset: float
    na: int | None

    def raw(self, data: Bytes2D) -> npt.NDArray[np.uint64]:
        n = data.shape[0]
        word = np.zeros((n, 8), dtype=np.uint8)
        if self.big:
            word[:, 8 - self.span :] = data[:, self.byte0 : self.byte0 + self.span]
            w = word.view(">u8")[:, 0].astype(np.uint64)
        else:
            word[:, : self.span] = data[:, self.byte0 : self.byte0 + self.span]
            w = word.view("<u8")[:, 0].astype(np.uint64)
        w = w >> np.uint64(self.shift)
        if self.length < 64:
            w &= np.uint64((1 << self.length) - 1)
        return w

    def physical(self, raw: npt.NDArray[np.uint64]) -> Array:
        if self.is_float:
            if self.length == 32:
                x = raw.astype(np.uint32).view(np.float32).astype(np.float64)
            else:
                x = raw.view(np.float64).copy()
        elif self.signed:
            k = np.uint64(64 - self.length)  # two's complement: shift up, arithmetic shift down
            x = ((raw << k).view(np.int64) >> k.astype(np.int64)).astype(np.float64)
        else:
            x = raw.astype(np.float64)
        if self.scale != 1 or self.offset != 0:
            x = x * self.scale + self.offset
        return x

    def na_mask(self, raw: npt.NDArray[np.uint64]) -> npt.NDArray[np.bool_] | None:
        if self.na is None or self.is_float:
            return None
        want = self.na & ((1 << self.length) - 1) if self.length < 64 else self.na & (2**64 - 1)
        mask: npt.NDArray[np.bool_] = raw == np.uint64(want)
        return mask


def _layout(signal: Any) -> _Sig | None:
    """Bit layout of a signal, ``None`` when it spans more than 8 bytes."""
    length = int(signal.length)
    start = int(signal.start)
    if signal.byte_order == "little_endian":
        b0, b1 = start // 8, (start + length - 1) // 8
        shift = start - 8 * b0
        big = False
    else:
        msb = 8 * (start // 8) + (7 - start % 8)  # linear index, 0 = MSB of byte 0
        lsb = msb + length - 1
        b0, b1 = msb // 8, lsb // 8
        shift = 8 * (b1 - b0 + 1) - 1 - (lsb - 8 * b0)
        big = True
    span = b1 - b0 + 1
    if span > 8:
        return None
    return _Sig(
        signal.name,
        b0,
        span,
        shift,
        length,
        big,
        bool(signal.is_signed),
        bool(signal.is_float),
        float(signal.scale),
        float(signal.offset),
        na_raw(signal),
    )


@dataclass
class _Node:
    """One level of cantools' codec tree: its signals and, per multiplexer, value -> branch."""

    signals: list[_Sig]
    muxes: dict[str, dict[int, _Node]] = field(default_factory=dict)


def _bits(signal: Any) -> set[int]:
    """The bits a signal occupies (linear numbering, 0 = MSB of byte 0)."""
    start, length = int(signal.start), int(signal.length)
    if signal.byte_order == "little_endian":
        return {8 * (b // 8) + 7 - b % 8 for b in range(start, start + length)}
    msb = 8 * (start // 8) + (7 - start % 8)
    return set(range(msb, msb + length))


def _node(codec: dict[str, Any], length: int) -> _Node | None:
    sigs = []
    used: set[int] = set()
    for s in codec["signals"]:
        lay = _layout(s)
        if lay is None or lay.byte0 + lay.span > length:
            return None
        bits = _bits(s)
        if bits & used:  # overlapping signals (loaded with strict=False): cantools' way
            return None
        used |= bits
        sigs.append(lay)
    out = _Node(sigs)
    for mux, branches in codec["multiplexers"].items():
        sub: dict[int, _Node] = {}
        for value, child in branches.items():
            node = _node(child, length)
            if node is None:
                return None
            sub[int(value)] = node
        out.muxes[mux] = sub
    return out


@dataclass
class Decoded:
    """Signals of a batch: per signal name the frames that carry it and their values."""

    values: dict[str, tuple[npt.NDArray[np.intp], Array]]
    error: npt.NDArray[np.bool_]
    first_error: str = ""


class MessageCodec:
    """Decode many frames of one cantools message at once (module docstring).

    Parameters
    ----------
    message : cantools.database.can.Message
        The message.
    wanted : set of str or None
        Signal names to return (``None``: all); multiplexers are always evaluated.
    not_available : bool
        Decode a raw value labelled "not available" as NaN.
    """

    def __init__(self, message: Any, wanted: set[str] | None = None, not_available: bool = True):
        self.message = message
        self.length = int(message.length)
        self.wanted = wanted
        self.not_available = not_available
        codecs = getattr(message, "_codecs", None)
        tree = None
        if not message.is_container and isinstance(codecs, dict):
            try:
                tree = _node(codecs, self.length)
            except (KeyError, TypeError, AttributeError):  # another cantools layout
                tree = None
        self.tree = tree

    def decode(self, frames: list[bytes] | list[bytearray]) -> Decoded:
        """Decode frames (payloads in file order).

        Parameters
        ----------
        frames : list of bytes
            The payloads.

        Returns
        -------
        Decoded
            Per wanted signal, the frame indices that carry it and the physical values; the
            frames that failed to decode (and the first reason).
        """
        n = len(frames)
        if self.tree is None:
            return self._fallback(frames)
        lengths = np.fromiter(map(len, frames), dtype=np.intp, count=n)
        width = self.length
        short = lengths < width
        if n and lengths.min() == lengths.max() and lengths[0] >= width:
            k = int(lengths[0])
            data = np.frombuffer(b"".join(frames), dtype=np.uint8).reshape(n, k)[:, :width]
        else:
            data = np.zeros((n, width), dtype=np.uint8)
            for j, f in enumerate(frames):
                if len(f) >= width:
                    data[j] = np.frombuffer(bytes(f[:width]), dtype=np.uint8)
        error = short.copy()
        first = ""
        if short.any():
            j = int(np.flatnonzero(short)[0])
            first = f"Wrong data size: {int(lengths[j])} instead of {width} bytes"
        out: dict[str, tuple[npt.NDArray[np.intp], Array]] = {}
        rows = np.flatnonzero(~short)
        with np.errstate(invalid="ignore", over="ignore"):  # NaN payloads of float signals
            first = self._walk(self.tree, data, rows, out, error, first)
        if error.any():  # a frame with an error yields nothing at all (cantools raises)
            keep = ~error
            out = {k: (i[keep[i]], v[keep[i]]) for k, (i, v) in out.items()}
        return Decoded(out, error, first)

    def _walk(
        self,
        node: _Node,
        data: Bytes2D,
        rows: npt.NDArray[np.intp],
        out: dict[str, tuple[npt.NDArray[np.intp], Array]],
        error: npt.NDArray[np.bool_],
        first: str,
    ) -> str:
        if not rows.size:
            return first
        sub = data[rows]
        phys: dict[str, Array] = {}
        for s in node.signals:
            is_mux = s.name in node.muxes
            if not is_mux and self.wanted is not None and s.name not in self.wanted:
                continue
            raw = s.raw(sub)
            x = s.physical(raw)
            if is_mux:
                phys[s.name] = x
            if self.wanted is None or s.name in self.wanted:
                val = x
                if self.not_available:
                    na = s.na_mask(raw)
                    if na is not None and na.any():
                        val = np.where(na, np.nan, x)
                prev = out.get(s.name)
                if prev is None:
                    out[s.name] = (rows, val)
                else:  # the same signal in several branches
                    out[s.name] = (np.concatenate((prev[0], rows)), np.concatenate((prev[1], val)))
        for mux, branches in node.muxes.items():
            x = phys[mux]
            finite = np.isfinite(x)
            value = np.where(finite, np.trunc(np.where(finite, x, 0.0)), np.nan)
            known = np.zeros(rows.size, dtype=bool)
            for mux_id, child in branches.items():
                sel = value == mux_id
                if sel.any():
                    known |= sel
                    first = self._walk(child, data, rows[sel], out, error, first)
            if not known.all():
                bad = rows[~known]
                error[bad] = True
                if not first:
                    ids = ", ".join(str(k) for k in sorted(branches))
                    got = x[~known][0]
                    first = f"expected multiplexer id {ids}, but got {got:g}"
        return first

    def _fallback(self, frames: list[bytes] | list[bytearray]) -> Decoded:
        """Frame by frame through cantools (containers, signals wider than 8 bytes)."""
        n = len(frames)
        error = np.zeros(n, dtype=bool)
        idx: dict[str, list[int]] = {}
        vals: dict[str, list[float]] = {}
        first = ""
        decode = self.message.decode
        for j, f in enumerate(frames):
            try:
                got = decode(bytes(f), False)
            except Exception as exc:  # cantools DecodeError, bitstruct errors
                error[j] = True
                first = first or " ".join(str(exc).split()) or type(exc).__name__
                continue
            for name, v in got.items():
                if self.wanted is not None and name not in self.wanted:
                    continue
                try:
                    x = float(v)
                except (TypeError, ValueError):  # container members, bytes
                    continue
                idx.setdefault(name, []).append(j)
                vals.setdefault(name, []).append(x)
        out = {
            k: (np.asarray(idx[k], dtype=np.intp), np.asarray(vals[k], dtype=np.float64))
            for k in idx
        }
        return Decoded(out, error, first)
