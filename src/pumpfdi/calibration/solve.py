"""Fitting the free parameters: ``scipy.optimize.least_squares`` on the compiled simulator.

:func:`calibrate` runs the problem against measured targets:

1. the Jacobian of the whitened residuals at the start vector (forward differences, every
   perturbed simulation of every target in one parallel batch through
   :func:`pumpfdi.parallel.run_tasks`: local process pool or Dask);
2. :func:`~pumpfdi.calibration.identifiability.select_identifiable` keeps the parameters the
   data determine; the others are reported and held at their start values;
3. ``least_squares`` (``trf``, bounded, robust loss) over the identifiable ones, with the same
   parallel finite-difference Jacobian;
4. at the solution, the covariance ``s^2 (J^T J)^-1``, correlations and confidence intervals;
   a parameter whose interval is now wider than allowed is released to its start value and the
   fit repeated.

Residual ``i`` is ``sqrt(w_i) (sim_i - meas_i) / sigma_i`` (weights and uncertainties from the
problem and the data, :mod:`pumpfdi.calibration.targets`). Every simulation result is
persisted in an :class:`~pumpfdi.calibration.store.EvaluationStore` keyed by the parameter
vector, so a killed calibration restarts from its last evaluated point.

scipy is used for the optimiser (``least_squares``) and the Student t quantile of the intervals.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt
from tqdm import tqdm

from pumpfdi.calibration.evaluate import build_cases, case_key, simulate_case, warm
from pumpfdi.calibration.identifiability import (
    correlation,
    covariance,
    marginal_std,
    select_identifiable,
)
from pumpfdi.calibration.problem import FreeParameter, Problem, resolve_parameters
from pumpfdi.calibration.store import EvaluationStore
from pumpfdi.calibration.targets import Targets
from pumpfdi.errors import ConfigError, SimulationError
from pumpfdi.params import ParameterSet

FloatArray = npt.NDArray[np.float64]

_MAX_ROUNDS: Final = 4  # refits after releasing a parameter at the solution (assumed)


class _Bar(tqdm):  # type: ignore[type-arg]  # tqdm is generic in its stubs
    """tqdm without its monitor thread, so the local pool may still fork (parallel.py)."""

    monitor_interval = 0


@dataclass(frozen=True)
class Residual:
    """One compared value: where it comes from and its measurement.

    Attributes
    ----------
    case : int
        Index of the simulated case (steady point or transient).
    key : str
        Steady quantity name, or ``"values"`` for a transient.
    item : int
        Index inside the case's result list.
    label : str
        For the report (``"3000 rpm, 150 bar, 40 degC: drain_flow"``).
    measured, sigma, weight : float
        Measured value and uncertainty [SI], weight [-].
    """

    case: int
    key: str
    item: int
    label: str
    measured: float
    sigma: float
    weight: float


@dataclass(frozen=True)
class ParameterEstimate:
    """Result for one free parameter (SI values; ``unit`` is the label's edge unit).

    Attributes
    ----------
    label : str
        Path as written in the problem.
    unit : str or None
        Edge unit of the label.
    lower, upper, start : float
        Bounds and start. [SI]
    estimate : float
        Calibrated value (the start when not identifiable). [SI]
    std : float
        Standard deviation (``nan`` when not fitted). [SI]
    ci_low, ci_high : float
        Confidence interval (``nan`` when not fitted). [SI]
    identifiable : bool
        Fitted (the data determine it).
    reason : str
        Why not, when not.
    influence : float
        Linearised change of the whitened residual norm across the bounds, at the start. [-]
    """

    label: str
    unit: str | None
    lower: float
    upper: float
    start: float
    estimate: float
    std: float
    ci_low: float
    ci_high: float
    identifiable: bool
    reason: str
    influence: float


@dataclass
class CalibrationResult:
    """Everything a calibration produced (see :func:`calibrate`).

    Attributes
    ----------
    parameters : list of ParameterEstimate
    correlation : ndarray
        Correlation matrix of the fitted parameters (order of ``fitted``).
    fitted : list of str
        Labels of the fitted parameters.
    calibrated : ParameterSet
        The start set with the fitted values (provenance ``override: ...``;
        :func:`pumpfdi.calibration.output.calibrated_set` writes the calibrated one).
    start_set : ParameterSet
        The set the calibration started from.
    residuals : list of Residual
    sim_start, sim_final : ndarray
        Simulated value of each residual at the start and at the solution. [SI]
    cost_start, cost_final : float
        ``0.5 sum(r^2)`` of the whitened residuals (no robust loss). [-]
    chi2_dof : float
        ``sum(r^2) / (m - n)`` at the solution. [-]
    confidence : float
        Level of the intervals. [-]
    nfev, njev : int
        Residual and Jacobian evaluations of ``least_squares``. [-]
    simulations, reused : int
        Simulations run, and results read back from the evaluation store. [-]
    wall_s : float
        Wall time. [s]
    message : str
        ``least_squares`` status.
    notes : list of str
    """

    parameters: list[ParameterEstimate]
    correlation: FloatArray
    fitted: list[str]
    calibrated: ParameterSet
    start_set: ParameterSet
    targets: Targets
    residuals: list[Residual]
    sim_start: FloatArray
    sim_final: FloatArray
    cost_start: float
    cost_final: float
    chi2_dof: float
    confidence: float
    nfev: int
    njev: int
    simulations: int
    reused: int
    wall_s: float
    message: str
    notes: list[str] = field(default_factory=list)

    def whitened(self, which: str = "final") -> FloatArray:
        """Whitened residuals ``sqrt(w) (sim - meas) / sigma`` at the start or solution. [-]"""
        sim = self.sim_final if which == "final" else self.sim_start
        meas = np.array([r.measured for r in self.residuals])
        sig = np.array([r.sigma for r in self.residuals])
        w = np.array([r.weight for r in self.residuals])
        return np.asarray(np.sqrt(w) * (sim - meas) / sig)


# ------------------------------------------------------------------------------ residuals


def _layout(targets: Targets, problem: Problem) -> list[Residual]:
    out: list[Residual] = []
    steady = problem.targets.steady
    for i, p in enumerate(targets.steady):
        assert steady is not None
        for name, q in steady.quantities.items():
            out.append(
                Residual(
                    i, name, 0, f"{p.label()}: {name}", p.measured[name], p.sigma[name], q.weight
                )
            )
    base = len(targets.steady)
    for j, tr in enumerate(targets.transients):
        spec = problem.targets.decay if tr.kind == "decay" else problem.targets.reversal
        assert spec is not None
        for k in range(tr.measured.size):
            label = f"{tr.label()}: {tr.channel[k]} [{tr.block_t0_s[k]:.3f} s]"
            out.append(
                Residual(
                    base + j,
                    "values",
                    k,
                    label,
                    float(tr.measured[k]),
                    float(tr.sigma[k]),
                    spec.weight,
                )
            )
    return out


def _simulated(
    results: list[dict[str, list[float]]], layout: list[Residual], targets: Targets
) -> FloatArray:
    d = targets.displacement_m3_rad
    out = np.empty(len(layout))
    for n, r in enumerate(layout):
        res = results[r.case]
        if r.key == "values":
            out[n] = res["values"][r.item]
            continue
        p = targets.steady[r.case]
        if r.key == "volumetric_efficiency":
            out[n] = res["delivered_flow"][0] / (d * abs(p.speed_rad_s))
        elif r.key == "mechanical_efficiency":
            tq = res["shaft_torque"][0]
            work = d * (p.p_a_pa - p.p_b_pa) * math.copysign(1.0, p.speed_rad_s)
            out[n] = work / tq if tq != 0.0 else math.nan
        else:
            out[n] = res[r.key][0]
    return out


class _Evaluator:
    """Simulates all cases at parameter vectors, in parallel, through the evaluation store."""

    def __init__(
        self,
        pump: ParameterSet,
        free: list[FreeParameter],
        cases: list[dict[str, Any]],
        layout: list[Residual],
        targets: Targets,
        store: EvaluationStore,
        workers: int | None,
        scheduler: Any,
        bar: _Bar,
    ) -> None:
        self.pump, self.free, self.cases, self.layout = pump, free, cases, layout
        self.targets, self.store = targets, store
        self.workers, self.scheduler, self.bar = workers, scheduler, bar
        self.meas = np.array([r.measured for r in layout])
        self.scale = np.sqrt([r.weight for r in layout]) / np.array([r.sigma for r in layout])
        self.simulations = 0
        self.reused = 0
        self._psets: dict[bytes, ParameterSet] = {}

    def pset(self, x: FloatArray) -> ParameterSet:
        key = np.asarray(x, dtype=np.float64).tobytes()
        if key not in self._psets:
            values = [p.from_internal(float(v)) for p, v in zip(self.free, x, strict=True)]
            assign = dict(
                p.assignment(v, self.pump) for p, v in zip(self.free, values, strict=True)
            )
            try:
                self._psets[key] = self.pump.with_overrides(assign)
            except ConfigError as exc:
                raise ConfigError(
                    f"parameter vector {self.describe(x)} breaks a rule of the parameter set "
                    f"({str(exc).removeprefix('override: ')}); narrow the bounds"
                ) from None
        return self._psets[key]

    def describe(self, x: FloatArray) -> str:
        parts = []
        for p, v in zip(self.free, x, strict=True):
            parts.append(f"{p.label}={p.display(p.from_internal(float(v))):.6g}")
        return ", ".join(parts)

    def simulated(self, xs: list[FloatArray]) -> list[FloatArray]:
        """Simulated value of every residual at each parameter vector."""
        from pumpfdi.parallel import TaskFailure, run_tasks

        psets = [self.pset(x) for x in xs]
        keys = [[case_key(c, p) for c in self.cases] for p in psets]
        todo: dict[str, tuple[int, int]] = {}
        for i, row in enumerate(keys):
            for j, k in enumerate(row):
                if k in self.store or k in todo:
                    continue
                todo[k] = (i, j)
        self.reused += sum(1 for row in keys for k in row if k in self.store)
        if todo:
            order = list(todo)
            items = [(psets[todo[k][0]], self.cases[todo[k][1]]) for k in order]
            self.bar.total = (self.bar.total or 0) + len(items)
            self.bar.refresh()
            for idx, res in run_tasks(
                simulate_case, items, workers=self.workers, scheduler=self.scheduler, warm=warm
            ):
                i, j = todo[order[idx]]
                if isinstance(res, TaskFailure):
                    raise SimulationError(
                        f"simulation of case {j} ({self._case_label(j)}) failed at "
                        f"{self.describe(xs[i])}: {res.error}"
                    )
                self.store.put(order[idx], res)
                self.simulations += 1
                self.bar.update(1)
        return [
            _simulated([self.store.get(k) for k in row], self.layout, self.targets) for row in keys
        ]

    def _case_label(self, j: int) -> str:
        n = len(self.targets.steady)
        if j < n:
            return self.targets.steady[j].label()
        return self.targets.transients[j - n].label()

    def whiten(self, sim: FloatArray) -> FloatArray:
        return np.asarray(self.scale * (sim - self.meas))


# ------------------------------------------------------------------------------ driver


def _fitted_set(ev: _Evaluator, x: FloatArray, fit: list[int]) -> ParameterSet:
    """The start set with only the fitted parameters changed."""
    if not fit:
        return ev.pump
    assign = dict(
        ev.free[j].assignment(ev.free[j].from_internal(float(x[j])), ev.pump) for j in fit
    )
    return ev.pump.with_overrides(assign)


def _jacobian(
    ev: _Evaluator,
    x: FloatArray,
    cols: list[int],
    lb: FloatArray,
    ub: FloatArray,
    step: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """Whitened residuals at ``x`` and their forward-difference Jacobian in columns ``cols``."""
    xs = [x.copy()]
    steps = []
    for j in cols:
        h = float(step[j]) if x[j] + step[j] <= ub[j] else -float(step[j])
        xj = x.copy()
        xj[j] += h
        xs.append(xj)
        steps.append(h)
    sims = ev.simulated(xs)
    r0 = ev.whiten(sims[0])
    jac = np.empty((r0.size, len(cols)))
    for c, (h, sim) in enumerate(zip(steps, sims[1:], strict=True)):
        jac[:, c] = (ev.whiten(sim) - r0) / h
    if not np.all(np.isfinite(r0)) or not np.all(np.isfinite(jac)):
        raise SimulationError(f"non-finite simulated targets at {ev.describe(x)}")
    return r0, jac


def _fit(
    ev: _Evaluator,
    x: FloatArray,
    cols: list[int],
    lb: FloatArray,
    ub: FloatArray,
    step: FloatArray,
    problem: Problem,
) -> tuple[FloatArray, int, int, str]:
    """One ``least_squares`` run over parameters ``cols`` (the others fixed at ``x``)."""
    from scipy.optimize import least_squares

    solver = problem.solver
    count = [0]

    def full(xs: FloatArray) -> FloatArray:
        out = x.copy()
        out[cols] = xs
        return out

    def fun(xs: FloatArray) -> FloatArray:
        return ev.whiten(ev.simulated([full(xs)])[0])

    def jac(xs: FloatArray) -> FloatArray:
        count[0] += 1
        ev.bar.set_postfix_str(f"Jacobian {count[0]}")
        return _jacobian(ev, full(xs), cols, lb, ub, step)[1]

    res = least_squares(
        fun,
        x[cols],
        jac=jac,
        bounds=(lb[cols], ub[cols]),
        method="trf",
        loss=solver.loss,
        f_scale=solver.f_scale,
        max_nfev=solver.max_nfev,
        xtol=solver.xtol,
        ftol=solver.ftol,
        gtol=solver.gtol,
    )
    out = x.copy()
    out[cols] = res.x
    return out, int(res.nfev), int(res.njev or 0), str(res.message)


def calibrate(
    pump: ParameterSet,
    problem: Problem,
    targets: Targets,
    *,
    source: str = "<problem>",
    workers: int | None = None,
    scheduler: str | Any | None = None,
    store: EvaluationStore | None = None,
    progress: bool = False,
) -> CalibrationResult:
    """Calibrate the free parameters of ``problem`` against measured ``targets``.

    Parameters
    ----------
    pump : ParameterSet
        The set to calibrate (the start values; its other parameters stay fixed).
    problem : Problem
        Free parameters, targets, solver settings.
    targets : Targets
        Measured targets (:func:`pumpfdi.calibration.extract_targets`).
    source : str
        Problem file name, for messages.
    workers : int or None
        Local worker processes (default all usable cores; 1 runs in this process). [-]
    scheduler : str, distributed.Client or None
        Dask scheduler address or client (default: the local pool).
    store : EvaluationStore or None
        Persisted evaluations (resume); ``None`` keeps them in memory.
    progress : bool
        Show a progress bar of the simulations.

    Returns
    -------
    CalibrationResult
        Estimates, intervals, correlations, the calibrated set and the curves.

    Raises
    ------
    ConfigError
        A bad parameter path or bounds, or a parameter vector breaking a schema rule.
    SimulationError
        A simulation failed or produced non-finite targets.
    """
    t_wall = time.perf_counter()
    free = resolve_parameters(problem, pump, source)
    steady = problem.targets.steady
    cases = build_cases(
        targets,
        settle_revs=steady.settle_revs if steady else 1.0,
        average_revs=steady.average_revs if steady else 1,
        steady_rtol=problem.solver.steady_rtol,
        transient_rtol=problem.solver.transient_rtol,
    )
    layout = _layout(targets, problem)
    if not layout:
        raise ConfigError(f"{source}: the data give no residual to fit")
    store = store if store is not None else EvaluationStore(None)
    bar = _Bar(
        total=0, desc="calibrate", unit="sim", disable=not progress, file=sys.stderr, leave=False
    )
    ev = _Evaluator(pump, free, cases, layout, targets, store, workers, scheduler, bar)
    try:
        return _run(ev, problem, free, layout, targets, t_wall)
    finally:
        bar.close()
        store.close()


def _run(
    ev: _Evaluator,
    problem: Problem,
    free: list[FreeParameter],
    layout: list[Residual],
    targets: Targets,
    t_wall: float,
) -> CalibrationResult:
    from scipy import stats

    n = len(free)
    x0 = np.array([p.to_internal(p.start) for p in free])
    lb = np.array([p.to_internal(p.lower) for p in free])
    ub = np.array([p.to_internal(p.upper) for p in free])
    spans = ub - lb
    conf = problem.identifiability.confidence
    z = float(stats.norm.ppf(0.5 + conf / 2.0))
    allowed = problem.identifiability.max_interval_fraction * spans / (2.0 * z)
    labels = [p.label for p in free]
    # forward-difference steps: a fraction of each parameter's bounds, so that the change of
    # the simulated targets stands well above the integrator's step-to-step noise (measured:
    # 0.5 % of a value can be below it for a parameter of little influence)
    step = problem.solver.fd_step * spans

    ev.bar.set_postfix_str("Jacobian at start")
    r_start, j_start = _jacobian(ev, x0, list(range(n)), lb, ub, step)
    selection = select_identifiable(j_start, spans, allowed, labels, 1.0, z)
    fit = sorted(selection.selected)
    reasons = dict(selection.reasons)
    x = x0.copy()
    nfev = njev = 0
    message = "no identifiable parameter: nothing fitted"
    r_fin, j_fin = r_start, j_start
    s2 = 1.0
    for _ in range(_MAX_ROUNDS):
        if fit:
            x, used, jacs, message = _fit(ev, x, list(fit), lb, ub, step, problem)
            nfev += used
            njev += jacs
        ev.bar.set_postfix_str("Jacobian at the solution")
        r_fin, j_fin = _jacobian(ev, x, list(range(n)), lb, ub, step)
        dof = max(1, r_fin.size - len(fit))
        s2 = max(1.0, float(np.sum(r_fin**2)) / dof)
        if not fit:
            break
        std = marginal_std(j_fin[:, fit], s2)
        ratio = std / allowed[fit]
        if np.all(ratio <= 1.0):
            break
        worst = fit[int(np.argmax(ratio))]
        share = 2.0 * z * float(np.max(std[np.argmax(ratio)])) / spans[worst]
        reasons[worst] = (
            "not determined at the solution: its interval covers "
            + (f"{share:.0%} of its bounds" if math.isfinite(share) else "all of its bounds")
            + " (released to its start value)"
        )
        fit.remove(worst)
        x[worst] = x0[worst]
    dof = max(1, r_fin.size - len(fit))
    cov = covariance(j_fin[:, fit], s2) if fit else np.zeros((0, 0))
    tq = float(stats.t.ppf(0.5 + conf / 2.0, dof))
    estimates: list[ParameterEstimate] = []
    for j, p in enumerate(free):
        value = p.from_internal(float(x[j]))
        if j in fit:
            k = fit.index(j)
            sd = math.sqrt(cov[k, k]) if math.isfinite(cov[k, k]) else math.inf
            lo = p.from_internal(float(x[j]) - tq * sd)
            hi = p.from_internal(float(x[j]) + tq * sd)
            std_si = sd * (
                abs(value) if p.scale == "log" else p.from_internal(1.0) - p.from_internal(0.0)
            )
            estimates.append(
                ParameterEstimate(
                    p.label,
                    p.unit,
                    p.lower,
                    p.upper,
                    p.start,
                    value,
                    abs(std_si),
                    lo,
                    hi,
                    True,
                    "",
                    float(selection.influence[j]),
                )
            )
        else:
            estimates.append(
                ParameterEstimate(
                    p.label,
                    p.unit,
                    p.lower,
                    p.upper,
                    p.start,
                    p.start,
                    math.nan,
                    math.nan,
                    math.nan,
                    False,
                    reasons.get(j, "not fitted"),
                    float(selection.influence[j]),
                )
            )
    sim_start = ev.simulated([x0])[0]
    sim_final = ev.simulated([x])[0]
    result = CalibrationResult(
        parameters=estimates,
        correlation=correlation(cov),
        fitted=[labels[j] for j in fit],
        calibrated=_fitted_set(ev, x, fit),
        start_set=ev.pump,
        targets=targets,
        residuals=layout,
        sim_start=sim_start,
        sim_final=sim_final,
        cost_start=0.5 * float(np.sum(r_start**2)),
        cost_final=0.5 * float(np.sum(r_fin**2)),
        chi2_dof=float(np.sum(r_fin**2)) / dof,
        confidence=conf,
        nfev=nfev,
        njev=njev,
        simulations=ev.simulations,
        reused=ev.reused,
        wall_s=time.perf_counter() - t_wall,
        message=message,
        notes=list(targets.notes),
    )
    return result
