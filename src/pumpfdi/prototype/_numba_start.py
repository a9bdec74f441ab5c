"""numba's first dispatch without importing the whole of ``scipy.linalg`` (CLI start-up).

numba initialises its CPU target on the first call of any compiled function, cached or not.
One module it imports then, ``numba.np.arraymath``, probes for BLAS by importing
``scipy.linalg.cython_blas`` (``numba.np.linalg.ensure_blas``; the answer only selects BLAS
for ``np.correlate``/``np.convolve`` in code compiled later). Importing that submodule runs
the ``scipy.linalg`` package first: all of ``scipy.linalg`` and SciPy's array-API layer, which
touches every lazily loaded NumPy submodule (``numpy.f2py``, ``numpy.testing``,
``numpy.ma``): 0.15-0.4 s of CPU in a ``pumpfdi simulate`` whose compiled code uses no BLAS
(benchmarks/RESULTS.md "CLI start-up").

:func:`load_cython_blas` loads the same extension module by itself (it imports nothing,
3-7 ms) and registers it in ``sys.modules`` under its full name, where numba's probe finds
it: numba sees BLAS as with the full import (same module, same LP64/ILP64 check against
``scipy.__config__``), and a later ``import scipy.linalg`` imports the package as usual and
uses the registered module (``from scipy.linalg import cython_blas`` works; the attribute
``scipy.linalg.cython_blas`` of the package is not set). ``tests/test_startup.py`` checks
that numba still finds BLAS, that ``scipy.linalg`` stays unimported by ``pumpfdi simulate``,
and that ``scipy.linalg`` and BLAS-using numba code work afterwards in the same process.
Used by the ``simulate`` command only (a library import does not change ``sys.modules`` for
the caller).
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import sys

_NAME = "scipy.linalg.cython_blas"


def load_cython_blas() -> bool:
    """Register ``scipy.linalg.cython_blas`` without importing ``scipy.linalg``.

    Returns
    -------
    bool
        True if the module was loaded here; False if it or numba's target was already loaded,
        or SciPy's file was not found (numba then imports ``scipy.linalg`` as usual).
    """
    if _NAME in sys.modules or "scipy.linalg" in sys.modules or "numba.np.arraymath" in sys.modules:
        return False
    try:
        scipy_spec = importlib.util.find_spec("scipy")
        places = list(scipy_spec.submodule_search_locations or []) if scipy_spec else []
        spec = importlib.machinery.PathFinder.find_spec(_NAME, [f"{p}/linalg" for p in places])
        if spec is None or spec.loader is None:
            return False
        module = importlib.util.module_from_spec(spec)
        sys.modules[_NAME] = module
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del sys.modules[_NAME]
            raise
    except Exception:  # any surprise: numba's own import path still works, only slower
        return False
    return True
