"""Fault indicators of a Run, sweeps and signature libraries (DESIGN.md).

``indicators(run)`` reduces any Run - simulated or replayed - to one table of fault indicators;
``INDICATORS`` is the registry of their definitions (stored in library manifests with
``INDICATORS_VERSION``); :mod:`pumpfdi.analysis.orders` holds the order tracking.
``build_library`` runs a sweep (:mod:`~pumpfdi.signatures.sweep`: faults x severities x
conditions x seeds) on a process pool or a Dask cluster into a Parquet library;
``open_library`` reads one; ``rank`` computes the sensitivity and isolability matrices.
"""

from __future__ import annotations

from pumpfdi.analysis.orders import OrderSpectrum, asymmetry_ratio, order_spectrum, ripple_rate
from pumpfdi.signatures.build import build_library
from pumpfdi.signatures.indicators import fit_first_order_decay, indicators, unavailable
from pumpfdi.signatures.library import Library, open_library
from pumpfdi.signatures.rank import Ranking, rank, sensitivity
from pumpfdi.signatures.registry import (
    INDICATORS,
    INDICATORS_VERSION,
    Indicator,
    indicator_definitions,
)

__all__ = [
    "INDICATORS",
    "INDICATORS_VERSION",
    "Indicator",
    "Library",
    "OrderSpectrum",
    "Ranking",
    "asymmetry_ratio",
    "build_library",
    "fit_first_order_decay",
    "indicator_definitions",
    "indicators",
    "open_library",
    "order_spectrum",
    "rank",
    "ripple_rate",
    "sensitivity",
    "unavailable",
]
