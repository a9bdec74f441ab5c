"""Excitation: the forces and moments that the chamber pressures put on the housing.

From a Run's chamber pressures (``p_chamber_{i}_pa``, relative to the case pressure that
surrounds the rotating group) and shaft angle, and the pump's geometry:

* valve plate, ``000_d20ade2252bb5709.txt`` eq. (1), in the frame of the cylinder block; for a
  bent-axis pump the block is tilted by ``alpha`` about ``x`` and the loads are rotated into
  the housing frame;
* swash plate (``000`` eq. 2) for a swash-plate pump; for a bent-axis pump the drive flange
  (:func:`pumpfdi.physics.vibroacoustics.drive_flange_loads`) passes its lateral force and
  tilting moments to the shaft and the shaft bearings;
* bearing reactions (:func:`pumpfdi.physics.vibroacoustics.shaft_bearing_reactions_n`): the
  lateral load on the shaft (the flange's, or the cylinder block's ``A p tan beta`` reaction
  of the swash plate) split over the two shaft bearings by statics.

Each load point gets a ``(n, 6)`` array ``[Fx, Fy, Fz, Mx, My, Mz]`` in the housing frame (the
hydraulic torque about the shaft axis goes to the drive motor, not the housing, and is left
out). Order-domain harmonics of whole revolutions (``000`` Fig. 7) come from
:func:`harmonics`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from pumpfdi.analysis.orders import shaft_angle_rad
from pumpfdi.errors import ConfigError
from pumpfdi.params import ParameterSet
from pumpfdi.physics import vibroacoustics as va
from pumpfdi.run import Run

FloatArray = npt.NDArray[np.float64]
#: Piston angle of the outer dead centre in the frame of 000 (swash plate inclined in YZ).
ODC_ANGLE_RAD = 0.5 * math.pi


@dataclass(frozen=True)
class Excitation:
    """Load histories of one Run.

    Attributes
    ----------
    time_s : ndarray
        Time stamps. [s]
    angle_rad : ndarray
        Continuous shaft angle. [rad]
    speed_rad_s : ndarray
        Shaft speed. [rad/s]
    loads : dict
        Role (``valve_plate``, ``drive``, ``bearing_near``, ``bearing_far``) -> ``(n, 6)``
        ``[Fx, Fy, Fz, Mx, My, Mz]`` on the housing, housing frame. [N, N m]
    eq1 : dict
        ``F_Z1``, ``M_X1``, ``M_Y1`` of ``000`` eq. (1) in the block frame. [N, N m]
    torque_n_m : ndarray
        Hydraulic torque on the shaft (about ``z``). [N m]
    """

    time_s: FloatArray
    angle_rad: FloatArray
    speed_rad_s: FloatArray
    loads: dict[str, FloatArray]
    eq1: dict[str, FloatArray]
    torque_n_m: FloatArray
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def sample_rate_hz(self) -> float:
        """Mean sample rate. [Hz]"""
        t = self.time_s
        return float((t.size - 1) / (t[-1] - t[0]))


def _table(run: Run) -> Any:
    """Noise-free values where the Run has them (simulated), else the measured table."""
    return run.truth if run.truth is not None else run.data


def chamber_pressures(run: Run) -> FloatArray:
    """``(n_samples, n_pistons)`` chamber pressures minus the case pressure (when present).

    Raises
    ------
    ConfigError
        The Run has no ``p_chamber_{i}_pa`` channels (a measured Run): one line naming them.
    """
    tab = _table(run)
    cols = sorted(
        (c for c in tab.columns if c.startswith("p_chamber_") and c.endswith("_pa")),
        key=lambda c: int(c.split("_")[2]),
    )
    if not cols:
        raise ConfigError(
            "run: no p_chamber_{i}_pa channels (the vibroacoustic chain needs the chamber "
            "pressures of a simulated run; measured accelerometer data goes to "
            "`pumpfdi vibro indicators`)"
        )
    p = tab[cols].to_numpy(dtype=np.float64)
    if "p_case_pa" in tab.columns:
        p = p - tab["p_case_pa"].to_numpy(dtype=np.float64)[:, None]
    if not np.all(np.isfinite(p)):
        raise ConfigError("run: chamber pressures hold NaN or inf")
    return np.asarray(p, dtype=np.float64)


def run_angle(run: Run) -> tuple[FloatArray, FloatArray]:
    """Continuous shaft angle and speed of a Run (noise-free where available).

    Raises
    ------
    ConfigError
        Neither ``shaft_angle_rad`` nor ``shaft_speed_rad_s`` is usable.
    """
    tab = _table(run)
    t = run.time_s
    ang = tab["shaft_angle_rad"].to_numpy(np.float64) if "shaft_angle_rad" in tab else None
    spd = tab["shaft_speed_rad_s"].to_numpy(np.float64) if "shaft_speed_rad_s" in tab else None
    theta = shaft_angle_rad(t, ang, spd) if t.size > 1 else None
    if theta is None:
        raise ConfigError(
            "run: no usable shaft_angle_rad or shaft_speed_rad_s channel (the excitation and "
            "the order analysis need the shaft angle)"
        )
    omega = spd if spd is not None and np.all(np.isfinite(spd)) else np.gradient(theta, t)
    return theta, np.asarray(omega, dtype=np.float64)


def _rot_x(vec: FloatArray, angle: float) -> FloatArray:
    """Rotate ``(n, 3)`` vectors about ``x`` by ``angle``."""
    c, s = math.cos(angle), math.sin(angle)
    out = vec.copy()
    out[:, 1] = c * vec[:, 1] - s * vec[:, 2]
    out[:, 2] = s * vec[:, 1] + c * vec[:, 2]
    return out


def excitation(run: Run, pump: ParameterSet) -> Excitation:
    """Loads on the housing from a Run's chamber pressures (``000`` eq. 1-2, bearings).

    Parameters
    ----------
    run : Run
        Simulated Run with ``p_chamber_{i}_pa`` and a shaft angle or speed.
    pump : ParameterSet
        The pump's parameters (geometry, bearings).

    Returns
    -------
    Excitation
        Load histories by role.

    Raises
    ------
    ConfigError
        Missing chamber pressures or shaft angle, or a piston count that differs from the
        parameter set's.
    """
    g = pump.geometry
    p = chamber_pressures(run)
    if p.shape[1] != g.n_pistons:
        raise ConfigError(
            f"run: {p.shape[1]} chamber pressures but pump {pump.id} has {g.n_pistons} pistons"
        )
    theta, omega = run_angle(run)
    n = g.n_pistons
    phi = theta[:, None] + 2.0 * math.pi * np.arange(n)[None, :] / n + ODC_ANGLE_RAD
    area, radius, tilt = g.piston_area_m2, g.pitch_radius_m, g.tilt_angle_rad
    fz1, mx1, my1 = va.valve_plate_loads(p, area, radius, phi)
    zeros = np.zeros_like(fz1)
    bent = g.kinematics == "bent-axis"
    block_tilt = -tilt if bent else 0.0  # the block axis is (0, sin a, cos a) = Rx(-a) e_z
    vp_f = _rot_x(np.column_stack([zeros, zeros, fz1]), block_tilt)
    vp_m = _rot_x(np.column_stack([mx1, my1, zeros]), block_tilt)
    loads: dict[str, FloatArray] = {"valve_plate": np.hstack([vp_f, vp_m])}
    b = pump.bearings
    if bent:
        fy, fz, mx, my, mz = va.drive_flange_loads(p, area, radius, phi, tilt)
        shaft = (zeros, fy, mx, my)
        axial = fz
        torque = mz
    else:
        fy2, fz2, mx2, my2 = va.swash_plate_loads(p, area, radius, phi, tilt)
        loads["drive"] = np.column_stack([zeros, fy2, fz2, mx2, my2, zeros])
        # the plate pushes the pistons back with -F_Y2: the block carries it to the shaft
        shaft = (zeros, -fy2, zeros, zeros)
        axial = zeros
        torque = _swash_torque(p, area, radius, phi, tilt)
    nx, ny, fx_, fy_ = va.shaft_bearing_reactions_n(*shaft, b.bearing_span_m, b.load_offset_m)
    loads["bearing_near"] = np.column_stack([nx, ny, axial, zeros, zeros, zeros])
    loads["bearing_far"] = np.column_stack([fx_, fy_, zeros, zeros, zeros, zeros])
    return Excitation(
        time_s=run.time_s,
        angle_rad=theta,
        speed_rad_s=omega,
        loads=loads,
        eq1={"F_Z1": fz1, "M_X1": mx1, "M_Y1": my1},
        torque_n_m=np.asarray(torque, dtype=np.float64),
        meta={"kinematics": g.kinematics, "n_pistons": n},
    )


def _swash_torque(
    p: FloatArray, area: float, radius: float, phi: FloatArray, tilt: float
) -> FloatArray:
    """Hydraulic torque of a swash-plate pump on its block: ``sum A p_i tan(beta) R cos``."""
    return np.asarray((area * p * math.tan(tilt) * radius * np.cos(phi)).sum(axis=1))


def harmonics(
    excitation_: Excitation, signal: FloatArray, max_order: int
) -> tuple[FloatArray, npt.NDArray[np.complex128], float]:
    """Complex shaft-order harmonics of a load history over its whole revolutions.

    Parameters
    ----------
    excitation_ : Excitation
        Gives the shaft angle.
    signal : ndarray
        A load history (``(n,)`` or ``(n, m)``), same length.
    max_order : int
        Highest shaft order. [-]

    Returns
    -------
    tuple
        ``(orders, amplitude, speed_hz)``: orders ``0..max_order`` [-], complex single-sided
        amplitudes (``x(t) = Re sum A_o exp(j o theta)``; order 0 = mean) and the mean shaft
        frequency over the window [Hz].

    Notes
    -----
    The signal is resampled to uniform shaft angle over the whole revolutions of the record
    (:func:`pumpfdi.analysis.orders.angle_resample`), so that the harmonics of the piston
    passing frequency fall exactly on order bins (``000`` sec. 3.4: Fig. 7 from the FFT).
    """
    from pumpfdi.analysis.orders import angle_resample, samples_per_rev

    th = excitation_.angle_rad
    sig = np.asarray(signal, dtype=np.float64)
    two_d = sig.ndim == 2
    cols = sig if two_d else sig[:, None]
    span = abs(th[-1] - th[0])
    n_rev_time = th.size / max(span / (2 * math.pi), 1e-12)
    n = max(samples_per_rev(n_rev_time, int(excitation_.meta.get("n_pistons", 7))),
            2 * max_order + 2)  # fmt: skip
    out = []
    for j in range(cols.shape[1]):
        _, y = angle_resample(th, cols[:, j], n)
        if y.size < n:
            raise ConfigError("excitation: fewer than one whole revolution in the record")
        m = y.size // n
        spec = np.fft.rfft(y[: m * n]) / (m * n)
        idx = np.arange(max_order + 1) * m
        a = spec[idx]
        a[1:] *= 2.0
        if th[-1] < th[0]:
            a = np.conj(a)
        out.append(a)
    amp = np.array(out).T
    dur = excitation_.time_s[-1] - excitation_.time_s[0]
    speed_hz = span / (2 * math.pi) / dur if dur > 0 else math.nan
    return np.arange(max_order + 1, dtype=np.float64), amp if two_d else amp[:, 0], float(speed_hz)
