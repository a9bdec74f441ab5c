"""Rolling-bearing friction: the SKF model, regularised through zero speed.

``003_d91e7a90c08e2f43.txt`` eq. 1-2 ("Friction in barrel ball bearings") is the short form of the
SKF friction model [1]_ [2]_: a speed-dependent rolling moment ``M_r = k_r (nu N)^0.6`` and a
speed-independent sliding moment ``M_s = k_s mu``, both load dependent. This module implements the
full model of the catalogue,

.. math::

    M = \\phi_{ish}\\,\\phi_{rs}\\,M_{rr} + M_{sl}, \\qquad
    M_{rr} = G_{rr}\\,(\\nu n)^{0.6}, \\qquad M_{sl} = G_{sl}\\,\\mu_{sl}

with the load-dependent variables ``G_rr``, ``G_sl`` of each bearing type (catalogue table
"geometric and load dependent variables"), the inlet-shear-heating factor ``phi_ish``, the
kinematic-replenishment/starvation factor ``phi_rs`` and the boundary/EHL mixing of the sliding
friction coefficient. The catalogue's seal moment (open bearings assumed) and drag losses
(they need the oil level of a bath; the pump's bearings run flooded in case fluid, which the
catalogue does not cover) are not included.

Units: the catalogue formulas hold with ``n`` in r/min, ``nu`` in mm2/s, diameters in mm, loads in
N and moments in N mm; the kernels take SI arguments and convert at their boundary only.

Zero speed: an EHA pump reverses (0 -> 10000 rpm -> 0 in 0.3 s, ``003``). The catalogue model is
for steady rotation; here every speed-dependent term uses ``|omega|_s = sqrt(omega^2 + eps^2)``
and the torque direction ``-omega/|omega|_s``, so the torque is odd in speed, opposes rotation,
is continuous through zero and has the finite slope ``-M(eps)/eps`` there (assumed
regularisation; no breakaway/static friction is modelled, ``003`` notes the lack of published
data for this regime).

Model choice is the Python-level registry ``BEARINGS`` (query ``bearing_methods()``); each entry
holds the catalogue constants and names the moment kernel of its bearing type. All kernels are in
``KERNELS`` and compile with ``numba.njit``.

References
----------
.. [1] SKF Group, "Friction: the SKF model for calculating the frictional moment," in *General
   Catalogue*, 6000/I EN. Gothenburg, Sweden: SKF, 2008, pp. 87-103.
.. [2] SKF Group, *Rolling Bearings*, PUB BU/P1 17000 EN. Gothenburg, Sweden: SKF, 2018.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any, Final

import numpy as np

from pumpfdi.errors import ConfigError
from pumpfdi.physics._smooth import jitable, smooth_abs, smooth_sign

__all__ = [
    "BEARINGS",
    "KERNELS",
    "BearingType",
    "angular_contact_ball_moments_n_m",
    "bearing_friction_torque_n_m",
    "bearing_methods",
    "bent_axis_shaft_bearing_loads_n",
    "deep_groove_ball_moments_n_m",
    "inlet_shear_heating_factor",
    "kinematic_replenishment_factor",
    "overhung_shaft_reactions_n",
    "skf_friction_torque_n_m",
    "sliding_friction_coefficient",
    "swash_plate_shaft_bearing_loads_n",
    "tapered_roller_moments_n_m",
]

_RAD_S_TO_RPM: Final = 60.0 / (2.0 * np.pi)  # catalogue speed unit r/min
_M2_S_TO_MM2_S: Final = 1e6  # catalogue viscosity unit mm2/s
_M_TO_MM: Final = 1e3  # catalogue length unit mm
_NMM_TO_NM: Final = 1e-3  # catalogue moment unit N mm
_LOAD_EPS_N: Final = 1e-3  # regularises |F| (1 mN, negligible against any bearing load)

#: Default speed regularisation width: 1 rad/s (9.5 r/min), below the 10-100 r/min that
#: ``003`` calls "very low velocity" (assumed).
DEFAULT_SPEED_SMOOTHING_RAD_S: Final = 1.0


@jitable
def _speed_rpm(shaft_speed_rad_s: Any, speed_smoothing_rad_s: Any) -> Any:
    # Regularised |speed| in the catalogue unit r/min.
    return smooth_abs(shaft_speed_rad_s, speed_smoothing_rad_s) * _RAD_S_TO_RPM


@jitable
def inlet_shear_heating_factor(
    shaft_speed_rad_s: Any,
    kinematic_viscosity_m2_s: Any,
    mean_diameter_m: Any,
    speed_smoothing_rad_s: Any,
) -> Any:
    """SKF inlet shear heating reduction factor ``phi_ish``.

    Parameters
    ----------
    shaft_speed_rad_s : float or ndarray
        Inner-ring speed relative to the outer ring (sign ignored). [rad/s]
    kinematic_viscosity_m2_s : float or ndarray
        Kinematic viscosity of the lubricant at operating temperature. [m2/s]
    mean_diameter_m : float or ndarray
        Bearing mean diameter ``dm = (d + D)/2``. [m]
    speed_smoothing_rad_s : float or ndarray
        Regularisation width of ``|speed|``. [rad/s]

    Returns
    -------
    float or ndarray
        Factor in (0, 1]. [-]

    Notes
    -----
    .. math::

        \\phi_{ish} = \\frac{1}{1 + 1.84\\times10^{-9}\\,(n\\,d_m)^{1.28}\\,\\nu^{0.64}}

    with ``n`` [r/min], ``dm`` [mm], ``nu`` [mm2/s] (SKF [1]_, "Inlet shear heating reduction
    factor"; ``003_d91e7a90c08e2f43.txt`` eq. 1 omits it).

    References
    ----------
    .. [1] SKF Group, *General Catalogue*, 6000/I EN. Gothenburg, Sweden: SKF, 2008, p. 97.

    Examples
    --------
    >>> round(float(inlet_shear_heating_factor(314.159, 20e-6, 0.0335, 1.0)), 4)
    0.9693
    """
    n = _speed_rpm(shaft_speed_rad_s, speed_smoothing_rad_s)
    nu = kinematic_viscosity_m2_s * _M2_S_TO_MM2_S
    dm = mean_diameter_m * _M_TO_MM
    return 1.0 / (1.0 + 1.84e-9 * (n * dm) ** 1.28 * nu**0.64)


@jitable
def kinematic_replenishment_factor(
    shaft_speed_rad_s: Any,
    kinematic_viscosity_m2_s: Any,
    bore_m: Any,
    outer_diameter_m: Any,
    k_rs: Any,
    k_z: Any,
    speed_smoothing_rad_s: Any,
) -> Any:
    """SKF kinematic replenishment/starvation reduction factor ``phi_rs``.

    Parameters
    ----------
    shaft_speed_rad_s : float or ndarray
        Inner-ring speed relative to the outer ring (sign ignored). [rad/s]
    kinematic_viscosity_m2_s : float or ndarray
        Kinematic viscosity at operating temperature. [m2/s]
    bore_m : float or ndarray
        Bearing bore diameter ``d``. [m]
    outer_diameter_m : float or ndarray
        Bearing outside diameter ``D``. [m]
    k_rs : float or ndarray
        Replenishment/starvation constant: 3e-8 for low-level oil bath and oil jet, 6e-8 for
        grease and oil-air lubrication (catalogue value for n [r/min], nu [mm2/s], mm). [-]
    k_z : float or ndarray
        Bearing-type geometry constant (``BearingType.k_z``). [-]
    speed_smoothing_rad_s : float or ndarray
        Regularisation width of ``|speed|``. [rad/s]

    Returns
    -------
    float or ndarray
        Factor in (0, 1]. [-]

    Notes
    -----
    .. math::

        \\phi_{rs} = \\exp\\left[-K_{rs}\\,\\nu\\,n\\,(d + D)
                     \\sqrt{\\frac{K_Z}{2(D - d)}}\\right]

    (SKF [1]_, "Kinematic replenishment/starvation reduction factor"; ``n`` [r/min], ``nu``
    [mm2/s], ``d``, ``D`` [mm]). It makes the reduced rolling moment peak versus speed, the shape
    of ``003_d91e7a90c08e2f43.txt`` Fig. 4.

    References
    ----------
    .. [1] SKF Group, *General Catalogue*, 6000/I EN. Gothenburg, Sweden: SKF, 2008, p. 98.

    Examples
    --------
    >>> f = kinematic_replenishment_factor(314.159, 20e-6, 0.020, 0.047, 3e-8, 3.1, 1.0)
    >>> round(float(f), 4)
    0.9715
    """
    n = _speed_rpm(shaft_speed_rad_s, speed_smoothing_rad_s)
    nu = kinematic_viscosity_m2_s * _M2_S_TO_MM2_S
    d = bore_m * _M_TO_MM
    big_d = outer_diameter_m * _M_TO_MM
    return np.exp(-k_rs * nu * n * (d + big_d) * np.sqrt(k_z / (2.0 * (big_d - d))))


@jitable
def sliding_friction_coefficient(
    shaft_speed_rad_s: Any,
    kinematic_viscosity_m2_s: Any,
    mean_diameter_m: Any,
    mu_bl: Any,
    mu_ehl: Any,
    speed_smoothing_rad_s: Any,
) -> Any:
    """SKF sliding friction coefficient with boundary/EHL mixing.

    Parameters
    ----------
    shaft_speed_rad_s : float or ndarray
        Inner-ring speed relative to the outer ring (sign ignored). [rad/s]
    kinematic_viscosity_m2_s : float or ndarray
        Kinematic viscosity at operating temperature. [m2/s]
    mean_diameter_m : float or ndarray
        Bearing mean diameter. [m]
    mu_bl : float or ndarray
        Boundary friction coefficient, about 0.15 (additive dependent). [-]
    mu_ehl : float or ndarray
        Full-film friction coefficient: 0.05 mineral oil, 0.04 synthetic oil, 0.1 transmission
        fluid (ball bearings), 0.002 tapered roller bearings. [-]
    speed_smoothing_rad_s : float or ndarray
        Regularisation width of ``|speed|``. [rad/s]

    Returns
    -------
    float or ndarray
        ``mu_sl``, between ``mu_ehl`` (full film) and ``mu_bl`` (standstill). [-]

    Notes
    -----
    .. math::

        \\mu_{sl} = \\phi_{bl}\\,\\mu_{bl} + (1 - \\phi_{bl})\\,\\mu_{EHL}, \\qquad
        \\phi_{bl} = \\exp\\left[-2.6\\times10^{-8}\\,(n\\,\\nu)^{1.4}\\,d_m\\right]

    (SKF [1]_, "Effect of lubrication on sliding friction"; ``n`` [r/min], ``nu`` [mm2/s],
    ``dm`` [mm]). ``003_d91e7a90c08e2f43.txt`` eq. 2 is ``M_s = k_s mu`` with this ``mu``.

    References
    ----------
    .. [1] SKF Group, *General Catalogue*, 6000/I EN. Gothenburg, Sweden: SKF, 2008,
       section "Sliding frictional moment".

    Examples
    --------
    >>> round(float(sliding_friction_coefficient(0.0, 20e-6, 0.0335, 0.15, 0.04, 1e-9)), 6)
    0.15
    """
    n = _speed_rpm(shaft_speed_rad_s, speed_smoothing_rad_s)
    nu = kinematic_viscosity_m2_s * _M2_S_TO_MM2_S
    dm = mean_diameter_m * _M_TO_MM
    phi_bl = np.exp(-2.6e-8 * (n * nu) ** 1.4 * dm)
    return phi_bl * mu_bl + (1.0 - phi_bl) * mu_ehl


@jitable
def deep_groove_ball_moments_n_m(
    shaft_speed_rad_s: Any,
    kinematic_viscosity_m2_s: Any,
    radial_load_n: Any,
    axial_load_n: Any,
    mean_diameter_m: Any,
    static_load_rating_n: Any,
    axial_load_factor: Any,
    r1: Any,
    r2: Any,
    r3: Any,
    s1: Any,
    s2: Any,
    s3: Any,
    speed_smoothing_rad_s: Any,
) -> Any:
    """Unreduced rolling moment and sliding variable of a deep groove ball bearing.

    Parameters
    ----------
    shaft_speed_rad_s : float or ndarray
        Inner-ring speed relative to the outer ring (sign ignored). [rad/s]
    kinematic_viscosity_m2_s : float or ndarray
        Kinematic viscosity at operating temperature. [m2/s]
    radial_load_n : float or ndarray
        Radial load ``Fr`` (magnitude). [N]
    axial_load_n : float or ndarray
        Axial load ``Fa`` (either direction; its magnitude is used). [N]
    mean_diameter_m : float or ndarray
        Bearing mean diameter ``dm``. [m]
    static_load_rating_n : float or ndarray
        Basic static load rating ``C0`` (product table). [N]
    axial_load_factor : float or ndarray
        Unused for this type (uniform kernel signature). [-]
    r1 : float or ndarray
        Catalogue geometry constant R1 (units for dm [mm], F [N], M [N mm]). [-]
    r2 : float or ndarray
        Catalogue geometry constant R2. [-]
    r3 : float or ndarray
        Unused for this type. [-]
    s1 : float or ndarray
        Catalogue geometry constant S1. [-]
    s2 : float or ndarray
        Catalogue geometry constant S2. [-]
    s3 : float or ndarray
        Unused for this type. [-]
    speed_smoothing_rad_s : float or ndarray
        Regularisation width of ``|speed|``. [rad/s]

    Returns
    -------
    rolling_torque_n_m : float or ndarray
        ``M_rr = G_rr (nu n)^0.6`` before the ``phi_ish``, ``phi_rs`` reductions. [N m]
    sliding_variable_n_m : float or ndarray
        ``G_sl`` (the sliding moment is ``G_sl mu_sl``). [N m]

    Notes
    -----
    SKF [1]_ table 2a, deep groove ball bearings (dm [mm], F [N], n [r/min], nu [mm2/s]):

    .. math::

        \\alpha_F = 24.6\\,(F_a/C_0)^{0.24}\\ [^\\circ], \\qquad
        G_{rr} = R_1 d_m^{1.96}\\left(F_r + \\frac{R_2}{\\sin\\alpha_F}F_a\\right)^{0.54}

        G_{sl} = S_1 d_m^{-0.145}\\left(F_r^5 + \\frac{S_2 d_m^{1.5}}{\\sin\\alpha_F}F_a^4
                 \\right)^{1/3}\\ (F_a > 0), \\qquad
        G_{sl} = S_1 d_m^{-0.26} F_r^{5/3}\\ (F_a = 0)

    ``G_rr`` is continuous at ``Fa = 0``; the catalogue's two ``G_sl`` branches are not (their
    ``dm`` exponents differ) and are blended with the weight ``x^2/(1 + x^2)``,
    ``x = |Fa| / (0.001 Fr + 0.1 N)``: the weight of the ``Fa > 0`` branch exceeds 0.99 once
    ``|Fa|`` exceeds about 1 % of ``Fr`` and 0.9999 at 10 % (assumed regularisation).

    References
    ----------
    .. [1] SKF Group, *General Catalogue*, 6000/I EN. Gothenburg, Sweden: SKF, 2008, table 2a.

    Examples
    --------
    >>> m_rr, g_sl = deep_groove_ball_moments_n_m(314.159, 20e-6, 2000.0, 500.0, 0.0335,
    ...     6550.0, 0.0, 3.9e-7, 1.7, 0.0, 3.23e-3, 36.5, 0.0, 1.0)
    >>> round(float(m_rr), 4), round(float(g_sl), 3)
    (0.0299, 0.628)
    """
    n = _speed_rpm(shaft_speed_rad_s, speed_smoothing_rad_s)
    nu = kinematic_viscosity_m2_s * _M2_S_TO_MM2_S
    dm = mean_diameter_m * _M_TO_MM
    fr = smooth_abs(radial_load_n, _LOAD_EPS_N)
    fa = smooth_abs(axial_load_n, _LOAD_EPS_N)
    sin_af = np.sin(np.deg2rad(24.6 * (fa / static_load_rating_n) ** 0.24))
    g_rr = r1 * dm**1.96 * (fr + r2 / sin_af * fa) ** 0.54
    g_sl_axial = s1 * dm**-0.145 * (fr**5 + s2 * dm**1.5 / sin_af * fa**4) ** (1.0 / 3.0)
    g_sl_radial = s1 * dm**-0.26 * fr ** (5.0 / 3.0)
    x = fa / (1e-3 * fr + 0.1)
    w = x * x / (1.0 + x * x)
    g_sl = w * g_sl_axial + (1.0 - w) * g_sl_radial
    return g_rr * (nu * n) ** 0.6 * _NMM_TO_NM, g_sl * _NMM_TO_NM


@jitable
def angular_contact_ball_moments_n_m(
    shaft_speed_rad_s: Any,
    kinematic_viscosity_m2_s: Any,
    radial_load_n: Any,
    axial_load_n: Any,
    mean_diameter_m: Any,
    static_load_rating_n: Any,
    axial_load_factor: Any,
    r1: Any,
    r2: Any,
    r3: Any,
    s1: Any,
    s2: Any,
    s3: Any,
    speed_smoothing_rad_s: Any,
) -> Any:
    """Unreduced rolling moment and sliding variable of an angular contact ball bearing.

    Parameters
    ----------
    shaft_speed_rad_s : float or ndarray
        Inner-ring speed relative to the outer ring (sign ignored). [rad/s]
    kinematic_viscosity_m2_s : float or ndarray
        Kinematic viscosity at operating temperature. [m2/s]
    radial_load_n : float or ndarray
        Radial load ``Fr`` (magnitude). [N]
    axial_load_n : float or ndarray
        Axial load ``Fa``; magnitude used (a single-row bearing carries thrust one way: the
        arrangement must route it to the right bearing). [N]
    mean_diameter_m : float or ndarray
        Bearing mean diameter ``dm``. [m]
    static_load_rating_n : float or ndarray
        Unused for this type (uniform kernel signature). [N]
    axial_load_factor : float or ndarray
        Unused for this type. [-]
    r1 : float or ndarray
        Catalogue geometry constant R1. [-]
    r2 : float or ndarray
        Catalogue geometry constant R2. [-]
    r3 : float or ndarray
        Catalogue geometry constant R3 (centrifugal load, rolling). [-]
    s1 : float or ndarray
        Catalogue geometry constant S1. [-]
    s2 : float or ndarray
        Catalogue geometry constant S2. [-]
    s3 : float or ndarray
        Catalogue geometry constant S3 (centrifugal load, sliding). [-]
    speed_smoothing_rad_s : float or ndarray
        Regularisation width of ``|speed|``. [rad/s]

    Returns
    -------
    rolling_torque_n_m : float or ndarray
        ``M_rr = G_rr (nu n)^0.6`` before reductions. [N m]
    sliding_variable_n_m : float or ndarray
        ``G_sl``. [N m]

    Notes
    -----
    SKF [1]_ table 2a, angular contact ball bearings (dm [mm], F [N], n [r/min]):

    .. math::

        G_{rr} = R_1 d_m^{1.97}\\left(F_r + F_g + R_2 F_a\\right)^{0.54},\\quad
        F_g = R_3 d_m^4 n^2

        G_{sl} = S_1 d_m^{0.26}\\left[(F_r + F_g)^{4/3} + S_2 F_a^{4/3}\\right],\\quad
        F_g = S_3 d_m^4 n^2

    References
    ----------
    .. [1] SKF Group, *General Catalogue*, 6000/I EN. Gothenburg, Sweden: SKF, 2008, table 2a.

    Examples
    --------
    >>> m_rr, g_sl = angular_contact_ball_moments_n_m(314.159, 20e-6, 2000.0, 500.0, 0.0335,
    ...     0.0, 0.0, 5.03e-7, 1.97, 1.90e-12, 1.30e-2, 0.68, 1.91e-12, 1.0)
    >>> round(float(m_rr), 4), round(float(g_sl), 3)
    (0.0282, 0.915)
    """
    n = _speed_rpm(shaft_speed_rad_s, speed_smoothing_rad_s)
    nu = kinematic_viscosity_m2_s * _M2_S_TO_MM2_S
    dm = mean_diameter_m * _M_TO_MM
    fr = smooth_abs(radial_load_n, _LOAD_EPS_N)
    fa = smooth_abs(axial_load_n, _LOAD_EPS_N)
    dm4n2 = dm**4 * n * n
    g_rr = r1 * dm**1.97 * (fr + r3 * dm4n2 + r2 * fa) ** 0.54
    g_sl = s1 * dm**0.26 * ((fr + s3 * dm4n2) ** (4.0 / 3.0) + s2 * fa ** (4.0 / 3.0))
    return g_rr * (nu * n) ** 0.6 * _NMM_TO_NM, g_sl * _NMM_TO_NM


@jitable
def tapered_roller_moments_n_m(
    shaft_speed_rad_s: Any,
    kinematic_viscosity_m2_s: Any,
    radial_load_n: Any,
    axial_load_n: Any,
    mean_diameter_m: Any,
    static_load_rating_n: Any,
    axial_load_factor: Any,
    r1: Any,
    r2: Any,
    r3: Any,
    s1: Any,
    s2: Any,
    s3: Any,
    speed_smoothing_rad_s: Any,
) -> Any:
    """Unreduced rolling moment and sliding variable of a tapered roller bearing.

    Parameters
    ----------
    shaft_speed_rad_s : float or ndarray
        Inner-ring speed relative to the outer ring (sign ignored). [rad/s]
    kinematic_viscosity_m2_s : float or ndarray
        Kinematic viscosity at operating temperature. [m2/s]
    radial_load_n : float or ndarray
        Radial load ``Fr`` (magnitude). [N]
    axial_load_n : float or ndarray
        Axial load ``Fa`` (magnitude used, see angular contact). [N]
    mean_diameter_m : float or ndarray
        Bearing mean diameter ``dm``. [m]
    static_load_rating_n : float or ndarray
        Unused for this type (uniform kernel signature). [N]
    axial_load_factor : float or ndarray
        Axial load factor ``Y`` of the single-row bearing (product table). [-]
    r1 : float or ndarray
        Catalogue geometry constant R1. [-]
    r2 : float or ndarray
        Catalogue geometry constant R2. [-]
    r3 : float or ndarray
        Unused for this type. [-]
    s1 : float or ndarray
        Catalogue geometry constant S1. [-]
    s2 : float or ndarray
        Catalogue geometry constant S2. [-]
    s3 : float or ndarray
        Unused for this type. [-]
    speed_smoothing_rad_s : float or ndarray
        Regularisation width of ``|speed|``. [rad/s]

    Returns
    -------
    rolling_torque_n_m : float or ndarray
        ``M_rr = G_rr (nu n)^0.6`` before reductions. [N m]
    sliding_variable_n_m : float or ndarray
        ``G_sl``. [N m]

    Notes
    -----
    SKF [1]_ table 2a, tapered roller bearings (dm [mm], F [N]):

    .. math::

        G_{rr} = R_1 d_m^{2.38}\\left(F_r + R_2 Y F_a\\right)^{0.31}, \\qquad
        G_{sl} = S_1 d_m^{0.82}\\left(F_r + S_2 Y F_a\\right)

    References
    ----------
    .. [1] SKF Group, *General Catalogue*, 6000/I EN. Gothenburg, Sweden: SKF, 2008, table 2a.

    Examples
    --------
    >>> m_rr, g_sl = tapered_roller_moments_n_m(314.159, 20e-6, 2000.0, 500.0, 0.036,
    ...     0.0, 1.6, 1.76e-6, 10.9, 0.0, 0.017, 2.0, 0.0, 1.0)
    >>> round(float(m_rr), 4), round(float(g_sl), 3)
    (0.1163, 1.156)
    """
    n = _speed_rpm(shaft_speed_rad_s, speed_smoothing_rad_s)
    nu = kinematic_viscosity_m2_s * _M2_S_TO_MM2_S
    dm = mean_diameter_m * _M_TO_MM
    fr = smooth_abs(radial_load_n, _LOAD_EPS_N)
    fa = smooth_abs(axial_load_n, _LOAD_EPS_N)
    g_rr = r1 * dm**2.38 * (fr + r2 * axial_load_factor * fa) ** 0.31
    g_sl = s1 * dm**0.82 * (fr + s2 * axial_load_factor * fa)
    return g_rr * (nu * n) ** 0.6 * _NMM_TO_NM, g_sl * _NMM_TO_NM


@jitable
def skf_friction_torque_n_m(
    shaft_speed_rad_s: Any,
    kinematic_viscosity_m2_s: Any,
    rolling_torque_n_m: Any,
    sliding_variable_n_m: Any,
    bore_m: Any,
    outer_diameter_m: Any,
    k_rs: Any,
    k_z: Any,
    mu_bl: Any,
    mu_ehl: Any,
    speed_smoothing_rad_s: Any,
) -> Any:
    """Signed SKF friction torque of one bearing on the shaft, regularised through zero speed.

    Parameters
    ----------
    shaft_speed_rad_s : float or ndarray
        Inner-ring (shaft) speed relative to the outer ring, signed. [rad/s]
    kinematic_viscosity_m2_s : float or ndarray
        Kinematic viscosity at operating temperature. [m2/s]
    rolling_torque_n_m : float or ndarray
        Unreduced rolling moment ``G_rr (nu n)^0.6`` of a ``*_moments_n_m`` kernel. [N m]
    sliding_variable_n_m : float or ndarray
        ``G_sl`` of a ``*_moments_n_m`` kernel. [N m]
    bore_m : float or ndarray
        Bore diameter ``d``. [m]
    outer_diameter_m : float or ndarray
        Outside diameter ``D``. [m]
    k_rs : float or ndarray
        Replenishment/starvation constant (see :func:`kinematic_replenishment_factor`). [-]
    k_z : float or ndarray
        Bearing-type geometry constant. [-]
    mu_bl : float or ndarray
        Boundary friction coefficient. [-]
    mu_ehl : float or ndarray
        Full-film friction coefficient. [-]
    speed_smoothing_rad_s : float or ndarray
        Regularisation width of the speed sign and magnitude. [rad/s]

    Returns
    -------
    float or ndarray
        Torque the bearing applies to the shaft: opposite to the speed, odd, continuous, slope
        ``-M(eps)/eps`` at zero speed. [N m]

    Notes
    -----
    .. math::

        T = -\\frac{\\omega}{\\sqrt{\\omega^2 + \\varepsilon^2}}
            \\left(\\phi_{ish}\\,\\phi_{rs}\\,M_{rr} + G_{sl}\\,\\mu_{sl}\\right)

    SKF [1]_ (total moment without seal and drag terms); ``003_d91e7a90c08e2f43.txt`` eq. 1-2 is
    the same structure with the reductions folded into ``k_r``. The power loss is
    ``-T omega >= 0``.

    References
    ----------
    .. [1] SKF Group, *General Catalogue*, 6000/I EN. Gothenburg, Sweden: SKF, 2008, pp. 89-98.

    Examples
    --------
    >>> t = skf_friction_torque_n_m(314.159, 20e-6, 0.0299, 0.628, 0.020, 0.047,
    ...                             3e-8, 3.1, 0.15, 0.04, 1.0)
    >>> round(float(t), 4)
    -0.0543
    """
    dm = 0.5 * (bore_m + outer_diameter_m)
    phi_ish = inlet_shear_heating_factor(
        shaft_speed_rad_s, kinematic_viscosity_m2_s, dm, speed_smoothing_rad_s
    )
    phi_rs = kinematic_replenishment_factor(
        shaft_speed_rad_s,
        kinematic_viscosity_m2_s,
        bore_m,
        outer_diameter_m,
        k_rs,
        k_z,
        speed_smoothing_rad_s,
    )
    mu_sl = sliding_friction_coefficient(
        shaft_speed_rad_s, kinematic_viscosity_m2_s, dm, mu_bl, mu_ehl, speed_smoothing_rad_s
    )
    magnitude = phi_ish * phi_rs * rolling_torque_n_m + sliding_variable_n_m * mu_sl
    return -smooth_sign(shaft_speed_rad_s, speed_smoothing_rad_s) * magnitude


@jitable
def overhung_shaft_reactions_n(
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
    force_x_n : float or ndarray
        Transverse load on the shaft at the load plane, ``x``. [N]
    force_y_n : float or ndarray
        Same, ``y``. [N]
    moment_x_n_m : float or ndarray
        Moment applied at the load plane about ``x``. [N m]
    moment_y_n_m : float or ndarray
        Moment about ``y``. [N m]
    bearing_span_m : float
        Distance ``L`` between the bearing centres. [m]
    load_offset_m : float
        Distance ``a`` from the near bearing to the load plane, outside the span. [m]

    Returns
    -------
    near_x_n : float or ndarray
        Load of the near bearing (at ``z = 0``) on the housing, ``x``. [N]
    near_y_n : float or ndarray
        Same, ``y``. [N]
    far_x_n : float or ndarray
        Load of the far bearing (at ``z = -L``) on the housing, ``x``. [N]
    far_y_n : float or ndarray
        Same, ``y``. [N]

    Notes
    -----
    Rigid shaft on two simple supports, load at ``z = a`` (force and moment balance; e.g.
    Shigley's *Mechanical Engineering Design*, 10th ed., ch. 3, statics of a shaft): the
    reactions on the shaft are

    .. math::
        R_{2x} = (a F_x + M_y)/L, \\; R_{1x} = -F_x - R_{2x}, \\quad
        R_{2y} = (a F_y - M_x)/L, \\; R_{1y} = -F_y - R_{2y}

    and the housing receives ``-R``. The axial load is carried by the locating bearing and is
    not split here. Plain arithmetic: compiles for the right-hand side and broadcasts over
    arrays for the vibroacoustic chain
    (:func:`pumpfdi.physics.vibroacoustics.shaft_bearing_reactions_n`).

    Examples
    --------
    >>> [float(v) for v in overhung_shaft_reactions_n(0.0, 100.0, 0.0, 0.0, 0.1, 0.05)]
    [0.0, 150.0, -0.0, -50.0]
    """
    r2x = (load_offset_m * force_x_n + moment_y_n_m) / bearing_span_m
    r2y = (load_offset_m * force_y_n - moment_x_n_m) / bearing_span_m
    return force_x_n + r2x, force_y_n + r2y, -r2x, -r2y


@jitable
def bent_axis_shaft_bearing_loads_n(
    piston_thrust_n: Any,
    piston_thrust_x_n: Any,
    piston_thrust_y_n: Any,
    tilt_angle_rad: Any,
    pitch_radius_m: Any,
    bearing_span_m: Any,
    load_offset_m: Any,
) -> tuple[Any, Any, Any]:
    """Axial load and the two bearings' radial loads of the piston thrust of a bent-axis pump.

    Parameters
    ----------
    piston_thrust_n : float or ndarray
        Sum of the piston forces ``S = sum F_i`` along the cylinder-block axis. [N]
    piston_thrust_x_n : float or ndarray
        ``sum F_i cos(phi_i)`` (piston angles ``phi_i`` from each piston's outer dead
        centre, the prototype's convention). [N]
    piston_thrust_y_n : float or ndarray
        ``sum F_i sin(phi_i)``. [N]
    tilt_angle_rad : float or ndarray
        Bent-axis angle ``alpha``. [rad]
    pitch_radius_m : float
        Radius ``R`` of the rods' ball joints on the drive flange. [m]
    bearing_span_m : float
        Distance ``L`` between the bearing centres. [m]
    load_offset_m : float
        Distance ``a`` from the near bearing to the drive flange, outside the span. [m]

    Returns
    -------
    axial_n : float or ndarray
        ``cos(alpha) S``: the rods push the drive flange, which is part of the shaft. [N]
    near_radial_n : float or ndarray
        Magnitude of the near bearing's radial load (regularised, ``sqrt(x^2 + y^2 + 1 N^2)``). [N]
    far_radial_n : float or ndarray
        Same for the far bearing. [N]

    Notes
    -----
    Each rod pushes the flange with ``F_i`` along the block axis at its joint on the pitch
    circle (first-order bent-axis kinematics, Ivantysyn & Ivantysynova (2001) ch. 3; the
    same resolution as :func:`pumpfdi.physics.vibroacoustics.drive_flange_loads`, whose
    frame has the outer dead centre at ``theta = phi + pi/2``): a lateral force
    ``F_Y = sin(alpha) S`` in the tilt plane, the same direction for every piston, the axial
    force ``cos(alpha) S`` and the moment of the axial components about the flange centre,
    ``M_X = cos(alpha) R sum F_i cos(phi_i)``, ``M_Y = cos(alpha) R sum F_i sin(phi_i)``.
    The bearing pair reacts force and moment (:func:`overhung_shaft_reactions_n`). Until
    2026-12-18 the prototype loaded the bearings with ``sin(alpha) |sum F_i e_i|`` split by
    the lever shares alone, the magnitude of a rotating vector that is neither the lateral
    force nor the moment couple (0.5x the near and 0.25x the far bearing's load of eha-mbd7
    at the test point; the vibroacoustic chain had the statics right). The 1 N^2 under the
    roots keeps the magnitudes smooth at zero load (assumed).

    Examples
    --------
    >>> ax, near, far = bent_axis_shaft_bearing_loads_n(1000.0, 0.0, 0.0, np.pi / 6, 0.02,
    ...                                                  0.1, 0.05)
    >>> round(float(ax), 3), round(float(near), 3), round(float(far), 3)
    (866.025, 750.001, 250.002)
    """
    axial = piston_thrust_n * np.cos(tilt_angle_rad)
    arm = np.cos(tilt_angle_rad) * pitch_radius_m
    nx, ny, fx, fy = overhung_shaft_reactions_n(
        0.0 * piston_thrust_n,
        np.sin(tilt_angle_rad) * piston_thrust_n,
        arm * piston_thrust_x_n,
        arm * piston_thrust_y_n,
        bearing_span_m,
        load_offset_m,
    )
    near = np.sqrt(nx * nx + ny * ny + 1.0)
    far = np.sqrt(fx * fx + fy * fy + 1.0)
    return axial, near, far


@jitable
def swash_plate_shaft_bearing_loads_n(piston_thrust_n: Any, tilt_angle_rad: Any) -> tuple[Any, Any]:
    """Axial and radial load of the piston thrust on the shaft bearings of a swash-plate pump.

    Parameters
    ----------
    piston_thrust_n : float or ndarray
        Sum of the piston forces ``sum F_i`` along the shaft axis. [N]
    tilt_angle_rad : float or ndarray
        Swash-plate inclination ``beta``. [rad]

    Returns
    -------
    axial_n : float or ndarray
        0: the thrust is reacted by the stationary swash plate, not the shaft. [N]
    radial_n : float or ndarray
        ``tan(beta) sqrt((sum F_i)^2 + 1 N^2)``, i.e. ``|sum F_i tan(beta)|``. [N]

    Notes
    -----
    Each slipper presses on the plate, whose normal reaction ``F_i / cos(beta)`` has the axial
    component ``-F_i`` and the transverse component ``F_i tan(beta)``, perpendicular to the
    shaft in the plate's inclination plane, the same direction for every piston
    (``000_d20ade2252bb5709.txt`` eq. 2: ``F_Z2 = sum A p_i``, ``F_Y2 = -tan(beta) sum A p_i``;
    Ivantysyn & Ivantysynova [3]_ and Manring [4]_, forces of the piston-slipper assembly).

    * Axial: the thrust goes through the slippers into the swash plate and its cradle (housing
      fixed); the cylinder block floats on the shaft spline, so its own axial forces (bore
      bottoms, valve-plate film, block spring) close between the valve plate and the swash
      plate through the housing. The shaft bearings carry no axial hydraulic load.
    * Radial: the transverse forces push the pistons against their bores; the block passes
      their sum, a vector whose components are all parallel, to the shaft through the spline,
      so its magnitude is ``tan(beta) |sum F_i|`` (the shaft-side reaction of ``-F_Y2``,
      as :func:`pumpfdi.vibro.excitation.excitation` loads the bearings).
    * The block's own imbalance adds nothing radial: the centrifugal forces
      ``m omega^2 R e^{j phi_i}`` of ``n >= 2`` equal pistons on the pitch circle sum to zero.
      The rotating tilting moment of their stroke offsets is not modelled (assumed small
      against the hydraulic load: 0.06 kg pistons at 1500 r/min give ~40 N per piston).

    The 1 N^2 under the root keeps the magnitude smooth through zero thrust (assumed, as in
    :func:`bent_axis_shaft_bearing_loads_n`).

    References
    ----------
    .. [3] H. Ivantysyn and M. Ivantysynova, *Hydrostatic Pumps and Motors*. New Delhi, India:
       Academic Books International, 2001.
    .. [4] N. D. Manring, *Fluid Power Pumps and Motors: Analysis, Design and Control*. New
       York: McGraw-Hill, 2013.

    Examples
    --------
    >>> ax, rad = swash_plate_shaft_bearing_loads_n(1000.0, np.pi / 4)
    >>> float(ax), round(float(rad), 3)
    (0.0, 1000.0)
    """
    axial = 0.0 * piston_thrust_n
    radial = np.tan(tilt_angle_rad) * np.sqrt(piston_thrust_n * piston_thrust_n + 1.0)
    return axial, radial


@dataclass(frozen=True)
class BearingType:
    """Catalogue constants of one bearing type and series (SKF model).

    ``r1 .. s3`` are the catalogue's geometry constants (for dm [mm], loads [N], n [r/min],
    nu [mm2/s], moments [N mm]); unused ones are 0. ``moments`` is the kernel computing
    ``(M_rr, G_sl)`` for this type; all share one signature so a model can compile either.
    """

    kind: str
    series: str
    r1: float
    r2: float
    r3: float
    s1: float
    s2: float
    s3: float
    k_z: float
    mu_ehl: float
    moments: Callable[..., Any]
    source: str


# Verification (issue 10, item 4). The one copy of SKF table 2b reachable in this work is a
# public transcription (a Python module "SKF friction-model constants transcribed from the
# published SKF tables", stored-code id 67326125502 of the session's search index; its
# repository and the catalogue edition it follows could not be resolved). Against it:
# deep groove 60/62/63 R1..S2 agree digit for digit, tapered roller 302/303 agree, K_Z
# agrees for all three types (3.1, 4.4, 6.0), mu_EHL 0.04 synthetic / 0.05 mineral and K_rs
# 3e-8 (oil jet, low-level bath) / 6e-8 (grease, oil-air) / 0 (normal-level bath) agree. The
# angular-contact values held before did not: the former "72 B" row was the transcription's
# "other single-row" row (5.03e-7, 1.97, 1.90e-12, 1.30e-2, 0.68, 1.91e-12) and the former
# "73 B" row (4.97e-7, 1.68, 1.41e-12, 1.51e-2, 0.65, 1.39e-12) matches no row; both now take
# the transcribed 72 B(E) / 73 B(E) rows (no shipped parameter set uses them;
# benchmarks/constants_sensitivity.py table 4: +23 % (72 B) and +5 % (73 B) torque at 3000 rpm,
# Fr 2000 N, Fa 500 N).
_SRC_DGBB = (
    "SKF General Catalogue 6000/I EN (2008) table 2b, geometry constants; agree digit for "
    "digit with a public transcription of the table (physics/bearings.py comment)"
)
_SRC_OTHER = (
    "SKF table 2b geometry constants as given by a public transcription of the table "
    "(physics/bearings.py comment); one secondary source, not checked on the catalogue page"
)
_KZ_SRC = "K_Z: SKF table 2b; agrees with the same transcription"
# mu_EHL: 0.04 for ball bearings assumes a synthetic hydraulic fluid (MIL-PRF-83282 is a
# synthetic hydrocarbon; use 0.05 for the mineral MIL-PRF-5606); 0.002 for tapered roller
# bearings regardless of the oil (catalogue).
_DG, _AC, _TR = (
    deep_groove_ball_moments_n_m,
    angular_contact_ball_moments_n_m,
    tapered_roller_moments_n_m,
)

#: Registry of bearing types (name -> constants); query with :func:`bearing_methods`.
BEARINGS: Final[Mapping[str, BearingType]] = MappingProxyType(
    {
        "deep-groove-ball-60": BearingType(
            "deep-groove-ball", "60", 4.1e-7, 1.7, 0.0, 3.73e-3, 14.6, 0.0, 3.1, 0.04, _DG,
            f"{_SRC_DGBB}; {_KZ_SRC}",
        ),
        "deep-groove-ball-62": BearingType(
            "deep-groove-ball", "62", 3.9e-7, 1.7, 0.0, 3.23e-3, 36.5, 0.0, 3.1, 0.04, _DG,
            f"{_SRC_DGBB}; {_KZ_SRC}",
        ),
        "deep-groove-ball-63": BearingType(
            "deep-groove-ball", "63", 3.7e-7, 1.7, 0.0, 2.84e-3, 92.8, 0.0, 3.1, 0.04, _DG,
            f"{_SRC_DGBB}; {_KZ_SRC}",
        ),
        "angular-contact-ball-72B": BearingType(
            "angular-contact-ball", "72 B", 4.33e-7, 2.02, 2.44e-12, 1.82e-2, 0.71, 2.44e-12,
            4.4, 0.04, _AC, f"{_SRC_OTHER}; {_KZ_SRC}",
        ),
        "angular-contact-ball-73B": BearingType(
            "angular-contact-ball", "73 B", 4.54e-7, 2.02, 1.84e-12, 1.64e-2, 0.71, 1.84e-12,
            4.4, 0.04, _AC, f"{_SRC_OTHER}; {_KZ_SRC}",
        ),
        "tapered-roller-302": BearingType(
            "tapered-roller", "302", 1.76e-6, 10.9, 0.0, 0.017, 2.0, 0.0, 6.0, 0.002, _TR,
            f"{_SRC_OTHER}; {_KZ_SRC}",
        ),
        "tapered-roller-303": BearingType(
            "tapered-roller", "303", 1.69e-6, 10.9, 0.0, 0.017, 2.0, 0.0, 6.0, 0.002, _TR,
            f"{_SRC_OTHER}; {_KZ_SRC}",
        ),
    }
)  # fmt: skip


def bearing_methods() -> tuple[str, ...]:
    """Names of the bearing types in ``BEARINGS``.

    Returns
    -------
    tuple of str
        Sorted registry keys.

    Examples
    --------
    >>> "deep-groove-ball-62" in bearing_methods()
    True
    """
    return tuple(sorted(BEARINGS))


def _bearing(bearing: str | BearingType) -> BearingType:
    if isinstance(bearing, BearingType):
        return bearing
    try:
        return BEARINGS[bearing]
    except KeyError:
        known = ", ".join(bearing_methods())
        raise ConfigError(f"bearing type {bearing!r} is unknown (known: {known})") from None


def bearing_friction_torque_n_m(
    shaft_speed_rad_s: Any,
    kinematic_viscosity_m2_s: Any,
    radial_load_n: Any,
    axial_load_n: Any,
    bearing: str | BearingType,
    bore_m: float,
    outer_diameter_m: float,
    static_load_rating_n: float | None = None,
    axial_load_factor: float = 0.0,
    k_rs: float = 3e-8,
    mu_bl: float = 0.15,
    mu_ehl: float | None = None,
    speed_smoothing_rad_s: float = DEFAULT_SPEED_SMOOTHING_RAD_S,
) -> Any:
    """Signed SKF friction torque of a registered bearing type (Python-level convenience).

    Parameters
    ----------
    shaft_speed_rad_s : float or ndarray
        Shaft speed relative to the housing, signed. [rad/s]
    kinematic_viscosity_m2_s : float or ndarray
        Kinematic viscosity at operating temperature. [m2/s]
    radial_load_n : float or ndarray
        Radial load. [N]
    axial_load_n : float or ndarray
        Axial load. [N]
    bearing : str or BearingType
        A key of ``BEARINGS`` or a :class:`BearingType`.
    bore_m : float
        Bore diameter ``d``. [m]
    outer_diameter_m : float
        Outside diameter ``D``. [m]
    static_load_rating_n : float or None
        Basic static load rating ``C0``; required for deep groove ball bearings. [N]
    axial_load_factor : float
        Axial load factor ``Y``; required (> 0) for tapered roller bearings. [-]
    k_rs : float
        Replenishment/starvation constant; default 3e-8, the catalogue value for oil bath and
        oil jet (assumed: the pump's bearings run flooded in case fluid). [-]
    mu_bl : float
        Boundary friction coefficient (catalogue: about 0.15). [-]
    mu_ehl : float or None
        Full-film friction coefficient; ``None`` takes the registry value. [-]
    speed_smoothing_rad_s : float
        Regularisation width through zero speed. [rad/s]

    Returns
    -------
    float or ndarray
        Torque on the shaft, opposite to the speed. [N m]

    Raises
    ------
    ConfigError
        Unknown bearing type, or a constant the type needs is missing.

    Notes
    -----
    Composes the type's ``moments`` kernel with :func:`skf_friction_torque_n_m`:
    :math:`T = -\\mathrm{sgn}_\\varepsilon(\\omega)(\\phi_{ish}\\phi_{rs}M_{rr} + G_{sl}\\mu_{sl})`
    (SKF model; ``003_d91e7a90c08e2f43.txt`` eq. 1-2).

    Examples
    --------
    >>> t = bearing_friction_torque_n_m(314.159, 20e-6, 2000.0, 500.0, "deep-groove-ball-62",
    ...                                 0.020, 0.047, static_load_rating_n=6550.0)
    >>> round(float(t), 4)
    -0.0543
    """
    spec = _bearing(bearing)
    if spec.kind == "deep-groove-ball" and not static_load_rating_n:
        raise ConfigError(f"bearing {spec.kind}-{spec.series}: static_load_rating_n is required")
    if spec.kind == "tapered-roller" and axial_load_factor <= 0.0:
        raise ConfigError(f"bearing {spec.kind}-{spec.series}: axial_load_factor must be > 0")
    if not 0.0 < bore_m < outer_diameter_m:
        raise ConfigError(
            f"bearing {spec.kind}-{spec.series}: need 0 < bore_m < outer_diameter_m, "
            f"got {bore_m} and {outer_diameter_m}"
        )
    c0 = float(static_load_rating_n) if static_load_rating_n else 1.0
    m_rr, g_sl = spec.moments(
        shaft_speed_rad_s,
        kinematic_viscosity_m2_s,
        radial_load_n,
        axial_load_n,
        0.5 * (bore_m + outer_diameter_m),
        c0,
        axial_load_factor,
        spec.r1,
        spec.r2,
        spec.r3,
        spec.s1,
        spec.s2,
        spec.s3,
        speed_smoothing_rad_s,
    )
    return skf_friction_torque_n_m(
        shaft_speed_rad_s,
        kinematic_viscosity_m2_s,
        m_rr,
        g_sl,
        bore_m,
        outer_diameter_m,
        k_rs,
        spec.k_z,
        mu_bl,
        spec.mu_ehl if mu_ehl is None else mu_ehl,
        speed_smoothing_rad_s,
    )


#: Kernels of this module (docs/physics_api.md): compile with ``numba.njit``.
KERNELS = (
    inlet_shear_heating_factor,
    kinematic_replenishment_factor,
    sliding_friction_coefficient,
    deep_groove_ball_moments_n_m,
    angular_contact_ball_moments_n_m,
    tapered_roller_moments_n_m,
    skf_friction_torque_n_m,
    bent_axis_shaft_bearing_loads_n,
    overhung_shaft_reactions_n,
    swash_plate_shaft_bearing_loads_n,
)
