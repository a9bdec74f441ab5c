"""The healthy tail of ``phys_decay_tau_ref_s`` and the standstill-angle referral (issue 8).

Three measurements (numbers in benchmarks/RESULTS.md, "Diagnosis accuracy", "decay tail"):

- ``angles [TEMP_K STEP_DEG]``: ideal-sensor pre-flight runs (default 327 K) whose speed
  scale puts the standstill angle every 0.75 deg (default) over one piston pitch: the raw
  decay and the model's trapped-chamber factor (``features.chamber_referral``) side by side.
- ``scatter``: 16 noise seeds per temperature (30, 55, 80 degC; typical sensors; speed scale
  drawn uniformly in 0.95-1.05 as the library's calibration runs), two forced trapped stops
  (speed scale 1.0015 and 1.0114) and the faults fluid_aeration, distribution_plate_wear,
  piston_bore_wear_all at 0.5 (speed scale 1, and 1.0015 trapped): ``decay_tau_s``, the
  viscosity-only referral (before) and ``phys_decay_tau_ref_s`` (after), in the seeds' sigma.
- ``library``: the shipped diagnosis library's 300 calibration rows re-scored with the
  fitted Diagnoser's own surrogate, their ``phys_decay_tau_ref_s`` times the referral at their
  standstill angle (``2565 deg x speed scale`` on the speed-driven profile: 45.00 deg at 1,
  measured), before and after. No rebuild needed: the grid rows stop at open angles.

Run: ``nice -n 10 .venv/bin/python benchmarks/decay_tail.py [angles|scatter|library]``.
"""

from __future__ import annotations

import math
import sys
from typing import Any

import numpy as np

PROFILE_TURN_DEG = 2565.0  # shaft turn of the pre-flight profile at speed scale 1 (measured)


def _sim(
    temp_k: float, speed_scale: float, seed: int, faults: Any = (), sensors: str = "typical"
) -> Any:
    from pumpfdi.faults import FaultInstance, simulate_faulted
    from pumpfdi.prototype import SolverSettings
    from pumpfdi.signatures.execute import load_inputs
    from pumpfdi.signatures.sweep import load_design, scaled_profile

    design = load_design("signatures/eha-mbd7-diagnosis.toml")
    pump, profile, specs = load_inputs(design.to_dict())
    inst = [FaultInstance(specs[f], s) for f, s in faults]
    return simulate_faulted(
        pump, scaled_profile(profile, speed_scale), inst, sample_rate_hz=design.sample_rate_hz,
        seed=seed, sensors=sensors, solver=SolverSettings(rtol=design.rtol), temp_k=temp_k,
        charge_pa=5.0e6,
    )  # fmt: skip


def _values(run: Any, pump: Any) -> tuple[float, float, float]:
    from pumpfdi.diagnosis.features import decay_tau_ref_s, viscosity_ratio
    from pumpfdi.signatures.indicators import unloading_decay

    tau = unloading_decay(run)[0]
    return tau, tau * viscosity_ratio(run, pump), decay_tau_ref_s(run, pump)


def angles(temp_k: float = 327.0, step_deg: float = 0.75) -> None:
    from pumpfdi.diagnosis.features import chamber_referral, standstill_angle_rad
    from pumpfdi.params import load_pump
    from pumpfdi.signatures.indicators import unloading_decay

    pump = load_pump("eha-mbd7")
    rows = []
    for a in np.arange(0.0, 360.0 / 7.0, step_deg):
        run = _sim(temp_k, 1.0 + (a - 45.0) / PROFILE_TURN_DEG, 1, sensors="ideal")
        th = standstill_angle_rad(run)
        rows.append((math.degrees(th) % (360.0 / 7.0), unloading_decay(run)[0],
                     chamber_referral(pump, temp_k, th)))  # fmt: skip
    base = float(np.median([r[1] for r in rows]))
    for a, tau, k in rows:
        print(f"{a:6.2f} deg  tau/median {tau / base:.4f}  model 1/k {1 / k:.4f}  "
              f"referred/median {tau * k / base:.4f}")  # fmt: skip


def scatter() -> None:
    from pumpfdi.params import load_pump

    pump = load_pump("eha-mbd7")
    rng = np.random.default_rng(20261218)
    faults = ("fluid_aeration", "distribution_plate_wear", "piston_bore_wear_all")
    for temp_c in (30.0, 55.0, 80.0):
        t_k = temp_c + 273.15
        h = np.array([_values(_sim(t_k, float(rng.uniform(0.95, 1.05)), s), pump)
                      for s in range(1, 17)])  # fmt: skip
        trap = np.array([_values(_sim(t_k, s, 99), pump) for s in (1.0015, 1.0114)])
        fv = {f: (_values(_sim(t_k, 1.0, 7, [(f, 0.5)]), pump),
                  _values(_sim(t_k, 1.0015, 7, [(f, 0.5)]), pump)) for f in faults}  # fmt: skip
        print(f"--- {temp_c:.0f} degC, 16 seeds")
        for j, name in enumerate(("decay_tau_s", "before", "after")):
            m, s = h[:, j].mean(), h[:, j].std(ddof=1)
            sens = "  ".join(
                f"{f} {(fv[f][0][j] - m) / s:+.1f} (trapped {(fv[f][1][j] - m) / s:+.1f})"
                for f in faults
            )
            print(f"  {name:11s} mean {m * 1e3:.4f} ms  std {s / m * 100:.3f} %  "
                  f"max|z| {np.abs((h[:, j] - m) / s).max():.2f}  trapped stops "
                  f"{np.round((trap[:, j] - m) / s, 2)}  {sens}")  # fmt: skip


def library() -> None:
    from pumpfdi.diagnosis.api import fitted
    from pumpfdi.diagnosis.diagnoser import calibration_rows, row_labels
    from pumpfdi.diagnosis.features import chamber_referral
    from pumpfdi.params import load_pump
    from pumpfdi.signatures.library import open_library

    pump = load_pump("eha-mbd7")
    lib = open_library("signatures/eha-mbd7-diagnosis")
    d = fitted(lib)
    cols = d.conditions_ + d.candidates_
    j = len(d.conditions_) + d.candidates_.index("phys_decay_tau_ref_s")
    t = lib.table.reset_index(drop=True)
    ct = t[calibration_rows(t, row_labels(t))].reset_index(drop=True)
    x = ct.reindex(columns=cols).to_numpy(dtype=float)
    k = np.array([chamber_referral(pump, float(tk), math.radians(float(s) * PROFILE_TURN_DEG))
                  for tk, s in zip(ct["temp_mean_k"], ct["speed_scale"], strict=True)])  # fmt: skip
    x2 = x.copy()
    x2[:, j] *= k
    print(f"calibration rows with a trapped chamber: {int((k < 1).sum())} of {len(k)}")
    for name, xx in (("before", x), ("after", x2)):
        z = d.residuals_.transform(xx)[:, j - len(d.conditions_)]
        print(f"{name}: std {np.nanstd(z):.3f}  max {np.nanmax(z):.2f}  min {np.nanmin(z):.2f}  "
              f"n(z>5) {(z > 5).sum()}  n(|z|>3) {(np.abs(z) > 3).sum()}  "
              f"q99|z| {np.nanquantile(np.abs(z), 0.99):.2f}")  # fmt: skip


if __name__ == "__main__":
    what = sys.argv[1:] or ["angles", "scatter", "library"]
    if what[0] == "angles" and len(what) == 3:  # angles TEMP_K STEP_DEG
        angles(float(what[1]), float(what[2]))
    else:
        for w in what:
            {"angles": angles, "scatter": scatter, "library": library}[w]()
