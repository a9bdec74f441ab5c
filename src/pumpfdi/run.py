"""The Run: the one currency of pumpfdi (DESIGN.md "One data flow").

A Run is a time-indexed table of canonical channels in SI units plus metadata saying what made it.
A simulated run and a replayed log are the same kind of object, so every indicator is computed by
one function for both. Runs save to and load from Parquet with their metadata (pyarrow schema
metadata, key ``pumpfdi``), and export to CSV.

Canonical channels are listed in ``CHANNELS`` (DESIGN.md table; extend, never rename).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from os import PathLike
from pathlib import Path
from typing import Any, Final

import numpy as np
import pandas as pd

from pumpfdi._version import __version__
from pumpfdi.atomic import atomic_output
from pumpfdi.errors import InputError, PumpfdiError, where

#: Canonical channel -> (SI unit, meaning). DESIGN.md is the nomenclature.
CHANNELS: Final[dict[str, tuple[str, str]]] = {
    "time_s": ("s", "time since start of run"),
    "shaft_angle_rad": ("rad", "pump shaft angle"),
    "shaft_speed_rad_s": ("rad/s", "shaft speed (positive = port A delivers)"),
    "p_a_pa": ("Pa", "power-port pressure A (absolute)"),
    "p_b_pa": ("Pa", "power-port pressure B (absolute)"),
    "p_acc_pa": ("Pa", "charge accumulator pressure"),
    "p_case_pa": ("Pa", "pump case (drain) pressure"),
    "q_a_m3_s": ("m3/s", "flow out of port A"),
    "q_b_m3_s": ("m3/s", "flow into port B"),
    "q_drain_m3_s": ("m3/s", "case drain (internal leakage) flow"),
    "torque_shaft_nm": ("N m", "torque the motor applies to the pump shaft"),
    "temp_fluid_k": ("K", "fluid temperature"),
    "jack_pos_m": ("m", "actuator rod position"),
}

#: Patterned canonical channels: regex -> (SI unit, meaning).
CHANNEL_PATTERNS: Final[dict[str, tuple[str, str]]] = {
    r"p_chamber_\d+_pa": ("Pa", "piston chamber i pressure (simulated only)"),
    r"accel_[a-z0-9]+_[xyz]_m_s2": ("m/s2", "housing acceleration at a named point and axis"),
    r"mic_[a-z0-9]+_pa": ("Pa", "sound pressure at a named field point (microphone)"),
}

_PATTERNS: Final = [(re.compile(rf"^{p}$"), v) for p, v in CHANNEL_PATTERNS.items()]
_META_KEY: Final = b"pumpfdi"


def channel_unit(name: str) -> str:
    """SI unit of a canonical channel.

    Parameters
    ----------
    name : str
        Channel name.

    Returns
    -------
    str
        SI unit, e.g. ``"Pa"``.

    Raises
    ------
    PumpfdiError
        If ``name`` is not a canonical channel.

    Examples
    --------
    >>> channel_unit("p_chamber_3_pa")
    'Pa'
    """
    if name in CHANNELS:
        return CHANNELS[name][0]
    for rx, (unit, _) in _PATTERNS:
        if rx.match(name):
            return unit
    known = ", ".join([*CHANNELS, *CHANNEL_PATTERNS])
    raise PumpfdiError(f"{name!r} is not a canonical channel (known: {known})")


def is_channel(name: str) -> bool:
    """Whether ``name`` is a canonical channel (DESIGN.md table or its patterns).

    Parameters
    ----------
    name : str
        Channel name.

    Returns
    -------
    bool
        True for canonical names.

    Examples
    --------
    >>> is_channel("q_a_m3_s"), is_channel("flow_lpm")
    (True, False)
    """
    return name in CHANNELS or any(rx.match(name) for rx, _ in _PATTERNS)


def _jsonable(value: Any) -> Any:
    """Metadata values as plain JSON types (numpy scalars and arrays become lists/floats)."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    return value


@dataclass(frozen=True)
class Run:
    """Canonical-channel time series plus metadata.

    Parameters
    ----------
    data : pandas.DataFrame
        One column per canonical channel, SI units, ``time_s`` first and strictly increasing.
    meta : dict
        What made the run: ``source`` (``"simulation"`` or ``"replay"``), and where known the
        parameter-set id and hash, faults, profile, solver settings, seed, sample rate,
        citations and the pumpfdi version. JSON-serialisable.
    truth : pandas.DataFrame or None
        Noise-free values of the same channels (simulated runs with a sensor model), same index.

    Examples
    --------
    >>> import pandas as pd
    >>> run = Run(pd.DataFrame({"time_s": [0.0, 0.1], "p_a_pa": [5e6, 5.1e6]}), {"source": "x"})
    >>> run.channels
    ['p_a_pa']
    """

    data: pd.DataFrame
    meta: dict[str, Any] = field(default_factory=dict)
    truth: pd.DataFrame | None = None

    def __post_init__(self) -> None:
        _check_table(self.data, "run")
        if self.truth is not None:
            _check_table(self.truth, "run truth")
            if len(self.truth) != len(self.data):
                raise PumpfdiError("run truth: length differs from the measured table")
        meta = dict(_jsonable(self.meta))
        meta.setdefault("pumpfdi_version", __version__)
        object.__setattr__(self, "meta", meta)

    @property
    def channels(self) -> list[str]:
        """Channel names other than ``time_s``."""
        return [c for c in self.data.columns if c != "time_s"]

    @property
    def time_s(self) -> np.ndarray:
        """Time stamps. [s]"""
        return self.data["time_s"].to_numpy(dtype=np.float64)

    @property
    def duration_s(self) -> float:
        """Time span from first to last sample. [s]"""
        t = self.time_s
        return float(t[-1] - t[0]) if t.size else 0.0

    @property
    def sample_rate_hz(self) -> float:
        """Mean sample rate (``nan`` for fewer than two samples). [Hz]"""
        t = self.time_s
        return float((t.size - 1) / (t[-1] - t[0])) if t.size > 1 else math.nan

    def __getitem__(self, channel: str) -> np.ndarray:
        """One channel as a float array in SI units."""
        if channel not in self.data.columns:
            raise PumpfdiError(
                f"run has no channel {channel!r} (has: {', '.join(map(str, self.data.columns))})"
            )
        return self.data[channel].to_numpy(dtype=np.float64)

    def window(self, t0_s: float, t1_s: float) -> Run:
        """The part of the run with ``t0_s <= time_s <= t1_s`` (metadata kept)."""
        mask = (self.data["time_s"] >= t0_s) & (self.data["time_s"] <= t1_s)
        truth = None if self.truth is None else self.truth[mask.to_numpy()].reset_index(drop=True)
        return Run(self.data[mask].reset_index(drop=True), dict(self.meta), truth)

    # ---------------------------------------------------------------- I/O

    def to_parquet(self, path: str | PathLike[str]) -> Path:
        """Write the run (table, truth and metadata) to one Parquet file.

        Truth columns are stored with the prefix ``truth:``. The file is written atomically
        (:func:`pumpfdi.atomic.atomic_output`): a failure, e.g. a full disk
        (:class:`~pumpfdi.errors.OutputError`), keeps the previous file.
        """
        import pyarrow as pa
        import pyarrow.parquet as pq

        path = Path(path)
        table = self.data
        if self.truth is not None:
            extra = self.truth.drop(columns=["time_s"], errors="ignore").add_prefix("truth:")
            table = pd.concat([self.data, extra], axis=1)
        arrow = pa.Table.from_pandas(table, preserve_index=False)
        schema_meta = dict(arrow.schema.metadata or {})
        schema_meta[_META_KEY] = json.dumps(self.meta, sort_keys=True).encode()
        with atomic_output(path) as tmp:  # a failed write keeps the previous file
            pq.write_table(arrow.replace_schema_metadata(schema_meta), tmp)
        return path

    @classmethod
    def read_parquet(cls, path: str | PathLike[str]) -> Run:
        """Read a run written by :meth:`to_parquet`."""
        import pyarrow.parquet as pq

        path = Path(path)
        if not path.is_file():
            raise InputError(f"{where(path)}: not a file")
        try:
            arrow = pq.read_table(path)
        except Exception as exc:  # pyarrow raises several types for a damaged file
            raise InputError(f"{where(path)}: not a readable Parquet file ({exc})") from exc
        raw = (arrow.schema.metadata or {}).get(_META_KEY)
        meta = json.loads(raw) if raw else {"source": str(path)}
        table = arrow.to_pandas()
        truth_cols = [c for c in table.columns if c.startswith("truth:")]
        truth = None
        if truth_cols:
            truth = table[truth_cols].rename(columns=lambda c: c.removeprefix("truth:"))
            truth.insert(0, "time_s", table["time_s"].to_numpy())
            table = table.drop(columns=truth_cols)
        try:
            return cls(table, meta, truth)
        except PumpfdiError as exc:
            raise InputError(f"{where(path)}: {exc}") from exc

    def to_csv(self, path: str | PathLike[str]) -> Path:
        """Write the measured table as CSV (SI units; metadata as ``# key: value`` header).

        Written atomically, as :meth:`to_parquet`.
        """
        path = Path(path)
        with atomic_output(path) as tmp, tmp.open("w", encoding="utf-8", newline="") as fh:
            fh.write(f"# pumpfdi: {json.dumps(self.meta, sort_keys=True)}\n")
            self.data.to_csv(fh, index=False, float_format="%.10g")
        return path

    def save(self, path: str | PathLike[str]) -> Path:
        """Write to ``.parquet`` or ``.csv`` by the file's extension."""
        suffix = Path(path).suffix.lower()
        if suffix == ".parquet":
            return self.to_parquet(path)
        if suffix == ".csv":
            return self.to_csv(path)
        raise PumpfdiError(f"{where(path)}: unknown run format {suffix!r} (use .parquet or .csv)")


class RunParquetWriter:
    """A Run written to Parquet block by block (the layout :meth:`Run.read_parquet` reads).

    For outputs too large to hold (the streamed replay): float64 columns ``time_s`` first,
    one row group per :meth:`write` call, and the metadata (only known at the end) as the
    footer's key-value metadata under ``pumpfdi``; the Arrow schema is not stored, so readers
    take the footer's metadata as the schema metadata, as for :meth:`Run.to_parquet`.

    Parameters
    ----------
    path : str or path
        The file to fill (a temporary file of :func:`pumpfdi.atomic.atomic_output`).
    channels : list of str
        Canonical channels after ``time_s``.
    """

    def __init__(self, path: str | PathLike[str], channels: list[str]) -> None:
        import pyarrow.parquet as pq

        self.path = Path(path)
        self.channels = list(channels)
        self._writer: Any = pq.ParquetWriter(self.path, self._schema(self.channels),
                                             store_schema=False)  # fmt: skip

    @staticmethod
    def _schema(channels: list[str]) -> Any:
        import pyarrow as pa

        return pa.schema([(n, pa.float64()) for n in ["time_s", *channels]])

    def write(self, block: np.ndarray) -> None:
        """Append rows: ``block[:, 0]`` is ``time_s``, then one column per channel."""
        import pyarrow as pa

        table = pa.Table.from_arrays(
            [pa.array(block[:, k]) for k in range(block.shape[1])],
            schema=self._schema(self.channels),
        )
        self._writer.write_table(table)

    def close(self, meta: dict[str, Any], keep: list[str] | None = None) -> Path:
        """Finish with the metadata; only the channels in ``keep`` (default all) remain."""
        import os

        import pyarrow.parquet as pq

        text = json.dumps(_jsonable(meta), sort_keys=True)
        if keep is None or keep == self.channels:
            self._writer.add_key_value_metadata({_META_KEY.decode(): text})
            self._writer.close()
            return self.path
        self._writer.close()  # rare: drop columns that never had data, group by group
        names = ["time_s", *keep]
        src = pq.ParquetFile(self.path)
        again = self.path.with_name(self.path.name + ".cols")
        try:
            w = pq.ParquetWriter(again, self._schema(keep), store_schema=False)
            for g in range(src.num_row_groups):
                w.write_table(src.read_row_group(g, columns=names))
            w.add_key_value_metadata({_META_KEY.decode(): text})
            w.close()
            src.close()
            os.replace(again, self.path)
        finally:
            again.unlink(missing_ok=True)
        return self.path

    def abort(self) -> None:
        """Close without finishing (the caller discards the file)."""
        try:
            self._writer.close()
        except Exception:  # a broken writer: the file is discarded anyway
            return


def _check_table(df: pd.DataFrame, what: str) -> None:
    """Raise unless ``df`` has a finite, strictly increasing ``time_s`` and canonical columns."""
    if not isinstance(df, pd.DataFrame):
        raise PumpfdiError(f"{what}: data must be a pandas DataFrame, got {type(df).__name__}")
    if "time_s" not in df.columns:
        raise PumpfdiError(f"{what}: no time_s column")
    bad = [c for c in df.columns if not is_channel(str(c))]
    if bad:
        raise PumpfdiError(f"{what}: non-canonical channel(s) {', '.join(map(str, bad))}")
    t = df["time_s"].to_numpy(dtype=np.float64)
    if t.size and not np.all(np.isfinite(t)):
        raise PumpfdiError(f"{what}: time_s holds NaN or inf")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise PumpfdiError(f"{what}: time_s is not strictly increasing")
