"""Calibration: fitting a parameter set to a real pump's test data (DESIGN.md "calibration/").

``003_d91e7a90c08e2f43.txt`` names the pump characterisation process among the model advances
and ends on the need for better 0-D model parameters: signatures from an uncalibrated model do
not match a real pump's logs. This package turns acceptance-test data into a calibrated
parameter set:

* :mod:`.problem` -- the calibration problem as data (TOML, pydantic): free parameters by their
  parameter-set paths with bounds, targets with weights and uncertainties, solver settings;
* :mod:`.segments` -- steady segments, unloadings and reversals found in a Run;
* :mod:`.targets` -- :func:`extract_targets`: measured steady points (delivered flow, drain
  flow, torque, efficiencies over speed x pressure x temperature), decays (``003`` Fig. 6) and
  low-speed reversals;
* :mod:`.evaluate` / :mod:`.solve` -- :func:`calibrate`: ``scipy.optimize.least_squares``
  (bounded, robust loss) on the compiled simulator, evaluations through
  :func:`pumpfdi.parallel.run_tasks`, persisted in an :class:`EvaluationStore` (resume);
* :mod:`.identifiability` -- covariance from the Jacobian, correlations, parameters the data do
  not determine flagged and held instead of fitted to noise;
* :mod:`.output` / :mod:`.report` -- the calibrated parameter set (same schema, provenance
  "calibrated from ...") and the report (Markdown + PNG).

Layering: imports the Run, analysis, params and prototype; the command layer reads logs with
:mod:`pumpfdi.replay` and passes Runs in.

>>> from pumpfdi.calibration import load_problem
>>> problem, _ = load_problem("eha-mbd7-acceptance")
>>> [p.path for p in problem.parameters][:2]
['leakage.plate_film_um', 'leakage.piston_clearance_um']
"""

from __future__ import annotations

from pumpfdi.calibration.output import calibrated_set, write_parameter_file
from pumpfdi.calibration.problem import (
    FreeParameter,
    Problem,
    builtin_problems,
    load_problem,
    parse_problem,
    resolve_parameters,
)
from pumpfdi.calibration.report import write_report
from pumpfdi.calibration.segments import Interval, reversals, steady_segments, unloadings
from pumpfdi.calibration.solve import CalibrationResult, ParameterEstimate, calibrate
from pumpfdi.calibration.store import EvaluationStore
from pumpfdi.calibration.targets import SteadyPoint, Targets, Transient, extract_targets

__all__ = [
    "CalibrationResult",
    "EvaluationStore",
    "FreeParameter",
    "Interval",
    "ParameterEstimate",
    "Problem",
    "SteadyPoint",
    "Targets",
    "Transient",
    "builtin_problems",
    "calibrate",
    "calibrated_set",
    "extract_targets",
    "load_problem",
    "parse_problem",
    "resolve_parameters",
    "reversals",
    "steady_segments",
    "unloadings",
    "write_parameter_file",
    "write_report",
]
