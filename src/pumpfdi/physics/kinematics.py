"""Piston kinematics and ideal (leak-free, incompressible) flow of axial-piston pumps.

Convention (docs/physics_api.md): shaft angle ``theta = 0`` is the outer dead centre (chamber
volume maximum) of piston 0; piston ``i`` sits at ``theta + 2*pi*i/n``. For ``theta`` in
``(0, pi)`` the chamber shrinks, i.e. the piston delivers (towards port A for positive speed).
The piston *position* is its travel into the bore from the outer dead centre,
``x = a (1 - cos theta)``, with the stroke amplitude ``a`` (half the stroke) set by the
kinematics kind: ``R tan(gamma)`` for a swash plate (``002_32ae803d20fa2a0a.txt`` eq. 3) and
``R sin(alpha)`` for a bent axis (first-order bent-axis kinematics, rod obliquity neglected).

The kernels (``KERNELS``) are plain NumPy arithmetic that also compiles with ``numba.njit``; the
model-choice registry (``KINEMATICS``) and the whole-pump flow functions are Python level.

References
----------
.. [1] "Multidisciplinary design optimization of a
   swash-plate axial piston pump," *Applied Sciences*, vol. 6, no. 12, p. 399, 2016,
   doi: 10.3390/app6120399. (seed ``002_32ae803d20fa2a0a.txt``)
.. [2] H. Ivantysyn and M. Ivantysynova, *Hydrostatic Pumps and Motors*. New Delhi, India:
   Academic Books International, 2001, ch. 3.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final, NamedTuple

import numpy as np
import numpy.typing as npt

from pumpfdi.errors import ConfigError
from pumpfdi.physics._smooth import jitable

__all__ = [
    "KERNELS",
    "KINEMATICS",
    "FlowRipple",
    "KinematicsMethod",
    "chamber_volume_m3",
    "chamber_volume_rate_m3_s",
    "displacement_m3_rad",
    "flow_ripple",
    "kinematics_methods",
    "piston_position_m",
    "piston_velocity_m_s",
    "stroke_amplitude_m",
    "theoretical_flow_m3_s",
]


@dataclass(frozen=True)
class KinematicsMethod:
    """One kinematics kind: how the tilt angle sets the stroke amplitude.

    Attributes
    ----------
    name : str
        Registry key.
    stroke_factor : callable
        ``a / R`` as a function of the tilt angle [rad] (``np.tan`` or ``np.sin``).
    formula : str
        Human-readable law.
    reference : str
        Source of the law.
    max_tilt_rad : float
        Upper end of the validity range of the tilt angle. [rad]
    """

    name: str
    stroke_factor: Callable[[Any], Any]
    formula: str
    reference: str
    max_tilt_rad: float


#: Kinematics kinds, keyed by name (``kinematics_methods()`` lists the keys).
KINEMATICS: Final[dict[str, KinematicsMethod]] = {
    "swash-plate": KinematicsMethod(
        name="swash-plate",
        stroke_factor=np.tan,
        formula="a = R tan(gamma)",
        reference="002_32ae803d20fa2a0a.txt eq. 1-3",
        # swash plates are built up to about 20 deg; 30 deg bounds the validity here
        max_tilt_rad=float(np.deg2rad(30.0)),
    ),
    "bent-axis": KinematicsMethod(
        name="bent-axis",
        stroke_factor=np.sin,
        formula="a = R sin(alpha)",
        reference="Ivantysyn & Ivantysynova (2001) ch. 3, rod obliquity neglected",
        # bent-axis units reach 40-45 deg; first-order kinematics assumed valid to 45 deg
        max_tilt_rad=float(np.deg2rad(45.0)),
    ),
}


def kinematics_methods() -> tuple[str, ...]:
    """Names of the available kinematics kinds.

    Returns
    -------
    tuple of str
        Keys of ``KINEMATICS``.

    Examples
    --------
    >>> kinematics_methods()
    ('swash-plate', 'bent-axis')
    """
    return tuple(KINEMATICS)


def stroke_amplitude_m(pitch_radius_m: float, tilt_angle_rad: float, kind: str) -> float:
    """Stroke amplitude (half the piston stroke) of a pump of the given kinematics kind.

    Parameters
    ----------
    pitch_radius_m : float
        Radius of the piston pitch circle ``R``. [m]
    tilt_angle_rad : float
        Swash-plate inclination ``gamma`` or bent-axis angle ``alpha``. [rad]
    kind : str
        One of :func:`kinematics_methods`.

    Returns
    -------
    float
        ``a = R tan(gamma)`` (swash plate) or ``R sin(alpha)`` (bent axis). [m]

    Raises
    ------
    ConfigError
        Unknown ``kind``, or a radius/angle outside the validity range.

    Notes
    -----
    Swash plate, Eq. (1)-(3) in [1]_: ``H = R tan(gamma) (1 - cos psi)``, so the stroke is
    ``2 R tan(gamma)``. Bent axis (first order, [2]_): the piston-rod ball joints sit on a
    circle of radius ``R`` of the tilted drive flange, giving ``2 R sin(alpha)``.

    .. math:: a = R \\tan\\gamma \\quad\\text{or}\\quad a = R \\sin\\alpha

    References
    ----------
    .. [1] "Multidisciplinary design optimization of a swash-plate axial piston
       pump," *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.
    .. [2] H. Ivantysyn and M. Ivantysynova, *Hydrostatic Pumps and Motors*. Academic Books
       International, 2001.

    Examples
    --------
    >>> round(stroke_amplitude_m(0.029, float(np.deg2rad(12.5)), "swash-plate") * 1e3, 3)
    6.429
    """
    if kind not in KINEMATICS:
        raise ConfigError(f"kind: unknown kinematics {kind!r} (known: {kinematics_methods()})")
    method = KINEMATICS[kind]
    if not pitch_radius_m > 0.0:
        raise ConfigError(f"pitch_radius_m: must be > 0, got {pitch_radius_m!r}")
    if not 0.0 <= tilt_angle_rad <= method.max_tilt_rad:
        raise ConfigError(
            f"tilt_angle_rad: {tilt_angle_rad!r} outside [0, {method.max_tilt_rad:.4f}] "
            f"for {kind!r}"
        )
    return float(pitch_radius_m * method.stroke_factor(tilt_angle_rad))


@jitable
def piston_position_m(shaft_angle_rad: Any, stroke_amplitude_m: Any) -> Any:
    """Piston travel into the bore measured from the outer dead centre.

    Parameters
    ----------
    shaft_angle_rad : float or ndarray
        Angle of this piston from its outer dead centre. [rad]
    stroke_amplitude_m : float or ndarray
        Half the stroke, from :func:`stroke_amplitude_m`. [m]

    Returns
    -------
    float or ndarray
        ``a (1 - cos theta)``, between 0 and ``2 a``. [m]

    Notes
    -----
    Eq. (3) in [1]_ (``H = R tan(gamma) (1 - cos psi)``) with ``a = R tan(gamma)``.

    .. math:: x(\\theta) = a (1 - \\cos\\theta)

    References
    ----------
    .. [1] "Multidisciplinary design optimization of a swash-plate axial piston pump,"
       *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.

    Examples
    --------
    >>> float(piston_position_m(np.pi, 0.005))
    0.01
    """
    return stroke_amplitude_m * (1.0 - np.cos(shaft_angle_rad))


@jitable
def piston_velocity_m_s(
    shaft_angle_rad: Any, shaft_speed_rad_s: Any, stroke_amplitude_m: Any
) -> Any:
    """Piston velocity into the bore (positive while the chamber shrinks).

    Parameters
    ----------
    shaft_angle_rad : float or ndarray
        Angle of this piston from its outer dead centre. [rad]
    shaft_speed_rad_s : float or ndarray
        Shaft speed, signed. [rad/s]
    stroke_amplitude_m : float or ndarray
        Half the stroke. [m]

    Returns
    -------
    float or ndarray
        ``a omega sin theta``. [m/s]

    Notes
    -----
    Eq. (4) in [1]_.

    .. math:: v = \\frac{dx}{dt} = a \\omega \\sin\\theta

    References
    ----------
    .. [1] "Multidisciplinary design optimization of a swash-plate axial piston pump,"
       *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.

    Examples
    --------
    >>> round(float(piston_velocity_m_s(np.pi / 2, 157.0, 0.0064293)), 4)
    1.0094
    """
    return piston_velocity_from_sin_m_s(
        np.sin(shaft_angle_rad), shaft_speed_rad_s, stroke_amplitude_m
    )


@jitable
def piston_velocity_from_sin_m_s(
    sin_angle: Any, shaft_speed_rad_s: Any, stroke_amplitude_m: Any
) -> Any:
    """:func:`piston_velocity_m_s` from the sine of the piston's angle, for a caller that holds
    it (the compiled right-hand side gets the seven sines by one rotation recurrence).

    Parameters
    ----------
    sin_angle : float or ndarray
        Sine of this piston's angle from its outer dead centre. [-]
    shaft_speed_rad_s : float or ndarray
        Shaft speed, signed. [rad/s]
    stroke_amplitude_m : float or ndarray
        Half the stroke. [m]

    Returns
    -------
    float or ndarray
        ``a omega sin theta``. [m/s]

    Examples
    --------
    >>> round(float(piston_velocity_from_sin_m_s(1.0, 157.0, 0.0064293)), 4)
    1.0094
    """
    return stroke_amplitude_m * shaft_speed_rad_s * sin_angle


@jitable
def chamber_volume_m3(
    shaft_angle_rad: Any, stroke_amplitude_m: Any, piston_area_m2: Any, dead_volume_m3: Any
) -> Any:
    """Displacement chamber volume.

    Parameters
    ----------
    shaft_angle_rad : float or ndarray
        Angle of this piston from its outer dead centre. [rad]
    stroke_amplitude_m : float or ndarray
        Half the stroke. [m]
    piston_area_m2 : float or ndarray
        Piston cross-section ``S = pi d^2 / 4``. [m2]
    dead_volume_m3 : float or ndarray
        Volume left at the inner dead centre (bore end, port, kidney share). [m3]

    Returns
    -------
    float or ndarray
        ``V0 + S a (1 + cos theta)``: maximum ``V0 + 2 S a`` at ``theta = 0``. [m3]

    Notes
    -----
    Follows from Eq. (3) in [1]_: ``V = V0 + S (2a - x)``.

    .. math:: V(\\theta) = V_0 + S a (1 + \\cos\\theta)

    References
    ----------
    .. [1] "Multidisciplinary design optimization of a swash-plate axial piston pump,"
       *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.

    Examples
    --------
    >>> float(chamber_volume_m3(np.pi, 0.005, 1e-4, 1e-6))
    1e-06
    """
    return chamber_volume_from_cos_m3(
        np.cos(shaft_angle_rad), stroke_amplitude_m, piston_area_m2, dead_volume_m3
    )


@jitable
def chamber_volume_from_cos_m3(
    cos_angle: Any, stroke_amplitude_m: Any, piston_area_m2: Any, dead_volume_m3: Any
) -> Any:
    """:func:`chamber_volume_m3` from the cosine of the piston's angle, for a caller that holds
    it (the compiled right-hand side gets the seven cosines by one rotation recurrence).

    Parameters
    ----------
    cos_angle : float or ndarray
        Cosine of this piston's angle from its outer dead centre. [-]
    stroke_amplitude_m : float or ndarray
        Half the stroke. [m]
    piston_area_m2 : float or ndarray
        Piston cross-section. [m2]
    dead_volume_m3 : float or ndarray
        Volume left at the inner dead centre. [m3]

    Returns
    -------
    float or ndarray
        ``V0 + S a (1 + cos theta)``. [m3]

    Examples
    --------
    >>> float(chamber_volume_from_cos_m3(-1.0, 0.005, 1e-4, 1e-6))
    1e-06
    """
    return dead_volume_m3 + piston_area_m2 * stroke_amplitude_m * (1.0 + cos_angle)


@jitable
def chamber_volume_rate_m3_s(
    shaft_angle_rad: Any, shaft_speed_rad_s: Any, stroke_amplitude_m: Any, piston_area_m2: Any
) -> Any:
    """Time derivative of the chamber volume (negative while the piston delivers).

    Parameters
    ----------
    shaft_angle_rad : float or ndarray
        Angle of this piston from its outer dead centre. [rad]
    shaft_speed_rad_s : float or ndarray
        Shaft speed, signed. [rad/s]
    stroke_amplitude_m : float or ndarray
        Half the stroke. [m]
    piston_area_m2 : float or ndarray
        Piston cross-section. [m2]

    Returns
    -------
    float or ndarray
        ``dV/dt = -S a omega sin theta``. [m3/s]

    Notes
    -----
    The per-piston theoretical flow of Eq. (7) in [1]_ is ``q_i = -dV/dt``.

    .. math:: \\dot V = -S a \\omega \\sin\\theta

    References
    ----------
    .. [1] "Multidisciplinary design optimization of a swash-plate axial piston pump,"
       *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.

    Examples
    --------
    >>> round(float(chamber_volume_rate_m3_s(np.pi / 2, 100.0, 0.005, 1e-4)), 12)
    -5e-05
    """
    return chamber_volume_rate_from_sin_m3_s(
        np.sin(shaft_angle_rad), shaft_speed_rad_s, stroke_amplitude_m, piston_area_m2
    )


@jitable
def chamber_volume_rate_from_sin_m3_s(
    sin_angle: Any, shaft_speed_rad_s: Any, stroke_amplitude_m: Any, piston_area_m2: Any
) -> Any:
    """:func:`chamber_volume_rate_m3_s` from the sine of the piston's angle, for a caller that
    holds it (the compiled right-hand side).

    Parameters
    ----------
    sin_angle : float or ndarray
        Sine of this piston's angle from its outer dead centre. [-]
    shaft_speed_rad_s : float or ndarray
        Shaft speed, signed. [rad/s]
    stroke_amplitude_m : float or ndarray
        Half the stroke. [m]
    piston_area_m2 : float or ndarray
        Piston cross-section. [m2]

    Returns
    -------
    float or ndarray
        ``dV/dt = -S a omega sin theta``. [m3/s]

    Examples
    --------
    >>> round(float(chamber_volume_rate_from_sin_m3_s(1.0, 100.0, 0.005, 1e-4)), 12)
    -5e-05
    """
    return -piston_area_m2 * stroke_amplitude_m * shaft_speed_rad_s * sin_angle


@jitable
def displacement_m3_rad(n_pistons: Any, piston_area_m2: Any, stroke_amplitude_m: Any) -> Any:
    """Geometric displacement per radian of shaft rotation.

    Parameters
    ----------
    n_pistons : float or ndarray
        Number of pistons ``N``. [-]
    piston_area_m2 : float or ndarray
        Piston cross-section. [m2]
    stroke_amplitude_m : float or ndarray
        Half the stroke. [m]

    Returns
    -------
    float or ndarray
        ``N S 2a / (2 pi)``. [m3/rad]

    Notes
    -----
    Eq. (9) in [1]_ (``Q = S H_max N n0``, ``H_max = 2a``) divided by ``2 pi n0``.

    .. math:: D = \\frac{N S (2 a)}{2\\pi}

    References
    ----------
    .. [1] "Multidisciplinary design optimization of a swash-plate axial piston pump,"
       *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.

    Examples
    --------
    >>> round(float(displacement_m3_rad(10.0, 1e-4, 0.005)) * 2 * np.pi * 1e6, 6)
    10.0
    """
    return n_pistons * piston_area_m2 * stroke_amplitude_m / np.pi


#: Kernels of this module (compiled by the prototype with ``numba.njit``).
KERNELS: Final = (
    piston_position_m,
    piston_velocity_m_s,
    chamber_volume_m3,
    chamber_volume_rate_m3_s,
    displacement_m3_rad,
)


def _check_n_pistons(n_pistons: int) -> int:
    if isinstance(n_pistons, bool) or int(n_pistons) != n_pistons or n_pistons < 1:
        raise ConfigError(f"n_pistons: must be a positive integer, got {n_pistons!r}")
    return int(n_pistons)


def theoretical_flow_m3_s(
    shaft_angle_rad: npt.ArrayLike,
    shaft_speed_rad_s: float,
    n_pistons: int,
    piston_area_m2: float,
    stroke_amplitude_m: float,
) -> npt.NDArray[np.float64]:
    """Ideal instantaneous flow out of the delivery port (port A).

    Valve-plate switching exactly at the dead centres, no leakage, no compressibility: the
    port collects ``-dV_i/dt`` of every piston whose angle lies in ``(0, pi)``.

    Parameters
    ----------
    shaft_angle_rad : array_like
        Shaft angle (piston 0 from its outer dead centre). [rad]
    shaft_speed_rad_s : float
        Shaft speed, signed; negative speed gives negative flow (port A sucks). [rad/s]
    n_pistons : int
        Number of pistons ``N``. [-]
    piston_area_m2 : float
        Piston cross-section. [m2]
    stroke_amplitude_m : float
        Half the stroke. [m]

    Returns
    -------
    ndarray
        Flow out of port A, same shape as ``shaft_angle_rad``. [m3/s]

    Raises
    ------
    ConfigError
        ``n_pistons`` not a positive integer.

    Notes
    -----
    Eq. (7)-(8) in [1]_, summing over the pistons connected to the high-pressure kidney:

    .. math:: Q(\\theta) = S a \\omega \\sum_{i=0}^{N-1}
        \\max\\left(0, \\sin\\left(\\theta + \\frac{2\\pi i}{N}\\right)\\right)

    References
    ----------
    .. [1] "Multidisciplinary design optimization of a swash-plate axial piston pump,"
       *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.

    Examples
    --------
    >>> round(float(theoretical_flow_m3_s(np.pi / 2, 100.0, 1, 1e-4, 0.005)), 12)
    5e-05
    """
    n = _check_n_pistons(n_pistons)
    theta = np.asarray(shaft_angle_rad, dtype=np.float64)
    phase = 2.0 * np.pi * np.arange(n) / n
    s = np.sin(theta[..., np.newaxis] + phase)
    k = piston_area_m2 * stroke_amplitude_m * shaft_speed_rad_s
    out: npt.NDArray[np.float64] = k * np.maximum(s, 0.0).sum(axis=-1)
    return out


class FlowRipple(NamedTuple):
    """Extremes, mean and ripple rate of the ideal delivery flow (``002`` eq. 10-14)."""

    q_max_m3_s: float
    q_min_m3_s: float
    q_mean_m3_s: float
    ripple_rate: float


def flow_ripple(
    shaft_speed_rad_s: float, n_pistons: int, piston_area_m2: float, stroke_amplitude_m: float
) -> FlowRipple:
    """Maximum, minimum and mean ideal flow and the ripple rate, in closed form.

    Parameters
    ----------
    shaft_speed_rad_s : float
        Shaft speed; the magnitude is used. [rad/s]
    n_pistons : int
        Number of pistons ``N``. [-]
    piston_area_m2 : float
        Piston cross-section. [m2]
    stroke_amplitude_m : float
        Half the stroke. [m]

    Returns
    -------
    FlowRipple
        ``q_max_m3_s``, ``q_min_m3_s``, ``q_mean_m3_s`` [m3/s] and ``ripple_rate`` =
        ``(q_max - q_min) / q_max`` [-] (Eq. (14) in [1]_; divide by ``q_mean`` instead for the
        other common definition).

    Raises
    ------
    ConfigError
        ``n_pistons`` not a positive integer.

    Notes
    -----
    With ``k = S a |omega|`` and ``beta = pi / N``, Eq. (10)-(14) in [1]_ count, for even
    ``N``, ``N/2`` pistons on the delivery side at the maximum (``psi_1 = beta``) and at the
    minimum (``psi_1 = 0``), so

    .. math:: Q_{max} = \\frac{k}{\\sin\\beta},\\quad Q_{min} = \\frac{k\\cos\\beta}{\\sin\\beta},
        \\quad \\sigma = 1 - \\cos\\beta = 2\\sin^2(\\beta/2).

    For odd ``N`` the delivery side holds alternately ``(N+1)/2`` and ``(N-1)/2`` pistons, the
    ripple period halves to ``pi/N`` and ``beta`` is replaced by ``beta/2``:
    ``Q_max = k / (2 sin(beta/2))``, ``sigma = 1 - cos(beta/2)`` [2]_ (``N = 1``: ``Q_max = k``,
    ``Q_min = 0``). The mean is Eq. (9)/(12), ``Q_mean = k N / pi``. For ``N = 10`` the closed
    form gives ``sigma = 4.894 %``; the 4.91 % printed in Eq. (14) of [1]_ is
    ``(32.35 - 30.76) / 32.35`` from its rounded flows.

    References
    ----------
    .. [1] "Multidisciplinary design optimization of a swash-plate axial piston pump,"
       *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.
    .. [2] H. Ivantysyn and M. Ivantysynova, *Hydrostatic Pumps and Motors*. Academic Books
       International, 2001, sec. 3.

    Examples
    --------
    >>> round(flow_ripple(157.0, 10, 1.6513e-4, 6.4293e-3).ripple_rate, 5)
    0.04894
    """
    n = _check_n_pistons(n_pistons)
    k = piston_area_m2 * stroke_amplitude_m * abs(shaft_speed_rad_s)
    mean = k * n / np.pi
    if n == 1:
        q_max, q_min = k, 0.0
    elif n % 2 == 0:
        beta = np.pi / n
        q_max, q_min = k / np.sin(beta), k * np.cos(beta) / np.sin(beta)
    else:
        half = np.pi / (2 * n)
        q_max, q_min = k / (2.0 * np.sin(half)), k * np.cos(half) / (2.0 * np.sin(half))
    ripple = (q_max - q_min) / q_max if q_max > 0.0 else 0.0
    return FlowRipple(float(q_max), float(q_min), float(mean), float(ripple))
