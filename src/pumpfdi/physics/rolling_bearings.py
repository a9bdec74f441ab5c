"""Rolling-bearing kinematics and load distribution for localised-defect vibration.

Defect frequencies of a bearing with a stationary outer ring (kinematics without slip, as in
[1]_ eq. (1)-(4)) and the Stribeck-Harris load distribution over the rolling elements of a
radially loaded ball bearing ([2]_ ch. 7), which sets the impact strength of a defect as it
passes through the load zone.

References
----------
.. [1] R. B. Randall and J. Antoni, "Rolling element bearing diagnostics - A tutorial,"
   *Mech. Syst. Signal Process.*, vol. 25, no. 2, pp. 485-520, 2011,
   doi: 10.1016/j.ymssp.2010.07.017.
.. [2] T. A. Harris and M. N. Kotzalas, *Rolling Bearing Analysis: Essential Concepts of Bearing
   Technology*, 5th ed. Boca Raton, FL: CRC Press, 2006, ch. 7 (distribution of internal
   loading).
.. [3] P. D. McFadden and J. D. Smith, "Model for the vibration produced by a single point
   defect in a rolling element bearing," *J. Sound Vib.*, vol. 96, no. 1, pp. 69-82, 1984,
   doi: 10.1016/0022-460X(84)90595-9.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

__all__ = ["DefectOrders", "ball_load_n", "defect_orders", "max_ball_load_n"]


class DefectOrders(NamedTuple):
    """Defect frequencies per unit shaft frequency (shaft orders) [-]."""

    ftf: float
    bpfo: float
    bpfi: float
    bsf: float


def defect_orders(
    n_rolling: int, rolling_diameter_m: float, pitch_diameter_m: float, contact_angle_rad: float
) -> DefectOrders:
    """Cage, outer-race, inner-race and ball-spin frequencies in shaft orders.

    Parameters
    ----------
    n_rolling : int
        Number of rolling elements ``n``. [-]
    rolling_diameter_m : float
        Ball (roller) diameter ``d``. [m]
    pitch_diameter_m : float
        Pitch diameter ``D``. [m]
    contact_angle_rad : float
        Contact angle ``phi`` (0 for a radially loaded deep-groove ball bearing). [rad]

    Returns
    -------
    DefectOrders
        ``(ftf, bpfo, bpfi, bsf)``, each a multiple of the shaft frequency. [-]

    Notes
    -----
    Eq. (1)-(4) in [1]_ (inner ring rotating, outer ring stationary, no slip):

    .. math::
        FTF = \\frac{f_r}{2}\\left(1 - \\frac{d}{D}\\cos\\phi\\right), \\quad
        BPFO = n\\,FTF, \\quad
        BPFI = \\frac{n f_r}{2}\\left(1 + \\frac{d}{D}\\cos\\phi\\right), \\quad
        BSF = \\frac{D f_r}{2 d}\\left(1 - \\left(\\frac{d}{D}\\cos\\phi\\right)^2\\right)

    A real bearing slips by 1-2 % ([1]_ sec. 2.2), so measured lines sit slightly lower.

    Examples
    --------
    >>> o = defect_orders(9, 7.94e-3, 39.04e-3, 0.0)  # SKF 6205 of the CWRU data set
    >>> round(o.bpfo, 4), round(o.bpfi, 4), round(o.bsf, 4), round(o.ftf, 4)
    (3.5848, 5.4152, 2.3567, 0.3983)
    """
    ratio = rolling_diameter_m / pitch_diameter_m * np.cos(contact_angle_rad)
    ftf = 0.5 * (1.0 - ratio)
    return DefectOrders(
        ftf=float(ftf),
        bpfo=float(n_rolling * ftf),
        bpfi=float(0.5 * n_rolling * (1.0 + ratio)),
        bsf=float(pitch_diameter_m / (2.0 * rolling_diameter_m) * (1.0 - ratio**2)),
    )


def max_ball_load_n(radial_load_n: Any, n_rolling: int, contact_angle_rad: float) -> Any:
    """Load on the most heavily loaded ball (Stribeck's formula with clearance).

    Parameters
    ----------
    radial_load_n : array_like
        Radial load on the bearing (magnitude). [N]
    n_rolling : int
        Number of balls. [-]
    contact_angle_rad : float
        Contact angle. [rad]

    Returns
    -------
    ndarray
        ``Q_max``. [N]

    Notes
    -----
    [2]_ ch. 7: ``Q_max = 5 F_r / (n cos phi)``, Stribeck's 4.37 raised to 5 for the nominal
    radial clearance of a ball bearing.

    Examples
    --------
    >>> float(max_ball_load_n(900.0, 9, 0.0))
    500.0
    """
    return (
        5.0 * np.asarray(radial_load_n, dtype=np.float64) / (n_rolling * np.cos(contact_angle_rad))
    )


def ball_load_n(
    angle_from_load_rad: Any, max_load_n: Any, load_factor: float = 0.5, exponent: float = 1.5
) -> Any:
    """Load of a ball at an angle from the load direction (load-zone distribution).

    Parameters
    ----------
    angle_from_load_rad : array_like
        Angle between the ball and the radial load direction. [rad]
    max_load_n : array_like
        Load of the ball on the load line, ``Q_max`` (:func:`max_ball_load_n`). [N]
    load_factor : float
        Load distribution factor ``epsilon`` (0.5: zero clearance, a 180 deg load zone). [-]
    exponent : float
        Load-deflection exponent (1.5 for point contact, 10/9 for line contact). [-]

    Returns
    -------
    ndarray
        Ball load, 0 outside the load zone. [N]

    Notes
    -----
    Stribeck-Harris distribution ([2]_ ch. 7; used for defect impact amplitudes in [3]_):

    .. math:: Q(\\psi) = Q_{max}\\left[1 - \\frac{1}{2\\epsilon}(1 - \\cos\\psi)\\right]^{n}

    Examples
    --------
    >>> [round(float(q), 4) for q in ball_load_n(np.array([0.0, np.pi / 3, np.pi]), 100.0)]
    [100.0, 35.3553, 0.0]
    """
    psi = np.asarray(angle_from_load_rad, dtype=np.float64)
    base = 1.0 - (1.0 - np.cos(psi)) / (2.0 * load_factor)
    return np.asarray(max_load_n) * np.clip(base, 0.0, None) ** exponent
