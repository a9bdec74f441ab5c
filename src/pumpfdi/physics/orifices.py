"""Orifice flow and the valve-plate (distribution-plate) kidney-slot opening area.

The turbulent orifice law of ``002_32ae803d20fa2a0a.txt`` eq. 17 has an infinite slope at zero
pressure difference, which ruins the Jacobian of an implicit integrator exactly where an EHA
pump spends time (speed reversals, pressure equalisation after unloading, 003 Fig. 6). It is
regularised here by a smooth blend that is linear (laminar-like) below a transition pressure
difference and turbulent above it. The kidney-slot area is the angular overlap of a barrel port
with a plate slot, plus a relief (silencing) groove ramp before the slot start.

All public functions are kernels (``KERNELS``): NumPy arithmetic that compiles with
``numba.njit``.

References
----------
.. [1] "Multidisciplinary design optimization of a swash-plate axial piston pump,"
   *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.
   (seed ``002_32ae803d20fa2a0a.txt``)
.. [2] H. E. Merritt, *Hydraulic Control Systems*. New York, NY, USA: Wiley, 1967, sec. 3.2.
"""

from __future__ import annotations

from typing import Any, Final

import numpy as np

from pumpfdi.physics._smooth import jitable

__all__ = [
    "KERNELS",
    "kidney_slot_area_m2",
    "laminar_transition_dp_pa",
    "orifice_flow_m3_s",
    "orifice_flow_slope_m3_s_pa",
]


@jitable
def orifice_flow_m3_s(
    area_m2: Any,
    dp_pa: Any,
    density_kg_m3: Any,
    discharge_coefficient: Any,
    dp_laminar_pa: Any,
) -> Any:
    """Orifice flow, turbulent (002 eq. 17) and regularised to a linear law near ``dp = 0``.

    Parameters
    ----------
    area_m2 : float or ndarray
        Throttling area ``A``, >= 0. [m2]
    dp_pa : float or ndarray
        Pressure difference upstream minus downstream; the flow has its sign. [Pa]
    density_kg_m3 : float or ndarray
        Fluid density. [kg/m3]
    discharge_coefficient : float or ndarray
        ``C_d`` of the turbulent law (0.7 in 002). [-]
    dp_laminar_pa : float or ndarray
        Transition pressure difference, > 0, e.g. :func:`laminar_transition_dp_pa`. [Pa]

    Returns
    -------
    float or ndarray
        Volume flow in the direction of falling pressure. [m3/s]

    Notes
    -----
    Eq. (17) in [1]_, ``Q = C_d A sqrt(2 (P2 - P1) / rho)``, made odd and smooth:

    .. math:: Q = C_d A \\sqrt{\\frac{2}{\\rho}}
        \\frac{\\Delta p}{\\left(\\Delta p^2 + \\Delta p_t^2\\right)^{1/4}}

    It is odd in ``dp`` and strictly increasing; its slope at ``dp = 0`` is finite,
    ``C_d A sqrt(2 / (rho dp_t))``, the linear asymptote crossing the turbulent law at
    ``dp = dp_t``; it is within 1 % of the turbulent law for ``|dp| > 5 dp_t`` (the ratio is
    ``(1 + (dp_t/dp)^2)^(-1/4)``). The laminar branch is a regularisation: the transition is
    set by a critical Reynolds number (:func:`laminar_transition_dp_pa`), not by Sampson's
    low-Reynolds law.

    References
    ----------
    .. [1] "Multidisciplinary design optimization of a swash-plate axial piston pump,"
       *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.

    Examples
    --------
    >>> q = orifice_flow_m3_s(1.5e-6, 100e5, 850.0, 0.7, 1e3)
    >>> round(float(q) * 6e4, 3)  # L/min through 1.5 mm2 at 100 bar (003 Fig. 6 orifice)
    9.664
    """
    return (
        discharge_coefficient
        * area_m2
        * np.sqrt(2.0 / density_kg_m3)
        * dp_pa
        / np.sqrt(np.sqrt(dp_pa * dp_pa + dp_laminar_pa * dp_laminar_pa))
    )


@jitable
def orifice_flow_slope_m3_s_pa(
    area_m2: Any,
    dp_pa: Any,
    density_kg_m3: Any,
    discharge_coefficient: Any,
    dp_laminar_pa: Any,
) -> Any:
    """Slope ``dQ / d(dp)`` of :func:`orifice_flow_m3_s` (the conductance the Jacobian needs).

    Parameters
    ----------
    area_m2 : float or ndarray
        Throttling area, >= 0. [m2]
    dp_pa : float or ndarray
        Pressure difference. [Pa]
    density_kg_m3 : float or ndarray
        Fluid density. [kg/m3]
    discharge_coefficient : float or ndarray
        ``C_d``. [-]
    dp_laminar_pa : float or ndarray
        Transition pressure difference, > 0. [Pa]

    Returns
    -------
    float or ndarray
        ``dQ/d(dp) = C_d A sqrt(2/rho) (dp^2/2 + dp_t^2) (dp^2 + dp_t^2)^(-5/4)``, > 0.
        [m3/(s Pa)]

    Notes
    -----
    Derivative of eq. (17) of [1]_ as regularised in :func:`orifice_flow_m3_s`; the flow is
    linear in the area, so ``dQ/dA = Q / A``.

    .. math:: \\frac{dQ}{d\\Delta p} = C_d A \\sqrt{\\frac{2}{\\rho}}
        \\frac{\\Delta p^2/2 + \\Delta p_t^2}{(\\Delta p^2 + \\Delta p_t^2)^{5/4}}

    References
    ----------
    .. [1] "Multidisciplinary design optimization of a swash-plate axial piston pump,"
       *Appl. Sci.*, vol. 6, no. 12, p. 399, 2016, doi: 10.3390/app6120399.

    Examples
    --------
    >>> g = orifice_flow_slope_m3_s_pa(1.5e-6, 100e5, 850.0, 0.7, 1e3)
    >>> q = orifice_flow_m3_s(1.5e-6, 100e5, 850.0, 0.7, 1e3)
    >>> round(float(g * 100e5 / q), 6)  # turbulent: Q ~ sqrt(dp), so dp Q' / Q = 1/2
    0.5
    """
    s = dp_pa * dp_pa + dp_laminar_pa * dp_laminar_pa
    return (
        discharge_coefficient
        * area_m2
        * np.sqrt(2.0 / density_kg_m3)
        * (0.5 * dp_pa * dp_pa + dp_laminar_pa * dp_laminar_pa)
        / (s * np.sqrt(np.sqrt(s)))
    )


@jitable
def laminar_transition_dp_pa(
    area_m2: Any,
    density_kg_m3: Any,
    kinematic_viscosity_m2_s: Any,
    critical_reynolds: Any,
) -> Any:
    """Pressure difference at which an orifice reaches its critical Reynolds number.

    Parameters
    ----------
    area_m2 : float or ndarray
        Throttling area, > 0; the hydraulic diameter is that of the equal-area circle. [m2]
    density_kg_m3 : float or ndarray
        Fluid density. [kg/m3]
    kinematic_viscosity_m2_s : float or ndarray
        Kinematic viscosity. [m2/s]
    critical_reynolds : float or ndarray
        Critical Reynolds number based on the ideal jet velocity ``sqrt(2 dp / rho)``; about
        12 for sharp-edged orifices (``(C_d/delta)^2`` with ``C_d = 0.7``, ``delta = 0.2`` of
        [1]_). [-]

    Returns
    -------
    float or ndarray
        ``dp_t = rho/2 (Re_c nu / D_h)^2``. [Pa]

    Notes
    -----
    Merritt [1]_ sec. 3.2: ``C_d = delta sqrt(Re)`` below the transition, constant above.

    .. math:: \\Delta p_t = \\frac{\\rho}{2}\\left(\\frac{Re_c\\,\\nu}{D_h}\\right)^2,\\quad
        D_h = \\sqrt{4 A / \\pi}

    References
    ----------
    .. [1] H. E. Merritt, *Hydraulic Control Systems*. Wiley, 1967, sec. 3.2.

    Examples
    --------
    >>> round(float(laminar_transition_dp_pa(1.5e-6, 850.0, 14e-6, 12.25)), 2)
    6.55
    """
    d_h = np.sqrt(4.0 * area_m2 / np.pi)
    u = critical_reynolds * kinematic_viscosity_m2_s / d_h
    return 0.5 * density_kg_m3 * u * u


@jitable
def kidney_slot_area_m2(
    port_angle_rad: Any,
    slot_start_rad: Any,
    slot_end_rad: Any,
    port_width_rad: Any,
    full_area_m2: Any,
    groove_angle_rad: Any,
    groove_area_m2: Any,
) -> Any:
    """Opening area between a barrel port and a plate kidney slot vs. angle.

    Parameters
    ----------
    port_angle_rad : float or ndarray
        Angle of the barrel port centre (any turn; wrapped around the slot centre). [rad]
    slot_start_rad : float or ndarray
        Angle of the slot edge the port meets first (for increasing angle). [rad]
    slot_end_rad : float or ndarray
        Angle of the other slot edge; ``slot_end - slot_start >= port_width``. [rad]
    port_width_rad : float or ndarray
        Angular width of the barrel port, > 0. [rad]
    full_area_m2 : float or ndarray
        Area when the port lies wholly over the slot. [m2]
    groove_angle_rad : float or ndarray
        Angular length of the relief groove before ``slot_start``, > 0 (pass
        ``groove_area_m2 = 0`` for a plate without groove). [rad]
    groove_area_m2 : float or ndarray
        Groove throttling area when the port's leading edge reaches the slot start,
        < ``full_area / 2``. [m2]

    Returns
    -------
    float or ndarray
        Opening area: 0 in the dead zones, ramps over the groove, partial at the slot ends,
        ``full_area_m2`` in between. [m2]

    Notes
    -----
    Sub-model 2 of ``003_d91e7a90c08e2f43.txt`` (flow at slots through the distribution plate)
    needs this area; 003 gives no formula. Assumptions: port and slot have the same radial
    width, so the area is proportional to the angular overlap; the groove section grows
    linearly from its tip to the slot start. With leading/trailing edges ``L, T = phi +- w/2``:

    .. math:: f = \\mathrm{clip}\\left(\\frac{\\min(L, e) - \\max(T, s)}{w}, 0, 1\\right),\\quad
        A = A_{full} f + A_g\\, \\mathrm{clip}\\left(\\frac{L - s + g}{g}, 0, 1\\right)
        \\mathrm{clip}\\left(\\frac{s - T}{w}, 0, 1\\right) (1 - f)

    The result is continuous and piecewise smooth (bounded derivatives, kinks only at the
    edges); the angle is wrapped with ``np.mod`` at half a turn from the slot centre, which must
    lie in a dead zone (slot, groove and port span < 2 pi).

    References
    ----------
    .. [1] J.-C. Maré, G. Vinson, T. Prado, and M. Combacau, "Modelling and simulating the pump
       of an aerospace electro-hydrostatic module for fault detection and identification
       purposes," in *Proc. ASME/BATH Symp. Fluid Power Motion Control (FPMC2014)*, Bath, U.K.,
       2014, doi: 10.1115/FPMC2014-7803.
    .. [2] H. Ivantysyn and M. Ivantysynova, *Hydrostatic Pumps and Motors*. Academic Books
       International, 2001, ch. 5.

    Examples
    --------
    >>> round(float(kidney_slot_area_m2(1.5, 0.2, 2.9, 0.4, 2e-5, 0.2, 2e-6)) * 1e6, 6)
    20.0
    """
    centre = 0.5 * (slot_start_rad + slot_end_rad)
    phi = centre + np.mod(port_angle_rad - centre + np.pi, 2.0 * np.pi) - np.pi
    lead = phi + 0.5 * port_width_rad
    trail = phi - 0.5 * port_width_rad
    overlap = np.minimum(lead, slot_end_rad) - np.maximum(trail, slot_start_rad)
    f = np.minimum(np.maximum(overlap / port_width_rad, 0.0), 1.0)
    ramp_in = (lead - slot_start_rad + groove_angle_rad) / groove_angle_rad
    r_up = np.minimum(np.maximum(ramp_in, 0.0), 1.0)
    r_down = np.minimum(np.maximum((slot_start_rad - trail) / port_width_rad, 0.0), 1.0)
    return full_area_m2 * f + groove_area_m2 * r_up * r_down * (1.0 - f)


#: Kernels of this module (compiled by the prototype with ``numba.njit``).
KERNELS: Final = (
    orifice_flow_m3_s,
    orifice_flow_slope_m3_s_pa,
    laminar_transition_dp_pa,
    kidney_slot_area_m2,
)
