"""Start-up hygiene: ``import pumpfdi`` and the CLI import only what the command needs.

Behaviour, not timing (the times are in benchmarks/bench_startup.py and RESULTS.md): each check
runs in a fresh interpreter and lists ``sys.modules`` afterwards. A heavy library imported at
module level somewhere on these paths (e.g. ``import pandas`` back at the top of
``pumpfdi/__init__.py``, or a command module importing its back end at the top) fails here.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from pumpfdi.cli import COMMANDS, build_parser, chosen_command

#: Libraries that cost 0.05-0.5 s of CPU each to import (benchmarks/RESULTS.md "CLI start-up")
#: and that neither ``import pumpfdi`` nor ``pumpfdi --help`` needs.
HEAVY = (
    "pandas", "pyarrow", "numba", "llvmlite", "scipy", "pydantic", "sklearn", "matplotlib",
    "fastapi", "uvicorn", "sqlalchemy", "asammdf", "cantools", "can", "mcap", "dask",
    "distributed", "filterpy", "pint", "tqdm",
)  # fmt: skip

_ARGTYPES = "pumpfdi.commands._argtypes"  # the shared option converters

_PROBE = """
import json, sys
{code}
mods = sorted(sys.modules)
print(json.dumps(mods))
"""


def _modules(code: str) -> set[str]:
    """Module names loaded in a fresh interpreter after running ``code``."""
    out = subprocess.run([sys.executable, "-c", _PROBE.format(code=code)], capture_output=True,
                         text=True, timeout=600, check=True)  # fmt: skip
    return set(json.loads(out.stdout.strip().splitlines()[-1]))


def _heavy(mods: set[str]) -> list[str]:
    return sorted({m.split(".")[0] for m in mods} & set(HEAVY))


def test_import_pumpfdi_loads_no_heavy_library() -> None:
    mods = _modules("import pumpfdi")
    assert _heavy(mods) == []
    assert "pumpfdi.run" not in mods and "pumpfdi.prototype" not in mods


def test_public_api_still_resolves_lazily() -> None:
    # every name of __all__ resolves (module __getattr__), and Run brings pandas only when asked
    mods = _modules(
        "import pumpfdi\n"
        "missing = [n for n in pumpfdi.__all__ if not hasattr(pumpfdi, n)]\n"
        "assert not missing, missing\n"
        "assert pumpfdi.Run.__module__ == 'pumpfdi.run'\n"
        "assert isinstance(pumpfdi.__version__, str) and pumpfdi.__version__\n"
    )
    assert "pandas" in mods  # resolving Run (and the rest) did load what they need


def test_help_loads_no_heavy_library_and_every_verb() -> None:
    code = (
        "from pumpfdi.cli import main\n"
        "import contextlib, io\n"
        "buf = io.StringIO()\n"
        "with contextlib.redirect_stdout(buf):\n"
        "    assert main(['--help']) == 0\n"
        f"assert all(v in buf.getvalue() for v in {COMMANDS!r})\n"
    )
    mods = _modules(code)
    assert _heavy(mods) == []
    assert {f"pumpfdi.commands.{v}" for v in COMMANDS} <= mods  # --help lists them all


def test_verb_help_imports_only_that_verb() -> None:
    code = (
        "from pumpfdi.cli import main\n"
        "import contextlib, io\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert main(['simulate', '--help']) == 0\n"
    )
    mods = _modules(code)
    assert _heavy(mods) == []
    commands = {m for m in mods if m.startswith("pumpfdi.commands.")} - {_ARGTYPES}
    assert commands == {"pumpfdi.commands.simulate"}


def test_chosen_command() -> None:
    assert chosen_command(["simulate", "--duration-s", "0.1"]) == "simulate"
    assert chosen_command(["--debug", "diagnose", "x.parquet"]) == "diagnose"
    assert chosen_command([]) is None
    assert chosen_command(["--version"]) is None
    assert chosen_command(["-h", "simulate"]) is None  # the full help lists every verb
    assert chosen_command(["--he", "simulate"]) is None  # argparse's abbreviation of --help
    assert chosen_command(["simulat"]) is None  # a typo gets argparse's list of verbs


def test_parser_for_one_verb_parses_like_the_full_one() -> None:
    argv = ["simulate", "--duration-s", "0.1", "--quiet", "--set", "leakage.plate_film_um=17"]
    one = vars(build_parser(argv).parse_args(argv))
    full = vars(build_parser().parse_args(argv))
    one.pop("handler")
    full.pop("handler")
    assert one == full


def test_version_option(capsys: pytest.CaptureFixture[str]) -> None:
    from pumpfdi._version import __version__
    from pumpfdi.cli import main

    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"pumpfdi {__version__}"


@pytest.mark.slow
def test_simulate_command_loads_only_what_it_needs() -> None:
    # the run itself: numba and pydantic are needed; pandas and pyarrow are not (the Run keeps
    # the simulated channels as arrays until a table is asked for: 0.3-0.4 s of CPU), nor
    # scipy.linalg (numba's BLAS probe: the last test), nor scipy.signal (0.7 s; the
    # anti-aliasing filter is pumpfdi.analysis.decimate), nor any other verb's back end
    code = (
        "from pumpfdi.cli import main\n"
        "assert main(['simulate', '--duration-s', '0.002', '--quiet']) == 0\n"
    )
    mods = _modules(code)
    assert {"numba", "pydantic", "pumpfdi.prototype.integrate", "pumpfdi.run"} <= mods
    unneeded = {
        "pandas", "pyarrow", "scipy.linalg", "scipy.signal", "scipy.stats", "scipy.integrate",
        "sklearn", "matplotlib", "fastapi", "sqlalchemy", "asammdf", "cantools", "dask",
        "pumpfdi.signatures", "pumpfdi.diagnosis", "pumpfdi.vibro", "pumpfdi.replay",
        "pumpfdi.service",
    }  # fmt: skip
    assert sorted(unneeded & mods) == []
    commands = {m for m in mods if m.startswith("pumpfdi.commands.")} - {_ARGTYPES}
    assert commands == {"pumpfdi.commands.simulate"}


@pytest.mark.slow
def test_simulate_to_parquet_and_summary_need_no_pandas(tmp_path: Path) -> None:
    # the usual command: the summary line and the Parquet file (written through pyarrow from
    # the arrays, byte-identical to the pandas path: tests/test_run.py); a CSV needs pandas
    out = tmp_path / "run.parquet"
    code = (
        "from pumpfdi.cli import main\n"
        "import contextlib, io\n"
        "buf = io.StringIO()\n"
        "with contextlib.redirect_stdout(buf):\n"
        f"    assert main(['simulate', '--duration-s', '0.002', '--out', {str(out)!r}]) == 0\n"
        "assert 'mean p_a' in buf.getvalue(), buf.getvalue()\n"
    )
    mods = _modules(code)
    assert "pyarrow.parquet" in mods
    assert "pandas" not in mods
    from pumpfdi.run import Run

    assert Run.read_parquet(out).channels[:2] == ["shaft_angle_rad", "shaft_speed_rad_s"]


@pytest.mark.slow
def test_simulate_initialises_numba_without_scipy_linalg() -> None:
    # numba's first dispatch probes BLAS through scipy.linalg.cython_blas; the command loads
    # that extension module alone (pumpfdi.prototype._numba_start), so the scipy.linalg
    # package (0.15-0.4 s) is not imported. Guards the numba behaviour this relies on: numba
    # still finds BLAS (its private flag, read here only), and scipy.linalg and BLAS/LAPACK
    # numba code compiled afterwards in the same process give numpy's results.
    code = (
        "import sys\n"
        "from pumpfdi.cli import main\n"
        "assert main(['simulate', '--duration-s', '0.002', '--quiet']) == 0\n"
        "import numba.np.arraymath\n"
        "assert numba.np.arraymath._HAVE_BLAS is True\n"
        "assert 'scipy.linalg.cython_blas' in sys.modules, 'numba no longer probes BLAS?'\n"
        "assert 'scipy.linalg' not in sys.modules, sorted(m for m in sys.modules if 'scipy' in m)\n"
        "import numpy as np\n"
        "import scipy.linalg\n"
        "from numba import njit\n"
        "from scipy.linalg import cython_blas\n"
        "assert cython_blas is sys.modules['scipy.linalg.cython_blas']\n"
        "a = np.array([[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]])\n"
        "b = np.array([[1.0, 2.0, 3.0], [0.0, 1.0, 4.0], [5.0, 6.0, 0.0]])\n"
        "f = njit(lambda a, b: (np.dot(a, b), np.correlate(a[0], b[0], 'full'),"
        " np.linalg.solve(a, b)))\n"
        "d, c, x = f(a, b)\n"  # same sums by other BLAS calls: rounding-level agreement
        "assert np.allclose(d, a @ b, rtol=1e-14, atol=0)\n"
        "assert np.allclose(c, np.correlate(a[0], b[0], 'full'), rtol=1e-14, atol=0)\n"
        "assert np.allclose(x, scipy.linalg.solve(a, b), rtol=1e-12, atol=0)\n"
    )
    mods = _modules(code)
    assert "scipy.linalg" in mods  # imported at the end by the check itself
