"""Where the piston thrust goes: the loads of the prototype's bearing-friction model, by pump type.

The compiled right-hand side (:mod:`pumpfdi.prototype.rhs`) loads the shaft bearings of its SKF
friction model (``003_d91e7a90c08e2f43.txt`` eq. 1-2) with the piston thrust as the pump type
passes it on (:func:`pumpfdi.physics.bearings.bent_axis_shaft_bearing_loads_n`,
:func:`~pumpfdi.physics.bearings.swash_plate_shaft_bearing_loads_n`). :func:`piston_thrust_loads`
evaluates the same kernels on sampled chamber pressures, so the loads the friction model saw
can be inspected (and, for a swash-plate pump, the reaction of the swash plate that takes the
thrust: ``000_d20ade2252bb5709.txt`` eq. 2).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from pumpfdi.errors import ConfigError
from pumpfdi.params import ParameterSet
from pumpfdi.physics.bearings import (
    bent_axis_shaft_bearing_loads_n,
    swash_plate_shaft_bearing_loads_n,
)
from pumpfdi.run import Run

if TYPE_CHECKING:
    import pandas as pd

FloatArray = npt.NDArray[np.float64]

__all__ = ["piston_thrust_loads", "run_piston_thrust_loads"]


def piston_thrust_loads(
    pump: ParameterSet,
    shaft_angle_rad: npt.ArrayLike,
    chamber_pressure_pa: npt.ArrayLike,
    case_pressure_pa: npt.ArrayLike,
) -> dict[str, FloatArray]:
    """Piston thrust and its reactions, as the prototype's bearing-friction model sees them.

    Parameters
    ----------
    pump : ParameterSet
        The pump (geometry, per-piston clearances).
    shaft_angle_rad : array_like
        Shaft angle, shape ``(m,)`` (piston 0 at its outer dead centre at 0). [rad]
    chamber_pressure_pa : array_like
        Chamber pressures, shape ``(m, n_pistons)`` (a Run's ``p_chamber_{i}_pa``). [Pa]
    case_pressure_pa : array_like
        Case pressure, shape ``(m,)`` or scalar. [Pa]

    Returns
    -------
    dict of ndarray
        ``piston_thrust_n``: ``sum F_i`` with ``F_i = (p_i - p_case)(A_p + pi r_p h_i)`` (the
        piston face and half the gap's annulus, as in the right-hand side);
        ``shaft_axial_n`` and ``shaft_radial_n``: the axial load and the transverse force on
        the shaft (``sin(alpha) S`` of a bent axis, ``tan(beta) S`` of a swash plate);
        ``bearing_near_radial_n`` and ``bearing_far_radial_n``: the radial loads of the
        friction model's near and far bearings (a bent axis adds the moment couple of the
        rods' axial forces, :func:`~pumpfdi.physics.bearings.bent_axis_shaft_bearing_loads_n`);
        ``swash_plate_axial_n`` and ``swash_plate_transverse_n``: the swash plate's reaction
        ``F_Z2 = sum F_i`` and ``|F_Y2| = tan(beta) |sum F_i|`` (``000`` eq. 2; zero for a
        bent-axis pump, whose drive flange is part of the shaft). [N]

    Raises
    ------
    ConfigError
        Pressure array whose piston count is not the pump's.

    Notes
    -----
    The regularised magnitudes of the kernels (``sqrt(S^2 + 1 N^2)``) are returned as the
    right-hand side uses them.

    Examples
    --------
    >>> import pumpfdi
    >>> sw = pumpfdi.load_pump("swash-10")
    >>> p = np.array([[30e6] * 5 + [0.0] * 5])
    >>> out = piston_thrust_loads(sw, [0.0], p, 0.0)
    >>> float(out["shaft_axial_n"][0]), round(float(out["shaft_radial_n"][0]))
    (0.0, 5506)
    """
    g = pump.geometry
    n = g.n_pistons
    th = np.atleast_1d(np.asarray(shaft_angle_rad, dtype=np.float64))
    p = np.asarray(chamber_pressure_pa, dtype=np.float64).reshape(th.size, -1)
    if p.shape[1] != n:
        raise ConfigError(f"chamber_pressure_pa: {p.shape[1]} pistons, pump {pump.id} has {n}")
    pc = np.broadcast_to(np.asarray(case_pressure_pa, dtype=np.float64), th.shape)
    h0 = np.asarray(pump.leakage.piston_clearance_m, dtype=np.float64)
    force = (p - pc[:, None]) * (g.piston_area_m2 + math.pi * g.piston_radius_m * h0)[None, :]
    phi = th[:, None] + 2.0 * math.pi * np.arange(n)[None, :] / n
    total = force.sum(axis=1)
    tilt = g.tilt_angle_rad
    b = pump.bearings
    if g.kinematics == "swash-plate":
        axial, radial = swash_plate_shaft_bearing_loads_n(total, tilt)
        near = radial * (1.0 + b.load_offset_m / b.bearing_span_m)
        far = radial * (b.load_offset_m / b.bearing_span_m)
        plate_axial = total
        plate_transverse = math.tan(tilt) * np.abs(total)
    else:
        fx = (force * np.cos(phi)).sum(axis=1)
        fy = (force * np.sin(phi)).sum(axis=1)
        axial, near, far = bent_axis_shaft_bearing_loads_n(
            total, fx, fy, tilt, g.pitch_radius_m, b.bearing_span_m, b.load_offset_m
        )
        radial = math.sin(tilt) * np.sqrt(total * total + 1.0)
        plate_axial = plate_transverse = np.zeros_like(total)
    return {
        "piston_thrust_n": total,
        "shaft_axial_n": np.asarray(axial, dtype=np.float64) + np.zeros_like(total),
        "shaft_radial_n": np.asarray(radial, dtype=np.float64),
        "bearing_near_radial_n": np.asarray(near, dtype=np.float64),
        "bearing_far_radial_n": np.asarray(far, dtype=np.float64),
        "swash_plate_axial_n": np.asarray(plate_axial, dtype=np.float64),
        "swash_plate_transverse_n": np.asarray(plate_transverse, dtype=np.float64),
    }


def run_piston_thrust_loads(run: Run, pump: ParameterSet) -> pd.DataFrame:
    """:func:`piston_thrust_loads` over a simulated Run's noise-free channels.

    Parameters
    ----------
    run : Run
        A simulated Run (its truth holds ``shaft_angle_rad``, ``p_chamber_{i}_pa`` and
        ``p_case_pa``).
    pump : ParameterSet
        The pump it was simulated with (faults applied, if any).

    Returns
    -------
    pandas.DataFrame
        ``time_s`` and the columns of :func:`piston_thrust_loads`. [s], [N]

    Raises
    ------
    ConfigError
        The Run has no truth table or lacks one of the channels (one line naming it).
    """
    tab = run.truth
    if tab is None:
        raise ConfigError("run: no truth table (piston thrust loads need a simulated Run)")
    n = pump.geometry.n_pistons
    cols = ["shaft_angle_rad", "p_case_pa", *(f"p_chamber_{i}_pa" for i in range(n))]
    missing = [c for c in cols if c not in tab.columns]
    if missing:
        raise ConfigError(f"run: channel {missing[0]} missing (pump {pump.id}, {n} pistons)")
    p = tab[cols[2:]].to_numpy(dtype=np.float64)
    out = piston_thrust_loads(
        pump, tab["shaft_angle_rad"].to_numpy(np.float64), p, tab["p_case_pa"].to_numpy(np.float64)
    )
    import pandas as pd

    return pd.DataFrame({"time_s": run.time_s, **out})
