"""Localised bearing defects: the force pulses a spall puts on the housing.

A rolling element that crosses a localised defect of width ``w`` loses its load over the
passage time ``tau = w / v`` (``v``: the speed at which the contact point slides over the
defective surface) and takes it up again at the exit ([1]_, [2]_ sec. 2): the housing sees a
rectangular drop ``-Q e_psi`` of the ball's contact force, once per passage. ``Q`` is the
Stribeck-Harris ball load at the defect's angle from the radial load
(:func:`pumpfdi.physics.rolling_bearings.ball_load_n`), so impacts are amplitude-modulated as
the load zone dictates ([2]_ sec. 2.1):

* outer race (stationary, placed at the centre of the load zone, the worst case): passages at
  BPFO, constant strength under a constant load;
* inner race (turning with the shaft): passages at BPFI, strength and direction modulated at
  the shaft frequency as the defect rotates through the load zone;
* rolling element: passages at twice BSF (the defect strikes both races), modulated at the
  cage frequency FTF as the ball orbits through the load zone.

Passage instants follow the shaft angle (defect phase ``r theta / 2 pi``, ``r`` the defect
order), so the model holds through speed changes; each passage is jittered by a random slip of
1 % of its period (Randall & Antoni [2]_ sec. 2.2: 1-2 %), which makes the bearing signal
cyclostationary rather than periodic. Full loss of contact over the defect is assumed (a spall
deeper than the ball's drop ``w^2 / (4 d)``).

References
----------
.. [1] P. D. McFadden and J. D. Smith, "Model for the vibration produced by a single point
   defect in a rolling element bearing," *J. Sound Vib.*, vol. 96, no. 1, pp. 69-82, 1984,
   doi: 10.1016/0022-460X(84)90595-9.
.. [2] R. B. Randall and J. Antoni, "Rolling element bearing diagnostics - A tutorial,"
   *Mech. Syst. Signal Process.*, vol. 25, no. 2, pp. 485-520, 2011,
   doi: 10.1016/j.ymssp.2010.07.017.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final, Literal

import numpy as np
import numpy.typing as npt

from pumpfdi.physics.rolling_bearings import ball_load_n, max_ball_load_n
from pumpfdi.vibro.bearings import BearingGeometry

FloatArray = npt.NDArray[np.float64]
DefectKind = Literal["outer", "inner", "ball"]
DEFECT_KINDS: Final = ("outer", "inner", "ball")
#: Random slip of each passage, standard deviation as a fraction of its period (assumed: 1 %,
#: within the 1-2 % of Randall & Antoni 2011 sec. 2.2).
SLIP_FRACTION: Final = 0.01
#: Relative scatter of the passage time between passages (assumed, see defect_force_n).
PASSAGE_SPREAD: Final = 0.15


@dataclass(frozen=True)
class Defect:
    """A localised defect of the near shaft bearing.

    Attributes
    ----------
    kind : {"outer", "inner", "ball"}
        Defective surface.
    width_m : float
        Circumferential width of the spall. [m]
    """

    kind: DefectKind
    width_m: float


def defect_force_n(
    defect: Defect,
    bearing: BearingGeometry,
    time_s: FloatArray,
    angle_rad: FloatArray,
    speed_rad_s: FloatArray,
    radial_load_n: FloatArray,
    rng: np.random.Generator,
) -> FloatArray:
    """``(n, 2)`` force of the defect on the housing in the bearing plane ``(x, y)``.

    Parameters
    ----------
    defect : Defect
        The defect.
    bearing : BearingGeometry
        The bearing.
    time_s : ndarray
        Uniform time stamps. [s]
    angle_rad : ndarray
        Continuous shaft angle (increasing or decreasing). [rad]
    speed_rad_s : ndarray
        Shaft speed. [rad/s]
    radial_load_n : ndarray
        ``(n, 2)`` radial load of the shaft on the bearing (the bearing's load on the housing),
        ``x`` and ``y``. [N]
    rng : numpy.random.Generator
        Slip jitter.

    Returns
    -------
    ndarray
        ``(n, 2)``: box-averaged over each sample interval (the rectangular pulses are
        integrated exactly, which limits aliasing; the chain samples them finer and
        anti-alias filters them). [N]
    """
    t = np.asarray(time_s, dtype=np.float64)
    th = np.abs(np.asarray(angle_rad, dtype=np.float64) - float(angle_rad[0]))
    out = np.zeros((t.size, 2))
    if t.size < 2 or defect.width_m <= 0.0:
        return out
    o = bearing.orders
    dw, dpw = bearing.ball_diameter_m, bearing.pitch_diameter_m
    cos_a = math.cos(bearing.contact_angle_rad)
    if defect.kind == "outer":
        order = o.bpfo
        surface_speed = o.ftf * 0.5 * (dpw + dw * cos_a)  # per rad/s of shaft
    elif defect.kind == "inner":
        order = o.bpfi
        surface_speed = (1.0 - o.ftf) * 0.5 * (dpw - dw * cos_a)
    else:
        order = 2.0 * o.bsf
        surface_speed = o.bsf * 0.5 * dw
    phase = order * th / (2.0 * math.pi)
    n_ev = math.floor(phase[-1])
    if n_ev < 1:
        return out
    k = np.arange(1, n_ev + 1, dtype=np.float64)
    t_ev = np.interp(k, phase, t)
    omega_ev = np.abs(np.interp(t_ev, t, speed_rad_s))
    period = 1.0 / np.maximum(order * omega_ev / (2.0 * math.pi), 1e-9)
    t_ev = t_ev + SLIP_FRACTION * period * rng.standard_normal(n_ev)
    tau = defect.width_m / np.maximum(surface_speed * omega_ev, 1e-9)
    # each passage lasts a little differently (contact width under its load, spall edges):
    # +-15 % (assumed) also fills the spectral nulls a train of identical rectangles would
    # have at multiples of 1 / tau
    tau = tau * np.clip(1.0 + PASSAGE_SPREAD * rng.standard_normal(n_ev), 0.3, 2.0)
    # load zone: direction and strength of the radial load at each passage
    fx = np.interp(t_ev, t, radial_load_n[:, 0])
    fy = np.interp(t_ev, t, radial_load_n[:, 1])
    load_dir = np.arctan2(fy, fx)
    mean_dir = math.atan2(float(np.mean(radial_load_n[:, 1])), float(np.mean(radial_load_n[:, 0])))
    qmax = max_ball_load_n(np.hypot(fx, fy), bearing.n_balls, bearing.contact_angle_rad)
    th_ev = np.interp(t_ev, t, th)
    sign = 1.0 if float(angle_rad[-1]) >= float(angle_rad[0]) else -1.0
    if defect.kind == "outer":
        psi = np.full(n_ev, mean_dir)
    elif defect.kind == "inner":
        psi = mean_dir + sign * th_ev
    else:
        psi = mean_dir + sign * o.ftf * th_ev
    q = ball_load_n(psi - load_dir, qmax)
    # exact box average of the rectangular drops -q e_psi over [t_ev, t_ev + tau]
    dt = float(t[1] - t[0])
    for comp, e in ((0, np.cos(psi)), (1, np.sin(psi))):
        amp = -q * e
        out[:, comp] = _box_average(t, dt, t_ev, tau, amp)
    return out


def _box_average(t: FloatArray, dt: float, start: FloatArray, width: FloatArray,
                 amp: FloatArray) -> FloatArray:  # fmt: skip
    """Mean over ``[t_j - dt/2, t_j + dt/2]`` of ``sum_k amp_k rect(start_k, start_k + width_k)``.

    The integral ``R(e) = sum_k amp_k [(e - s_k)_+ - (e - s_k - w_k)_+]`` is piecewise linear:
    with the breakpoints ``c`` sorted, ``R(e) = e A(e) - B(e)``, ``A`` and ``B`` the cumulative
    sums of the weights and of weight x breakpoint below ``e``; the box mean of sample ``j`` is
    ``(R(t_j + dt/2) - R(t_j - dt/2)) / dt``.
    """
    c = np.concatenate([start, start + width])
    a = np.concatenate([amp, -amp])
    order = np.argsort(c, kind="stable")
    c, a = c[order], a[order]
    cum_a = np.concatenate([[0.0], np.cumsum(a)])
    cum_b = np.concatenate([[0.0], np.cumsum(a * c)])
    edges = np.concatenate([t - 0.5 * dt, [t[-1] + 0.5 * dt]])
    idx = np.searchsorted(c, edges, side="right")
    ramp = edges * cum_a[idx] - cum_b[idx]
    return np.asarray(np.diff(ramp) / dt)
