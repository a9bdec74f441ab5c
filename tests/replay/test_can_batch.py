"""The batched NumPy CAN decoder against cantools, value for value, on every database we have.

Reference: ``cantools.database.can.Message.decode(data, decode_choices=False)`` frame by frame
(the decoder pumpfdi replaced). Each message of each database that loads gets random payloads
(seeded), a fifth of them a byte short, and multiplexed messages get valid multiplexer values in
half the frames so every branch is exercised. Equality is exact (``==``, NaN equal to NaN): both
sides compute ``raw * scale + offset`` in IEEE double, so any difference is a bit-layout bug.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cantools
import numpy as np
import pytest

from pumpfdi.replay.can_batch import MessageCodec, na_raw
from pumpfdi.replay.maps import shipped_dbc

_DB_SUFFIXES = (".dbc", ".kcd", ".sym", ".arxml")


def _databases(replay_data: Path | None) -> list[Path]:
    out = [shipped_dbc()]
    if replay_data is not None:
        out += sorted(p for p in (replay_data / "can").rglob("*") if p.suffix in _DB_SUFFIXES)
    return out


def _load(path: Path) -> Any:
    try:
        return cantools.database.load_file(str(path), strict=False)
    except Exception:  # databases that do not load are covered by test_shared_can
        return None


def _payloads(msg: Any, rng: np.random.Generator, n: int) -> list[bytes]:
    length = max(int(msg.length), 1)
    raw = rng.integers(0, 256, size=(n, length), dtype=np.uint8)
    frames = [bytes(r) for r in raw]
    muxes = [s for s in msg.signals if s.is_multiplexer]
    for k in range(0, n, 2):  # valid multiplexer values in half the frames
        if not muxes:
            break
        values = {s.name: 0 for s in msg.signals if not s.multiplexer_ids}
        for s in muxes:
            ids = sorted({i for t in msg.signals if t.multiplexer_signal == s.name
                          for i in (t.multiplexer_ids or [])})  # fmt: skip
            if ids:
                values[s.name] = int(ids[k // 2 % len(ids)])
        try:
            enc = msg.encode(values, scaling=False, strict=False)
        except Exception:  # signals this layout cannot encode: keep the random frame
            continue
        frames[k] = bytes(enc[:length]).ljust(length, b"\0")
    for k in range(1, n, 5):  # one byte short: cantools' "Wrong data size"
        frames[k] = frames[k][:-1]
    return frames


def _reference(msg: Any, frames: list[bytes]) -> tuple[np.ndarray, dict[str, dict[int, float]]]:
    error = np.zeros(len(frames), dtype=bool)
    values: dict[str, dict[int, float]] = {}
    for j, f in enumerate(frames):
        try:
            got = msg.decode(f, False)
        except Exception:
            error[j] = True
            continue
        for name, v in got.items():
            values.setdefault(name, {})[j] = float(v)
    return error, values


def _check_message(msg: Any, rng: np.random.Generator) -> int:
    frames = _payloads(msg, rng, 60)
    ref_error, ref = _reference(msg, frames)
    got = MessageCodec(msg, not_available=False).decode(frames)
    assert got.error.tolist() == ref_error.tolist(), msg.name
    names = set(ref) | set(got.values)
    for name in names:
        want = ref.get(name, {})
        idx, val = got.values.get(name, (np.empty(0, dtype=np.intp), np.empty(0)))
        have = dict(zip(idx.tolist(), val.tolist(), strict=True))
        assert sorted(have) == sorted(want), (msg.name, name)
        for j, x in want.items():
            y = have[j]
            assert x == y or (np.isnan(x) and np.isnan(y)), (msg.name, name, j, x, y)
    return len(frames)


def test_shipped_dbc_matches_cantools() -> None:
    db = _load(shipped_dbc())
    rng = np.random.default_rng(20261212)
    for msg in db.messages:
        _check_message(msg, rng)


@pytest.mark.shared_data
def test_every_shared_database_matches_cantools(replay_data: Path) -> None:
    rng = np.random.default_rng(9)
    messages = kinds = 0
    seen = {"big": False, "signed": False, "float": False, "mux": False}
    for path in _databases(replay_data):
        db = _load(path)
        if db is None:
            continue
        for msg in getattr(db, "messages", []):
            if msg.is_container or not msg.signals:
                continue
            _check_message(msg, rng)
            messages += 1
            for s in msg.signals:
                seen["big"] |= s.byte_order == "big_endian"
                seen["signed"] |= bool(s.is_signed)
                seen["float"] |= bool(s.is_float)
                seen["mux"] |= bool(s.multiplexer_ids)
        kinds += 1
    # The shared databases hold hundreds of messages (cantools' own test suite and opendbc):
    # checking fewer than 500 would mean the loop silently skipped most of them.
    assert messages > 500, messages
    assert all(seen.values()), seen


def test_not_available_raw_reads_nan() -> None:
    db = _load(shipped_dbc())
    msg = db.get_message_by_name("EHA_Thermal")
    sig = msg.get_signal_by_name("JackPos")
    na = na_raw(sig)
    assert na is not None
    data = msg.encode({"FluidTemp": 4000, "JackPos": na}, scaling=False)
    got = MessageCodec(msg).decode([data])
    assert np.isnan(got.values["JackPos"][1][0])
    # FluidTemp raw 4000 at 0.01 degC/bit is 40 degC (the DBC's scale), not "not available"
    assert got.values["FluidTemp"][1][0] == 40.0
