"""Vibroacoustic chain kernels: pressure loads on the plates, shaft-bearing reactions, the modal
receptance of modal superposition and the sound pressure of a vibrating surface element.

Frame (docs/vibro.md): ``z`` along the shaft axis, pointing from the valve plate towards the
swash plate / drive flange; piston ``i`` sits at ``(R cos theta_i, R sin theta_i)`` with
``theta_i`` the piston angle of ``000_d20ade2252bb5709.txt`` Fig. 3. With pumpfdi's shaft-angle
convention (angle 0 = outer dead centre of piston 0, delivery for angles in ``(0, pi)``) the
swash plate of ``000`` Fig. 1 (inclined in the ``YZ`` plane) puts the outer dead centre at
``theta = pi / 2``, so ``theta_i = shaft angle + 2 pi i / n + pi / 2`` and the delivering
pistons have ``cos theta_i < 0`` (mean ``M_Y1 < 0``, as in ``000`` sec. 3.4).

All functions are plain NumPy (array or scalar arguments, no state); the trailing axis of the
per-piston arguments is the piston index and is summed.

References
----------
.. [1] "A hybrid lumped parameters/finite element/boundary element model to predict the
   vibroacoustic characteristics of an axial piston pump" (seed ``000_d20ade2252bb5709.txt``).
.. [2] H. Ivantysyn and M. Ivantysynova, *Hydrostatic Pumps and Motors*. New Delhi, India:
   Academic Books International, 2001, ch. 3 (bent-axis kinematics and forces).
.. [3] L. E. Kinsler, A. R. Frey, A. B. Coppens and J. V. Sanders, *Fundamentals of Acoustics*,
   4th ed. New York: Wiley, 2000, sec. 7.4 (simple source) and 7.5 (baffled piston, Rayleigh).
.. [4] D. J. Ewins, *Modal Testing: Theory, Practice and Application*, 2nd ed. Baldock, UK:
   Research Studies Press, 2000, sec. 2.3 (receptance of a viscously damped mode).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pumpfdi.physics.bearings import overhung_shaft_reactions_n

__all__ = [
    "drive_flange_loads",
    "modal_receptance_m_n",
    "monopole_pressure_pa",
    "shaft_bearing_reactions_n",
    "swash_plate_loads",
    "valve_plate_loads",
]


def valve_plate_loads(
    chamber_pressure_pa: Any, piston_area_m2: Any, pitch_radius_m: Any, piston_angle_rad: Any
) -> tuple[Any, Any, Any]:
    """Force and moments of the chamber pressures on the valve plate (``000`` eq. 1).

    Parameters
    ----------
    chamber_pressure_pa : array_like
        Chamber pressures, pistons on the last axis (gauge or absolute: the loads are linear,
        a constant offset adds a constant load). [Pa]
    piston_area_m2 : float
        Piston area ``pi d^2 / 4``. [m2]
    pitch_radius_m : float
        Pitch radius ``R`` of the bores in the cylinder block. [m]
    piston_angle_rad : array_like
        Piston angles ``theta_i`` in the frame of this module, same shape. [rad]

    Returns
    -------
    force_z_n : ndarray
        ``F_Z1`` along the block axis. [N]
    moment_x_n_m : ndarray
        ``M_X1``. [N m]
    moment_y_n_m : ndarray
        ``M_Y1``. [N m]

    Notes
    -----
    Eq. (1) in [1]_:

    .. math::
        F_{Z1} = -\\sum_i \\frac{\\pi}{4} d^2 p_i, \\quad
        M_{X1} = -\\sum_i \\frac{\\pi}{4} d^2 p_i R \\sin\\theta_i, \\quad
        M_{Y1} = \\sum_i \\frac{\\pi}{4} d^2 p_i R \\cos\\theta_i

    i.e. the moments of the forces ``-A p_i e_z`` applied at ``(R cos theta_i, R sin theta_i)``.
    For a bent-axis pump the same expressions hold in the frame of the tilted cylinder block.

    Examples
    --------
    >>> fz, mx, my = valve_plate_loads([1e7, 0.0], 1e-4, 0.04, [np.pi, 0.0])
    >>> float(fz), round(float(my), 6)
    (-1000.0, -40.0)
    """
    f = np.asarray(piston_area_m2) * np.asarray(chamber_pressure_pa, dtype=np.float64)
    th = np.asarray(piston_angle_rad, dtype=np.float64)
    r = np.asarray(pitch_radius_m)
    return -f.sum(axis=-1), -(f * r * np.sin(th)).sum(axis=-1), (f * r * np.cos(th)).sum(axis=-1)


def swash_plate_loads(
    chamber_pressure_pa: Any,
    piston_area_m2: Any,
    pitch_radius_m: Any,
    piston_angle_rad: Any,
    tilt_angle_rad: Any,
) -> tuple[Any, Any, Any, Any]:
    """Forces and moments of the chamber pressures on the swash plate (``000`` eq. 2).

    Parameters
    ----------
    chamber_pressure_pa : array_like
        Chamber pressures, pistons on the last axis. [Pa]
    piston_area_m2 : float
        Piston area. [m2]
    pitch_radius_m : float
        Pitch radius ``R``. [m]
    piston_angle_rad : array_like
        Piston angles ``theta_i``. [rad]
    tilt_angle_rad : float
        Swash-plate inclination ``beta``. [rad]

    Returns
    -------
    force_y_n : ndarray
        ``F_Y2``. [N]
    force_z_n : ndarray
        ``F_Z2``. [N]
    moment_x_n_m : ndarray
        ``M_X2``. [N m]
    moment_y_n_m : ndarray
        ``M_Y2``. [N m]

    Notes
    -----
    Eq. (2) in [1]_ (slipper friction neglected: the plate carries the normal force only):

    .. math::
        F_{Y2} = -\\tan\\beta \\sum_i A p_i, \\quad F_{Z2} = \\sum_i A p_i, \\quad
        M_{X2} = \\frac{1}{\\cos^2\\beta} \\sum_i A p_i R \\sin\\theta_i, \\quad
        M_{Y2} = -\\sum_i A p_i R \\cos\\theta_i

    so that ``F_Z2/F_Z1 = -1``, ``F_Y2/F_Z1 = tan beta``, ``M_X2/M_X1 = -1/cos^2 beta``,
    ``M_Y2/M_Y1 = -1`` ([1]_ sec. 3.1).

    Examples
    --------
    >>> fy, fz, mx, my = swash_plate_loads([1e7], 1e-4, 0.04, [0.5 * np.pi], np.pi / 4)
    >>> round(float(fy), 6), float(fz), round(float(mx), 6)
    (-1000.0, 1000.0, 80.0)
    """
    f = np.asarray(piston_area_m2) * np.asarray(chamber_pressure_pa, dtype=np.float64)
    th = np.asarray(piston_angle_rad, dtype=np.float64)
    r = np.asarray(pitch_radius_m)
    b = np.asarray(tilt_angle_rad)
    total = f.sum(axis=-1)
    mx = (f * r * np.sin(th)).sum(axis=-1) / np.cos(b) ** 2
    return -np.tan(b) * total, total, mx, -(f * r * np.cos(th)).sum(axis=-1)


def drive_flange_loads(
    chamber_pressure_pa: Any,
    piston_area_m2: Any,
    pitch_radius_m: Any,
    piston_angle_rad: Any,
    tilt_angle_rad: Any,
) -> tuple[Any, Any, Any, Any, Any]:
    """Loads of the piston rods on the drive flange of a bent-axis pump (``000`` eq. 2
    generalised).

    Parameters
    ----------
    chamber_pressure_pa : array_like
        Chamber pressures, pistons on the last axis. [Pa]
    piston_area_m2 : float
        Piston area. [m2]
    pitch_radius_m : float
        Radius ``R`` of the rod ball joints on the flange. [m]
    piston_angle_rad : array_like
        Piston angles ``theta_i``. [rad]
    tilt_angle_rad : float
        Bent-axis angle ``alpha`` between shaft and cylinder-block axes. [rad]

    Returns
    -------
    force_y_n : ndarray
        Lateral force on the flange (shaft frame). [N]
    force_z_n : ndarray
        Axial force on the flange. [N]
    moment_x_n_m : ndarray
        Moment about ``x`` at the flange centre. [N m]
    moment_y_n_m : ndarray
        Moment about ``y``. [N m]
    moment_z_n_m : ndarray
        Moment about the shaft axis: the hydraulic torque on the shaft (negative while
        pumping). [N m]

    Notes
    -----
    First-order bent-axis kinematics ([2]_, rod obliquity neglected, as in
    :func:`pumpfdi.physics.kinematics.stroke_amplitude_m`): each rod pushes the flange with
    ``A p_i`` along the block axis ``e_b = (0, sin alpha, cos alpha)`` at the joint
    ``(R cos theta_i, R sin theta_i, 0)``. The moments are ``r x F``:

    .. math::
        F_Y = \\sin\\alpha \\sum_i A p_i, \\quad F_Z = \\cos\\alpha \\sum_i A p_i, \\quad
        M_X = \\cos\\alpha \\sum_i A p_i R \\sin\\theta_i, \\quad
        M_Y = -\\cos\\alpha \\sum_i A p_i R \\cos\\theta_i, \\quad
        M_Z = \\sin\\alpha \\sum_i A p_i R \\cos\\theta_i

    The swash-plate counterpart is [1]_ eq. (2): the lateral force ``tan beta`` there becomes
    ``sin alpha`` here and the flange, unlike the swash plate, passes it to the shaft and its
    bearings. The mean of ``-M_Z`` with half the pistons at ``p`` is ``(n/pi) A p R sin alpha``,
    the displacement per radian times ``p`` (tested).

    Examples
    --------
    >>> out = drive_flange_loads([1e7], 1e-4, 0.04, [np.pi], np.pi / 6)
    >>> [round(float(v), 6) for v in out]
    [500.0, 866.025404, 0.0, 34.641016, -20.0]
    """
    f = np.asarray(piston_area_m2) * np.asarray(chamber_pressure_pa, dtype=np.float64)
    th = np.asarray(piston_angle_rad, dtype=np.float64)
    r = np.asarray(pitch_radius_m)
    a = np.asarray(tilt_angle_rad)
    total = f.sum(axis=-1)
    sin_sum = (f * r * np.sin(th)).sum(axis=-1)
    cos_sum = (f * r * np.cos(th)).sum(axis=-1)
    return (
        np.sin(a) * total,
        np.cos(a) * total,
        np.cos(a) * sin_sum,
        -np.cos(a) * cos_sum,
        np.sin(a) * cos_sum,
    )


def shaft_bearing_reactions_n(
    force_x_n: Any,
    force_y_n: Any,
    moment_x_n_m: Any,
    moment_y_n_m: Any,
    bearing_span_m: Any,
    load_offset_m: Any,
) -> tuple[Any, Any, Any, Any]:
    """Radial loads that two shaft bearings pass to the housing (statics of an overhung shaft).

    Parameters
    ----------
    force_x_n : array_like
        Transverse load on the shaft in ``x`` at the load plane. [N]
    force_y_n : array_like
        Transverse load in ``y``. [N]
    moment_x_n_m : array_like
        Moment about ``x`` applied at the load plane. [N m]
    moment_y_n_m : array_like
        Moment about ``y``. [N m]
    bearing_span_m : float
        Distance ``L`` between the bearing centres. [m]
    load_offset_m : float
        Distance ``a`` from the near bearing to the load plane, outside the span. [m]

    Returns
    -------
    near_x_n : ndarray
        Load of the near bearing (at ``z = 0``) on the housing, ``x``. [N]
    near_y_n : ndarray
        Same, ``y``. [N]
    far_x_n : ndarray
        Load of the far bearing (at ``z = -L``) on the housing, ``x``. [N]
    far_y_n : ndarray
        Same, ``y``. [N]

    Notes
    -----
    Rigid shaft on two simple supports, load at ``z = a`` (statics; e.g. [2]_ ch. 3): the
    reactions on the shaft are

    .. math::
        R_{2x} = (a F_x + M_y)/L, \\; R_{1x} = -F_x - R_{2x}, \\quad
        R_{2y} = (a F_y - M_x)/L, \\; R_{1y} = -F_y - R_{2y}

    and the housing receives ``-R``. The axial load is carried by the locating bearing and is
    not split here. The law is :func:`pumpfdi.physics.bearings.overhung_shaft_reactions_n`
    (the prototype's bearing loads use it too); this is its array form.

    Examples
    --------
    >>> [float(v) for v in shaft_bearing_reactions_n(0.0, 100.0, 0.0, 0.0, 0.1, 0.05)]
    [0.0, 150.0, 0.0, -50.0]
    """
    nx, ny, fx, fy = overhung_shaft_reactions_n(
        np.asarray(force_x_n, dtype=np.float64),
        np.asarray(force_y_n, dtype=np.float64),
        np.asarray(moment_x_n_m, dtype=np.float64),
        np.asarray(moment_y_n_m, dtype=np.float64),
        np.asarray(bearing_span_m, dtype=np.float64),
        np.asarray(load_offset_m, dtype=np.float64),
    )
    return nx, ny, 0.0 + fx, 0.0 + fy


def modal_receptance_m_n(
    angular_frequency_rad_s: Any,
    natural_frequency_rad_s: Any,
    damping_ratio: Any,
    modal_mass_kg: Any,
) -> Any:
    """Receptance of one viscously damped mode: modal coordinate per unit modal force.

    Parameters
    ----------
    angular_frequency_rad_s : array_like
        Excitation angular frequency ``omega``. [rad/s]
    natural_frequency_rad_s : float
        Undamped natural frequency ``omega_n``. [rad/s]
    damping_ratio : float
        Modal viscous damping ratio ``zeta`` (``000`` sec. 4.2: 5 % global damping). [-]
    modal_mass_kg : float
        Modal mass ``m_n`` of the mode shape's scaling. [kg]

    Returns
    -------
    ndarray
        Complex receptance ``P_n / (psi_n^T F)``. [m/N]

    Notes
    -----
    Eq. (4) in [1]_, ``P_n = (1/m_n) (lambda_n^2 - omega^2)^{-1} psi_n^T F``, with the pole of
    a viscously damped mode written out ([4]_ sec. 2.3):

    .. math::
        \\frac{P_n}{\\psi_n^T F} = \\frac{1}{m_n(\\omega_n^2 - \\omega^2
            + 2 j \\zeta_n \\omega_n \\omega)}

    Eq. (5) superposes the modes (``u = sum_n psi_n P_n``) and eq. (6) differentiates
    (``v = j omega u``, ``a = -omega^2 u``).

    Examples
    --------
    >>> h = modal_receptance_m_n(0.0, 100.0, 0.05, 2.0)  # static: 1 / k
    >>> complex(h) == 1.0 / (2.0 * 100.0**2)
    True
    >>> round(float(abs(modal_receptance_m_n(100.0, 100.0, 0.05, 1.0))) * 1e3, 6)  # 1/(2 zeta k)
    1.0
    """
    w = np.asarray(angular_frequency_rad_s, dtype=np.float64)
    wn = np.asarray(natural_frequency_rad_s, dtype=np.float64)
    z = np.asarray(damping_ratio, dtype=np.float64)
    return 1.0 / (np.asarray(modal_mass_kg) * (wn**2 - w**2 + 2j * z * wn * w))


def monopole_pressure_pa(
    angular_frequency_rad_s: Any,
    volume_velocity_m3_s: Any,
    distance_m: Any,
    air_density_kg_m3: Any = 1.29,
    sound_speed_m_s: Any = 340.0,
) -> Any:
    """Complex sound pressure of a simple (monopole) source in free field.

    Parameters
    ----------
    angular_frequency_rad_s : array_like
        Angular frequency. [rad/s]
    volume_velocity_m3_s : array_like
        Complex volume velocity ``Q = v_n S`` of the surface element. [m3/s]
    distance_m : array_like
        Distance from the element to the field point. [m]
    air_density_kg_m3 : float
        Air density (``000`` sec. 5.1: 1.29 kg/m3). [kg/m3]
    sound_speed_m_s : float
        Speed of sound (``000`` sec. 5.1: 340 m/s at about 15 degC). [m/s]

    Returns
    -------
    ndarray
        Complex pressure amplitude (``exp(j omega t)`` convention). [Pa]

    Notes
    -----
    Simple source ([3]_ sec. 7.4):

    .. math:: p = \\frac{j \\omega \\rho_0 Q}{4 \\pi r} e^{-j k r}, \\quad k = \\omega / c

    Summed over small surface elements (and their images in a reflecting plane) it is the
    equivalent-source stand-in of the boundary-element model of [1]_ sec. 5: the Rayleigh
    integral of a baffled surface is twice this (``2 pi r`` in the denominator, [3]_ sec. 7.5);
    the free-field form suits a compact closed housing, whose opposite faces' elements cancel
    as they should at low ``k a``. The surface-pressure (dipole) term of the
    Kirchhoff-Helmholtz integral is neglected.

    Examples
    --------
    >>> round(float(abs(monopole_pressure_pa(1000.0, 1e-4, 1.0))), 6)  # 1000 * 1.29 * 1e-4 / 4 pi
    0.010265
    """
    w = np.asarray(angular_frequency_rad_s, dtype=np.float64)
    r = np.asarray(distance_m, dtype=np.float64)
    k = w / np.asarray(sound_speed_m_s)
    q = np.asarray(volume_velocity_m3_s)
    return 1j * w * np.asarray(air_density_kg_m3) * q * np.exp(-1j * k * r) / (4.0 * np.pi * r)
