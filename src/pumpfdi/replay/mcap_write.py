"""Runs as MCAP files: JSON messages with a JSON Schema (Foxglove-compatible), one per sample.

:func:`write_run_mcap` is re-exported by :mod:`pumpfdi.replay.mcap_io`, which also holds its
inverse :func:`~pumpfdi.replay.mcap_io.read_run_mcap`. Library: ``mcap`` (``mcap.writer.Writer``),
with zstd chunk compression (zstandard, an ``mcap`` dependency), else lz4, else none.
"""

from __future__ import annotations

import json
import math
from os import PathLike
from pathlib import Path
from typing import Final

import numpy as np

from pumpfdi.errors import PumpfdiError, where
from pumpfdi.run import CHANNELS, Run, channel_unit

__all__ = ["META_NAME", "PROFILE", "START_KEY", "write_run_mcap"]

#: Profile written into the MCAP Header by :func:`write_run_mcap`.
PROFILE: Final = "pumpfdi"
#: Name of the Metadata record holding ``run.meta`` (key ``"meta"``, JSON text).
META_NAME: Final = "pumpfdi.run"
#: ``run.meta`` key giving the run's start as nanoseconds since the Unix epoch (optional).
START_KEY: Final = "start_time_ns"
_SCHEMA_NAME: Final = "pumpfdi.RunSample"
#: Log times must fit int64 ns here (numpy) and MCAP's uint64: the smaller bound. [-]
_MAX_NS: Final = float(2**63 - 1)


def _json_float(x: float) -> float | None:
    """NaN -> null; +-inf -> +-1e999 (valid JSON that every parser reads back as infinity)."""
    return None if math.isnan(x) else x


def _dumps_row(names: list[str], row: tuple[float, ...]) -> bytes:
    text = json.dumps(dict(zip(names, map(_json_float, row), strict=True)), allow_nan=True)
    return text.replace("-Infinity", "-1e999").replace("Infinity", "1e999").encode()


def _schema(columns: list[str]) -> bytes:
    props = {
        c: {
            "type": ["number", "null"],
            "description": f"{CHANNELS[c][1] if c in CHANNELS else c} [{channel_unit(c)}]",
        }
        for c in columns
    }
    return json.dumps(
        {
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": _SCHEMA_NAME,
            "description": "one sample of a pumpfdi Run: canonical channels in SI units",
            "type": "object",
            "properties": props,
            "required": columns,
        }
    ).encode()


def write_run_mcap(
    run: Run,
    path: str | PathLike[str],
    topic: str = "/pumpfdi/run",
    *,
    chunk_size: int = 1 << 20,
) -> Path:
    """Write a Run as an MCAP file (JSON + JSON Schema, one message per sample).

    Parameters
    ----------
    run : Run
        Run to write. Truth channels, if any, go to the topic ``topic + "/truth"``.
    path : str or path
        Output file.
    topic : str
        Topic of the measured channels.
    chunk_size : int
        Uncompressed size at which a chunk is closed, in bytes. [-]

    Returns
    -------
    Path
        The file written. [-]

    Notes
    -----
    Log and publish time of sample *k* are ``start + round(time_s[k] * 1e9)`` ns, where ``start``
    is ``run.meta["start_time_ns"]`` if present, else 0 (MCAP times are unsigned, so a negative
    result raises). Message fields are the canonical channel names with SI values, ``time_s``
    included, so reading back is exact; NaN is written as ``null`` and infinities as ``1e999``.
    The Header profile is ``"pumpfdi"``; a Metadata record ``"pumpfdi.run"`` holds ``run.meta`` as
    JSON (key ``"meta"``) and is written before the messages, so it survives truncation.
    """
    from mcap.writer import CompressionType, Writer

    from pumpfdi._version import __version__

    out = Path(path)
    start = run.meta.get(START_KEY, 0)
    if not isinstance(start, int) or isinstance(start, bool):
        raise PumpfdiError(f"run meta {START_KEY}: must be an integer number of ns, got {start!r}")
    t = run.time_s
    if t.size and not (start + t[0] * 1e9 >= 0 and start + t[-1] * 1e9 < _MAX_NS):
        raise PumpfdiError(
            f"{where(out)}: the run's times {t[0]:.6g}..{t[-1]:.6g} s (+ {START_KEY} {start} ns) "
            f"do not fit MCAP's unsigned 64-bit nanosecond log times (0..{_MAX_NS / 1e9:.6g} s)"
        )
    t_ns = start + np.rint(t * 1e9).astype(np.int64)
    compression = CompressionType.NONE
    for kind, mod in ((CompressionType.ZSTD, "zstandard"), (CompressionType.LZ4, "lz4.frame")):
        try:
            __import__(mod)
        except ImportError:
            continue
        compression = kind
        break
    try:
        fh = out.open("wb")
    except OSError as exc:
        raise PumpfdiError(f"{where(out)}: cannot write ({exc.strerror or exc})") from exc
    with fh:
        writer = Writer(fh, chunk_size=chunk_size, compression=compression)
        writer.start(profile=PROFILE, library=f"pumpfdi {__version__}")
        writer.add_metadata(META_NAME, {"meta": json.dumps(run.meta, sort_keys=True)})
        tables = [(topic, run.data)]
        if run.truth is not None:
            tables.append((topic + "/truth", run.truth))
        ids = []
        for name, table in tables:
            cols = [str(c) for c in table.columns]
            sid = writer.register_schema(_SCHEMA_NAME, "jsonschema", _schema(cols))
            ids.append((writer.register_channel(name, "json", sid), cols, table))
        streams = [table.itertuples(index=False, name=None) for _, _, table in ids]
        for seq, t in enumerate(t_ns.tolist()):  # interleaved: file order = log-time order
            for (cid, cols, _), rows in zip(ids, streams, strict=True):
                writer.add_message(cid, t, _dumps_row(cols, next(rows)), t, seq)
        writer.finish()  # type: ignore[no-untyped-call]
    return out
