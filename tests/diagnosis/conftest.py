"""Shared simulated runs of the EKF tests (small: one nominal pre-flight, cached per session)."""

from __future__ import annotations

import pytest

import pumpfdi
from pumpfdi.params import ParameterSet
from pumpfdi.prototype import SolverSettings
from pumpfdi.run import Run

#: Converged solver for the EKF tests: at the default rtol 1e-4 the prototype's revolution-mean
#: port flows are 2-7 % off their converged values on the pre-flight profile (measured,
#: docs/validation.md), at 1e-6 within 0.1 %.
CONVERGED = SolverSettings(rtol=1e-6)


@pytest.fixture(scope="session")
def pump() -> ParameterSet:
    """The eha-mbd7 parameter set."""
    return pumpfdi.load_pump("eha-mbd7")


@pytest.fixture(scope="session")
def preflight_run(pump: ParameterSet) -> Run:
    """Nominal 0.5 s pre-flight run with typical sensors (seed 11), converged solver."""
    return pumpfdi.simulate(pump, "preflight", seed=11, solver=CONVERGED)
