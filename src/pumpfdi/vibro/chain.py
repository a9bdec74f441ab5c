"""The vibroacoustic chain on a Run: chamber pressures -> loads -> housing acceleration and sound.

:func:`add_vibration` returns the Run with ``accel_{point}_{axis}_m_s2`` and ``mic_{point}_pa``
channels (measured through the shared sensor models, noise-free values in the truth) and the
metadata the vibration indicators need (bearing defect orders, modal frequencies).
:func:`sound_levels` gives the SPL per harmonic at the ISO 3745 hemisphere points (``000``
Fig. 15). The steps are :mod:`.excitation` (``000`` eq. 1-2), :mod:`.defects` (bearing
defects), :mod:`.response` (``000`` eq. 4-6) and :mod:`.radiation`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Final

import numpy as np
import numpy.typing as npt
import pandas as pd

from pumpfdi.analysis import sensors as sn
from pumpfdi.errors import ConfigError
from pumpfdi.params import ParameterSet, load_pump
from pumpfdi.run import Run
from pumpfdi.vibro.bearings import BearingGeometry, bearing, catalogue
from pumpfdi.vibro.defects import Defect, defect_force_n
from pumpfdi.vibro.excitation import Excitation, excitation, harmonics
from pumpfdi.vibro.modal import ModalSet, default_modal_for, load_modal
from pumpfdi.vibro.radiation import SoundLevels, hemisphere_points, levels_db
from pumpfdi.vibro.response import (
    modal_forces,
    pressure_transfer,
    receptance,
    time_response,
)

FloatArray = npt.NDArray[np.float64]

CITATIONS: Final = (
    "000_d20ade2252bb5709.txt eq. 1-2 (plate loads), eq. 4-6 (modal forced response), "
    "Table 2 (natural frequencies), sec. 5 (radiation, ISO 3745 field points)",
    "001_5fed4d758220a839.txt sec. 3.5 (synchronous averaging)",
    "Randall & Antoni 2011, doi:10.1016/j.ymssp.2010.07.017 (bearing defect signals)",
    "IEC 61672-1:2013 Annex E (A-weighting)",
)

#: Accelerometer: general-purpose IEPE (assumed: 0.01 m/s2 rms noise of sensor and DAQ,
#: 24-bit over +-500 m/s2, band 0.5 Hz to 10 kHz; 000 sec. 4.3 uses a B&K 4507-B).
ACCEL_SPEC: Final = sn.SensorSpec(noise_std=0.01, resolution=1000.0 / 2**24)
ACCEL_BAND_HZ: Final = (0.5, 10000.0)
#: Microphone: 000 sec. 5.2, B&K 4189 (6-20000 Hz); noise 20 dB re 20 uPa (assumed).
MIC_SPEC: Final = sn.SensorSpec(noise_std=2e-4, resolution=1e-6)
MIC_BAND_HZ: Final = (6.0, 20000.0)
DEFAULT_MICROPHONES: Final = ("h11",)
#: Oversampling of the bearing-defect force before the shared anti-aliasing FIR (assumed).
DEFECT_OVERSAMPLING: Final = 4


@dataclass(frozen=True)
class VibroResult:
    """What the chain computed for one Run.

    Attributes
    ----------
    excitation : Excitation
        Load histories (``000`` eq. 1-2 and the bearings).
    modal : ModalSet
        The structure used.
    truth : pandas.DataFrame
        ``time_s`` plus the noise-free accelerometer and microphone channels.
    measured : pandas.DataFrame
        The same through the sensor models.
    meta : dict
        Metadata added to the Run.
    """

    excitation: Excitation
    modal: ModalSet
    truth: pd.DataFrame
    measured: pd.DataFrame
    meta: dict[str, Any] = field(default_factory=dict)


def _pump_of(run: Run, pump: ParameterSet | str | None) -> ParameterSet:
    if isinstance(pump, ParameterSet):
        return pump
    pid = pump or run.meta.get("pump_id")
    if not pid:
        raise ConfigError("run.meta has no pump_id: pass the pump (parameter set or id)")
    pset = load_pump(str(pid))
    overrides = run.meta.get("params_overrides") or []
    if overrides and pump is None:
        pset = pset.with_overrides({str(k): v for k, v in overrides})
    return pset


def pump_bearing(pump: ParameterSet) -> BearingGeometry:
    """The shaft bearing of a parameter set: the catalogue entry with its bore and outer
    diameter (one-line error when none matches)."""
    b = pump.bearings
    for key in catalogue():
        g = bearing(key)
        if abs(g.bore_m - b.bore_m) < 1e-4 and abs(g.outer_diameter_m - b.outer_diameter_m) < 1e-4:
            return g
    raise ConfigError(
        f"{pump.id}: no catalogue bearing is {b.bore_m * 1e3:g} x "
        f"{b.outer_diameter_m * 1e3:g} mm (bearings.bore_m, outer_diameter_m): use a catalogue "
        "size or add the bearing to pumpfdi/vibro/data/bearings.toml"
    )


def _defects(pump: ParameterSet) -> list[Defect]:
    b = pump.bearings
    out = []
    for kind, width in (
        ("outer", b.outer_race_defect_m),
        ("inner", b.inner_race_defect_m),
        ("ball", b.ball_defect_m),
    ):
        if width:
            out.append(Defect(kind, float(width)))  # type: ignore[arg-type]
    return out


def _accel_channels(modal: ModalSet, points: Sequence[str] | None) -> list[tuple[str, str]]:
    if points is None:
        return modal.accelerometers()
    out = []
    for item in points:
        name, _, axes = str(item).partition(":")
        p = modal.point(name)
        axes = axes or p.axes or "xyz"
        if not set(axes) <= set("xyz"):
            raise ConfigError(f"--points {item!r}: axes must be letters of 'xyz'")
        out += [(name, a) for a in axes]
    return out


def _defect_loads(
    ex: Excitation, pump: ParameterSet, defects: list[Defect], seed: int
) -> FloatArray:
    """Defect forces at the near bearing, computed 4x finer and anti-alias decimated."""
    brg = pump_bearing(pump)
    t = ex.time_s
    q = DEFECT_OVERSAMPLING
    n = t.size
    fine = t[0] + np.arange((n - 1) * q + 1) * ((t[-1] - t[0]) / ((n - 1) * q))
    ang = np.interp(fine, t, ex.angle_rad)
    spd = np.interp(fine, t, ex.speed_rad_s)
    load = ex.loads["bearing_near"]
    radial = np.column_stack([np.interp(fine, t, load[:, 0]), np.interp(fine, t, load[:, 1])])
    rng = np.random.default_rng(seed)
    total = np.zeros((fine.size, 2))
    for d in defects:
        total += defect_force_n(d, brg, fine, ang, spd, radial, rng)
    tab = pd.DataFrame({"time_s": fine, "fx": total[:, 0], "fy": total[:, 1]})
    dec = sn.antialias_decimate(tab, q, n)
    return dec[["fx", "fy"]].to_numpy()


def _nearest_to_bearing(modal: ModalSet, accel: list[tuple[str, str]]) -> list[str]:
    """Accelerometer channels at the point nearest the near shaft bearing (all of them when the
    set has no bearing point): the channels the vibration indicators read by default."""
    brg = modal.role_point("bearing_near")
    names = sorted({p for p, _ in accel})
    if brg is None or not names:
        return [f"accel_{p}_{a}_m_s2" for p, a in accel]
    b = np.array(brg.position_m)
    near = min(names, key=lambda n: float(np.linalg.norm(np.array(modal.point(n).position_m) - b)))
    return [f"accel_{p}_{a}_m_s2" for p, a in accel if p == near]


def vibro_response(
    run: Run,
    pump: ParameterSet | str | None = None,
    *,
    modal: ModalSet | str | None = None,
    points: Sequence[str] | None = None,
    microphones: Sequence[str] = DEFAULT_MICROPHONES,
    seed: int | None = None,
    sensors: str = "typical",
    sensor_overrides: Mapping[str, Any] | None = None,
) -> VibroResult:
    """Run the vibroacoustic chain on a simulated Run.

    Parameters
    ----------
    run : Run
        Simulated Run with chamber pressures and shaft angle, sampled uniformly.
    pump : ParameterSet, str or None
        The (faulted) parameter set; default ``run.meta["pump_id"]`` with its overrides
        (faults recorded in the Run are not re-applied here: pass the faulted set).
    modal : ModalSet, str or None
        Modal set or file/id; default the shipped set of the pump.
    points : sequence of str or None
        Accelerometers as ``"point"`` or ``"point:axes"`` (default: the set's positions).
    microphones : sequence of str
        Hemisphere field points (``h1`` .. ``h20``) to record.
    seed : int or None
        Sensor-noise and slip seed (default the Run's seed + 1).
    sensors : {"typical", "ideal"}
        Sensor set (ideal: no noise, no band limits).
    sensor_overrides : mapping or None
        Channel -> SensorSpec fields.

    Returns
    -------
    VibroResult
        Excitation, channels and metadata.

    Raises
    ------
    ConfigError
        Missing chamber pressures or shaft angle, unknown point or microphone, a non-uniform
        time base, or an unidentifiable bearing for a defect.
    """
    pset = _pump_of(run, pump)
    ms = modal if isinstance(modal, ModalSet) else (
        load_modal(modal) if modal is not None else default_modal_for(pset.id)
    )  # fmt: skip
    t = run.time_s
    if t.size < 16:
        raise ConfigError("run: fewer than 16 samples")
    dt = np.diff(t)
    if float(np.max(np.abs(dt - dt.mean()))) > 1e-6 * float(dt.mean()) + 1e-12:
        raise ConfigError("run: time_s is not uniformly sampled (resample the run first)")
    fs = 1.0 / float(dt.mean())
    ex = excitation(run, pset)
    seed_ = int(run.meta.get("seed", 0)) + 1 if seed is None else int(seed)
    defects = _defects(pset)
    loads = dict(ex.loads)
    meta: dict[str, Any] = {}
    try:
        brg: BearingGeometry | None = pump_bearing(pset)
    except ConfigError:
        if defects:
            raise
        brg = None
    if brg is not None:
        meta.update(brg.meta())
    if defects:
        extra = _defect_loads(ex, pset, defects, seed_)
        near = loads["bearing_near"].copy()
        near[:, :2] += extra
        loads["bearing_near"] = near
    accel = _accel_channels(ms, points)
    hemi = hemisphere_points(ms)
    bad = [m for m in microphones if m not in hemi]
    if bad:
        raise ConfigError(f"microphones: unknown field point {bad[0]!r} (h1 .. h{len(hemi)})")
    mic_pos = np.array([hemi[m] for m in microphones]) if microphones else None
    omega0 = abs(float(ex.speed_rad_s[0]))
    period = round(2 * math.pi / omega0 * fs) if omega0 > 1e-6 else 0
    q = modal_forces(ms, loads)
    acc, mic = time_response(ms, q, fs, accel=accel, mic_positions_m=mic_pos, period_samples=period)
    truth = {"time_s": t}
    for (pt, ax), x in zip(accel, acc, strict=True):
        truth[f"accel_{pt}_{ax}_m_s2"] = x
    for name, x in zip(microphones, mic, strict=True):
        truth[f"mic_{name}_pa"] = x
    truth_df = pd.DataFrame(truth)
    chans = [c for c in truth_df.columns if c != "time_s"]
    base = {c: (ACCEL_SPEC if c.startswith("accel_") else MIC_SPEC) for c in chans}
    if sensors == "ideal":
        base = {c: sn.SensorSpec() for c in chans}
    elif sensors != "typical":
        raise ConfigError(f"sensors: unknown sensor set {sensors!r} (typical, ideal)")
    specs = sn.sensor_specs(chans, "ideal", {**base, **dict(sensor_overrides or {})})
    banded = truth_df.copy()
    bands: dict[str, list[float]] = {}
    if sensors == "typical":
        for c in chans:
            lo, hi = ACCEL_BAND_HZ if c.startswith("accel_") else MIC_BAND_HZ
            hi = min(hi, 0.45 * fs)
            banded[c] = sn.band_limit(truth_df[c].to_numpy(), fs, lo, hi)
            bands[c] = [lo, hi]
    measured = sn.measure(banded, specs, seed_)
    meta["vibro"] = {
        "reference_channels": _nearest_to_bearing(ms, accel),
        "modal_set": ms.id,
        "modal_source": ms.source,
        "modal_frequencies_hz": ms.frequency_hz.tolist(),
        "accelerometers": [f"{p}:{a}" for p, a in accel],
        "microphones": {m: hemi[m].tolist() for m in microphones},
        "defects": [{"kind": d.kind, "width_m": d.width_m} for d in defects],
        "sensors": {"set": sensors, "specs": sn.describe(specs), "bands_hz": bands},
        "seed": seed_,
        "citations": list(CITATIONS),
    }
    return VibroResult(ex, ms, truth_df, measured, meta)


def add_vibration(run: Run, pump: ParameterSet | str | None = None, **kwargs: Any) -> Run:
    """The Run with housing acceleration and microphone channels added.

    Parameters
    ----------
    run : Run
        Simulated Run (chamber pressures, shaft angle).
    pump : ParameterSet, str or None
        The (faulted) parameter set (see :func:`vibro_response`).
    **kwargs
        ``modal``, ``points``, ``microphones``, ``seed``, ``sensors``, ``sensor_overrides``
        of :func:`vibro_response`.

    Returns
    -------
    Run
        A new Run: channels appended to data and truth, ``meta["vibro"]`` and the bearing's
        defect orders (``bearing_*_order``) in the metadata.
    """
    res = vibro_response(run, pump, **kwargs)
    data = run.data.drop(columns=[c for c in res.measured.columns if c in run.data.columns
                                  and c != "time_s"])  # fmt: skip
    data = pd.concat([data.reset_index(drop=True), res.measured.drop(columns="time_s")], axis=1)
    truth = None
    if run.truth is not None:
        tr = run.truth.drop(columns=[c for c in res.truth.columns if c in run.truth.columns
                                     and c != "time_s"])  # fmt: skip
        truth = pd.concat([tr.reset_index(drop=True), res.truth.drop(columns="time_s")], axis=1)
    meta = {**run.meta, **res.meta}
    return Run(data, meta, truth)


def sound_levels(
    run: Run,
    pump: ParameterSet | str | None = None,
    *,
    modal: ModalSet | str | None = None,
    n_harmonics: int = 4,
    start_s: float | None = None,
) -> SoundLevels:
    """SPL of the first piston-passing harmonics at the ISO 3745 hemisphere points.

    Parameters
    ----------
    run : Run
        Simulated Run at a constant operating point.
    pump : ParameterSet, str or None
        Parameter set (default the Run's).
    modal : ModalSet, str or None
        Modal set (default the pump's shipped one).
    n_harmonics : int
        Harmonics of the piston-passing frequency (``000`` Fig. 15: four, 225-900 Hz). [-]
    start_s : float or None
        Analysis start (default: after the first 25 % of the Run, as settling). [s]

    Returns
    -------
    SoundLevels
        Per point and harmonic, unweighted and A-weighted.

    Notes
    -----
    The loads' shaft-order harmonics over whole revolutions (:func:`.excitation.harmonics`)
    drive the modal receptances at the harmonic frequencies (``000`` eq. 4-5, the paper's
    225..900 Hz forced response at 225 Hz steps), and the surface patches radiate to the
    field points (:func:`pumpfdi.vibro.response.pressure_transfer`).
    """
    pset = _pump_of(run, pump)
    ms = modal if isinstance(modal, ModalSet) else (
        load_modal(modal) if modal is not None else default_modal_for(pset.id)
    )  # fmt: skip
    t = run.time_s
    t0 = t[0] + 0.25 * (t[-1] - t[0]) if start_s is None else float(start_s)
    ex = excitation(run.window(t0, float(t[-1])), pset)
    k = pset.geometry.n_pistons
    top = k * int(n_harmonics)
    forces = modal_forces(ms, ex.loads)  # (modes, n)
    orders, amp, f_shaft = harmonics(ex, forces.T, top)
    sel = np.arange(1, int(n_harmonics) + 1) * k
    freq = orders[sel] * f_shaft
    w = 2 * math.pi * freq
    eta = receptance(ms, w) * amp[sel].T  # (modes, harmonics)
    hemi = hemisphere_points(ms)
    tr = pressure_transfer(ms, w, np.array(list(hemi.values())))
    p = np.sum(tr * eta[None, :, :], axis=1)  # (points, harmonics)
    spl, spl_a = levels_db(p, freq)
    return SoundLevels(freq, orders[sel], spl, spl_a, tuple(hemi))
