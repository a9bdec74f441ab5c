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
import threading
from collections.abc import Mapping
from dataclasses import FrozenInstanceError
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Any, Final

import numpy as np
import numpy.typing as npt

from pumpfdi.atomic import atomic_output
from pumpfdi.errors import InputError, PumpfdiError, where

if TYPE_CHECKING:  # pandas is imported where a table is built (0.3-0.4 s of start-up)
    import pandas as pd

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
_BUILD_LOCK: Final = threading.Lock()  # one thread builds a Run's pandas table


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


class Run:
    """Canonical-channel time series plus metadata.

    Immutable, like a frozen dataclass of ``data``, ``meta`` and ``truth``. A Run made by
    :meth:`from_columns` (the simulator's) holds its channels as NumPy arrays and builds the
    pandas tables on first use of :attr:`data` or :attr:`truth`: reading channels
    (``run[name]``, :attr:`time_s`, :attr:`channels`), :meth:`window` and
    :meth:`to_parquet` do not import pandas (``pumpfdi simulate`` start-up,
    benchmarks/RESULTS.md "CLI start-up"); the tables and the written files are the same
    either way.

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

    meta: dict[str, Any]

    def __init__(
        self,
        data: pd.DataFrame,
        meta: Mapping[str, Any] | None = None,
        truth: pd.DataFrame | None = None,
    ) -> None:
        _check_table(data, "run")
        if truth is not None:
            _check_table(truth, "run truth")
            if len(truth) != len(data):
                raise PumpfdiError("run truth: length differs from the measured table")
        self._init(data, None, truth, None, meta)

    @classmethod
    def from_columns(
        cls,
        columns: Mapping[str, npt.ArrayLike],
        meta: Mapping[str, Any] | None = None,
        truth: Mapping[str, npt.ArrayLike] | None = None,
        *,
        copy: bool = True,
    ) -> Run:
        """A Run from one 1-D array per channel, its pandas tables built when first used.

        Parameters
        ----------
        columns : mapping
            Channel -> values (``time_s`` first, finite and strictly increasing), in SI units;
            stored as float64.
        meta : mapping or None
            As for :class:`Run`.
        truth : mapping or None
            Noise-free channels, same length.
        copy : bool
            Copy the arrays (default). ``False`` hands float64 arrays over to the Run: the
            caller must not change them afterwards.

        Returns
        -------
        Run
            Equal to ``Run(pandas.DataFrame(columns), meta, pandas.DataFrame(truth))``.

        Raises
        ------
        PumpfdiError
            As :class:`Run`, and for arrays that are not 1-D or differ in length.

        Examples
        --------
        >>> run = Run.from_columns({"time_s": [0.0, 0.1], "p_a_pa": [5e6, 5.1e6]})
        >>> run.channels, float(run["p_a_pa"][1])
        (['p_a_pa'], 5100000.0)
        """
        data = _column_table(columns, "run", copy)
        tcols = None if truth is None else _column_table(truth, "run truth", copy)
        if tcols is not None and len(tcols["time_s"]) != len(data["time_s"]):
            raise PumpfdiError("run truth: length differs from the measured table")
        run = cls.__new__(cls)
        run._init(None, data, None, tcols, meta)
        return run

    def _init(
        self,
        data: pd.DataFrame | None,
        columns: dict[str, np.ndarray] | None,
        truth: pd.DataFrame | None,
        truth_columns: dict[str, np.ndarray] | None,
        meta: Mapping[str, Any] | None,
    ) -> None:
        meta_d = dict(_jsonable(dict(meta or {})))
        meta_d.setdefault("pumpfdi_version", _pumpfdi_version())
        for name, value in (
            ("_data", data),
            ("_columns", columns),
            ("_truth", truth),
            ("_truth_columns", truth_columns),
            ("meta", meta_d),
        ):
            object.__setattr__(self, name, value)

    # ------------------------------------------------- the frozen-dataclass behaviour

    def __setattr__(self, name: str, value: Any) -> None:
        raise FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name: str) -> None:
        raise FrozenInstanceError(f"cannot delete field {name!r}")

    def __repr__(self) -> str:
        return f"Run(data={self.data!r}, meta={self.meta!r}, truth={self.truth!r})"

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        assert isinstance(other, Run)
        return bool((self.data, self.meta, self.truth) == (other.data, other.meta, other.truth))

    __hash__ = None  # type: ignore[assignment]  # mutable tables, as the dataclass was

    def __setstate__(self, state: dict[str, Any]) -> None:
        if "data" in state:  # pickled by the dataclass Run of pumpfdi <= 1.x
            state = {"_data": state["data"], "_columns": None, "_truth": state.get("truth"),
                     "_truth_columns": None, "meta": state["meta"]}  # fmt: skip
        self.__dict__.update(state)

    # ------------------------------------------------- the tables

    @property
    def data(self) -> pd.DataFrame:
        """The measured table: ``time_s`` and one column per channel (SI units)."""
        frame: pd.DataFrame | None = self.__dict__["_data"]
        if frame is None:
            frame = self._build("_data", "_columns")
        return frame

    @property
    def truth(self) -> pd.DataFrame | None:
        """Noise-free values of the same channels (simulated runs), or None."""
        frame: pd.DataFrame | None = self.__dict__["_truth"]
        if frame is None and self.__dict__["_truth_columns"] is not None:
            frame = self._build("_truth", "_truth_columns")
        return frame

    def _build(self, frame_key: str, columns_key: str) -> pd.DataFrame:
        """The pandas table of the columns (once; the columns are then dropped)."""
        import pandas as pd

        with _BUILD_LOCK:
            frame: pd.DataFrame | None = self.__dict__[frame_key]
            if frame is None:
                cols: dict[str, np.ndarray] = self.__dict__[columns_key]
                frame = pd.DataFrame(cols, columns=list(cols))  # copies: as simulate() did
                object.__setattr__(self, frame_key, frame)
                object.__setattr__(self, columns_key, None)
        return frame

    def _column(self, channel: str) -> np.ndarray | None:
        """One measured channel as a read-only float64 view while the Run is unbuilt."""
        cols: dict[str, np.ndarray] | None = self.__dict__["_columns"]
        if cols is None:
            return None
        if channel not in cols:
            raise PumpfdiError(f"run has no channel {channel!r} (has: {', '.join(cols)})")
        view = cols[channel].view()
        view.flags.writeable = False
        return view

    @property
    def channels(self) -> list[str]:
        """Channel names other than ``time_s``."""
        cols: dict[str, np.ndarray] | None = self.__dict__["_columns"]
        names = list(cols) if cols is not None else list(self.data.columns)
        return [c for c in names if c != "time_s"]

    @property
    def time_s(self) -> np.ndarray:
        """Time stamps. [s]"""
        col = self._column("time_s")
        return col if col is not None else self.data["time_s"].to_numpy(dtype=np.float64)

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
        col = self._column(channel)
        if col is not None:
            return col
        if channel not in self.data.columns:
            raise PumpfdiError(
                f"run has no channel {channel!r} (has: {', '.join(map(str, self.data.columns))})"
            )
        return self.data[channel].to_numpy(dtype=np.float64)

    @property
    def has_truth(self) -> bool:
        """Whether the run has a noise-free table (:attr:`truth` is not None)."""
        return self.__dict__["_truth"] is not None or self.__dict__["_truth_columns"] is not None

    def truth_channel(self, channel: str) -> np.ndarray:
        """One noise-free channel as a float array in SI units (as ``run[channel]`` measured).

        Raises
        ------
        PumpfdiError
            The run has no truth table, or the truth has no such channel.
        """
        tcols: dict[str, np.ndarray] | None = self.__dict__["_truth_columns"]
        if tcols is not None:
            if channel not in tcols:
                names = ", ".join(tcols)
                raise PumpfdiError(f"run truth has no channel {channel!r} (has: {names})")
            view = tcols[channel].view()
            view.flags.writeable = False
            return view
        truth = self.truth
        if truth is None:
            raise PumpfdiError("run has no truth table (a replayed or measured run)")
        if channel not in truth.columns:
            names = ", ".join(map(str, truth.columns))
            raise PumpfdiError(f"run truth has no channel {channel!r} (has: {names})")
        return truth[channel].to_numpy(dtype=np.float64)

    def window(self, t0_s: float, t1_s: float) -> Run:
        """The part of the run with ``t0_s <= time_s <= t1_s`` (metadata kept)."""
        cols: dict[str, np.ndarray] | None = self.__dict__["_columns"]
        if cols is not None and self.__dict__["_truth"] is None:
            t = cols["time_s"]
            keep = (t >= t0_s) & (t <= t1_s)
            tcols: dict[str, np.ndarray] | None = self.__dict__["_truth_columns"]
            truth_w = None if tcols is None else {k: v[keep] for k, v in tcols.items()}
            part = {k: v[keep] for k, v in cols.items()}
            return Run.from_columns(part, dict(self.meta), truth_w, copy=False)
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
        cols: dict[str, np.ndarray] | None = self.__dict__["_columns"]
        if cols is not None and self.__dict__["_truth"] is None:
            arrow = _arrow_table(cols, self.__dict__["_truth_columns"])  # no pandas needed
        else:
            import pandas as pd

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
    import pandas as pd

    if not isinstance(df, pd.DataFrame):
        raise PumpfdiError(f"{what}: data must be a pandas DataFrame, got {type(df).__name__}")
    if "time_s" not in df.columns:
        raise PumpfdiError(f"{what}: no time_s column")
    _check_names(list(df.columns), what)
    _check_time(df["time_s"].to_numpy(dtype=np.float64), what)


def _check_names(names: list[Any], what: str) -> None:
    bad = [c for c in names if not is_channel(str(c))]
    if bad:
        raise PumpfdiError(f"{what}: non-canonical channel(s) {', '.join(map(str, bad))}")


def _check_time(t: np.ndarray, what: str) -> None:
    if t.size and not np.all(np.isfinite(t)):
        raise PumpfdiError(f"{what}: time_s holds NaN or inf")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise PumpfdiError(f"{what}: time_s is not strictly increasing")


def _column_table(
    columns: Mapping[str, npt.ArrayLike], what: str, copy: bool
) -> dict[str, np.ndarray]:
    """Checked float64 1-D columns of :meth:`Run.from_columns` (the checks of ``_check_table``)."""
    if not isinstance(columns, Mapping):
        raise PumpfdiError(f"{what}: columns must be a mapping, got {type(columns).__name__}")
    if "time_s" not in columns:
        raise PumpfdiError(f"{what}: no time_s column")
    _check_names(list(columns), what)
    out: dict[str, np.ndarray] = {}
    n = -1
    for name, values in columns.items():
        try:
            arr = np.array(values, dtype=np.float64, copy=True if copy else None)
        except (TypeError, ValueError) as exc:
            raise PumpfdiError(f"{what}: channel {name}: not numbers ({exc})") from None
        if arr.ndim != 1:
            raise PumpfdiError(f"{what}: channel {name}: {arr.ndim}-D, must be 1-D")
        if n >= 0 and arr.size != n:
            raise PumpfdiError(f"{what}: channel {name}: {arr.size} values, the others {n}")
        n = arr.size
        out[str(name)] = np.ascontiguousarray(arr)
    _check_time(out["time_s"], what)
    return out


def _arrow_table(columns: dict[str, np.ndarray], truth: dict[str, np.ndarray] | None) -> Any:
    """The Arrow table ``pyarrow.Table.from_pandas`` makes of the Run's table (same schema and
    pandas metadata: the written file is byte-identical, ``tests/test_run.py``), from the
    columns, without importing pandas."""
    import importlib.metadata

    import pyarrow as pa

    names = list(columns)
    arrays = list(columns.values())
    if truth is not None:
        extra = [k for k in truth if k != "time_s"]
        names += [f"truth:{k}" for k in extra]
        arrays += [truth[k] for k in extra]
    pandas_meta = {
        "index_columns": [],
        "column_indexes": [],
        "columns": [
            {"name": n, "field_name": n, "pandas_type": "float64", "numpy_type": "float64",
             "metadata": None}
            for n in names
        ],
        "attributes": {},
        "creator": {"library": "pyarrow", "version": pa.__version__},
        "pandas_version": importlib.metadata.version("pandas"),
    }  # fmt: skip
    # Array.from_buffers over the float64 data (zero copy): pa.array() would import pandas
    # to check for pandas objects (tests/test_startup.py guards this)
    columns_arrow = [pa.Array.from_buffers(pa.float64(), a.size, [None, pa.py_buffer(a)])
                     for a in arrays]  # fmt: skip
    return pa.Table.from_arrays(
        columns_arrow, names=names, metadata={b"pandas": json.dumps(pandas_meta).encode()}
    )


def _pumpfdi_version() -> str:
    from pumpfdi._version import __version__

    return __version__
