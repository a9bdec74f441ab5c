"""Calibration targets measured in Runs: steady operating points and transients.

:func:`extract_targets` turns measured Runs (simulated acceptance tests, replayed bench logs)
into what the calibration compares with the simulator:

* a **steady point** per steady segment (:func:`pumpfdi.calibration.segments.steady_segments`
  on speed, port pressures and fluid temperature): its operating conditions (the inputs of
  the simulation) and the means of the target quantities over whole shaft revolutions, each
  with its uncertainty;
* a **decay** per unloading (``003_d91e7a90c08e2f43.txt`` sec. 3.1, Fig. 6): the measured
  speed history from ``lead_s`` before the drop (the simulation's input) and the block means of
  both port pressures over ``compare_s`` of standstill;
* a **reversal** per slow zero crossing of the speed (``003`` sec. 2.3): speed and port
  pressures as inputs, block means of the shaft torque as the target.

Uncertainty of a measured mean: ``sqrt(sigma_stat^2 + sigma_abs^2 + (sigma_rel |value|)^2)``
with ``sigma_stat`` from the data (batch means of a steady point; the white-noise level from
first differences over a block's samples for transients) and the floors of the problem file
(sensor accuracy, model and numerical error). Bad data -- a missing channel, a NaN, too few
operating points -- raises one :class:`~pumpfdi.errors.InputError` line naming the source.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from pumpfdi.analysis.orders import shaft_angle_rad
from pumpfdi.analysis.sensors import white_noise_std
from pumpfdi.calibration.problem import Problem
from pumpfdi.calibration.segments import block_means, reversals, steady_segments, unloadings
from pumpfdi.errors import InputError
from pumpfdi.run import Run
from pumpfdi.units import from_si, to_si

FloatArray = npt.NDArray[np.float64]

STEADY_INPUTS: Final = ("shaft_speed_rad_s", "p_a_pa", "p_b_pa", "temp_fluid_k")
_BATCHES: Final = 8  # batch means for the statistical uncertainty of a steady mean (assumed)
_TWO_PI: Final = 2.0 * math.pi


@dataclass(frozen=True)
class SteadyPoint:
    """One measured steady operating point.

    Attributes
    ----------
    source : str
        Data file (or run name) it comes from.
    t0_s, t1_s : float
        Averaging window in the source's time. [s]
    speed_rad_s, p_a_pa, p_b_pa, temp_k, charge_pa : float
        Operating conditions (means): shaft speed [rad/s], port pressures [Pa], fluid
        temperature [K], accumulator (charge) pressure [Pa].
    measured : dict
        Quantity -> measured mean (SI; efficiencies [-]).
    sigma : dict
        Quantity -> its uncertainty (same unit).
    """

    source: str
    t0_s: float
    t1_s: float
    speed_rad_s: float
    p_a_pa: float
    p_b_pa: float
    temp_k: float
    charge_pa: float
    measured: dict[str, float]
    sigma: dict[str, float]

    def label(self) -> str:
        """``"3000 rpm, 150 bar, 40 degC"``."""
        dp = self.p_a_pa - self.p_b_pa
        return (
            f"{from_si(self.speed_rad_s, 'rpm'):.0f} rpm, {from_si(dp, 'bar'):.0f} bar, "
            f"{from_si(self.temp_k, 'degC'):.0f} degC"
        )


@dataclass(frozen=True)
class Transient:
    """One measured transient (decay or reversal) and the inputs to simulate it.

    Attributes
    ----------
    kind : str
        ``decay`` or ``reversal``.
    source : str
        Data file it comes from.
    t_start_s : float
        Source time of the simulation's t = 0. [s]
    duration_s : float
        Simulated time. [s]
    load : str
        ``orifice`` (decay: the circuit responds) or ``ports`` (reversal: measured pressures
        imposed).
    knots : dict
        Profile knots (SI names, ``time_s`` from the simulation start).
    temp_k, charge_pa, orifice_area_m2 : float
        Fluid temperature [K], charge pressure [Pa], load orifice [m2].
    channel : list of str
        Compared channel of each residual.
    block_t0_s, block_t1_s : ndarray
        Compared blocks, in simulation time. [s]
    measured, sigma : ndarray
        Block means and their uncertainties. [channel unit]
    context : dict
        Block means of other channels over the same blocks, for the report (reversal:
        ``shaft_speed_rad_s`` and ``dp_pa`` = p_a - p_b). [SI]
    """

    kind: str
    source: str
    t_start_s: float
    duration_s: float
    load: str
    knots: dict[str, list[float]]
    temp_k: float
    charge_pa: float
    orifice_area_m2: float
    channel: list[str]
    block_t0_s: FloatArray
    block_t1_s: FloatArray
    measured: FloatArray
    sigma: FloatArray
    context: dict[str, FloatArray] = field(default_factory=dict)

    def label(self) -> str:
        """``"decay at 0.045 s (bench.parquet)"``."""
        return f"{self.kind} at {self.t_start_s:.3f} s ({self.source})"


@dataclass(frozen=True)
class Targets:
    """Everything measured that the calibration compares with the simulator.

    Attributes
    ----------
    steady : list of SteadyPoint
    transients : list of Transient
    sources : list of str
        The data sources.
    displacement_m3_rad : float
        Geometric displacement used for the efficiencies. [m3/rad]
    notes : list of str
        What was found and left out, for the report.
    """

    steady: list[SteadyPoint]
    transients: list[Transient]
    sources: list[str]
    displacement_m3_rad: float
    notes: list[str] = field(default_factory=list)


# ------------------------------------------------------------------------------ checks


def _require(run: Run, source: str, channels: Sequence[str], why: str) -> None:
    missing = [c for c in channels if c not in run.data.columns]
    if missing:
        have = ", ".join(run.channels) or "none"
        raise InputError(f"{source}: no channel {', '.join(missing)} ({why}; the run has: {have})")
    for c in channels:
        x = run[c]
        bad = ~np.isfinite(x)
        if bad.any():
            first = float(run.time_s[np.flatnonzero(bad)[0]])
            raise InputError(
                f"{source}: channel {c} holds {int(bad.sum())} NaN/inf samples (first at "
                f"t = {first:.6g} s); calibration needs complete data: cut or repair the log"
            )


def _window(run: Run, t0: float, t1: float) -> slice:
    t = run.time_s
    return slice(int(np.searchsorted(t, t0, "left")), int(np.searchsorted(t, t1, "right")))


def _whole_revolutions(theta: FloatArray | None, win: slice) -> slice:
    """``win`` shortened to whole shaft revolutions (when it spans at least one)."""
    if theta is None:
        return win
    rel = np.abs(theta[win] - theta[win.start])
    turns = math.floor(rel[-1] / _TWO_PI) if rel.size else 0
    if turns < 1:
        return win
    stop = win.start + int(np.searchsorted(rel, turns * _TWO_PI, side="left"))  # half open
    return slice(win.start, stop)


def _batch_sigma(x: FloatArray) -> float:
    """Standard error of the mean of ``x`` from batch means (robust to correlated noise)."""
    n = x.size // _BATCHES
    if n < 2:
        return float(np.std(x) / math.sqrt(max(x.size, 1)))
    means = x[: n * _BATCHES].reshape(_BATCHES, n).mean(axis=1)
    return float(np.std(means, ddof=1) / math.sqrt(_BATCHES))


def _combine(stat: float, absolute: float, rel: float, value: float) -> float:
    return math.sqrt(stat * stat + absolute * absolute + (rel * value) ** 2)


# ------------------------------------------------------------------------------ steady


def _delivered(run: Run, win: slice, speed: float) -> tuple[str, FloatArray]:
    if speed >= 0.0:
        return "q_a_m3_s", run["q_a_m3_s"][win]
    return "q_b_m3_s", -run["q_b_m3_s"][win]


def _steady_points(
    run: Run, source: str, problem: Problem, displacement: float, notes: list[str]
) -> list[SteadyPoint]:
    spec = problem.targets.steady
    assert spec is not None
    _require(run, source, STEADY_INPUTS, "the steady map needs its operating conditions")
    det = spec.detect
    segs = steady_segments(
        run,
        det.tolerances,
        block_s=det.block_s,
        min_duration_s=det.min_duration_s,
        settle_s=det.settle_s,
    )
    has_angle = "shaft_angle_rad" in run.data.columns
    theta = shaft_angle_rad(
        run.time_s, run["shaft_angle_rad"] if has_angle else None, run["shaft_speed_rad_s"]
    )
    quantities = spec.quantities
    needs: dict[str, tuple[str, ...]] = {
        "drain_flow": ("q_drain_m3_s",),
        "shaft_torque": ("torque_shaft_nm",),
        "mechanical_efficiency": ("torque_shaft_nm",),
    }
    points: list[SteadyPoint] = []
    slow = 0
    for seg in segs:
        win = _window(run, seg.t0_s, seg.t1_s)
        speed = float(np.mean(run["shaft_speed_rad_s"][win]))
        if abs(speed) < det.min_speed_rad_s:
            slow += 1
            continue
        for qname in quantities:
            chans = needs.get(qname, ("q_a_m3_s",) if speed >= 0.0 else ("q_b_m3_s",))
            _require(run, source, chans, f"targets.steady.{qname}")
        win = _whole_revolutions(theta, win)
        pa = float(np.mean(run["p_a_pa"][win]))
        pb = float(np.mean(run["p_b_pa"][win]))
        temp = float(np.mean(run["temp_fluid_k"][win]))
        if "p_acc_pa" in run.data.columns:
            _require(run, source, ("p_acc_pa",), "charge pressure")
            charge = float(np.mean(run["p_acc_pa"][win]))
        else:
            charge = math.nan  # the pump's charge pressure (filled by the caller)
        measured: dict[str, float] = {}
        sigma: dict[str, float] = {}
        for name, q in quantities.items():
            if name in ("delivered_flow", "volumetric_efficiency"):
                _, x = _delivered(run, win, speed)
            elif name == "drain_flow":
                x = run["q_drain_m3_s"][win]
            else:
                x = run["torque_shaft_nm"][win]
            value, stat = float(np.mean(x)), _batch_sigma(x)
            if name == "volumetric_efficiency":
                scale = 1.0 / (displacement * abs(speed))
                value, stat = value * scale, stat * scale
            elif name == "mechanical_efficiency":
                work = displacement * (pa - pb) * math.copysign(1.0, speed)
                stat = abs(work / value**2) * stat if value != 0.0 else math.inf
                value = work / value if value != 0.0 else math.nan
            measured[name] = value
            sigma[name] = _combine(stat, q.sigma_abs(name), q.sigma_rel, value)
        t0 = float(run.time_s[win.start])
        t1 = float(run.time_s[win.stop - 1])
        points.append(SteadyPoint(source, t0, t1, speed, pa, pb, temp, charge, measured, sigma))
    if slow:
        notes.append(
            f"{source}: {slow} steady segment(s) below {det.min_speed_rpm:g} rpm left out "
            "(targets.steady.detect.min_speed_rpm)"
        )
    return points


# ------------------------------------------------------------------------------ transients


def _knots(run: Run, t0: float, t1: float, block: float, channels: Sequence[str]) -> dict[str, Any]:
    """Block-mean knots of ``channels`` over [t0, t1], time from t0 (first knot at 0)."""
    win = _window(run, t0, t1)
    t = run.time_s[win]
    b0, b1, m = block_means(t, np.column_stack([run[c][win] for c in channels]), block)
    centre = 0.5 * (b0 + np.minimum(b1, t[-1])) - t0
    times = np.concatenate(([0.0], centre, [t1 - t0]))
    out: dict[str, Any] = {"time_s": times}
    for j, c in enumerate(channels):
        out[c] = np.concatenate(([m[0, j]], m[:, j], [m[-1, j]]))
    keep = np.concatenate(([True], np.diff(times) > 1e-9))
    return {k: np.asarray(v)[keep] for k, v in out.items()}


_KNOT_NAME: Final = {"shaft_speed_rad_s": "speed_rad_s", "p_a_pa": "p_a_pa", "p_b_pa": "p_b_pa"}


def _compare_blocks(
    run: Run,
    t0: float,
    t1: float,
    block: float,
    channels: Sequence[str],
    origin: float,
    sigma_abs: float,
    sigma_rel: float,
) -> tuple[list[str], FloatArray, FloatArray, FloatArray, FloatArray]:
    win = _window(run, t0, t1)
    t = run.time_s[win]
    chan: list[str] = []
    starts, ends, meas, sig = [], [], [], []
    for c in channels:
        x = run[c][win]
        b0, b1, m = block_means(t, x, block)
        k = np.floor((t - t[0]) / block + 1e-9).astype(np.int64)
        counts = np.bincount(k)[np.bincount(k) > 0]
        noise = white_noise_std(x) if x.size > 2 else 0.0
        for i in range(m.shape[0]):
            if b1[i] > t1 + 1e-12:  # a partial last block: dropped
                continue
            chan.append(c)
            starts.append(b0[i] - origin)
            ends.append(b1[i] - origin)
            meas.append(m[i, 0])
            sig.append(_combine(noise / math.sqrt(counts[i]), sigma_abs, sigma_rel, m[i, 0]))
    return chan, np.array(starts), np.array(ends), np.array(meas), np.array(sig)


def _block_context(run: Run, t0: float, t1: float, block: float) -> dict[str, FloatArray]:
    """Speed and p_a - p_b over the blocks of :func:`_compare_blocks` (report only)."""
    win = _window(run, t0, t1)
    t = run.time_s[win]
    x = np.column_stack([run["shaft_speed_rad_s"][win], run["p_a_pa"][win] - run["p_b_pa"][win]])
    _, b1, m = block_means(t, x, block)
    keep = b1 <= t1 + 1e-12
    return {"shaft_speed_rad_s": m[keep, 0], "dp_pa": m[keep, 1]}


def _decays(run: Run, source: str, problem: Problem, notes: list[str]) -> list[Transient]:
    spec = problem.targets.decay
    assert spec is not None
    _require(
        run, source, ("shaft_speed_rad_s", "p_a_pa", "p_b_pa", "temp_fluid_k"), "targets.decay"
    )
    events = unloadings(
        run,
        moving_rad_s=float(to_si(spec.moving_speed_rpm, "rpm")),
        still_rad_s=float(to_si(spec.still_speed_rpm, "rpm")),
        max_drop_s=spec.max_drop_s,
        min_still_s=spec.compare_s,
        block_s=spec.block_s,
    )
    out = []
    for ev in events:
        start = ev.t0_s - spec.lead_s
        if start < run.time_s[0]:
            notes.append(f"{source}: unloading at {ev.t0_s:.3f} s has no {spec.lead_s:g} s lead")
            continue
        end = ev.t_event_s + spec.compare_s
        knots = _knots(run, start, end, spec.knot_s, ("shaft_speed_rad_s",))
        # the simulation starts with lines, case and accumulator at one charge pressure, so it
        # comes to rest at that pressure: take it where the circuit is at rest again, in the
        # second half of the standstill (the accumulator dips while it feeds the loaded pump:
        # its mean over the lead put the simulated tail 0.1 bar low, measured)
        rest = _window(run, ev.t_event_s + 0.5 * spec.compare_s, end)
        charge = (
            float(np.mean(run["p_acc_pa"][rest])) if "p_acc_pa" in run.data.columns else math.nan
        )
        chan, b0, b1, meas, sig = _compare_blocks(
            run,
            ev.t_event_s,
            end,
            spec.block_s,
            ("p_a_pa", "p_b_pa"),
            start,
            float(to_si(spec.sigma_bar, "bar")),
            spec.sigma_rel,
        )
        out.append(
            Transient(
                kind="decay",
                source=source,
                t_start_s=start,
                duration_s=end - start,
                load="orifice",
                knots={_KNOT_NAME.get(k, k): list(map(float, v)) for k, v in knots.items()},
                temp_k=float(np.mean(run["temp_fluid_k"][_window(run, start, end)])),
                charge_pa=charge,
                orifice_area_m2=spec.orifice_area_m2,
                channel=chan,
                block_t0_s=b0,
                block_t1_s=b1,
                measured=meas,
                sigma=sig,
            )
        )
    if len(out) > spec.max_count:
        notes.append(f"{source}: {len(out)} unloadings found, the first {spec.max_count} used")
        out = out[: spec.max_count]
    return out


def _reversals(run: Run, source: str, problem: Problem, notes: list[str]) -> list[Transient]:
    spec = problem.targets.reversal
    assert spec is not None
    need = ("shaft_speed_rad_s", "p_a_pa", "p_b_pa", "temp_fluid_k", "torque_shaft_nm")
    _require(run, source, need, "targets.reversal")
    events = reversals(
        run,
        max_rad_s=float(to_si(spec.max_speed_rpm, "rpm")),
        min_rad_s=float(to_si(spec.min_speed_rpm, "rpm")),
        half_window_s=spec.half_window_s,
        block_s=spec.block_s,
    )
    has_angle = "shaft_angle_rad" in run.data.columns
    if events and not has_angle:
        notes.append(
            f"{source}: no shaft_angle_rad: reversal torque compared without aligning the "
            "simulated shaft angle (the torque ripple's phase is unknown)"
        )
    out = []
    for ev in events:
        knots = _knots(
            run, ev.t0_s, ev.t1_s, spec.knot_s, ("shaft_speed_rad_s", "p_a_pa", "p_b_pa")
        )
        w0 = float(knots["shaft_speed_rad_s"][0])
        lead = 0.0
        if has_angle and abs(w0) > 0.0:
            theta0 = float(
                np.mod(run["shaft_angle_rad"][_window(run, ev.t0_s, ev.t1_s)][0], _TWO_PI)
            )
            # the simulation starts at angle 0: hold the first knot's speed until the shaft
            # reaches the measured angle, plus one settling revolution
            lead = (theta0 if w0 > 0 else theta0 - _TWO_PI) / w0 + _TWO_PI / abs(w0)
        if lead > 0.0:
            knots = {
                k: (
                    np.concatenate(([0.0], v + lead))
                    if k == "time_s"
                    else np.concatenate(([v[0]], v))
                )
                for k, v in knots.items()
            }
        chan, b0, b1, meas, sig = _compare_blocks(
            run,
            ev.t0_s,
            ev.t1_s,
            spec.block_s,
            ("torque_shaft_nm",),
            ev.t0_s - lead,
            spec.sigma_n_m,
            spec.sigma_rel,
        )
        win = _window(run, ev.t0_s, ev.t1_s)
        out.append(
            Transient(
                kind="reversal",
                source=source,
                t_start_s=ev.t0_s - lead,
                duration_s=ev.t1_s - ev.t0_s + lead,
                load="ports",
                knots={_KNOT_NAME.get(k, k): list(map(float, v)) for k, v in knots.items()},
                temp_k=float(np.mean(run["temp_fluid_k"][win])),
                charge_pa=(
                    float(np.mean(run["p_acc_pa"][win]))
                    if "p_acc_pa" in run.data.columns
                    else math.nan
                ),
                orifice_area_m2=0.0,
                channel=chan,
                block_t0_s=b0,
                block_t1_s=b1,
                measured=meas,
                sigma=sig,
                context=_block_context(run, ev.t0_s, ev.t1_s, spec.block_s),
            )
        )
    if len(out) > spec.max_count:
        notes.append(f"{source}: {len(out)} reversals found, the first {spec.max_count} used")
        out = out[: spec.max_count]
    return out


# ------------------------------------------------------------------------------ public


def extract_targets(
    runs: Sequence[Run],
    problem: Problem,
    *,
    displacement_m3_rad: float,
    charge_pa: float,
    sources: Sequence[str] | None = None,
) -> Targets:
    """Find the problem's targets in measured Runs.

    Parameters
    ----------
    runs : sequence of Run
        Measured data: one long test log or one Run per test.
    problem : Problem
        The calibration problem (which targets, detection settings, uncertainties).
    displacement_m3_rad : float
        Geometric displacement of the pump (volumetric / mechanical efficiency). [m3/rad]
    charge_pa : float
        Charge pressure used when a Run has no ``p_acc_pa``. [Pa]
    sources : sequence of str or None
        A name per Run for messages and the report (default ``run 1``, ``run 2``, ...).

    Returns
    -------
    Targets
        Steady points and transients, with their notes.

    Raises
    ------
    InputError
        A channel a target needs is missing or holds NaN/inf; fewer steady points than
        ``targets.steady.min_points``; fewer transients than their ``min_count``.
    """
    names = list(sources) if sources is not None else [f"run {i + 1}" for i in range(len(runs))]
    if len(names) != len(runs):
        raise InputError("sources: one name per run is required")
    if not runs:
        raise InputError("--data: no data given")
    notes: list[str] = []
    steady: list[SteadyPoint] = []
    transients: list[Transient] = []
    tg = problem.targets
    for run, source in zip(runs, names, strict=True):
        if run.time_s.size < 3:
            raise InputError(f"{source}: only {run.time_s.size} samples")
        if tg.steady is not None:
            steady += _steady_points(run, source, problem, displacement_m3_rad, notes)
        if tg.decay is not None:
            transients += _decays(run, source, problem, notes)
        if tg.reversal is not None:
            transients += _reversals(run, source, problem, notes)
    steady = [_with_charge(p, charge_pa) for p in steady]
    transients = [_with_charge(t, charge_pa) for t in transients]
    what = ", ".join(names)
    if tg.steady is not None and len(steady) < tg.steady.min_points:
        raise InputError(
            f"{what}: {len(steady)} steady operating point(s) found above "
            f"{tg.steady.detect.min_speed_rpm:g} rpm, the problem needs at least "
            f"{tg.steady.min_points} (targets.steady.min_points); check the data or loosen "
            "targets.steady.detect"
        )
    for kind, spec in (("decay", tg.decay), ("reversal", tg.reversal)):
        if spec is None:
            continue
        found = sum(1 for t in transients if t.kind == kind)
        if found < spec.min_count:
            raise InputError(
                f"{what}: {found} {kind} transient(s) found, the problem needs at least "
                f"{spec.min_count} (targets.{kind}); check the data or the detection settings"
            )
    return Targets(steady, transients, names, displacement_m3_rad, notes)


def _with_charge(item: Any, charge_pa: float) -> Any:
    from dataclasses import replace

    return replace(item, charge_pa=charge_pa) if math.isnan(item.charge_pa) else item
