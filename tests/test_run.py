"""The Run built from arrays (``Run.from_columns``, the simulator's) behaves as the Run built
from pandas tables: same tables, channels, errors, windows and byte-identical files.

``from_columns`` exists so that ``pumpfdi simulate`` does not import pandas (0.3-0.4 s of CPU,
benchmarks/RESULTS.md "CLI start-up"); these tests hold it to the DataFrame Run's behaviour.
"""

from __future__ import annotations

import copy
import json
import pickle
import subprocess
import sys
from dataclasses import FrozenInstanceError
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pumpfdi.errors import PumpfdiError
from pumpfdi.run import Run

META = {"source": "simulation", "seed": 3, "nested": {"a": [1.0, 2.0]}}


def _columns(n: int = 50) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    rng = np.random.default_rng(0)
    t = np.arange(n) / 1000.0
    truth = {
        "time_s": t,
        "shaft_angle_rad": np.mod(900.0 * t, 2 * np.pi),
        "p_a_pa": 150e5 + 1e5 * np.sin(2 * np.pi * 1200 * t),
        "q_a_m3_s": np.full(n, 4e-4),
        "p_chamber_0_pa": 1e5 + 149e5 * (np.sin(900 * t) > 0),
    }
    data = {k: (v if k == "time_s" else v + rng.normal(0, 1e-3 * np.abs(v).max(), n))
            for k, v in truth.items()}  # fmt: skip
    return data, truth


def _pair(with_truth: bool = True) -> tuple[Run, Run]:
    data, truth = _columns()
    lazy = Run.from_columns(data, META, truth if with_truth else None)
    frames = Run(pd.DataFrame(data), META, pd.DataFrame(truth) if with_truth else None)
    return lazy, frames


def test_tables_and_accessors_equal_the_dataframe_run() -> None:
    lazy, frames = _pair()
    assert lazy.channels == frames.channels == ["shaft_angle_rad", "p_a_pa", "q_a_m3_s",
                                                "p_chamber_0_pa"]  # fmt: skip
    assert lazy.has_truth and frames.has_truth
    for ch in ["time_s", *frames.channels]:
        a, b = lazy[ch], frames[ch]
        assert a.dtype == b.dtype == np.float64 and np.array_equal(a, b)
        assert not a.flags.writeable and not b.flags.writeable  # a Run is immutable
        assert np.array_equal(lazy.truth_channel(ch), frames.truth_channel(ch))
    assert np.array_equal(lazy.time_s, frames.time_s)
    assert lazy.duration_s == frames.duration_s == pytest.approx(0.049, rel=1e-12)
    assert lazy.sample_rate_hz == frames.sample_rate_hz
    assert lazy.meta == frames.meta and "pumpfdi_version" in lazy.meta
    w1, w2 = lazy.window(0.010, 0.020), frames.window(0.010, 0.020)
    assert w1.channels == w2.channels and len(w1.time_s) == 11  # 10..20 ms at 1 kHz
    # the tables themselves, built on first use, equal the ones the DataFrame Run holds
    pd.testing.assert_frame_equal(lazy.data, frames.data, check_exact=True)
    assert lazy.truth is not None and frames.truth is not None
    pd.testing.assert_frame_equal(lazy.truth, frames.truth, check_exact=True)
    pd.testing.assert_frame_equal(w1.data, w2.data, check_exact=True)
    assert w1.truth is not None and w2.truth is not None
    pd.testing.assert_frame_equal(w1.truth, w2.truth, check_exact=True)
    assert repr(lazy) == repr(frames)
    # after the table is built the accessors read it: same values
    assert np.array_equal(lazy["p_a_pa"], frames["p_a_pa"])


def test_from_columns_copies_unless_told_not_to() -> None:
    data, _ = _columns()
    run = Run.from_columns(data)
    data["p_a_pa"][0] = -1.0
    assert run["p_a_pa"][0] != -1.0
    owned = {k: v.copy() for k, v in data.items()}
    handed = Run.from_columns(owned, copy=False)
    assert np.shares_memory(handed["p_a_pa"], owned["p_a_pa"])
    assert Run.from_columns({"time_s": [0, 1], "p_a_pa": [1, 2]})["p_a_pa"].dtype == np.float64


def test_no_truth() -> None:
    lazy, frames = _pair(with_truth=False)
    assert lazy.truth is None and frames.truth is None
    assert not lazy.has_truth
    with pytest.raises(PumpfdiError, match="no truth table"):
        lazy.truth_channel("p_a_pa")


@pytest.mark.parametrize(
    ("columns", "message"),
    [
        ({"p_a_pa": [1.0, 2.0]}, "run: no time_s column"),
        ({"time_s": [0.0, 1.0], "flow_lpm": [1.0, 2.0]}, "non-canonical channel"),
        ({"time_s": [0.0, 0.0], "p_a_pa": [1.0, 2.0]}, "not strictly increasing"),
        ({"time_s": [0.0, np.nan], "p_a_pa": [1.0, 2.0]}, "NaN or inf"),
    ],
)
def test_bad_columns_give_the_dataframe_runs_error(columns: dict[str, list[float]],
                                                   message: str) -> None:  # fmt: skip
    with pytest.raises(PumpfdiError, match=message) as lazy:
        Run.from_columns(columns)
    with pytest.raises(PumpfdiError, match=message) as frames:
        Run(pd.DataFrame(columns))
    assert str(lazy.value) == str(frames.value)


def test_bad_shapes_are_one_line_errors() -> None:
    with pytest.raises(PumpfdiError, match="p_a_pa: 3 values, the others 2"):
        Run.from_columns({"time_s": [0.0, 1.0], "p_a_pa": [1.0, 2.0, 3.0]})
    with pytest.raises(PumpfdiError, match="2-D, must be 1-D"):
        Run.from_columns({"time_s": [0.0, 1.0], "p_a_pa": [[1.0], [2.0]]})
    with pytest.raises(PumpfdiError, match="not numbers"):
        Run.from_columns({"time_s": [0.0, 1.0], "p_a_pa": ["a", "b"]})
    with pytest.raises(PumpfdiError, match="run truth: length differs"):
        Run.from_columns({"time_s": [0.0, 1.0]}, truth={"time_s": [0.0, 1.0, 2.0]})
    with pytest.raises(PumpfdiError, match="no channel 'p_b_pa'"):
        Run.from_columns({"time_s": [0.0, 1.0]})["p_b_pa"]


def test_frozen_and_picklable() -> None:
    lazy, _ = _pair()
    with pytest.raises(FrozenInstanceError):
        lazy.meta = {}
    for run in (lazy, pickle.loads(pickle.dumps(lazy)), copy.deepcopy(lazy)):
        assert np.array_equal(run["p_a_pa"], lazy["p_a_pa"])
    _ = lazy.data  # built: pickles its table
    again = pickle.loads(pickle.dumps(lazy))
    pd.testing.assert_frame_equal(again.data, lazy.data, check_exact=True)


@pytest.mark.parametrize("with_truth", [True, False])
def test_parquet_and_csv_files_are_byte_identical(tmp_path: Path, with_truth: bool) -> None:
    # the array path writes what pyarrow.Table.from_pandas (the DataFrame path) writes: same
    # schema, pandas metadata, pumpfdi metadata and data pages
    lazy, frames = _pair(with_truth)
    for ext in ("parquet", "csv"):
        a = lazy.save(tmp_path / f"lazy.{ext}").read_bytes()
        b = frames.save(tmp_path / f"frames.{ext}").read_bytes()
        assert a == b, ext
    back = Run.read_parquet(tmp_path / "lazy.parquet")
    pd.testing.assert_frame_equal(back.data, frames.data, check_exact=True)
    assert back.meta == json.loads(json.dumps(frames.meta))


def test_array_run_and_its_parquet_need_no_pandas(tmp_path: Path) -> None:
    out = tmp_path / "run.parquet"
    code = (
        "import sys\n"
        "import numpy as np\n"
        "from pumpfdi.run import Run\n"
        "t = np.arange(10) / 10.0\n"
        "run = Run.from_columns({'time_s': t, 'p_a_pa': t + 1}, {'source': 'x'},"
        " {'time_s': t, 'p_a_pa': t})\n"
        "run.channels, run['p_a_pa'], run.truth_channel('p_a_pa'), run.window(0.2, 0.5)\n"
        f"run.to_parquet({str(out)!r})\n"
        "print('pandas' in sys.modules)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=300)  # fmt: skip
    assert res.stdout.strip() == "False"
    assert Run.read_parquet(out).truth is not None
