"""Measured accelerometer files as Runs (``pumpfdi vibro indicators FILE``).

A CSV or Parquet table of acceleration at any sample rate becomes a Run the vibration
indicators read exactly as they read a simulated one:

* time: a ``time_s`` column, or ``sample_rate_hz`` given (samples assumed uniform);
* acceleration: canonical ``accel_{point}_{axis}_m_s2`` columns; failing those, every other
  numeric column is taken as an acceleration in m/s2 and named ``accel_{name}_x_m_s2``
  (the mapping is recorded in ``run.meta["columns"]``);
* speed: a ``shaft_speed_rad_s`` or ``shaft_angle_rad`` column, a ``speed_rpm`` column
  (converted), or a constant ``speed_rad_s`` given.
"""

from __future__ import annotations

import math
import re
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pumpfdi.errors import ConfigError, InputError, where
from pumpfdi.run import Run, is_channel
from pumpfdi.units import to_si
from pumpfdi.vibro.bearings import BearingGeometry, bearing

_SPEED_COLS = ("shaft_speed_rad_s", "shaft_angle_rad")


def _read(path: Path) -> pd.DataFrame:
    if not path.is_file():
        raise InputError(f"{where(path)}: not a file")
    suffix = path.suffix.lower()
    try:
        if suffix == ".parquet":
            return pd.read_parquet(path)
        if suffix in (".csv", ".txt"):
            return pd.read_csv(path, comment="#")
    except Exception as exc:  # pandas/pyarrow raise many types for a damaged file
        raise InputError(f"{where(path)}: cannot read ({str(exc).splitlines()[0]})") from exc
    raise InputError(f"{where(path)}: unknown table format {suffix!r} (use .csv or .parquet)")


def read_accel_table(
    path: str | PathLike[str],
    *,
    sample_rate_hz: float | None = None,
    speed_rad_s: float | None = None,
    n_pistons: int | None = None,
) -> Run:
    """Read a measured acceleration table into a Run.

    Parameters
    ----------
    path : str or path
        ``.csv`` or ``.parquet`` file.
    sample_rate_hz : float or None
        Sample rate when the file has no ``time_s`` column. [Hz]
    speed_rad_s : float or None
        Constant shaft speed when the file has no speed or angle column. [rad/s]
    n_pistons : int or None
        Piston count stored in the metadata (order ``k`` of the indicators). [-]

    Returns
    -------
    Run
        ``source = "measured"``.

    Raises
    ------
    InputError, ConfigError
        Unreadable file, no time base, no speed, no acceleration column (one line each).
    """
    p = Path(path)
    df = _read(p)
    if df.empty:
        raise InputError(f"{where(p)}: the table has no rows")
    cols: dict[str, Any] = {}
    if "time_s" in df.columns:
        t = pd.to_numeric(df["time_s"], errors="coerce").to_numpy(dtype=np.float64)
    elif sample_rate_hz is not None and sample_rate_hz > 0:
        t = np.arange(len(df)) / float(sample_rate_hz)
    else:
        raise ConfigError(f"{where(p)}: no time_s column: give the sample rate (--fs HZ)")
    cols["time_s"] = t
    mapping: dict[str, str] = {}
    if "speed_rpm" in df.columns:
        cols["shaft_speed_rad_s"] = np.asarray(to_si(df["speed_rpm"].to_numpy(float), "rpm"))
        mapping["speed_rpm"] = "shaft_speed_rad_s"
    for c in _SPEED_COLS:
        if c in df.columns:
            cols[c] = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=np.float64)
    if not any(c in cols for c in _SPEED_COLS):
        if speed_rad_s is None or not math.isfinite(speed_rad_s) or speed_rad_s == 0.0:
            raise ConfigError(
                f"{where(p)}: no shaft_speed_rad_s, shaft_angle_rad or speed_rpm column: give "
                "the constant speed (--speed-rpm N)"
            )
        cols["shaft_speed_rad_s"] = np.full(t.size, float(speed_rad_s))
    accel = [c for c in df.columns if str(c).startswith("accel_") and is_channel(str(c))]
    skip = {"time_s", "speed_rpm", *_SPEED_COLS}
    if not accel:
        for c in df.columns:
            if c in skip or not pd.api.types.is_numeric_dtype(df[c]):
                continue
            name = re.sub(r"[^a-z0-9]", "", str(c).lower()) or "ch"
            new = f"accel_{name}_x_m_s2"
            while new in cols:
                new = new.replace("_x_m_s2", "0_x_m_s2")
            cols[new] = df[c].to_numpy(dtype=np.float64)
            mapping[str(c)] = new
    else:
        for c in accel:
            cols[str(c)] = pd.to_numeric(df[c], errors="coerce").to_numpy(dtype=np.float64)
    if not any(k.startswith("accel_") for k in cols):
        raise ConfigError(f"{where(p)}: no numeric acceleration column")
    dropped = [str(c) for c in df.columns if c not in skip and str(c) not in mapping
               and str(c) not in cols]  # fmt: skip
    if dropped:
        raise ConfigError(
            f"{where(p)}: column(s) {', '.join(dropped)} are neither canonical accel_* channels "
            "nor numeric (rename or remove them)"
        )
    meta: dict[str, Any] = {"source": "measured", "file": str(p), "columns": mapping}
    if n_pistons is not None:
        meta["n_pistons"] = int(n_pistons)
    try:
        return Run(pd.DataFrame(cols), meta)
    except Exception as exc:
        raise InputError(f"{where(p)}: {exc}") from exc


def with_bearing(run: Run, bearing_: str | BearingGeometry) -> Run:
    """The Run with a bearing's defect orders in its metadata (for the envelope indicators).

    Parameters
    ----------
    run : Run
        Any Run.
    bearing_ : str or BearingGeometry
        Catalogue designation (``"6205"``) or a geometry.

    Returns
    -------
    Run
        Same data, ``meta["bearing_*_order"]`` set.
    """
    geo = bearing(bearing_) if isinstance(bearing_, str) else bearing_
    return Run(run.data, {**run.meta, **geo.meta()}, run.truth)
