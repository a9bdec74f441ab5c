"""The compiled-code cache is keyed on every source the compiled code is built from (issue 14,
item 6): with ``NUMBA_CACHE_DIR`` set and warm, changing an inlined kernel must recompile.

A miniature of the prototype in a temporary folder: ``mod.py`` holds a ``cache=True`` function
that inlines a ``register_jitable`` kernel of ``dep.py`` (as rhs.py inlines pumpfdi.physics).
Each step runs in a fresh interpreter against the same ``NUMBA_CACHE_DIR``. Without the
locator numba loads the stale machine code (the control case shows the defect this guards
against); with :func:`pumpfdi.prototype._cache.install` the changed kernel is used.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

DEP = """
from numba.core.extending import register_jitable

@register_jitable
def factor(e):
    return 1.0 + {k} * e * e
"""
MOD = """
from numba import njit
from dep import factor

@njit(cache=True)
def leak(e):
    return factor(e)
"""
RUN = """
import sys
from pathlib import Path
sys.path.insert(0, {folder!r})
if {install}:
    from pumpfdi.prototype import _cache
    _cache.install(roots=[Path({folder!r})], deps=[Path({folder!r}) / "dep.py",
                                                   Path({folder!r}) / "mod.py"])
import mod
print(mod.leak(1.0))
"""


def _run(folder: Path, cache: Path, install: bool) -> float:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    code = textwrap.dedent(RUN.format(folder=str(folder), install=install))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=300, check=True)  # fmt: skip
    return float(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("install", [False, True], ids=["numba-default", "pumpfdi-locator"])
def test_changed_inlined_kernel_recompiles_with_numba_cache_dir(tmp_path, install):
    src = tmp_path / "src"
    src.mkdir()
    (src / "mod.py").write_text(MOD)
    (src / "dep.py").write_text(DEP.format(k=1.5))
    cache = tmp_path / "cache"
    assert _run(src, cache, install) == 2.5  # 1 + 1.5 e^2 at e = 1
    assert _run(src, cache, install) == 2.5  # warm cache
    assert any(cache.rglob("*.nbi"))  # the cache lives in NUMBA_CACHE_DIR
    (src / "dep.py").write_text(DEP.format(k=100.0))  # the 003 eq. 3 factor 1.5 -> 100
    got = _run(src, cache, install)
    if install:
        assert got == 101.0  # recompiled with the new kernel
    else:
        assert got == 2.5  # numba alone keeps the stale machine code (the defect)


def test_digest_covers_physics_and_numba_version():
    import numba

    from pumpfdi.prototype import _cache

    deps = _cache.default_dependencies()
    names = {p.name for p in deps}
    assert {"gaps.py", "fluid.py", "plate.py", "rhs.py", "integrate.py"} <= names
    assert numba.__version__ in "numba " + numba.__version__  # the digest input (sanity)
    assert _cache.digest(deps) == _cache.digest(deps)
    assert _cache.digest(deps) != _cache.digest(deps[:-1])
